"""granet.study.tradeoff.dataset: gathering points, significance, the file."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granet.study.tradeoff.dataset import gather
from granet.study.tradeoff.grid import expand_grid
from granet.study.tradeoff.measure import (
    HEADLINES,
)

from .support import grid, synthetic_point


def test_deviation_significance_and_paired_difference(synthetic_trade):
    ds, sem = synthetic_trade
    sigma = math.sqrt(2) * sem
    row = {name: i for i, name in enumerate(ds["setting"].values)}
    deviation = ds["mean_degree_deviation"].values[:, 0]
    assert deviation[row["time_step-0.0002"]] == pytest.approx(1.5 * sem)
    assert ds["mean_degree_deviation_sigma"].values[row["near"], 0] == pytest.approx(sigma)
    significant = ds["packing_fraction_significant"].values[:, 0]
    assert significant[row["far"]] == 1
    assert significant[row["near"]] == 0 and significant[row["time_step-0.0002"]] == 0
    assert ds["within_error"].values[row["far"], 0] == 0
    assert ds["within_error"].values[row["near"], 0] == 1
    assert ds["p3_paired_max"].values[row["copy"], 0] == 0.0
    assert ds["p3_paired_max"].values[row["far"], 0] == pytest.approx(3.0 * sem)
    assert ds["speedup_cpu_seconds"].values[row["far"], 0] == pytest.approx(5.0)
    assert ds["cpu_seconds_total"].values[row["paper"], 0] == pytest.approx(50.0)


def test_a_seed_that_did_not_jam_keeps_a_setting_out_of_error(paper):
    design = expand_grid(grid(sizes=[64], seeds=5, vary={"time_step": [2e-4]}), paper)
    failing = synthetic_point("time_step-0.0002", 64, cpu=1.0)
    failing["jammed"][2] = 0.0
    for name in HEADLINES:
        failing[name][2] = np.nan
    ds = gather([synthetic_point("paper", 64), failing], design)
    assert ds["within_error"].values[1, 0] == 0
    assert ds["mean_degree_significant"].values[1, 0] == 0  # 4 seeds agree, yet not cleared


def test_gather_refuses_points_that_do_not_match_the_design(paper):
    design = expand_grid(grid(sizes=[64], seeds=5, vary={"time_step": [2e-4]}), paper)
    with pytest.raises(ValueError, match="missing"):
        gather([synthetic_point("paper", 64)], design)
    with pytest.raises(ValueError, match="seeds"):
        gather(
            [synthetic_point("paper", 64), synthetic_point("time_step-0.0002", 64, seeds=(0, 1))],
            design,
        )
