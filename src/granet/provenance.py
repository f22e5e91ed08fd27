"""Provenance of granet's outputs: which source made them."""

from __future__ import annotations

import subprocess
from pathlib import Path

from granet import __version__


def git_commit(default: str | None = None) -> str:
    """The source of the running granet: its git commit, or its version when it is not run from
    its own repository.

    The commit (with ``-dirty`` when tracked files outside ``results/`` have local changes) is
    that of the repository holding the granet package directory, and only if that repository's
    top is the granet project (the package is its ``src/granet``). A granet installed into
    site-packages inside some other repository (a virtual environment in a project folder)
    reports ``default``, by default ``"release <version>"``, not that repository's commit.
    """
    if default is None:
        default = f"release {__version__}"
    here = Path(__file__).resolve().parent

    def git(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run(["git", *args], cwd=here, capture_output=True, text=True, timeout=5)

    try:
        top = git("rev-parse", "--show-toplevel")
        if top.returncode != 0:
            return default
        package = Path(top.stdout.strip()) / "src" / "granet"
        if not package.is_dir() or package.resolve() != here:
            return default
        commit = git("rev-parse", "HEAD")
        if commit.returncode != 0:
            return default
        # the study's own outputs (results/) are tracked but are not source: a rerun that
        # rewrites them is still a run of this commit
        status = git("status", "--porcelain", "--untracked-files=no", "--", ":(top,exclude)results")
        dirty = "-dirty" if status.stdout.strip() else ""
        return commit.stdout.strip() + dirty
    except (OSError, subprocess.SubprocessError):
        return default
