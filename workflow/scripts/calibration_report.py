"""Rule calibration_report: the scan's table (results/calibration.md) and figure."""

from granet.io import write_text_atomic
from granet.joblog import job_log
from granet.study.calibration import plot, report
from granet.study.config import simulation_parameters

with job_log(snakemake.log[0]):  # noqa: F821
    import xarray as xr

    dataset = xr.load_dataset(snakemake.input[0])  # noqa: F821
    default = simulation_parameters(snakemake.config, "A")  # noqa: F821
    write_text_atomic(
        "# The protocol calibration\n\nMade by `snakemake --cores 2 calibration` "
        "(config/calibration.yaml); what it means: docs/calibration.md.\n\n"
        + report(dataset, (default.stopping, default.target_pressure)),
        snakemake.output.doc,  # noqa: F821
    )
    plot(dataset, snakemake.output.png)  # noqa: F821
