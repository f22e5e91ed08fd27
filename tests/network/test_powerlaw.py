"""Discrete power-law MLE: Hurwitz zeta, recovery of known exponents, interval coverage."""

import functools
import math

import numpy as np
import pytest

from granet.network import powerlaw as pl


@functools.cache
def _cdf(alpha, s_min, s_max):
    sizes = np.arange(s_min, s_max + 1, dtype=np.float64)
    return np.cumsum(sizes**-alpha) / pl.hurwitz_zeta(alpha, s_min)


def discrete_power_law_counts(alpha, s_min, n_samples, rng, s_max=10**6):
    """Counts of n_samples draws of p(s) = s^-alpha / zeta(alpha, s_min) by inverse CDF.

    Column j is s = s_min + j. The law is tabulated up to s_max; the mass above it (about
    s_max^(1-alpha)) is negligible for the sample sizes used here.
    """
    cdf = _cdf(alpha, s_min, s_max)
    draws = np.minimum(np.searchsorted(cdf, rng.random(n_samples)), cdf.size - 1)
    return np.bincount(draws, minlength=cdf.size)[: int(draws.max()) + 1], s_min


def test_hurwitz_zeta_closed_forms():
    assert pl.hurwitz_zeta(2.0, 1.0) == pytest.approx(math.pi**2 / 6, rel=1e-14)
    assert pl.hurwitz_zeta(4.0, 1.0) == pytest.approx(math.pi**4 / 90, rel=1e-14)
    assert pl.hurwitz_zeta(2.0, 2.0) == pytest.approx(math.pi**2 / 6 - 1, rel=1e-13)
    # zeta(a, 1/2)... q >= 1 only; the shift identity zeta(a, q) = zeta(a, q + 1) + q^-a
    for alpha in (1.1, 1.9, 2.5, 3.7, 7.0):
        for q in (1.0, 3.0, 17.0, 250.0):
            shifted = pl.hurwitz_zeta(alpha, q + 1) + q**-alpha
            assert pl.hurwitz_zeta(alpha, q) == pytest.approx(shifted, rel=1e-13)
    # zeta(a, 1) for a near 1 behaves as 1/(a - 1) + Euler's gamma
    assert pl.hurwitz_zeta(1.001, 1.0) == pytest.approx(1000 + 0.5772156649, rel=1e-7)
    with pytest.raises(ValueError, match="diverges"):
        pl.hurwitz_zeta(1.0, 1.0)


def test_log_likelihood_maximum_is_stationary():
    """The returned alpha zeroes d ln L / d alpha = -T - n zeta'/zeta (checked numerically)."""
    rng = np.random.default_rng(3)
    counts, s_min = discrete_power_law_counts(2.3, 2, 5000, rng)
    sizes = np.arange(s_min, s_min + counts.size)
    fit = pl.fit_discrete_power_law(sizes, counts, s_min)
    n = counts.sum()
    total = float(np.sum(counts * np.log(sizes)))

    def log_l(a):
        return -a * total - n * math.log(pl.hurwitz_zeta(a, s_min))

    for step in (1e-3, -1e-3):
        assert log_l(fit.exponent) > log_l(fit.exponent + step)


@pytest.mark.parametrize("alpha", [2.0, 2.5])
def test_known_exponent_recovered(alpha):
    rng = np.random.default_rng(int(alpha * 10))
    counts, s_min = discrete_power_law_counts(alpha, 1, 20000, rng)
    sizes = np.arange(1, counts.size + 1)
    fit = pl.fit_discrete_power_law(sizes, counts, 1)
    # analytic error of the MLE: 1 / sqrt(n Var(ln s)); the estimate lies within 3 of them
    assert 0.005 < fit.stderr < 0.02
    assert abs(fit.exponent - alpha) < 3 * fit.stderr
    assert fit.n_tail == 20000


def test_s_min_found_above_a_distorted_head():
    """A power law from s = 5 on, below it a flat excess: the KS rule puts s_min near 5."""
    rng = np.random.default_rng(11)
    counts, _ = discrete_power_law_counts(2.2, 5, 20000, rng)
    sizes = np.arange(5, 5 + counts.size)
    head_sizes = np.arange(1, 5)
    all_sizes = np.concatenate([head_sizes, sizes])
    all_counts = np.concatenate([np.full(4, 3000), counts])
    fit = pl.choose_s_min(all_sizes, all_counts, min_tail=50)
    assert 5 <= fit.s_min <= 8
    assert abs(fit.exponent - 2.2) < 3 * fit.stderr
    # with s_min = 1 forced, the flat head biases alpha far off
    forced = pl.fit_discrete_power_law(all_sizes, all_counts, 1)
    assert abs(forced.exponent - 2.2) > 10 * forced.stderr


def test_bootstrap_interval_covers_true_exponent():
    """300 repeats of 20 seeds x 300 clusters: the 95% interval covers alpha in 90-99% of them.

    Even with the sqrt(n / (n - 1)) widening a percentile interval over 20 seeds covers about
    0.93 (0.91-0.95 for four streams of 300 repeats each; 0.90-0.95 without the widening).
    """
    alpha = 2.5
    rng = np.random.default_rng(0)
    n_seeds, per_seed, repeats = 20, 300, 300
    covered = 0
    for repeat in range(repeats):
        rows = [discrete_power_law_counts(alpha, 1, per_seed, rng)[0] for _ in range(n_seeds)]
        width = max(row.size for row in rows)
        counts = np.zeros((n_seeds, width), dtype=np.int64)
        for i, row in enumerate(rows):
            counts[i, : row.size] = row
        pooled = pl.pooled_power_law(counts, min_tail=50, n_boot=400, seed=repeat)
        covered += pooled.low <= alpha <= pooled.high
    assert 0.90 <= covered / repeats <= 0.99


def test_pooled_is_deterministic_and_sums_seeds():
    rng = np.random.default_rng(5)
    counts = np.stack([discrete_power_law_counts(2.0, 1, 500, rng)[0][:300] for _ in range(6)])
    a = pl.pooled_power_law(counts, n_boot=200, seed=7)
    b = pl.pooled_power_law(counts, n_boot=200, seed=7)
    assert a == b
    assert a.low < a.fit.exponent < a.high
    direct = pl.choose_s_min(np.arange(1, 301), counts.sum(axis=0))
    assert a.fit == direct


def test_dataset_sign_and_counts_from_distribution():
    rng = np.random.default_rng(9)
    n_bulk = np.array([2000, 2048, 1999])
    counts = np.zeros((3, 2048), dtype=np.int64)
    for i in range(3):
        row = discrete_power_law_counts(2.2, 1, 400, rng, s_max=2048)[0]
        counts[i, : row.size] = row
    distribution = counts / n_bulk[:, None]
    assert np.array_equal(pl.cluster_counts_per_seed(distribution, n_bulk), counts)
    out = pl.cluster_exponent_mle(distribution, n_bulk, n_boot=100, seed=1)
    pooled = pl.pooled_power_law(counts, n_boot=100, seed=1)
    assert out["cluster_exponent_mle"] == -pooled.fit.exponent < 0
    assert out["cluster_exponent_mle_low"] == -pooled.high
    assert out["cluster_exponent_mle_low"] < out["cluster_exponent_mle"]
    assert out["cluster_exponent_mle"] < out["cluster_exponent_mle_high"]
    with pytest.raises(ValueError, match="integer"):
        pl.cluster_counts_per_seed(distribution * 1.001, n_bulk)


def test_bad_input():
    with pytest.raises(ValueError, match="increasing"):
        pl.fit_discrete_power_law([2, 1], [3, 4], 1)
    with pytest.raises(ValueError, match=">= 0"):
        pl.fit_discrete_power_law([1, 2], [3, -4], 1)
    with pytest.raises(ValueError, match="seeds"):
        pl.pooled_power_law(np.zeros(5))
    # a single seed: nothing to resample, no interval
    rng = np.random.default_rng(1)
    single = pl.pooled_power_law(discrete_power_law_counts(2.0, 1, 500, rng)[0][None, :])
    assert np.isfinite(single.fit.exponent) and np.isnan(single.low) and np.isnan(single.high)
    assert np.isnan(pl.fit_discrete_power_law([1, 2], [1, 0], 1).exponent)
