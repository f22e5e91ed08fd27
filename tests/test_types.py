"""The package type-checks: mypy, at the strictness stated in pyproject.toml, finds no error in
src/granet (the files and options come from ``[tool.mypy]``)."""

from __future__ import annotations

import re
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_configuration_checks_the_package():
    config = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["mypy"]
    assert config["files"] == ["src/granet"]
    assert config["python_version"] == "3.11"
    assert config["check_untyped_defs"] is True


def test_mypy_finds_no_error_in_the_package():
    pytest.importorskip("mypy", reason="mypy comes with the test extra: pip install '.[test]'")
    # the cache (.mypy_cache, ignored by git) makes a second run take seconds; a cold run of the
    # whole package takes about 15 s of one core
    result = subprocess.run(
        [sys.executable, "-m", "mypy", "--config-file", "pyproject.toml"],
        cwd=ROOT,
        capture_output=True,
        text=True,
        timeout=600,
    )
    report = result.stdout + result.stderr
    assert result.returncode == 0, f"mypy found errors in src/granet:\n{report}"
    checked = re.search(r"no issues found in (\d+) source files", report)
    assert checked and int(checked.group(1)) > 50, report
