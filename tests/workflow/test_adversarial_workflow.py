"""The workflow's config check against a careless or hostile config, by dry runs of a copy of the
test study: a results folder outside the project directory or on an existing file stops Snakemake
before any job, naming workflow.results; numbers that YAML 1.1 leaves strings (``seeds: 2e0``,
``max_steps: 2e6``) plan the same jobs as the numbers."""

from __future__ import annotations

import pytest

from .test_workflow import copy_workflow, planned_jobs, snakemake

pytestmark = pytest.mark.slow


@pytest.fixture(scope="module")
def workdir(tmp_path_factory):
    return copy_workflow(tmp_path_factory.mktemp("adversarial-workflow"))


def variant_text(workdir, name: str, *changes: tuple[str, str]):
    """A copy of the test config with each text ``old`` (which must occur once) replaced."""
    text = (workdir / "test.yaml").read_text()
    for old, new in changes:
        assert text.count(old) == 1, old
        text = text.replace(old, new)
    path = workdir / f"{name}.yaml"
    path.write_text(text)
    return path


OUTSIDE = [
    ("parent", '"../../etc"', "'../../etc' is outside the project directory"),
    ("absolute", '"/etc"', "'/etc' is an absolute path"),
    ("up-and-back", '"results/test/../.."', "is the project directory itself"),
    ("newline", '"results/te\\nst"', "holds the control character '\\n'"),
]


@pytest.mark.parametrize("name, value, words", OUTSIDE, ids=[case[0] for case in OUTSIDE])
def test_a_results_folder_outside_the_project_stops_the_dry_run(workdir, name, value, words):
    path = variant_text(workdir, name, ("results: results/test", f"results: {value}"))
    code, output = snakemake(workdir, "-n", configfile=path, timeout=120)
    assert code != 0
    line = next((s for s in output.splitlines() if "workflow.results:" in s), output[-2000:])
    assert line.startswith("invalid config: workflow.results: "), line
    assert words in line, line
    assert not (workdir / "results").exists()


def test_a_results_folder_that_is_an_existing_file_stops_the_dry_run(workdir):
    occupied = workdir / "occupied"
    occupied.write_text("not a folder")
    try:
        path = variant_text(workdir, "on-a-file", ("results: results/test", "results: occupied"))
        code, output = snakemake(workdir, "-n", configfile=path, timeout=120)
        assert occupied.read_text() == "not a folder"
    finally:
        occupied.unlink()
    assert code != 0
    assert "invalid config: workflow.results: occupied is an existing file" in output, output[
        -2000:
    ]


def test_an_absolute_results_folder_is_taken_when_asked_for_by_name(workdir, tmp_path):
    elsewhere = tmp_path / "elsewhere"
    path = variant_text(
        workdir,
        "absolute-allowed",
        ("results: results/test", f"results: {elsewhere}\n  allow_absolute_results: true"),
    )
    code, output = snakemake(workdir, "-n", configfile=path, timeout=120)
    assert code == 0, output[-2000:]
    assert f"{elsewhere}/dataset.nc" in output
    assert not (workdir / "results").exists() and not elsewhere.exists()


def test_integers_written_as_yaml_1_1_strings_plan_the_same_jobs(workdir):
    path = variant_text(
        workdir,
        "numeric-strings",
        ("seeds: 2\n", "seeds: 2e0\n"),
        ("  A: [64, 128]", "  A: [6.4e1, 128]"),
        ("  cell: square\n", "  cell: square\n  max_steps: 2e6\n"),
    )
    code, output = snakemake(workdir, "-n", configfile=path, timeout=120)
    assert code == 0, output[-2000:]
    code, reference = snakemake(workdir, "-n", timeout=120)
    assert code == 0, reference[-2000:]
    assert sorted(map(str, planned_jobs(output))) == sorted(map(str, planned_jobs(reference)))
