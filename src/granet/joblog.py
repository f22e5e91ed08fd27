"""Log files of workflow jobs: what a job did, and why it failed, written to its log file.

A cluster job is read from its log, not from a console: :func:`job_log` sends the job's logging
records, its ``sys.stderr`` and the process's file descriptor 2 (messages of compiled libraries,
a fault handler's dump) to the log file, and on an exception writes the error message and the
traceback there before the exception goes on. :func:`simulation_progress` logs a long simulation's
phases as they happen.
"""

from __future__ import annotations

import contextlib
import faulthandler
import logging
import os
import sys
import time
import traceback
from collections.abc import Callable, Iterator
from pathlib import Path

#: name of the logger of workflow jobs
LOGGER = "granet.job"


@contextlib.contextmanager
def job_log(path: str | os.PathLike) -> Iterator[logging.Logger]:
    """Send a job's logging, stderr and fault dumps to the file ``path`` while the body runs.

    Yields the ``granet.job`` logger (records at INFO and above go to the file, with a time
    stamp). If the body raises, the file gets a line ``error: <Type>: <message>`` and the
    traceback, is flushed, and the exception is raised again (the job fails). The previous
    stderr, file descriptor 2 and logging handlers are restored on exit.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    log = open(path, "w", buffering=1)  # line-buffered: a killed job keeps what it wrote
    handler = logging.StreamHandler(log)
    handler.setFormatter(logging.Formatter("%(asctime)s %(levelname)s %(message)s"))
    root = logging.getLogger()
    old_level = root.level
    root.addHandler(handler)
    root.setLevel(logging.INFO)
    old_stderr = sys.stderr
    sys.stderr.flush()
    saved_fd = os.dup(2)
    os.dup2(log.fileno(), 2)
    sys.stderr = log
    faulthandler.enable(file=log)
    try:
        yield logging.getLogger(LOGGER)
    except BaseException as exc:
        log.write(f"error: {type(exc).__name__}: {exc}\n")
        traceback.print_exception(exc, file=log)
        raise
    finally:
        faulthandler.disable()
        log.flush()
        sys.stderr = old_stderr
        os.dup2(saved_fd, 2)
        os.close(saved_fd)
        root.removeHandler(handler)
        root.setLevel(old_level)
        log.close()


def simulation_progress(
    logger: logging.Logger, interval: float = 60.0, clock: Callable[[], float] = time.monotonic
) -> Callable[[dict], None]:
    """A progress callback for ``granet.dem.protocol.simulate_packing`` that logs as it goes.

    It logs a line at every phase change (compress-fast, compress, relax, done) and otherwise at
    most one line every ``interval`` seconds of wall-clock time: step, simulated time, packing
    fraction, wall pressure, kinetic energy per grain. Logging does not change the simulation.
    """
    last_phase: str | None = None
    last_time = -float("inf")

    def report(info: dict) -> None:
        nonlocal last_phase, last_time
        now = clock()
        if info["phase"] == last_phase and now - last_time < interval:
            return
        last_phase, last_time = info["phase"], now
        logger.info(
            "%s: step %d, t = %.4g tau, packing fraction %.4f, pressure %.4g, "
            "kinetic energy per grain %.3g",
            info["phase"],
            info["step"],
            info["time"],
            info["packing_fraction"],
            info["pressure"],
            info["kinetic_energy"],
        )

    return report
