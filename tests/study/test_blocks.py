"""granet.study.blocks: a seed block's metrics stacked along seed."""

from __future__ import annotations

import pytest
import xarray as xr

from granet.io import write_packing
from granet.study.blocks import analyze_block, block_from_metrics
from granet.testing.study import synthetic_metrics


def test_block_needs_the_packing_attributes():
    metrics = synthetic_metrics(30, 0, [0.0, 1.0])
    del metrics.attrs["packing_packing_fraction"]
    with pytest.raises(ValueError, match="packing_packing_fraction"):
        block_from_metrics([metrics], [0], "A", 30)


def test_analyze_block_equals_analyze_packing_per_seed(tmp_path):
    from granet.network import analyze_packing
    from granet.network.synthetic import lattice_packing

    paths = []
    for seed in (3, 4):
        packing = lattice_packing(80, seed=seed)
        packing.attrs.update(packing_fraction=0.8, wall_pressure=5.0 + seed)
        paths.append(write_packing(packing, tmp_path / f"p{seed}.nc"))
    thresholds = [0.0, 0.5, 1.25]
    block = analyze_block(paths, [3, 4], thresholds, "A", 80)
    assert block["seed"].values.tolist() == [3, 4]
    assert block["pressure"].values.tolist() == [8.0, 9.0]
    direct = analyze_packing(paths[1], thresholds)
    xr.testing.assert_equal(block["mean_degree"].sel(seed=4, drop=True), direct["mean_degree"])
    xr.testing.assert_equal(
        block["degree_distribution"].sel(seed=4, drop=True), direct["degree_distribution"]
    )
