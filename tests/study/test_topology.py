"""Diagram distances between samples, the permutation test, and the diagrams through gather."""

from __future__ import annotations

import gudhi
import numpy as np
import pytest
import xarray as xr

from granet.figures import figure_topology, save_figure
from granet.network import analyze_packing, bulk_contacts, force_diagram
from granet.network.synthetic import lattice_packing
from granet.study.blocks import block_from_metrics, pad_pairs, write_block
from granet.study.dataset import gather, open_dataset, write_dataset
from granet.study.topology import (
    METRICS,
    block_diagrams,
    dataset_diagrams,
    diagram_distance_matrix,
    diagram_distances,
    pair_distances,
    permutation_p_value,
    write_pair_distances,
)


@pytest.mark.parametrize("metric", METRICS)
def test_distance_of_identical_diagrams_is_zero(metric):
    diagram = np.array([[3.0, 1.0], [2.5, 0.0], [1.2, 1.1]])
    matrix = diagram_distance_matrix([diagram, diagram.copy()], metric)
    # GUDHI's bottleneck distance is exact up to an additive error of the smallest normal double
    assert 0.0 <= matrix[0, 1] <= np.finfo(np.float64).tiny and matrix[1, 0] == matrix[0, 1]


@pytest.mark.parametrize("metric", METRICS)
def test_distance_of_a_shifted_point(metric):
    # (3, 1) against (3.5, 1): moving the point costs 0.5 (L-infinity), sending both to the
    # diagonal costs (3 - 1) / 2 = 1 and (3.5 - 1) / 2 = 1.25
    matrix = diagram_distance_matrix([np.array([[3.0, 1.0]]), np.array([[3.5, 1.0]])], metric)
    assert matrix[0, 1] == pytest.approx(0.5, rel=1e-2 if metric == "wasserstein_1" else 1e-12)
    # against an empty diagram: the point goes to the diagonal, (3 - 1) / 2
    empty = diagram_distance_matrix([np.array([[3.0, 1.0]]), np.zeros((0, 2))], metric)
    assert empty[0, 1] == pytest.approx(1.0, rel=1e-2 if metric == "wasserstein_1" else 1e-12)


def test_bottleneck_matches_gudhi_on_sublevel_pairs():
    rng = np.random.default_rng(4)
    death = rng.uniform(0, 1, size=(2, 30))
    birth = death + rng.exponential(0.5, size=(2, 30))
    a, b = (np.column_stack([birth[i], death[i]]) for i in range(2))
    matrix = diagram_distance_matrix([a, b], "bottleneck")
    # exact: GUDHI's exact mode, bit for bit
    assert matrix[0, 1] == gudhi.bottleneck_distance(-a, -b, 0)


def _points_matrix(points):
    return np.abs(points[:, np.newaxis] - points[np.newaxis, :])


def test_permutation_test_separates_different_groups_and_not_one_group():
    rng = np.random.default_rng(1)
    different = np.concatenate([rng.normal(0, 1, 10), rng.normal(6, 1, 10)])
    p = permutation_p_value(_points_matrix(different), np.arange(10), np.arange(10, 20))
    assert p < 0.001
    same = rng.normal(0, 1, 20)
    p_same = permutation_p_value(_points_matrix(same), np.arange(10), np.arange(10, 20))
    assert p_same > 0.05
    # fixed rng seed: the same p again
    assert p_same == permutation_p_value(_points_matrix(same), np.arange(10), np.arange(10, 20))


def test_permutation_test_needs_two_per_group():
    with pytest.raises(ValueError, match="two packings"):
        permutation_p_value(np.zeros((3, 3)), np.array([0]), np.array([1, 2]))


def _metrics(n, seed, mean_degree):
    packing = lattice_packing(n, seed=seed, mean_degree=mean_degree)
    # the per-packing quantities a block requires (the lattice packing has no DEM history)
    packing.attrs.update(packing_fraction=0.8, wall_pressure=1.0)
    return analyze_packing(packing, [0.0, 1.0]), force_diagram(bulk_contacts(packing))


@pytest.fixture(scope="module")
def study_blocks(tmp_path_factory):
    """Metric blocks of a two-sample study: lattice packings of two mean degrees; the block
    paths by (sample, N) and the diagrams."""
    folder = tmp_path_factory.mktemp("topology-blocks")
    paths, diagrams = {}, {}
    for sample, mean_degree, sizes in (("A", 3.8, (60, 90)), ("B", 5.4, (90,))):
        for n in sizes:
            pairs = [_metrics(n, seed, mean_degree) for seed in range(4)]
            diagrams[sample, n] = [d for _, d in pairs]
            block = block_from_metrics([m for m, _ in pairs], list(range(4)), sample, n)
            paths[sample, n] = write_block(block, folder / f"{sample}-{n}.nc")
    return paths, diagrams


@pytest.fixture(scope="module")
def study(study_blocks):
    """The study through gather, the distances computed by gather itself."""
    paths, diagrams = study_blocks
    return gather(list(paths.values())), diagrams


def test_gather_carries_nan_padded_diagrams(study, tmp_path):
    ds, diagrams = study
    assert ds["diagram_birth"].dims == ("sample", "N", "seed", "pair")
    assert "diagram_birth_mean" not in ds and "betti_1_mean" in ds
    longest = max(d.birth.size for ds_ in diagrams.values() for d in ds_)
    assert ds.sizes["pair"] == longest
    for (sample, n), per_seed in diagrams.items():
        for seed, diagram in enumerate(per_seed):
            at = {"sample": sample, "N": n, "seed": seed}
            birth = ds["diagram_birth"].sel(at).values
            size = diagram.birth.size
            np.testing.assert_array_equal(birth[:size], diagram.birth)
            np.testing.assert_array_equal(ds["diagram_death"].sel(at).values[:size], diagram.death)
            np.testing.assert_array_equal(
                ds["diagram_homology"].sel(at).values[:size], diagram.homology
            )
            assert np.isnan(birth[size:]).all()
    assert np.isnan(ds["diagram_birth"].sel(sample="B", N=60)).all()  # not run
    path = write_dataset(ds, tmp_path / "dataset.nc")
    back = open_dataset(path)
    np.testing.assert_array_equal(back["diagram_birth"].values, ds["diagram_birth"].values)
    np.testing.assert_array_equal(back["diagram_distance"].values, ds["diagram_distance"].values)


def test_gather_distances_are_seed_pair_means_at_the_largest_n(study):
    ds, diagrams = study
    distance = ds["diagram_distance"]
    assert distance.dims == ("sample", "sample_other", "homology", "metric")
    assert ds["diagram_distance_N"].values.tolist() == [90, 90]
    for k in (0, 1):
        a = [d.pairs(k) for d in diagrams["A", 90]]
        b = [d.pairs(k) for d in diagrams["B", 90]]
        matrix = diagram_distance_matrix(a + b, "bottleneck")
        between = matrix[:4, 4:].mean()
        within = matrix[:4, :4].sum() / 12
        at = {"homology": k, "metric": "bottleneck"}
        assert distance.sel(sample="A", sample_other="B", **at) == pytest.approx(between, 1e-12)
        assert distance.sel(sample="B", sample_other="A", **at) == pytest.approx(between, 1e-12)
        assert distance.sel(sample="A", sample_other="A", **at) == pytest.approx(within, 1e-12)
    p = ds["diagram_distance_p_value"]
    assert np.isnan(p.sel(sample="A", sample_other="A")).all()
    for k in (0, 1):
        for metric in METRICS:
            pairs = [d.pairs(k) for d in diagrams["A", 90] + diagrams["B", 90]]
            matrix = diagram_distance_matrix(pairs, metric)
            expected = permutation_p_value(matrix, np.arange(4), np.arange(4, 8))
            at = {"homology": k, "metric": metric}
            assert p.sel(sample="A", sample_other="B", **at) == expected
            assert p.sel(sample="B", sample_other="A", **at) == expected
    # more contacts per grain, more filled loops: W1 tells the beta_1 diagrams apart (four
    # packings against four: the smallest p is 2 / C(8, 4) = 1/35, the split and its mirror)
    assert p.sel(sample="A", sample_other="B", homology=1, metric="wasserstein_1") < 0.1


def test_figure_topology_draws_betti_curves_and_distance_matrices(study, tmp_path):
    ds, _ = study
    figure = figure_topology(ds, reference_sample="A")
    curves, _, _, heat_1 = figure.axes[:4]  # (a)-(d); the two colour bars follow
    assert len(curves.lines) >= 2
    np.testing.assert_array_equal(
        heat_1.images[0].get_array(),
        ds["diagram_distance"].sel(homology=1, metric="wasserstein_1").values,
    )
    assert save_figure(figure, tmp_path / "topology.png", 60).read_bytes()[:4] == b"\x89PNG"
    with pytest.raises(ValueError, match="diagram_distance"):
        figure_topology(ds.drop_vars("diagram_distance"))


def test_pad_pairs_leaves_datasets_without_pairs():
    plain = xr.Dataset({"x": ("f", [1.0, 2.0])})
    assert pad_pairs([plain])[0] is plain
    short = xr.Dataset({"b": ("pair", [1.0])}, coords={"pair": [0]})
    long = xr.Dataset({"b": ("pair", [1.0, 2.0, 3.0])}, coords={"pair": [0, 1, 2]})
    padded = pad_pairs([short, long])
    np.testing.assert_array_equal(padded[0]["b"].values, [1.0, np.nan, np.nan])


def test_no_diagrams_no_distances():
    assert len(diagram_distances(xr.Dataset({"x": ("f", [1.0])})).data_vars) == 0


@pytest.mark.parametrize("metric", ["bottleneck", "wasserstein_1"])
def test_distance_matrix_is_the_same_with_several_processes(metric):
    rng = np.random.default_rng(5)
    diagrams = []
    for size in (3, 7, 1, 5, 4):
        birth = rng.uniform(1.0, 3.0, size)
        diagrams.append(np.column_stack([birth, birth - rng.uniform(0.1, 1.0, size)]))
    one = diagram_distance_matrix(diagrams, metric, workers=1)
    two = diagram_distance_matrix(diagrams, metric, workers=2)
    assert np.array_equal(one, two)
    assert np.array_equal(one, one.T) and np.all(one[np.triu_indices(5, 1)] > 0)


def _pair_files(paths, folder, at=None):
    """The workflow's distance files of every pair of samples, from their blocks at the largest
    N (or at ``at[sample]``)."""
    at = at or {"A": 90, "B": 90}
    diagrams = {sample: block_diagrams([paths[sample, n]]) for sample, n in at.items()}
    files = []
    for first, second in (("A", "A"), ("A", "B"), ("B", "B")):
        other = None if first == second else diagrams[second]
        block = pair_distances(diagrams[first], other)
        files.append(write_pair_distances(block, folder / f"{first}-{second}.nc"))
    return files


def test_block_diagrams_are_the_dataset_s(study_blocks, study):
    paths, _ = study_blocks
    ds, _ = study
    for sample in ("A", "B"):
        from_blocks = block_diagrams([paths[sample, 90]])
        from_dataset = dataset_diagrams(ds, sample)
        assert (from_blocks.n, from_blocks.seeds) == (90, (0, 1, 2, 3))
        assert from_blocks.checksum == from_dataset.checksum


def test_gather_merges_the_pair_distances_into_the_same_dataset(study_blocks, study, tmp_path):
    paths, _ = study_blocks
    ds, _ = study
    merged = gather(list(paths.values()), distance_paths=_pair_files(paths, tmp_path))
    for name in ("diagram_distance", "diagram_distance_p_value", "diagram_distance_N"):
        np.testing.assert_array_equal(merged[name].values, ds[name].values)
        assert merged[name].attrs == ds[name].attrs


def test_gather_refuses_pair_distances_of_other_diagrams(study_blocks, tmp_path):
    paths, _ = study_blocks
    # A's distances made at N = 60, the dataset compares A at its largest N, 90
    stale = _pair_files(paths, tmp_path, at={"A": 60, "B": 90})
    with pytest.raises(ValueError, match="made of other diagrams of A"):
        gather(list(paths.values()), distance_paths=stale)
    (tmp_path / "fresh").mkdir()
    fresh = _pair_files(paths, tmp_path / "fresh")
    with pytest.raises(ValueError, match="no diagram distances between samples A and B"):
        gather(list(paths.values()), distance_paths=[fresh[0], fresh[2]])
