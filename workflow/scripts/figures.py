"""Rule figures: the paper's ten figures (granet.figures.make_figures), PNG and PDF."""

import sys
from pathlib import Path

from granet.figures import make_figures

with open(snakemake.log[0], "w") as log:  # noqa: F821
    sys.stderr = log
    written = make_figures(
        snakemake.input.dataset,  # noqa: F821
        snakemake.input.packing,  # noqa: F821
        Path(snakemake.output[0]).parent,  # noqa: F821
        reference_sample=snakemake.params.reference_sample,  # noqa: F821
    )
    print("\n".join(map(str, written)), file=log)
