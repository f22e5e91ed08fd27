"""The diagram distances in the workflow's DAG: one job per pair of samples, beside the metric
jobs, read by gather (a dry run of the test config)."""

from __future__ import annotations

import re

import pytest

from .test_workflow import TEST_RESULTS, copy_workflow, planned_jobs, snakemake

pytestmark = pytest.mark.slow


def test_dry_run_has_a_distance_job_per_pair_of_samples(tmp_path):
    workdir = copy_workflow(tmp_path / "study")
    code, output = snakemake(workdir, "-n", "--cores", "2")
    assert code == 0, output[-3000:]
    jobs = planned_jobs(output)
    pairs = {(w["sample"], w["other"]) for rule, w in jobs if rule == "diagram_distances"}
    # samples A and E of config/test.yaml
    assert pairs == {("A", "A"), ("A", "E"), ("E", "E")}
    blocks = re.findall(r"input: (.*)\n\s+output: \S+/topology/A-E\.nc", output)
    assert len(blocks) == 1
    # the first threshold batch at the largest N of each sample (A runs at 64 and 128)
    read = [path for path in blocks[0].split(", ") if "/metrics/" in path]
    assert read == [
        f"{TEST_RESULTS}/metrics/A/N128/block0/f0.000-1.000.nc",
        f"{TEST_RESULTS}/metrics/E/N128/block0/f0.000-1.000.nc",
    ]
    gather = re.findall(r"rule gather:\n\s+input: (.*)\n", output)
    assert len(gather) == 1
    for first, second in pairs:
        assert f"{TEST_RESULTS}/topology/{first}-{second}.nc" in gather[0].split(", ")
