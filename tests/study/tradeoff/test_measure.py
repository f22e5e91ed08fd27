"""granet.study.tradeoff.measure: the headline results of a packing and a point run."""

from __future__ import annotations

import math

import numpy as np
import pytest

from granet.dem import sample_parameters
from granet.study.tradeoff.measure import (
    QUANTITIES,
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


def _metrics(n=200, f=(0.0, 0.5, 1.0, 1.5)):
    metrics = synthetic_metrics(n, 3, list(f))
    metrics["mass_dimension_all_centres"] = metrics["mass_dimension"] * 1.01
    return metrics


def test_headline_values_are_taken_at_their_thresholds():
    metrics = _metrics()
    metrics["largest_cluster_fraction"][:] = [0.9, 0.7, 0.45, 0.1]
    metrics["node_fraction"][:] = [0.95, 0.9, 0.6, 0.2]
    metrics["geodesic_distance_norm"][:] = [1.0, 1.1, 1.4, 1.2]
    metrics["triangles"][:] = [50.0, 12.0, 2.0, 0.0]
    metrics["mass_dimension_all_centres"][:] = [1.95, 1.85, 1.7, np.nan]
    metrics["degree_distribution"].loc[{"f": 0.0, "k": 3}] = 0.25
    metrics["box_dimension"][0] = 1.7
    values = headline_values(metrics)
    assert set(values) == set(QUANTITIES)
    assert values["mean_degree"] == pytest.approx(float(metrics["mean_degree"][0]))
    assert values["node_fraction_f1"] == 0.6 and values["largest_cluster_f1"] == 0.45
    assert values["geodesic_f1"] == 1.4 and values["mass_dimension_f05"] == 1.85
    assert values["triangles_f05"] == pytest.approx(12.0 / 200)
    assert values["triangles_per_grain"] == pytest.approx(50.0 / 200)
    assert values["p3"] == pytest.approx(0.25)
    assert values["f_half"] == pytest.approx(0.5 + 0.5 * 0.2 / 0.25)
    assert values["box_dimension"] == pytest.approx(1.7)
    assert values["packing_fraction"] == metrics.attrs["packing_packing_fraction"]


def test_headline_values_need_their_thresholds_and_variables():
    with pytest.raises(ValueError, match="f/<F> = 0.5"):
        headline_values(_metrics(50, [0.0, 1.0]))
    with pytest.raises(ValueError, match="box_dimension"):
        headline_values(_metrics(50).drop_vars("box_dimension"))


def test_a_protocol_error_is_recorded_not_raised():
    lines = []
    paper = sample_parameters("A").replace(max_steps=20)
    point = run_point(paper, 16, [0, 1], [0.0, 0.5, 1.0], "x", "A", lines.append)
    assert point.attrs["sample"] == "A" and point.attrs["setting"] == "x"
    assert list(point["jammed"].values) == [0.0, 0.0]
    assert np.all(np.isnan(point["mean_degree"].values)) and np.all(point["cpu_seconds"] > 0)
    assert len(lines) == 2 and "max_steps" in lines[0]
