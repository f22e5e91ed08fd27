"""The Snakemake workflow: one end-to-end run of the test config, then dry runs of partial reruns,
bad configs stopped before any job, lint and report.

The workflow (Snakefile, workflow/, and the granet sources it tracks) is copied into a temporary
folder, so that the code-change tests can edit the tracked sources without touching the package.
"""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

ROOT = Path(__file__).resolve().parents[2]
TEST_CONFIG = ROOT / "config" / "test.yaml"
#: where the test study writes (config workflow.results): not the shipped results/
TEST_RESULTS = Path(yaml.safe_load(TEST_CONFIG.read_text())["workflow"]["results"])

pytestmark = pytest.mark.slow


def snakemake(workdir: Path, *args: str, configfile: Path | None = None, timeout: int = 300):
    """Run snakemake on the copied workflow; returns (returncode, stdout + stderr)."""
    command = [
        sys.executable,
        "-m",
        "snakemake",
        "--snakefile",
        str(workdir / "Snakefile"),
        "--directory",
        str(workdir),
        "--configfile",
        str(configfile or workdir / "test.yaml"),
        *args,
    ]
    env = dict(os.environ, PYTHONWARNINGS="ignore")
    done = subprocess.run(command, capture_output=True, text=True, timeout=timeout, env=env)
    return done.returncode, done.stdout + done.stderr


def copy_workflow(target: Path) -> Path:
    target.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "Snakefile", target / "Snakefile")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc", "*.nbi", "*.nbc")
    shutil.copytree(ROOT / "workflow", target / "workflow", ignore=ignore)
    shutil.copytree(ROOT / "src" / "granet", target / "src" / "granet", ignore=ignore)
    shutil.copy(TEST_CONFIG, target / "test.yaml")
    return target


def planned_jobs(output: str) -> list[tuple[str, dict[str, str]]]:
    """(rule, wildcards) of every job of a dry run, each job once (by its jobid)."""
    jobs: dict[str, tuple[str, dict[str, str]]] = {}
    rule, wildcards = None, {}
    for line in output.splitlines():
        match = re.match(r"^\s*(?:local)?rule (\w+):\s*$", line)
        if match:
            rule, wildcards = match.group(1), {}
            continue
        match = re.match(r"^\s+wildcards: (.*)$", line)
        if match and rule:
            # the same dict as the job's entry: "wildcards:" may come after "jobid:"
            wildcards.update(item.split("=", 1) for item in match.group(1).split(", "))
            continue
        match = re.match(r"^\s+jobid: (\d+)$", line)
        if match and rule:
            jobs[match.group(1)] = (rule, wildcards)
    return list(jobs.values())


def dry_run(workdir: Path, configfile: Path | None = None) -> list[tuple[str, dict[str, str]]]:
    code, output = snakemake(workdir, "-n", configfile=configfile)
    assert code == 0, output
    return planned_jobs(output)


def variant(workdir: Path, name: str, change) -> Path:
    """A copy of the test config changed by ``change(config)``."""
    config = yaml.safe_load((workdir / "test.yaml").read_text())
    change(config)
    path = workdir / f"{name}.yaml"
    path.write_text(yaml.safe_dump(config, sort_keys=False))
    return path


@pytest.fixture(scope="module")
def study_run(tmp_path_factory):
    """The test config run once, end to end, with two cores."""
    workdir = copy_workflow(tmp_path_factory.mktemp("study"))
    # generous limit: about 1 minute on an idle 2-core machine, much longer on a shared one
    code, output = snakemake(workdir, "--cores", "2", timeout=1500)
    assert code == 0, output[-5000:]
    return workdir


def test_end_to_end_dataset_and_figures(study_run):
    config = yaml.safe_load(TEST_CONFIG.read_text())
    assert TEST_RESULTS != Path("results")
    # the shipped results/ are left alone: nothing written beside the test study's folder
    written = {p.relative_to(study_run) for p in (study_run / "results").iterdir()}
    assert written == {TEST_RESULTS}, written
    with xr.open_dataset(study_run / TEST_RESULTS / "dataset.nc") as ds:
        ds = ds.load()
    assert list(ds["sample"].values) == ["A", "E"]
    assert ds["N"].values.tolist() == [64, 128]
    assert ds["seed"].values.tolist() == list(range(config["seeds"]))
    assert ds["f_milli"].values.tolist() == [0, 250, 500, 750, 1000, 1200, 1250, 1500, 1750, 2000]
    expected = [
        "degree_distribution", "mean_degree", "geodesic_distance", "geodesic_distance_norm",
        "diameter", "diameter_norm", "node_fraction", "largest_cluster_fraction",
        "cluster_size_distribution", "mean_cluster_size", "cluster_exponent", "mass_dimension",
        "box_dimension", "triangles", "clustering", "weak_degree_distribution",
        "strong_degree_distribution", "packing_fraction", "pressure", "mean_force",
    ]  # fmt: skip
    for name in expected:
        for suffix in ("", "_mean", "_sem"):
            assert name + suffix in ds, name + suffix
    # the fidelity report is written from that dataset (the test sizes hold few of its cases)
    report = (study_run / TEST_RESULTS / "fidelity.md").read_text(encoding="utf-8")
    assert report.startswith("# Fidelity report") and "| 3.3 |" in report
    # E is not run at N = 64: NaN, and the attributes say so
    assert ds["run"].sel(sample="E", N=64).item() == 0
    assert np.isnan(ds["mean_degree"].sel(sample="E", N=64)).all()
    assert "E/N=64" in ds.attrs["missing_combinations"]
    # the runs that are made hold physical values
    run = ds.sel(sample="A", N=128)
    assert ((run["packing_fraction"] > 0.5) & (run["packing_fraction"] < 1)).all()
    assert (run["mean_force"] > 0).all()
    np.testing.assert_allclose(run["degree_distribution"].sum("k"), 1.0, rtol=1e-9)
    assert (run["mean_degree"].sel(f=0) > 2).all()
    assert yaml.safe_load(ds.attrs["config"])["sizes"] == config["sizes"]
    for key in ("granet_version", "git_commit", "package_versions"):
        assert ds.attrs[key]
    for number in range(1, 11):
        for ext in ("png", "pdf"):
            path = study_run / TEST_RESULTS / "figures" / f"fig{number:02d}.{ext}"
            assert path.stat().st_size > 1000, path
    for rule in ("simulate", "metrics", "gather", "figures"):
        assert list((study_run / TEST_RESULTS / "logs" / rule).parent.glob(f"{rule}*")), rule
        assert list((study_run / TEST_RESULTS / "benchmarks").glob(f"{rule}*")), rule


def test_nothing_to_do_after_a_complete_run(study_run):
    assert dry_run(study_run) == []


def test_adding_a_threshold_reruns_only_its_batch(study_run):
    config = variant(
        study_run, "more-thresholds", lambda c: c["thresholds"].update(values=[1.2, 1.3])
    )
    jobs = dry_run(study_run, config)
    rules = sorted(rule for rule, _ in jobs)
    assert rules.count("simulate") == 0
    metric_batches = {w["batch"] for rule, w in jobs if rule == "metrics"}
    assert metric_batches == {"1.000-2.000"}
    assert rules.count("metrics") == 3  # A at 64 and 128, E at 128; one seed block
    assert {"gather", "figures", "fidelity"} <= set(rules)


def test_adding_seeds_runs_only_their_simulations(study_run):
    config = variant(study_run, "more-seeds", lambda c: c.update(seeds=3))
    jobs = dry_run(study_run, config)
    simulated = {(w["sample"], w["n"], w["seed"]) for rule, w in jobs if rule == "simulate"}
    assert simulated == {("A", "64", "2"), ("A", "128", "2"), ("E", "128", "2")}
    blocks = {w["block"] for rule, w in jobs if rule == "metrics"}
    assert blocks == {"1"}  # the new seed's block only; block 0 is not recomputed
    assert {rule for rule, _ in jobs} == {
        "simulate",
        "metrics",
        "diagram_distances",
        "gather",
        "figures",
        "fidelity",
        "all",
    }


def test_changing_a_sample_parameter_reruns_only_that_sample(study_run):
    config = variant(study_run, "e-friction", lambda c: c["samples"]["E"].update(friction=0.3))
    jobs = dry_run(study_run, config)
    simulated = {(w["sample"], w["n"]) for rule, w in jobs if rule == "simulate"}
    assert simulated == {("E", "128")}
    assert {w["sample"] for rule, w in jobs if rule == "metrics"} == {"E"}
    assert sum(rule == "simulate" for rule, _ in jobs) == 2


@pytest.mark.parametrize(
    "source, rule, other",
    [("network/degree.py", "metrics", "simulate"), ("dem/parameters.py", "simulate", None)],
)
def test_changing_granet_code_reruns_the_rules_that_use_it(study_run, source, rule, other):
    path = study_run / "src" / "granet" / source
    original = path.read_text()
    try:
        path.write_text(original + "\n# an edit\n")
        jobs = dry_run(study_run)
    finally:
        path.write_text(original)
    rules = [r for r, _ in jobs]
    expected = {"metrics": 6, "simulate": 6}[rule]
    assert rules.count(rule) == expected
    if other:
        assert rules.count(other) == 0
    assert dry_run(study_run) == []  # content restored: nothing to do again


def test_report_holds_the_figures(study_run):
    report = study_run / "report.zip"
    code, output = snakemake(study_run, "--report", str(report))
    assert code == 0, output[-3000:]
    import zipfile

    with zipfile.ZipFile(report) as archive:
        names = archive.namelist()
        pages = " ".join(
            archive.read(name).decode("utf-8", "replace")
            for name in names
            if name.endswith((".html", ".js"))
        )
    assert sum(name.endswith(".png") and "fig" in name for name in names) >= 10
    # beyond the paper, the headline result and the front page's description of the workflow
    for stem in ("topology.png", "dimensions.png", "rigidity.png", "fidelity.html"):
        assert any(name.endswith(stem) for name in names), stem
    assert "diagram_distances" in pages and "Zuriguel" in pages


BAD_CONFIGS = [
    ("unknown-sample", lambda c: c["sizes"].update(Q=[64]), "sizes.Q"),
    ("negative-n", lambda c: c["sizes"].update(A=[-64]), "sizes.A[0]"),
    ("non-integer-n", lambda c: c["sizes"].update(A=[64.5]), "sizes.A[0]"),
    (
        "thresholds-order",
        lambda c: c["thresholds"].update(values=[1.5, 1.2]),
        "thresholds.values[1]",
    ),
    ("misspelled-key", lambda c: c["samples"]["A"].update(frction=0.3), "samples.A.frction"),
    ("wrong-type", lambda c: c.update(seeds="many"), "seeds"),
    ("unknown-preset", lambda c: c.update(preset="turbo"), "preset"),
]


@pytest.mark.parametrize("name, change, key", BAD_CONFIGS, ids=[b[0] for b in BAD_CONFIGS])
def test_bad_config_stops_before_any_job(tmp_path, name, change, key):
    workdir = copy_workflow(tmp_path / "wf")
    config = variant(workdir, name, change)
    code, output = snakemake(workdir, "--cores", "1", configfile=config, timeout=120)
    assert code != 0
    assert key in output, output[-2000:]
    assert "expected" in output
    assert not (workdir / "results").exists() and not (workdir / TEST_RESULTS).exists()


#: the one lint the workflow leaves: granet's jobs run in the environment that installs granet
#: (pip, README); a per-rule conda environment would have to install granet itself
CONDA_LINT = "Specify a conda environment or container for each rule."


def test_lint_is_clean_but_for_per_rule_environments():
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "--lint", "--snakefile", str(ROOT / "Snakefile")],
        capture_output=True,
        text=True,
        cwd=ROOT,
        timeout=120,
    )
    output = done.stdout + done.stderr
    lints = [line.strip() for line in output.splitlines() if line.startswith("    * ")]
    assert lints, output  # the linter ran
    assert set(lints) == {f"* {CONDA_LINT}:"}, output
    assert "Lints for snakefile" not in output, output
