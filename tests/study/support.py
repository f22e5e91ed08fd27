"""Paths and workflow helpers shared by the study tests."""

import os
import shutil
import subprocess
import sys
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[2]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def copy_workflow(target: Path, configs: dict[str, dict | Path]) -> Path:
    """The Snakefile, workflow/ and config.yaml in ``target`` (the granet sources come from the
    installed package), and the files of ``configs``: a path under ``target`` -> a mapping
    (written as YAML) or a file to copy."""
    target.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "Snakefile", target / "Snakefile")
    shutil.copy(ROOT / "config.yaml", target / "config.yaml")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "workflow", target / "workflow", ignore=ignore)
    for name, content in configs.items():
        path = target / name
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(content, Path):
            shutil.copy(content, path)
        else:
            path.write_text(yaml.safe_dump(content))
    return target


def snakemake(workdir: Path, *args: str, timeout: int) -> tuple[int, str]:
    """Run snakemake in ``workdir``; returns (returncode, stdout + stderr)."""
    env = dict(os.environ)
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
