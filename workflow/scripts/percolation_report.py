"""Rule percolation_report: the estimates' table (<results>/<name>.md) and the two figures
(granet.figures.percolation)."""

from granet.figures.percolation import plot_collapse, plot_wrapping
from granet.io import write_text_atomic
from granet.joblog import job_log
from granet.study.percolation import load_dataset, report

with job_log(snakemake.log[0]):  # noqa: F821
    dataset = load_dataset(snakemake.input[0])  # noqa: F821
    name = dataset.attrs["name"]
    config = "config/percolation.yaml" if name == "percolation" else f"the config named {name}"
    write_text_atomic(
        f"# The force-network percolation study ({name})\n\nMade by `snakemake --cores 2 "
        f"percolation` from {snakemake.input[0]} ({config}); what it means: "  # noqa: F821
        "docs/percolation.md.\n\n" + report(dataset),
        snakemake.output.doc,  # noqa: F821
    )
    plot_wrapping(dataset, snakemake.output.wrapping)  # noqa: F821
    plot_collapse(dataset, snakemake.output.collapse)  # noqa: F821
