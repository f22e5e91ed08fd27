"""One source for every value: the copies of a value kept for readers (config.yaml, the schema,
README) equal the value the code uses."""

from __future__ import annotations

import dataclasses
import math
import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from granet.dem import ContactLaw, SimulationParameters
from granet.dem.parameters import _CHOICES, _FIELD_TYPES, _RANGES, SAMPLES
from granet.study.config import WORKFLOW_DEFAULTS
from granet.study.design import study_design
from granet.study.tradeoff.design import read_grid, workflow_design
from granet.thresholds import DEFAULT_THRESHOLDS

ROOT = Path(__file__).resolve().parents[1]
PAPER = SimulationParameters()


def load(name: str):
    return yaml.safe_load((ROOT / name).read_text())


@pytest.fixture(scope="module")
def schema():
    return load("workflow/schemas/config.schema.yaml")


@pytest.mark.parametrize("config", ["config.yaml", "config/test.yaml"])
def test_the_dem_blocks_list_the_papers_parameters(config):
    dem = load(config)["dem"]
    for name, value in dem.items():
        assert value == getattr(PAPER, name), (config, name)
        assert type(value) is type(getattr(PAPER, name)), (config, name)
    assert load(config)["presets"]["paper"] == {}


def test_contact_law_defaults_are_the_papers():
    law, paper = ContactLaw(), ContactLaw.from_parameters(PAPER)
    for field in dataclasses.fields(ContactLaw):
        if field.name != "tangential_stiffness":
            assert getattr(law, field.name) == getattr(paper, field.name), field.name
    # k_s = 2/7 k_n: (2 k_n)/7 in the default, k_n * (2/7) from the parameters; one ulp apart
    assert law.tangential_stiffness == PAPER.normal_stiffness * 2.0 / 7.0
    assert np.nextafter(paper.tangential_stiffness, math.inf) == law.tangential_stiffness


def test_the_config_samples_are_the_sample_table():
    assert load("config.yaml")["samples"] == SAMPLES


def test_workflow_defaults_are_the_schemas(schema):
    properties = schema["properties"]["workflow"]["properties"]
    assert set(properties) == set(WORKFLOW_DEFAULTS)
    for name, value in WORKFLOW_DEFAULTS.items():
        assert properties[name].get("default") == value, name


def _schema_range(entry: dict) -> tuple[float, float, bool, bool]:
    """(low, high, low inclusive, high inclusive) of a JSON-schema number entry."""
    low, low_inclusive = -math.inf, False
    high, high_inclusive = math.inf, False
    if "minimum" in entry:
        low, low_inclusive = entry["minimum"], True
    if "exclusiveMinimum" in entry:
        low, low_inclusive = entry["exclusiveMinimum"], False
    if "maximum" in entry:
        high, high_inclusive = entry["maximum"], True
    if "exclusiveMaximum" in entry:
        high, high_inclusive = entry["exclusiveMaximum"], False
    return low, high, low_inclusive, high_inclusive


def test_the_schema_ranges_are_the_parameters_ranges(schema):
    properties = schema["$defs"]["dem_parameters"]["properties"]
    assert set(properties) == set(_FIELD_TYPES)
    json_types = {"float": "number", "int": "integer", "bool": "boolean", "str": "string"}
    for name, kind in _FIELD_TYPES.items():
        entry = properties[name]
        assert entry["type"] == json_types[kind], name
        if kind == "str":
            assert tuple(entry["enum"]) == _CHOICES[name], name
        elif kind != "bool":
            low, high, low_inclusive, high_inclusive = _RANGES[name]
            # the schema leaves an infinite bound out (it is no JSON number)
            assert _schema_range(entry) == (
                low,
                high,
                low_inclusive and math.isfinite(low),
                high_inclusive and math.isfinite(high),
            ), name


def test_readme_counts_are_the_designs():
    readme = (ROOT / "README.md").read_text()
    study = study_design(load("config.yaml"), check_parameters=False)
    small = study_design(load("config/test.yaml"), check_parameters=False)
    trade = workflow_design(read_grid(ROOT / "config" / "tradeoff.yaml"), load("config.yaml"))

    # simulate and metrics jobs, a diagram-distance job per pair of samples (one sample with
    # itself included), then gather, figures, fidelity and all
    def pairs(design):
        return len(design.samples) * (len(design.samples) + 1) // 2

    jobs = len(study.packings()) + len(study.metric_jobs()) + pairs(study) + 4
    expected = (
        f"({jobs} jobs: {len(study.packings())} simulations, {len(study.metric_jobs())} metric "
        f"jobs, {pairs(study)} diagram-distance jobs, gather, figures, fidelity)"
    )
    assert expected in readme
    small_jobs = len(small.packings()) + len(small.metric_jobs()) + pairs(small) + 4
    assert f"`--configfile config/test.yaml` ({small_jobs} jobs)" in readme
    assert (
        f"({len(trade.points())} points: candidates at {len(trade.seeds)} seeds, the reference "
        f"and its check at {len(trade.setting_seeds(trade.reference))})"
    ) in readme
    match = re.search(r"over the study's (\d+) thresholds \(`config.yaml`; `granet analyze` "
                      r"defaults to (\d+)\)", readme)  # fmt: skip
    assert match, "README: the metric timing row names both threshold grids"
    assert int(match.group(1)) == len(study.thresholds_milli)
    assert int(match.group(2)) == DEFAULT_THRESHOLDS.size


def test_docs_list_every_variable_of_the_dataset():
    """docs/study.md's variable table names every per-packing metric, packing quantity and
    study-level variable the gather can write."""
    from granet.network.analyze import VARIABLES
    from granet.study.blocks import PACKING_QUANTITIES
    from granet.study.statistics import POOLED_EXPONENT_VARIABLES

    table = (ROOT / "docs" / "study.md").read_text(encoding="utf-8")
    listed = set(re.findall(r"^\| `(\w+)` \|", table, flags=re.M))
    expected = set(VARIABLES) | set(PACKING_QUANTITIES) | set(POOLED_EXPONENT_VARIABLES)
    expected |= {"run", "diagram_distance", "diagram_distance_p_value"}
    assert expected <= listed, sorted(expected - listed)


def test_the_defaults_in_docs_dem_are_the_codes():
    text = (ROOT / "docs" / "dem.md").read_text()
    table = text.split("## The defaults of the protocol", 1)[1].split("\n## ", 1)[0]
    rows = {}
    for line in table.splitlines():
        cells = [cell.strip() for cell in line.strip("|").split("|")]
        if line.startswith("| ") and len(cells) == 2 and cells[0] != "knob":
            rows[cells[0]] = cells[1]
    defaults = SimulationParameters()
    factor = SAMPLES["D"]["pressure_factor"]
    assert rows.pop("sample D `pressure_factor`") == (
        f"{factor:g} (P* = {factor * defaults.target_pressure:g} m g/d)"
    )
    assert rows.pop("`stopping`") == defaults.stopping
    assert rows.pop("`max_steps`") == str(defaults.max_steps)
    assert len(rows) >= 6, rows
    for knob, cell in rows.items():
        assert float(cell.split()[0]) == getattr(defaults, knob.strip("`")), (knob, cell)
