"""Rule calibration_report: the scan's report (results/calibration.md) and figure."""

from granet.figures.calibration import plot
from granet.io import write_text_atomic
from granet.joblog import job_log
from granet.study.calibration import report

with job_log(snakemake.log[0]):  # noqa: F821
    import xarray as xr

    dataset = xr.load_dataset(snakemake.input[0])  # noqa: F821
    write_text_atomic(
        "# The protocol calibration\n\nMade by `snakemake --cores 2 calibration` "
        "(config/calibration.yaml); the rule and what it means: docs/calibration.md.\n\n"
        + report(dataset),
        snakemake.output.doc,  # noqa: F821
    )
    plot(dataset, snakemake.output.png)  # noqa: F821
