"""granet.study.tradeoff.gather: gathering points over cases, biases in users' units, the
contract verdict, costs."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granet.study.statistics import student_t_quantile
from granet.study.tradeoff.design import expand_grid
from granet.study.tradeoff.gather import family_confidence, gather
from granet.study.tradeoff.measure import HEADLINES, QUANTITIES

from .conftest import SD
from .support import grid, study, synthetic_point


def _cell(ds, setting, case):
    return list(ds["setting"].values).index(setting), list(ds["case"].values).index(case)


def test_the_dataset_spans_settings_and_cases(synthetic_trade):
    ds = synthetic_trade
    assert list(ds["case"].values) == ["A/64", "C/64"]
    assert list(ds["sample"].values) == ["A", "C"] and list(ds["N"].values) == [64, 64]
    assert ds["setting"].values[0] == "accurate" and ds["kind"].values[0] == "reference"
    i, j = _cell(ds, "fast_fix", "A/64")
    assert ds["run"].values[i, j] == 0 and np.isnan(ds["mean_degree_bias"].values[i, j])
    assert ds["preset"].values[i] == "fast" and ds["kind"].values[i] == "fix"


def test_bias_interval_and_seed_sd_units_in_closed_form(synthetic_trade):
    # every point: q(s) = base + shift + 0.01 (s - 2), s = 0..4: SD = 0.01 sqrt(2.5) for every
    # setting, so sigma_b = sqrt(2) SD / sqrt(5), Welch nu = 2 (5 - 1) = 8, and the bias of a
    # point shifted by k SD is k SD, i.e. k seed SDs of the reference
    ds = synthetic_trade
    sigma = math.sqrt(2.0) * SD / math.sqrt(5.0)
    half = student_t_quantile(0.975, 8.0) * sigma
    for setting, case, shift in [("paper", "A/64", 0.1), ("fast", "C/64", 3.0),
                                 ("wall_speed-5", "A/64", -4.0)]:  # fmt: skip
        i, j = _cell(ds, setting, case)
        for q in QUANTITIES:
            assert ds[f"{q}_bias"].values[i, j] == pytest.approx(shift * SD, abs=1e-12)
            assert ds[f"{q}_sd"].values[i, j] == pytest.approx(SD, rel=1e-9)
            assert ds[f"{q}_bias_sigma"].values[i, j] == pytest.approx(sigma, rel=1e-9)
            assert ds[f"{q}_bias_dof"].values[i, j] == pytest.approx(8.0, rel=1e-9)
            assert ds[f"{q}_bias_low"].values[i, j] == pytest.approx(shift * SD - half, rel=1e-6)
            assert ds[f"{q}_bias_high"].values[i, j] == pytest.approx(shift * SD + half, rel=1e-6)
            assert ds[f"{q}_bias_sd"].values[i, j] == pytest.approx(shift, rel=1e-6)
            assert ds[f"{q}_resolved"].values[i, j] == (abs(shift * SD) > half)


def test_the_contract_verdict(synthetic_trade):
    ds = synthetic_trade
    # the family-wise half-width: t at 1 - 0.05 / 8 (two-sided), nu = 8
    level = family_confidence(0.95, len(HEADLINES))
    assert level == pytest.approx(1 - 0.05 / 8)
    half = student_t_quantile(0.5 * (1 + level), 8.0) * math.sqrt(2.0 / 5.0) * SD
    i, j = _cell(ds, "fast", "C/64")
    assert ds["mean_degree_bias_halfwidth_family"].values[i, j] == pytest.approx(half, rel=1e-6)
    assert half / SD == pytest.approx(2.3, abs=0.1)  # so 3 SD is out, 0.2 SD is in
    met = {(str(s), str(c)): ds["contract_met"].values[a, b]
           for a, s in enumerate(ds["setting"].values) for b, c in enumerate(ds["case"].values)
           if ds["run"].values[a, b]}  # fmt: skip
    assert met[("fast", "A/64")] == 1 and met[("fast", "C/64")] == 0
    assert met[("fast_fix", "C/64")] == 1 and met[("paper", "C/64")] == 1
    assert met[("wall_speed-5", "A/64")] == 0 and met[("wall_speed-5", "C/64")] == 1
    assert met[("accurate", "A/64")] == 1  # the reference against itself
    # the headline furthest out (every one is 3 SD here: the first) and its size
    assert ds["worst_quantity"].values[i, j] in HEADLINES
    assert ds["worst_bias_sd"].values[i, j] == pytest.approx(3.0, rel=1e-6)
    # the copy reproduces paper seed by seed: bias exactly 0, paired difference 0
    i, j = _cell(ds, "copy", "A/64")
    assert ds["mean_degree_bias"].values[i, j] == 0.0
    assert ds["mean_degree_paired_max"].values[i, j] == 0.0


def test_a_bias_below_the_tolerance_passes_even_when_resolved():
    # 200 seeds: the interval is narrow (~0.2 SD at the family level), so a 0.2 SD bias is
    # resolved, yet below the 0.25 SD tolerance; 0.3 SD is neither
    seeds = tuple(range(200))
    design = expand_grid(grid(cases={"A": [64]}, seeds=200, vary={"wall_speed": [5.0, 1.0]}),
                         study())  # fmt: skip
    rng = np.random.default_rng(3)
    noise = rng.standard_normal(200)
    noise = (noise - noise.mean()) / noise.std(ddof=1)  # SD 1 exactly, mean 0

    def point(setting, shift):
        ds = synthetic_point(setting, "A", 64, seeds=seeds, spread=0.0)
        for q in QUANTITIES:
            ds[q] = ds[q] + 0.01 * (noise + shift)
        return ds

    ds = gather([point("paper", 0.0), point("wall_speed-5", 0.2), point("wall_speed-1", 0.3)],
                design)  # fmt: skip
    assert ds["mean_degree_resolved"].values[1, 0] == 1
    assert ds["contract_met"].values[1, 0] == 1
    assert ds["contract_met"].values[2, 0] == 0


def test_a_seed_that_did_not_jam_fails_the_contract():
    design = expand_grid(grid(cases={"A": [64]}, seeds=5, vary={"time_step": [2e-4]}), study())
    failing = synthetic_point("time_step-0.0002", "A", 64, cpu=1.0)
    failing["jammed"][2] = 0.0
    for name in QUANTITIES:
        failing[name][2] = np.nan
    ds = gather([synthetic_point("paper", "A", 64), failing], design)
    assert ds["contract_met"].values[1, 0] == 0
    assert ds["mean_degree_within"].values[1, 0] == 1  # four seeds agree, yet not verified


def test_costs_and_speedups_over_paper(synthetic_trade):
    ds = synthetic_trade
    i, j = _cell(ds, "fast", "A/64")
    assert ds["cpu_seconds_per_packing"].values[i, j] == pytest.approx(4.0)
    assert ds["speedup_cpu_seconds"].values[i, j] == pytest.approx(10.0 / 4.0)
    assert ds["speedup_steps"].values[i, j] == pytest.approx(10.0 / 4.0)
    i, j = _cell(ds, "accurate", "C/64")
    assert ds["speedup_cpu_seconds"].values[i, j] == pytest.approx(11.0 / 22.0)


def test_gather_refuses_points_that_do_not_match_the_design():
    design = expand_grid(grid(cases={"A": [64]}, seeds=5, vary={"time_step": [2e-4]}), study())
    with pytest.raises(ValueError, match="missing"):
        gather([synthetic_point("paper", "A", 64)], design)
    with pytest.raises(ValueError, match="seeds"):
        gather(
            [
                synthetic_point("paper", "A", 64),
                synthetic_point("time_step-0.0002", "A", 64, seeds=(0, 1)),
            ],
            design,
        )


def test_a_reference_at_fewer_seeds_is_compared_on_its_own_seeds():
    # the reference runs seeds 0..2 of the grid's 0..4: its statistics are those of its three
    # seeds, the others NaN in the cube and left out (not counted as failed seeds)
    config = grid(
        cases={"A": [64]},
        seeds=5,
        reference="accurate",
        settings={"accurate": {"overrides": {"time_step": 5.0e-5}, "seeds": 3}},
    )
    design = expand_grid(config, study())
    reference = synthetic_point("accurate", "A", 64, cpu=20.0, seeds=(0, 1, 2))
    ds = gather([reference, synthetic_point("paper", "A", 64, shift=0.1 * SD, cpu=10.0)], design)
    assert list(ds["seed_count"].values) == [3, 5]
    assert np.isnan(ds["mean_degree"].values[0, 0, 3:]).all()
    assert np.isnan(ds["jammed"].values[0, 0, 3:]).all()
    assert ds["contract_met"].values[0, 0] == 1 and ds["contract_met"].values[1, 0] == 1
    # q(s) = base + 0.01 (s - 2): the reference's mean over s = 0, 1, 2 is base - 0.01, SD 0.01
    i = 1
    assert ds["mean_degree_bias"].values[i, 0] == pytest.approx(0.1 * SD + 0.01, abs=1e-12)
    assert ds["mean_degree_sd"].values[0, 0] == pytest.approx(0.01, rel=1e-9)
    sem_ref, sem = 0.01 / math.sqrt(3.0), SD / math.sqrt(5.0)
    sigma = math.sqrt(sem_ref**2 + sem**2)
    assert ds["mean_degree_bias_sigma"].values[i, 0] == pytest.approx(sigma, rel=1e-9)
    dof = sigma**4 / (sem**4 / 4 + sem_ref**4 / 2)
    assert ds["mean_degree_bias_dof"].values[i, 0] == pytest.approx(dof, rel=1e-9)
    # costs per packing: 20 CPU-s over three packings against paper's 10 over five
    assert ds["cpu_seconds_per_packing"].values[0, 0] == pytest.approx(20.0)
    assert ds["speedup_cpu_seconds"].values[0, 0] == pytest.approx(0.5)
    # a point with other seeds than its setting's is refused
    wrong = synthetic_point("accurate", "A", 64, seeds=(0, 1, 2, 3, 4))
    with pytest.raises(ValueError, match="seeds"):
        gather([wrong, synthetic_point("paper", "A", 64)], design)
