"""Job logs of the workflow: a failing job's log holds the error message and the traceback.

The Snakemake run uses a one-packing target of the test config with ``dem.max_steps: 10``, so the
simulation fails at once (no compression can jam in 10 steps).
"""

from __future__ import annotations

import logging
import os
import sys

import pytest
import yaml

from granet.joblog import job_log, simulation_progress

from .test_workflow import TEST_RESULTS, copy_workflow, snakemake


def test_job_log_holds_the_error_and_the_traceback(tmp_path):
    path = tmp_path / "logs" / "job.log"
    stderr_before = sys.stderr
    handlers_before = list(logging.getLogger().handlers)
    with pytest.raises(ZeroDivisionError):
        with job_log(path) as log:
            log.info("starting")
            print("to stderr", file=sys.stderr)
            os.write(2, b"to file descriptor 2\n")
            1 / 0  # noqa: B018
    text = path.read_text()
    assert "INFO starting" in text
    assert "to stderr" in text and "to file descriptor 2" in text
    assert "error: ZeroDivisionError: division by zero" in text
    assert "Traceback (most recent call last)" in text and "1 / 0" in text
    assert sys.stderr is stderr_before
    assert logging.getLogger().handlers == handlers_before


def test_simulation_progress_logs_phase_changes_and_every_interval(caplog):
    now = [0.0]
    report = simulation_progress(
        logging.getLogger("granet.job"), interval=60.0, clock=lambda: now[0]
    )
    info = dict(step=0, time=0.0, packing_fraction=0.5, pressure=0.0, kinetic_energy=1.0)
    calls = [
        (0, "compress-fast"), (10, "compress-fast"), (20, "compress"), (70, "compress"),
        (85, "compress"), (90, "relax"), (91, "done"),
    ]  # fmt: skip
    with caplog.at_level(logging.INFO, logger="granet.job"):
        for t, phase in calls:
            now[0] = t
            report(dict(info, phase=phase, step=t))
    logged = [(r.getMessage().split(":")[0], r.getMessage().split()[2]) for r in caplog.records]
    # a line at each phase change, and one more after 60 s in a phase (85 - 20 > 60), not at 70
    assert logged == [("compress-fast", "0,"), ("compress", "20,"), ("compress", "85,"),
                      ("relax", "90,"), ("done", "91,")]  # fmt: skip


@pytest.mark.slow
def test_failing_simulation_job_leaves_its_error_in_the_log(tmp_path):
    workdir = copy_workflow(tmp_path / "study")
    config = yaml.safe_load((workdir / "test.yaml").read_text())
    config["dem"]["max_steps"] = 10
    (workdir / "test.yaml").write_text(yaml.safe_dump(config))
    code, output = snakemake(workdir, "--cores", "1", f"{TEST_RESULTS}/packings/A/N64/seed0.nc")
    assert code != 0, output
    log = workdir / TEST_RESULTS / "logs" / "simulate" / "A" / "N64" / "seed0.log"
    text = log.read_text()
    assert "error: SimulationError: no jammed state after max_steps = 10 steps" in text, text
    assert "Traceback (most recent call last)" in text
    assert "simulate sample A, N=64, seed=0" in text
    assert not (workdir / TEST_RESULTS / "packings" / "A" / "N64" / "seed0.nc").exists()


@pytest.mark.slow
def test_metrics_job_reading_a_truncated_packing_says_so_in_its_log(tmp_path):
    workdir = copy_workflow(tmp_path / "study")
    packings = [workdir / TEST_RESULTS / "packings" / "A" / "N64" / f"seed{s}.nc" for s in (0, 1)]
    targets = [str(p.relative_to(workdir)) for p in packings]
    code, output = snakemake(workdir, "--cores", "1", *targets)
    assert code == 0, output
    data = packings[1].read_bytes()
    packings[1].write_bytes(data[: len(data) // 2])  # a copy cut short
    metrics = f"{TEST_RESULTS}/metrics/A/N64/block0/f0.000-1.000.nc"
    code, output = snakemake(workdir, "--rerun-triggers", "mtime", "--cores", "1", metrics)
    assert code != 0, output
    text = (workdir / TEST_RESULTS / "logs/metrics/A/N64/block0/f0.000-1.000.log").read_text()
    assert f"error: GranetFileError: {targets[1]}: not a readable netCDF file" in text, text
    assert "Traceback (most recent call last)" in text
    assert not (workdir / metrics).exists()
