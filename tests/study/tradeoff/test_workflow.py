"""The trade study's Snakemake target: a dry run of the shipped grid, refused grids, the preset
contract refusing a sample, and a tiny real run."""

from __future__ import annotations

import re
from pathlib import Path

import numpy as np
import pytest
import yaml

from granet.io import load_packing
from granet.study.tradeoff.design import workflow_design
from granet.study.tradeoff.gather import load_tradeoff

from .. import support as study_support
from .support import ROOT, THRESHOLDS


def copy_workflow(target: Path, grid_config: dict | None = None) -> Path:
    """The workflow in ``target`` with config/test.yaml and config/tradeoff.yaml or the given
    grid."""
    grid = ROOT / "config" / "tradeoff.yaml" if grid_config is None else grid_config
    configs = {"config/test.yaml": ROOT / "config" / "test.yaml", "config/tradeoff.yaml": grid}
    return study_support.copy_workflow(target, configs)


def snakemake(workdir: Path, *args: str, timeout: int = 240):
    return study_support.snakemake(workdir, *args, timeout=timeout)


def job_counts(output: str) -> dict[str, int]:
    counts = {}
    for line in output.splitlines():
        match = re.match(r"^(tradeoff\w*)\s+(\d+)$", line.strip())
        if match:
            counts[match.group(1)] = int(match.group(2))
    return counts


def test_dry_run_plans_one_job_per_point(tmp_path):
    workdir = copy_workflow(tmp_path / "w")
    code, output = snakemake(workdir, "-n", "tradeoff")
    assert code == 0, output[-3000:]
    design = workflow_design(
        yaml.safe_load((ROOT / "config" / "tradeoff.yaml").read_text()),
        yaml.safe_load((ROOT / "config.yaml").read_text()),
    )
    counts = job_counts(output)
    assert counts["tradeoff_point"] == len(design.points())
    assert counts["tradeoff_gather"] == 1 and counts["tradeoff_report"] == 1
    assert "results/tradeoff/points/fast/C/N2048.nc" in output


def test_an_unstable_grid_stops_the_trade_target_before_any_job(tmp_path):
    bad = {"cases": {"A": [64]}, "seeds": 2, "thresholds": THRESHOLDS,
           "vary": {"time_step": [5.0e-3]}}  # fmt: skip
    # the grid file is the one studies.tradeoff names (config/tradeoff.yaml stays the shipped one)
    workdir = copy_workflow(tmp_path / "w")
    (workdir / "config" / "unstable.yaml").write_text(yaml.safe_dump(bad))
    code, output = snakemake(
        workdir, "-n", "tradeoff", "--config", "studies={tradeoff: config/unstable.yaml}"
    )
    assert code != 0
    assert "config/unstable.yaml" in output
    assert "stability limit" in output and "vary.time_step[0]" in output
    assert "rule tradeoff_point" not in output


def test_a_missing_grid_file_stops_the_trade_target(tmp_path):
    workdir = copy_workflow(tmp_path / "w")
    studies = "studies={tradeoff: config/none.yaml}"
    code, output = snakemake(workdir, "-n", "tradeoff", "--config", studies)
    assert code != 0 and "needs its grid file config/none.yaml" in output


@pytest.mark.parametrize("study", ["calibration", "tradeoff"])
def test_the_rule_file_takes_its_design_file_from_the_study_config(study):
    # the design file is a config key (studies.<study>), never the environment
    text = (ROOT / "workflow" / "rules" / f"{study}.smk").read_text()
    assert "environ" not in text and "getenv" not in text
    assert not re.search(r"^import os\b", text, flags=re.M)
    assert f'study_file(config, "{study}")' in text
    # every path it writes is under the study's results folder
    assert '"results/' not in text
    assert not re.search(r"^def ", text, flags=re.M)  # .smk files hold no named functions


def test_a_study_config_the_grid_is_not_made_for_runs_its_own_targets(tmp_path):
    # config/test.yaml has neither samples B-D nor the preset fast of the shipped grid
    workdir = copy_workflow(tmp_path / "w")
    code, output = snakemake(workdir, "-n", "--configfile", "config/test.yaml")
    assert code == 0, output[-3000:]
    code, output = snakemake(workdir, "-n", "tradeoff", "--configfile", "config/test.yaml")
    assert code != 0 and "invalid trade-study grid" in output
    assert "unknown sample 'B'" in output


def test_the_fast_preset_refuses_the_samples_its_contract_does_not_verify(tmp_path):
    workdir = copy_workflow(tmp_path / "w")
    # the shipped contract (results/tradeoff.md) verifies every case of config.yaml
    code, output = snakemake(workdir, "-n", "--config", "preset=fast")
    assert code == 0, output[-3000:]
    assert "rule simulate" in output
    # a size it was not measured at is refused before any job, naming what was verified
    config = yaml.safe_load((workdir / "config.yaml").read_text())
    config["sizes"]["C"] = [1024, 2048]
    (workdir / "config" / "wider.yaml").write_text(yaml.safe_dump(config))
    code, output = snakemake(
        workdir, "-n", "--configfile", "config/wider.yaml", "--config", "preset=fast"
    )
    assert code != 0
    assert "preset fast is not verified" in output
    assert (
        "sample C at N = 1024: not verified (verified: A at N = 512, 1024, 2048; "
        "B at N = 512, 1024, 2048; C at N = 2048; D at N = 2048; E at N = 2048)"
    ) in output
    assert "PLACEHOLDERS" not in output  # the shipped contract is a measurement
    assert "rule simulate" not in output
    code, output = snakemake(workdir, "-n", "--configfile", "config/wider.yaml")
    assert code == 0, output[-3000:]  # preset paper: no contract, nothing refused


def tiny_grid(vary: dict) -> dict:
    """A grid of one case (A, N = 64), two seeds, an accurate reference and the knobs ``vary``."""
    return {
        "cases": {"A": [64]},
        "seeds": 2,
        "thresholds": THRESHOLDS,
        "reference": "accurate",
        "settings": {"accurate": {"overrides": {"time_step": 5.0e-5}}},
        "vary": vary,
    }


def test_tiny_real_run(tmp_path):
    # three seeds, the reference at two of them (a setting's own seeds, through the rule's
    # params, the point files and the gather)
    grid = dict(tiny_grid({"neighbour_skin": [0.3]}), seeds=3)
    grid["settings"]["accurate"]["seeds"] = 2
    workdir = copy_workflow(tmp_path / "w", grid)
    code, output = snakemake(workdir, "--cores", "2", "tradeoff")
    assert code == 0, output[-3000:]
    ds = load_tradeoff(workdir / "results" / "tradeoff.nc")
    assert ds.sizes == {"setting": 3, "case": 1, "seed": 3}
    assert list(ds["setting"].values) == ["accurate", "paper", "neighbour_skin-0.3"]
    assert list(ds["seed_count"].values) == [2, 3, 3]
    assert np.isnan(ds["jammed"].values[0, 0, 2]) and np.isnan(ds["mean_degree"].values[0, 0, 2])
    ds = ds.isel(setting=[1, 2])  # the seeds every setting ran
    assert np.all(ds["jammed"].values == 1)
    k = ds["mean_degree"].values
    assert np.all((k > 2.5) & (k < 4.5)), k  # jammed frictional discs: 3 < <k> < 4
    phi = ds["packing_fraction"].values
    assert np.all((phi > 0.7) & (phi < 0.9)), phi
    assert np.all(ds["cpu_seconds"].values > 0) and np.all(ds["steps"].values > 0)
    doc = (workdir / "results" / "tradeoff.md").read_text()
    assert "`neighbour_skin-0.3`" in doc and "Reference `accurate`" in doc
    assert "run at fewer seeds: `accurate` at 2 (seeds 0, 1)" in doc
    assert (workdir / "results" / "figures" / "tradeoff.pdf").stat().st_size > 0


def test_a_setting_equal_to_the_studys_reads_the_studys_packings(tmp_path):
    # config/test.yaml runs preset quick (time step 2e-4) on A at N = 64, seeds 0 and 1: the
    # grid's one-knob setting time_step = 2e-4 is the study's own, so its point analyses the
    # study's packings (made by rule simulate) instead of simulating its seeds again
    workdir = copy_workflow(tmp_path / "w", tiny_grid({"time_step": [2.0e-4]}))
    code, output = snakemake(
        workdir, "--cores", "2", "tradeoff", "--configfile", "config/test.yaml"
    )
    assert code == 0, output[-3000:]
    assert re.search(
        r"rule simulate:\s*\n.*\n\s*output: results/test/packings/A/N64/seed0\.nc", output
    )
    # every output under the study's results folder (config/test.yaml: results/test)
    results = workdir / "results" / "test"
    assert not (workdir / "results" / "tradeoff.nc").exists()
    assert (results / "tradeoff.md").is_file() and (results / "figures" / "tradeoff.png").is_file()
    ds = load_tradeoff(results / "tradeoff.nc")
    point = ds.sel(setting="time_step-0.0002", case="A/64")
    for seed in (0, 1):
        packing = load_packing(results / "packings" / "A" / "N64" / f"seed{seed}.nc")
        # the protocol's own CPU time is the packing's: read, not measured by a second run
        assert float(point["cpu_seconds"].sel(seed=seed)) == float(packing.attrs["cpu_seconds"])
        assert float(point["steps"].sel(seed=seed)) == float(packing.attrs["steps"])
    log = (results / "logs" / "tradeoff" / "paper" / "A" / "N64.log").read_text()
    assert "seed=0" in log  # paper (time step 1e-4) is not the study's: simulated
