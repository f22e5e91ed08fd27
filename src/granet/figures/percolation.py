"""The percolation study's two figures (``snakemake --cores 2 percolation``): the wrapping curves
of every size around the transition, and the scaling collapse of the largest-cluster fraction;
both from the gathered dataset (:func:`granet.study.percolation.gather`)."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import xarray as xr

from granet.figures.base import F_LABEL, new_figure, save_figure
from granet.study.percolation.design import CRITICAL_ESTIMATES

__all__ = ["plot_collapse", "plot_wrapping"]


def _panels(ds: xr.Dataset, width: float = 4.4, height: float = 3.6):
    """A figure of one panel per sample, side by side: (figure, sample names, axes)."""
    samples = [str(s) for s in ds["sample"].values]
    fig = new_figure(width * len(samples), height)
    axes = np.atleast_1d(fig.subplots(1, len(samples), squeeze=False)).ravel()
    return fig, samples, axes


def plot_wrapping(ds: xr.Dataset, path: str | Path, dpi: int = 150) -> Path:
    """results/figures/<name>_wrapping.png: per sample, the seed-mean wrapping curve R_L(f) of
    each size around the transition; the crossing f_c^× of the two largest sizes marked (dashed,
    its interval shaded), f_c^Δ dotted.

    Parameters
    ----------
    ds : the gathered dataset (:func:`granet.study.percolation.gather`)
    path : the image file (its suffix names the format)
    dpi : resolution of a raster format

    Returns
    -------
    ``path`` as a Path, written atomically.
    """
    fig, samples, axes = _panels(ds)
    f = ds["f"].values
    for ax, sample in zip(axes, samples, strict=True):
        centre = float(np.nanmean(ds["pseudo_critical"].sel(sample=sample).values))
        spread = float(np.nanmax(ds["width"].sel(sample=sample).values))
        window = np.ones(f.size, dtype=bool)
        if math.isfinite(centre + spread):
            window = (f >= centre - 5 * spread) & (f <= centre + 5 * spread)
        for n in ds["N"].values:
            curve = ds["wrapping_probability_mean"].sel(sample=sample, N=n).values
            ax.plot(f[window], curve[window], lw=1, label=f"N = {int(n)}")
        crossing = float(ds["critical_threshold"].sel(sample=sample))
        if math.isfinite(crossing):
            low = float(ds["critical_threshold_low"].sel(sample=sample))
            high = float(ds["critical_threshold_high"].sel(sample=sample))
            ax.axvline(crossing, color="0.3", ls="--", lw=0.8, label=f"$f_c^×$ = {crossing:.3f}")
            if math.isfinite(low) and math.isfinite(high):
                ax.axvspan(low, high, color="0.88", zorder=0)
        width = float(ds["critical_threshold_width"].sel(sample=sample))
        if math.isfinite(width):
            ax.axvline(width, color="0.3", ls=":", lw=0.8, label=f"$f_c^Δ$ = {width:.3f}")
        ax.set_xlabel(F_LABEL)
        ax.set_ylabel("$R_L$")
        ax.set_title(f"sample {sample}", fontsize=9)
        ax.legend(fontsize=7)
    return save_figure(fig, Path(path), dpi)


def plot_collapse(ds: xr.Dataset, path: str | Path, dpi: int = 150) -> Path:
    """results/figures/<name>_collapse.png: per sample, P̄ L^(β/ν) against (f − f_c) L^(1/ν)
    (L = √N) with the sample's f_c (attribute ``critical_estimate``), 1/ν and β/ν; the curves of
    all sizes fall on one if the scaling form P = L^(-β/ν) F((f − f_c) L^(1/ν)) holds. A sample
    without the three estimates gets a panel saying so.

    Parameters and returns: as :func:`plot_wrapping`.
    """
    fig, samples, axes = _panels(ds)
    f = ds["f"].values
    label = {"crossing": "f_c^×", "width": "f_c^Δ"}[ds.attrs["critical_estimate"]]
    for ax, sample in zip(axes, samples, strict=True):
        critical = float(ds[CRITICAL_ESTIMATES[ds.attrs["critical_estimate"]]].sel(sample=sample))
        inverse_nu = float(ds["inverse_nu"].sel(sample=sample))
        beta_over_nu = float(ds["beta_over_nu"].sel(sample=sample))
        if not all(math.isfinite(v) for v in (critical, inverse_nu, beta_over_nu)):
            ax.text(0.5, 0.5, f"sample {sample}: no estimate", ha="center", transform=ax.transAxes)
            continue
        for n in ds["N"].values:
            size = math.sqrt(int(n))
            x = (f - critical) * size**inverse_nu
            keep = np.abs(x) <= 6
            y = ds["largest_cluster_fraction_mean"].sel(sample=sample, N=n).values
            ax.plot(x[keep], y[keep] * size**beta_over_nu, lw=1, label=f"N = {int(n)}")
        ax.set_xlabel(r"$(f - f_c)\,L^{1/\nu}$")
        ax.set_ylabel(r"$P_\infty\,L^{\beta/\nu}$")
        ax.set_title(
            f"sample {sample}: ${label}$ = {critical:.3f}, 1/ν = {inverse_nu:.3f}, "
            f"β/ν = {beta_over_nu:.3f}",
            fontsize=8,
        )
        ax.legend(fontsize=7)
    return save_figure(fig, Path(path), dpi)
