"""The trade figure: per sample, the CPU cost of each setting against its error, with the
Pareto front (:func:`granet.study.tradeoff.choice.sample_tradeoff`)."""

from __future__ import annotations

import math
from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr
from matplotlib import colormaps
from matplotlib.lines import Line2D
from matplotlib.ticker import FuncFormatter

from granet.figures.base import new_figure, save_figure
from granet.study.tradeoff.choice import sample_tradeoff
from granet.study.tradeoff.gather import reference_seed_count

__all__ = ["plot_tradeoff"]


def plot_tradeoff(ds: xr.Dataset, paths: Sequence[str | Path], dpi: int = 150):
    """One panel per sample: CPU time per packing relative to paper (x, log) against the error,
    the largest |bias| / SD_ref over the headlines and the sample's cases (y), with a bar up to
    the upper end of the family-wise interval; filled markers meet the contract at every case of
    the sample; the Pareto front is the step line; the dashed line is the contract's tolerance.

    Parameters
    ----------
    ds : the trade dataset (:func:`granet.study.tradeoff.gather.gather`)
    paths : files to write (the format from the suffix, e.g. .png and .pdf)
    dpi : resolution of raster formats
    """
    samples = list(dict.fromkeys(str(s) for s in ds["sample"].values))
    names = [str(s) for s in ds["setting"].values]
    colours = {name: colormaps["tab10"](i % 10) for i, name in enumerate(names)}
    columns = min(3, len(samples))
    rows = math.ceil(len(samples) / columns)
    fig = new_figure(4.4 * columns + 2.5, 3.6 * rows)
    axes = np.atleast_1d(fig.subplots(rows, columns, squeeze=False)).ravel()
    tolerance = float(ds.attrs["tolerance"])
    for ax, sample in zip(axes, samples, strict=False):
        table = sample_tradeoff(ds, sample)
        for row in table:
            x, y = row["cpu_relative"], row["error"]
            if not (math.isfinite(x) and math.isfinite(y)):
                continue
            colour = colours[row["setting"]]
            bound = row["error_bound"] if math.isfinite(row["error_bound"]) else y
            ax.errorbar(
                x, y, yerr=[[0.0], [max(bound - y, 0.0)]], fmt="o", color=colour, ms=6,
                capsize=2, lw=0.8, mfc=colour if row["met"] else "white",
            )  # fmt: skip
            ax.annotate(row["setting"], (x, y), fontsize=5.5, xytext=(3, 3),
                        textcoords="offset points", color=colour)  # fmt: skip
        front = sorted((r for r in table if r["front"]), key=lambda r: r["cpu_relative"])
        if front:
            ax.step([r["cpu_relative"] for r in front], [r["error"] for r in front],
                    where="post", color="0.4", lw=0.8, zorder=0)  # fmt: skip
        ax.axhline(tolerance, color="0.5", ls="--", lw=0.7)
        # the errors set the scale; an interval bar reaching beyond it is cut at the top
        errors = [r["error"] for r in table if math.isfinite(r["error"])]
        ax.set_ylim(0.0, 2.4 * max([tolerance, *errors]))
        ax.set_xscale("log")
        plain = FuncFormatter(lambda value, _: f"{value:g}")
        ax.xaxis.set_major_formatter(plain)
        ax.xaxis.set_minor_formatter(plain)
        ax.tick_params(axis="x", which="minor", labelsize=6)
        ax.set_title(f"sample {sample}", fontsize=9)
        ax.set_xlabel("CPU time per packing / paper's")
        ax.set_ylabel("largest |bias| / seed SD")
    for ax in axes[len(samples) :]:
        ax.set_visible(False)
    handles = [
        Line2D([], [], color="k", marker="o", ls="", label="contract met"),
        Line2D([], [], color="k", marker="o", ls="", mfc="white", label="not met"),
        Line2D([], [], color="0.4", lw=0.8, label="Pareto front"),
        Line2D([], [], color="0.5", ls="--", lw=0.7, label=f"tolerance {tolerance:g} SD"),
    ]
    fig.legend(handles=handles, loc="outside right center", fontsize=8, frameon=False)
    fig.suptitle(
        f"Cost against error of the DEM settings, against `{ds.attrs['reference_setting']}` "
        f"({ds.sizes['seed']} seeds; the reference {reference_seed_count(ds)})",
        fontsize=10,
    )
    for path in paths:
        save_figure(fig, Path(path), dpi)
