"""What the percolation study measures: per packing, and per (sample, N) point.

Measured per packing (:func:`measure_packing`), from the exact sweep of
:mod:`granet.network.percolation` evaluated on the config's grid f:

* curves over f: the largest-cluster fraction P = s_max / N, the susceptibility
  χ = Σ′ s² / N (clusters but the largest), the wrap events x, y, either, both, cross;
* scalars: the exact wrapping threshold of each event, the largest contact force / <F>, the
  packing fraction, virial pressure and contacts per grain, the costs and status of the sweep;
* the census of finite clusters (sizes and their counts) at each ``cluster_thresholds`` value,
  for τ = the exponent of n(s) ∝ s^-τ at f_c.

A point job (:func:`run_point`) simulates and measures every seed of one (sample, N) into one
point file (:func:`point_dataset`, :func:`write_point`, :func:`load_point`); its cluster request
is :func:`point_resources`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granet.dem import SimulationParameters
from granet.io import reduced_unit_attrs
from granet.network.clusters import connected_components
from granet.network.graph import bulk_contacts
from granet.network.percolation import WRAP_KINDS, percolation_sweep
from granet.study import sweep
from granet.study.percolation.design import POINT_KIND, SETTING

__all__ = [
    "CENSUS",
    "CPU_SECONDS_PER_GRAIN",
    "CURVES",
    "PACKING_QUANTITIES",
    "POINT_SCALARS",
    "PackingMeasurement",
    "load_point",
    "measure_packing",
    "point_dataset",
    "point_resources",
    "run_point",
    "write_point",
]

#: per-packing scalars -> (long name, units)
PACKING_QUANTITIES: dict[str, tuple[str, str]] = {
    **{
        f"wrapping_threshold_{kind}": (
            f"exact threshold f/<F> below which the network wraps ({kind}); NaN: never",
            "<F>",
        )
        for kind in WRAP_KINDS
    },
    "largest_threshold": ("largest bulk contact force / <F> (the network is empty above)", "<F>"),
    "packing_fraction": ("packing fraction", "1"),
    "virial_pressure": ("final virial pressure of the contacts", "m g / d"),
    "contacts_per_grain": ("mean contacts per grain", "1"),
}
POINT_SCALARS = {**PACKING_QUANTITIES, **sweep.COSTS, **sweep.STATUS}
#: per-seed curves over f -> (long name, units)
CURVES: dict[str, tuple[str, str]] = {
    "largest_cluster_fraction": ("nodes in the largest cluster / N", "1"),
    "susceptibility": ("chi = sum' s^2 / N, the largest cluster removed", "1"),
}
CENSUS = ("census_seed", "census_threshold", "census_size", "census_count")


@dataclasses.dataclass(frozen=True)
class PackingMeasurement:
    """One packing's measurement (:func:`measure_packing`).

    Attributes
    ----------
    scalars : the quantities of :data:`PACKING_QUANTITIES`
    curves : name of :data:`CURVES` -> float64 (n_f,) on the grid
    wraps : int8 (len(WRAP_KINDS), n_f): 1 where the event of WRAP_KINDS[k] holds at f
    census_threshold, census_size, census_count : the finite clusters (all but the largest) at
        the census thresholds: (threshold, size s, number of clusters of size s), one row per
        size present
    """

    scalars: dict[str, float]
    curves: dict[str, np.ndarray]
    wraps: np.ndarray
    census_threshold: np.ndarray
    census_size: np.ndarray
    census_count: np.ndarray


def measure_packing(packing: xr.Dataset, grid, cluster_thresholds) -> PackingMeasurement:
    """The percolation measurement of one periodic packing.

    Parameters
    ----------
    packing : a packing dataset with a ``periodic_box``
    grid : thresholds f/<F> of the curves
    cluster_thresholds : thresholds f/<F> of the cluster census

    Returns
    -------
    :class:`PackingMeasurement`: the step functions of :func:`granet.network.percolation.
    percolation_sweep` on the grid (exact at every grid point), the exact wrapping thresholds
    (:meth:`PercolationSweep.wrapping_threshold`), and the sizes of the clusters but the largest
    (:attr:`granet.network.clusters.Clusters.finite_sizes`) at each census threshold.

    Raises
    ------
    ValueError for a packing without a periodic box (wrapping undefined).
    """
    contacts = bulk_contacts(packing)
    if contacts.box is None:
        raise ValueError("the percolation study needs a periodic packing (cell: periodic)")
    result = percolation_sweep(contacts)
    grid = np.asarray(grid, dtype=np.float64)
    at = result.at(grid)
    curves = {name: np.asarray(at[name].values, dtype=np.float64) for name in CURVES}
    wraps = np.stack([at[f"wraps_{kind}"].values for kind in WRAP_KINDS]).astype(np.int8)
    rows = []
    for f in np.asarray(cluster_thresholds, dtype=np.float64):
        finite = connected_components(contacts.network(float(f))).finite_sizes
        sizes, counts = np.unique(finite, return_counts=True)
        rows.append((np.full(sizes.size, f), sizes, counts))
    attrs = packing.attrs
    scalars = {f"wrapping_threshold_{kind}": result.wrapping_threshold(kind) for kind in WRAP_KINDS}
    scalars.update(
        largest_threshold=float(result.threshold[0]),
        packing_fraction=float(attrs.get("packing_fraction", math.nan)),
        virial_pressure=float(attrs.get("virial_pressure", math.nan)),
        contacts_per_grain=float(attrs.get("mean_contacts_per_grain", math.nan)),
    )
    return PackingMeasurement(
        scalars=scalars,
        curves=curves,
        wraps=wraps,
        census_threshold=np.concatenate([r[0] for r in rows]),
        census_size=np.concatenate([r[1] for r in rows]).astype(np.int32),
        census_count=np.concatenate([r[2] for r in rows]).astype(np.int32),
    )


def run_point(
    params: SimulationParameters,
    n: int,
    seeds: Sequence[int],
    grid,
    cluster_thresholds,
    sample: str,
    log: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Simulate and measure one (sample, N) for every seed (:func:`granet.study.sweep.run_point`:
    a failed protocol is recorded with ``jammed`` = 0, NaN curves and wraps -1).

    Returns the point dataset (:func:`point_dataset`).
    """
    measured: dict[int, PackingMeasurement] = {}

    def measure(packing: xr.Dataset) -> dict[str, float]:
        result = measure_packing(packing, grid, cluster_thresholds)
        measured[int(packing.attrs["seed"])] = result
        return result.scalars

    records = sweep.run_point(
        params, n, seeds, measure, list(PACKING_QUANTITIES), f"{sample} {SETTING}", log
    )
    per_seed = [measured.get(int(seed)) if r["jammed"] == 1 else None
                for seed, r in zip(seeds, records, strict=True)]  # fmt: skip
    return point_dataset(records, per_seed, seeds, sample, n, grid, cluster_thresholds)


def point_dataset(
    records: Sequence[Mapping[str, float]],
    measurements: Sequence[PackingMeasurement | None],
    seeds: Sequence[int],
    sample: str,
    n: int,
    grid,
    cluster_thresholds,
) -> xr.Dataset:
    """One (sample, N) point: the per-seed scalars (:func:`granet.study.sweep.point_dataset`) and
    the curves over (seed, f), wraps over (seed, direction, f), the census along ``census``.

    ``measurements[k]`` is None for a seed without a packing: its curves are NaN, its wraps -1.
    """
    grid = np.asarray(grid, dtype=np.float64)
    ds = sweep.point_dataset(records, seeds, SETTING, n, POINT_SCALARS, POINT_KIND, sample=sample)
    n_seeds, n_f = len(seeds), grid.size
    curves = {name: np.full((n_seeds, n_f), np.nan) for name in CURVES}
    wraps = np.full((n_seeds, len(WRAP_KINDS), n_f), -1, dtype=np.int8)
    census: dict[str, list[np.ndarray]] = {name: [] for name in CENSUS}
    for k, (seed, m) in enumerate(zip(seeds, measurements, strict=True)):
        if m is None:
            continue
        for name in CURVES:
            curves[name][k] = m.curves[name]
        wraps[k] = m.wraps
        census["census_seed"].append(np.full(m.census_size.size, seed, dtype=np.int32))
        census["census_threshold"].append(m.census_threshold)
        census["census_size"].append(m.census_size)
        census["census_count"].append(m.census_count)
    dtypes = {"census_seed": np.int32, "census_threshold": np.float64,
              "census_size": np.int32, "census_count": np.int32}  # fmt: skip
    for name in CURVES:
        ds[name] = sweep.variable(("seed", "f"), curves[name], *CURVES[name])
    ds["wraps"] = sweep.variable(
        ("seed", "direction", "f"),
        wraps,
        "1 where the network wraps the box in this sense, 0 where not, -1: no packing",
        "1",
    )
    for name in CENSUS:
        values = np.concatenate(census[name]) if census[name] else np.array([], dtype=dtypes[name])
        unit = "<F>" if name == "census_threshold" else "1"
        ds[name] = sweep.variable("census", values.astype(dtypes[name]), _CENSUS_NAMES[name], unit)
    ds = ds.assign_coords(
        f=("f", grid, {"long_name": "force threshold f/<F>", **reduced_unit_attrs("<F>")}),
        direction=("direction", np.array(WRAP_KINDS, dtype=str), {"long_name": "wrap event"}),
        cluster_threshold=(
            "cluster_threshold",
            np.asarray(cluster_thresholds, dtype=np.float64),
            {"long_name": "thresholds f/<F> of the cluster census", **reduced_unit_attrs("<F>")},
        ),
    )
    ds.attrs["granet_kind"] = POINT_KIND
    return ds


_CENSUS_NAMES = {
    "census_seed": "seed of the census row",
    "census_threshold": "threshold f/<F> of the census row",
    "census_size": "cluster size s (nodes), largest cluster removed",
    "census_count": "number of clusters of size s",
}


#: CPU seconds per grain of one packing and its measurement, an upper bound of the measured
#: 0.6e-3 (N = 1024) to 1.5e-3 (N = 32768) of the default periodic protocol (docs/percolation.md)
CPU_SECONDS_PER_GRAIN = 2.0e-3


def point_resources(n: int, seeds: int, attempt: int = 1) -> dict[str, int]:
    """The cluster request of one (sample, N) job (Snakemake ``runtime`` in minutes, ``mem_mb``).

    ``runtime = max(10, 2 (180 s + seeds · 2e-3 N s))``: the seeds in sequence at
    :data:`CPU_SECONDS_PER_GRAIN`, 180 s of start-up and a cold numba cache, twice that for
    slower or shared cores; ``mem_mb = 500 + N / 32``, as a simulation job (measured peak RSS of
    a job at N = 16384: 229 MB). Both grow with the attempt (a retry asks for twice as much).
    """
    seconds = 2.0 * (180.0 + seeds * CPU_SECONDS_PER_GRAIN * n)
    return {
        "runtime": max(10, int(seconds / 60) + 1) * attempt,
        "mem_mb": (500 + int(n) // 32) * attempt,
    }


def write_point(ds: xr.Dataset, path: str | Path) -> Path:
    """Write one (sample, N) point atomically."""
    return sweep.write_point(ds, path, POINT_KIND)


def load_point(path: str | Path) -> xr.Dataset:
    """Read a point file written by :func:`write_point`."""
    return sweep.load_point(path, POINT_KIND)
