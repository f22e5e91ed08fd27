"""granet.study.statistics: seed mean and SEM, comparison with a reference setting."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granet.study.statistics import compare_with_reference, seed_mean_sem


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
