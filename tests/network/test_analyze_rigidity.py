"""The rigidity variables of analyze_packing: the pebble game's statistics at the thresholds,
NaN without a friction coefficient, bounded by the caller's limits, carried by the gather."""

from __future__ import annotations

import numpy as np
import pytest

from granet.io import write_packing
from granet.network import analyze_packing, rigidity
from granet.network.analyze import INTEGER_VARIABLES, RIGIDITY_STATISTICS, RIGIDITY_VARIABLES
from granet.network.graph import bulk_contacts
from granet.network.rigidity import rigidity_sweep
from granet.network.synthetic import lattice_packing
from granet.study.blocks import block_from_metrics, write_block
from granet.study.dataset import gather

#: unsorted, two thresholds between the same forces (one network), one above every force
THRESHOLDS = [1.3, 0.0, 0.45, 0.9, 1.0, 2.4, 50.0, 60.0]


@pytest.fixture(scope="module")
def dem_metrics(dem_packing_file):
    return analyze_packing(dem_packing_file, THRESHOLDS)


def _expected(packing, thresholds):
    sweep = rigidity_sweep(bulk_contacts(packing), thresholds)
    return sweep.cluster_dataset()


def test_rigidity_variables_are_the_sweeps_cluster_statistics(dem_packing_file, dem_metrics):
    expected = _expected(dem_packing_file, THRESHOLDS)
    for name, statistic in RIGIDITY_STATISTICS.items():
        got = dem_metrics[name]
        assert got.dims == ("f",) and got.dtype == np.float64, name
        assert got.attrs["long_name"] and got.attrs["units"] == "1", name
        assert got.attrs["allow_nan"] == 1
        np.testing.assert_array_equal(got.values, expected[statistic].values.astype(float))
    assert set(RIGIDITY_VARIABLES) <= set(dem_metrics.data_vars)
    assert not set(RIGIDITY_VARIABLES) & INTEGER_VARIABLES  # NaN must be possible (below)
    at_zero = dem_metrics.sel(f=0.0)
    # a jammed frictional packing at f = 0: one rigid cluster over most grains
    assert at_zero["rigid_fraction"] > 0.8 and at_zero["rigid_cluster_count"] >= 1
    assert at_zero["rigid_fraction"] <= at_zero["largest_cluster_fraction"]
    empty = dem_metrics.sel(f=50.0)
    assert empty["rigid_fraction"] == 0 and empty["rigid_cluster_count"] == 0
    assert empty["floppy_modes_per_grain"] == 3.0
    assert np.isnan(empty["rigid_largest_contact_fraction"])
    same = dem_metrics.sel(f=60.0)
    for name in RIGIDITY_VARIABLES:
        np.testing.assert_array_equal(same[name], empty[name])


def test_packings_without_friction_have_no_rigidity_and_the_rest_unchanged():
    packing = lattice_packing(150, seed=3)  # tangential forces, no friction attribute
    thresholds = [0.0, 0.5, 1.2]
    without = analyze_packing(packing, thresholds)
    for name in RIGIDITY_VARIABLES:
        assert np.all(np.isnan(without[name].values)), name
    with_friction = packing.copy()
    with_friction.attrs["friction"] = 0.2
    metrics = analyze_packing(with_friction, thresholds)
    expected = _expected(with_friction, thresholds)
    for name, statistic in RIGIDITY_STATISTICS.items():
        np.testing.assert_array_equal(metrics[name].values, expected[statistic].values)
    others = [name for name in metrics.data_vars if name not in RIGIDITY_VARIABLES]
    for name in others:
        np.testing.assert_array_equal(metrics[name].values, without[name].values, err_msg=name)
    # without tangential forces every contact sticks: no friction coefficient needed
    sticking = analyze_packing(packing.drop_vars("tangential_force"), thresholds)
    expected = rigidity_sweep(packing.drop_vars("tangential_force"), thresholds).cluster_dataset()
    np.testing.assert_array_equal(sticking["rigid_fraction"], expected["rigid_fraction"])


def test_rigidity_in_the_analysis_keeps_to_the_callers_limits(dem_packing_file, monkeypatch):
    # the analysis reduces each decomposition to a row: neither the grains (admitted where the
    # packing was made) nor the thresholds (admitted when the grid was read) meet a fixed bound
    monkeypatch.setattr(rigidity, "MAX_GRAINS", 10)
    monkeypatch.setattr(rigidity, "MAX_THRESHOLDS", 2)
    with pytest.raises(ValueError, match="MAX_GRAINS"):
        rigidity_sweep(dem_packing_file, [0.0])
    metrics = analyze_packing(dem_packing_file, [0.0, 0.5, 1.0])
    assert np.all(np.isfinite(metrics["rigid_fraction"].values))


def test_gather_carries_the_rigidity_means_and_errors(tmp_path):
    thresholds = [0.0, 0.5, 1.0]
    metrics = []
    for seed in (0, 1):
        packing = lattice_packing(120, seed=seed)
        packing.attrs.update(friction=0.2, packing_fraction=0.84, wall_pressure=10.0)
        path = tmp_path / f"L-{seed}.nc"
        write_packing(packing, path)
        metrics.append(analyze_packing(path, thresholds))
    block = tmp_path / "block.nc"
    write_block(block_from_metrics(metrics, [0, 1], "L", 120), block)
    ds = gather([block])
    for name in RIGIDITY_VARIABLES:
        assert f"{name}_mean" in ds and f"{name}_sem" in ds, name
        per_seed = np.stack([m[name].values for m in metrics])
        mean = ds[f"{name}_mean"].sel(sample="L", N=120).values
        np.testing.assert_allclose(mean, per_seed.mean(axis=0), rtol=1e-12)
        sem = ds[f"{name}_sem"].sel(sample="L", N=120).values
        np.testing.assert_allclose(sem, per_seed.std(axis=0, ddof=1) / np.sqrt(2), rtol=1e-12)
        assert ds[f"{name}_mean"].attrs["units"] == "1"
