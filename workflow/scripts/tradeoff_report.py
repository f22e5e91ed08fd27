"""Rule tradeoff_report: the trade figure and results/tradeoff.md from results/tradeoff.nc."""

import sys
import traceback
from pathlib import Path

from granet.figures.tradeoff import plot_tradeoff
from granet.io import write_text_atomic
from granet.study.tradeoff.gather import load_tradeoff
from granet.study.tradeoff.report import render_document

with open(snakemake.log[0], "w") as log:  # noqa: F821
    sys.stderr = log
    try:
        dataset = load_tradeoff(snakemake.input[0])  # noqa: F821
        plot_tradeoff(dataset, [snakemake.output.png, snakemake.output.pdf])  # noqa: F821
        # the same-moment paper/fast timing, if measured (benchmarks/study/tradeoff_timing.py)
        timing = snakemake.input.timing  # noqa: F821
        text = Path(timing[0]).read_text() if timing else None
        write_text_atomic(render_document(dataset, text), snakemake.output.doc)  # noqa: F821
    except Exception:
        traceback.print_exc(file=log)  # the log is closed before Python would print it
        raise
