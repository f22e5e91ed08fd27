"""The trade study's Snakemake target: a dry run, a refused grid and a tiny real run."""

from __future__ import annotations

import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import yaml

from granet.study.tradeoff.dataset import load_tradeoff
from granet.study.tradeoff.grid import expand_grid

from .support import grid

ROOT = Path(__file__).resolve().parents[3]


def copy_workflow(target: Path, grid_config: dict | None = None) -> Path:
    """The Snakefile, workflow/ and config.yaml in ``target`` (the granet sources come from the
    installed package), with config/tradeoff.yaml or the given grid."""
    target.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "Snakefile", target / "Snakefile")
    shutil.copy(ROOT / "config.yaml", target / "config.yaml")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "workflow", target / "workflow", ignore=ignore)
    (target / "config").mkdir()
    if grid_config is None:
        shutil.copy(ROOT / "config" / "tradeoff.yaml", target / "config" / "tradeoff.yaml")
    else:
        (target / "config" / "tradeoff.yaml").write_text(yaml.safe_dump(grid_config))
    return target


def snakemake(workdir: Path, *args: str, timeout: int = 240):
    env = {k: v for k, v in os.environ.items() if k != "GRANET_TRADEOFF_CONFIG"}
    env["PYTHONWARNINGS"] = "ignore"
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "--directory", str(workdir), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        cwd=workdir,
    )
    return done.returncode, done.stdout + done.stderr


def job_counts(output: str) -> dict[str, int]:
    counts = {}
    for line in output.splitlines():
        match = re.match(r"^(tradeoff\w*)\s+(\d+)$", line.strip())
        if match:
            counts[match.group(1)] = int(match.group(2))
    return counts


def test_dry_run_plans_one_job_per_setting_and_size(tmp_path, paper):
    workdir = copy_workflow(tmp_path / "w")
    code, output = snakemake(workdir, "-n", "tradeoff")
    assert code == 0, output[-3000:]
    design = expand_grid(yaml.safe_load((ROOT / "config" / "tradeoff.yaml").read_text()), paper)
    counts = job_counts(output)
    assert counts["tradeoff_point"] == len(design.points())
    assert counts["tradeoff_gather"] == 1 and counts["tradeoff_report"] == 1


def test_an_unstable_grid_stops_before_any_job(tmp_path):
    bad = grid(vary={"time_step": [5.0e-3]})
    code, output = snakemake(copy_workflow(tmp_path / "w", bad), "-n", "tradeoff")
    assert code != 0
    assert "stability limit" in output and "vary.time_step[0]" in output
    assert "rule tradeoff_point" not in output


def test_tiny_real_run(tmp_path):
    tiny = grid(sizes=[64], seeds=2, vary={"neighbour_skin": [0.3]})
    workdir = copy_workflow(tmp_path / "w", tiny)
    code, output = snakemake(workdir, "--cores", "2", "tradeoff")
    assert code == 0, output[-3000:]
    ds = load_tradeoff(workdir / "results" / "tradeoff.nc")
    assert ds.sizes == {"setting": 2, "N": 1, "seed": 2}
    assert np.all(ds["jammed"].values == 1)
    k = ds["mean_degree"].values
    assert np.all((k > 2.5) & (k < 4.5)), k  # jammed frictional discs: 3 < <k> < 4
    phi = ds["packing_fraction"].values
    assert np.all((phi > 0.7) & (phi < 0.9)), phi
    assert np.all(ds["wall_seconds"].values > 0) and np.all(ds["steps"].values > 0)
    doc = (workdir / "results" / "tradeoff.md").read_text()
    assert "`neighbour_skin-0.3`" in doc
    assert (workdir / "results" / "figures" / "tradeoff.pdf").stat().st_size > 0
