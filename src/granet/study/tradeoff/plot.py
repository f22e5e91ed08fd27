"""The trade figure: cost per packing against the deviation of each headline result."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib import colormaps
from matplotlib.lines import Line2D

from granet.figures import new_figure, save_figure
from granet.study.tradeoff.grid import REFERENCE
from granet.study.tradeoff.measure import HEADLINES
from granet.study.tradeoff.report import per_packing

__all__ = ["plot_tradeoff"]


def plot_tradeoff(
    ds: xr.Dataset, paths: Sequence[str | Path], cost: str = "wall_seconds", dpi: int = 150
):
    """Wall time per packing against the deviation of each headline result (one panel each).

    One point per (setting, N) except the ``reduction`` settings (a change of scene or a check
    against its own reference, reported by :func:`reduction_summary`); x error bars ±σ_Δ =
    √(SEM² + SEM_ref²), the grey band the ±2 SEM of the reference (deviations inside it are
    noise-sized); filled markers are significant deviations (|Δ| > 2 σ_Δ). Colours: the varied
    knob; markers: N.

    Parameters
    ----------
    ds : the trade dataset (:func:`gather`)
    paths : files to write (the format from the suffix, e.g. .png and .pdf)
    cost : the cost on the y axis (wall_seconds, cpu_seconds or steps)
    dpi : resolution of raster formats
    """
    ds = ds.isel(setting=np.flatnonzero(ds["kind"].values != "reduction"))
    knobs = list(dict.fromkeys(str(k) for k in ds["knob"].values))
    colours = {knob: colormaps["tab10"](i % 10) for i, knob in enumerate(knobs)}
    markers = ["o", "s", "^", "D"]
    y = per_packing(ds, cost)
    ref_index = list(ds["setting"].values).index(REFERENCE)
    fig = new_figure(13, 7.5)
    axes = fig.subplots(2, 3)
    for ax, (name, (_, units, label)) in zip(axes.flat, HEADLINES.items(), strict=True):
        deviation = ds[f"{name}_deviation"].values
        sigma = ds[f"{name}_deviation_sigma"].values
        significant = ds[f"{name}_significant"].values.astype(bool)
        for j in range(ds.sizes["N"]):
            band = 2.0 * float(ds[f"{name}_sem"].values[ref_index, j])
            if np.isfinite(band) and j == 0:
                ax.axvspan(-band, band, color="0.9", zorder=0)
            for i, setting in enumerate(ds["setting"].values):
                if not ds["run"].values[i, j]:
                    continue
                colour = colours[str(ds["knob"].values[i])]
                ax.errorbar(
                    deviation[i, j], y[i, j],
                    xerr=sigma[i, j] if np.isfinite(sigma[i, j]) else None,
                    fmt=markers[j % len(markers)], color=colour, ms=5, capsize=2, lw=0.8,
                    mfc=colour if significant[i, j] else "white",
                )  # fmt: skip
                if j == 0 or ds["kind"].values[i] != "single":
                    ax.annotate(
                        str(setting).replace(f"{ds['knob'].values[i]}-", ""),
                        (deviation[i, j], y[i, j]), fontsize=5.5, xytext=(3, 2),
                        textcoords="offset points", color=colour,
                    )  # fmt: skip
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.set_yscale("log")
        ax.set_xlabel(f"Δ {label} from the reference" + ("" if units == "1" else f" [{units}]"))
        ax.set_ylabel({"wall_seconds": "wall time per packing [s]",
                       "cpu_seconds": "CPU time per packing [s]",
                       "steps": "steps per packing"}.get(cost, cost))  # fmt: skip
    handles = [Line2D([], [], color=colours[k], marker="o", ls="", label=k) for k in knobs]
    handles += [
        Line2D([], [], color="k", marker=markers[j % len(markers)], ls="", mfc="white",
                   label=f"N = {n}")
        for j, n in enumerate(ds["N"].values)
    ]  # fmt: skip
    fig.legend(handles=handles, loc="outside right center", fontsize=8, frameon=False)
    fig.suptitle(
        f"Sample {ds.attrs.get('sample', '')}: cost against accuracy of the DEM settings "
        "(filled: |Δ| > 2σ; grey: ±2 SEM of the reference, smallest N)",
        fontsize=10,
    )
    for path in paths:
        save_figure(fig, Path(path), dpi)
