"""The analysis of the percolation study: the finite-size-scaling estimates of every sample and
their verdicts against the claims on record.

:func:`scaling_estimates`, per sample, with :func:`granet.study.scaling.finite_size_scaling` on
the jammed seeds of each size (L = √N) and the wrapping curve R of the config's kind (``mean`` =
(R_x + R_y)/2 by default): f_c^× (crossing of the two largest sizes), f_c^Δ (width
extrapolation), 1/ν, ν, β/ν, γ/ν with percentile-bootstrap intervals over seeds, and τ
(:func:`granet.study.scaling.fisher_exponent`) at the largest size, from the census at the stored
threshold nearest f_c (the config's ``critical_estimate``: f_c^Δ, the less noisy one in the
lattice check of docs/percolation.md, or f_c^×; the collapse figure uses the same).
Verdict (:func:`compatibility`): compatible when the interval holds the reference value
(:data:`RANDOM_PERCOLATION`; :data:`OSTOJIC` is empty: the project's notes record the claim
without values, so its verdicts are undetermined).
"""

from __future__ import annotations

import math
from collections.abc import Callable

import numpy as np
import xarray as xr

from granet.study import sweep
from granet.study.percolation.design import CRITICAL_ESTIMATES, DATASET_KIND
from granet.study.scaling import EVALUATE_AT, finite_size_scaling, fisher_exponent

__all__ = [
    "EXPONENTS",
    "OSTOJIC",
    "RANDOM_PERCOLATION",
    "SAMPLE_ESTIMATES",
    "SIZE_ESTIMATES",
    "VERDICTS",
    "compatibility",
    "scaling_estimates",
]

#: the exponents with a verdict, in table order
EXPONENTS = ("nu", "beta_over_nu", "gamma_over_nu", "tau")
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
        wrapping, largest_fraction, susceptibility = zip(*inputs, strict=True)
        try:
            result = finite_size_scaling(
                f,
                [math.sqrt(sizes[j]) for j in used],
                wrapping,
                largest_fraction,
                susceptibility,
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
