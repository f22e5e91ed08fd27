"""Rule calibration_gather: every point and claims file of the protocol scan into
results/calibration.nc."""

from granet.joblog import job_log
from granet.study.calibration import (
    calibration_design,
    gather,
    load_claims,
    load_point,
    write_dataset,
)

with job_log(snakemake.log[0]) as log:  # noqa: F821
    design = calibration_design(snakemake.params.config, snakemake.config)  # noqa: F821
    points = {}
    for path in snakemake.input.points:  # noqa: F821
        point = load_point(path)
        points[(point.attrs["setting"], point.attrs["sample"], int(point.attrs["N"]))] = point
    claims = {}
    for path in snakemake.input.claims:  # noqa: F821
        found = load_claims(path)
        claims[(found.attrs["setting"], path.rsplit("/", 1)[-1].removesuffix(".nc"))] = found
    dataset = gather(points, claims, design)
    write_dataset(dataset, snakemake.output[0])  # noqa: F821
    log.info("%s", dataset)
