"""Rule calibration_point: simulate, keep, analyze and measure every seed of one (setting,
sample, N) of the protocol scan."""

import os

os.environ.setdefault("NUMBA_NUM_THREADS", str(snakemake.threads))  # noqa: F821

from pathlib import Path  # noqa: E402

from granet.dem import SimulationParameters  # noqa: E402
from granet.joblog import job_log  # noqa: E402
from granet.study.calibration import run_point, write_point  # noqa: E402

packings = Path(snakemake.output.packings)  # noqa: F821
with job_log(snakemake.log[0]) as log:  # noqa: F821
    packings.mkdir(parents=True, exist_ok=True)
    block, point = run_point(
        SimulationParameters(**snakemake.params.parameters),  # noqa: F821
        snakemake.wildcards.sample,  # noqa: F821
        int(snakemake.wildcards.n),  # noqa: F821
        snakemake.params.seeds,  # noqa: F821
        snakemake.params.thresholds,  # noqa: F821
        lambda seed: packings / f"seed{seed}.nc",
        setting=snakemake.wildcards.setting,  # noqa: F821
        log=log.info,
    )
    write_point(point, block, snakemake.output.point, snakemake.output.block)  # noqa: F821
