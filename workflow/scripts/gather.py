"""Rule gather: every metric block into results/dataset.nc (granet.study.gather)."""

import sys

import yaml

from granet.study.dataset import gather, write_dataset

with open(snakemake.log[0], "w") as log:  # noqa: F821
    sys.stderr = log
    config = yaml.safe_load(snakemake.params.config)  # noqa: F821
    dataset = gather(snakemake.input.blocks, config)  # noqa: F821
    write_dataset(dataset, snakemake.output[0])  # noqa: F821
    print(dataset, file=log)
