"""granet.reproducibility: which values are bit-exact across machines and which only to rounding,
checked by running the same packing and analysis under two OpenBLAS kernels, as on two CPUs."""

from __future__ import annotations

import os
import platform
import subprocess
import sys
import textwrap
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granet.io import load_metrics, load_packing
from granet.network.analyze import VARIABLES
from granet.reproducibility import (
    ROUNDING_RTOL,
    compare_arrays,
    compare_datasets,
    exact_across_machines,
)


def test_the_classes_of_the_study_variables():
    rounding = {name for name in VARIABLES if not exact_across_machines(name)}
    # every fitted dimension and exponent, with its error and fit range
    assert {"box_dimension", "box_dimension_min_fit_low", "mass_dimension_chemical_err"} <= rounding
    assert "cluster_exponent" in rounding
    # the dataset's own fits and the diagram distances (GUDHI)
    for name in ("cluster_exponent_mle_low", "diagram_distance", "diagram_distance_p_value"):
        assert not exact_across_machines(name), name
    # counts, profiles and fractions are exact
    exact = ("node_count", "box_count_min", "mass_profile", "largest_cluster_fraction")
    exact += ("geodesic_distance_norm", "clustering", "diagram_birth", "betti_1")
    for name in exact:
        assert exact_across_machines(name), name
    assert exact_across_machines("mean_degree_mean") and not exact_across_machines(
        "box_dimension_sem"
    )


def test_an_ulp_passes_only_where_rounding_is_allowed():
    value = np.array([1.25, np.nan, 3.0])
    nudged = value.copy()
    nudged[0] = np.nextafter(nudged[0], 2.0)
    assert compare_arrays("box_dimension", value, value).identical
    fit = compare_arrays("box_dimension", value, nudged)
    assert fit.ok and not fit.identical and 0 < fit.max_relative_difference < 1e-15
    assert "equal to rounding" in fit.describe()
    count = compare_arrays("node_fraction", value, nudged)
    assert not count.ok and "bit-exact expected" in count.describe()


def test_what_rounding_does_not_admit():
    value = np.array([1.25, np.nan, 3.0])
    assert not compare_arrays("box_dimension", value, value * (1 + 10 * ROUNDING_RTOL)).ok
    assert not compare_arrays("box_dimension", value, np.array([1.25, 2.0, 3.0])).ok  # NaN moved
    assert not compare_arrays("box_dimension", value, value[:2]).ok  # shape
    assert not compare_arrays("box_dimension", np.array([np.inf]), np.array([-np.inf])).ok
    assert compare_arrays("steps", np.array([3, 4]), np.array([3, 4])).ok
    assert not compare_arrays("steps", np.array([3, 4]), np.array([3, 5])).ok
    # near zero (a flat profile's slope) the error is that of order-one inputs
    assert compare_arrays("box_dimension", np.array([0.0]), np.array([-5.6e-17])).ok
    assert not compare_arrays("box_dimension", np.array([0.0]), np.array([1e-9])).ok
    # a flipped fit range moves a value by far more than rounding
    assert not compare_arrays("box_dimension_min_fit_low", np.array([2.0]), np.array([3.0])).ok


PROBE = textwrap.dedent(
    """
    import sys
    import numpy as np
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing
    from granet.io import write_metrics, write_packing
    from granet.network import analyze_packing

    folder = sys.argv[1]
    packing = simulate_packing(sample_parameters("A"), 128, seed=3)
    write_packing(packing, f"{folder}/packing.nc")
    write_metrics(analyze_packing(packing, [0.0, 0.5, 1.0]), f"{folder}/metrics.nc")
    # a canary: dot products of the lengths the fits use, through BLAS
    rng = np.random.default_rng(0)
    canary = [np.dot(rng.normal(size=k), rng.normal(size=k)) for k in (3, 7, 33, 1000)]
    np.save(f"{folder}/canary.npy", np.array(canary))
    """
)


def _kernels() -> tuple[str, str] | None:
    """Two OpenBLAS kernels this CPU can run whose summation orders differ."""
    if platform.machine() not in ("x86_64", "AMD64"):
        return None
    flags = Path("/proc/cpuinfo").read_text() if Path("/proc/cpuinfo").exists() else ""
    if " avx2" in flags:
        return "Nehalem", "Haswell"
    if " avx" in flags:
        return "Nehalem", "Sandybridge"
    return None


@pytest.fixture(scope="module")
def two_kernels(tmp_path_factory):
    kernels = _kernels()
    if kernels is None:
        pytest.skip("needs an x86-64 CPU with AVX to run two OpenBLAS kernels")
    script = tmp_path_factory.mktemp("probe") / "probe.py"
    script.write_text(PROBE)
    folders = []
    for kernel in kernels:
        folder = tmp_path_factory.mktemp(kernel)
        env = dict(os.environ, OPENBLAS_CORETYPE=kernel)
        subprocess.run([sys.executable, str(script), str(folder)], env=env, check=True)
        folders.append(folder)
    return folders


def test_two_blas_kernels_give_the_same_packing_and_metrics_to_their_class(two_kernels):
    first, second = two_kernels
    canaries = [np.load(folder / "canary.npy") for folder in (first, second)]
    if np.array_equal(*canaries):
        pytest.skip("the two OpenBLAS kernels sum in the same order here: nothing to compare")
    # the DEM does not go through BLAS: its packing is the same bit for bit
    packings = [load_packing(folder / "packing.nc") for folder in (first, second)]
    for name in packings[0].data_vars:
        assert np.array_equal(packings[0][name].values, packings[1][name].values, equal_nan=True), (
            name
        )
    with load_metrics(first / "metrics.nc") as a, load_metrics(second / "metrics.nc") as b:
        verdicts = compare_datasets(a, b)
        assert len(verdicts) == len(set(a.data_vars) & set(b.data_vars)) > 50
        bad = [f"{v.name}: {v.describe()}" for v in verdicts if not v.ok]
        assert not bad, bad


# What another CPU does, made to happen on this one: numpy's log one ulp off (as its AVX-512
# implementation is against the AVX2 one) and dot products summed in another order (as another
# OpenBLAS kernel sums them).
_log, _dot = np.log, np.dot


def _log_one_ulp_up(x, *args, **kwargs):
    return np.nextafter(_log(x, *args, **kwargs), np.inf)


def _dot_reversed(a, b):
    a, b = np.asarray(a), np.asarray(b)
    if a.ndim != 1 or b.ndim != 1:
        return _dot(a, b)
    return float(np.sum((a * b)[::-1]))


@pytest.fixture
def other_cpu(monkeypatch):
    def apply():
        monkeypatch.setattr(np, "log", _log_one_ulp_up)
        monkeypatch.setattr(np, "dot", _dot_reversed)

    return apply


@pytest.fixture(scope="module")
def dem_packing():
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing

    return simulate_packing(sample_parameters("A"), 256, seed=1)


def test_rounding_of_another_cpu_moves_only_the_rounding_class(dem_packing, other_cpu):
    from granet.network import analyze_packing

    thresholds = [0.0, 0.5, 1.0, 1.5]
    here = analyze_packing(dem_packing, thresholds)
    other_cpu()
    there = analyze_packing(dem_packing, thresholds)
    verdicts = compare_datasets(here, there)
    moved = [v.name for v in verdicts if not v.identical]
    # the perturbation reaches the fits (else this test shows nothing) ...
    assert {"box_dimension", "mass_dimension"} <= set(moved), moved
    # ... and nothing of the exact class, and the rest only to rounding
    bad = [f"{v.name}: {v.describe()}" for v in verdicts if not v.ok]
    assert not bad, bad


def test_the_committed_dataset_refits_to_rounding_on_another_cpu(other_cpu):
    from granet.refit import refit_dimension, stored_fit_range

    dataset = Path(__file__).resolve().parents[1] / "results" / "dataset.nc"
    with xr.open_dataset(dataset) as ds:
        other_cpu()
        name = "box_dimension"
        refit = refit_dimension(ds, name, stored_fit_range(ds, name))
        stored = ds[name].transpose(*refit[name].dims).values
    assert not np.array_equal(refit[name].values, stored, equal_nan=True)  # a bitwise test fails
    assert compare_arrays(name, refit[name].values, stored).ok


def test_maximum_likelihood_estimates_are_exact_to_the_maximisers_resolution():
    from granet.reproducibility import OPTIMUM_RTOL, ROUNDING_RTOL, compare_arrays, tolerance

    assert tolerance("cluster_exponent_mle_low") == OPTIMUM_RTOL
    assert tolerance("box_dimension") == ROUNDING_RTOL
    assert tolerance("node_fraction") == 0.0
    alpha = np.array([2.05, 1.98])
    # the size measured between two CPUs on the bootstrap ends: within the maximiser's resolution
    moved = alpha * (1 + 5e-8)
    assert compare_arrays("cluster_exponent_mle_low", alpha, moved).ok
    assert not compare_arrays("box_dimension", alpha, moved).ok
    # a change a real difference would make is not
    assert not compare_arrays("cluster_exponent_mle_low", alpha, alpha * (1 + 1e-5)).ok
