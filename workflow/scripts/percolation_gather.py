"""Rule percolation_gather: every (sample, N) point and the scaling estimates in one dataset."""

from granet.joblog import job_log
from granet.study.percolation import gather, load_point, percolation_design, write_dataset

with job_log(snakemake.log[0]) as log:  # noqa: F821
    design = percolation_design(snakemake.params.config, snakemake.config)  # noqa: F821
    points = [load_point(path) for path in snakemake.input.points]  # noqa: F821
    dataset = gather(points, design, log=log.warning)
    write_dataset(dataset, snakemake.output[0])  # noqa: F821
    log.info("%s", dataset)
