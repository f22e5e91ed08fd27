"""Rule percolation_point: simulate and measure one (sample, N) of the percolation study."""

import os

os.environ.setdefault("NUMBA_NUM_THREADS", str(snakemake.threads))  # noqa: F821

from granet.dem import SimulationParameters  # noqa: E402
from granet.joblog import job_log  # noqa: E402
from granet.study.percolation import run_point, write_point  # noqa: E402

with job_log(snakemake.log[0]) as log:  # noqa: F821
    point = run_point(
        SimulationParameters(**snakemake.params.parameters),  # noqa: F821
        int(snakemake.wildcards.n),  # noqa: F821
        snakemake.params.seeds,  # noqa: F821
        snakemake.params.grid,  # noqa: F821
        snakemake.params.cluster_thresholds,  # noqa: F821
        sample=snakemake.wildcards.sample,  # noqa: F821
        log=log.info,
    )
    write_point(point, snakemake.output[0])  # noqa: F821
