"""Rule calibration_gather: every (setting, N) point into results/calibration.nc."""

from granet.joblog import job_log
from granet.study.calibration import calibration_design, gather, load_point, write_dataset

with job_log(snakemake.log[0]) as log:  # noqa: F821
    design = calibration_design(snakemake.params.config, snakemake.config)  # noqa: F821
    dataset = gather([load_point(path) for path in snakemake.input.points], design)  # noqa: F821
    write_dataset(dataset, snakemake.output[0])  # noqa: F821
    log.info("%s", dataset)
