"""Fixtures of the trade-study tests: the paper's parameters and a synthetic trade dataset."""

from __future__ import annotations

import math

import pytest

from granet.dem import sample_parameters
from granet.study.tradeoff.dataset import gather
from granet.study.tradeoff.grid import expand_grid

from .support import grid, synthetic_point


@pytest.fixture(scope="module")
def paper():
    return sample_parameters("A")


@pytest.fixture
def synthetic_trade(paper):
    config = grid(
        sizes=[64],
        seeds=5,
        vary={"time_step": [2.0e-4, 5.0e-5]},
        settings={
            "near": {"overrides": {"time_step": 2.0e-4, "wall_speed": 1.0}},
            "far": {"overrides": {"time_step": 2.0e-4, "wall_speed": 3.0}},
            "copy": {"overrides": {"friction": 0.0}, "kind": "reduction"},
        },
    )
    design = expand_grid(config, paper)
    sem = 0.01 * math.sqrt(2.5) / math.sqrt(5)  # of spread 1: std of (s - 2) * 0.01, ddof 1
    points = [
        synthetic_point("paper", 64, cpu=10.0),
        # Δ = 1.5 sem (1.06 σ_Δ): noise-sized, and 1.67x cheaper
        synthetic_point("time_step-0.0002", 64, shift=1.5 * sem, cpu=6.0),
        synthetic_point("time_step-5e-05", 64, shift=0.0, cpu=20.0),
        synthetic_point("near", 64, shift=-2.5 * sem, cpu=5.0),  # 1.77 σ_Δ: within error
        synthetic_point("far", 64, shift=3.0 * sem, cpu=2.0),  # 2.12 σ_Δ: significant, fastest
        synthetic_point("copy", 64, cpu=9.0),  # same values as paper at every seed
    ]
    return gather(points, design), sem
