"""Reading a study dataset's seed-mean curves and drawing them against f/<F>: the helpers the
paper's figures (:mod:`granet.figures.paper`) and the figures beyond it
(:mod:`granet.figures.beyond`) share. A curve is ``<name>_mean`` with ``<name>_sem`` as error
bars (:func:`granet.study.dataset.gather`)."""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.ticker import NullFormatter

from granet.figures.base import F_LABEL, MARKERS

__all__ = [
    "curve_series",
    "panel_label",
    "plot_against_f",
    "run_samples",
    "run_sizes",
    "seed_curve",
]


def run_sizes(ds: xr.Dataset, sample: str) -> list[int]:
    """The sizes N at which ``sample`` is run (``run == 1``), ascending."""
    run = ds["run"].sel(sample=sample).values
    return [int(n) for n, flag in zip(ds["N"].values, run, strict=True) if flag]


def run_samples(ds: xr.Dataset) -> list[str]:
    """Samples run at some size, in dataset order."""
    return [str(s) for s in ds["sample"].values if run_sizes(ds, str(s))]


def seed_curve(
    ds: xr.Dataset, name: str, sample: str, n: int, **sel
) -> tuple[np.ndarray, np.ndarray]:
    """Seed mean and SEM of ``name`` at (sample, N), optionally further selected."""
    mean = ds[f"{name}_mean"].sel(sample=sample, N=n, **sel)
    sem = ds[f"{name}_sem"].sel(sample=sample, N=n, **sel)
    return np.asarray(mean.values, dtype=float), np.nan_to_num(np.asarray(sem.values, dtype=float))


def curve_series(ds: xr.Dataset, reference_sample: str, by: str) -> list[tuple[str, int, str]]:
    """(sample, N, label) of the curves of a panel: ``by="size"`` the reference sample at each N
    (largest first, as in the paper's legends), ``by="sample"`` every sample at its largest N."""
    if by == "size":
        return [
            (reference_sample, n, f"N = {n}") for n in reversed(run_sizes(ds, reference_sample))
        ]
    return [(s, run_sizes(ds, s)[-1], f"{s} (N = {run_sizes(ds, s)[-1]})") for s in run_samples(ds)]


def plot_against_f(ax, ds, name, series, logy: bool = False, markersize: float = 3.5) -> None:
    f = ds["f"].values
    low, high = np.inf, 0.0
    for index, (sample, n, label) in enumerate(series):
        mean, sem = seed_curve(ds, name, sample, n)
        # one bar half-length for both sides, or (lower, upper) lengths on a log axis
        yerr: np.ndarray | tuple[np.ndarray, np.ndarray]
        if logy:
            keep = mean > 0
            mean, sem, x = mean[keep], sem[keep], f[keep]
            # a bar reaching zero has no place on a log axis: its lower end is cut (below)
            yerr = (np.minimum(sem, 0.999 * mean), sem)
            if mean.size:
                low = min(low, float(mean.min()))
                high = max(high, float((mean + sem).max()))
        else:
            x, yerr = f, sem
        ax.errorbar(
            x,
            mean,
            yerr=yerr,
            marker=MARKERS[index % len(MARKERS)],
            markersize=markersize,
            linewidth=1,
            capsize=1.5,
            label=label,
        )
    if logy:
        ax.set_yscale("log")
        ax.yaxis.set_minor_formatter(NullFormatter())
        if np.isfinite(low) and high > 0:
            ax.set_ylim(low / 3, high * 1.5)
    ax.set_xlabel(F_LABEL)


def panel_label(ax, text: str) -> None:
    ax.set_title(text, loc="left", fontweight="bold", fontsize=10)
