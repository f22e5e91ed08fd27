"""Figures beyond the paper, from the study dataset: the persistent homology of the force
filtration (:func:`figure_topology`, ``docs/topology.md``) and the rigidity of the threshold
networks beside Fig. 5 (:func:`figure_rigidity`, ``docs/rigidity.md``)."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.figure import Figure

from granet.figures.base import F_LABEL, MARKERS, new_figure
from granet.figures.curves import curve_series, panel_label, plot_against_f, seed_curve

__all__ = [
    "RIGIDITY_FIGURE_VARIABLES",
    "TOPOLOGY_FIGURE_VARIABLES",
    "figure_rigidity",
    "figure_topology",
]

#: the variables :func:`figure_topology` draws (a dataset without them gets no topology figure)
TOPOLOGY_FIGURE_VARIABLES = ("betti_0_mean", "betti_1_mean", "diagram_distance")


def figure_topology(
    ds: xr.Dataset, reference_sample: str = "A", metric: str = "wasserstein_1"
) -> Figure:
    """Beyond the paper: persistent homology of the force filtration (``docs/topology.md``).

    (a) β0(f/<F>) and (b) β1(f/<F>) (seed mean, SEM bars) of every sample at its largest N;
    (c) β0 and (d) β1 mean diagram distance ``metric`` between samples (off the diagonal: seed
    pairs of two samples; on it: distinct seeds of one), each cell with its value and a star
    where the permutation test gives p < 0.01.
    """
    missing = [name for name in TOPOLOGY_FIGURE_VARIABLES if name not in ds]
    if missing:
        raise ValueError(f"topology figure: the dataset has no {', '.join(missing)}")
    figure = new_figure(9.0, 7.5)
    axes = figure.subplots(2, 2)
    series = curve_series(ds, reference_sample, "sample")
    for ax, k, label in ((axes[0, 0], 0, "(a)"), (axes[0, 1], 1, "(b)")):
        plot_against_f(ax, ds, f"betti_{k}", series)
        ax.set_ylabel(f"$\\beta_{k}$")
        panel_label(ax, label)
    axes[0, 1].legend(fontsize=7)
    samples = [str(s) for s in ds["sample"].values]
    for ax, k, label in ((axes[1, 0], 0, "(c)"), (axes[1, 1], 1, "(d)")):
        values = ds["diagram_distance"].sel(homology=k, metric=metric).values
        p_value = ds["diagram_distance_p_value"].sel(homology=k, metric=metric).values
        image = ax.imshow(values, cmap="viridis")
        figure.colorbar(image, ax=ax, shrink=0.8, label=f"{metric.replace('_', '-')} [<F>]")
        top = np.nanmax(values) if np.isfinite(values).any() else 1.0
        for a in range(len(samples)):
            for b in range(len(samples)):
                if not np.isfinite(values[a, b]):
                    continue
                star = "*" if p_value[a, b] < 0.01 else ""
                ax.text(b, a, f"{values[a, b]:.3g}{star}", ha="center", va="center", fontsize=6,
                        color="black" if values[a, b] > 0.6 * top else "white")  # fmt: skip
        ax.set_xticks(range(len(samples)), samples)
        ax.set_yticks(range(len(samples)), samples)
        ax.set_title(f"$\\beta_{k}$ diagrams (* p < 0.01)", fontsize=8)
        panel_label(ax, label)
    return figure


#: the variables :func:`figure_rigidity` draws (a dataset without them gets no rigidity figure)
RIGIDITY_FIGURE_VARIABLES = (
    "rigid_fraction_mean",
    "floppy_modes_per_grain_mean",
    "largest_cluster_fraction_mean",
)


def figure_rigidity(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Beyond the paper: rigidity of the threshold networks beside Fig. 5 (``docs/rigidity.md``).

    (a) The largest rigid cluster / N (``rigid_fraction``, solid; frictional (3, 3) pebble game)
    and the largest connected cluster / N (``largest_cluster_fraction``, Fig. 5, dashed, same
    colour) of the reference sample at each N; every sample at its largest N: (b) the rigid
    fraction, (c) the floppy modes per grain F/N (trivial modes included; 3 for a network without
    contacts). Seed means with SEM bars.
    """
    missing = [name for name in RIGIDITY_FIGURE_VARIABLES if name not in ds]
    if missing:
        raise ValueError(f"rigidity figure: the dataset has no {', '.join(missing)}")
    figure = new_figure(13.5, 4.2)
    axes = figure.subplots(1, 3)
    f = ds["f"].values
    ax = axes[0]
    series = curve_series(ds, reference_sample, "size")
    for index, (sample, n, label) in enumerate(series):
        colour = f"C{index % 10}"
        marker = MARKERS[index % len(MARKERS)]
        for name, style, text in (
            ("rigid_fraction", "-", f"{label}, rigid"),
            ("largest_cluster_fraction", "--", f"{label}, connected"),
        ):
            mean, sem = seed_curve(ds, name, sample, n)
            ax.errorbar(f, mean, yerr=sem, color=colour, linestyle=style, marker=marker,
                        markersize=3 if style == "-" else 2, linewidth=1, capsize=1.5,
                        label=text)  # fmt: skip
    ax.set_xlabel(F_LABEL)
    ax.set_ylabel("largest cluster / $N$")
    ax.legend(fontsize=7, loc="upper right", title=reference_sample, title_fontsize=7)
    panel_label(ax, "(a)")
    series = curve_series(ds, reference_sample, "sample")
    for ax, name, ylabel, label in (
        (axes[1], "rigid_fraction", "largest rigid cluster / $N$", "(b)"),
        (axes[2], "floppy_modes_per_grain", "floppy modes / $N$", "(c)"),
    ):
        plot_against_f(ax, ds, name, series)
        ax.set_ylabel(ylabel)
        panel_label(ax, label)
    axes[1].legend(fontsize=7, loc="upper right")
    return figure
