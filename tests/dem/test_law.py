"""granet.dem.law: head-on collisions against the damped oscillator, the Coulomb cap, stick/slip."""

import math

import numpy as np
import pytest

from granet.dem import ContactLaw, State, advance
from granet.dem.law import contact_forces

from .engine_states import boxed_state


def _head_on(law, masses, speed, steps, time_step):
    """Two discs of radius 0.5 just touching, approaching at relative speed ``speed``."""
    state = State.create(
        position=[[0.0, 0.0], [1.0, 0.0]],
        radius=0.5,
        velocity=[[speed * masses[1] / sum(masses), 0.0], [-speed * masses[0] / sum(masses), 0.0]],
        mass=masses,
    )
    return advance(state, law, steps, time_step)


def _oscillator(law, masses):
    reduced = masses[0] * masses[1] / (masses[0] + masses[1])
    coefficient = law.normal_damping * (reduced if law.damping == "reduced_mass" else 1.0)
    omega0 = math.sqrt(law.normal_stiffness / reduced)
    zeta = coefficient / (2.0 * math.sqrt(law.normal_stiffness * reduced))
    return omega0, zeta


def _expected(law, masses):
    """Restitution coefficient and contact duration of the linear spring-dashpot.

    Without clipping the contact lasts until δ = 0: t = π/ω_d, e = exp(−ζ ω0 t). With the
    normal force clipped at 0, it stops pushing when k δ + c δ' = 0 (δ'' = 0); the discs then
    separate freely at the velocity they have then.
    """
    omega0, zeta = _oscillator(law, masses)
    omega_d = omega0 * math.sqrt(1.0 - zeta**2)
    if not law.limit_damping:
        duration = math.pi / omega_d
        return math.exp(-zeta * omega0 * duration), duration

    def overlap(t):  # δ(t) for unit approach speed
        return math.exp(-zeta * omega0 * t) * math.sin(omega_d * t) / omega_d

    def rate(t):
        return math.exp(-zeta * omega0 * t) * (
            math.cos(omega_d * t) - zeta * omega0 / omega_d * math.sin(omega_d * t)
        )

    def push(t):  # k δ + c δ' divided by m_eff
        return omega0**2 * overlap(t) + 2 * zeta * omega0 * rate(t)

    low, high = 0.5 * math.pi / omega_d, math.pi / omega_d  # push > 0 at the turning point
    for _ in range(200):
        middle = 0.5 * (low + high)
        low, high = (middle, high) if push(middle) > 0 else (low, middle)
    release = low
    speed = -rate(release)
    return speed, release + overlap(release) / speed


def _contact_steps(law, masses, time_step, max_steps):
    """First step count after which the discs no longer touch (bisection on whole runs)."""
    low, high = 1, max_steps
    while high - low > 1:
        middle = (low + high) // 2
        _, contacts = _head_on(law, masses, 1.0, middle, time_step)
        low, high = (middle, high) if len(contacts) else (low, middle)
    return high


@pytest.mark.parametrize("damping", ["absolute", "reduced_mass"])
@pytest.mark.parametrize("limit_damping", [False, True])
def test_head_on_restitution_and_duration(damping, limit_damping):
    masses = (1.0, 49.0 / 81.0)
    law = ContactLaw(
        friction=0.0, damping=damping, limit_damping=limit_damping,
        normal_damping=150.0 if damping == "absolute" else 300.0,
    )  # fmt: skip
    restitution, duration = _expected(law, masses)
    time_step = 1e-5
    steps = int(2 * duration / time_step)
    state, contacts = _head_on(law, masses, 1.0, steps, time_step)
    assert len(contacts) == 0
    relative = state.velocity[1, 0] - state.velocity[0, 0]
    assert relative == pytest.approx(restitution, rel=0.01)
    measured = (_contact_steps(law, masses, time_step, steps) - 1) * time_step
    assert measured == pytest.approx(duration, rel=0.01)


def test_conventions_differ_when_masses_differ():
    masses = (1.0, 49.0 / 81.0)
    absolute = ContactLaw(friction=0.0, damping="absolute", limit_damping=False)
    reduced = ContactLaw(friction=0.0, damping="reduced_mass", limit_damping=False)
    e_absolute, _ = _expected(absolute, masses)
    e_reduced, _ = _expected(reduced, masses)
    assert abs(e_absolute - e_reduced) > 0.05  # the test above can tell the two apart


def _pair_forces(law, position, velocity, omega, history, update=True, time_step=1e-4):
    radius = np.array([0.5, 0.5])
    mass = np.array([1.0, 1.0])
    force = np.zeros((2, 2))
    torque = np.zeros(2)
    normal = np.zeros(1)
    tangential = np.zeros(1)
    contact_forces(
        np.asarray(position, float), np.asarray(velocity, float), np.asarray(omega, float),
        radius, mass, np.array([0]), np.array([1]), 1, history, normal, tangential,
        law.coefficients(), time_step, update, True, force, torque,
    )  # fmt: skip
    return force, torque, normal[0], tangential[0]


def test_stick_below_and_slide_above_the_coulomb_limit():
    """A pair pressed together (overlap 1e-3) and sheared at constant tangential speed."""
    law = ContactLaw(friction=0.5, tangential_damping=0.0, limit_damping=False)
    position = [[0.0, 0.0], [0.999, 0.0]]  # n = (-1, 0), t = (0, -1)
    normal_force = law.normal_stiffness * 1e-3
    shear_speed, time_step = 0.01, 1e-4
    history = np.zeros((1, 2))
    cap = law.friction * normal_force
    stick_steps = int(cap / (law.tangential_stiffness * shear_speed * time_step))
    for step in range(1, stick_steps + 200):
        force, torque, fn, ft = _pair_forces(
            law, position, [[0.0, shear_speed], [0.0, 0.0]], [0.0, 0.0], history,
            time_step=time_step,
        )  # fmt: skip
        assert fn == pytest.approx(normal_force)
        elastic = law.tangential_stiffness * shear_speed * time_step * step
        if elastic < 0.99 * cap:  # stick: the spring force, opposing the shear
            assert force[0, 1] == pytest.approx(-elastic, rel=1e-9)
        elif elastic > 1.01 * cap:  # slide: exactly the Coulomb force
            assert force[0, 1] == pytest.approx(-cap, rel=1e-12)
            assert law.tangential_stiffness * abs(history[0, 1]) == pytest.approx(cap)
        assert abs(ft) <= cap * (1 + 1e-12)
        assert torque[0] == pytest.approx(torque[1])  # same sign on both discs


def test_tangential_force_never_exceeds_the_cap_in_a_stirred_box():
    state = boxed_state(side=8, spacing=0.99, speed=1.0, spin=10.0, seed=3)
    law = ContactLaw(friction=0.3)
    seen = sliding = 0
    for _ in range(20):
        state, contacts = advance(state, law, 50)
        cap = 0.3 * contacts.normal_force
        assert np.all(np.abs(contacts.tangential_force) <= cap * (1 + 1e-12) + 1e-12)
        assert np.all(contacts.normal_force >= 0)  # limit_damping: no attraction
        seen += len(contacts)
        sliding += int(np.sum(np.abs(contacts.tangential_force) >= cap * (1 - 1e-9)))
    assert seen > 50 and sliding > 0  # the cap is reached, not only respected by luck


def test_history_stays_in_the_contact_plane():
    law = ContactLaw(friction=10.0)
    history = np.zeros((1, 2))
    # a contact that turns: grain 1 orbits grain 0 while the tangential spring is loaded
    for step in range(200):
        angle = 1e-3 * step
        position = [[0.0, 0.0], [0.999 * math.cos(angle), 0.999 * math.sin(angle)]]
        velocity = [[0.0, 0.0], [-math.sin(angle), math.cos(angle)]]
        _pair_forces(law, position, velocity, [0.0, 0.0], history)
        normal = np.array(position[1]) / 0.999
        assert abs(history[0] @ normal) < 1e-12
    assert np.linalg.norm(history[0]) > 1e-5


def test_frictionless_law_has_no_tangential_path():
    assert not ContactLaw(friction=0.0).tangential
    assert ContactLaw(friction=0.0, frictionless_reduction=False).tangential
    with pytest.raises(ValueError, match="damping"):
        ContactLaw(damping="viscous")
    with pytest.raises(ValueError, match="normal_stiffness"):
        ContactLaw(normal_stiffness=0.0)
