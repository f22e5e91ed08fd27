"""granet.thresholds: the one parser of every threshold form (config mapping, text, numbers)."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import yaml

from granet.limits import MAX_THRESHOLD, MAX_THRESHOLDS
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


@pytest.mark.parametrize(
    "text, words",
    [
        ("2,1", ["1 after 2", "out of order"]),
        ("0,1,1", ["1 after 1", "repeated"]),
        ("1_0", ["'1_0'", "underscore", "reading 10"]),
        ("0:1_0:1", ["'1_0'", "underscore"]),
    ],
)
def test_text_lists_out_of_order_or_with_underscores_are_refused(text, words):
    with pytest.raises(ThresholdError) as info:
        parse_thresholds(text)
    for word in words:
        assert word in str(info.value)


def test_numbers_keep_the_order_given_and_text_lists_stay_as_read():
    # a sequence of numbers is the caller's own (analyze_packing keeps its order); only text,
    # which a person types, must be increasing
    assert parse_thresholds([1.0, 0.5]).tolist() == [1.0, 0.5]
    assert parse_thresholds(" 0, 0.25,1e0 ").tolist() == [0.0, 0.25, 1.0]
    # NaN in a list is named as such, not as out of order
    with pytest.raises(ThresholdError, match="finite"):
        parse_thresholds("0,nan,1")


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


def _no_huge_arange(monkeypatch):
    """Make numpy.arange fail when asked for more than MAX_THRESHOLDS values: a grid above the
    limit must be refused from its start, stop and step, before any value is generated."""
    import granet.thresholds

    arange = np.arange

    def guarded(*args, **kwargs):
        if len(args) == 1 and args[0] > MAX_THRESHOLDS:
            raise AssertionError(f"numpy.arange({args[0]!r}) called")
        return arange(*args, **kwargs)

    monkeypatch.setattr(granet.thresholds.np, "arange", guarded)


@pytest.mark.parametrize(
    "text, count",
    [
        ("0:3:1e-9", "3000000001"),  # 24 GB of float64 if generated
        ("0:30000:0.001", "30000001"),  # parsed for minutes before the limit existed
        ("0:3:1e-320", "more than 10^308"),  # (stop - start) / step overflows to inf
        (",".join(["1"] * (MAX_THRESHOLDS + 1)), str(MAX_THRESHOLDS + 1)),
    ],
)
def test_a_text_grid_above_the_limit_is_refused_before_generating(monkeypatch, text, count):
    _no_huge_arange(monkeypatch)
    with pytest.raises(ThresholdError) as info:
        parse_thresholds(text, knob="--max-thresholds")
    message = str(info.value)
    assert f"{count} thresholds, above the limit of {MAX_THRESHOLDS}" in message
    assert "--max-thresholds" in message and "--thresholds" in message


def test_the_threshold_limit_is_a_knob():
    assert parse_thresholds("0:1:0.25", limit=5).size == 5
    with pytest.raises(ThresholdError, match="5 thresholds, above the limit of 4 .*--max-thr"):
        parse_thresholds("0:1:0.25", limit=4, knob="--max-thresholds")
    with pytest.raises(ThresholdError, match="above the limit of 4"):
        parse_thresholds("0,0.25,0.5,0.75,1", limit=4)
    # numbers the caller already holds are not counted (the workflow's batches of a large grid)
    assert parse_thresholds(np.arange(5) / 4, limit=4).size == 5


def test_a_config_grid_above_the_limit_is_refused_naming_the_key():
    huge = {"ranges": [{"start": 0, "stop": 30000, "step": 0.001}]}
    with pytest.raises(ThresholdError) as info:
        threshold_grid(huge, knob="limits.max_thresholds")
    assert str(info.value).startswith("thresholds: 30000001 thresholds, above the limit of 10000")
    assert "limits.max_thresholds" in str(info.value)
    # ranges and values are counted together, repeats included: 5 + 1 values > 5
    spec = {"ranges": [{"start": 0, "stop": 1, "step": 0.25}], "values": [0.5]}
    assert threshold_grid(spec, limit=6).tolist() == [0, 250, 500, 750, 1000]
    with pytest.raises(ThresholdError, match="6 thresholds, above the limit of 5"):
        threshold_grid(spec, limit=5)


@pytest.mark.parametrize(
    "spec, key",
    [
        ({"values": [1e300]}, "thresholds.values[0]"),  # once an int64 overflow, not a message
        ({"ranges": [{"start": 0, "stop": 1e7, "step": 1e6}]}, "thresholds.ranges[0].stop"),
        ("0:1e7:1e6", "--thresholds '0:1e7:1e6': stop"),
        ([2e6], "force threshold f/<F>"),
    ],
)
def test_a_threshold_above_the_maximum_is_refused(spec, key):
    with pytest.raises(ThresholdError) as info:
        parse_thresholds(spec)
    assert str(info.value).startswith(f"{key}: ")
    assert f"above the largest threshold f/<F> = {MAX_THRESHOLD:g}" in str(info.value)
    assert parse_thresholds([MAX_THRESHOLD]).tolist() == [MAX_THRESHOLD]
