"""granet.study.tradeoff.measure: the headline results of a packing and a point run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granet.study.tradeoff.measure import (
    crossing_threshold,
    headline_values,
    run_point,
)
from granet.testing.study import synthetic_metrics


def test_crossing_threshold_interpolates_the_first_fall_below_half():
    f = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    assert crossing_threshold(f, 1.0 - f / 2.5) == pytest.approx(1.25)
    # the first crossing counts, not a later one after a rise
    fraction = np.array([0.9, 0.4, 0.6, 0.3, 0.1])
    assert crossing_threshold(f, fraction) == pytest.approx(0.5 * 0.4 / 0.5)
    assert math.isnan(crossing_threshold(f, np.full(5, 0.8)))  # never below
    assert math.isnan(crossing_threshold(f, np.full(5, 0.2)))  # no bracket
    with pytest.raises(ValueError, match="increasing"):
        crossing_threshold(f[::-1], fraction)


def test_headline_values_are_taken_at_f0_and_at_the_crossing():
    f = [0.0, 0.5, 1.0, 1.5]
    metrics = synthetic_metrics(200, 3, f)
    metrics["largest_cluster_fraction"][:] = [0.9, 0.7, 0.45, 0.1]
    metrics["triangles"][0] = 50.0
    metrics["degree_distribution"].loc[{"f": 0.0, "k": 3}] = 0.25
    metrics["box_dimension"][0] = 1.7
    values = headline_values(metrics)
    assert values["mean_degree"] == pytest.approx(float(metrics["mean_degree"][0]))
    assert values["p3"] == pytest.approx(0.25)
    assert values["f_half"] == pytest.approx(0.5 + 0.5 * 0.2 / 0.25)
    assert values["triangles_per_grain"] == pytest.approx(50.0 / 200)
    assert values["box_dimension"] == pytest.approx(1.7)
    assert values["packing_fraction"] == metrics.attrs["packing_packing_fraction"]


def test_headline_values_need_the_zero_threshold():
    with pytest.raises(ValueError, match="f/<F> = 0"):
        headline_values(synthetic_metrics(50, 0, [0.5, 1.0]))
    metrics = synthetic_metrics(50, 0, [0.0, 1.0]).drop_vars("box_dimension")
    with pytest.raises(ValueError, match="box_dimension"):
        headline_values(metrics)


def test_a_protocol_error_is_recorded_not_raised(paper):
    lines = []
    point = run_point(paper.replace(max_steps=20), 16, [0, 1], [0.0, 1.0], "x", lines.append)
    assert list(point["jammed"].values) == [0.0, 0.0]
    assert np.all(np.isnan(point["mean_degree"].values)) and np.all(point["cpu_seconds"] > 0)
    assert len(lines) == 2 and "max_steps" in lines[0]
