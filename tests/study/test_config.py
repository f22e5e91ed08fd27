"""granet.study.config: presets, DEM-parameter resolution, the schema and its messages."""

from __future__ import annotations

import dataclasses

import pytest
import yaml

from granet.study.config import (
    StudyConfigError,
    contract_problems,
    read_preset,
    schema_error_message,
    simulation_parameters,
)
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


def _contract_preset(**contract):
    """A preset in the contract form: fast overrides, a per-sample fix of C, a contract."""
    return {
        "overrides": {"time_step": 2e-4, "wall_speed": 5.0},
        "samples": {"C": {"wall_speed": 2.0}},
        "contract": {"tolerance": 0.25, "verified": {"A": [40, 60]}, **contract},
    }


def test_a_preset_with_a_contract_reads_like_a_plain_one():
    config = small_config(preset="fast")
    config["presets"]["fast"] = _contract_preset()
    preset = read_preset(config)
    assert preset.overrides == {"time_step": 2e-4, "wall_speed": 5.0}
    assert preset.contract.verified == {"A": (40, 60)} and preset.contract.status == "measured"
    # the reference's seeds default to the preset's; a reference run at fewer says so
    assert preset.contract.reference_seeds == preset.contract.seeds
    config["presets"]["fast"] = _contract_preset(seeds=20, reference_seeds=10)
    assert (read_preset(config).contract.seeds, read_preset(config).contract.reference_seeds) == (
        20,
        10,
    )
    config["presets"]["fast"] = _contract_preset()
    # dem: <- overrides <- the preset's samples.C <- samples.C
    params = simulation_parameters(config, "C")
    assert (params.time_step, params.wall_speed, params.friction) == (2e-4, 2.0, 0.25)
    assert simulation_parameters(config, "A").wall_speed == 5.0
    # the plain form of granet 0.1 still reads, without a contract
    plain = read_preset(small_config(), "fast")
    assert plain.overrides == {"time_step": 2e-4} and plain.contract is None
    assert simulation_parameters(small_config(preset="fast"), "A").time_step == 2e-4


def test_both_preset_forms_pass_the_schema_and_a_bad_contract_is_named():
    jsonschema = pytest.importorskip("jsonschema")
    schema = yaml.safe_load(SCHEMA.read_text())
    validator = jsonschema.Draft202012Validator(schema)
    config = small_config()
    config["presets"]["checked"] = _contract_preset()
    assert list(validator.iter_errors(config)) == []
    config["presets"]["checked"]["contract"]["verified"] = {"A": "all"}
    assert list(validator.iter_errors(config))
    broken = small_config(preset="fast")
    broken["presets"]["fast"] = _contract_preset(status="guessed")
    with pytest.raises(StudyConfigError, match=r"presets\.fast\.contract\.status"):
        read_preset(broken)
    broken["presets"]["fast"] = _contract_preset(refused={"C": {"N": 60}})
    with pytest.raises(StudyConfigError, match=r"presets\.fast\.contract\.refused\.C"):
        read_preset(broken)


def test_a_contract_refuses_what_it_does_not_verify_naming_the_bias():
    refusal = {"N": 60, "quantity": "mean_degree", "bias": 0.051, "low": 0.032, "high": 0.07,
               "sd": 0.06}  # fmt: skip
    config = small_config(preset="fast", sizes={"A": [40, 60], "C": [60], "E": [60]})
    config["presets"]["fast"] = _contract_preset(refused={"C": refusal}, seeds=20)
    preset = read_preset(config)
    problems = contract_problems(preset, [("A", 40), ("A", 60), ("C", 60), ("E", 60)])
    # bias / SD = 0.051 / 0.06 = 0.85
    assert problems == [
        "sample C at N = 60: refused at N = 60: mean_degree bias +0.051 from the accurate "
        "reference (95 % family-wise interval +0.032 to +0.07; +0.85 seed SD, SD = 0.06), "
        "beyond the contract (|bias| < 0.25 seed SD, or the 95 % family-wise interval "
        "holding 0)",
        "sample E at N = 60: not verified (verified: A at N = 40, 60)",
    ]
    with pytest.raises(StudyConfigError, match="preset fast is not verified") as refused:
        study_design(config)
    assert "mean_degree bias +0.051" in str(refused.value) and "20 seeds" in str(refused.value)
    # only verified cases: accepted; the time-step key of the new form is named
    study_design(dict(config, sizes={"A": [40, 60]}))
    config["presets"]["fast"]["overrides"]["time_step"] = 1.0
    with pytest.raises(StudyConfigError, match=r"^presets\.fast\.overrides\.time_step = 1\.0"):
        study_design(dict(config, sizes={"A": [40]}))


def test_a_placeholder_contract_says_so():
    config = small_config(preset="fast", sizes={"C": [60]})
    nan = float("nan")
    refusal = {"N": 60, "quantity": "several headlines", "bias": nan, "low": nan, "high": nan,
               "sd": nan}  # fmt: skip
    config["presets"]["fast"] = _contract_preset(status="placeholder", refused={"C": refusal})
    with pytest.raises(StudyConfigError) as refused:
        study_design(config)
    message = str(refused.value)
    assert "several headlines; its bias from the accurate reference is not measured yet" in message
    assert "PLACEHOLDERS, not measurements" in message


RESULTS_OUTSIDE = [
    ("../../etc", "'../../etc' is outside the project directory (it normalises to ../../etc)"),
    ("/etc", "'/etc' is an absolute path, outside the project directory"),
    ("results/test/../..", "'results/test/../..' is the project directory itself"),
    ("results/x/../../..", "is outside the project directory (it normalises to ..)"),
    ("results/te\nst", "holds the control character '\\n'"),
    ("", "expected a folder inside the project directory"),
]


@pytest.mark.parametrize("value, words", RESULTS_OUTSIDE)
def test_a_results_folder_outside_the_project_is_refused_naming_the_key(value, words):
    config = small_config()
    config["workflow"]["results"] = value
    with pytest.raises(StudyConfigError, match="^workflow.results: ") as info:
        study_design(config, check_parameters=False)
    assert words in str(info.value)
    assert "\n" not in str(info.value)


def test_an_absolute_results_folder_needs_the_opt_in_key():
    config = small_config()
    config["workflow"].update(results="/data/study/", allow_absolute_results=True)
    assert study_design(config, check_parameters=False).results == "/data/study"
    config["workflow"]["allow_absolute_results"] = "yes"
    with pytest.raises(StudyConfigError, match="workflow.allow_absolute_results: expected true"):
        study_design(config, check_parameters=False)
    # the shipped configs, and equivalent spellings of a folder inside the project
    for name, folder in (("config.yaml", "results"), ("config/test.yaml", "results/test")):
        assert study_design(yaml.safe_load((ROOT / name).read_text())).results == folder
    config = small_config()
    config["workflow"]["results"] = "./results/test/"
    assert study_design(config, check_parameters=False).results == "results/test"


def test_a_results_folder_on_an_existing_file_is_refused(tmp_path):
    from granet.study.config import check_results_location

    (tmp_path / "taken").write_text("a file")
    check_results_location("results/test", tmp_path)  # absent: made by the jobs
    with pytest.raises(StudyConfigError, match="^workflow.results: taken is an existing file"):
        check_results_location("taken", tmp_path)
    with pytest.raises(StudyConfigError, match=r"taken/test lies below .*taken, which is an exist"):
        check_results_location("taken/test", tmp_path)
    with pytest.raises(StudyConfigError, match="is an existing file"):
        check_results_location(str(tmp_path / "taken"), "/")


def test_integers_written_as_yaml_1_1_strings_are_numbers_on_every_path():
    """``seeds: 1e1``, ``max_steps: 1e5``: strings in YAML 1.1, the integers on the workflow's
    path (coercion, schema, design), granet gather's (design) and granet simulate's."""
    jsonschema = pytest.importorskip("jsonschema")
    from granet.cli.simulate import config_parameters
    from granet.study.config import coerce_config_numbers

    text = (ROOT / "config" / "test.yaml").read_text()
    for old, new in (
        ("seeds: 2\n", "seeds: 1e1\n"),
        ("  A: [64, 128]", "  A: [6.4e1, 128]"),
        ("  cell: square\n", "  cell: square\n  max_steps: 1e5\n  check_interval: 5e1\n"),
        ("  seed_block: 2", "  seed_block: 2e0"),
    ):
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    config = yaml.safe_load(text)
    assert config["seeds"] == "1e1" and config["dem"]["max_steps"] == "1e5"
    design = study_design(config)  # granet gather --config: the config as read
    assert design.seeds == tuple(range(10)) and design.sizes["A"] == (64, 128)
    assert design.seed_block == 2
    assert config["seeds"] == "1e1"  # the caller's config is not changed
    by_cli = config_parameters(yaml.safe_load(text), "A", {})
    assert by_cli.max_steps == 100000 and by_cli.check_interval == 50
    coerce_config_numbers(config)  # the workflow, before its schema
    validator = jsonschema.Draft202012Validator(yaml.safe_load(SCHEMA.read_text()))
    assert list(validator.iter_errors(config)) == []
    assert config["seeds"] == 10 and config["dem"]["max_steps"] == 100000
    assert simulation_parameters(config, "A") == by_cli
    # not an exact integer, or not a plain number: left for the checks to refuse by name
    for value in ("1.5e0", "1_0", "ten", "nan"):
        with pytest.raises(
            StudyConfigError, match=rf"seeds: expected an integer >= 1, got '{value}'"
        ):
            study_design({**yaml.safe_load(text), "seeds": value})


def test_study_file_is_the_default_or_the_configured_design_file():
    from granet.study.config import STUDY_FILE_DEFAULTS, study_file

    assert study_file({}, "percolation") == STUDY_FILE_DEFAULTS["percolation"]
    given = {"studies": {"percolation": "config/percolation-large.yaml"}}
    assert study_file(given, "percolation") == "config/percolation-large.yaml"
    assert study_file(given, "tradeoff") == STUDY_FILE_DEFAULTS["tradeoff"]


@pytest.mark.parametrize(
    ("studies", "study", "named"),
    [
        ({"percolation": ""}, "percolation", "studies.percolation"),
        ({"percolation": 3}, "percolation", "studies.percolation"),
        ({"percolaton": "x.yaml"}, "percolation", "percolaton"),
        ({}, "rigidity", "rigidity"),
        ("config/x.yaml", "percolation", "studies"),
    ],
)
def test_a_bad_studies_entry_is_refused_by_name(studies, study, named):
    from granet.study.config import StudyConfigError, study_file

    with pytest.raises(StudyConfigError, match=named):
        study_file({"studies": studies}, study)
