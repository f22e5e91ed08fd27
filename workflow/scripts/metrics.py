"""Rule metrics: network metrics of a seed block over a threshold batch (granet.study)."""

import os

os.environ.setdefault("NUMBA_NUM_THREADS", str(snakemake.threads))  # noqa: F821

from granet.joblog import job_log  # noqa: E402
from granet.study.blocks import analyze_block, write_block  # noqa: E402

with job_log(snakemake.log[0]) as log:  # noqa: F821
    block = analyze_block(
        snakemake.input.packings,  # noqa: F821
        snakemake.params.seeds,  # noqa: F821
        snakemake.params.thresholds,  # noqa: F821
        snakemake.wildcards.sample,  # noqa: F821
        int(snakemake.wildcards.n),  # noqa: F821
    )
    write_block(block, snakemake.output[0])  # noqa: F821
    log.info("%d packings x %d thresholds", len(snakemake.params.seeds), block.sizes["f"])  # noqa: F821
