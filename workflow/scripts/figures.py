"""Rule figures: the paper's ten figures, the topology and the rigidity figure
(granet.figures.make_figures), PNG and PDF."""

from pathlib import Path

from granet.figures import make_figures
from granet.joblog import job_log

with job_log(snakemake.log[0]) as log:  # noqa: F821
    written = make_figures(
        snakemake.input.dataset,  # noqa: F821
        snakemake.input.packing,  # noqa: F821
        Path(snakemake.output[0]).parent,  # noqa: F821
        reference_sample=snakemake.params.reference_sample,  # noqa: F821
    )
    log.info("wrote\n%s", "\n".join(map(str, written)))
