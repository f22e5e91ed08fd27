"""The force-network percolation study: does the contact network, thresholded at f/<F>, percolate
as random percolation does? (``snakemake --cores 2 percolation``, config/percolation.yaml)

Three claims are on record for the force networks of granular packings: a universality class of
their own (Ostojic, Somfai & Nienhuis, Nature 439, 828 (2006)), random percolation (Pathak et
al., PRE 96, 042901 (2017)) and no universality (Kovalcinova, Goullet & Kondic, PRE 93, 042903
(2016)). This study measures the exponents by finite-size scaling on packings in a periodic box
(``cell: periodic``: every grain a bulk grain, wrapping defined) and says, per sample and
exponent, whether the bootstrap interval holds the value of each claim.

Design (:func:`percolation_design`): the study's samples (config.yaml) with the config's
``overrides`` (``cell: periodic``), at sizes N and seeds 0 .. seeds-1, on the shared sweep over
cases of :mod:`granet.study.sweep` (one setting, :data:`SETTING`; one point per (sample, N)).

Measured per packing (:func:`measure_packing`), from the exact sweep of
:mod:`granet.network.percolation` evaluated on the config's grid f:

* curves over f: the largest-cluster fraction P = s_max / N, the susceptibility
  χ = Σ′ s² / N (clusters but the largest), the wrap events x, y, either, both, cross;
* scalars: the exact wrapping threshold of each event, the largest contact force / <F>, the
  packing fraction, virial pressure and contacts per grain, the costs and status of the sweep;
* the census of finite clusters (sizes and their counts) at each ``cluster_thresholds`` value,
  for τ = the exponent of n(s) ∝ s^-τ at f_c.

Analysis (:func:`scaling_estimates`), per sample, with :func:`granet.study.scaling.
finite_size_scaling` on the jammed seeds of each size (L = √N) and the wrapping curve R of the
config's kind (``mean`` = (R_x + R_y)/2 by default): f_c^× (crossing of the two largest sizes),
f_c^Δ (width extrapolation), 1/ν, ν, β/ν, γ/ν with percentile-bootstrap intervals over seeds,
and τ (:func:`granet.study.scaling.fisher_exponent`) at the largest size, from the census at the
stored threshold nearest f_c (the config's ``critical_estimate``: f_c^Δ, the less noisy one in
the lattice check of docs/percolation.md, or f_c^×; the collapse figure uses the same).
Verdict (:func:`compatibility`): compatible when the interval holds the reference value
(:data:`RANDOM_PERCOLATION`; :data:`OSTOJIC` is empty: the project's notes record the claim
without values, so its verdicts are undetermined).
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
import yaml

from granet import __version__
from granet.dem import ContactLaw, SimulationError, SimulationParameters
from granet.dem.integrate import check_time_step
from granet.dem.state import disc_mass
from granet.io import (
    SEED_COORDINATE_ATTRS,
    SEED_MEAN_CELL_METHODS,
    open_checked,
    reduced_unit_attrs,
    write_netcdf_atomic,
)
from granet.network.clusters import connected_components
from granet.network.graph import bulk_contacts
from granet.network.percolation import WRAP_KINDS, percolation_sweep
from granet.provenance import git_commit
from granet.study import sweep
from granet.study.config import (
    StudyConfigError,
    parameter_record,
    read_study_file,
    simulation_parameters,
)
from granet.study.scaling import EVALUATE_AT, finite_size_scaling, fisher_exponent
from granet.thresholds import ThresholdError, parse_thresholds

__all__ = [
    "CONFIG_KEYS",
    "DATASET_KIND",
    "EXPONENTS",
    "OSTOJIC",
    "POINT_KIND",
    "RANDOM_PERCOLATION",
    "SETTING",
    "VERDICTS",
    "PackingMeasurement",
    "PercolationConfigError",
    "PercolationDesign",
    "compatibility",
    "gather",
    "gather_points",
    "load_dataset",
    "load_point",
    "measure_packing",
    "percolation_design",
    "plot_collapse",
    "plot_wrapping",
    "point_dataset",
    "point_resources",
    "read_config",
    "report",
    "require_design",
    "run_point",
    "scaling_estimates",
    "write_dataset",
    "write_point",
]

POINT_KIND = "granet-percolation-point"
DATASET_KIND = "granet-percolation"
#: the one setting of the sweep: the samples in a periodic box
SETTING = "periodic"

CONFIG_KEYS = (
    "name",
    "samples",
    "overrides",
    "sizes",
    "seeds",
    "grid",
    "cluster_thresholds",
    "wrapping",
    "evaluate_at",
    "critical_estimate",
    "bootstrap",
)
BOOTSTRAP_KEYS = ("resamples", "seed", "confidence")
#: which f_c the collapse figure and τ use: f_c^× (crossing) or f_c^Δ (width extrapolation)
CRITICAL_ESTIMATES = {"crossing": "critical_threshold", "width": "critical_threshold_width"}
#: wrapping curves the analysis may use: an event of the sweep, or "mean" = (R_x + R_y) / 2
WRAPPING_CHOICES = ("mean", *WRAP_KINDS)

#: the exponents with a verdict, in table order
EXPONENTS = ("nu", "beta_over_nu", "gamma_over_nu", "tau")
EXPONENT_LABELS = {"nu": "ν", "beta_over_nu": "β/ν", "gamma_over_nu": "γ/ν", "tau": "τ"}
#: exact 2D random percolation (Stauffer & Aharony 1994; den Nijs 1979, Nienhuis 1982)
RANDOM_PERCOLATION: dict[str, float] = {
    "nu": 4.0 / 3.0,
    "beta_over_nu": 5.0 / 48.0,
    "gamma_over_nu": 43.0 / 24.0,
    "tau": 187.0 / 91.0,
}
#: Ostojic, Somfai & Nienhuis (2006): the notes of the project record their claim (a class of
#: its own) without exponent values; enter a value here with its source to get its verdicts
OSTOJIC: dict[str, float] = {}
#: verdict codes of :func:`compatibility`
VERDICTS = {1: "compatible", 0: "not compatible", -1: "undetermined"}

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


class PercolationConfigError(ValueError):
    """The percolation config holds a value of the wrong form; the message names the key."""


@dataclasses.dataclass(frozen=True, kw_only=True)
class PercolationDesign(sweep.CaseSweep):
    """The expanded study: the sweep over (sample, N) cases plus the analysis settings.

    Attributes (besides those of :class:`granet.study.sweep.CaseSweep`)
    ----------
    name : the study's name: its files are results/<name>.nc, results/<name>.md,
        results/figures/<name>_wrapping.png, ...
    sample_names : the samples, in config order
    sizes : the N, ascending
    grid : float64 (n_f,) the thresholds f/<F> of the curves, ascending
    cluster_thresholds : float64 the thresholds of the cluster census, ascending
    wrapping : the wrapping curve of the analysis (:data:`WRAPPING_CHOICES`)
    evaluate_at : where P and chi are read (:func:`granet.study.scaling.finite_size_scaling`)
    critical_estimate : the f_c of the collapse figure and of τ (:data:`CRITICAL_ESTIMATES`)
    n_boot, bootstrap_seed, confidence : the bootstrap over seeds
    """

    name: str
    sample_names: tuple[str, ...]
    sizes: tuple[int, ...]
    grid: np.ndarray
    cluster_thresholds: np.ndarray
    wrapping: str
    evaluate_at: str | float
    critical_estimate: str
    n_boot: int
    bootstrap_seed: int
    confidence: float

    def record(self, sample: str) -> dict[str, Any]:
        """The parameter record of ``sample`` (a plain dict)."""
        return self.parameter_record(SETTING, sample)


def _integer(value: Any, key: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int) or value < minimum:
        raise PercolationConfigError(f"{key}: expected an integer of at least {minimum}")
    return int(value)


def _thresholds(spec: Any, key: str) -> np.ndarray:
    try:
        values = parse_thresholds(spec)
    except ThresholdError as exc:
        raise PercolationConfigError(f"{key}: {exc}") from None
    return np.sort(values)


def percolation_design(
    config: Mapping[str, Any], study_config: Mapping[str, Any]
) -> PercolationDesign:
    """The design of a percolation config (config/percolation.yaml) over the study's samples.

    Parameters
    ----------
    config : the percolation config: name, samples (names in config.yaml's table), overrides
        (DEM parameters of every sample; must give ``cell: periodic``), sizes (N, at least two),
        seeds (count, >= 2), grid and cluster_thresholds (threshold grids of
        :func:`granet.thresholds.parse_thresholds`), wrapping, evaluate_at, critical_estimate
        (crossing or width), bootstrap ({resamples, seed, confidence})
    study_config : the study config (config.yaml): its ``dem:``, preset and sample table

    Returns
    -------
    :class:`PercolationDesign`; every sample's parameters are validated (time step included).

    Raises
    ------
    PercolationConfigError naming the key.
    """
    if not isinstance(config, Mapping):
        raise PercolationConfigError("expected a mapping at the top level")
    unknown = sorted(set(config) - set(CONFIG_KEYS))
    if unknown:
        raise PercolationConfigError(f"unknown keys {unknown} (known: {', '.join(CONFIG_KEYS)})")
    missing = [key for key in CONFIG_KEYS if key not in config]
    if missing:
        raise PercolationConfigError(f"missing keys {missing}")
    name = config["name"]
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z][A-Za-z0-9_-]*", name):
        raise PercolationConfigError(
            f"name: expected a file-name word (letters, digits, _ and -), got {name!r}"
        )
    samples = config["samples"]
    if (
        not isinstance(samples, list)
        or not samples
        or not all(isinstance(s, str) for s in samples)
        or len(set(samples)) != len(samples)
    ):
        raise PercolationConfigError("samples: expected a list of distinct sample names")
    overrides = config["overrides"]
    if not isinstance(overrides, Mapping):
        raise PercolationConfigError("overrides: expected a mapping of DEM parameters")
    overrides = dict(overrides)
    sizes = config["sizes"]
    if not isinstance(sizes, list) or len(sizes) < 2:
        raise PercolationConfigError(
            "sizes: expected a list of at least two N (finite-size scaling)"
        )
    sizes = [_integer(n, "sizes", 16) for n in sizes]
    if len(set(sizes)) != len(sizes):
        raise PercolationConfigError("sizes: values repeat")
    sizes = tuple(sorted(sizes))
    seeds = tuple(range(_integer(config["seeds"], "seeds", 2)))
    grid = _thresholds(config["grid"], "grid")
    if grid.size < 2:
        raise PercolationConfigError("grid: expected at least two thresholds")
    cluster_thresholds = _thresholds(config["cluster_thresholds"], "cluster_thresholds")
    if cluster_thresholds[0] < grid[0] or cluster_thresholds[-1] > grid[-1]:
        raise PercolationConfigError(
            f"cluster_thresholds: must lie within the grid [{grid[0]:g}, {grid[-1]:g}]"
        )
    wrapping = config["wrapping"]
    if wrapping not in WRAPPING_CHOICES:
        raise PercolationConfigError(
            f"wrapping: expected one of {', '.join(WRAPPING_CHOICES)}, got {wrapping!r}"
        )
    evaluate_at = config["evaluate_at"]
    if isinstance(evaluate_at, bool) or not (
        evaluate_at in EVALUATE_AT
        or (isinstance(evaluate_at, (int, float)) and math.isfinite(evaluate_at))
    ):
        raise PercolationConfigError(
            f"evaluate_at: expected one of {', '.join(EVALUATE_AT)} or a number, "
            f"got {evaluate_at!r}"
        )
    if not isinstance(evaluate_at, str):
        evaluate_at = float(evaluate_at)
    critical_estimate = config["critical_estimate"]
    if critical_estimate not in CRITICAL_ESTIMATES:
        raise PercolationConfigError(
            f"critical_estimate: expected one of {', '.join(CRITICAL_ESTIMATES)}, "
            f"got {critical_estimate!r}"
        )
    boot = config["bootstrap"]
    if not isinstance(boot, Mapping) or set(boot) != set(BOOTSTRAP_KEYS):
        raise PercolationConfigError(f"bootstrap: expected the keys {', '.join(BOOTSTRAP_KEYS)}")
    n_boot = _integer(boot["resamples"], "bootstrap.resamples", 1)
    bootstrap_seed = _integer(boot["seed"], "bootstrap.seed", 0)
    confidence = boot["confidence"]
    if (
        isinstance(confidence, bool)
        or not isinstance(confidence, (int, float))
        or not 0 < confidence < 1
    ):
        raise PercolationConfigError("bootstrap.confidence: expected a number in (0, 1)")

    records: dict[str, dict[str, Any]] = {}
    for sample in samples:
        try:
            base = parameter_record(simulation_parameters(study_config, sample))
        except (StudyConfigError, ValueError) as exc:
            raise PercolationConfigError(
                f"samples: {sample!r} in the study config: {exc}"
            ) from None
        record = {**base, **overrides}
        try:
            params = SimulationParameters(**record)
            # the smallest disc sets the stability limit (refused before any job runs)
            smallest = disc_mass(np.array([0.5 * params.diameter_small]), params.diameter_large)
            check_time_step(
                ContactLaw.from_parameters(params),
                smallest,
                params.time_step,
                params.stability_fraction,
            )
        except (TypeError, ValueError, SimulationError) as exc:
            raise PercolationConfigError(f"overrides (sample {sample}): {exc}") from None
        if params.cell != "periodic":
            raise PercolationConfigError(
                f"overrides: the study needs cell: periodic (wrapping is defined in a periodic "
                f"box only); sample {sample} has cell: {params.cell}"
            )
        records[sample] = parameter_record(params)
    cases = tuple((sample, n) for sample in samples for n in sizes)
    setting = sweep.CaseSetting(name=SETTING, overrides=overrides, cases=cases, reference=SETTING)
    return PercolationDesign(
        cases=cases,
        seeds=seeds,
        settings=(setting,),
        records={SETTING: records},
        name=name,
        sample_names=tuple(samples),
        sizes=sizes,
        grid=grid,
        cluster_thresholds=cluster_thresholds,
        wrapping=str(wrapping),
        evaluate_at=evaluate_at,
        critical_estimate=str(critical_estimate),
        n_boot=n_boot,
        bootstrap_seed=bootstrap_seed,
        confidence=float(confidence),
    )


def require_design(
    design: PercolationDesign | None, path: str | Path, error: str | None = None
) -> PercolationDesign:
    """``design``, or the error that stops a percolation target: PercolationConfigError(``error``)
    for a config the study config refused, or naming the missing config file ``path``."""
    if error is not None:
        raise PercolationConfigError(error)
    if design is None:
        raise PercolationConfigError(f"no percolation config at {path}")
    return design


def read_config(path: str | Path) -> dict[str, Any] | None:
    """The percolation config at ``path`` (None if there is no such file)."""
    return read_study_file(path, PercolationConfigError)


# ---------------------------------------------------------------------------------------------
# what is measured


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


# ---------------------------------------------------------------------------------------------
# the dataset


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


# ---------------------------------------------------------------------------------------------
# the analysis


def compatibility(low: float, high: float, reference: float | None) -> int:
    """Verdict of an interval against a reference value: 1 (compatible: low <= reference <=
    high), 0 (not compatible), -1 (undetermined: no reference value or a NaN bound)."""
    if reference is None or not all(math.isfinite(float(v)) for v in (low, high, reference)):
        return -1
    return int(float(low) <= float(reference) <= float(high))


#: scalar estimates per sample (ScalingEstimate fields) and their long names
SAMPLE_ESTIMATES = {
    "critical_threshold": "f_c^x: crossing of the wrapping curves of the two largest sizes",
    "critical_threshold_width": "f_c^Delta: intercept of f_L = f_c + a Delta_L",
    "inverse_nu": "1/nu: -slope of ln Delta_L on ln L",
    "nu": "correlation-length exponent nu",
    "beta_over_nu": "beta/nu: -slope of ln P(f*_L) on ln L",
    "gamma_over_nu": "gamma/nu: slope of ln chi(f*_L) on ln L",
}
#: estimates per (sample, N) and their long names
SIZE_ESTIMATES = {
    "pseudo_critical": "f_L: seed mean of the wrapping thresholds",
    "width": "Delta_L: seed standard deviation of the wrapping thresholds",
    "largest_fraction_at": "seed mean P at the evaluation threshold f*_L",
    "susceptibility_at": "seed mean chi at the evaluation threshold f*_L",
}
_SIZE_FIELDS = {"largest_fraction_at": "largest_fraction", "susceptibility_at": "susceptibility"}
#: the estimates that are thresholds f/<F> (or spreads of them): reduced unit <F>; the others
#: are exponents and fractions
_THRESHOLD_ESTIMATES = frozenset(
    {"critical_threshold", "critical_threshold_width", "pseudo_critical", "width", "tau_threshold"}
)


def _unit(name: str) -> str:
    return "<F>" if name in _THRESHOLD_ESTIMATES else "1"


def _nan_estimates(n_samples: int, n_sizes: int) -> dict[str, np.ndarray]:
    out = {}
    for name in SAMPLE_ESTIMATES:
        for suffix in ("", "_low", "_high"):
            out[name + suffix] = np.full(n_samples, np.nan)
    for name in SIZE_ESTIMATES:
        for suffix in ("", "_low", "_high"):
            out[name + suffix] = np.full((n_samples, n_sizes), np.nan)
    for suffix in ("", "_low", "_high"):
        out["crossing" + suffix] = np.full((n_samples, max(n_sizes - 1, 1)), np.nan)
        out["tau" + suffix] = np.full(n_samples, np.nan)
    for name in ("tau_threshold", "tau_stderr"):
        out[name] = np.full(n_samples, np.nan)
    for name in ("tau_s_min", "tau_n_tail", "tau_N"):
        out[name] = np.full(n_samples, -1, dtype=np.int64)
    out["scaling_seeds"] = np.zeros((n_samples, n_sizes), dtype=np.int32)
    return out


def _census_sizes(ds: xr.Dataset, i: int, n: int, seeds: np.ndarray, f: float) -> list:
    """The finite cluster sizes of each seed at census threshold f (sample index i, size n)."""
    rows = (
        (ds["census_sample"].values == i)
        & (ds["census_N"].values == n)
        & (ds["census_threshold"].values == f)
    )
    seed_of = ds["census_seed"].values[rows]
    size = ds["census_size"].values[rows]
    count = ds["census_count"].values[rows]
    return [np.repeat(size[seed_of == s], count[seed_of == s]) for s in seeds]


def scaling_estimates(ds: xr.Dataset, log: Callable[[str], None] | None = None) -> xr.Dataset:
    """The finite-size-scaling estimates of every sample added to a gathered dataset.

    Per sample, the seeds with ``jammed`` = 1 of each N with at least two of them enter
    :func:`granet.study.scaling.finite_size_scaling` (L = √N, the per-seed
    ``wrapping_probability``, ``largest_cluster_fraction`` and ``susceptibility``; the dataset's
    ``evaluate_at`` and bootstrap attributes). τ: :func:`granet.study.scaling.fisher_exponent` on
    the census of the largest N at the census threshold nearest the f_c named by the attribute
    ``critical_estimate`` (NaN when that f_c is NaN or more than half a census step outside the
    census thresholds).

    Returns
    -------
    A new dataset with, per sample, every field of :data:`SAMPLE_ESTIMATES` and ``tau`` (each
    with ``_low`` and ``_high``: the bootstrap interval), ``tau_threshold``, ``tau_N``,
    ``tau_s_min``, ``tau_n_tail``, ``tau_stderr``; per (sample, N) those of
    :data:`SIZE_ESTIMATES` and ``scaling_seeds``; per (sample, pair) ``crossing`` of sizes
    N[pair] and N[pair + 1]; the reference values ``random_percolation(exponent)`` and
    ``ostojic(exponent)`` (NaN: no value); the verdicts ``verdict_random(sample, exponent)`` and
    ``verdict_ostojic(sample, exponent)`` (:func:`compatibility`).

    Raises
    ------
    ValueError (naming the sample) when a seed's wrapping transition lies outside the grid.
    """
    samples = [str(s) for s in ds["sample"].values]
    sizes = [int(n) for n in ds["N"].values]
    f = ds["f"].values
    census_f = ds["cluster_threshold"].values
    evaluate_at = ds.attrs["evaluate_at"]
    if evaluate_at not in EVALUATE_AT:
        evaluate_at = float(evaluate_at)
    n_boot, boot_seed = int(ds.attrs["n_boot"]), int(ds.attrs["bootstrap_seed"])
    confidence = float(ds.attrs["confidence"])
    out = _nan_estimates(len(samples), len(sizes))
    jammed = ds["jammed"].values == 1
    for i, sample in enumerate(samples):
        used, inputs = [], []
        for j in range(len(sizes)):
            keep = jammed[i, j]
            out["scaling_seeds"][i, j] = int(keep.sum())
            if keep.sum() >= 2:
                used.append(j)
                inputs.append(
                    tuple(
                        ds[name].values[i, j][keep]
                        for name in (
                            "wrapping_probability",
                            "largest_cluster_fraction",
                            "susceptibility",
                        )
                    )  # fmt: skip
                )
        if len(used) < 2:
            if log is not None:
                log(f"{sample}: fewer than two sizes with two jammed seeds; no estimate")
            continue
        try:
            result = finite_size_scaling(
                f,
                [math.sqrt(sizes[j]) for j in used],
                *zip(*inputs, strict=True),
                evaluate_at=evaluate_at,
                n_boot=n_boot,
                seed=boot_seed,
                confidence=confidence,
            )
        except ValueError as exc:
            raise ValueError(f"percolation analysis, sample {sample}: {exc}") from None
        for name in SAMPLE_ESTIMATES:
            estimate = getattr(result, name)
            out[name][i], out[name + "_low"][i], out[name + "_high"][i] = (
                estimate.value, estimate.low, estimate.high,
            )  # fmt: skip
        for name in SIZE_ESTIMATES:
            estimate = getattr(result, _SIZE_FIELDS.get(name, name))
            for suffix, values in (("", estimate.value), ("_low", estimate.low),
                                   ("_high", estimate.high)):  # fmt: skip
                out[name + suffix][i, used] = values
        if used == list(range(len(sizes))):
            for suffix, values in (("", result.crossing.value), ("_low", result.crossing.low),
                                   ("_high", result.crossing.high)):  # fmt: skip
                out["crossing" + suffix][i, : len(sizes) - 1] = values
        # tau at the largest size used, at the stored census threshold nearest f_c
        critical = out[CRITICAL_ESTIMATES[ds.attrs["critical_estimate"]]][i]
        j = used[-1]
        if math.isfinite(critical) and census_f.size:
            k = int(np.argmin(np.abs(census_f - critical)))
            step = float(np.max(np.diff(census_f))) if census_f.size > 1 else 0.0
            if abs(census_f[k] - critical) <= 0.5 * step + 1e-12:
                seeds = ds["seed"].values[jammed[i, j]]
                fisher = fisher_exponent(
                    _census_sizes(ds, i, sizes[j], seeds, census_f[k]),
                    n_boot=n_boot,
                    seed=boot_seed,
                )
                out["tau"][i], out["tau_low"][i], out["tau_high"][i] = (
                    fisher.tau.value, fisher.tau.low, fisher.tau.high,
                )  # fmt: skip
                out["tau_threshold"][i] = census_f[k]
                out["tau_N"][i] = sizes[j]
                out["tau_s_min"][i] = fisher.s_min
                out["tau_n_tail"][i] = fisher.n_tail
                out["tau_stderr"][i] = fisher.stderr
            elif log is not None:
                log(f"{sample}: f_c = {critical:.4g} lies outside the census thresholds; no tau")
    result_ds = ds.copy()
    for name in SAMPLE_ESTIMATES:
        for suffix, text in (("", ""), ("_low", " (lower bound)"), ("_high", " (upper bound)")):
            result_ds[name + suffix] = sweep.variable(
                "sample", out[name + suffix], SAMPLE_ESTIMATES[name] + text, _unit(name)
            )
    for name in SIZE_ESTIMATES:
        for suffix, text in (("", ""), ("_low", " (lower bound)"), ("_high", " (upper bound)")):
            result_ds[name + suffix] = sweep.variable(
                ("sample", "N"), out[name + suffix], SIZE_ESTIMATES[name] + text, _unit(name)
            )
    result_ds["scaling_seeds"] = sweep.variable(
        ("sample", "N"), out["scaling_seeds"], "jammed seeds in the scaling analysis", "1"
    )
    pairs = max(len(sizes) - 1, 1)
    for suffix, text in (("", ""), ("_low", " (lower bound)"), ("_high", " (upper bound)")):
        result_ds["crossing" + suffix] = sweep.variable(
            ("sample", "pair"),
            out["crossing" + suffix],
            "crossing of the seed-mean wrapping curves of N[pair] and N[pair + 1]" + text,
            "<F>",
        )
        result_ds["tau" + suffix] = sweep.variable(
            "sample",
            out["tau" + suffix],
            "Fisher exponent tau of n(s) at the census threshold nearest f_c, largest N" + text,
            "1",
        )
    result_ds = result_ds.assign_coords(
        pair=("pair", np.arange(pairs, dtype=np.int32), {"long_name": "pair of successive sizes"})
    )
    for name, text in (
        ("tau_threshold", "census threshold f/<F> of tau"),
        ("tau_stderr", "analytic standard error of tau"),
    ):
        result_ds[name] = sweep.variable("sample", out[name], text, _unit(name))
    for name, text in (
        ("tau_N", "N of tau (-1: none)"),
        ("tau_s_min", "s_min of the tau fit (Kolmogorov-Smirnov rule; -1: none)"),
        ("tau_n_tail", "clusters with s >= s_min in the tau fit (-1: none)"),
    ):
        result_ds[name] = sweep.variable("sample", out[name], text, "1")
    result_ds = result_ds.assign_coords(
        exponent=("exponent", np.array(EXPONENTS, dtype=str), {"long_name": "exponent"})
    )
    for key, values, text in (
        ("random_percolation", RANDOM_PERCOLATION,
         "exact 2D random percolation (Stauffer & Aharony 1994)"),
        ("ostojic", OSTOJIC, "Ostojic, Somfai & Nienhuis, Nature 439, 828 (2006); NaN: no value "
         "in the project's notes"),
    ):  # fmt: skip
        result_ds[key] = sweep.variable(
            "exponent", np.array([values.get(e, np.nan) for e in EXPONENTS]), text, "1"
        )
        verdicts = np.array(
            [
                [
                    compatibility(out[e + "_low"][i], out[e + "_high"][i], values.get(e))
                    for e in EXPONENTS
                ]
                for i in range(len(samples))
            ],
            dtype=np.int8,
        )
        short = key.split("_")[0]
        result_ds[f"verdict_{short}"] = (
            ("sample", "exponent"),
            verdicts,
            {
                "long_name": f"does the {confidence:.0%} interval hold the value of {text}?",
                "flag_values": np.array([-1, 0, 1], dtype=np.int8),
                "flag_meanings": "undetermined not_compatible compatible",
            },
        )
    result_ds.attrs["granet_kind"] = DATASET_KIND
    return result_ds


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


# ---------------------------------------------------------------------------------------------
# the report


def _interval(ds: xr.Dataset, name: str, sample: str, digits: int = 3) -> str:
    value = float(ds[name].sel(sample=sample))
    low = float(ds[f"{name}_low"].sel(sample=sample))
    high = float(ds[f"{name}_high"].sel(sample=sample))
    if not math.isfinite(value):
        return "–"
    if not (math.isfinite(low) and math.isfinite(high)):
        return f"{value:.{digits}f}"
    return f"{value:.{digits}f} [{low:.{digits}f}, {high:.{digits}f}]"


def report(ds: xr.Dataset) -> str:
    """The study's markdown (results/<name>.md) from the dataset: the estimates per sample with
    their intervals, the verdicts against random percolation and Ostojic et al., the sizes'
    pseudo-critical points and widths, and the cost per packing."""
    level = f"{float(ds.attrs['confidence']):.0%}"
    samples = [str(s) for s in ds["sample"].values]
    sizes = [int(n) for n in ds["N"].values]
    lines = [
        f"Dataset commit `{ds.attrs.get('git_commit', 'unknown')}` (granet "
        f"{ds.attrs.get('granet_version', 'unknown')}).",
        "",
        f"## Estimates per sample ({level} percentile-bootstrap intervals over seeds, "
        f"{int(ds.attrs['n_boot'])} resamples)",
        "",
        "| sample | f_c^× | f_c^Δ | 1/ν | ν | β/ν | γ/ν | τ |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for sample in samples:
        cells = [
            _interval(ds, name, sample)
            for name in ("critical_threshold", "critical_threshold_width", "inverse_nu", "nu",
                         "beta_over_nu", "gamma_over_nu", "tau")
        ]  # fmt: skip
        lines.append(f"| {sample} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "f_c^×: crossing of the seed-mean wrapping curves "
        f"(R: {_wrapping_text(ds.attrs['wrapping'])}) of N = {sizes[-2]} and {sizes[-1]}; "
        "f_c^Δ: extrapolation f_L = f_c + a Δ_L. β/ν and "
        f"γ/ν read at {_evaluation_text(ds.attrs['evaluate_at'])} (granet.study.scaling). τ: "
        "pooled discrete MLE "
        "of the finite clusters at the census threshold nearest "
        f"{_critical_label(ds)} at the largest N:",
        "",
        "| sample | N | census f/<F> | s_min | clusters in the tail |",
        "|---|---|---|---|---|",
    ]
    for sample in samples:
        n = int(ds["tau_N"].sel(sample=sample))
        if n < 0:
            lines.append(f"| {sample} | – | – | – | – |")
            continue
        if not math.isfinite(float(ds["tau"].sel(sample=sample))):
            at = float(ds["tau_threshold"].sel(sample=sample))
            lines.append(f"| {sample} | {n} | {at:.3f} | no fit (too few clusters) | – |")
            continue
        lines.append(
            f"| {sample} | {n} | {float(ds['tau_threshold'].sel(sample=sample)):.3f} | "
            f"{int(ds['tau_s_min'].sel(sample=sample))} | "
            f"{int(ds['tau_n_tail'].sel(sample=sample))} |"
        )
    lines += [
        "",
        "τ's interval is statistical only: on bond percolation at L = 96 the same estimator lies "
        "0.03–0.07 above 187/91 (docs/percolation.md, corrections to scaling at small s_min).",
        "",
        f"## Verdicts: does the {level} interval hold the reference value?",
        "",
        "| sample | " + " | ".join(
            f"{EXPONENT_LABELS[e]}: random ({_reference_text(ds, 'random_percolation', e)})"
            for e in EXPONENTS
        ) + " | " + " | ".join(
            f"{EXPONENT_LABELS[e]}: Ostojic ({_reference_text(ds, 'ostojic', e)})"
            for e in EXPONENTS
        ) + " |",
        "|---|" + "---|" * (2 * len(EXPONENTS)),
    ]  # fmt: skip
    for sample in samples:
        cells = [
            VERDICTS[int(ds[key].sel(sample=sample, exponent=e))]
            for key in ("verdict_random", "verdict_ostojic")
            for e in EXPONENTS
        ]
        lines.append(f"| {sample} | " + " | ".join(cells) + " |")
    lines += [
        "",
        "Random percolation: ν = 4/3, β/ν = 5/48, γ/ν = 43/24, τ = 187/91 (exact). Ostojic, "
        "Somfai & Nienhuis (2006) claim a class of its own; no values of theirs are recorded "
        "here, so those verdicts are undetermined.",
        "",
        "## Sizes",
        "",
        "| sample | N | seeds (jammed/run) | f_L | Δ_L | P(f*_L) | χ(f*_L) | CPU s per packing |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for sample in samples:
        for n in sizes:
            jammed = ds["jammed"].sel(sample=sample, N=n).values
            cpu = ds["cpu_seconds"].sel(sample=sample, N=n).values
            cells = []
            for name in ("pseudo_critical", "width", "largest_fraction_at", "susceptibility_at"):
                value = float(ds[name].sel(sample=sample, N=n))
                cells.append(f"{value:.4g}" if math.isfinite(value) else "–")
            lines.append(
                f"| {sample} | {n} | {int(np.nansum(jammed))}/{jammed.size} | "
                + " | ".join(cells)
                + f" | {np.nanmean(cpu):.2f} |"
            )
    return "\n".join(lines) + "\n"


def _evaluation_text(evaluate_at: str) -> str:
    named = {"pseudo": "each size's pseudo-critical point f_L", "crossing": "f_c^×",
             "width": "f_c^Δ"}  # fmt: skip
    return named.get(evaluate_at, f"f/<F> = {evaluate_at}")


def _critical_label(ds: xr.Dataset) -> str:
    return {"crossing": "f_c^×", "width": "f_c^Δ"}[ds.attrs["critical_estimate"]]


def _reference_text(ds: xr.Dataset, key: str, exponent: str) -> str:
    value = float(ds[key].sel(exponent=exponent))
    return f"{value:.4g}" if math.isfinite(value) else "no value"


# ---------------------------------------------------------------------------------------------
# the figures


def _panels(ds: xr.Dataset, width: float = 4.4, height: float = 3.6):
    from granet.figures import new_figure

    samples = [str(s) for s in ds["sample"].values]
    fig = new_figure(width * len(samples), height)
    axes = np.atleast_1d(fig.subplots(1, len(samples), squeeze=False)).ravel()
    return fig, samples, axes


def plot_wrapping(ds: xr.Dataset, path: str | Path, dpi: int = 150) -> Path:
    """results/figures/<name>_wrapping.png: per sample, the seed-mean wrapping curve R_L(f) of
    each size around the transition; the crossing f_c^× of the two largest sizes marked (dashed,
    its interval shaded), f_c^Δ dotted."""
    from granet.figures import F_LABEL, save_figure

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
    all sizes fall on one if the scaling form P = L^(-β/ν) F((f − f_c) L^(1/ν)) holds."""
    from granet.figures import save_figure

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
