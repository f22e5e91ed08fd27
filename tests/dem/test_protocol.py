"""granet.dem.protocol: small jammed packings, the file format, extremes, determinism."""

import numpy as np
import pytest

from granet.dem import SimulationError, sample_parameters
from granet.dem.protocol import PlacementError, simulate_packing
from granet.io import load_packing, write_packing

from .protocols import SERVO


def _net_forces(packing):
    position = packing.position.values
    ci, cj = packing.contact_i.values, packing.contact_j.values
    branch = position[ci] - position[cj]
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


def _degrees(packing):
    n = packing.sizes["grain"]
    ci, cj = packing.contact_i.values, packing.contact_j.values
    return np.bincount(ci, minlength=n) + np.bincount(cj, minlength=n)


@pytest.fixture(scope="module")
def packing_a():
    params = sample_parameters("A", SERVO)
    return params, simulate_packing(params, 128, seed=0)


def test_small_packing_is_jammed(packing_a):
    params, packing = packing_a
    bulk = packing.wall.values == 0
    assert bulk.sum() == 128 and packing.attrs["n_bulk"] == 128
    mean_force = packing.normal_force.values.mean()
    # force balance: the net contact force on every bulk grain held by two contacts or more is
    # small against <F> (a rattler touching one grain is, at that moment, bouncing off it)
    degree = _degrees(packing)[bulk]
    net = np.linalg.norm(_net_forces(packing)[bulk], axis=1)
    assert net[degree >= 2].max() < 0.02 * mean_force
    assert np.sum(degree == 1) <= 3
    # the wall pressure is at the target, within the stated tolerance
    assert packing.attrs["wall_pressure"] == pytest.approx(
        params.pressure, rel=params.pressure_tolerance
    )
    # frictional jamming: between the isostatic 3 (μ → ∞) and 4 (μ = 0) contacts per grain
    assert 2.9 < degree[degree >= 2].mean() < 4.0
    assert packing.attrs["kinetic_energy_per_grain"] < params.kinetic_energy_tolerance
    assert 0.70 < packing.attrs["packing_fraction"] < 0.87
    # the default target gives a mean overlap of order 1e-3 d
    assert 5e-4 < packing.attrs["mean_overlap"] < 2e-3
    assert np.all(
        np.abs(packing.tangential_force.values) <= 0.5 * packing.normal_force.values + 1e-9
    )


def test_packing_file_round_trip(packing_a, tmp_path):
    params, packing = packing_a
    path = write_packing(packing, tmp_path / "packing.nc")
    loaded = load_packing(path)
    for name in ("position", "velocity", "omega", "radius", "mass", "wall", "contact_i"):
        assert np.array_equal(loaded[name].values, packing[name].values)
    wall = packing.wall.values
    ci, cj = packing.contact_i.values, packing.contact_j.values
    assert np.all(ci < cj) and np.all(packing.overlap.values > 0)
    assert np.any((wall[ci] == 0) & (wall[cj] == 1))  # bulk-wall contacts are listed
    assert not np.any((wall[ci] == 1) & (wall[cj] == 1))  # wall-wall pairs are not
    for key in ("seed", "granet_version", "git_commit", "packing_fraction", "wall_pressure",
                "kinetic_energy_per_grain", "steps", "wall_seconds", "mean_overlap",
                *params.to_attrs()):  # fmt: skip
        assert key in loaded.attrs, key


def test_circular_cell():
    params = sample_parameters("E")
    packing = simulate_packing(params, 64, seed=1)
    wall = packing.wall.values == 1
    centre = packing.position.values[~wall].mean(axis=0)
    ring = np.linalg.norm(packing.position.values[wall] - centre, axis=1)
    assert ring.std() < 0.05 * ring.mean()  # the walls are a ring
    assert packing.attrs["wall_pressure"] == pytest.approx(params.pressure, rel=0.02)


def test_same_seed_same_arrays_other_seed_other_packing():
    params = sample_parameters("A", {"kinetic_energy_tolerance": 1e-4})
    first = simulate_packing(params, 48, seed=3)
    second = simulate_packing(params, 48, seed=3)
    other = simulate_packing(params, 48, seed=4)
    for name in first.data_vars:
        assert np.array_equal(first[name].values, second[name].values), name
    assert first.sizes["contact"] != other.sizes["contact"] or not np.array_equal(
        first.position.values, other.position.values
    )


@pytest.mark.parametrize(
    ("overrides", "n"),
    [
        ({"friction": 0.0}, 48),
        ({"friction": 10.0}, 48),
        ({}, 8),
        ({"cell": "circle"}, 8),
        ({"pressure_factor": 10.0}, 48),
        ({"normal_stiffness": 1.0e6}, 48),
        ({"wall_speed": 5.0, "wall_speed_far": 50.0}, 48),
        ({"time_step": 2.0e-4}, 48),  # just below the stability limit 2.02e-4
        ({"friction": 0.0, "time_step": 1.0e-3}, 48),  # limit without friction: 1.04e-3
        ({"kinetic_energy_tolerance": 1e-8}, 48),
    ],
)
def test_extremes_give_valid_packings(overrides, n, tmp_path):
    params = sample_parameters("A", {**SERVO, **overrides})
    packing = simulate_packing(params, n, seed=0)
    loaded = load_packing(write_packing(packing, tmp_path / "p.nc"))  # finite, valid
    assert loaded.attrs["wall_pressure"] == pytest.approx(params.pressure, rel=0.02)
    expected = params.pressure / params.normal_stiffness  # overlap scales as P / k_n
    assert 0.3 < loaded.attrs["mean_overlap"] / expected < 3.0
    if params.friction == 0:
        assert np.all(loaded.omega.values == 0)
        assert np.all(loaded.tangential_force.values == 0)


def test_impossible_placement_is_a_clear_error():
    params = sample_parameters("A", {"initial_packing_fraction": 0.75})
    with pytest.raises(PlacementError, match="cannot place 200 discs without overlap"):
        simulate_packing(params, 200, seed=0)


def test_unstable_time_step_is_refused_before_running():
    params = sample_parameters("A", {"time_step": 5e-3})
    with pytest.raises(SimulationError, match="stability limit"):
        simulate_packing(params, 1000, seed=0)


def test_step_budget_exhausted_is_an_error():
    params = sample_parameters("A", {"max_steps": 1000})
    with pytest.raises(SimulationError, match="max_steps = 1000"):
        simulate_packing(params, 32, seed=0)


def test_bad_grain_count():
    with pytest.raises(ValueError, match="positive integer"):
        simulate_packing(sample_parameters("A"), 0, seed=0)


def test_heated_relaxation_stops_with_a_clear_error():
    """dt = 4e-4 is past the dashpot limit: the packing never cools; the run says so."""
    params = sample_parameters("A", {**SERVO, "time_step": 4e-4, "stability_fraction": 1.0})
    with pytest.raises(SimulationError, match=r"relaxation stalled at step \d+ .*lower time_step"):
        simulate_packing(params, 48, seed=0, stall_steps=20000)
