"""The package as users install and cite it: one version, ``python -m granet``, typing marker."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import yaml

import granet

ROOT = Path(__file__).resolve().parents[1]


def test_citation_names_the_package_version():
    citation = yaml.safe_load((ROOT / "CITATION.cff").read_text(encoding="utf-8"))
    assert citation["version"] == granet.__version__
    assert citation["license"] == "MIT"
    assert "MIT License" in (ROOT / "LICENSE").read_text(encoding="utf-8")


def test_pyproject_takes_the_version_from_the_package():
    text = (ROOT / "pyproject.toml").read_text(encoding="utf-8")
    assert 'dynamic = ["version"]' in text and 'attr = "granet.__version__"' in text


def test_python_dash_m_granet_runs_the_command_line():
    result = subprocess.run(
        [sys.executable, "-m", "granet", "--help"], capture_output=True, text=True, timeout=120
    )
    assert result.returncode == 0
    assert "simulate" in result.stdout and "analyze" in result.stdout


def test_typing_marker_ships_with_the_package():
    assert (Path(granet.__file__).parent / "py.typed").exists()
