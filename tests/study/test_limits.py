"""The study config check bounds what a config can ask for (sizes, seeds, thresholds: the limits
of granet.limits, raised by ``limits:``), refuses a time step the simulation would refuse, and
coerces DEM parameters as ``granet simulate --config`` does."""

from __future__ import annotations

import copy

import numpy as np
import pytest
import yaml

from granet.dem import SimulationError, sample_parameters
from granet.dem.placement import bulk_radii
from granet.dem.protocol import grain_radii, start_protocol
from granet.limits import LIMIT_DEFAULTS, MAX_GRAINS, MAX_JOBS, MAX_SEEDS, MAX_THRESHOLDS
from granet.study.config import (
    CONFIG_KEYS,
    StudyConfigError,
    coerce_config_parameters,
    simulation_parameters,
    study_limits,
)
from granet.study.design import study_design
from granet.study.tradeoff.design import time_step_limit
from granet.testing.study import small_config

from .support import ROOT, SCHEMA


def load(name: str) -> dict:
    return yaml.safe_load((ROOT / name).read_text())


def test_limit_defaults_are_the_schemas():
    schema = yaml.safe_load(SCHEMA.read_text())
    block = schema["properties"]["limits"]
    assert set(block["properties"]) == set(LIMIT_DEFAULTS)
    for name, value in LIMIT_DEFAULTS.items():
        assert block["properties"][name]["default"] == value, name
    # no default for the block itself: a config without limits: is left as it is (the dataset
    # records the config), and the schema fills in the defaults only of a block that is given
    assert "default" not in block
    assert "limits" in CONFIG_KEYS
    assert study_limits(small_config()) == LIMIT_DEFAULTS


def test_the_schema_accepts_a_limits_block_and_refuses_unknown_keys():
    jsonschema = pytest.importorskip("jsonschema")
    validator = jsonschema.Draft202012Validator(yaml.safe_load(SCHEMA.read_text()))
    config = load("config/test.yaml")
    assert list(validator.iter_errors({**config, "limits": {"max_seeds": 20_000}})) == []
    errors = list(validator.iter_errors({**config, "limits": {"max_seed": 20_000}}))
    assert errors and "max_seed" in errors[0].message
    assert list(validator.iter_errors({**config, "limits": {"max_grains": 0}}))


# every value here could never be generated (10^15 seeds, 10^9 thresholds held as a set of
# Python ints): the refusal must come from the numbers as written
HUGE = [
    (
        {"sizes": {"A": [40, 10**9]}},
        f"sizes.A[1] = 1000000000 is above the limit {MAX_GRAINS}",
        "limits.max_grains",
    ),
    ({"seeds": 10**15}, f"seeds = {10**15} is above the limit {MAX_SEEDS}", "limits.max_seeds"),
    (
        {"seeds": list(range(MAX_SEEDS + 1))},
        f"seeds (the length of the list) = {MAX_SEEDS + 1} is above the limit {MAX_SEEDS}",
        "limits.max_seeds",
    ),
    (
        {"thresholds": {"ranges": [{"start": 0, "stop": 1e6, "step": 0.001}]}},
        f"thresholds: 1000000001 thresholds, above the limit of {MAX_THRESHOLDS}",
        "limits.max_thresholds",
    ),
    (
        {"thresholds": {"values": [1e300]}},
        "thresholds.values[0]: 1e+300 is above the largest threshold",
        "granet.limits.MAX_THRESHOLD",
    ),
    ({"seeds": [0, 2**64]}, "seeds[1] must be an integer from 0 to 2^64 - 1", "seeds[1]"),
    ({"limits": {"max_seeds": 0}}, "limits.max_seeds: expected an integer >= 1", "got 0"),
    ({"limits": {"max_seed": 10}}, "limits: unknown key(s) 'max_seed'", "max_seeds"),
]


@pytest.mark.parametrize("changes, message, knob", HUGE, ids=[str(h[1])[:20] for h in HUGE])
def test_a_config_beyond_the_limits_is_refused_naming_the_key_and_the_limit(changes, message, knob):
    config = small_config(**changes)
    before = copy.deepcopy(config)
    with pytest.raises(StudyConfigError) as info:
        study_design(config, check_parameters=False)
    assert message in str(info.value)
    assert knob in str(info.value)
    assert config == before


def test_the_number_of_jobs_is_counted_before_any_job_is_listed(monkeypatch):
    import granet.study.design

    def never(self):
        raise AssertionError("metric_jobs listed")

    monkeypatch.setattr(granet.study.design.StudyDesign, "metric_jobs", never)
    # 3 (sample, N) runs, 10^4 seeds in blocks of 1, 1001 thresholds in batches of width 0.001:
    # 1000 batches (batch 0 is [0, w], holding 0 and 0.001), so 3 x 10^4 x 1000 metric jobs
    config = small_config(
        seeds=MAX_SEEDS,
        thresholds={"ranges": [{"start": 0, "stop": 1, "step": 0.001}]},
        workflow={"seed_block": 1, "threshold_batch_width": 0.001},
    )
    jobs = 3 * (MAX_SEEDS + MAX_SEEDS * 1000)
    with pytest.raises(StudyConfigError) as info:
        study_design(config, check_parameters=False)
    assert str(info.value).startswith(
        f"the number of jobs (simulations and metric jobs) = {jobs} is above the limit {MAX_JOBS}"
    )
    assert "limits.max_jobs" in str(info.value)
    design = study_design({**config, "limits": {"max_jobs": jobs}}, check_parameters=False)
    assert len(design.packings()) + 3 * MAX_SEEDS * len(design.batches()) == jobs
    with pytest.raises(StudyConfigError, match="limits.max_jobs"):
        study_design({**config, "limits": {"max_jobs": jobs - 1}}, check_parameters=False)


def test_the_limits_block_raises_each_limit():
    raised = {
        "max_grains": 2 * MAX_GRAINS,
        "max_seeds": 2 * MAX_SEEDS,
        "max_thresholds": 20_001,
        "max_jobs": 3 * (2 * MAX_SEEDS + MAX_SEEDS * 20),  # 3 runs, 10^4 seed blocks, 20 batches
    }
    config = small_config(
        sizes={"A": [40, 2 * MAX_GRAINS]},
        seeds=2 * MAX_SEEDS,
        thresholds={"ranges": [{"start": 0, "stop": 20, "step": 0.001}]},
        limits=raised,
    )
    design = study_design(config, check_parameters=False)
    assert design.sizes["A"] == (40, 2 * MAX_GRAINS)
    assert len(design.seeds) == 2 * MAX_SEEDS
    assert len(design.thresholds_milli) == 20_001
    for name, changes in [
        ("max_grains", {"sizes": {"A": [2 * MAX_GRAINS + 1]}}),
        ("max_seeds", {"seeds": 2 * MAX_SEEDS + 1}),
        ("max_thresholds", {"thresholds": {"values": list(np.arange(20_002) / 1000)}}),
    ]:
        with pytest.raises(StudyConfigError, match=f"limits.{name}"):
            study_design({**config, **changes}, check_parameters=False)


def test_bulk_radii_are_those_the_protocol_draws():
    for fraction in (0.0, 0.15, 0.5, 0.999, 1.0):
        params = sample_parameters("A", {"fraction_large": fraction})
        for n in (1, 2, 3, 40, 1000):
            drawn = np.unique(grain_radii(params, n, np.random.default_rng(n)))
            assert bulk_radii(params, n).tolist() == drawn.tolist(), (fraction, n)


def test_an_unstable_time_step_is_refused_naming_sample_key_value_and_limit():
    config = load("config.yaml")
    config["dem"]["time_step"] = 1
    with pytest.raises(StudyConfigError) as info:
        study_design(config)
    limit = time_step_limit(simulation_parameters(config, "A"))
    message = str(info.value)
    assert message.startswith("dem.time_step = 1.0 for sample A at N = 512: ")
    assert f"above the stability limit {limit:.4g}" in message
    assert f"use time_step <= {limit:.4g}" in message
    # the key that sets the time step is named: a preset's, a sample's override
    config = load("config/test.yaml")
    config["presets"]["quick"]["time_step"] = 1e-3
    with pytest.raises(StudyConfigError, match=r"^presets\.quick\.time_step = 0\.001 for sample A"):
        study_design(config)
    config = load("config/test.yaml")
    config["samples"]["E"]["time_step"] = 5e-4
    with pytest.raises(StudyConfigError, match=r"^samples\.E\.time_step = 0\.0005 for sample E"):
        study_design(config)
    # without parameter checks (gathering, figures) the design is still built
    assert study_design(config, check_parameters=False).samples == ("A", "E")


def test_the_config_check_refuses_exactly_what_the_simulation_refuses():
    """A time step between the stability limits of the small and the large discs: sample A (both
    kinds) is refused by the simulation and by the check; sample B (large discs only) by neither."""
    config = load("config.yaml")
    small = time_step_limit(simulation_parameters(config, "A"))
    config["dem"]["time_step"] = 1.2 * small  # the large-disc limit is 1/0.6049 times higher
    for sample, unstable in (("A", True), ("B", False)):
        params = simulation_parameters(config, sample)
        try:
            start_protocol(params, 16, 0)
            refused_by_simulation = False
        except SimulationError:
            refused_by_simulation = True
        assert refused_by_simulation == unstable, sample
        only = {**config, "sizes": {sample: [16, 512]}, "workflow": {}}
        if unstable:
            with pytest.raises(StudyConfigError, match=f"sample {sample} at N = 16"):
                study_design(only)
        else:
            assert study_design(only).sizes == {sample: (16, 512)}


def test_a_numeric_string_parameter_gives_the_same_parameters_on_both_paths():
    """``normal_stiffness: 1e5`` is the string "1e5" in YAML 1.1: ``granet simulate --config``
    and the workflow (coercion, then the schema, then the check) both read it as 1.0e5."""
    jsonschema = pytest.importorskip("jsonschema")
    from granet.cli.simulate import config_parameters

    text = (ROOT / "config" / "test.yaml").read_text()
    assert "normal_stiffness: 1.0e+5" in text
    config = yaml.safe_load(text.replace("normal_stiffness: 1.0e+5", "normal_stiffness: 1e5"))
    assert config["dem"]["normal_stiffness"] == "1e5"
    validator = jsonschema.Draft202012Validator(yaml.safe_load(SCHEMA.read_text()))
    assert list(validator.iter_errors(config))  # the schema alone refuses the string

    by_cli = config_parameters(copy.deepcopy(config), "A", {})
    coerce_config_parameters(config)
    assert config["dem"]["normal_stiffness"] == 1.0e5
    assert list(validator.iter_errors(config)) == []
    by_workflow = simulation_parameters(config, "A")
    assert by_cli == by_workflow
    assert by_workflow == simulation_parameters(load("config/test.yaml"), "A")


def test_a_non_numeric_string_parameter_is_refused_on_both_paths():
    jsonschema = pytest.importorskip("jsonschema")
    from granet.cli.simulate import config_parameters

    config = load("config/test.yaml")
    config["samples"]["E"]["friction"] = "rough"
    with pytest.raises(ValueError, match="'friction' must be a number, got 'rough'"):
        config_parameters(copy.deepcopy(config), "E", {})
    coerce_config_parameters(config)
    assert config["samples"]["E"]["friction"] == "rough"
    validator = jsonschema.Draft202012Validator(yaml.safe_load(SCHEMA.read_text()))
    errors = list(validator.iter_errors(config))
    assert [list(e.path) for e in errors] == [["samples", "E", "friction"]]


def test_coercion_leaves_the_shipped_configs_as_they_are():
    for name in ("config.yaml", "config/test.yaml"):
        config = load(name)
        coerce_config_parameters(config)
        assert config == load(name), name
        pairs = zip(_leaves(config), _leaves(load(name)), strict=True)
        assert all(type(v) is type(w) for v, w in pairs), name  # no int became a float


def _leaves(value):
    if isinstance(value, dict):
        for item in value.values():
            yield from _leaves(item)
    elif isinstance(value, list):
        for item in value:
            yield from _leaves(item)
    else:
        yield value


def test_the_time_step_limit_of_a_design_is_the_protocols_for_its_discs():
    """A sample of large discs only (B) is limited by the large disc, as the protocol is, not by
    a small disc it does not hold; a bidisperse sample by the small one at every N."""
    from granet.dem.integrate import stability_limit
    from granet.dem.law import ContactLaw
    from granet.dem.parameters import sample_parameters
    from granet.dem.placement import protocol_time_step_limit
    from granet.dem.state import disc_mass
    from granet.study.tradeoff.design import time_step_limit

    def limit_for(params, diameter):
        radius = np.array([0.5 * diameter])
        law = ContactLaw.from_parameters(params)
        mass = disc_mass(radius, params.diameter_large)
        return stability_limit(law, mass, params.stability_fraction, radius=radius)

    a, b = sample_parameters("A"), sample_parameters("B")
    assert protocol_time_step_limit(b) == limit_for(b, b.diameter_large)
    assert protocol_time_step_limit(a) == limit_for(a, a.diameter_small)
    assert protocol_time_step_limit(b) > protocol_time_step_limit(a)
    assert time_step_limit(b) == protocol_time_step_limit(b)
    # at N = 1 a sample with fraction_large 0.6 holds one large disc and no small one
    mostly_large = a.replace(fraction_large=0.6)
    assert protocol_time_step_limit(mostly_large, 1) == limit_for(a, a.diameter_large)
    assert protocol_time_step_limit(mostly_large) == limit_for(a, a.diameter_small)
