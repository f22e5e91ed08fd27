"""granet.refit: fractal dimensions refitted from the stored profiles over other fit ranges."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granet.cli import main
from granet.network import analyze_packing
from granet.network.synthetic import lattice_packing
from granet.refit import DIMENSIONS, refit_dimension, refit_table, stored_fit_range
from granet.reproducibility import compare_arrays

DATASET = Path(__file__).resolve().parents[1] / "results" / "dataset.nc"


@pytest.fixture(scope="module")
def seeds_dataset():
    """analyze_packing of three lattice packings stacked along ``seed``."""
    parts = [analyze_packing(lattice_packing(300, seed=s), [0.0, 0.6]) for s in range(3)]
    # the persistence diagrams differ in length: pad along pair (NaN), as the study's blocks do
    stacked = xr.concat(parts, dim="seed", combine_attrs="override", join="outer")
    return stacked.assign_coords(seed=[0, 1, 2])


def test_stored_range_gives_back_the_stored_dimensions(seeds_dataset):
    for name in DIMENSIONS:
        refit = refit_dimension(seeds_dataset, name, stored_fit_range(seeds_dataset, name))
        stored = seeds_dataset[name].transpose(*refit[name].dims)
        np.testing.assert_array_equal(refit[name].values, stored.values)
        np.testing.assert_array_equal(
            refit[f"{name}_err"].values, seeds_dataset[f"{name}_err"].transpose(*stored.dims)
        )
        np.testing.assert_allclose(
            refit[f"{name}_mean"].values, stored.mean("seed").values, rtol=1e-15
        )


def test_the_committed_study_dataset_is_reproduced_to_rounding():
    # a fit goes through np.log, whose implementation numpy picks by CPU (AVX-512 or not): on
    # another machine than the one that made the dataset the refit agrees to rounding, not bit
    # for bit (granet.reproducibility)
    ds = xr.open_dataset(DATASET)
    for name in ("box_dimension", "mass_dimension_chemical"):
        refit = refit_dimension(ds, name, stored_fit_range(ds, name))
        for variable in (name, f"{name}_mean", f"{name}_sem"):
            verdict = compare_arrays(
                variable,
                refit[variable].values,
                ds[variable].transpose(*refit[variable].dims).values,
            )
            assert verdict.ok, f"{variable}: {verdict.describe()}"
            assert np.isfinite(refit[variable].values).sum() > 100, variable


def test_other_range_is_a_plain_least_squares_slope(seeds_dataset):
    refit = refit_dimension(seeds_dataset, "box_dimension", (3, 12))
    row = seeds_dataset.isel(seed=1).sel(f=0.0)
    use = (row.l_B >= 3) & (row.l_B <= 12) & (row.box_count >= 2)
    slope = np.polyfit(np.log(row.l_B[use]), np.log(row.box_count[use]), 1)[0]
    assert float(refit.box_dimension.isel(seed=1).sel(f=0.0)) == pytest.approx(-slope, rel=1e-12)
    assert list(refit.box_dimension.attrs["fit_range"]) == [3.0, 12.0]
    # a range holding fewer than three points gives NaN, not a number
    assert np.isnan(refit_dimension(seeds_dataset, "box_dimension", (2, 3)).box_dimension).all()


def test_bad_requests_name_the_problem(seeds_dataset):
    with pytest.raises(ValueError, match="unknown dimension"):
        refit_dimension(seeds_dataset, "mean_degree", (1, 2))
    for bad in ((5, 2), (0, 4), (1, np.inf)):
        with pytest.raises(ValueError, match="fit_range"):
            refit_dimension(seeds_dataset, "box_dimension", bad)
    with pytest.raises(ValueError, match="no box_count"):
        refit_dimension(seeds_dataset.drop_vars("box_count"), "box_dimension", (2, 10))
    with pytest.raises(ValueError, match="not in the dataset"):
        refit_table(seeds_dataset, "box_dimension", None, f=0.3)


def test_refit_command_prints_one_row_per_run(tmp_path, capsys):
    path = tmp_path / "metrics.nc"
    analyze_packing(lattice_packing(200, seed=4), [0.0, 1.0]).to_netcdf(path)
    assert main(["refit", str(path), "--dimension", "mass_dimension", "--range", "2", "8"]) == 0
    out = capsys.readouterr().out
    assert "| 2–8* |" in out and "the fit's standard error" in out
    assert len([line for line in out.splitlines() if "±" in line and line.startswith("|")]) == 1
    assert main(["refit", str(path), "--dimension", "nope"]) == 2
    assert "unknown dimension" in capsys.readouterr().err


def test_incomplete_datasets_are_refused_by_name(seeds_dataset):
    without_centres = seeds_dataset.drop_vars("mass_profile_centres")
    with pytest.raises(ValueError, match="no mass_profile_centres"):
        refit_dimension(without_centres, "mass_dimension", (2, 8))
    with pytest.raises(ValueError, match="no l_B coordinate"):
        refit_dimension(seeds_dataset.drop_vars("l_B"), "box_dimension", (2, 10))
    with pytest.raises(ValueError, match="fit_range"):
        refit_dimension(seeds_dataset, "box_dimension", (2, 5, 10))
    # an explicit range needs neither the stored dimension nor its recorded range
    bare = seeds_dataset.drop_vars(["box_dimension", "box_dimension_err"])
    assert "| 3–12 |" in refit_table(bare, "box_dimension", [(3, 12)])
    # without the variable the range comes from the option attribute (option_box_fit_range here)
    assert stored_fit_range(bare, "box_dimension") == (2.0, 10.0)
    del bare.attrs["option_box_fit_range"]
    assert "| 3–12 |" in refit_table(bare, "box_dimension", [(3, 12)])
    with pytest.raises(ValueError, match="does not record the fit range"):
        refit_table(bare, "box_dimension")
