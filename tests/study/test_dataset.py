"""granet.study.dataset: gathering blocks into the study dataset, its encoding and file."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
import yaml

from granet.io import is_reduced_unit
from granet.study.dataset import gather, write_dataset
from granet.testing.study import small_config, synthetic_metrics, write_blocks


def test_gather_builds_the_cube_with_seed_means_and_nan_for_runs_not_made(tmp_path):
    config = small_config()
    paths = write_blocks(config, tmp_path / "blocks")
    ds = gather(paths, config)
    assert list(ds["sample"].values) == ["A", "E"]
    assert ds["N"].values.tolist() == [40, 60]
    assert ds["f_milli"].values.tolist() == [0, 250, 500, 750, 1000, 1100, 1250, 1500, 1750, 2000]
    assert ds["mean_degree"].dims == ("sample", "N", "seed", "f")
    assert ds["mean_degree"].attrs["long_name"] == "mean_degree"  # the metric's attributes kept
    assert ds["mean_degree_sem"].attrs["units"] == "1"
    # m g / d is no UDUNITS unit (metre gram per day): "1" with the reduced unit in units_note
    assert ds["pressure"].attrs["units"] == "1"
    assert ds["pressure"].attrs["units_note"].startswith("m g / d")
    assert ds["degree_distribution"].dims == ("sample", "N", "seed", "f", "k")
    assert ds["run"].values.tolist() == [[1, 1], [0, 1]]
    assert "E/N=40" in ds.attrs["missing_combinations"]
    assert np.isnan(ds["mean_degree"].sel(sample="E", N=40)).all()
    assert np.isnan(ds["mean_degree_mean"].sel(sample="E", N=40)).all()

    # seed mean and standard error against the synthetic inputs recomputed here
    f = ds["f"].values
    values = np.array([synthetic_metrics(60, s, f)["mean_degree"].values for s in range(3)])
    np.testing.assert_allclose(ds["mean_degree"].sel(sample="E", N=60).values, values)
    np.testing.assert_allclose(ds["mean_degree_mean"].sel(sample="E", N=60), values.mean(axis=0))
    np.testing.assert_allclose(
        ds["mean_degree_sem"].sel(sample="E", N=60), values.std(axis=0, ddof=1) / np.sqrt(3)
    )
    # per-packing quantities
    for name in ("packing_fraction", "pressure", "mean_force"):
        assert ds[name].dims == ("sample", "N", "seed")
        assert np.isfinite(ds[name].sel(sample="A")).all()
        assert f"{name}_sem" in ds
    assert ds["weak_degree_distribution"].dims == ("sample", "N", "seed", "k")
    # the s axis is cut at the largest size with a count; zeros (not NaN) beyond a smaller N
    counts = ds["cluster_size_distribution"].sel(sample="A", N=40)
    assert np.isfinite(counts).all()
    assert ds.sizes["s"] == 40
    assert yaml.safe_load(ds.attrs["config"]) == config


def test_gather_does_not_depend_on_the_job_granularity(tmp_path):
    config = small_config()
    coarse = gather(write_blocks(config, tmp_path / "a", width=3.0, seed_block=5), config)
    fine = gather(write_blocks(config, tmp_path / "b", width=0.75, seed_block=1), config)
    xr.testing.assert_identical(coarse.drop_attrs(), fine.drop_attrs())


def test_dataset_round_trip_keeps_dtypes_and_fill_values(tmp_path):
    config = small_config()
    ds = gather(write_blocks(config, tmp_path / "blocks"), config)
    path = write_dataset(ds, tmp_path / "dataset.nc")
    with xr.open_dataset(path) as back:
        back = back.load()
    assert back.attrs["granet_kind"] == "granet-study"
    assert back["N"].dtype == np.int32 and back["seed"].dtype == np.int32
    assert back["f_milli"].dtype == np.int32
    assert back["run"].dtype == np.int8
    assert back["triangles"].dtype == np.float64
    assert np.isnan(back["triangles"].encoding["_FillValue"])
    assert back["triangles"].encoding["zlib"] and back["triangles"].encoding["shuffle"]
    assert "_FillValue" not in back["f"].encoding
    assert "_FillValue" not in back["run"].encoding
    assert back.sel(f=1.1)["f_milli"].item() == 1100
    xr.testing.assert_allclose(back.drop_attrs(), ds.drop_attrs())
    for key in ("granet_version", "git_commit", "package_versions", "config"):
        assert back.attrs[key]


def test_gather_refuses_blocks_that_do_not_match_the_config(tmp_path):
    config = small_config()
    paths = write_blocks(config, tmp_path / "blocks")
    with pytest.raises(ValueError, match="missing"):
        gather([p for p in paths if not p.name.startswith("E-")], config)
    more_seeds = small_config(seeds=4)
    with pytest.raises(ValueError, match="seeds"):
        gather(paths, more_seeds)
    with pytest.raises(ValueError, match="no metric"):
        gather([], config)


def test_gathered_dataset_follows_cf_conventions(tmp_path):
    config = small_config()
    ds = gather(write_blocks(config, tmp_path / "blocks"), config)
    assert ds.attrs["Conventions"].startswith("CF-")
    assert "units" not in ds["sample"].attrs and "units" not in ds["seed"].attrs
    assert ds["f"].attrs["long_name"] == "f/<F>" and ds["f"].attrs["units"] == "1"
    for name in ds.coords:
        assert len(ds[name].attrs["long_name"]) <= 25, name  # an axis label, not a sentence
    for name in ("R", "eps", "l", "l_B"):
        if name in ds.coords:
            assert ds[name].attrs["units"] == "1" and ds[name].attrs["units_note"], name
    assert ds["run"].attrs["flag_values"].tolist() == [0, 1]
    assert ds["run"].attrs["flag_meanings"] == "not_run run" and "units" not in ds["run"].attrs
    # no reduced unit (d, m g d, <F>, ...) as a units string: "1" and the unit in units_note
    for name, var in ds.variables.items():
        assert not is_reduced_unit(var.attrs.get("units")), name
    assert ds["f_milli"].attrs["units"] == "1" and ds["f"].attrs["units_note"].startswith("<F>")
    assert "conventions" not in ds.attrs  # only "Conventions": attribute names are case-sensitive
