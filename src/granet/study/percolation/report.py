"""The report of the percolation study (results/<name>.md), from the gathered dataset."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granet.study.percolation.analysis import EXPONENTS, VERDICTS
from granet.study.percolation.gather import _wrapping_text

__all__ = ["EXPONENT_LABELS", "report"]

#: the exponents as the tables write them
EXPONENT_LABELS = {"nu": "ν", "beta_over_nu": "β/ν", "gamma_over_nu": "γ/ν", "tau": "τ"}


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
