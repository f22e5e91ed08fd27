"""Rule gather: every metric block into results/dataset.nc (granet.study.gather)."""

import yaml

from granet.joblog import job_log
from granet.study.dataset import gather, write_dataset

with job_log(snakemake.log[0]) as log:  # noqa: F821
    config = yaml.safe_load(snakemake.params.config)  # noqa: F821
    dataset = gather(snakemake.input.blocks, config, workers=snakemake.threads)  # noqa: F821
    write_dataset(dataset, snakemake.output[0])  # noqa: F821
    log.info("wrote %s:\n%s", snakemake.output[0], dataset)  # noqa: F821
