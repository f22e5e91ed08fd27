"""Rule calibration_point: simulate and measure one (setting, N) of the calibration, every seed."""

import os

os.environ.setdefault("NUMBA_NUM_THREADS", str(snakemake.threads))  # noqa: F821

from granet.dem import SimulationParameters  # noqa: E402
from granet.joblog import job_log  # noqa: E402
from granet.study.calibration import run_point, write_point  # noqa: E402

with job_log(snakemake.log[0]) as log:  # noqa: F821
    point = run_point(
        SimulationParameters(**snakemake.params.parameters),  # noqa: F821
        int(snakemake.wildcards.n),  # noqa: F821
        snakemake.params.seeds,  # noqa: F821
        snakemake.params.thresholds,  # noqa: F821
        setting=snakemake.wildcards.setting,  # noqa: F821
        log=log.info,
    )
    write_point(point, snakemake.output[0])  # noqa: F821
