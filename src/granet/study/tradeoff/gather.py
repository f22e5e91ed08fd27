"""The trade dataset: every (setting, case) point gathered, each setting against its reference.

Accuracy, per quantity q, setting s and case c (a sample at a size N), over the n seeds the
setting is run with (every setting at the grid's seeds unless it names fewer, e.g. the
reference):
x̄ the seed mean, SD the seed-to-seed standard deviation (ddof = 1), SEM = SD/√n,

    bias b = x̄_s − x̄_ref,   σ_b = √(SEM_s² + SEM_ref²),
    95 % interval b ± t_{0.975, ν} σ_b,   ν = σ_b⁴ / (SEM_s⁴/(n_s − 1) + SEM_ref⁴/(n_ref − 1))
    (Welch–Satterthwaite), and the bias in seed SDs b / SD_ref (the user's unit: the bias
    against the spread of that quantity from one packing to the next).

Contract (per case, over the headline quantities H of :data:`granet.study.tradeoff.measure
.HEADLINES`, with the grid's tolerance τ and confidence 1 − α): a headline is *within* when
|b| < τ SD_ref, or when its interval at the family-wise level 1 − α/|H| (Bonferroni over the
headlines of the case) holds 0; the case meets the contract when every seed jammed and every
headline is within. With |H| = 8 the family-wise level keeps a setting without any bias from
being refused by noise on more than α of the cases (at 1 − α per quantity it would be about
1 − (1 − α)^8 ≈ 34 % of them).

Cost per packing: the CPU time of the protocol (packing attribute ``cpu_seconds``) and its number
of time steps, with the speed-ups over ``paper`` (the ratio of the seed means, cost[paper] /
cost[s] per packing, so that settings run at different numbers of seeds compare).
Wall-clock times are kept in the file but not used: on a shared machine they carry the load of
the moment a job ran.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet import __version__
from granet.io import (
    SEED_COORDINATE_ATTRS,
    SEED_MEAN_CELL_METHODS,
    SEED_SD_CELL_METHODS,
    SEED_SEM_CELL_METHODS,
    open_checked,
    write_netcdf_atomic,
)
from granet.provenance import git_commit
from granet.study.statistics import compare_with_reference
from granet.study.sweep import COSTS, gather_case_points, variable
from granet.study.tradeoff.design import PAPER, TradeoffDesign, design_record
from granet.study.tradeoff.measure import CLUSTER_LEVEL, HEADLINES, POINT_VARIABLES, QUANTITIES

__all__ = [
    "TRADEOFF_KIND",
    "add_statistics",
    "family_confidence",
    "gather",
    "load_tradeoff",
    "reference_seed_count",
    "write_tradeoff",
]

TRADEOFF_KIND = "granet-tradeoff"


def family_confidence(confidence: float, count: int) -> float:
    """The per-quantity level of a family-wise ``confidence`` over ``count`` quantities
    (Bonferroni): 1 − (1 − confidence) / count."""
    if count < 1:
        raise ValueError("family_confidence: count must be >= 1")
    return 1.0 - (1.0 - confidence) / count


def _setting_coords(design: TradeoffDesign) -> dict[str, tuple]:
    """The trade study's coordinates along ``setting``: kind, knob, value, preset, reference."""
    settings = design.settings
    text = {
        "kind": "reference | paper | preset | fix | single | combination | convergence | reduction",
        "knob": "the parameter varied (single settings), else the kind",
        "preset": "the preset of the study config the setting starts from",
        "reference": "setting the biases are measured from",
    }
    coords = {
        name: variable(
            "setting", np.array([getattr(s, name) for s in settings], dtype=str), text[name], None
        )
        for name in text
    }
    coords["value"] = variable(
        "setting",
        np.array([s.value for s in settings], dtype=np.float64),
        "value of the varied parameter (NaN unless single)",
        None,
        allow_nan=False,
    )
    return coords


def gather(points: Sequence[xr.Dataset], design: TradeoffDesign) -> xr.Dataset:
    """Combine the (setting, sample, N) points into the trade dataset and add its statistics.

    Parameters
    ----------
    points : one point dataset per (setting, sample, N) of ``design.points()``, each with its
        setting's seeds (``design.setting_seeds``)
    design : the expanded grid

    Returns
    -------
    xr.Dataset with dims (setting, case, seed): per-seed quantity and cost variables (NaN where
    a setting is not run on that case or with that seed), ``run(setting, case)``,
    ``seed_count(setting)``, ``overrides(setting)`` and the
    statistics of :func:`add_statistics`; coordinates kind, knob, value, preset, reference along
    setting, sample and N along case.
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
        "DEM parameters the setting sets on top of its preset (YAML)",
        None,
    )
    ds = gather_case_points(
        points,
        design,
        POINT_VARIABLES,
        setting_coords=_setting_coords(design),
        setting_variables={"overrides": overrides},
        label="trade-study",
    )
    ds["seed"].attrs.update(SEED_COORDINATE_ATTRS)
    ds.attrs = {
        "title": "Speed against accuracy of the DEM settings (trade study)",
        "reference_setting": design.reference,
        "tolerance": float(design.contract["tolerance"]),
        "confidence": float(design.contract["confidence"]),
        "cluster_level": CLUSTER_LEVEL,
        "design": design_record(design),
        "granet_version": __version__,
        "git_commit": git_commit(),
    }
    return add_statistics(ds)


def _quantity_statistics(
    ds: xr.Dataset, name: str, reference: list[int], confidence: float, family: float
) -> tuple[dict, np.ndarray]:
    """The statistics variables of quantity ``name`` and its mask of contract-"within" cells."""
    long_name, units, _ = QUANTITIES[name]
    run = ds["run"].values.astype(bool)
    dims = ("setting", "case")
    comparison = compare_with_reference(ds[name], reference)
    half = comparison.half_width(confidence)
    half_family = comparison.half_width(family)
    reference_sd = comparison.sd[reference]
    bias = comparison.deviation
    tolerance = float(ds.attrs["tolerance"])
    with np.errstate(invalid="ignore", divide="ignore"):
        in_sd = np.where(comparison.exact, 0.0, bias / reference_sd)
        # a reference with no seed-to-seed spread (a quantity every seed gives alike, e.g. a
        # grid value at a tiny N) has no SD to measure a bias in: undefined, not infinite
        in_sd = np.where(np.isfinite(in_sd), in_sd, np.nan)
        within = (
            comparison.exact
            | (np.abs(bias) < tolerance * reference_sd)
            | (np.abs(bias) <= half_family)
        )
        resolved = ~comparison.exact & (np.abs(bias) > half)
    level = f"{100 * confidence:g} %"

    def masked(values):
        return np.where(run, values, np.nan)

    out = {
        f"{name}_mean": variable(dims, comparison.mean, f"{long_name}, seed mean", units),
        f"{name}_sd": variable(
            dims, comparison.sd, f"{long_name}, seed-to-seed standard deviation", units
        ),
        f"{name}_sem": variable(
            dims,
            comparison.sem,
            f"{long_name}, standard error of the seed mean (SD/sqrt(n))",
            units,
        ),
        f"{name}_bias": variable(
            dims, masked(bias), f"{long_name}: seed mean minus the reference's", units
        ),
        f"{name}_bias_sigma": variable(
            dims, masked(comparison.sigma), f"{long_name}: sqrt(sem^2 + sem_ref^2)", units
        ),
        f"{name}_bias_dof": variable(
            dims, masked(comparison.dof), f"{long_name}: Welch degrees of freedom of the bias", "1"
        ),
        f"{name}_bias_low": variable(
            dims, masked(bias - half), f"{long_name}: lower end of the {level} bias interval", units
        ),
        f"{name}_bias_high": variable(
            dims, masked(bias + half), f"{long_name}: upper end of the {level} bias interval", units
        ),
        f"{name}_bias_halfwidth_family": variable(
            dims,
            masked(half_family),
            f"{long_name}: half-width of the bias interval at the family-wise level",
            units,
        ),
        f"{name}_bias_sd": variable(
            dims, masked(in_sd), f"{long_name}: bias / the reference's seed SD", "1"
        ),
        f"{name}_resolved": variable(
            dims,
            (resolved & run).astype(np.int8),
            f"{long_name}: 1 if the {level} bias interval excludes 0",
            "1",
        ),
        f"{name}_within": variable(
            dims,
            (within & run).astype(np.int8),
            f"{long_name}: 1 if |bias| < tolerance SD_ref or the family-wise interval holds 0",
            "1",
        ),
        f"{name}_paired_max": variable(
            dims,
            masked(comparison.paired_max),
            f"{long_name}: largest difference from the reference at the same seed",
            units,
        ),
    }
    out[f"{name}_mean"][2].update(
        cell_methods=SEED_MEAN_CELL_METHODS, ancillary_variables=f"{name}_sem"
    )
    out[f"{name}_sd"][2]["cell_methods"] = SEED_SD_CELL_METHODS
    out[f"{name}_sem"][2]["cell_methods"] = SEED_SEM_CELL_METHODS
    return out, within & np.isfinite(np.where(comparison.exact, 0.0, bias))


def add_statistics(ds: xr.Dataset) -> xr.Dataset:
    """Seed statistics, biases from each setting's reference, the contract verdict and costs.

    For each quantity q of :data:`QUANTITIES`, over (setting, case): ``q_mean``, ``q_sd``,
    ``q_sem``; ``q_bias`` b = q_mean − q_mean[reference] (0 where the setting reproduces its
    reference seed by seed), ``q_bias_sigma`` σ_b, ``q_bias_dof`` ν (Welch), ``q_bias_low`` and
    ``q_bias_high`` b ∓ t_{(1+c)/2, ν} σ_b at the dataset's ``confidence`` c, ``q_bias_sd``
    b / q_sd[reference], ``q_resolved`` (the interval excludes 0), ``q_bias_halfwidth_family``
    (the half-width at the family-wise level, :func:`family_confidence` over the headlines),
    ``q_within`` (|b| < tolerance · SD_ref or |b| <= that half-width) and ``q_paired_max``
    (:func:`granet.study.statistics.compare_with_reference`).

    Per (setting, case): ``contract_met`` = 1 where every seed jammed and every headline is
    within (a seed the setting is not run with is NaN in ``jammed``, not a failure);
    ``worst_quantity`` the headline with the largest |b| / SD_ref among those not within
    (among all where every one is) and ``worst_bias_sd`` its b / SD_ref. Costs c:
    ``c_total`` summed over seeds, ``c_per_packing`` its seed mean and ``speedup_c`` =
    c_per_packing[paper] / c_per_packing. Entries not run are NaN (0 for the flags, "" for the
    names).
    """
    ds = ds.copy()
    names = list(ds["setting"].values)
    reference = [names.index(str(r)) for r in ds["reference"].values]
    run = ds["run"].values.astype(bool)
    confidence = float(ds.attrs["confidence"])
    family = family_confidence(confidence, len(HEADLINES))
    dims = ("setting", "case")
    # a failed seed has jammed = 0; a seed the setting does not run is NaN and is left out
    met = run & (ds["jammed"].min("seed", skipna=True).fillna(0).values == 1)
    for name in QUANTITIES:
        variables, within = _quantity_statistics(ds, name, reference, confidence, family)
        if name in HEADLINES:
            met &= within
        for key, value in variables.items():
            ds[key] = value
    ds["contract_met"] = variable(
        dims, met.astype(np.int8), "1 if every seed jammed and every headline is within", "1"
    )
    worst_name, worst_value = _worst(ds, run)
    ds["worst_quantity"] = variable(dims, worst_name, "the headline furthest out in seed SDs", None)
    ds["worst_bias_sd"] = variable(dims, worst_value, "its bias / the reference's seed SD", "1")
    paper = names.index(PAPER)
    for name, (long_name, units) in COSTS.items():
        total = ds[name].sum("seed", min_count=1).values
        count = ds[name].notnull().sum("seed").values
        ds[f"{name}_total"] = variable(dims, total, f"{long_name}, summed over seeds", units)
        ds[f"{name}_total"].attrs["cell_methods"] = "realization: sum"
        with np.errstate(invalid="ignore", divide="ignore"):
            per_packing = np.where(count > 0, total / np.maximum(count, 1), np.nan)
            speedup = per_packing[paper][None, :] / per_packing
        ds[f"{name}_per_packing"] = variable(
            dims, per_packing, f"{long_name}, seed mean per packing", units
        )
        ds[f"{name}_per_packing"].attrs["cell_methods"] = SEED_MEAN_CELL_METHODS
        ds[f"speedup_{name}"] = variable(
            dims, speedup, f"speed-up: {name} per packing of paper / of the setting", "1"
        )
    return ds


def _worst(ds: xr.Dataset, run: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per (setting, case): the headline with the largest |bias| / SD_ref among those not within
    the contract (or among all when every one is), and that bias / SD_ref."""
    headlines = list(HEADLINES)
    ratio = np.stack([ds[f"{q}_bias_sd"].values for q in headlines])
    within = np.stack([ds[f"{q}_within"].values.astype(bool) for q in headlines])
    outside = ~within & run[None]
    size = np.where(np.isfinite(ratio), np.abs(ratio), np.inf)
    ranked = np.where(outside.any(axis=0)[None] & ~outside, -1.0, size)
    index = np.argmax(ranked, axis=0)
    name = np.where(run, np.array(headlines, dtype=str)[index], "")
    value = np.take_along_axis(ratio, index[None], axis=0)[0]
    return name.astype(str), np.where(run, value, np.nan)


def reference_seed_count(ds: xr.Dataset) -> int:
    """The number of seeds the grid's reference setting is run with."""
    return int(ds["seed_count"].sel(setting=ds.attrs["reference_setting"]))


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
