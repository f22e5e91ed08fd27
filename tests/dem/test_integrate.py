"""granet.dem.integrate: energy order, conservation laws, stability limits, blow-ups, μ = 0."""

import numpy as np
import pytest

from granet.dem import ContactLaw, SimulationError, State, advance, stability_limit

from .engine_states import boxed_state

ELASTIC = ContactLaw(normal_damping=0.0, tangential_damping=0.0, friction=0.0)


def _energy(state, contacts, law):
    return state.kinetic_energy() + 0.5 * law.normal_stiffness * np.sum(contacts.overlap**2)


def _energy_error(time_step, duration=0.2):
    """Largest |E(t) − E(0)| / E(0) of an elastic frictionless dense gas in a fixed box."""
    state = boxed_state(side=6, spacing=1.0, speed=2.0, seed=1)
    state, contacts = advance(state, ELASTIC, 0, time_step)
    start = _energy(state, contacts, ELASTIC)
    worst = 0.0
    chunk = int(round(0.01 / time_step))
    for _ in range(int(round(duration / 0.01))):
        # without damping or friction the set-up evaluation repeats the last forces exactly,
        # so splitting the run into chunks does not change it
        state, contacts = advance(state, ELASTIC, chunk, time_step)
        worst = max(worst, abs(_energy(state, contacts, ELASTIC) - start) / start)
    return worst


def test_energy_error_falls_as_dt_squared():
    steps = np.array([2e-4, 1e-4, 5e-5])
    errors = np.array([_energy_error(dt) for dt in steps])
    order = np.polyfit(np.log(steps), np.log(errors), 1)[0]
    assert 1.8 < order < 2.2, (errors, order)
    assert errors[-1] < 1e-3


def _momenta(s):
    linear = np.sum(s.mass[:, None] * s.velocity, axis=0)
    orbital = s.position[:, 0] * s.velocity[:, 1] - s.position[:, 1] * s.velocity[:, 0]
    return linear, np.sum(s.mass * orbital) + np.sum(s.inertia * s.omega)


@pytest.mark.parametrize("friction", [0.0, 0.5])
def test_momentum_is_conserved_without_walls(friction):
    state = boxed_state(side=8, spacing=0.99, speed=1.0, spin=5.0, seed=2, frame=False)
    linear0, angular0 = _momenta(state)
    final, _ = advance(state, ContactLaw(friction=friction, frictionless_reduction=False), 1500)
    linear1, angular1 = _momenta(final)
    assert np.abs(linear1 - linear0).max() < 1e-11
    assert not np.allclose(final.velocity, state.velocity)  # collisions happened
    if friction == 0:
        # central forces: angular momentum exactly conserved too
        assert abs(angular1 - angular0) < 1e-9
    else:
        # the torque arms are the radii, not the distances to the contact point (as in
        # LAMMPS): the angular momentum changes by O(overlap/d) of the tangential impulse
        assert abs(angular1 - angular0) < 0.01 * abs(angular0)


def test_third_law_per_contact_and_contact_consistency():
    state = boxed_state(side=8, spacing=0.97, speed=0.2, spin=5.0, seed=4)
    final, contacts = advance(state, ContactLaw(), 300)
    assert len(contacts) > 10
    assert np.all(contacts.i < contacts.j) and np.all(contacts.overlap > 0)
    tangent = np.stack([-contacts.normal[:, 1], contacts.normal[:, 0]], axis=1)
    pair_force = (
        contacts.normal_force[:, None] * contacts.normal
        + contacts.tangential_force[:, None] * tangent
    )
    rebuilt = np.zeros_like(contacts.grain_force)
    np.add.at(rebuilt, contacts.i, pair_force)
    np.add.at(rebuilt, contacts.j, -pair_force)  # equal and opposite on the partner
    assert np.allclose(rebuilt, contacts.grain_force, atol=1e-9)
    torque = np.zeros(final.n)
    np.add.at(torque, contacts.i, -final.radius[contacts.i] * contacts.tangential_force)
    np.add.at(torque, contacts.j, -final.radius[contacts.j] * contacts.tangential_force)
    assert np.allclose(torque, contacts.grain_torque, atol=1e-9)
    distance = np.linalg.norm(final.position[contacts.i] - final.position[contacts.j], axis=1)
    assert np.allclose(
        contacts.overlap, final.radius[contacts.i] + final.radius[contacts.j] - distance
    )


def test_fixed_grains_do_not_move():
    state = boxed_state(side=6, spacing=0.99, speed=2.0, seed=5)
    state.velocity[state.fixed] = 1.0  # ignored: fixed grains are held still
    final, _ = advance(state, ContactLaw(), 500)
    assert np.array_equal(final.position[state.fixed], state.position[state.fixed])
    assert np.all(final.velocity[state.fixed] == 0)


def test_time_step_above_the_stability_limit_is_refused():
    state = boxed_state(side=4)
    law = ContactLaw()
    m_min = state.mass[~state.fixed].min()
    limit = stability_limit(law, state.mass[~state.fixed])
    # the tangential dashpot is the fastest rate with the paper's values: 3 γ_s / (m_min/2)
    assert limit == pytest.approx(0.3 * 2 / (3 * 300 / (m_min / 2)))
    frictionless = stability_limit(ContactLaw(friction=0.0), state.mass[~state.fixed])
    assert frictionless == pytest.approx(0.3 * 2 / np.sqrt(2 * 1e5 / m_min))
    with pytest.raises(SimulationError, match="stability limit"):
        advance(state, law, 10, time_step=1.01 * limit)
    advance(state, law, 10, time_step=limit)  # at the limit: accepted and stable


def test_largest_accepted_time_step_is_stable_in_a_dense_box():
    state = boxed_state(side=8, spacing=0.985, speed=1.0, spin=2.0, seed=6)
    law = ContactLaw()
    limit = stability_limit(law, state.mass[~state.fixed])
    final, contacts = advance(state, law, 3000, time_step=limit)
    assert np.all(np.isfinite(final.position)) and len(contacts) > 0
    assert final.kinetic_energy() < state.kinetic_energy()  # dissipative, not blowing up


def test_blow_up_names_step_and_grains():
    state = State.create([[0.0, 0.0], [1.2, 0.0]], 0.5, velocity=[[500.0, 0.0], [-500.0, 0.0]])
    with pytest.raises(SimulationError, match=r"blow-up at step \d+: grains 0 and 1 overlap"):
        advance(state, ContactLaw(), 100)


def test_overlapping_initial_state_is_refused():
    state = State.create([[0.0, 0.0], [0.3, 0.0]], 0.5)
    with pytest.raises(SimulationError, match="step 0: grains 0 and 1 overlap"):
        advance(state, ContactLaw(), 10)


def test_frictionless_reduction_equals_the_full_path():
    state = boxed_state(side=8, spacing=0.985, speed=1.0, seed=7)
    reduced, contacts_reduced = advance(state, ContactLaw(friction=0.0), 1000)
    full, contacts_full = advance(
        state, ContactLaw(friction=0.0, frictionless_reduction=False), 1000
    )
    assert np.abs(reduced.position - full.position).max() < 1e-12
    assert np.abs(reduced.velocity - full.velocity).max() < 1e-10
    assert np.all(reduced.omega == 0) and np.all(full.omega == 0)
    assert np.array_equal(contacts_reduced.i, contacts_full.i)
    assert np.all(contacts_full.tangential_force == 0)


def test_history_survives_list_rebuilds():
    """A small skin rebuilds the list often; the tangential springs must be carried over."""
    state = boxed_state(side=8, spacing=0.985, speed=0.5, spin=5.0, seed=8)
    law = ContactLaw()
    small, _ = advance(state, law, 800, neighbour_skin=0.02)
    large, _ = advance(state, law, 800, neighbour_skin=0.5)
    assert np.abs(small.position - large.position).max() < 1e-9
    assert np.abs(small.omega - large.omega).max() < 1e-6
    assert small.history_i.size > 0


def test_history_is_returned_and_continues():
    state = boxed_state(side=6, spacing=0.985, speed=0.5, spin=5.0, seed=9)
    middle, _ = advance(state, ContactLaw(), 300)
    assert middle.history_i.size > 0
    assert np.all(middle.history_i < middle.history_j)
    dropped = middle.copy()
    dropped.history_i, dropped.history_j = dropped.history_i[:0], dropped.history_j[:0]
    dropped.history = dropped.history[:0]
    with_history, _ = advance(middle, ContactLaw(), 50)
    without, _ = advance(dropped, ContactLaw(), 50)
    assert not np.allclose(with_history.omega, without.omega)  # the history is used


def test_advance_is_deterministic():
    state = boxed_state(side=8, spacing=0.985, speed=1.0, spin=3.0, seed=10)
    first, contacts_first = advance(state, ContactLaw(), 700)
    second, contacts_second = advance(state, ContactLaw(), 700)
    assert np.array_equal(first.position, second.position)
    assert np.array_equal(first.omega, second.omega)
    assert np.array_equal(contacts_first.normal_force, contacts_second.normal_force)
