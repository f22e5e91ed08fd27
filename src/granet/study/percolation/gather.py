"""The gathered dataset of the percolation study (results/<name>.nc): every (sample, N) point in
one (sample, N, seed, f) dataset (:func:`gather_points`), with the scaling estimates and the
verdicts of :mod:`granet.study.percolation.analysis` (:func:`gather`); its file
(:func:`write_dataset`, :func:`load_dataset`).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet import __version__
from granet.io import (
    SEED_COORDINATE_ATTRS,
    SEED_MEAN_CELL_METHODS,
    open_checked,
    reduced_unit_attrs,
    write_netcdf_atomic,
)
from granet.network.percolation import WRAP_KINDS
from granet.provenance import git_commit
from granet.study import sweep
from granet.study.percolation.analysis import scaling_estimates
from granet.study.percolation.design import DATASET_KIND, PercolationDesign
from granet.study.percolation.measure import _CENSUS_NAMES, CENSUS, CURVES, POINT_SCALARS

__all__ = ["gather", "gather_points", "load_dataset", "write_dataset"]


def _wrapping_curves(wraps: np.ndarray, kind: str) -> np.ndarray:
    """R per seed from wraps (..., direction, f): an event, or (R_x + R_y) / 2; NaN where -1."""
    wraps = np.asarray(wraps)
    if kind == "mean":
        values = 0.5 * (wraps[..., 0, :].astype(float) + wraps[..., 1, :])
        missing = (wraps[..., 0, :] < 0) | (wraps[..., 1, :] < 0)
    else:
        k = WRAP_KINDS.index(kind)
        values = wraps[..., k, :].astype(float)
        missing = wraps[..., k, :] < 0
    return np.where(missing, np.nan, values)


def gather_points(points: Sequence[xr.Dataset], design: PercolationDesign) -> xr.Dataset:
    """Every (sample, N) point in one dataset over (sample, N, seed, f).

    Returns
    -------
    xr.Dataset with coordinates sample, N, seed, f, direction, cluster_threshold; the scalars of
    :data:`POINT_SCALARS` over (sample, N, seed); ``largest_cluster_fraction``,
    ``susceptibility`` and ``wrapping_probability`` (R of the design's ``wrapping`` kind, per
    seed) over (sample, N, seed, f); ``wraps`` over (sample, N, seed, direction, f) (int8, -1: no
    packing); the seed means over the jammed seeds ``wrapping_probability_mean`` and
    ``largest_cluster_fraction_mean`` over (sample, N, f); the census along ``census`` with
    ``census_sample`` (index into sample) and ``census_N``.

    Raises
    ------
    ValueError when the points do not match the design (cases, seeds, grid, census thresholds).
    """
    samples, sizes, seeds = list(design.sample_names), list(design.sizes), list(design.seeds)
    found: dict[tuple[str, int], xr.Dataset] = {}
    for point in points:
        key = (str(point.attrs.get("sample")), int(point.attrs["N"]))
        if key in found:
            raise ValueError(f"percolation gather: point {sweep.case_label(*key)} given twice")
        found[key] = point
    expected = set(design.cases)
    if set(found) != expected:
        raise ValueError(
            "percolation gather: points do not match the design (missing "
            f"{sorted(expected - set(found))}, unexpected {sorted(set(found) - expected)})"
        )
    n_f = design.grid.size
    shape = (len(samples), len(sizes), len(seeds))
    scalars = {name: np.full(shape, np.nan) for name in POINT_SCALARS}
    curves = {name: np.full((*shape, n_f), np.nan) for name in CURVES}
    wraps = np.full((*shape, len(WRAP_KINDS), n_f), -1, dtype=np.int8)
    census: dict[str, list[np.ndarray]] = {
        name: [] for name in (*CENSUS, "census_sample", "census_N")
    }
    for (sample, n), point in found.items():
        label = sweep.case_label(sample, n)
        if [int(s) for s in point["seed"].values] != seeds:
            raise ValueError(
                f"percolation gather: {label} has seeds {point['seed'].values.tolist()}, "
                f"the design {seeds}"
            )
        if not np.array_equal(point["f"].values, design.grid):
            raise ValueError(f"percolation gather: {label} was measured on another grid f")
        if not np.array_equal(point["cluster_threshold"].values, design.cluster_thresholds):
            raise ValueError(f"percolation gather: {label} has other cluster_thresholds")
        i, j = samples.index(sample), sizes.index(n)
        for name in POINT_SCALARS:
            scalars[name][i, j] = point[name].values
        for name in CURVES:
            curves[name][i, j] = point[name].values
        wraps[i, j] = point["wraps"].values
        rows = point["census_size"].size
        for name in CENSUS:
            census[name].append(point[name].values)
        census["census_sample"].append(np.full(rows, i, dtype=np.int32))
        census["census_N"].append(np.full(rows, n, dtype=np.int32))
    jammed = scalars["jammed"] == 1
    cube = ("sample", "N", "seed")
    variables = {
        name: sweep.variable(cube, scalars[name], long_name, units)
        for name, (long_name, units) in POINT_SCALARS.items()
    }
    for name, (long_name, units) in CURVES.items():
        variables[name] = sweep.variable((*cube, "f"), curves[name], long_name, units)
    wrapping = _wrapping_curves(wraps, design.wrapping)
    variables["wrapping_probability"] = sweep.variable(
        (*cube, "f"),
        wrapping,
        f"wrapping indicator R of one seed ({_wrapping_text(design.wrapping)})",
        "1",
    )
    variables["wraps"] = sweep.variable(
        (*cube, "direction", "f"),
        wraps,
        "1 where the network wraps the box in this sense, 0 where not, -1: no packing",
        "1",
    )
    count = jammed.sum(axis=2)[..., None]
    for name, values in (
        ("wrapping_probability", wrapping),
        ("largest_cluster_fraction", curves["largest_cluster_fraction"]),
    ):
        total = np.where(jammed[..., None], values, 0.0).sum(axis=2)
        with np.errstate(invalid="ignore", divide="ignore"):
            mean = np.where(count > 0, total / count, np.nan)
        variables[f"{name}_mean"] = sweep.variable(
            ("sample", "N", "f"), mean, f"seed mean of {name} over the jammed seeds", "1"
        )
        variables[f"{name}_mean"][2]["cell_methods"] = (
            f"{SEED_MEAN_CELL_METHODS} (comment: over the jammed seeds)"
        )
    for name in (*CENSUS, "census_sample", "census_N"):
        values = np.concatenate(census[name])
        long_name = (
            _CENSUS_NAMES.get(name)
            or {
                "census_sample": "index of the sample of the census row",
                "census_N": "N of the census row",
            }[name]
        )
        unit = "<F>" if name == "census_threshold" else "1"
        variables[name] = sweep.variable("census", values, long_name, unit)
    coords = {
        "sample": ("sample", np.array(samples, dtype=str), {"long_name": "sample"}),
        "N": ("N", np.array(sizes, dtype=np.int32), {"long_name": "bulk grains", "units": "1"}),
        "seed": (
            "seed",
            np.array(seeds, dtype=np.int32),
            {"long_name": "simulation seed", **SEED_COORDINATE_ATTRS},
        ),
        "f": (
            "f",
            design.grid,
            {"long_name": "force threshold f/<F>", **reduced_unit_attrs("<F>")},
        ),
        "direction": ("direction", np.array(WRAP_KINDS, dtype=str), {"long_name": "wrap event"}),
        "cluster_threshold": (
            "cluster_threshold",
            design.cluster_thresholds,
            {"long_name": "thresholds f/<F> of the cluster census", **reduced_unit_attrs("<F>")},
        ),
    }
    ds = xr.Dataset(variables, coords=coords)
    ds.attrs.update(
        granet_kind=DATASET_KIND,
        name=design.name,
        wrapping=design.wrapping,
        evaluate_at=str(design.evaluate_at),
        critical_estimate=design.critical_estimate,
        n_boot=design.n_boot,
        bootstrap_seed=design.bootstrap_seed,
        confidence=design.confidence,
        parameters=yaml.safe_dump(
            {sample: design.record(sample) for sample in samples}, sort_keys=True
        ),
        # the code that gathered (and, in a run of the workflow, simulated) the points
        granet_version=__version__,
        git_commit=git_commit(),
    )
    return ds


def _wrapping_text(kind: str) -> str:
    if kind == "mean":
        return "mean of the x and y events, (R_x + R_y) / 2"
    return f"event {kind}"


def gather(
    points: Sequence[xr.Dataset],
    design: PercolationDesign,
    log: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """results/<name>.nc: :func:`gather_points` then :func:`scaling_estimates`."""
    return scaling_estimates(gather_points(points, design), log)


def write_dataset(ds: xr.Dataset, path: str | Path) -> Path:
    """Write the percolation dataset atomically."""
    return write_netcdf_atomic(ds, path)


def load_dataset(path: str | Path) -> xr.Dataset:
    """Read a percolation dataset (granet.io checks: kind, NaN/Inf)."""
    return open_checked(path, DATASET_KIND)
