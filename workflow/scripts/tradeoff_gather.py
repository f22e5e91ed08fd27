"""Rule tradeoff_gather: every (setting, sample, N) point into results/tradeoff.nc."""

import sys
import traceback

from granet.study.tradeoff.design import workflow_design
from granet.study.tradeoff.gather import gather, write_tradeoff
from granet.study.tradeoff.measure import load_point

with open(snakemake.log[0], "w") as log:  # noqa: F821
    sys.stderr = log
    try:
        design = workflow_design(snakemake.params.grid, snakemake.params.study)  # noqa: F821
        points = [load_point(path) for path in snakemake.input.points]  # noqa: F821
        dataset = gather(points, design)
        write_tradeoff(dataset, snakemake.output[0])  # noqa: F821
        print(dataset, file=log)
    except Exception:
        traceback.print_exc(file=log)  # the log is closed before Python would print it
        raise
