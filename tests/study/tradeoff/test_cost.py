"""granet.study.tradeoff.cost: the cost estimate of a design, in closed form."""

from __future__ import annotations

import netCDF4
import pytest

from granet.study.tradeoff.cost import estimate_cost, paper_costs, point_priority, step_ratio
from granet.study.tradeoff.design import expand_grid

from .support import grid, study


def test_paper_costs_are_seed_means_of_the_packing_attributes(tmp_path):
    for sample, n, seed, cpu, steps in [("A", 64, 0, 1.0, 100), ("A", 64, 1, 3.0, 300),
                                        ("C", 128, 0, 5.0, 700)]:  # fmt: skip
        folder = tmp_path / sample / f"N{n}"
        folder.mkdir(parents=True, exist_ok=True)
        with netCDF4.Dataset(folder / f"seed{seed}.nc", "w") as handle:
            handle.setncattr("cpu_seconds", cpu)
            handle.setncattr("steps", steps)
    costs = paper_costs(tmp_path)
    assert costs[("A", 64)] == {"cpu_seconds": 2.0, "steps": 200.0, "packings": 2.0}
    assert costs[("C", 128)]["cpu_seconds"] == 5.0
    with pytest.raises(FileNotFoundError, match="no packings"):
        paper_costs(tmp_path / "A")


def test_step_ratio_combines_measured_knobs():
    measured = [
        ({"time_step": 5e-5}, 2.0),
        ({"kinetic_energy_tolerance": 1e-6}, 1.2),
        ({"time_step": 2e-4, "wall_speed": 5.0}, 0.3),
        ({"wall_speed": 5.0}, 0.6),
    ]
    assert step_ratio({}, measured) == (1.0, "paper")
    assert step_ratio({"time_step": 2e-4, "wall_speed": 5.0}, measured) == (0.3, "measured")
    ratio, note = step_ratio({"time_step": 5e-5, "kinetic_energy_tolerance": 1e-6}, measured)
    assert ratio == pytest.approx(2.4) and "time_step measured" in note
    # a value not measured takes the nearest measured one (in log); an unmeasured knob 1
    ratio, note = step_ratio({"kinetic_energy_tolerance": 1e-7, "check_interval": 200}, measured)
    assert ratio == pytest.approx(1.2)
    assert "1e-07 as 1e-06" in note and "check_interval not measured: 1" in note
    # a time step never measured: steps scale as 1/dt when paper's time step is known
    ratio, note = step_ratio({"time_step": 2e-4}, [], {"time_step": 1e-4})
    assert ratio == pytest.approx(0.5) and note == "time_step as 1/dt"
    assert step_ratio({"time_step": 2e-4}, [])[0] == 1.0


def test_estimate_in_closed_form():
    config = grid(cases={"A": [64], "C": [128]}, seeds=4, vary={"time_step": [5e-5]})
    design = expand_grid(config, study())
    costs = {("A", 64): {"cpu_seconds": 1.0}, ("C", 128): {"cpu_seconds": 3.0}}
    estimate = estimate_cost(design, costs, [({"time_step": 5e-5}, 2.0)], cores=2,
                             analysis_per_grain=0.01, job_seconds=5.0,
                             study_packings=False)  # fmt: skip
    # paper: 4 (1 + 0.64) + 5 and 4 (3 + 1.28) + 5; the time step: ratio 2
    points = {
        ("paper", "A", 64): 4 * (1.0 + 0.64) + 5,
        ("paper", "C", 128): 4 * (3.0 + 1.28) + 5,
        ("time_step-5e-05", "A", 64): 4 * (2.0 + 0.64) + 5,
        ("time_step-5e-05", "C", 128): 4 * (6.0 + 1.28) + 5,
    }
    assert estimate.points == pytest.approx(points)
    total = sum(points.values())
    assert estimate.total_cpu == pytest.approx(total)
    assert estimate.wall_low == pytest.approx(total / 2)
    assert estimate.wall_high == pytest.approx(total / 2 + 0.5 * max(points.values()))
    assert [r["packings"] for r in estimate.rows] == [8, 8]
    # with the study's packings there, paper's points are their analysis only
    reused = estimate_cost(design, costs, [({"time_step": 5e-5}, 2.0)], cores=2,
                           analysis_per_grain=0.01, job_seconds=5.0)  # fmt: skip
    assert reused.points[("paper", "A", 64)] == pytest.approx(4 * 0.64 + 5)
    assert reused.points[("time_step-5e-05", "C", 128)] == pytest.approx(
        points[("time_step-5e-05", "C", 128)]
    )
    with pytest.raises(KeyError, match="C at N = 128"):
        estimate_cost(design, {("A", 64): {"cpu_seconds": 1.0}}, [])


def test_point_priority_puts_the_longest_points_first():
    # work = seeds x (N/512)^1.5 x dt_paper/dt: the reference (half the time step) at 2 of the
    # grid's 4 seeds equals paper at 4; 8x the grains costs 8^1.5 = 22.6x
    config = grid(
        cases={"A": [64, 512]},
        seeds=4,
        reference="accurate",
        settings={"accurate": {"overrides": {"time_step": 5.0e-5}, "seeds": 2}},
        vary={"time_step": [2.0e-4]},
    )
    design = expand_grid(config, study())
    priority = {(s, n): point_priority(design, s, "A", n, True) for s, _, n in design.points()}
    assert priority[("paper", 512)] == 40 and priority[("accurate", 512)] == 40
    assert priority[("time_step-0.0002", 512)] == 20
    assert priority[("paper", 64)] == round(40 / 8**1.5)
    assert priority[("paper", 512)] > priority[("paper", 64)]
    # a point that only analyses the study's packings goes last
    assert point_priority(design, "paper", "A", 512, False) == 0
