"""The run comparison of the Slurm proof: it must see every real difference and only those."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from .slurm_compare import compare_datasets, compare_runs, is_wall_clock_name, main


def make_dataset() -> xr.Dataset:
    """A small dataset shaped like the study's: float, int and string variables, NaN holes."""
    rng = np.random.default_rng(7)
    mean_degree = rng.uniform(2.0, 4.0, size=(2, 3))
    mean_degree[1, 2] = np.nan
    return xr.Dataset(
        {
            "mean_degree": (("seed", "f"), mean_degree, {"units": "1"}),
            "cluster_count": (("seed", "f"), rng.integers(1, 9, size=(2, 3)).astype(np.int32)),
            "wall_pressure": (("seed",), rng.uniform(90, 110, size=2)),
            "elapsed_seconds": (("seed",), rng.uniform(1, 5, size=2)),
        },
        coords={"seed": [0, 1], "f": [0.0, 0.5, 1.0], "sample": ("seed", ["A", "A"])},
        attrs={"config": "seeds: 2\n", "created": "2026-12-13T10:00:00", "git_commit": "abc"},
    )


@pytest.mark.parametrize(
    ("name", "expected"),
    [
        ("created", True),
        ("elapsed_seconds", True),
        ("wall_time", True),
        ("wallClockTime", True),
        ("hostname", True),
        ("cpu_time_s", True),
        ("wall_pressure", False),
        ("packing_wall_speed", False),
        ("time_step", False),
        ("mean_degree", False),
        ("config", False),
    ],
)
def test_wall_clock_names_are_told_from_physics(name, expected):
    assert is_wall_clock_name(name) is expected


def test_identical_datasets_and_wall_clock_changes_give_no_difference():
    first, second = make_dataset(), make_dataset()
    second.attrs["created"] = "2027-01-01T00:00:00"
    second["elapsed_seconds"] = second["elapsed_seconds"] + 3.0
    assert compare_datasets(first, second) == []


def test_one_ulp_in_one_value_is_a_difference():
    first, second = make_dataset(), make_dataset()
    values = second["mean_degree"].values.copy()
    values[0, 1] = np.nextafter(values[0, 1], np.inf)
    second["mean_degree"] = (("seed", "f"), values, first["mean_degree"].attrs)
    assert compare_datasets(first, second) == ["variable 'mean_degree': 1 of 6 values differ"]


def test_nan_against_a_number_is_a_difference():
    first, second = make_dataset(), make_dataset()
    values = second["mean_degree"].values.copy()
    values[1, 2] = 3.0
    second["mean_degree"] = (("seed", "f"), values, first["mean_degree"].attrs)
    assert compare_datasets(first, second) == ["variable 'mean_degree': 1 of 6 values differ"]


def test_physics_attribute_missing_variable_and_dtype_are_differences():
    first, second = make_dataset(), make_dataset()
    second.attrs["git_commit"] = "def"
    second["mean_degree"].attrs["units"] = "grains"
    second = second.drop_vars("wall_pressure")
    second["cluster_count"] = second["cluster_count"].astype(np.int64)
    differences = compare_datasets(first, second)
    assert "variable 'wall_pressure' missing in the second run" in differences
    assert "variable 'cluster_count': dtype int32 != int64" in differences
    assert any("attribute 'units' differs" in line for line in differences)
    assert any("dataset: attribute 'git_commit' differs" in line for line in differences)
    assert len(differences) == 4


def test_string_coordinate_change_is_a_difference():
    first, second = make_dataset(), make_dataset()
    second = second.assign_coords(sample=("seed", ["A", "E"]))
    assert compare_datasets(first, second) == ["variable 'sample': 1 of 2 values differ"]


def write_run(directory, dataset: xr.Dataset, extra_files=()):
    (directory / "results" / "logs").mkdir(parents=True)
    (directory / "results" / "benchmarks").mkdir()
    dataset.to_netcdf(directory / "results" / "dataset.nc")
    # logs and benchmark timings differ between runs and are not results
    (directory / "results" / "logs" / "gather.log").write_text(str(directory))
    (directory / "results" / "benchmarks" / "gather.tsv").write_text(str(directory))
    for name in extra_files:
        (directory / name).parent.mkdir(parents=True, exist_ok=True)
        (directory / name).write_text("figure")


def test_runs_with_equal_outputs_pass_and_a_missing_file_fails(tmp_path, capsys):
    write_run(tmp_path / "cluster", make_dataset(), ["results/figures/fig01.png"])
    write_run(tmp_path / "local", make_dataset(), ["results/figures/fig01.png"])
    assert compare_runs(tmp_path / "cluster", tmp_path / "local", "results/dataset.nc") == []
    assert main([str(tmp_path / "cluster"), str(tmp_path / "local")]) == 0
    assert "equal: 1 netCDF file(s) compared" in capsys.readouterr().out

    (tmp_path / "local" / "results" / "figures" / "fig01.png").unlink()
    assert compare_runs(tmp_path / "cluster", tmp_path / "local", "results/dataset.nc") == [
        "file results/figures/fig01.png missing in the second run"
    ]
    assert main([str(tmp_path / "cluster"), str(tmp_path / "local")]) == 1


def test_runs_with_different_datasets_or_no_dataset_fail(tmp_path):
    changed = make_dataset()
    changed["wall_pressure"] = changed["wall_pressure"] * 1.5
    write_run(tmp_path / "cluster", make_dataset())
    write_run(tmp_path / "local", changed)
    assert compare_runs(tmp_path / "cluster", tmp_path / "local", "results/dataset.nc") == [
        "results/dataset.nc: variable 'wall_pressure': 2 of 2 values differ"
    ]
    differences = compare_runs(tmp_path / "cluster", tmp_path / "local", "results/other.nc")
    assert differences[0] == "the dataset results/other.nc was not written by both runs"
