"""What every granet figure shares: the Agg-canvas figure, the atomic save, the f/<F> label and the
marker cycle. The paper's figures (:mod:`granet.figures.paper`) and the studies' plots build on
these; nothing below the figures package imports them."""

from __future__ import annotations

from pathlib import Path

from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure

from granet.io import atomic_output

__all__ = ["F_LABEL", "MARKERS", "new_figure", "save_figure"]

MARKERS = ("o", "s", "^", "D", "v", "<", ">", "p", "h", "*")
F_LABEL = r"$f/\langle F\rangle$"


def new_figure(width: float, height: float) -> Figure:
    """A figure with constrained layout on the Agg canvas (no pyplot state, thread-safe)."""
    figure = Figure(figsize=(width, height), layout="constrained")
    FigureCanvasAgg(figure)
    return figure


def save_figure(figure: Figure, path: Path, dpi: float) -> Path:
    """Save through a temporary file and a rename, so a figure file is never half-written.

    Parameters
    ----------
    figure : the figure to save.
    path : the output file; its suffix names the format.
    dpi : the resolution in dots per inch (raster formats).

    Returns
    -------
    ``path``.
    """
    with atomic_output(path) as tmp:
        figure.savefig(tmp, format=path.suffix.lstrip("."), dpi=dpi)
    return path
