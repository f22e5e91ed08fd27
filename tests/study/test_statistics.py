"""granet.study.statistics: seed mean and SEM, comparison with a reference setting."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granet.study.statistics import (
    compare_with_reference,
    pooled_cluster_exponent,
    seed_mean_sem,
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
