"""Finite-size scaling of a percolation transition: f_c, 1/ν, β/ν, γ/ν, τ with bootstrap intervals.

**Input.** For each system size L (L = sqrt(N) for N grains or sites), per-seed curves on one
common, increasing threshold grid f: the wrapping indicator R (0/1 per seed; a probability is
accepted), the largest-cluster fraction P and the susceptibility chi = sum' s^2 / N (clusters but
the largest). :func:`curves_from_sweeps` takes them from the exact sweeps of
:mod:`granet.network.percolation`.

**Scaling forms** (D. Stauffer & A. Aharony, *Introduction to Percolation Theory*, 2nd ed. 1994,
chapter 4), with x = (f - f_c) L^(1/ν):

    R_L(f) = Φ(x),    P_L(f) = L^(-β/ν) F_P(x),    chi_L(f) = L^(γ/ν) F_chi(x).

**Estimators** (bars are means over the seeds of one size):

1. *Crossings.* The seed-mean wrapping curves of two sizes cross at f_c up to corrections to
   scaling (Φ does not depend on L). For each pair of successive sizes the crossing is where
   D = R̄_{L'} - R̄_L changes sign, by linear interpolation between the last grid point of one sign
   and the first of the other. Noise can make D change sign several times where both curves are
   nearly 0 or 1; the crossing kept is the one between the two adjacent runs of one sign that
   weigh most (the larger min(sum |D| left, sum |D| right)). f_c^× is the crossing of the two
   largest sizes.
2. *Wrapping thresholds.* Each seed's curve gives f_w = f_0 + ∫ R df over the grid (trapezoid):
   for a step curve that is 1 below a threshold and 0 above it, f_w is that threshold to within
   half a grid step (the curve must be 1 at the first and 0 at the last grid point; increasing
   curves are mirrored: f_w = f_end - ∫ R df). Per size: the pseudo-critical point f_L = mean f_w
   and the width Δ_L = standard deviation of f_w over seeds (ddof = 1). Both shifts and widths
   scale as L^(-1/ν) (Stauffer & Aharony section 4.1), so 1/ν = -slope of ln Δ_L against ln L
   (least squares, :func:`granet.network.clusters.fit_power_law`; this is the slope dR/df ∝
   L^(1/ν) of the wrapping curve at f_c, measured through the spread of its derivative), and
   f_c^Δ = intercept of the least-squares line f_L = f_c + a Δ_L (no ν needed).
3. *β/ν and γ/ν.* -β/ν and γ/ν are the least-squares slopes of ln P̄_L(f*_L) and ln chī_L(f*_L)
   against ln L. By default f*_L is the pseudo-critical point f_L of each size: since
   (f_L - f_c) L^(1/ν) tends to a constant, P̄_L(f_L) ∝ L^(-β/ν) without knowing f_c, and the
   seed mean f_L is far less noisy than a crossing. ``evaluate_at`` can instead name a single
   f_c for every size: the crossing estimate, the width-extrapolated one, or a given number.
   The values at f*_L interpolate the seed-mean curves linearly.
4. *Intervals.* Percentile bootstrap: the seeds of each size are resampled with replacement
   (independently per size), everything above is recomputed, and the (1 ± confidence)/2
   percentiles of ``n_boot`` resamples bound each quantity (B. Efron & R. J. Tibshirani, *An
   Introduction to the Bootstrap*, 1993); the random stream is ``numpy.random.default_rng(seed)``.
   With a single f_c the interval includes the uncertainty of f_c.
5. *τ.* The Fisher exponent of n(s) ∝ s^-τ at f_c, by the discrete power-law MLE of the finite
   clusters of all seeds pooled (:func:`granet.network.powerlaw.pooled_power_law`: s_min by the
   Kolmogorov–Smirnov rule, interval by resampling seeds).

Why chi = sum' s^2 / N and not granet's ``mean_cluster_size_weighted`` (sum' s^2 / sum' s): both
scale as L^(γ/ν), but the denominator sum' s / N, the fraction of grains in finite clusters, drifts
with L as P∞ does (∝ L^(-β/ν)), a correction that is large at the sizes of a simulation.

Exact values of 2D random percolation: ν = 4/3, β/ν = 5/48, γ/ν = 43/24, τ = 187/91; f_c of bond
percolation on the square lattice is p_c = 1/2.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike

from granet.network.clusters import fit_power_law
from granet.network.percolation import WRAP_KINDS
from granet.network.powerlaw import DEFAULT_MIN_TAIL, DEFAULT_N_BOOT, pooled_power_law

#: named choices of the threshold at which P and chi are read (or give a number)
EVALUATE_AT = ("pseudo", "crossing", "width")


@dataclass(frozen=True)
class Estimate:
    """A point estimate with its bootstrap interval; value, low and high are floats or arrays of
    one shape (NaN where undefined)."""

    value: float | np.ndarray
    low: float | np.ndarray
    high: float | np.ndarray

    def contains(self, x: float) -> bool:
        """True when low <= x <= high (scalar estimates)."""
        return bool(self.low <= x <= self.high)


@dataclass(frozen=True)
class ScalingEstimate:
    """Result of :func:`finite_size_scaling` (every field an :class:`Estimate` but the first
    three and the last two).

    Attributes
    ----------
    sizes : float64 (n_L,) the sizes L, increasing
    n_seeds : int64 (n_L,) seeds of each size
    evaluate_at : where P and chi were read: "pseudo", "crossing", "width" or the given f_c
    crossing : (n_L - 1,) crossings of the seed-mean wrapping curves of successive sizes
    critical_threshold : f_c^×, crossing of the two largest sizes
    critical_threshold_width : f_c^Δ, intercept of f_L = f_c + a Δ_L
    pseudo_critical : (n_L,) f_L, mean wrapping threshold of each size
    width : (n_L,) Δ_L, standard deviation of the wrapping threshold over seeds
    inverse_nu, nu : 1/ν (= -slope of ln Δ_L on ln L) and ν
    largest_fraction, susceptibility : (n_L,) P̄_L and chī_L at the evaluation thresholds
    beta_over_nu, gamma_over_nu : β/ν and γ/ν
    n_boot, confidence : bootstrap resamples and interval level
    """

    sizes: np.ndarray
    n_seeds: np.ndarray
    evaluate_at: str | float
    crossing: Estimate
    critical_threshold: Estimate
    critical_threshold_width: Estimate
    pseudo_critical: Estimate
    width: Estimate
    inverse_nu: Estimate
    nu: Estimate
    largest_fraction: Estimate
    susceptibility: Estimate
    beta_over_nu: Estimate
    gamma_over_nu: Estimate
    n_boot: int
    confidence: float


def curve_crossing(f, first, second) -> float:
    """The threshold at which the curves ``first`` and ``second`` (on the grid f) cross.

    With D = second - first on the grid, the crossing lies between two successive non-zero
    values of D of opposite signs, D_j and D_k (j < k, zeros between them skipped), at
    ``f_j + D_j (f_k - f_j) / (D_j - D_k)``. Where D changes sign several times, the change
    between the two adjacent runs of one sign with the largest min(sum |D| of the run before,
    sum |D| of the run after) is kept (noise in the tails makes small runs).

    Returns
    -------
    float, NaN when D never changes sign (or a value is NaN).
    """
    f = np.asarray(f, dtype=np.float64)
    d = np.asarray(second, dtype=np.float64) - np.asarray(first, dtype=np.float64)
    if d.shape != f.shape:
        raise ValueError("curve_crossing: f and the two curves must have one shape")
    if np.any(np.isnan(d)):
        return float("nan")
    nonzero = np.flatnonzero(d != 0)
    if nonzero.size < 2:
        return float("nan")
    sign = np.sign(d[nonzero])
    starts = np.flatnonzero(np.concatenate([[True], sign[1:] != sign[:-1]]))
    if starts.size < 2:
        return float("nan")
    ends = np.append(starts[1:], sign.size)
    weight = np.array([np.abs(d[nonzero[a:b]]).sum() for a, b in zip(starts, ends, strict=True)])
    best = int(np.argmax(np.minimum(weight[:-1], weight[1:])))
    j = nonzero[ends[best] - 1]
    k = nonzero[starts[best + 1]]
    return float(f[j] + d[j] * (f[k] - f[j]) / (d[j] - d[k]))


def wrapping_thresholds(f, wrapping) -> np.ndarray:
    """Per-seed wrapping thresholds from wrapping curves on a grid.

    Parameters
    ----------
    f : (n_f,) increasing grid
    wrapping : (n_seeds, n_f) per-seed curves in [0, 1], each 1 at f[0] and 0 at f[-1]
        (wrapping below the threshold, as the force networks) or each 0 at f[0] and 1 at f[-1]

    Returns
    -------
    float64 (n_seeds,): ``f_w = f[0] + ∫ R df`` (decreasing curves) or ``f[-1] - ∫ R df``
    (increasing ones), trapezoid rule; the threshold of a step curve within half a grid step.

    Raises
    ------
    ValueError when a curve does not go from one end value to the other on the grid (its
    threshold lies outside: extend the grid).
    """
    f = _check_grid(f)
    wrapping = np.asarray(wrapping, dtype=np.float64)
    if wrapping.ndim != 2 or wrapping.shape[1] != f.size:
        raise ValueError(f"wrapping must be (seeds, {f.size}), got shape {wrapping.shape}")
    if np.any(~np.isfinite(wrapping)) or np.any((wrapping < 0) | (wrapping > 1)):
        raise ValueError("wrapping curves must hold finite values in [0, 1]")
    area = np.sum(0.5 * (wrapping[:, 1:] + wrapping[:, :-1]) * np.diff(f), axis=1)
    if np.all(wrapping[:, 0] == 1) and np.all(wrapping[:, -1] == 0):
        return f[0] + area
    if np.all(wrapping[:, 0] == 0) and np.all(wrapping[:, -1] == 1):
        return f[-1] - area
    raise ValueError(
        "every wrapping curve must be 1 at the first grid point and 0 at the last (or 0 and 1): "
        f"some seed's transition lies outside f = [{f[0]}, {f[-1]}]; extend the grid"
    )


def _check_grid(f) -> np.ndarray:
    f = np.asarray(f, dtype=np.float64)
    if f.ndim != 1 or f.size < 2 or np.any(~np.isfinite(f)) or np.any(np.diff(f) <= 0):
        raise ValueError("the grid f must be a finite, strictly increasing 1-D array (>= 2)")
    return f


def _weighted_mean_curve(weights, curves):
    return weights @ curves / weights.sum()


def _weighted_std(weights, values):
    total = weights.sum()
    mean = weights @ values / total
    return float(np.sqrt(weights @ (values - mean) ** 2 / (total - 1.0)))


def _log_slope(sizes, values) -> float:
    keep = np.isfinite(values) & (values > 0)
    fit = fit_power_law(sizes[keep], values[keep], min_points=2)
    return fit.exponent


def _point(f, sizes, curves, thresholds, weights, evaluate_at) -> dict:
    """Every estimate for one set of seed weights (ones: the data; counts: a resample)."""
    n_sizes = sizes.size
    mean_wrapping = [
        _weighted_mean_curve(w, r) for w, (r, _, _) in zip(weights, curves, strict=True)
    ]
    crossing = np.array(
        [curve_crossing(f, mean_wrapping[i], mean_wrapping[i + 1]) for i in range(n_sizes - 1)]
    )
    pseudo = np.array([w @ t / w.sum() for w, t in zip(weights, thresholds, strict=True)])
    width = np.array([_weighted_std(w, t) for w, t in zip(weights, thresholds, strict=True)])
    inverse_nu = -_log_slope(sizes, width)
    if np.all(np.isfinite(width)) and np.ptp(width) > 0:
        critical_width = float(np.polyfit(width, pseudo, 1)[1])
    else:
        critical_width = float("nan")
    critical = float(crossing[-1])
    if evaluate_at == "pseudo":
        at = pseudo
    elif evaluate_at == "crossing":
        at = np.full(n_sizes, critical)
    elif evaluate_at == "width":
        at = np.full(n_sizes, critical_width)
    else:
        at = np.full(n_sizes, float(evaluate_at))
    largest = np.full(n_sizes, np.nan)
    chi = np.full(n_sizes, np.nan)
    for i, (w, (_, p, c)) in enumerate(zip(weights, curves, strict=True)):
        if np.isfinite(at[i]) and f[0] <= at[i] <= f[-1]:
            # the mean of the interpolated curves is the interpolation of the mean curve:
            # only the two bracketing columns are needed
            j = int(np.clip(np.searchsorted(f, at[i]) - 1, 0, f.size - 2))
            t = (at[i] - f[j]) / (f[j + 1] - f[j])
            pair_p = w @ p[:, j : j + 2] / w.sum()
            pair_c = w @ c[:, j : j + 2] / w.sum()
            largest[i] = (1 - t) * pair_p[0] + t * pair_p[1]
            chi[i] = (1 - t) * pair_c[0] + t * pair_c[1]
    return {
        "crossing": crossing,
        "critical_threshold": critical,
        "critical_threshold_width": critical_width,
        "pseudo_critical": pseudo,
        "width": width,
        "inverse_nu": inverse_nu,
        "nu": 1.0 / inverse_nu if inverse_nu != 0 else float("nan"),
        "largest_fraction": largest,
        "susceptibility": chi,
        "beta_over_nu": -_log_slope(sizes, largest),
        "gamma_over_nu": _log_slope(sizes, chi),
    }


def finite_size_scaling(
    f,
    sizes: ArrayLike,
    wrapping: Sequence[np.ndarray],
    largest_fraction: Sequence[np.ndarray],
    susceptibility: Sequence[np.ndarray],
    evaluate_at: str | float = "pseudo",
    n_boot: int = 1000,
    seed: int = 0,
    confidence: float = 0.95,
) -> ScalingEstimate:
    """f_c, 1/ν, β/ν and γ/ν of a percolation transition from per-seed curves of several sizes.

    Parameters
    ----------
    f : (n_f,) increasing threshold grid shared by every curve; it must hold every seed's
        wrapping transition, with a spacing well below the widths Δ_L
    sizes : the sizes L (e.g. sqrt(N)), >= 2 of them, distinct and positive (sorted here)
    wrapping, largest_fraction, susceptibility : one (n_seeds, n_f) array per size, >= 2 seeds
        (a size may have its own number of seeds): the wrapping indicator R in [0, 1], the
        largest-cluster fraction P and chi = sum' s^2 / N (module docstring)
    evaluate_at : where P and chi are read: "pseudo" (each size's f_L, default), "crossing"
        (f_c^×), "width" (f_c^Δ) or a number (a known f_c)
    n_boot : bootstrap resamples (>= 1); seed : seed of their random stream
    confidence : level of the percentile intervals, in (0, 1)

    Returns
    -------
    :class:`ScalingEstimate`; the estimators and their formulas are those of the module
    docstring. Undefined values (no crossing, a non-positive value in a log fit) are NaN, and
    the intervals use the resamples where the quantity is defined.

    Raises
    ------
    ValueError for mismatched shapes, fewer than two sizes or seeds, values out of range, a
    wrapping curve whose transition lies outside the grid, or an unknown ``evaluate_at``.
    """
    f = _check_grid(f)
    sizes = np.asarray(sizes, dtype=np.float64)
    n_sizes = sizes.size
    if sizes.ndim != 1 or n_sizes < 2:
        raise ValueError("finite_size_scaling needs at least two sizes L")
    if not (len(wrapping) == len(largest_fraction) == len(susceptibility) == n_sizes):
        raise ValueError("one wrapping, largest_fraction and susceptibility array per size")
    if np.any(~np.isfinite(sizes)) or np.any(sizes <= 0) or np.unique(sizes).size != n_sizes:
        raise ValueError("the sizes L must be finite, positive and distinct")
    if isinstance(evaluate_at, str):
        if evaluate_at not in EVALUATE_AT:
            raise ValueError(
                f"unknown evaluate_at {evaluate_at!r} (known: {', '.join(EVALUATE_AT)}, "
                "or a number)"
            )
    elif not np.isfinite(float(evaluate_at)):
        raise ValueError(f"evaluate_at must be finite, got {evaluate_at!r}")
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    if not 0 < confidence < 1:
        raise ValueError(f"confidence must be in (0, 1), got {confidence}")
    order = np.argsort(sizes)
    sizes = sizes[order]
    curves = []
    for i, size in zip(order, sizes, strict=True):
        arrays = [
            np.asarray(a[i], dtype=np.float64) for a in (wrapping, largest_fraction, susceptibility)
        ]
        shape = arrays[0].shape
        label = f"size L = {size:g}"
        if len(shape) != 2 or shape[1] != f.size or shape[0] < 2:
            raise ValueError(f"{label}: curves must be (seeds >= 2, {f.size}), got {shape}")
        for name, array in zip(("largest_fraction", "susceptibility"), arrays[1:], strict=True):
            if array.shape != shape:
                raise ValueError(f"{label}: {name} has shape {array.shape}, wrapping {shape}")
            if np.any(~np.isfinite(array)) or np.any(array < 0):
                raise ValueError(f"{label}: {name} must be finite and >= 0")
        curves.append(tuple(arrays))
    thresholds = []
    for (r, _, _), L in zip(curves, sizes, strict=True):
        try:
            thresholds.append(wrapping_thresholds(f, r))
        except ValueError as error:
            raise ValueError(f"size L = {L:g}: {error}") from None
    n_seeds = np.array([t.size for t in thresholds], dtype=np.int64)

    point = _point(f, sizes, curves, thresholds, [np.ones(n) for n in n_seeds], evaluate_at)
    rng = np.random.default_rng(seed)
    samples: dict[str, list] = {name: [] for name in point}
    for _ in range(n_boot):
        weights = [np.bincount(rng.integers(0, n, n), minlength=n).astype(float) for n in n_seeds]
        for name, value in _point(f, sizes, curves, thresholds, weights, evaluate_at).items():
            samples[name].append(value)
    tail = 100.0 * (1.0 - confidence) / 2.0

    def estimate(name: str) -> Estimate:
        values = np.asarray(samples[name], dtype=np.float64)
        low = np.full(values.shape[1:], np.nan)
        high = np.full(values.shape[1:], np.nan)
        flat_values = values.reshape(n_boot, -1)
        flat_low, flat_high = low.reshape(-1), high.reshape(-1)
        for k in range(flat_values.shape[1]):
            column = flat_values[:, k]
            column = column[np.isfinite(column)]
            if column.size:
                flat_low[k], flat_high[k] = np.percentile(column, [tail, 100.0 - tail])
        if values.ndim == 1:
            return Estimate(float(point[name]), float(flat_low[0]), float(flat_high[0]))
        return Estimate(np.asarray(point[name]), low, high)

    return ScalingEstimate(
        sizes=sizes,
        n_seeds=n_seeds,
        evaluate_at=evaluate_at,
        **{name: estimate(name) for name in point},
        n_boot=int(n_boot),
        confidence=float(confidence),
    )


@dataclass(frozen=True)
class FisherExponent:
    """τ of n(s) ∝ s^-τ: pooled MLE, its bootstrap interval, analytic standard error, s_min
    (Kolmogorov–Smirnov rule), clusters in the tail s >= s_min and the number of seeds."""

    tau: Estimate
    stderr: float
    s_min: int
    n_tail: int
    n_seeds: int


def fisher_exponent(
    finite_sizes_per_seed: Sequence[np.ndarray],
    min_tail: int = DEFAULT_MIN_TAIL,
    n_boot: int = DEFAULT_N_BOOT,
    seed: int = 0,
) -> FisherExponent:
    """Fisher exponent τ from the finite clusters of each seed at f_c.

    Parameters
    ----------
    finite_sizes_per_seed : one integer array per seed: the sizes of its clusters but the
        largest (e.g. ``connected_components(network).finite_sizes``), at the critical threshold
    min_tail, n_boot, seed : as in :func:`granet.network.powerlaw.pooled_power_law`

    Returns
    -------
    :class:`FisherExponent`: the discrete power-law MLE ``p(s) = s^-τ / ζ(τ, s_min)`` of the
    pooled clusters (Clauset, Shalizi & Newman, SIAM Rev. 51, 661 (2009)), s_min by the KS rule,
    the 95% interval by resampling seeds (s_min fixed); NaN without enough clusters. At f_c of a
    finite system n(s) is cut off at s ~ L^(D_f), so s_min and the tail are those of a power law
    up to that cut-off: read τ with the KS distance and s_min.
    """
    if len(finite_sizes_per_seed) == 0:
        raise ValueError("fisher_exponent needs the clusters of at least one seed")
    arrays = [np.asarray(s) for s in finite_sizes_per_seed]
    for array in arrays:
        if array.ndim != 1 or (array.size and (array.min() < 1 or np.any(array % 1 != 0))):
            raise ValueError("cluster sizes must be one-dimensional arrays of integers >= 1")
    largest = max((int(a.max()) for a in arrays if a.size), default=1)
    counts = np.stack([np.bincount(a.astype(np.int64), minlength=largest + 1)[1:] for a in arrays])
    pooled = pooled_power_law(counts, None, min_tail, n_boot, seed)
    return FisherExponent(
        tau=Estimate(pooled.fit.exponent, pooled.low, pooled.high),
        stderr=pooled.fit.stderr,
        s_min=pooled.fit.s_min,
        n_tail=pooled.fit.n_tail,
        n_seeds=pooled.n_seeds,
    )


def curves_from_sweeps(sweeps, f, kind: str = "either") -> tuple[np.ndarray, ...]:
    """The per-seed input of :func:`finite_size_scaling` for one size, from exact sweeps.

    Parameters
    ----------
    sweeps : the :class:`granet.network.percolation.PercolationSweep` of each seed (one size,
        periodic boxes)
    f : the threshold grid f/<F>
    kind : the wrapping event (:meth:`PercolationSweep.wrapping`: "x", "y", "either", "both",
        "cross"), or "mean" for (R_x + R_y) / 2, the average of two equivalent axes (a square
        box), which halves part of the noise of R

    Returns
    -------
    (wrapping, largest_fraction, susceptibility), each float64 (n_seeds, n_f).
    """
    f = _check_grid(f)
    if kind != "mean" and kind not in WRAP_KINDS:
        raise ValueError(f"unknown wrapping kind {kind!r} (known: {', '.join(WRAP_KINDS)}, mean)")
    rows = []
    for sweep in sweeps:
        if not sweep.periodic:
            raise ValueError("wrapping needs periodic boxes; a sweep has none")
        at = sweep.at(f)
        if kind == "mean":
            wrap = 0.5 * (at["wraps_x"].values.astype(float) + at["wraps_y"].values)
        else:
            wrap = at[f"wraps_{kind}"].values.astype(float)
        rows.append((wrap, at["largest_cluster_fraction"].values, at["susceptibility"].values))
    if not rows:
        raise ValueError("curves_from_sweeps needs at least one sweep")
    return tuple(np.stack([row[k] for row in rows]).astype(np.float64) for k in range(3))
