"""The design of the percolation study: the config (config/percolation.yaml) into the sweep over
(sample, N) cases of :mod:`granet.study.sweep` with the analysis settings.

:func:`percolation_design`: the study's samples (config.yaml) with the config's ``overrides``
(``cell: periodic``), at sizes N and seeds 0 .. seeds-1, one setting (:data:`SETTING`), one point
per (sample, N); every sample's parameters are checked (time step included) before any job runs.
The study's fixed names live here too: its setting and the kinds of its two files.
"""

from __future__ import annotations

import dataclasses
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from granet.dem import SimulationError, SimulationParameters
from granet.dem.placement import check_protocol_time_step
from granet.network.percolation import WRAP_KINDS
from granet.study import sweep
from granet.study.config import (
    StudyConfigError,
    parameter_record,
    read_study_file,
    simulation_parameters,
)
from granet.study.scaling import EVALUATE_AT
from granet.thresholds import ThresholdError, parse_thresholds

__all__ = [
    "BOOTSTRAP_KEYS",
    "CONFIG_KEYS",
    "CRITICAL_ESTIMATES",
    "DATASET_KIND",
    "POINT_KIND",
    "SETTING",
    "WRAPPING_CHOICES",
    "PercolationConfigError",
    "PercolationDesign",
    "percolation_design",
    "read_config",
    "require_design",
]

#: the granet_kind of a (sample, N) point file and of the gathered dataset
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


class PercolationConfigError(ValueError):
    """The percolation config holds a value of the wrong form; the message names the key."""


@dataclasses.dataclass(frozen=True, kw_only=True)
class PercolationDesign(sweep.CaseSweep[sweep.CaseSetting]):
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
            # the protocol's own test, refused before any job runs
            check_protocol_time_step(params)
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
