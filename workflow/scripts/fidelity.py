"""Rule fidelity: the paper's statements against results/dataset.nc (granet.study.fidelity)."""

from granet.joblog import job_log
from granet.study.fidelity_report import write_report, write_report_html

with job_log(snakemake.log[0]) as log:  # noqa: F821
    write_report(snakemake.input.dataset, snakemake.output.doc)  # noqa: F821
    write_report_html(snakemake.output.doc, snakemake.output.html)  # noqa: F821
    log.info("wrote %s and %s", snakemake.output.doc, snakemake.output.html)  # noqa: F821
