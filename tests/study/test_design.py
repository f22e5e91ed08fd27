"""granet.study.design: what runs (samples, sizes, seeds, seed blocks, threshold batches)."""

from __future__ import annotations

import copy

import pytest

from granet.study.config import StudyConfigError
from granet.study.design import batch_index, batch_label, study_design
from granet.testing.study import small_config


def test_adding_a_threshold_changes_exactly_one_batch():
    config = small_config()
    before = study_design(config, check_parameters=False).batches()
    for value in (0.0, 0.3, 1.0, 1.001, 1.7, 2.0, 5.5):
        changed = copy.deepcopy(config)
        changed["thresholds"]["values"] = sorted({1.1, value})
        after = study_design(changed, check_parameters=False).batches()
        differing = {k for k in set(before) | set(after) if before.get(k) != after.get(k)}
        already = round(value * 1000) in {m for ms in before.values() for m in ms}
        assert len(differing) == (0 if already else 1), value


def test_batch_intervals_are_closed_above():
    width = 1000
    assert batch_index(0, width) == 0
    assert batch_index(1000, width) == 0
    assert batch_index(1001, width) == 1
    assert batch_index(3000, width) == 2
    assert batch_label(1, width) == "1.000-2.000"


def test_design_of_a_small_config():
    design = study_design(small_config())
    assert design.samples == ("A", "E")
    assert design.sizes == {"A": (40, 60), "E": (60,)}
    assert design.seeds == (0, 1, 2)
    assert design.seed_blocks() == {0: (0, 1), 1: (2,)}
    assert len(design.packings()) == 3 * 3
    assert len(design.metric_jobs()) == 3 * 2 * 2
    assert design.missing_combinations() == [("E", 40)]


@pytest.mark.parametrize(
    "changes, words",
    [
        ({"sizes": {"Q": [40]}}, ["sizes.Q", "unknown sample"]),
        ({"sizes": {"A": [-40]}}, ["sizes.A[0]", "integer >= 1"]),
        ({"sizes": {"A": [40.0]}}, ["sizes.A[0]", "integer"]),
        ({"sizes": {"A": [40.5]}}, ["sizes.A[0]", "integer"]),
        ({"sizes": {"A": [True]}}, ["sizes.A[0]", "integer"]),
        ({"seeds": 0}, ["seeds", ">= 1"]),
        ({"seeds": [1, 1]}, ["seeds", "distinct"]),
        ({"preset": "turbo"}, ["preset", "turbo", "paper"]),
        ({"sizez": {}}, ["sizez"]),
        ({"workflow": {"seed_blok": 2}}, ["seed_blok"]),
        ({"workflow": {"seed_block": 0}}, ["workflow.seed_block"]),
        ({"samples": {"A": {"frction": 0.3}}, "sizes": {"A": [40]}}, ["samples.A", "frction"]),
        ({"samples": {"A": {"friction": -1.0}}, "sizes": {"A": [40]}}, ["samples.A", "friction"]),
        ({"dem": {"cell": "hexagon"}}, ["cell", "hexagon"]),
        ({"presets": {"paper": {"time_stp": 1e-4}}}, ["time_stp", "presets.paper"]),
        ({"thresholds": {"values": [0.1234]}}, ["thresholds.values[0]", "0.001"]),
        ({"thresholds": [0.5]}, ["thresholds", "mapping"]),
        ({"workflow": {"threshold_batch_width": 0.0005}}, ["workflow.threshold_batch_width"]),
    ],
)
def test_bad_config_raises_naming_the_key(changes, words):
    with pytest.raises(StudyConfigError) as info:
        study_design(small_config(**changes))
    for word in words:
        assert word in str(info.value)
