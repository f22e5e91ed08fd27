"""granet.thresholds: the one parser of every threshold form (config mapping, text, numbers)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from granet.thresholds import (
    DEFAULT_THRESHOLD_TEXT,
    DEFAULT_THRESHOLDS,
    ThresholdError,
    parse_thresholds,
    threshold_grid,
    threshold_milli,
)

ROOT = Path(__file__).resolve().parents[1]


def test_threshold_grid_is_the_exact_union_of_ranges_and_values():
    grid = threshold_grid(
        {
            "ranges": [
                {"start": 0, "stop": 1, "step": 0.25},
                {"start": 0.5, "stop": 0.6, "step": 0.05},
            ],
            "values": [0.333, 2.0],
        }
    )
    assert grid.tolist() == [0, 250, 333, 500, 550, 600, 750, 1000, 2000]


def test_default_threshold_grid_covers_0_to_3_with_finer_steps_near_1():
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    grid = threshold_grid(config["thresholds"])
    assert grid[0] == 0 and grid[-1] == 3000
    assert set(range(0, 3001, 50)) <= set(grid.tolist())
    steps = np.diff(grid)
    assert steps.max() == 50 and steps.min() <= 25


@pytest.mark.parametrize(
    "spec, words",
    [
        ({"ranges": [{"start": 2, "stop": 1, "step": 0.1}]}, ["thresholds.ranges[0]", "order"]),
        ({"values": [0.5, 0.2]}, ["thresholds.values[1]", "order"]),
        ({"values": [0.1234]}, ["thresholds.values[0]", "0.001"]),
        ({"ranges": [{"start": 0, "stop": 1, "step": 0}]}, ["step"]),
        ({"values": [-0.5]}, ["thresholds.values[0]", ">= 0"]),
        ({"rangez": []}, ["rangez"]),
        ({}, ["empty"]),
    ],
)
def test_bad_thresholds_name_the_key(spec, words):
    with pytest.raises(ThresholdError) as info:
        threshold_grid(spec)
    for word in words:
        assert word in str(info.value)


def test_every_form_gives_the_same_grid():
    config_form = parse_thresholds({"ranges": [{"start": 0, "stop": 1, "step": 0.25}]})
    assert config_form.tolist() == [0.0, 0.25, 0.5, 0.75, 1.0]
    np.testing.assert_array_equal(parse_thresholds("0:1:0.25"), config_form)
    np.testing.assert_array_equal(parse_thresholds("0,0.25,0.5,0.75,1"), config_form)
    np.testing.assert_array_equal(parse_thresholds([0, 0.25, 0.5, 0.75, 1]), config_form)
    assert parse_thresholds(0.5).tolist() == [0.5]
    assert threshold_milli(config_form).tolist() == [0, 250, 500, 750, 1000]


def test_default_grid_has_61_values_from_0_to_3():
    assert DEFAULT_THRESHOLD_TEXT == "0:3:0.05"
    assert DEFAULT_THRESHOLDS.size == 61
    assert DEFAULT_THRESHOLDS[0] == 0.0 and DEFAULT_THRESHOLDS[-1] == 3.0
    # each value is the double nearest to its exact multiple of 0.05
    np.testing.assert_array_equal(DEFAULT_THRESHOLDS, np.arange(0, 3001, 50) / 1000)


@pytest.mark.parametrize(
    "spec, words",
    [
        ([-0.1], [">= 0"]),
        ([np.nan], ["finite"]),
        ([0.5, 0.5], ["distinct"]),
        ([], ["non-empty"]),
        ("0:3", ["start:stop:step"]),
        ("a,b", ["commas"]),
        (["x"], ["numbers"]),
        ([[0.1, 0.2]], ["one-dimensional"]),
    ],
)
def test_bad_thresholds_of_every_form_are_refused(spec, words):
    with pytest.raises(ThresholdError) as info:
        parse_thresholds(spec)
    for word in words:
        assert word in str(info.value)
    assert isinstance(info.value, ValueError)


def test_milli_refuses_values_off_the_grid():
    with pytest.raises(ThresholdError, match="0.001"):
        threshold_milli([0.5, 0.0005])


def test_the_network_layer_does_not_import_the_study_layer():
    code = (
        "import sys, granet.network, granet.thresholds; "
        "print(sorted(m for m in sys.modules if m.startswith('granet.study')))"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert done.stdout.strip() == "[]"
