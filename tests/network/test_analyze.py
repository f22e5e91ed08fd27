"""analyze_packing: every output variable, shapes, attributes, edge cases, the CLI and bad files."""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr

from granet.cli import main
from granet.io import GranetFileError, load_metrics, write_packing
from granet.network import analyze_packing, distance, threshold_graph
from granet.network.analyze import VARIABLES
from granet.network.synthetic import lattice_packing

REQUIRED = [
    "degree_distribution", "mean_degree", "geodesic_distance", "geodesic_distance_largest",
    "geodesic_distance_norm", "diameter", "diameter_largest", "diameter_norm", "node_fraction",
    "largest_cluster_fraction", "cluster_count", "cluster_size_distribution", "mean_cluster_size",
    "mean_cluster_size_weighted", "cluster_exponent", "cluster_exponent_err",
    "cluster_exponent_smin", "cluster_exponent_smax", "triangles", "clustering", "transitivity",
    "mass_dimension", "mass_dimension_err", "mass_profile", "mass_dimension_chemical",
    "mass_dimension_chemical_err", "box_count", "box_dimension", "box_dimension_err",
    "box_count_cbb", "box_dimension_cbb", "box_dimension_cbb_err", "weak_degree_distribution",
    "strong_degree_distribution", "weak_fraction", "strong_fraction",
]  # fmt: skip


@pytest.fixture(scope="module")
def metrics(packing_file):
    return analyze_packing(packing_file, [0.0, 0.5, 1.0, 1.5, 100.0])


def test_every_required_variable_with_metadata(metrics):
    for name in REQUIRED:
        assert name in metrics, name
    for name in metrics.data_vars:
        assert metrics[name].attrs["long_name"]
        assert "units" in metrics[name].attrs
    assert set(metrics.data_vars) == set(VARIABLES)
    assert metrics.sizes["k"] == 17
    assert metrics.sizes["s"] == metrics.attrs["n_bulk"] == 400
    np.testing.assert_array_equal(metrics["f"].values, [0.0, 0.5, 1.0, 1.5, 100.0])
    assert metrics["f"].dtype == np.float64
    assert metrics.attrs["source"] == "lattice-400.nc"
    assert metrics.attrs["packing_seed"] == 11
    assert metrics.attrs["mean_force"] > 0


def test_threshold_above_every_force_gives_empty_network(metrics):
    empty = metrics.sel(f=100.0)
    assert empty["node_fraction"] == 0 and empty["cluster_count"] == 0
    assert empty["triangles"] == 0 and empty["largest_cluster_fraction"] == 0
    assert np.all(empty["box_count"] == 0)
    for name in ("mean_degree", "geodesic_distance", "diameter", "mass_dimension", "clustering"):
        assert np.isnan(empty[name]), name


def test_metrics_match_the_threshold_graph(packing_file, metrics):
    for f in (0.0, 1.0):
        graph = threshold_graph(packing_file, f)
        row = metrics.sel(f=f)
        assert row["node_fraction"] * 400 == pytest.approx(graph.number_of_nodes())
        assert row["mean_degree"] == pytest.approx(
            2 * graph.number_of_edges() / graph.number_of_nodes()
        )


def test_write_read_round_trip_and_cli(packing_file, tmp_path):
    out = tmp_path / "metrics.nc"
    assert main(["analyze", str(packing_file), "-o", str(out), "--thresholds", "0:1:0.5"]) == 0
    ds = load_metrics(out)
    np.testing.assert_array_equal(ds["f"].values, [0.0, 0.5, 1.0])
    direct = analyze_packing(packing_file, [0.0, 0.5, 1.0])
    xr.testing.assert_identical(ds.drop_attrs(), direct.drop_attrs())
    assert ds.attrs["option_threads"] == 1
    threaded = tmp_path / "threaded.nc"
    assert main(["analyze", str(packing_file), "-o", str(threaded), "--thresholds", "0:1:0.5",
                 "--threads", "2"]) == 0  # fmt: skip
    assert load_metrics(threaded).attrs["option_threads"] == 2


def test_deterministic(packing_file):
    first = analyze_packing(packing_file, [0.0, 0.8])
    second = analyze_packing(packing_file, [0.0, 0.8])
    xr.testing.assert_identical(first, second)


@pytest.mark.parametrize("content", [None, b"", b"not a netcdf file at all"])
def test_bad_files_name_the_file(tmp_path, content, capsys):
    path = tmp_path / "bad.nc"
    if content is not None:
        path.write_bytes(content)
    with pytest.raises(GranetFileError, match="bad.nc"):
        analyze_packing(path, [0.0])
    assert main(["analyze", str(path), "-o", str(tmp_path / "m.nc")]) == 2
    assert "bad.nc" in capsys.readouterr().err
    assert not (tmp_path / "m.nc").exists()


def test_truncated_and_wrong_kind(tmp_path, packing_file):
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(packing_file.read_bytes()[:2000])
    with pytest.raises(GranetFileError, match="truncated.nc"):
        analyze_packing(truncated, [0.0])
    metrics_file = tmp_path / "metrics.nc"
    assert main(["analyze", str(packing_file), "-o", str(metrics_file), "--thresholds", "0"]) == 0
    with pytest.raises(GranetFileError, match="expected a granet-packing"):
        analyze_packing(metrics_file, [0.0])


def test_bad_thresholds(packing_file):
    for bad in ([-0.1], [np.nan], [0.5, 0.5], []):
        with pytest.raises(ValueError):
            analyze_packing(packing_file, bad)
    with pytest.raises(TypeError, match="unknown analysis option"):
        analyze_packing(packing_file, [0.0], box_size=3)


def test_packing_without_bulk_contacts(tmp_path):
    ds = lattice_packing(30, seed=0)
    wall = ds["wall"].values
    keep = (wall[ds["contact_i"].values] == 1) | (wall[ds["contact_j"].values] == 1)
    path = tmp_path / "no-bulk.nc"
    write_packing(ds.isel(contact=np.flatnonzero(keep)), path)
    with pytest.raises(ValueError, match="no bulk-bulk contact"):
        analyze_packing(path, [0.0])


def test_threshold_parser():
    from granet.cli.analyze import parse_threshold_list

    grid = parse_threshold_list("0:3:0.05")
    assert grid.size == 61 and grid[0] == 0.0 and grid[-1] == 3.0
    assert grid[7] == 0.35 and np.all(np.diff(grid) > 0)
    np.testing.assert_array_equal(parse_threshold_list("0,0.5, 1"), [0.0, 0.5, 1.0])
    np.testing.assert_array_equal(parse_threshold_list("1:1:0.1"), [1.0])
    for bad in ("", "0:3", "0:3:0", "3:0:0.1", "a,b", "0:x:1"):
        with pytest.raises(ValueError, match="thresholds"):
            parse_threshold_list(bad)


def test_threads_give_identical_results(packing_file):
    one = analyze_packing(packing_file, [0.0, 0.4, 0.9, 2.0], threads=1)
    two = analyze_packing(packing_file, [0.0, 0.4, 0.9, 2.0], threads=2)
    xr.testing.assert_identical(one.drop_attrs(), two.drop_attrs())


def test_repeated_networks_share_results(packing_file):
    # thresholds between the same two forces give the same network and the same numbers
    metrics = analyze_packing(packing_file, [50.0, 60.0, 0.0])
    a, b = metrics.sel(f=50.0), metrics.sel(f=60.0)
    xr.testing.assert_identical(a.drop_vars("f"), b.drop_vars("f"))
    assert metrics.sel(f=0.0)["node_count"] > 0


def test_distance_table_and_bounded_searches_give_identical_metrics(packing_files, monkeypatch):
    # networks up to TABLE_MAX_VERTICES read distances from a table, larger ones run bounded BFS
    thresholds = [0.0, 0.3, 0.8, 1.4]
    with_table = analyze_packing(packing_files[2], thresholds, cbb_trials=2)
    monkeypatch.setattr(distance, "TABLE_MAX_VERTICES", 0)
    without = analyze_packing(packing_files[2], thresholds, cbb_trials=2)
    xr.testing.assert_identical(with_table, without)
