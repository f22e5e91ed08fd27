"""Rule metrics: network metrics of a seed block over a threshold batch (granet.study)."""

import os
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", str(snakemake.threads))  # noqa: F821

from granet.study.blocks import analyze_block, write_block  # noqa: E402

with open(snakemake.log[0], "w") as log:  # noqa: F821
    sys.stderr = log
    block = analyze_block(
        snakemake.input.packings,  # noqa: F821
        snakemake.params.seeds,  # noqa: F821
        snakemake.params.thresholds,  # noqa: F821
        snakemake.wildcards.sample,  # noqa: F821
        int(snakemake.wildcards.n),  # noqa: F821
    )
    write_block(block, snakemake.output[0])  # noqa: F821
    print(f"{len(snakemake.params.seeds)} packings x {block.sizes['f']} thresholds", file=log)  # noqa: F821
