"""The trade dataset: every (setting, N) point gathered, with each setting against its reference.

Significance (per headline quantity q, setting s, size N): with x̄ the seed mean and
SEM = std(ddof = 1)/√n over the n seeds,

    Δ = x̄_s − x̄_ref,   σ_Δ = √(SEM_s² + SEM_ref²),   significant  ⇔  |Δ| > 2 σ_Δ.

The cost of a setting is the wall-clock time of its protocol (the packings' ``wall_seconds``),
the CPU time of the simulating process (robust on a shared machine) and the number of time steps.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet import __version__
from granet.io import git_commit, open_checked, write_netcdf_atomic
from granet.study.statistics import compare_with_reference
from granet.study.sweep import COSTS, gather_points, variable
from granet.study.tradeoff.grid import REFERENCE, TradeoffDesign, design_record
from granet.study.tradeoff.measure import CLUSTER_LEVEL, HEADLINES, POINT_VARIABLES

__all__ = ["SIGNIFICANCE", "TRADEOFF_KIND", "add_statistics", "gather", "load_tradeoff",
           "write_tradeoff"]  # fmt: skip

TRADEOFF_KIND = "granet-tradeoff"

#: a deviation is significant when |Δ| > SIGNIFICANCE · √(SEM² + SEM_ref²)
SIGNIFICANCE = 2.0


def _setting_coords(design: TradeoffDesign) -> dict[str, tuple]:
    """The trade study's coordinates along ``setting``: kind, knob, value, reference."""
    settings = design.settings
    return {
        "kind": variable(
            "setting",
            np.array([s.kind for s in settings], dtype=str),
            "reference | single | combination | reduction",
            None,
        ),
        "knob": variable(
            "setting",
            np.array([s.knob for s in settings], dtype=str),
            "the parameter varied (single settings), else the kind",
            None,
        ),
        "value": variable(
            "setting",
            np.array([s.value for s in settings], dtype=np.float64),
            "value of the varied parameter (NaN unless single)",
            None,
            allow_nan=False,
        ),
        "reference": variable(
            "setting",
            np.array([s.reference for s in settings], dtype=str),
            "setting the deviations are measured from",
            None,
        ),
    }


def gather(points: Sequence[xr.Dataset], design: TradeoffDesign) -> xr.Dataset:
    """Combine the (setting, N) points into the trade dataset and add its statistics.

    Parameters
    ----------
    points : one point dataset per (setting, N) of ``design.points()``, each with the design's
        seeds
    design : the expanded grid

    Returns
    -------
    xr.Dataset with dims (setting, N, seed): per-seed headline and cost variables (NaN where a
    setting is not run at that N), ``run(setting, N)``, ``overrides(setting)`` and the statistics
    of :func:`add_statistics`; coordinates kind, knob, value, reference along setting.
    """
    overrides = variable(
        "setting",
        np.array(
            [
                yaml.safe_dump(dict(s.overrides), default_flow_style=True).strip()
                for s in design.settings
            ],
            dtype=str,
        ),
        "DEM parameters that differ from the reference (YAML)",
        None,
    )
    ds = gather_points(
        points,
        design,
        POINT_VARIABLES,
        setting_coords=_setting_coords(design),
        setting_variables={"overrides": overrides},
        label="trade-study",
    )
    ds = add_statistics(ds)
    ds.attrs = {
        "title": "Speed against accuracy of the DEM settings (trade study)",
        "sample": design.sample,
        "reference_setting": REFERENCE,
        "significance": f"|deviation| > {SIGNIFICANCE:g} sqrt(sem^2 + sem_ref^2)",
        "cluster_level": CLUSTER_LEVEL,
        "design": design_record(design),
        "granet_version": __version__,
        "git_commit": git_commit(),
    }
    return ds


def _headline_statistics(
    ds: xr.Dataset, name: str, reference: list[int]
) -> tuple[dict, np.ndarray]:
    """The statistics variables of headline ``name`` and its mask of "within error" cells."""
    long_name, units, _ = HEADLINES[name]
    run = ds["run"].values.astype(bool)
    dims = ("setting", "N")
    comparison = compare_with_reference(ds[name], reference)
    significant = comparison.significant(SIGNIFICANCE)
    defined = comparison.exact | (np.isfinite(comparison.deviation) & np.isfinite(comparison.sigma))
    out = {
        f"{name}_mean": variable(dims, comparison.mean, f"{long_name}, seed mean", units),
        f"{name}_sem": variable(
            dims, comparison.sem, f"{long_name}, standard error of the seed mean", units
        ),
        f"{name}_deviation": variable(
            dims,
            np.where(run, comparison.deviation, np.nan),
            f"{long_name}: mean minus the reference's",
            units,
        ),
        f"{name}_deviation_sigma": variable(
            dims,
            np.where(run, comparison.sigma, np.nan),
            f"{long_name}: sqrt(sem^2 + sem_ref^2)",
            units,
        ),
        f"{name}_significant": variable(
            dims,
            (significant & run).astype(np.int8),
            f"{long_name}: 1 if |deviation| > {SIGNIFICANCE:g} deviation_sigma",
            "1",
        ),
        f"{name}_paired_max": variable(
            dims,
            np.where(run, comparison.paired_max, np.nan),
            f"{long_name}: largest difference from the reference at the same seed",
            units,
        ),
    }
    return out, ~significant & defined


def add_statistics(ds: xr.Dataset) -> xr.Dataset:
    """Seed means, SEMs, deviations from each setting's reference and their significance.

    For each headline q, over (setting, N): ``q_mean`` and ``q_sem``
    (:func:`granet.study.statistics.seed_mean_sem`), ``q_deviation`` Δ = q_mean −
    q_mean[reference], ``q_deviation_sigma`` σ_Δ = √(q_sem² + q_sem[reference]²),
    ``q_significant`` = 1 where |Δ| > 2 σ_Δ, ``q_paired_max`` = max over seeds |q − q[reference]|
    at the same seed (0: the setting reproduces its reference exactly; then Δ = 0 and nothing is
    significant) (:func:`granet.study.statistics.compare_with_reference`).
    ``within_error`` = 1 where every seed jammed, no headline deviation is significant and each
    is finite or exactly reproduced. Costs c: ``c_total`` summed over seeds and ``speedup_c`` =
    c_total[reference] / c_total. Entries of (setting, N) not run are NaN (0 for the flags).
    """
    ds = ds.copy()
    names = list(ds["setting"].values)
    reference = [names.index(str(r)) for r in ds["reference"].values]
    run = ds["run"].values.astype(bool)
    # a setting with a seed that did not jam cannot be within error
    within = run & (ds["jammed"].fillna(0).min("seed").values == 1)
    dims = ("setting", "N")
    for name in HEADLINES:
        variables, clear = _headline_statistics(ds, name, reference)
        within &= clear
        for key, value in variables.items():
            ds[key] = value
    ds["within_error"] = variable(
        dims, within.astype(np.int8), "1 if no headline deviation is significant", "1"
    )
    for name, (long_name, units) in COSTS.items():
        total = ds[name].sum("seed", min_count=1).values
        ds[f"{name}_total"] = variable(dims, total, f"{long_name}, summed over seeds", units)
        ds[f"speedup_{name}"] = variable(
            dims,
            total[reference] / total,
            f"speed-up: {name} of the reference / of the setting (summed over seeds)",
            "1",
        )
    return ds


def write_tradeoff(ds: xr.Dataset, path: str | Path) -> Path:
    """Write the trade dataset atomically (no Inf; NaN only where allowed)."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = TRADEOFF_KIND
    for name in ds.coords:
        if ds[name].dtype.kind in "iuf" and name != "value":
            ds[name].encoding["_FillValue"] = None
    return write_netcdf_atomic(ds, path)


def load_tradeoff(path: str | Path) -> xr.Dataset:
    """Read results/tradeoff.nc (granet.io checks: kind, no Inf, NaN only where allowed)."""
    return open_checked(path, TRADEOFF_KIND)
