"""Statistics over seeds: the seed mean, its standard error, and deviations from a reference.

Every study averages over independent seeds (Arévalo, Zuriguel & Maza 2007 average their
quantities over realisations); a sweep compares each setting with a reference setting by the
difference of seed means and the combined standard error.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from collections.abc import Sequence

import numpy as np
import xarray as xr
from numpy.typing import ArrayLike
from scipy import special, stats

from granet.network.powerlaw import cluster_exponent_mle

__all__ = [
    "POOLED_EXPONENT_VARIABLES",
    "ReferenceComparison",
    "compare_with_reference",
    "CLUSTER_LEVEL",
    "crossing_threshold",
    "pooled_cluster_exponent",
    "regularized_incomplete_beta",
    "seed_mean_sem",
    "student_t_cdf",
    "student_t_quantile",
    "welch_dof",
]


def seed_mean_sem(values: xr.DataArray) -> tuple[xr.DataArray, xr.DataArray]:
    """Mean over ``seed`` and its standard error, ignoring NaN seeds.

    mean = (1/n) Σ x_i ; sem = sqrt(Σ (x_i - mean)² / (n - 1)) / sqrt(n), with n the number of
    finite seeds (sem is NaN where n < 2, mean is NaN where n = 0).
    """
    count = values.notnull().sum("seed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = values.mean("seed", skipna=True)
        std = values.std("seed", ddof=1, skipna=True)
    sem = (std / np.sqrt(count)).where(count >= 2)
    return mean.where(count >= 1), sem


@dataclasses.dataclass(frozen=True)
class ReferenceComparison:
    """Each setting's seed statistics against those of its reference (arrays over setting, ...).

    Attributes
    ----------
    mean, sem : seed mean and its standard error (:func:`seed_mean_sem`)
    sd : seed-to-seed standard deviation (ddof = 1; NaN with fewer than two seeds)
    count : number of seeds with a finite value
    deviation : the bias Δ = mean − mean[reference], set to 0 where ``exact``
    sigma : σ_Δ = √(sem² + sem[reference]²), the standard error of Δ for independent seeds
    dof : Welch–Satterthwaite degrees of freedom of σ_Δ (:func:`welch_dof`)
    exact : True where every seed reproduces its reference's value (NaN equal to NaN)
    paired_max : max over seeds of |x − x[reference]| at the same seed (0 where ``exact``, NaN
        where no seed has both values finite)
    """

    mean: np.ndarray
    sem: np.ndarray
    sd: np.ndarray
    count: np.ndarray
    deviation: np.ndarray
    sigma: np.ndarray
    dof: np.ndarray
    exact: np.ndarray
    paired_max: np.ndarray

    def significant(self, factor: float) -> np.ndarray:
        """True where |Δ| > factor σ_Δ and the setting does not reproduce its reference."""
        with np.errstate(invalid="ignore"):
            return (np.abs(self.deviation) > factor * self.sigma) & ~self.exact

    def half_width(self, confidence: float) -> np.ndarray:
        """Half-width h of the two-sided ``confidence`` interval Δ ± h of the bias (Welch):
        h = t_{(1 + confidence)/2, ν} σ_Δ with ν = :attr:`dof`; 0 where ``exact`` (the setting
        reproduces its reference seed by seed), NaN where σ_Δ or ν is undefined."""
        if not 0.0 < confidence < 1.0:
            raise ValueError(f"confidence must lie in (0, 1), got {confidence!r}")
        probability = 0.5 * (1.0 + confidence)
        width = np.full(np.shape(self.sigma), np.nan)
        quantiles: dict[float, float] = {}
        for index in np.ndindex(width.shape):
            sigma, dof = float(self.sigma[index]), float(self.dof[index])
            if self.exact[index]:
                width[index] = 0.0
            elif math.isfinite(sigma) and math.isfinite(dof) and dof > 0:
                if dof not in quantiles:
                    quantiles[dof] = student_t_quantile(probability, dof)
                width[index] = quantiles[dof] * sigma
        return width


def compare_with_reference(values: xr.DataArray, reference: Sequence[int]) -> ReferenceComparison:
    """Compare every setting with its reference setting, seed by seed and in the seed mean.

    Parameters
    ----------
    values : per-seed values with the setting axis first and ``seed`` last, e.g. (setting, N,
        seed); NaN where a seed gave no value
    reference : for each setting (index along the first axis), the index of its reference

    Returns
    -------
    ReferenceComparison with arrays of shape ``values.shape[:-1]``: the bias Δ of the seed mean,
    its combined standard error σ_Δ = √(SEM² + SEM_ref²) and the Welch degrees of freedom.
    """
    if values.dims[-1] != "seed":
        raise ValueError(f"compare_with_reference: the last dim must be seed, got {values.dims}")
    reference = list(reference)
    per_seed = values.values
    mean, sem = (v.values for v in seed_mean_sem(values))
    count = np.isfinite(per_seed).sum(axis=-1)
    sd = sem * np.sqrt(count)
    deviation = mean - mean[reference]
    sigma = np.sqrt(sem**2 + sem[reference] ** 2)
    dof = welch_dof(sem, count, sem[reference], count[reference])
    # same seed, same value (NaN == NaN counts as equal: both undefined the same way)
    same = (per_seed == per_seed[reference]) | (np.isnan(per_seed) & np.isnan(per_seed[reference]))
    exact = np.all(same, axis=-1)
    with np.errstate(invalid="ignore"):
        difference = np.abs(per_seed - per_seed[reference])
    finite = np.isfinite(difference)
    paired = np.where(
        finite.any(axis=-1), np.max(np.where(finite, difference, -np.inf), axis=-1), np.nan
    )
    return ReferenceComparison(
        mean=mean,
        sem=sem,
        sd=sd,
        count=count,
        deviation=np.where(exact, 0.0, deviation),
        sigma=sigma,
        dof=dof,
        exact=exact,
        paired_max=np.where(exact, 0.0, paired),
    )


def welch_dof(sem_a, count_a, sem_b, count_b) -> np.ndarray:
    """Welch–Satterthwaite degrees of freedom of the difference of two independent means.

    ν = (s_a² + s_b²)² / (s_a⁴ / (n_a − 1) + s_b⁴ / (n_b − 1)), s the standard errors of the
    means and n the sample sizes (Welch, Biometrika 34, 28, 1947). NaN where a sample has fewer
    than two values or both standard errors are 0 (the difference has no spread to estimate).
    """
    sem_a, sem_b = np.asarray(sem_a, dtype=float), np.asarray(sem_b, dtype=float)
    count_a, count_b = np.asarray(count_a, dtype=float), np.asarray(count_b, dtype=float)
    with np.errstate(invalid="ignore", divide="ignore"):
        a, b = sem_a**2, sem_b**2
        dof = (a + b) ** 2 / (a**2 / (count_a - 1.0) + b**2 / (count_b - 1.0))
    valid = (count_a >= 2) & (count_b >= 2) & np.isfinite(dof) & (a + b > 0)
    return np.where(valid, dof, np.nan)


def regularized_incomplete_beta(x: float, a: float, b: float) -> float:
    """I_x(a, b) = B(x; a, b) / B(a, b), the regularized incomplete beta function.

    Calls :func:`scipy.special.betainc` (Boost's ``ibeta``), more accurate than the continued
    fraction it replaced: against a 40-digit mpmath reference it is within 3e-14 relative on
    the grid of tests/study/test_statistics.py (x in [1e-6, 1 − 1e-6], a, b in 0.5..40).

    Parameters
    ----------
    x : in [0, 1]
    a, b : > 0
    """
    if not 0.0 <= x <= 1.0 or not (a > 0 and b > 0):
        raise ValueError(f"regularized_incomplete_beta: need 0 <= x <= 1, a, b > 0: {x, a, b}")
    return float(special.betainc(a, b, x))


def student_t_cdf(t: float, dof: float) -> float:
    """P(T <= t) for Student's t distribution with ``dof`` = ν > 0 degrees of freedom.

    F(t) = 1 − ½ I_{ν/(ν + t²)}(ν/2, ½) for t >= 0 and F(−t) = 1 − F(t) (Abramowitz & Stegun
    26.7.1), evaluated by :func:`scipy.stats.t.cdf` (Boost's, scipy >= 1.17), which keeps the
    lower tail accurate (no 1 − F cancellation): within 5e-15 relative of a 40-digit mpmath
    reference for 0.3 <= |t| <= 40, ν in 1..60. Near t = 0 at ν = 1 scipy 1.17 is off by up to
    1.6e-9 (absolute, |t| < 1e-8; scipy issue 25667); nothing here evaluates it there.
    """
    if not dof > 0:
        raise ValueError(f"student_t_cdf: dof must be > 0, got {dof!r}")
    return float(stats.t.cdf(t, dof))


def student_t_quantile(probability: float, dof: float) -> float:
    """The ``probability`` quantile t_p of Student's t distribution with ν = ``dof`` > 0.

    Evaluated by :func:`scipy.stats.t.ppf` (Boost's inverse since scipy 1.17, antisymmetric:
    t_{1−p} = −t_p). It replaced a bisection on our own CDF because it is more accurate: against
    a 40-digit mpmath reference, for p in [0.55, 0.9999] and ν in 1..60, scipy is within 2e-15
    relative and the bisection was off by up to 6e-13. Near the median (t → 0) both lose
    relative digits: at p = 0.5001 scipy is within 5e-13 (1.6e-9 at ν = 4), the bisection
    within 2e-10 to 6e-9. For ν = 1 it is tan(π (p − ½)) (Cauchy), and it tends to the
    normal quantile as ν → ∞.
    """
    if not 0.0 < probability < 1.0:
        raise ValueError(f"student_t_quantile: probability must lie in (0, 1), got {probability!r}")
    if not dof > 0:
        raise ValueError(f"student_t_quantile: dof must be > 0, got {dof!r}")
    return float(stats.t.ppf(probability, dof))


#: the pooled cluster-exponent variables of :func:`pooled_cluster_exponent`, with their meaning
POOLED_EXPONENT_VARIABLES = {
    "cluster_exponent_mle": (
        "exponent alpha of n(s) ~ s^alpha, discrete MLE on the clusters of all seeds pooled",
        "1",
    ),
    "cluster_exponent_mle_low": ("lower end of the 95 % bootstrap interval (over seeds)", "1"),
    "cluster_exponent_mle_high": ("upper end of the 95 % bootstrap interval (over seeds)", "1"),
    "cluster_exponent_mle_err": ("analytic standard error of the pooled MLE", "1"),
    "cluster_exponent_mle_smin": ("smallest cluster size of the MLE (KS rule)", "nodes"),
    "cluster_exponent_mle_ntail": ("pooled clusters of size >= s_min", "1"),
}


def pooled_cluster_exponent(ds: xr.Dataset, seed: int = 0) -> xr.Dataset:
    """The pooled discrete power-law MLE of n(s) at every (sample, N, f) of a study dataset.

    The clusters of all seeds (largest removed) are pooled and fitted by
    :func:`granet.network.powerlaw.cluster_exponent_mle` (Clauset, Shalizi & Newman, SIAM Rev.
    51, 661, 2009: s_min by the KS rule, the interval by resampling seeds). Combinations the
    study does not run, or with too few clusters for a fit, are NaN.

    Parameters
    ----------
    ds : dataset with ``cluster_size_distribution(sample, N, seed, f, s)`` and ``run(sample, N)``
    seed : seed of the bootstrap (fixed, so that the dataset is reproducible)

    Returns
    -------
    xr.Dataset of the variables of :data:`POOLED_EXPONENT_VARIABLES` over (sample, N, f).
    """
    distribution = ds["cluster_size_distribution"].transpose("sample", "N", "seed", "f", "s")
    shape = (ds.sizes["sample"], ds.sizes["N"], ds.sizes["f"])
    out = {name: np.full(shape, np.nan) for name in POOLED_EXPONENT_VARIABLES}
    for i, sample in enumerate(ds["sample"].values):
        for j, n in enumerate(ds["N"].values):
            if int(ds["run"].sel(sample=sample, N=n)) != 1:
                continue
            values = distribution.sel(sample=sample, N=n).values  # (seed, f, s)
            for k in range(shape[2]):
                counts = values[:, k, :]
                try:
                    fit = cluster_exponent_mle(counts, int(n), seed=seed)
                except ValueError:
                    continue  # too few clusters for a fit: NaN
                for name in POOLED_EXPONENT_VARIABLES:
                    out[name][i, j, k] = fit[name]
    dims = ("sample", "N", "f")
    return xr.Dataset(
        {
            name: (dims, out[name], {"long_name": long_name, "units": units, "allow_nan": 1})
            for name, (long_name, units) in POOLED_EXPONENT_VARIABLES.items()
        },
        coords={"sample": ds["sample"], "N": ds["N"], "f": ds["f"]},
    )


#: the level of the headline crossing: the largest cluster falls below half the grains
CLUSTER_LEVEL = 0.5


def crossing_threshold(f: ArrayLike, fraction: ArrayLike, level: float = CLUSTER_LEVEL) -> float:
    """The threshold at which ``fraction`` first falls below ``level``, interpolated linearly.

    With f sorted ascending and j the first index with fraction[j] < level (j ≥ 1):
    f* = f[j−1] + (fraction[j−1] − level) (f[j] − f[j−1]) / (fraction[j−1] − fraction[j]).

    Returns NaN when the fraction never falls below ``level`` on the grid, or is already below
    it at the first threshold (no bracket), or a bracketing value is NaN.
    """
    f = np.asarray(f, dtype=np.float64)
    fraction = np.asarray(fraction, dtype=np.float64)
    if f.shape != fraction.shape or f.ndim != 1:
        raise ValueError("crossing_threshold: f and fraction must be 1-D arrays of one length")
    if np.any(np.diff(f) <= 0):
        raise ValueError("crossing_threshold: f must be strictly increasing")
    below = np.flatnonzero(fraction < level)
    if below.size == 0 or below[0] == 0:
        return math.nan
    j = int(below[0])
    high, low = fraction[j - 1], fraction[j]
    if not (np.isfinite(high) and np.isfinite(low)):
        return math.nan
    return float(f[j - 1] + (high - level) * (f[j] - f[j - 1]) / (high - low))
