"""What the trade study measures of each packing: the headline results, and a point's file.

=======================  =====================================================================
``mean_degree``          <k> at f/<F> = 0
``p3``                   P(3), the fraction of nodes with degree 3, at f/<F> = 0
``f_half``               the f/<F> at which the largest cluster first falls below N/2
                         (linear interpolation between the two grid thresholds around it)
``triangles_per_grain``  third-order loops at f/<F> = 0 divided by N
``box_dimension``        d_B (greedy box covering) at f/<F> = 0
``packing_fraction``     final packing fraction of the bulk
=======================  =====================================================================

The quantities are those of the figures of Arévalo, Zuriguel & Maza (2007): <k> and P(k)
(Fig. 3), the largest cluster (Fig. 5), loops (Fig. 9) and the fractal dimension (Fig. 8).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from granet.network import analyze_packing
from granet.study import sweep
from granet.study.statistics import CLUSTER_LEVEL, crossing_threshold

__all__ = [
    "CLUSTER_LEVEL",
    "HEADLINES",
    "POINT_KIND",
    "POINT_VARIABLES",
    "crossing_threshold",
    "headline_measure",
    "headline_values",
    "load_point",
    "point_dataset",
    "run_point",
    "write_point",
]

POINT_KIND = "granet-tradeoff-point"

#: the level of the largest-cluster fraction whose crossing defines f_half


#: headline quantity -> (long name, units, short label for tables and figures)
HEADLINES: dict[str, tuple[str, str, str]] = {
    "mean_degree": ("mean degree <k> at f/<F> = 0", "1", "<k>"),
    "p3": ("fraction P(3) of nodes with degree 3 at f/<F> = 0", "1", "P(3)"),
    "f_half": (
        "f/<F> at which the largest cluster falls below N/2 (interpolated)",
        "1",
        "f½",
    ),
    "triangles_per_grain": (
        "triangles (third-order loops) per bulk grain at f/<F> = 0",
        "1",
        "T/N",
    ),
    "box_dimension": ("box-counting dimension d_B at f/<F> = 0 (greedy covering)", "1", "d_B"),
    "packing_fraction": ("final packing fraction of the bulk", "1", "φ"),
}


#: every per-seed variable of a point file: headlines, costs, status -> (long name, units)
POINT_VARIABLES: dict[str, tuple[str, str]] = {
    **{name: (long_name, units) for name, (long_name, units, _) in HEADLINES.items()},
    **sweep.COSTS,
    **sweep.STATUS,
}


def headline_values(metrics: xr.Dataset) -> dict[str, float]:
    """The headline results of one packing from its metrics (``analyze_packing`` output).

    Parameters
    ----------
    metrics : dataset with dims f (must contain 0) and k (must contain 3), variables
        mean_degree, degree_distribution, largest_cluster_fraction, triangles, box_dimension,
        and attributes n_bulk and packing_packing_fraction

    Returns
    -------
    dict over :data:`HEADLINES`: <k>(0), P(3)(0), f_half (see :func:`crossing_threshold`),
    triangles(0)/N, d_B(0), final packing fraction.
    """
    for name in ("mean_degree", "degree_distribution", "largest_cluster_fraction", "triangles",
                 "box_dimension"):  # fmt: skip
        if name not in metrics:
            raise ValueError(f"metrics lack the variable {name!r} needed for the headline results")
    for name in ("n_bulk", "packing_packing_fraction"):
        if name not in metrics.attrs:
            raise ValueError(f"metrics lack the attribute {name!r} needed for the headline results")
    f = np.asarray(metrics["f"].values, dtype=np.float64)
    if not np.any(f == 0.0):
        raise ValueError("metrics have no threshold f/<F> = 0")
    if 3 not in set(np.asarray(metrics["k"].values).tolist()):
        raise ValueError("metrics have no degree k = 3")
    at_zero = metrics.sel(f=0.0)
    order = np.argsort(f)
    n_bulk = int(metrics.attrs["n_bulk"])
    return {
        "mean_degree": float(at_zero["mean_degree"]),
        "p3": float(at_zero["degree_distribution"].sel(k=3)),
        "f_half": crossing_threshold(
            f[order], np.asarray(metrics["largest_cluster_fraction"].values)[order]
        ),
        "triangles_per_grain": float(at_zero["triangles"]) / n_bulk,
        "box_dimension": float(at_zero["box_dimension"]),
        "packing_fraction": float(metrics.attrs["packing_packing_fraction"]),
    }


def headline_measure(thresholds: Sequence[float]) -> Callable[[xr.Dataset], dict[str, float]]:
    """The trade study's measurement of a packing: ``analyze_packing(packing, thresholds)``, then
    :func:`headline_values` (the ``measure`` of :func:`granet.study.sweep.run_point`)."""
    values = np.asarray(thresholds, dtype=np.float64)

    def measure(packing: xr.Dataset) -> dict[str, float]:
        return headline_values(analyze_packing(packing, values))

    return measure


def point_dataset(
    records: Sequence[Mapping[str, float]], seeds: Sequence[int], setting: str, n: int
) -> xr.Dataset:
    """Per-seed headline and cost values of one (setting, N) as a dataset along ``seed``.

    ``records`` holds, per seed, every key of :data:`POINT_VARIABLES`.
    """
    return sweep.point_dataset(records, seeds, setting, n, POINT_VARIABLES, POINT_KIND)


def run_point(
    params: Any,
    n: int,
    seeds: Sequence[int],
    thresholds: Sequence[float],
    setting: str = "",
    log: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Simulate and analyse the packings of one (setting, N) for every seed.

    :func:`granet.study.sweep.run_point` with :func:`headline_measure`: a protocol that stops
    with ``granet.dem.SimulationError`` or a packing the analysis refuses (ValueError) is
    recorded, not raised (``jammed`` = 0, NaN headline results and steps).

    Returns
    -------
    :func:`point_dataset` of the seeds.
    """
    records = sweep.run_point(
        params, n, seeds, headline_measure(thresholds), list(HEADLINES), setting, log
    )
    return point_dataset(records, seeds, setting, n)


def write_point(ds: xr.Dataset, path: str | Path) -> Path:
    """Write one (setting, N) point atomically."""
    return sweep.write_point(ds, path, POINT_KIND)


def load_point(path: str | Path) -> xr.Dataset:
    """Read a point file written by :func:`write_point` (granet.io checks: kind, NaN/Inf)."""
    return sweep.load_point(path, POINT_KIND)
