"""granet.study.config: presets, DEM-parameter resolution, the schema and its messages."""

from __future__ import annotations

import dataclasses

import pytest
import yaml

from granet.study.config import schema_error_message, simulation_parameters
from granet.study.design import study_design
from granet.testing.study import small_config

from .support import ROOT, SCHEMA


def test_presets_apply_between_dem_and_sample_overrides():
    config = small_config(preset="fast")
    params = simulation_parameters(config, "C")
    assert params.time_step == 2e-4  # from the preset
    assert params.friction == 0.25  # the sample wins over dem:
    assert simulation_parameters(small_config(), "A").time_step != 2e-4


def test_schema_accepts_the_shipped_configs_and_lists_every_dem_parameter():
    jsonschema = pytest.importorskip("jsonschema")
    from granet.dem import SimulationParameters

    schema = yaml.safe_load(SCHEMA.read_text())
    validator = jsonschema.Draft202012Validator(schema)
    for name in ("config.yaml", "config/test.yaml"):
        config = yaml.safe_load((ROOT / name).read_text())
        assert list(validator.iter_errors(config)) == [], name
        study_design(config)
    listed = set(schema["$defs"]["dem_parameters"]["properties"])
    assert listed == {f.name for f in dataclasses.fields(SimulationParameters)}


def test_schema_error_message_names_each_bad_key():
    config = small_config(sizes={"A": [-3]}, samples={"A": {"frction": 1}})
    message = schema_error_message(config, SCHEMA, "fallback")
    assert "sizes.A[0]" in message and "minimum" in message
    assert "samples.A.frction: unknown key" in message
