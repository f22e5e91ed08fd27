"""granet.study.tradeoff.choice: the knob candidates and the fast preset."""

from __future__ import annotations

import pytest

from granet.study.tradeoff.choice import choose_fast, knob_candidates


def test_fast_is_the_fastest_combination_within_error(synthetic_trade):
    ds, _ = synthetic_trade
    fast = choose_fast(ds)
    assert fast["setting"] == "near"  # "far" is faster but outside seed error
    assert fast["overrides"] == {"time_step": 2.0e-4, "wall_speed": 1.0}
    assert fast["speedup"] == pytest.approx(2.0) and fast["speedup_cpu"] == pytest.approx(2.0)
    candidates = knob_candidates(ds)
    assert candidates == {
        "time_step": {"setting": "time_step-0.0002", "value": 2.0e-4, "speedup": 10 / 6}
    }
