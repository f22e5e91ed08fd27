"""The periodic cell (``cell: periodic``): minimum images in the lists, the law and the contacts,
momentum across the boundary, collisions across it equal to collisions inside, the LAMMPS
comparison in a periodic box (opt-in), the protocol's one step, small jammed packings."""

import itertools

import numpy as np
import pytest

from granet.dem import ContactLaw, SimulationError, State, advance, sample_parameters
from granet.dem.geometry import minimum_image
from granet.dem.integrate import STEPPED, permuted
from granet.dem.neighbours import box_array, build_periodic_pairs, spatial_order, wrap_positions
from granet.dem.periodic import PeriodicCell
from granet.dem.protocol import (
    COMPRESS,
    JAMMED,
    RELAX,
    ProtocolRun,
    place_discs,
    simulate_packing,
    start_protocol,
)
from granet.io import load_packing, write_packing
from granet.network.graph import bulk_contacts
from granet.testing import lammps

from .protocols import SERVO

LMP = lammps.find_lmp()
#: the periodic cell under the pressure servo at P* = 100 m g/d (tests/dem/protocols.py)
PERIODIC_SERVO = {**SERVO, "cell": "periodic"}


def _gas(n, half, speed, seed, drift=(0.0, 0.0)):
    """n discs of sample A's sizes placed without overlap (also across the boundary) in the
    periodic square [-half, half]², Gaussian velocities plus ``drift``, random spins."""
    rng = np.random.default_rng(seed)
    radius = rng.choice([0.5, 7.0 / 18.0], n)
    position = place_discs(radius, half, False, rng)
    velocity = rng.normal(0.0, speed, (n, 2)) + np.asarray(drift)
    return State.create(position, radius, velocity=velocity, omega=rng.normal(0.0, 1.0, n))


def _brute_force(position, radius, skin, bounds):
    pairs = set()
    for i, j in itertools.combinations(range(len(radius)), 2):
        gap = minimum_image(position[i] - position[j], np.asarray(bounds))
        if np.hypot(*gap) < radius[i] + radius[j] + skin:
            pairs.add((i, j))
    return pairs


@pytest.mark.parametrize("side", [2.9, 4.1, 17.0])
def test_periodic_pairs_equal_minimum_image_brute_force(side):
    """Every pair within reach by minimum image, once, rows sorted; a side of 2, 3 or many cells
    (2.9 and 4.1 d: fewer than three cells of the reach 1.2 d per side, scanned whole)."""
    rng = np.random.default_rng(3)
    n = max(8, int(side * side))
    bounds = (-0.5 * side, 0.5 * side, -0.3 * side, 0.7 * side)
    position = rng.uniform((bounds[0], bounds[2]), (bounds[1], bounds[3]), (n, 2))
    radius = rng.choice([0.5, 7 / 18], n)
    box = box_array(bounds)
    pair_i, pair_j, row_start, count = build_periodic_pairs(
        position, radius, np.zeros(n, bool), 0.2, 4, box
    )
    found = set(zip(pair_i[:count].tolist(), pair_j[:count].tolist(), strict=True))
    assert found == _brute_force(position, radius, 0.2, bounds)
    assert len(found) == count
    across = [p for p in found if np.any(np.abs(position[p[0]] - position[p[1]]) > 0.5 * side)]
    assert across  # some pairs are found only through the boundary
    for i in range(n):
        row = pair_j[row_start[i] : row_start[i + 1]]
        assert np.all(np.diff(row) > 0)


def test_grains_on_opposite_edges_touch_through_the_boundary():
    bounds = (-5.0, 5.0, -5.0, 5.0)
    # 0.9 d (0.85 d) apart through the right/left (top/bottom) edges, 9.1 d (9.15 d) inside
    position = np.array([[4.6, 0.3], [-4.5, 0.3], [0.0, 4.8], [0.0, -4.35]])
    state = State.create(position, [0.5, 0.5, 0.5, 7 / 18])
    _, contacts = advance(state, ContactLaw(), 0, box=bounds)
    assert [(int(i), int(j)) for i, j in zip(contacts.i, contacts.j, strict=True)] == [
        (0, 1),
        (2, 3),
    ]
    assert contacts.overlap == pytest.approx([1.0 - 0.9, 0.5 + 7 / 18 - 0.85], abs=1e-12)
    # n points from j to i along the minimum image: grain 0 sits just left of grain 1's image
    assert np.allclose(contacts.normal, [[-1.0, 0.0], [0.0, -1.0]], atol=1e-12)
    # they push each other apart through the boundary (Newton's third law)
    assert contacts.grain_force[0, 0] < 0 < contacts.grain_force[1, 0]
    assert contacts.grain_force[2, 1] < 0 < contacts.grain_force[3, 1]
    # without the box they are far apart
    _, open_contacts = advance(state, ContactLaw(), 0)
    assert len(open_contacts) == 0


def _collision(centre, friction, box):
    """Two discs approaching with an offset and spin, their midpoint at ``centre`` (wrapped)."""
    position = np.array([[centre[0] - 0.5, centre[1] - 0.1], [centre[0] + 0.45, centre[1] + 0.1]])
    state = State.create(
        position, [0.5, 7 / 18], velocity=[[1.5, 0.2], [-1.5, -0.2]], omega=[2.0, -1.0]
    )
    law = ContactLaw(friction=friction)
    final, contacts = advance(state, law, 1500, 1e-4, box=box)
    return state, final


@pytest.mark.parametrize("friction", [0.0, 0.5])
def test_collision_across_the_boundary_is_the_collision_inside(friction):
    """The same two-disc collision in the middle of the box and across a corner of it (the
    discs meet through both boundaries at once): the same relative motion to round-off."""
    bounds = (-4.0, 4.0, -4.0, 4.0)
    _, middle = _collision((0.3, -0.2), friction, bounds)
    start, corner = _collision((4.0, 4.0), friction, bounds)
    # the collision happened and is over: the discs separate, rebounded
    assert middle.velocity[0, 0] < 0 < middle.velocity[1, 0]
    # and across the corner it really went through the boundary
    assert np.all(np.abs(corner.position) <= 4.0)
    assert np.abs(corner.position[0] - corner.position[1]).max() > 4.0
    relative = minimum_image(middle.position[0] - middle.position[1], np.asarray(bounds))
    relative_corner = minimum_image(corner.position[0] - corner.position[1], np.asarray(bounds))
    # round-off: each drift x += v dt is rounded to the spacing of doubles near |x| ≈ 4 d,
    # 8.9e-16 d, at most half of it per step over 1500 steps: 6.7e-13 d per disc
    assert np.abs(relative - relative_corner).max() < 2 * 1500 * np.spacing(4.0)
    for name in ("velocity", "omega"):
        assert np.abs(getattr(middle, name) - getattr(corner, name)).max() < 1e-10, name
    if friction:
        assert abs(middle.omega[0] - start.omega[0]) > 0.1  # friction changed the spins


def test_momentum_is_conserved_across_the_boundary():
    """A dense frictional gas drifting at 3 d/τ through a periodic box for 4 τ: every grain
    crosses the boundary (a 15 d box), contacts form across it, the total momentum stays the
    same to round-off."""
    state = _gas(150, 7.5, speed=1.0, seed=4, drift=(3.0, 1.0))
    bounds = (-7.5, 7.5, -7.5, 7.5)
    law = ContactLaw(damping="reduced_mass", limit_damping=False)
    momentum = np.sum(state.mass[:, None] * state.velocity, axis=0)
    final = state
    crossed = np.zeros(state.n, bool)
    across = 0
    for _ in range(8):  # 8 × 5000 steps: check the wrapping on the way
        before = final.position
        final, contacts = advance(final, law, 5000, 1e-4, box=bounds)
        crossed |= np.any(np.abs(final.position - before) > 7.5, axis=1)
        branch = np.abs(final.position[contacts.i] - final.position[contacts.j])
        across += int(np.sum(np.any(branch > 7.5, axis=1)))
        assert np.all(np.abs(final.position) <= 7.5)  # centres wrapped into the box
    assert crossed.mean() > 0.5 and across > 0
    after = np.sum(final.mass[:, None] * final.velocity, axis=0)
    assert np.abs(after - momentum).max() < 1e-10 * np.abs(momentum).max()
    assert np.abs(final.velocity - state.velocity).max() > 0.5  # the grains did collide


def test_box_too_small_for_the_minimum_image_is_refused():
    state = State.create([[0.0, 0.0], [1.1, 0.0]], 0.5)
    with pytest.raises(ValueError, match="neighbour reach"):
        advance(state, ContactLaw(), 10, box=(-1.2, 1.2, -1.2, 1.2))
    with pytest.raises(ValueError, match="too few"):
        start_protocol(sample_parameters("A", {"cell": "periodic"}), 4, 0)
    with pytest.raises(ValueError, match="wall_motion"):
        sample_parameters("A", {**PERIODIC_SERVO, "wall_motion": "independent"})


# --- against LAMMPS in a periodic box ---------------------------------------------------------


@pytest.fixture(scope="module")
def periodic_packing():
    if LMP is None:
        pytest.skip("LAMMPS not installed or not runnable (pip install '.[bench]')")
    packing = lammps.dense_packing(512, seed=1, periodic=True)
    assert packing.box is not None and not packing.fixed.any()
    return lammps.stir(packing, speed=0.1, seed=1)


@pytest.mark.lammps
@pytest.mark.skipif(LMP is None, reason="LAMMPS not installed or not runnable")
@pytest.mark.parametrize("friction", [0.0, 0.5])
def test_periodic_dense_packing_agrees_with_lammps(periodic_packing, friction):
    law = lammps.GranularLaw(friction=friction)
    reference = lammps.run_lammps(periodic_packing, law, 1000, time_step=1e-4, lmp=LMP)
    expected = reference.system(periodic_packing)
    final, _, contacts = lammps.advance_granet(periodic_packing, law, 1000)
    length = periodic_packing.box[1] - periodic_packing.box[0]
    branch = np.abs(final.position[contacts.i] - final.position[contacts.j])
    assert np.sum(np.any(branch > 0.5 * length, axis=1)) > 10  # contacts across the boundary
    assert np.abs(lammps.position_difference(expected, periodic_packing)).max() > 1e-3
    dx = np.abs(lammps.position_difference(expected, final)).max()
    assert dx < 1e-10, f"max |dx| = {dx:.3g} d"
    assert np.abs(expected.velocity - final.velocity).max() < 1e-8
    assert np.abs(expected.omega - final.omega).max() < 1e-7


@pytest.mark.lammps
@pytest.mark.skipif(LMP is None, reason="LAMMPS not installed or not runnable")
def test_the_periodic_comparison_sees_the_boundary(periodic_packing):
    """The same packing advanced without its box (grains at the edges lose their contacts
    across it) differs from LAMMPS far above round-off: the comparison above can fail."""
    law = lammps.GranularLaw()
    reference = lammps.run_lammps(periodic_packing, law, 1000, time_step=1e-4, lmp=LMP)
    state, _ = advance(lammps.granet_state(periodic_packing), lammps.granet_law(law), 1000)
    difference = lammps.position_difference(reference.system(periodic_packing), state)
    assert np.abs(difference).max() > 1e-6


# --- the protocol -------------------------------------------------------------------------------


def test_protocol_with_the_box_held_is_advance():
    """The periodic protocol runs the step of advance: from a state under the box servo,
    ``ProtocolRun(..., PeriodicCell(bounds, ...), hold=True)`` and ``advance(..., box=bounds)``
    give the same bits."""
    params = sample_parameters("A", {**PERIODIC_SERVO, "kinetic_energy_tolerance": 1e-12})
    run = start_protocol(params, 96, seed=2)
    while not run.servo:
        status, _ = run.run(500)
        assert status == STEPPED and run.steps < 100_000
    assert run.run(1500)[0] == STEPPED and run.phase in (COMPRESS, RELAX)
    state, bounds, rate = run.state(), run.cell.bounds(), run.cell.rate[0]
    assert state.history_i.size > 0  # sticking contacts carry springs
    # advance numbers its grains along its cell grid: start from that order
    order = spatial_order(state.position, 2.0 * state.radius.max() + params.neighbour_skin)
    state = permuted(state, order)
    assert np.array_equal(spatial_order(state.position, 1.2), np.arange(state.n))
    held = ProtocolRun(params, state, PeriodicCell(bounds, rate), control=run.control(), hold=True)
    assert held.run(1230)[0] == STEPPED
    law = ContactLaw.from_parameters(params)
    expected, _ = advance(state, law, 1230, params.time_step, box=bounds)
    got = held.state()
    wrap_positions(got.position, box_array(bounds))
    assert np.abs(got.position - state.position).max() > 1e-6  # the grains moved
    for name in ("position", "velocity", "omega", "history_i", "history_j", "history"):
        assert np.array_equal(getattr(got, name), getattr(expected, name)), name
    # and with the servo on, the box moves: the trajectories part
    driven = ProtocolRun(params, state, PeriodicCell(bounds, rate), control=run.control())
    assert driven.run(1230)[0] == STEPPED
    assert not np.array_equal(driven.cell.bounds(), bounds)


def _net_forces(packing):
    position = packing.position.values
    ci, cj = packing.contact_i.values, packing.contact_j.values
    branch = minimum_image(position[ci] - position[cj], packing.periodic_box.values)
    normal = branch / np.linalg.norm(branch, axis=1)[:, None]
    tangent = np.stack([-normal[:, 1], normal[:, 0]], axis=1)
    pair = (
        packing.normal_force.values[:, None] * normal
        + packing.tangential_force.values[:, None] * tangent
    )
    net = np.zeros_like(position)
    np.add.at(net, ci, pair)
    np.add.at(net, cj, -pair)
    return net


@pytest.fixture(scope="module")
def periodic_a():
    params = sample_parameters("A", PERIODIC_SERVO)
    return params, simulate_packing(params, 192, seed=0)


def test_small_periodic_packing_is_jammed_at_the_target(periodic_a, tmp_path):
    """Under the servo: the virial pressure at the target, force balance, every grain bulk."""
    params, packing = periodic_a
    attrs = packing.attrs
    n = packing.sizes["grain"]
    assert n == 192 and attrs["n_bulk"] == 192 and attrs["n_wall"] == 0
    assert not np.any(packing.wall.values)  # every grain is a bulk grain
    box = packing.periodic_box.values
    assert box[1] - box[0] == pytest.approx(box[3] - box[2])  # the box stayed square
    position = packing.position.values
    assert np.all((position >= box[[0, 2]]) & (position <= box[[1, 3]]))
    # at the target pressure, still: the stopping criterion, and the virial of the file's contacts
    assert attrs["pressure"] == pytest.approx(params.pressure, rel=params.pressure_tolerance)
    assert attrs["virial_pressure"] == pytest.approx(attrs["pressure"], rel=1e-9)
    assert attrs["kinetic_energy_per_grain"] < params.kinetic_energy_tolerance
    assert attrs["kinetic_pressure"] < 1e-4 * params.pressure
    # force balance on every grain held by two contacts or more
    ci, cj = packing.contact_i.values, packing.contact_j.values
    degree = np.bincount(ci, minlength=n) + np.bincount(cj, minlength=n)
    net = np.linalg.norm(_net_forces(packing), axis=1)
    mean_force = packing.normal_force.values.mean()
    assert net[degree >= 2].max() < 0.02 * mean_force
    assert np.sum(degree == 1) <= 3
    assert 2.9 < degree[degree >= 2].mean() < 4.0
    assert 0.75 < attrs["packing_fraction"] < 0.87
    assert 5e-4 < attrs["mean_overlap"] < 2e-3
    # contacts through the boundary are listed like the others
    branch = np.abs(position[ci] - position[cj])
    assert np.any(branch > 0.5 * (box[1] - box[0]))
    # the file: written, read back, the box seen by the network analysis
    loaded = load_packing(write_packing(packing, tmp_path / "periodic.nc"))
    contacts = bulk_contacts(loaded)
    assert np.array_equal(contacts.box, box)
    assert len(contacts.first) == packing.sizes["contact"]


def test_periodic_protocol_is_deterministic_and_the_gas_is_the_square_cells():
    params = sample_parameters("A", {**PERIODIC_SERVO, "kinetic_energy_tolerance": 1e-4})
    first = simulate_packing(params, 64, seed=3)
    second = simulate_packing(params, 64, seed=3)
    for name in first.data_vars:
        assert np.array_equal(first[name].values, second[name].values), name
    other = simulate_packing(params, 64, seed=4)
    assert not np.array_equal(first.position.values, other.position.values)
    # the same random gas as the square cell's for the same seed
    square = sample_parameters("A", SERVO)
    walled = start_protocol(square, 64, 3)
    periodic = start_protocol(params, 64, 3)
    assert np.array_equal(walled.grains.position[:64], periodic.grains.position)
    assert np.array_equal(walled.grains.velocity[:64], periodic.grains.velocity)


def test_threshold_rule_stops_the_box_at_the_first_check_past_the_target():
    """The paper's rule at the calibrated defaults (P* = 3000 m g/d): the box shrinks until the
    first check whose virial pressure reaches P*, then never moves again; the packing relaxes
    jammed and force-balanced in it."""
    # a tolerance below the default's 9e-3, so that the packing relaxes a while in the box
    params = sample_parameters("A", {"cell": "periodic", "kinetic_energy_tolerance": 1e-4})
    assert params.stopping == "threshold"
    run = start_protocol(params, 128, seed=1)
    while not run.stopped:
        below, bounds = run.pressure, run.cell.bounds()
        status, _ = run.run(params.check_interval)
        assert status == STEPPED
    # it had not stopped one check earlier, and the box moved during the last check interval
    assert below < params.pressure <= run.pressure
    assert not np.array_equal(run.cell.bounds(), bounds)
    # at most one check late: the pressure rose by less than E ε̇ · check_interval · dt
    rise = 1.0e5 * params.strain_rate * params.check_interval * params.time_step
    assert run.pressure < params.pressure + rise
    stopped = run.cell.bounds()
    while True:
        status, _ = run.run(1000)
        assert status in (STEPPED, JAMMED)
        assert np.array_equal(run.cell.bounds(), stopped)  # the box never moves again
        if status == JAMMED:
            break
    assert run.energy < params.kinetic_energy_tolerance


def test_threshold_rule_gives_a_jammed_force_balanced_packing():
    params = sample_parameters("A", {"cell": "periodic"})  # the calibrated default rule
    packing = simulate_packing(params, 128, seed=0)
    attrs = packing.attrs
    assert attrs["stopping"] == "threshold"
    assert attrs["steps_servo"] == 0 and attrs["steps_compress"] > 0
    assert attrs["kinetic_energy_per_grain"] < params.kinetic_energy_tolerance
    assert not np.any(packing.wall.values)
    n = packing.sizes["grain"]
    ci, cj = packing.contact_i.values, packing.contact_j.values
    degree = np.bincount(ci, minlength=n) + np.bincount(cj, minlength=n)
    net = np.linalg.norm(_net_forces(packing), axis=1)
    assert net[degree >= 2].max() < 0.02 * packing.normal_force.values.mean()
    # the grains carry about the target: the box stopped there and the packing stayed jammed
    assert attrs["virial_pressure"] == pytest.approx(params.pressure, rel=0.25)


def test_step_budget_exhausted_is_an_error():
    params = sample_parameters("A", {**PERIODIC_SERVO, "max_steps": 3000})
    with pytest.raises(SimulationError, match="max_steps"):
        simulate_packing(params, 64, seed=0)
