"""granet.study.statistics: seed mean and SEM, comparison with a reference setting."""

from __future__ import annotations

import math
from statistics import NormalDist

import numpy as np
import pytest
import xarray as xr

from granet.study.statistics import (
    compare_with_reference,
    pooled_cluster_exponent,
    regularized_incomplete_beta,
    seed_mean_sem,
    student_t_cdf,
    student_t_quantile,
    welch_dof,
)


def test_seed_mean_and_sem_skip_missing_seeds():
    values = xr.DataArray([[1.0, 2.0, 4.0], [5.0, np.nan, np.nan]], dims=("N", "seed"))
    mean, sem = seed_mean_sem(values)
    assert mean.values.tolist() == [7.0 / 3.0, 5.0]
    assert sem.values[0] == np.std([1.0, 2.0, 4.0], ddof=1) / math.sqrt(3)
    assert np.isnan(sem.values[1])  # one seed: no standard error


def test_comparison_with_the_reference_setting():
    # settings: 0 the reference, 1 a shifted copy, 2 an exact copy, 3 compared with setting 1
    reference = np.array([1.0, 2.0, 3.0, 6.0])
    per_seed = np.stack([reference, reference + 0.5, reference, reference * 2])
    values = xr.DataArray(per_seed, dims=("setting", "seed"))
    result = compare_with_reference(values, [0, 0, 0, 1])
    sem = np.std(per_seed, axis=1, ddof=1) / 2.0
    np.testing.assert_allclose(result.mean, per_seed.mean(axis=1))
    np.testing.assert_allclose(result.sem, sem)
    np.testing.assert_allclose(result.deviation[:3], [0.0, 0.5, 0.0])
    assert result.deviation[3] == per_seed[3].mean() - per_seed[1].mean()
    np.testing.assert_allclose(result.sigma, np.sqrt(sem**2 + sem[[0, 0, 0, 1]] ** 2))
    assert result.exact.tolist() == [True, False, True, False]
    np.testing.assert_allclose(result.paired_max, [0.0, 0.5, 0.0, 5.5])
    # Δ = 0.5 against σ_Δ = √2 SEM ≈ 1.6: not significant at 2 σ, significant at 0.2 σ
    assert result.significant(2.0).tolist() == [False, False, False, False]
    assert result.significant(0.2).tolist() == [False, True, False, True]


def test_nan_seeds_equal_in_both_count_as_reproduced():
    values = xr.DataArray([[1.0, np.nan], [1.0, np.nan]], dims=("setting", "seed"))
    result = compare_with_reference(values, [0, 0])
    assert result.exact.tolist() == [True, True]
    assert result.paired_max.tolist() == [0.0, 0.0]


def _power_law_dataset(alpha: float, n_bulk: int = 2048, seeds: int = 10) -> xr.Dataset:
    """n(s) per grain of ``seeds`` seeds, each 120 clusters drawn from p(s) ∝ s^-alpha, s >= 2,
    at two thresholds; sample B is not run (NaN)."""
    rng = np.random.default_rng(7)
    sizes = np.arange(1, 1001)
    weights = np.where(sizes >= 2, sizes.astype(float) ** -alpha, 0.0)
    distribution = np.full((2, 1, seeds, 2, sizes.size), np.nan)
    for seed in range(seeds):
        for k in range(2):
            drawn = rng.choice(sizes, size=120, p=weights / weights.sum())
            distribution[0, 0, seed, k] = np.bincount(drawn, minlength=1001)[1:] / n_bulk
    return xr.Dataset(
        {
            "cluster_size_distribution": (("sample", "N", "seed", "f", "s"), distribution),
            "run": (("sample", "N"), np.array([[1], [0]], dtype=np.int8)),
        },
        coords={
            "sample": ["A", "B"],
            "N": [n_bulk],
            "seed": np.arange(seeds),
            "f": [1.0, 1.2],
            "s": sizes,
        },  # fmt: skip
    )


def test_pooled_cluster_exponent_recovers_a_known_exponent():
    pooled = pooled_cluster_exponent(_power_law_dataset(2.5))
    alpha = pooled["cluster_exponent_mle"].sel(sample="A", N=2048).values
    err = pooled["cluster_exponent_mle_err"].sel(sample="A", N=2048).values
    # the dataset's sign: n(s) ∝ s^alpha with alpha < 0; 1200 pooled clusters
    assert np.all(np.abs(alpha + 2.5) < 3 * err)
    low = pooled["cluster_exponent_mle_low"].sel(sample="A", N=2048).values
    high = pooled["cluster_exponent_mle_high"].sel(sample="A", N=2048).values
    assert np.all(low < alpha) and np.all(alpha < high)
    # a combination that is not run has no estimate
    assert np.isnan(pooled["cluster_exponent_mle"].sel(sample="B")).all()
    # reproducible: the bootstrap seed is fixed
    again = pooled_cluster_exponent(_power_law_dataset(2.5))
    assert again.equals(pooled)


@pytest.mark.parametrize("p", [0.6, 0.9, 0.975, 0.99875])
def test_student_t_quantile_against_closed_forms(p):
    # nu = 1: Cauchy, tan(pi (p - 1/2)) = 1 / tan(pi (1 - p)) (1 - p is exact for p > 1/2, so
    # this form keeps its digits as p -> 1); nu = 2: (2p - 1) / sqrt(2 p (1 - p)); nu = 4
    # (Abramowitz & Stegun): with a = 4 p (1 - p) and q = cos(arccos(sqrt(a)) / 3) / sqrt(a),
    # t = 2 sqrt(q - 1). Measured: within 2.3e-16 relative (scipy 1.17).
    assert student_t_quantile(p, 1.0) == pytest.approx(1 / math.tan(math.pi * (1 - p)), rel=1e-15)
    assert student_t_quantile(p, 2.0) == pytest.approx(
        (2 * p - 1) / math.sqrt(2 * p * (1 - p)), rel=1e-15
    )
    a = 4 * p * (1 - p)
    q = math.cos(math.acos(math.sqrt(a)) / 3) / math.sqrt(a)
    assert student_t_quantile(p, 4.0) == pytest.approx(2 * math.sqrt(q - 1), rel=1e-15)
    # large nu: the normal quantile z with its first correction (z^3 + z) / (4 nu) (A&S 26.7.5;
    # the next term is O(nu^-2) ~ 1e-16); measured within 7e-16 relative
    z = NormalDist().inv_cdf(p)
    assert student_t_quantile(p, 1e8) == pytest.approx(z + (z**3 + z) / 4e8, rel=1e-14)
    # symmetry (exact: scipy's inverse reflects), and the CDF inverts the quantile
    assert student_t_quantile(1 - p, 4.0) == -student_t_quantile(p, 4.0)
    assert student_t_cdf(student_t_quantile(p, 7.5), 7.5) == pytest.approx(p, abs=1e-15)


def test_incomplete_beta_against_closed_forms():
    for x in (0.01, 0.3, 0.5, 0.8, 0.999):
        for a in (0.5, 2.0, 7.0):
            # I_x(a, 1) = x^a and I_x(1, b) = 1 - (1 - x)^b (measured within 2.1e-15 relative)
            assert regularized_incomplete_beta(x, a, 1.0) == pytest.approx(x**a, rel=1e-14)
            assert regularized_incomplete_beta(x, 1.0, a) == pytest.approx(
                1 - (1 - x) ** a, rel=1e-14
            )
    # I_x(1/2, 1/2) = (2 / pi) arcsin(sqrt(x))
    assert regularized_incomplete_beta(0.3, 0.5, 0.5) == pytest.approx(
        2 / math.pi * math.asin(math.sqrt(0.3)), rel=1e-15
    )
    assert regularized_incomplete_beta(0.0, 2.0, 3.0) == 0.0
    assert regularized_incomplete_beta(1.0, 2.0, 3.0) == 1.0
    with pytest.raises(ValueError, match="0 <= x <= 1"):
        regularized_incomplete_beta(1.5, 1.0, 1.0)
    with pytest.raises(ValueError, match="a, b > 0"):
        regularized_incomplete_beta(0.5, 0.0, 1.0)


def test_student_t_argument_checks():
    with pytest.raises(ValueError, match="dof must be > 0"):
        student_t_cdf(1.0, 0.0)
    with pytest.raises(ValueError, match=r"probability must lie in \(0, 1\)"):
        student_t_quantile(1.0, 3.0)
    with pytest.raises(ValueError, match="dof must be > 0"):
        student_t_quantile(0.9, -1.0)
    assert student_t_quantile(0.5, 3.0) == 0.0 and student_t_cdf(0.0, 3.0) == 0.5


def _mp_t_cdf(mp, t, nu):
    """Student-t CDF at mpmath's working precision (A&S 26.7.1 through mpmath.betainc)."""
    t, nu = mp.mpf(t), mp.mpf(nu)
    tail = mp.betainc(nu / 2, mp.mpf(1) / 2, 0, nu / (nu + t * t), regularized=True) / 2
    return 1 - tail if t >= 0 else tail


def _mp_t_quantile(mp, p, nu, start):
    """The root of the mpmath CDF by Newton's method (findroot checks the residual at the
    working precision, so the double ``start`` does not bias the 40-digit root)."""
    nu = mp.mpf(nu)
    norm = mp.gamma((nu + 1) / 2) / (mp.sqrt(nu * mp.pi) * mp.gamma(nu / 2))

    def density(t):
        return norm * (1 + t * t / nu) ** (-(nu + 1) / 2)

    return mp.findroot(
        lambda t: _mp_t_cdf(mp, t, nu) - mp.mpf(p), mp.mpf(start), df=density, solver="newton"
    )


_PROBABILITIES = (0.6, 0.75, 0.9, 0.975, 0.996875, 0.9999)  # 0.996875: Bonferroni over 8 at 95 %
_DOFS = (1.0, 2.0, 3.0, 4.0, 7.3, 19.0, 60.0)


def test_student_t_and_incomplete_beta_against_mpmath_at_40_digits():
    # 42 quantiles, 63 CDF values, 25 I_x values. Measured (scipy 1.17): quantile within 1.1e-15,
    # CDF 1.3e-15 and I_x 2.8e-14 relative (the code they replaced: 5.6e-13, 7.6e-15, 6e-14).
    # Tolerances: about 10x (the quantile, the CDF) and 4x (I_x) the measured error. Nearer
    # the median (t -> 0) both lose relative digits (scipy: 1.6e-9 at p = 0.5001, nu = 4), so
    # the grid starts at p = 0.6.
    mp = pytest.importorskip("mpmath")  # a test tool (the oracle), not a granet dependency

    def relative(value, reference):
        return float(abs(mp.mpf(value) - reference) / abs(reference))

    with mp.workdps(40):
        for nu in _DOFS:
            for p in _PROBABILITIES:
                value = student_t_quantile(p, nu)
                assert relative(value, _mp_t_quantile(mp, p, nu, value)) < 1e-14, (p, nu)
            for t in (-40.0, -6.0, -2.5, -0.3, 0.3, 1.0, 2.5, 6.0, 40.0):
                assert relative(student_t_cdf(t, nu), _mp_t_cdf(mp, t, nu)) < 1e-14, (t, nu)
        for x in (1e-6, 0.2, 0.5, 0.8, 1 - 1e-6):
            for a, b in ((0.5, 0.5), (0.5, 40.0), (1.5, 2.0), (4.0, 9.0), (30.0, 0.5)):
                reference = mp.betainc(a, b, 0, x, regularized=True)
                assert relative(regularized_incomplete_beta(x, a, b), reference) < 1e-13, (x, a, b)


def test_welch_interval_of_two_equal_spreads():
    # two settings of n = 3 seeds with the same spread: nu = 2 (n - 1) = 4, sigma = sqrt(2) sem,
    # the 95 % half-width t_{0.975, 4} sigma; an exact copy has half-width 0
    base = np.array([1.0, 2.0, 4.0])
    values = xr.DataArray(np.stack([base, base + 0.5, base]), dims=("setting", "seed"))
    result = compare_with_reference(values, [0, 0, 0])
    sem = np.std(base, ddof=1) / math.sqrt(3)
    assert result.dof[1] == pytest.approx(4.0)
    assert result.dof[0] == pytest.approx(4.0) and result.exact[2]
    np.testing.assert_allclose(result.sd, np.std(base, ddof=1))
    half = result.half_width(0.95)
    assert half[1] == pytest.approx(student_t_quantile(0.975, 4.0) * math.sqrt(2) * sem)
    assert half[2] == 0.0 and half[0] == 0.0  # the reference against itself is exact
    # unequal spreads and counts: the Welch-Satterthwaite formula
    dof = welch_dof(np.array(0.3), np.array(5), np.array(0.1), np.array(9))
    assert float(dof) == pytest.approx((0.09 + 0.01) ** 2 / (0.09**2 / 4 + 0.01**2 / 8))
    assert np.isnan(welch_dof(np.array(0.3), np.array(1), np.array(0.1), np.array(9)))
