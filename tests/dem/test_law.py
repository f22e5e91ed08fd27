"""granet.dem.law: head-on collisions against the damped oscillator, the Coulomb cap, stick/slip;
the Hertz–Mindlin law against the Hertz collision, its Mindlin spring, its stability limit and a
packing made with it."""

import dataclasses
import math

import numpy as np
import pytest

from granet.dem import (
    ContactLaw,
    SimulationError,
    SimulationParameters,
    State,
    advance,
    sample_parameters,
    simulate_packing,
    stability_limit,
)
from granet.dem.law import LAWS, HertzMindlinLaw, contact_forces
from granet.dem.parameters import CONTACT_LAWS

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
        law.kernel_parameters(), time_step, update, True, force, torque,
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


def test_laws_are_selected_by_name_and_read_by_name():
    """Every law the parameters can name is registered under that name; the parameters select
    it, and its kernel parameters carry the two fields the engine reads."""
    assert tuple(LAWS) == CONTACT_LAWS
    for name, law_class in LAWS.items():
        assert law_class.name == name
        law = ContactLaw.from_parameters(SimulationParameters(contact_law=name))
        assert type(law) is law_class
        kernel = law.kernel_parameters()
        assert {"reduced_mass", "tangential"} <= set(kernel._fields)
        assert kernel.tangential == law.tangential
        assert kernel.reduced_mass == (law.damping == "reduced_mass")


def test_the_hooke_stiffness_is_k_n_at_every_force():
    law = ContactLaw(normal_stiffness=3e5)
    for force in (1.0, 3000.0, 1e6):
        assert law.contact_stiffness(force, 0.5) == 3e5


# --- the Hertz–Mindlin law ------------------------------------------------------------------

#: a Hertz–Mindlin law of the stiffness of the paper's Hooke law at δ ≈ 0.02 d (P* = 3000 m g/d)
HERTZ = HertzMindlinLaw(
    normal_stiffness=1.5e6,
    tangential_stiffness=1.5e6 * 2.0 / 7.0,
    normal_damping=1000.0,
    tangential_damping=1000.0,
)


def _one_pair(law, radius, overlap, history, velocity=((0.0, 0.0), (0.0, 0.0)), update=False):
    """Forces on two discs of ``radius`` touching along x with ``overlap``, n = (-1, 0)."""
    radius = np.asarray(radius, float)
    position = np.array([[0.0, 0.0], [radius.sum() - overlap, 0.0]])
    force = np.zeros((2, 2))
    torque = np.zeros(2)
    normal = np.zeros(1)
    tangential = np.zeros(1)
    contact_forces(
        position, np.asarray(velocity, float), np.zeros(2), radius, np.ones(2), np.array([0]),
        np.array([1]), 1, history, normal, tangential, law.kernel_parameters(), 1e-4, update,
        True, force, torque,
    )  # fmt: skip
    return force, torque, normal[0], tangential[0]


def test_hertz_normal_force_grows_as_the_overlap_to_the_three_halves():
    radius = (0.5, 7.0 / 18.0)
    effective = radius[0] * radius[1] / sum(radius)
    for overlap in (1e-3, 4e-3, 1.6e-2):
        force, _, normal, _ = _one_pair(HERTZ, radius, overlap, np.zeros((1, 2)))
        expected = HERTZ.normal_stiffness * math.sqrt(effective * overlap) * overlap
        assert normal == pytest.approx(expected, rel=1e-12)
        assert force[0, 0] == pytest.approx(-expected, rel=1e-12)  # pushes grain 0 along -x
    # the stiffness the law reports is the slope dF/dδ = 3/2 k_n a of the Hertz spring
    force_at = HERTZ.normal_stiffness * math.sqrt(0.25 * 0.02) * 0.02
    slope = 1.5 * HERTZ.normal_stiffness * math.sqrt(0.25 * 0.02)
    assert HERTZ.contact_stiffness(force_at, 0.5) == pytest.approx(slope, rel=1e-12)


def test_mindlin_spring_stiffens_with_the_contact_radius_and_acts_at_the_contact_point():
    """The same displacement ξ loads the Mindlin spring k_t a ξ, a = √(R_eff δ): four times the
    overlap, twice the force; the torque's lever arm is r − δ/2."""
    radius = (0.5, 0.5)
    shear = 1e-5
    forces = []
    for overlap in (1e-3, 4e-3):
        force, torque, _, tangential = _one_pair(HERTZ, radius, overlap, np.array([[0.0, shear]]))
        contact_radius = math.sqrt(0.25 * overlap)
        assert force[0, 1] == pytest.approx(-HERTZ.tangential_stiffness * contact_radius * shear)
        assert torque[0] == pytest.approx(-(0.5 - 0.5 * overlap) * tangential, rel=1e-12)
        assert torque[1] == pytest.approx(torque[0], rel=1e-12)
        forces.append(force[0, 1])
    assert forces[1] == pytest.approx(2.0 * forces[0], rel=1e-12)


def test_hertz_head_on_collision_has_the_hertz_duration_and_peak_overlap():
    """An elastic head-on collision (no dashpot, no friction): m_eff δ'' = −K δ^(3/2),
    K = k_n √R_eff, peaks at δ_max = (5 m_eff v²/(4 K))^(2/5), lasts 2.9432 δ_max / v
    (2·(2/5) B(2/5, 1/2)), and gives the speed back."""
    law = HertzMindlinLaw(
        normal_stiffness=1.5e6, normal_damping=0.0, tangential_damping=0.0, friction=0.0
    )
    masses = (1.0, 49.0 / 81.0)
    reduced = masses[0] * masses[1] / sum(masses)
    stiffness = law.normal_stiffness * math.sqrt(0.25)  # two discs of radius 0.5
    peak = (5.0 * reduced / (4.0 * stiffness)) ** 0.4
    duration = 2.0 * 0.4 * math.gamma(0.4) * math.gamma(0.5) / math.gamma(0.9) * peak
    time_step = 1e-5
    _, contacts = _head_on(law, masses, 1.0, round(0.5 * duration / time_step), time_step)
    assert contacts.overlap[0] == pytest.approx(peak, rel=1e-4)
    steps = int(2 * duration / time_step)
    state, contacts = _head_on(law, masses, 1.0, steps, time_step)
    assert len(contacts) == 0
    assert state.velocity[1, 0] - state.velocity[0, 0] == pytest.approx(1.0, rel=1e-6)
    measured = (_contact_steps(law, masses, time_step, steps) - 1) * time_step
    assert measured == pytest.approx(duration, rel=1e-3)


def test_mindlin_spring_keeps_its_length_as_the_contact_turns():
    """The spring is turned into the new contact plane, its length kept (LAMMPS' Mindlin
    model), where the Hooke law's projection shortens it by cos θ per step."""
    law = dataclasses.replace(HERTZ, friction=10.0)
    history = np.array([[0.0, 2e-5]])
    length = float(np.linalg.norm(history[0]))
    position = np.zeros((2, 2))
    for step in range(1, 200):
        angle = 1e-3 * step
        position[1] = 0.999 * math.cos(angle), 0.999 * math.sin(angle)
        force = np.zeros((2, 2))
        contact_forces(
            position, np.zeros((2, 2)), np.zeros(2), np.full(2, 0.5), np.ones(2), np.array([0]),
            np.array([1]), 1, history, np.zeros(1), np.zeros(1), law.kernel_parameters(), 1e-4,
            True, True, force, np.zeros(2),
        )  # fmt: skip
        normal = position[1] / 0.999
        assert abs(history[0] @ normal) < 1e-9 * length
        assert np.linalg.norm(history[0]) == pytest.approx(length, rel=1e-12)


def test_hertz_mindlin_force_never_exceeds_the_cap_in_a_stirred_box():
    state = boxed_state(side=8, spacing=0.99, speed=1.0, spin=10.0, seed=3)
    law = dataclasses.replace(HERTZ, friction=0.3)
    seen = sliding = 0
    for _ in range(20):
        state, contacts = advance(state, law, 50)
        cap = 0.3 * contacts.normal_force
        assert np.all(np.abs(contacts.tangential_force) <= cap * (1 + 1e-12) + 1e-12)
        assert np.all(contacts.normal_force >= 0)  # limit_damping: no attraction
        seen += len(contacts)
        sliding += int(np.sum(np.abs(contacts.tangential_force) >= cap * (1 - 1e-9)))
    assert seen > 50 and sliding > 0


def test_hertz_mindlin_stability_limit_is_that_of_the_stiffest_contact_allowed():
    """Two small discs overlapping by their radius r: a = r/√2, m_eff = m/2; the limit is
    0.3 · 2/max(ω_max, c_max), and a time step above it is refused."""
    state = boxed_state(side=4)
    moving = ~state.fixed
    mass, radius = state.mass[moving], state.radius[moving]
    per_mass = np.max(radius / mass)
    omega_max = math.sqrt(1.5 * HERTZ.normal_stiffness * math.sqrt(2.0) * per_mass)
    dashpot = 3.0 * HERTZ.tangential_damping * math.sqrt(2.0) * per_mass  # absolute damping
    limit = stability_limit(HERTZ, mass, radius=radius)
    assert limit == pytest.approx(0.3 * 2.0 / max(omega_max, dashpot), rel=1e-12)
    with pytest.raises(SimulationError, match="stability limit"):
        advance(state, HERTZ, 10, time_step=1.01 * limit)
    advance(state, HERTZ, 10, time_step=limit)


def test_hertz_mindlin_is_selected_by_the_parameters_only():
    params = SimulationParameters(contact_law="hertz_mindlin", normal_stiffness=1.5e6)
    law = ContactLaw.from_parameters(params)
    assert isinstance(law, HertzMindlinLaw) and law.normal_stiffness == 1.5e6
    assert HertzMindlinLaw.from_parameters(params) == law
    with pytest.raises(ValueError, match="hooke"):
        HertzMindlinLaw.from_parameters(SimulationParameters())


@pytest.mark.parametrize("cell", ["square", "periodic"])
def test_a_sample_of_the_hertz_mindlin_law_jams_with_hertz_contacts(cell):
    """The calibrated protocol with ``contact_law: hertz_mindlin`` (as a sample sets it): a
    jammed packing whose contacts carry the Hertz force of their overlap."""
    overrides = {
        "contact_law": "hertz_mindlin", "normal_stiffness": HERTZ.normal_stiffness,
        "normal_damping": HERTZ.normal_damping, "tangential_damping": HERTZ.tangential_damping,
        "cell": cell,
    }  # fmt: skip
    params = sample_parameters("H", samples={"H": overrides})
    packing = simulate_packing(params, 64, seed=0)
    assert packing.attrs["contact_law"] == "hertz_mindlin"
    assert packing.attrs["kinetic_energy_per_grain"] < params.kinetic_energy_tolerance
    if cell == "square":  # (the walls' number: the periodic cell has none)
        assert packing.attrs["quasi_static_number"] == params.quasi_static_number
    radius = packing.radius.values
    ri, rj = radius[packing.contact_i.values], radius[packing.contact_j.values]
    overlap = packing.overlap.values
    hertz = params.normal_stiffness * np.sqrt(ri * rj / (ri + rj) * overlap) * overlap
    # at rest the dashpots are idle: the force of almost every contact is its Hertz force
    assert np.median(np.abs(packing.normal_force.values / hertz - 1.0)) < 1e-2
    assert np.mean(packing.normal_force.values) == pytest.approx(np.mean(hertz), rel=1e-2)
