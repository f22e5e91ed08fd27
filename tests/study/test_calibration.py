"""The protocol calibration: the design over (P*, u), the rule's choice, and a real tiny run."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from granet.dem import SimulationParameters, sample_parameters
from granet.study.calibration import (
    CalibrationConfigError,
    calibration_design,
    default_point,
    pareto_front,
    ranking,
    wall_speed,
)
from granet.study.calibration.choice import cheapest_within, convergence, slower_point
from granet.study.calibration.measure import score, wall_measures
from granet.study.tradeoff.measure import HEADLINES

from .support import ROOT, copy_workflow, snakemake

SHIPPED = ROOT / "config" / "calibration.yaml"


@pytest.fixture(scope="module")
def study_config():
    return yaml.safe_load((ROOT / "config.yaml").read_text())


@pytest.fixture(scope="module")
def shipped():
    return yaml.safe_load(SHIPPED.read_text())


def test_wall_speed_is_the_inverse_of_the_quasi_static_number():
    params = sample_parameters("A")
    for number in (0.005, 0.05, 0.3):
        speed = wall_speed(params, number)
        assert params.replace(wall_speed=speed).quasi_static_number == pytest.approx(number)
    # v = u P d / sqrt(k_n m): linear in P, so sample D (1.5 P*) moves 1.5 times as fast
    d = sample_parameters("D")
    assert wall_speed(d, 0.01) == pytest.approx(1.5 * wall_speed(params, 0.01))
    # the study's default walls are at u = 0.05 sqrt(1e5) / 3000
    assert params.quasi_static_number == pytest.approx(0.05 * math.sqrt(1e5) / 3000)


def test_the_shipped_design(shipped, study_config):
    design = calibration_design(shipped, study_config)
    grid = [s for s in design.settings if s.role == "grid"]
    assert len(grid) == len(shipped["pressures"]) * len(shipped["quasi_static"]) == 16
    assert design.scan_cases == (("A", 1024),)
    assert design.seeds == tuple(range(10))
    for setting in grid:
        params = design.parameters(setting.name, "A")
        assert params.stopping == "threshold" and params.time_step == 2e-4
        assert params.target_pressure == setting.pressure
        assert params.quasi_static_number == pytest.approx(setting.quasi_static)
        # the relaxation tolerance follows the elastic energy of a contact, (P*)^2
        assert params.kinetic_energy_tolerance == pytest.approx(
            9e-3 * (setting.pressure / 3000) ** 2
        )
    # the study's thresholds: the claims are read on the report's own grid
    assert 0.0 in design.thresholds and 1.2 in design.thresholds and len(design.thresholds) > 60


def test_runner_up_and_time_step_check_add_settings(shipped, study_config):
    config = dict(
        shipped,
        runner_up={"pressure": 300.0, "quasi_static": 0.01, "cases": [["A", 2048], ["C", 2048]]},
        time_step_check={"pressure": 300.0, "quasi_static": 0.01, "time_step": 1e-4},
    )
    design = calibration_design(config, study_config)
    runner = design.grid_setting(300.0, 0.01)
    assert runner.cases == (("A", 1024), ("A", 2048), ("C", 2048))
    check = [s for s in design.settings if s.role == "time_step_check"]
    assert [s.name for s in check] == ["P300_u0.01_dt0.0001"]
    assert design.parameters(check[0].name, "A").time_step == 1e-4
    c = design.parameters(runner.name, "C")
    assert c.friction == 0.25 and c.quasi_static_number == pytest.approx(0.01)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        ({"pressures": []}, "pressures"),
        ({"pressures": [100.0, 100.0]}, "pressures"),
        ({"quasi_static": [0.01, -1.0]}, "quasi_static"),
        ({"cases": [["A"]]}, "cases"),
        ({"seeds": 1}, "seeds"),
        ({"wall_speed": 1.0}, "unknown keys"),
        ({"runner_up": {"pressure": 7.0, "quasi_static": 0.01, "cases": [["A", 64]]}}, "runner_up"),
        ({"time_step_check": {"pressure": 300.0}}, "time_step_check"),
        ({"overrides": {"time_step": 1.0}}, "setting P100_u0.005"),
    ],
)
def test_bad_configs_name_the_key(shipped, study_config, change, key):
    with pytest.raises(CalibrationConfigError, match=key):
        calibration_design({**shipped, **change}, study_config)


def _fake(scores, cpu, jammed=None, headline_shift=None):
    """A calibration dataset with given scores and costs on a 2 x 3 grid, 10 seeds."""
    pressures, numbers = [300.0, 3000.0], [0.005, 0.01, 0.05]
    rng = np.random.default_rng(1)
    shape = (2, 3, 1, 10)
    data = {
        "score": (("pressure", "quasi_static"), np.asarray(scores, dtype=float)),
        "claims_available": (("pressure", "quasi_static"), np.full((2, 3), 15)),
        "cpu_per_packing": (("pressure", "quasi_static"), np.asarray(cpu, dtype=float)),
        "jammed": (("pressure", "quasi_static", "case", "seed"), np.ones(shape)),
    }
    if jammed is not None:
        data["jammed"][1][jammed] = 0.0
    for name in HEADLINES:
        values = 1.0 + 0.01 * rng.standard_normal(shape)
        if headline_shift is not None and name == headline_shift[0]:
            values[headline_shift[1]] += 1.0
        data[name] = (("pressure", "quasi_static", "case", "seed"), values)
    return xr.Dataset(
        data,
        coords={"pressure": pressures, "quasi_static": numbers, "case": ["A/1024"],
                "seed": np.arange(10)},
    )  # fmt: skip


def test_the_rule_ranks_by_score_then_cost_and_skips_unjammed_points():
    ds = _fake([[5, 7, 7], [6, 8, 4]], [[30, 15, 5], [4, 2, 1]], jammed=(1, 1, 0, 3))
    order = ranking(ds)
    # P* = 3000, u = 0.01 has the best score but a seed that did not jam
    assert not order[-1].eligible and (order[-1].pressure, order[-1].quasi_static) == (3000, 0.01)
    # score 7 twice: the cheaper (u = 0.05, 5 s) first
    assert [(p.pressure, p.quasi_static) for p in order[:2]] == [(300, 0.05), (300, 0.01)]
    # within one statement of the best eligible (7): the score-6 point at 4 s
    best = cheapest_within(ds)
    assert (best.pressure, best.quasi_static, best.score) == (3000, 0.005, 6)


def test_the_pareto_front_and_cheapest_within_one():
    ds = _fake([[5, 7, 7], [6, 8, 4]], [[30, 15, 5], [4, 2, 1]])
    front = pareto_front(ds)
    assert [(p.pressure, p.quasi_static) for p in front] == [(3000, 0.05), (3000, 0.01)]
    best = cheapest_within(ds)
    assert (best.pressure, best.quasi_static, best.score) == (3000, 0.01, 8)
    assert cheapest_within(ds, statements=4).cpu == 1.0


def test_convergence_moves_the_default_to_slower_walls_when_a_headline_moves():
    quiet = _fake([[5, 9, 7], [6, 8, 4]], [[30, 15, 5], [4, 2, 1]])
    assert slower_point(quiet, 0.05) == 0.01 and slower_point(quiet, 0.005) is None
    pressure, number, how = default_point(quiet)
    assert (pressure, number) == (300, 0.01) and "moves no headline" in how
    # the winner's slower neighbour (u = 0.005) differs in the mean degree by 1 (100 SEM)
    moved = _fake([[5, 9, 7], [6, 8, 4]], [[30, 15, 5], [4, 2, 1]],
                  headline_shift=("mean_degree", (0, 0)))  # fmt: skip
    rows = convergence(moved, 300.0, 0.01)
    assert [r["quantity"] for r in rows if not r["converged"]] == ["mean_degree"]
    pressure, number, how = default_point(moved)
    assert (pressure, number) == (300, 0.005) and "mean_degree" in how
    at_smallest = _fake([[9, 5, 7], [6, 8, 4]], [[30, 15, 5], [4, 2, 1]])
    assert "not made" in default_point(at_smallest)[2]


def test_score_counts_partly_as_half():
    assert score(np.array([2, 2, 1, 0, -1, -1])) == {"score": 2.5, "available": 4}


def test_wall_measures_find_the_walls_and_corners(tmp_path):
    from granet.dem.protocol import simulate_packing

    packing = simulate_packing(SimulationParameters(time_step=2e-4), 256, seed=0)
    found = wall_measures(packing, np.arange(0, 3.01, 0.05))
    # a square cell of 256 grains, 12 d wide: a good part of the grains lie near the walls
    assert 0.2 < found["grain_near_wall"] < 0.8
    assert 0.0 < found["grain_near_corner"] < found["grain_near_wall"]
    for f in ("1", "2"):
        assert 0.0 <= found[f"node_near_corner_f{f}"] <= 1.0
        assert 0.0 <= found[f"node_near_wall_f{f}"] <= 1.0
    assert np.isfinite(found["interior_node_fraction_slope_1_2"])
    ring = simulate_packing(sample_parameters("E").replace(time_step=2e-4), 256, seed=0)
    assert math.isnan(wall_measures(ring, [0.0, 1.0])["grain_near_corner"])


TINY = {
    "cases": [["A", 64]],
    "seeds": 2,
    "pressures": [300.0, 3000.0],
    "quasi_static": [0.02, 0.05],
    "overrides": {"time_step": 2.0e-4},
    "runner_up": {"pressure": 3000.0, "quasi_static": 0.05, "cases": [["A", 64], ["E", 128]]},
    "time_step_check": {"pressure": 3000.0, "quasi_static": 0.05, "time_step": 1.0e-4},
}


@pytest.mark.slow
def test_the_workflow_runs_the_scan_end_to_end(tmp_path):
    configs = {"config/calibration.yaml": TINY, "config/test.yaml": ROOT / "config/test.yaml"}
    workdir = copy_workflow(tmp_path / "run", configs)
    code, output = snakemake(
        workdir, "calibration", "--cores", "2", "--configfile", "config/test.yaml",
        timeout=900,
    )  # fmt: skip
    assert code == 0, output[-3000:]
    results = workdir / "results" / "test"
    ds = xr.load_dataset(results / "calibration.nc")
    assert ds.sizes["pressure"] == 2 and ds.sizes["quasi_static"] == 2
    assert ds.sizes["claim"] == 21 and (ds["claims_available"] > 5).all()
    # the wall speed of every point is the one its u gives
    for p in ds["pressure"].values:
        for u in ds["quasi_static"].values:
            speed = ds["wall_speed"].sel(pressure=p, quasi_static=u).values
            expected = wall_speed(sample_parameters("A").replace(target_pressure=float(p)), u)
            assert np.allclose(speed, expected)
    assert "runner_up_claim_overall" in ds and "mean_degree_time_step_check" in ds
    packing = xr.load_dataset(next((results / "calibration" / "packings").rglob("seed0.nc")))
    assert {"target_pressure", "quasi_static_number", "wall_speed"} <= set(packing.attrs)
    doc = (results / "calibration.md").read_text()
    assert "**Winner**" in doc and "Pareto front" in doc and "Local slope" in doc
    assert (results / "figures" / "calibration.png").stat().st_size > 10_000
    assert Path(results / "calibration.md").exists()
