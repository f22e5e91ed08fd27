"""Discrete power-law maximum-likelihood estimate of the cluster-size exponent.

For integer sizes s >= s_min with counts c_s the model is the discrete power law

    p(s) = s^-alpha / zeta(alpha, s_min),    zeta(alpha, q) = sum_{k>=0} (q + k)^-alpha

(Hurwitz zeta). The log-likelihood of n = sum c_s clusters is

    ln L(alpha) = -alpha T - n ln zeta(alpha, s_min),    T = sum_s c_s ln s,

concave in alpha (ln zeta is a log-partition function, convex in alpha), so its maximum on a
bracket is found by golden-section search. The standard error is the inverse square root of the
observed information -d^2 ln L / d alpha^2 = n Var_alpha(ln s).

**Sign.** Every function here returns the *positive* exponent alpha of ``n(s) ∝ s^-alpha`` (the
usual statistical convention, alpha > 1). The dataset and the paper (Arévalo, Zuriguel & Maza
2007, Fig. 7: "slope around 1.9") write ``n(s) ∝ s^alpha`` with alpha < 0;
:func:`cluster_exponent_mle` converts to that sign for the dataset variable.

**Choice of s_min** (A. Clauset, C. R. Shalizi & M. E. J. Newman, SIAM Rev. 51, 661 (2009),
section 3.3): every observed size with at least ``min_tail`` clusters at s >= s_min is a
candidate; for each, alpha is fitted to the tail and the Kolmogorov–Smirnov distance
``D = max_s |S(s) - P(s)|`` between the empirical and fitted cumulative distributions of the tail
is computed; the candidate with the smallest D is chosen (the smallest s_min on ties).

**Pooling over seeds.** The clusters of all seeds are pooled (counts summed), s_min chosen and
alpha fitted on the pool; the 95% interval is the percentile bootstrap over seeds: seeds are
drawn with replacement (as many as there are, n), their counts summed and alpha refitted with the
pooled s_min (the interval is conditional on s_min), ``n_boot`` times from a
``numpy.random.default_rng(seed)`` stream (deterministic). The distances of the 2.5% and 97.5%
percentiles from the pooled estimate are scaled by sqrt(n / (n - 1)): resampling n seeds
underestimates the variance of a sum over seeds by the factor (n - 1) / n (B. Efron &
R. J. Tibshirani, *An Introduction to the Bootstrap*, 1993). Even so a percentile
interval over 20 seeds covers a little less than 95% (about 93% in the tests).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

#: bracket of the exponent searched by the maximisation
ALPHA_BRACKET = (1.0001, 8.0)
#: fewest clusters in the tail s >= s_min for s_min to be a candidate (CSN 2009 use ~50-100)
DEFAULT_MIN_TAIL = 50
#: bootstrap resamples of the seeds
DEFAULT_N_BOOT = 1000

# Bernoulli numbers B_2, B_4, ..., B_12 for the Euler–Maclaurin tail of the Hurwitz zeta
_BERNOULLI = np.array(
    [1.0 / 6.0, -1.0 / 30.0, 1.0 / 42.0, -1.0 / 30.0, 5.0 / 66.0, -691.0 / 2730.0]
)
_DIRECT_TERMS = 16


@njit(cache=True, nogil=True)
def _hurwitz_zeta(alpha, q):
    # direct sum of the first terms, then Euler–Maclaurin from x = q + _DIRECT_TERMS:
    # sum_{k>=0} f(x + k) = int_x^inf f + f(x)/2 - sum_j B_2j/(2j)! f^(2j-1)(x)
    total = 0.0
    for k in range(_DIRECT_TERMS):
        total += (q + k) ** -alpha
    x = q + _DIRECT_TERMS
    total += x ** (1.0 - alpha) / (alpha - 1.0) + 0.5 * x**-alpha
    # f^(2j-1)(x) = -(alpha)(alpha+1)...(alpha+2j-2) x^-(alpha+2j-1)
    rising = alpha  # (alpha)_{2j-1}
    factorial = 2.0  # (2j)!
    power = x ** -(alpha + 1.0)
    for j in range(1, _BERNOULLI.size + 1):
        total += _BERNOULLI[j - 1] / factorial * rising * power
        rising *= (alpha + 2 * j - 1) * (alpha + 2 * j)
        factorial *= (2 * j + 1) * (2 * j + 2)
        power /= x * x
    return total


def hurwitz_zeta(alpha: float, q: float) -> float:
    """Hurwitz zeta ``zeta(alpha, q) = sum_{k>=0} (q + k)^-alpha`` for alpha > 1, q >= 1.

    Sixteen direct terms, then the Euler–Maclaurin formula with six Bernoulli terms (relative
    error below 1e-14 for 1 < alpha <= 10, q >= 1).
    """
    if not alpha > 1.0:
        raise ValueError(f"the Hurwitz zeta diverges for alpha <= 1, got {alpha}")
    if not q >= 1.0:
        raise ValueError(f"q must be >= 1, got {q}")
    return float(_hurwitz_zeta(float(alpha), float(q)))


@njit(cache=True, nogil=True)
def _log_likelihood(alpha, total_log, n, s_min):
    return -alpha * total_log - n * np.log(_hurwitz_zeta(alpha, s_min))


@njit(cache=True, nogil=True)
def _maximise(total_log, n, s_min, low, high):
    """Golden-section maximisation of the (concave) log-likelihood on [low, high]."""
    ratio = 0.6180339887498949
    a = low
    b = high
    c = b - ratio * (b - a)
    d = a + ratio * (b - a)
    fc = _log_likelihood(c, total_log, n, s_min)
    fd = _log_likelihood(d, total_log, n, s_min)
    while b - a > 1e-10:
        if fc > fd:
            b = d
            d = c
            fd = fc
            c = b - ratio * (b - a)
            fc = _log_likelihood(c, total_log, n, s_min)
        else:
            a = c
            c = d
            fc = fd
            d = a + ratio * (b - a)
            fd = _log_likelihood(d, total_log, n, s_min)
    return 0.5 * (a + b)


@njit(cache=True, nogil=True)
def _stderr(alpha, n, s_min):
    # observed information n d^2 ln zeta / d alpha^2, by central differences of ln zeta
    h = 1e-4
    second = (
        np.log(_hurwitz_zeta(alpha + h, s_min))
        - 2.0 * np.log(_hurwitz_zeta(alpha, s_min))
        + np.log(_hurwitz_zeta(alpha - h, s_min))
    ) / (h * h)
    if second <= 0.0:
        return np.nan
    return 1.0 / np.sqrt(n * second)


@njit(cache=True, nogil=True)
def _ks_distance(sizes, counts, start, alpha, s_min):
    """KS distance of the tail sizes[start:] (increasing, counts > 0) from the fitted law."""
    n = 0.0
    for a in range(start, sizes.size):
        n += counts[a]
    norm = _hurwitz_zeta(alpha, s_min)
    s_max = sizes[sizes.size - 1]
    model = 0.0  # P(S <= s) of the fitted law
    empirical = 0.0
    a = start
    worst = 0.0
    for s in range(int(s_min), int(s_max) + 1):
        model += s**-alpha / norm
        if a < sizes.size and sizes[a] == s:
            empirical += counts[a] / n
            a += 1
        gap = abs(empirical - model)
        if gap > worst:
            worst = gap
    return worst


@dataclass(frozen=True)
class PowerLawMLE:
    """Discrete power-law fit: exponent alpha > 0 of ``n(s) ∝ s^-alpha``, its standard error,
    s_min, the number of clusters in the tail and the KS distance of the fit (NaN/0 if none)."""

    exponent: float
    stderr: float
    s_min: int
    n_tail: int
    ks_distance: float


NO_MLE = PowerLawMLE(float("nan"), float("nan"), 0, 0, float("nan"))


def _check_counts(sizes, counts) -> tuple[np.ndarray, np.ndarray]:
    sizes = np.asarray(sizes, dtype=np.float64)
    counts = np.asarray(counts, dtype=np.float64)
    if sizes.ndim != 1 or sizes.shape != counts.shape:
        raise ValueError("sizes and counts must be one-dimensional arrays of the same length")
    if np.any(sizes < 1) or np.any(sizes != np.round(sizes)):
        raise ValueError("cluster sizes must be integers >= 1")
    if np.any(counts < 0) or not np.all(np.isfinite(counts)):
        raise ValueError("cluster counts must be finite and >= 0")
    if np.any(np.diff(sizes) <= 0):
        raise ValueError("cluster sizes must be increasing")
    keep = counts > 0
    return sizes[keep], counts[keep]


def fit_discrete_power_law(sizes, counts, s_min: int) -> PowerLawMLE:
    """Discrete MLE of alpha in ``p(s) = s^-alpha / zeta(alpha, s_min)`` for the sizes >= s_min.

    Parameters
    ----------
    sizes : increasing integer sizes s >= 1; counts : number of clusters of each size (>= 0)
    s_min : smallest size of the tail

    Returns
    -------
    :class:`PowerLawMLE` (positive exponent); NaN when the tail holds fewer than 2 clusters or
    fewer than 2 distinct sizes (no finite maximum).

    Reference: Clauset, Shalizi & Newman, SIAM Rev. 51, 661 (2009), eq. (3.5) and appendix B.
    """
    sizes, counts = _check_counts(sizes, counts)
    if s_min < 1:
        raise ValueError(f"s_min must be >= 1, got {s_min}")
    tail = sizes >= s_min
    n = float(counts[tail].sum())
    if n < 2 or np.count_nonzero(tail) < 2:
        return NO_MLE
    total_log = float(np.sum(counts[tail] * np.log(sizes[tail])))
    alpha = _maximise(total_log, n, float(s_min), *ALPHA_BRACKET)
    start = int(np.flatnonzero(tail)[0])
    ks = _ks_distance(sizes, counts, start, alpha, float(s_min))
    return PowerLawMLE(float(alpha), float(_stderr(alpha, n, float(s_min))), int(s_min), int(n), ks)


def choose_s_min(sizes, counts, min_tail: int = DEFAULT_MIN_TAIL) -> PowerLawMLE:
    """The fit of the tail whose s_min minimises the KS distance (Clauset et al. 2009, 3.3).

    Candidates: every observed size s with at least ``min_tail`` clusters of size >= s and at
    least two distinct sizes above it. Returns :data:`NO_MLE` when there is no candidate.
    """
    sizes, counts = _check_counts(sizes, counts)
    if min_tail < 2:
        raise ValueError(f"min_tail must be >= 2, got {min_tail}")
    tail_counts = np.cumsum(counts[::-1])[::-1]
    best = NO_MLE
    for index, s_min in enumerate(sizes):
        if tail_counts[index] < min_tail or index > sizes.size - 2:
            break
        fit = fit_discrete_power_law(sizes, counts, int(s_min))
        if np.isfinite(fit.ks_distance) and not fit.ks_distance >= best.ks_distance:
            best = fit
    return best


@dataclass(frozen=True)
class PooledPowerLaw:
    """Pooled fit over seeds with its 95% percentile-bootstrap interval (positive exponent)."""

    fit: PowerLawMLE
    low: float
    high: float
    n_seeds: int


def pooled_power_law(
    counts_per_seed,
    sizes=None,
    min_tail: int = DEFAULT_MIN_TAIL,
    n_boot: int = DEFAULT_N_BOOT,
    seed: int = 0,
) -> PooledPowerLaw:
    """Discrete MLE on the clusters of all seeds pooled, with a bootstrap interval over seeds.

    Parameters
    ----------
    counts_per_seed : (n_seeds, n_sizes) integer cluster counts, one row per seed
    sizes : the sizes of the columns (default 1, 2, ..., n_sizes)
    min_tail : fewest pooled clusters at s >= s_min (see :func:`choose_s_min`)
    n_boot : bootstrap resamples; seed : seed of their random stream

    Returns
    -------
    :class:`PooledPowerLaw`: the pooled fit (s_min by the KS rule) and the 2.5% and 97.5%
    percentiles of alpha refitted on ``n_boot`` resamples of the seeds (with replacement, s_min
    fixed at the pooled value), their distances from the pooled estimate scaled by
    sqrt(n_seeds / (n_seeds - 1)); NaN where no fit exists or with a single seed.
    """
    counts = np.asarray(counts_per_seed, dtype=np.float64)
    if counts.ndim != 2 or counts.shape[0] == 0:
        raise ValueError("counts_per_seed must be a (seeds, sizes) array with at least one seed")
    if np.any(counts != np.round(counts)):
        raise ValueError("cluster counts must be integers")
    sizes = np.arange(1, counts.shape[1] + 1) if sizes is None else np.asarray(sizes)
    if sizes.shape != (counts.shape[1],):
        raise ValueError("sizes must have one entry per column of counts_per_seed")
    if n_boot < 1:
        raise ValueError(f"n_boot must be >= 1, got {n_boot}")
    fit = choose_s_min(sizes, counts.sum(axis=0), min_tail)
    n_seeds = counts.shape[0]
    if not np.isfinite(fit.exponent) or n_seeds < 2:
        return PooledPowerLaw(fit, float("nan"), float("nan"), n_seeds)
    tail = np.asarray(sizes) >= fit.s_min
    # per-seed sufficient statistics of the tail: number of clusters and sum of ln s
    seed_n = counts[:, tail].sum(axis=1)
    seed_log = counts[:, tail] @ np.log(np.asarray(sizes, dtype=np.float64)[tail])
    seed_distinct = counts[:, tail] > 0
    rng = np.random.default_rng(seed)
    draws = rng.integers(0, n_seeds, size=(n_boot, n_seeds))
    alphas = np.full(n_boot, np.nan)
    for b, chosen in enumerate(draws):
        n = float(seed_n[chosen].sum())
        if n < 2 or np.count_nonzero(seed_distinct[chosen].any(axis=0)) < 2:
            continue
        alphas[b] = _maximise(float(seed_log[chosen].sum()), n, float(fit.s_min), *ALPHA_BRACKET)
    alphas = alphas[np.isfinite(alphas)]
    if alphas.size == 0:
        return PooledPowerLaw(fit, float("nan"), float("nan"), n_seeds)
    low, high = np.percentile(alphas, [2.5, 97.5])
    widen = np.sqrt(n_seeds / (n_seeds - 1))
    low = fit.exponent - widen * (fit.exponent - low)
    high = fit.exponent + widen * (high - fit.exponent)
    return PooledPowerLaw(fit, float(low), float(high), n_seeds)


def cluster_counts_per_seed(cluster_size_distribution, n_bulk) -> np.ndarray:
    """Integer cluster counts from the dataset's ``cluster_size_distribution`` (per bulk grain).

    ``cluster_size_distribution[..., s]`` is n(s) = (clusters of size s) / N, so the counts are
    ``rint(n(s) * N)``; NaN entries (sizes beyond a seed's N) count 0. ``n_bulk`` is N, one value
    or one per seed (broadcast against the leading axes). Raises ValueError if a product is not
    within 1e-6 of an integer (not a per-grain distribution of integer counts).
    """
    distribution = np.asarray(cluster_size_distribution, dtype=np.float64)
    n_bulk = np.asarray(n_bulk, dtype=np.float64)
    n_bulk = n_bulk.reshape(n_bulk.shape + (1,) * (distribution.ndim - n_bulk.ndim))
    products = np.nan_to_num(distribution, nan=0.0) * n_bulk
    counts = np.rint(products)
    if np.any(np.abs(products - counts) > 1e-6) or np.any(counts < 0):
        raise ValueError("cluster_size_distribution * n_bulk is not a non-negative integer count")
    return counts.astype(np.int64)


def cluster_exponent_mle(
    cluster_size_distribution,
    n_bulk,
    min_tail: int = DEFAULT_MIN_TAIL,
    n_boot: int = DEFAULT_N_BOOT,
    seed: int = 0,
) -> dict:
    """The dataset's ``cluster_exponent_mle`` (sign of the paper: n(s) ∝ s^alpha, alpha < 0).

    Parameters
    ----------
    cluster_size_distribution : (n_seeds, n_sizes) n(s) per bulk grain of each seed at one
        threshold (column j is s = j + 1), as stored by :func:`granet.network.analyze_packing`
    n_bulk : N of each seed (scalar or (n_seeds,))
    min_tail, n_boot, seed : as in :func:`pooled_power_law`

    Returns
    -------
    dict with ``cluster_exponent_mle`` (= -alpha of :func:`pooled_power_law`),
    ``cluster_exponent_mle_low`` <= ``cluster_exponent_mle_high`` (the 95% interval in the same
    sign), ``cluster_exponent_mle_err`` (analytic standard error), ``cluster_exponent_mle_smin``
    and ``cluster_exponent_mle_ntail`` (pooled clusters in the tail).
    """
    counts = cluster_counts_per_seed(cluster_size_distribution, n_bulk)
    pooled = pooled_power_law(counts, None, min_tail, n_boot, seed)
    return {
        "cluster_exponent_mle": -pooled.fit.exponent,
        "cluster_exponent_mle_low": -pooled.high,
        "cluster_exponent_mle_high": -pooled.low,
        "cluster_exponent_mle_err": pooled.fit.stderr,
        "cluster_exponent_mle_smin": pooled.fit.s_min,
        "cluster_exponent_mle_ntail": pooled.fit.n_tail,
    }
