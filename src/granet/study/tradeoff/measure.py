"""What the trade study measures of each packing: its quantities, a point's file, and the
study's own packings a point analyses instead of simulating them (:func:`study_packings`).

The *headline* quantities (:data:`HEADLINES`) are those a preset's contract is judged by, the
results of the study a user reads off its figures:

========================  ====================================================================
``mean_degree``           <k> at f/<F> = 0 (Fig. 3)
``node_fraction_f1``      nodes / N at f/<F> = 1 (Fig. 4)
``largest_cluster_f1``    largest cluster / N at f/<F> = 1 (Fig. 5)
``geodesic_f1``           l* = l / (√N / 2), the mean geodesic distance over connected pairs
                          of all clusters, at f/<F> = 1 (Fig. 6)
``box_dimension``         d_B at f/<F> = 0 (greedy box covering, Fig. 8)
``mass_dimension_f05``    d_M at f/<F> = 0.5 (Euclidean mass dimension of the same-cluster
                          profile, every node a centre; Fig. 8)
``triangles_f05``         triangles (third-order loops) per bulk grain at f/<F> = 0.5 (Fig. 9)
``packing_fraction``      final packing fraction of the bulk
========================  ====================================================================

Further quantities measured alongside (:data:`SECONDARY`, reported, not in the contract):
``p3`` (P(3) at f/<F> = 0), ``f_half`` (the f/<F> at which the largest cluster first falls
below N/2, linear interpolation between the two grid thresholds around it) and
``triangles_per_grain`` (at f/<F> = 0). The figures are those of Arévalo, Zuriguel & Maza (2007).
"""

from __future__ import annotations

from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING, Any

import numpy as np
import xarray as xr

from granet.network import analyze_packing
from granet.study import sweep
from granet.study.statistics import CLUSTER_LEVEL, crossing_threshold

if TYPE_CHECKING:  # the design's module is not needed to measure a packing
    from granet.study.tradeoff.design import TradeoffDesign

__all__ = [
    "CLUSTER_LEVEL",
    "HEADLINES",
    "POINT_KIND",
    "POINT_VARIABLES",
    "QUANTITIES",
    "SECONDARY",
    "crossing_threshold",
    "headline_measure",
    "headline_values",
    "load_point",
    "point_dataset",
    "run_point",
    "study_packings",
    "write_point",
]

POINT_KIND = "granet-tradeoff-point"

#: headline quantity -> (long name, units, short label for tables and figures)
HEADLINES: dict[str, tuple[str, str, str]] = {
    "mean_degree": ("mean degree <k> at f/<F> = 0", "1", "<k>(0)"),
    "node_fraction_f1": ("nodes / N at f/<F> = 1", "1", "nodes/N(1)"),
    "largest_cluster_f1": ("largest cluster / N at f/<F> = 1", "1", "largest(1)"),
    "geodesic_f1": ("l* = mean geodesic distance / (sqrt(N)/2) at f/<F> = 1", "1", "l*(1)"),
    "box_dimension": ("box-counting dimension d_B at f/<F> = 0 (greedy covering)", "1", "d_B(0)"),
    "mass_dimension_f05": (
        "mass dimension d_M at f/<F> = 0.5 (same cluster, every node a centre)",
        "1",
        "d_M(0.5)",
    ),
    "triangles_f05": ("triangles per bulk grain at f/<F> = 0.5", "1", "T/N(0.5)"),
    "packing_fraction": ("final packing fraction of the bulk", "1", "φ"),
}

#: further quantities, reported but not part of a preset's contract
SECONDARY: dict[str, tuple[str, str, str]] = {
    "p3": ("fraction P(3) of nodes with degree 3 at f/<F> = 0", "1", "P(3)"),
    "f_half": (
        "f/<F> at which the largest cluster falls below N/2 (interpolated)",
        "<F>",
        "f½",
    ),
    "triangles_per_grain": (
        "triangles (third-order loops) per bulk grain at f/<F> = 0",
        "1",
        "T/N(0)",
    ),
}

#: every measured quantity: the headlines, then the secondary ones
QUANTITIES: dict[str, tuple[str, str, str]] = {**HEADLINES, **SECONDARY}

#: every per-seed variable of a point file: quantities, costs, status -> (long name, units)
POINT_VARIABLES: dict[str, tuple[str, str]] = {
    **{name: (long_name, units) for name, (long_name, units, _) in QUANTITIES.items()},
    **sweep.COSTS,
    **sweep.STATUS,
}

#: the analysis variables the quantities are read from
_NEEDED = (
    "mean_degree",
    "degree_distribution",
    "node_fraction",
    "largest_cluster_fraction",
    "geodesic_distance_norm",
    "triangles",
    "box_dimension",
    "mass_dimension_all_centres",
)


def _at(metrics: xr.Dataset, name: str, f: float) -> float:
    return float(metrics[name].sel(f=f))


def headline_values(metrics: xr.Dataset) -> dict[str, float]:
    """Every quantity of :data:`QUANTITIES` of one packing from its metrics.

    Parameters
    ----------
    metrics : ``granet.network.analyze_packing`` output with dims f (must contain 0, 0.5 and 1)
        and k (must contain 3), the variables mean_degree, degree_distribution, node_fraction,
        largest_cluster_fraction, geodesic_distance_norm, triangles, box_dimension,
        mass_dimension_all_centres, and the attributes n_bulk and packing_packing_fraction

    Returns
    -------
    dict: <k>(0), nodes/N(1), largest cluster/N(1), l*(1), d_B(0), d_M(0.5), triangles(0.5)/N,
    the final packing fraction, P(3)(0), f_half (see :func:`crossing_threshold`), triangles(0)/N.
    """
    for name in _NEEDED:
        if name not in metrics:
            raise ValueError(f"metrics lack the variable {name!r} needed for the headline results")
    for name in ("n_bulk", "packing_packing_fraction"):
        if name not in metrics.attrs:
            raise ValueError(f"metrics lack the attribute {name!r} needed for the headline results")
    f = np.asarray(metrics["f"].values, dtype=np.float64)
    for value in (0.0, 0.5, 1.0):
        if not np.any(f == value):
            raise ValueError(f"metrics have no threshold f/<F> = {value:g}")
    if 3 not in set(np.asarray(metrics["k"].values).tolist()):
        raise ValueError("metrics have no degree k = 3")
    order = np.argsort(f)
    n_bulk = int(metrics.attrs["n_bulk"])
    return {
        "mean_degree": _at(metrics, "mean_degree", 0.0),
        "node_fraction_f1": _at(metrics, "node_fraction", 1.0),
        "largest_cluster_f1": _at(metrics, "largest_cluster_fraction", 1.0),
        "geodesic_f1": _at(metrics, "geodesic_distance_norm", 1.0),
        "box_dimension": _at(metrics, "box_dimension", 0.0),
        "mass_dimension_f05": _at(metrics, "mass_dimension_all_centres", 0.5),
        "triangles_f05": _at(metrics, "triangles", 0.5) / n_bulk,
        "packing_fraction": float(metrics.attrs["packing_packing_fraction"]),
        "p3": float(metrics["degree_distribution"].sel(f=0.0, k=3)),
        "f_half": crossing_threshold(
            f[order], np.asarray(metrics["largest_cluster_fraction"].values)[order]
        ),
        "triangles_per_grain": _at(metrics, "triangles", 0.0) / n_bulk,
    }


def headline_measure(thresholds: Sequence[float]) -> Callable[[xr.Dataset], dict[str, float]]:
    """The trade study's measurement of a packing: ``analyze_packing(packing, thresholds)``, then
    :func:`headline_values` (the ``measure`` of :func:`granet.study.sweep.run_point`)."""
    values = np.asarray(thresholds, dtype=np.float64)

    def measure(packing: xr.Dataset) -> dict[str, float]:
        return headline_values(analyze_packing(packing, values))

    return measure


def point_dataset(
    records: Sequence[Mapping[str, float]],
    seeds: Sequence[int],
    setting: str,
    n: int,
    sample: str,
) -> xr.Dataset:
    """Per-seed quantities and costs of one (setting, sample, N) as a dataset along ``seed``.

    ``records`` holds, per seed, every key of :data:`POINT_VARIABLES`.
    """
    return sweep.point_dataset(records, seeds, setting, n, POINT_VARIABLES, POINT_KIND, sample)


def run_point(
    params: Any,
    n: int,
    seeds: Sequence[int],
    thresholds: Sequence[float],
    setting: str = "",
    sample: str = "A",
    log: Callable[[str], None] | None = None,
    packings: Sequence[str | Path] | None = None,
) -> xr.Dataset:
    """Simulate and analyse the packings of one (setting, sample, N) for every seed.

    :func:`granet.study.sweep.run_point` with :func:`headline_measure`: a protocol that stops
    with ``granet.dem.SimulationError`` or a packing the analysis refuses (ValueError) is
    recorded, not raised (``jammed`` = 0, NaN quantities and steps). ``packings``: the seeds'
    packing files to analyse instead of simulating them (checked to be this setting's).

    Returns
    -------
    :func:`point_dataset` of the seeds.
    """
    label = f"{setting} {sample}"
    records = sweep.run_point(
        params, n, seeds, headline_measure(thresholds), list(QUANTITIES), label, log, packings
    )
    return point_dataset(records, seeds, setting, n, sample)


def study_packings(
    design: TradeoffDesign,
    setting: str,
    sample: str,
    n: int,
    study_parameters: Mapping[str, Mapping[str, Any]],
    study_sizes: Mapping[str, Any],
    study_seeds: Any,
    pattern: str,
) -> list[str]:
    """The study's own packing files of a trade point whose setting is the study's, else [].

    A point (``setting``, ``sample``, N = ``n``) can analyse the study's packings instead of
    simulating its seeds when the study runs that sample at that N, every seed of the setting
    is a seed of the study, and the setting's resolved parameters equal the study's for that sample
    (``paper`` when the study runs preset paper): same parameters and seeds give the same bits.

    Parameters
    ----------
    design : the trade design
    study_parameters : sample -> the study's parameter record (as the workflow resolves it)
    study_sizes, study_seeds : the study design's sizes (sample -> N) and seeds
    pattern : the study's packing path with ``{sample}``, ``{n}`` and ``{seed}``

    Returns
    -------
    the packing paths in the order of the setting's seeds (``design.setting_seeds``), or []
    when the point simulates its own.
    """
    n = int(n)
    seeds = design.setting_seeds(setting)
    if (
        sample not in study_parameters
        or n not in tuple(study_sizes.get(sample, ()))
        or not set(seeds) <= set(study_seeds)
        or design.parameter_record(setting, sample) != dict(study_parameters[sample])
    ):
        return []
    return [pattern.format(sample=sample, n=n, seed=seed) for seed in seeds]


def write_point(ds: xr.Dataset, path: str | Path) -> Path:
    """Write one (setting, sample, N) point atomically."""
    return sweep.write_point(ds, path, POINT_KIND)


def load_point(path: str | Path) -> xr.Dataset:
    """Read a point file written by :func:`write_point` (granet.io checks: kind, NaN/Inf)."""
    return sweep.load_point(path, POINT_KIND)
