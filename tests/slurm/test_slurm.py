"""The study on a live single-node Slurm cluster (opt-in: GRANET_SLURM_TEST=1).

Runs .ci/slurm-check.sh, which installs slurm-wlm and munge if missing (root), starts munged,
slurmctld and slurmd on localhost, runs config/test.yaml through Snakemake's Slurm executor
with profiles/slurm, runs it locally, compares the outputs and stops its daemons by PID.
"""

from __future__ import annotations

import os
import subprocess
from pathlib import Path

import pytest

REPOSITORY = Path(__file__).resolve().parents[2]
SCRIPT = REPOSITORY / ".ci" / "slurm-check.sh"


@pytest.mark.skipif(
    os.environ.get("GRANET_SLURM_TEST") != "1",
    reason="live Slurm proof is opt-in: set GRANET_SLURM_TEST=1 (root; installs slurm-wlm and "
    "munge if missing; a few minutes); or run .ci/slurm-check.sh",
)
def test_cluster_run_equals_local_run():
    result = subprocess.run(
        ["bash", str(SCRIPT)],
        cwd=REPOSITORY,
        stdout=subprocess.PIPE,
        stderr=subprocess.STDOUT,  # one stream, in order: the verdict is the last line
        text=True,
        timeout=2400,
        check=False,
    )
    output = result.stdout
    print(output)  # the script's timed log: shown with pytest -rP or -s
    last_line = output.strip().splitlines()[-1] if output.strip() else ""
    assert result.returncode == 0, output[-6000:]
    assert last_line.startswith("slurm-check: PASS"), output[-6000:]
