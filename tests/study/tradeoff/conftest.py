"""Fixtures of the trade-study tests: a synthetic trade dataset over two cases."""

from __future__ import annotations

import math

import pytest

from granet.study.tradeoff.design import expand_grid
from granet.study.tradeoff.gather import gather

from .support import grid, study, synthetic_point

#: seed SD of a synthetic point of spread 1: the SD of 0.01 (s - 2) over s = 0..4, ddof 1
SD = 0.01 * math.sqrt(2.5)


@pytest.fixture
def synthetic_trade():
    """A five-seed trade over A/64 and C/64 against an accurate reference: paper and fast hold
    (biases well inside the interval), fast fails on C where its fix holds, a single knob
    fails on A, a reduction reproduces paper exactly."""
    config = grid(
        cases={"A": [64], "C": [64]},
        seeds=5,
        reference="accurate",
        settings={
            "accurate": {"overrides": {"time_step": 5.0e-5}},
            "fast": {"preset": "fast"},
            "fast_fix": {
                "preset": "fast",
                "overrides": {"wall_speed": 1.0},
                "cases": {"C": [64]},
            },
            "copy": {
                "overrides": {"friction": 0.0},
                "kind": "reduction",
                "reference": "paper",
                "cases": {"A": [64]},
            },
        },  # fmt: skip
        vary={"wall_speed": [5.0]},
    )
    design = expand_grid(config, study())
    points = [
        synthetic_point("accurate", "A", 64, cpu=20.0),
        synthetic_point("accurate", "C", 64, cpu=22.0),
        synthetic_point("paper", "A", 64, shift=0.1 * SD, cpu=10.0),
        synthetic_point("paper", "C", 64, shift=-0.1 * SD, cpu=11.0),
        synthetic_point("fast", "A", 64, shift=0.2 * SD, cpu=4.0),
        # 3 SD: beyond the tolerance and far outside the interval (half-width ~1.8 SD)
        synthetic_point("fast", "C", 64, shift=3.0 * SD, cpu=4.0),
        synthetic_point("fast_fix", "C", 64, shift=0.1 * SD, cpu=5.0),
        synthetic_point("copy", "A", 64, shift=0.1 * SD, cpu=9.0),
        synthetic_point("wall_speed-5", "A", 64, shift=-4.0 * SD, cpu=6.0),
        synthetic_point("wall_speed-5", "C", 64, shift=0.0, cpu=6.0),
    ]
    return gather(points, design)
