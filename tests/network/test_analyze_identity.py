"""analyze_packing gives, bit for bit, what the per-network code gave.

* Stored outputs (data/previous_metrics.json.gz) of the network code of commit 120348e, which
  computed every threshold network on its own, on the small synthetic packings of
  :mod:`identity_cases` (walled and periodic, repeated and empty networks, unsorted thresholds,
  other options): every variable equal, by the rule of :mod:`granet.reproducibility` (bit-exact,
  or to rounding for the fits on another machine); the rigidity variables, added since, are the
  only others.
* On DEM packings (samples A and E, 256 grains): the Euclidean mass profiles of all networks
  from one pass equal the per-network kernel, the table kernels of the box coverings equal the
  bounded-BFS ones, and one or two threads give the same dataset.
* The pure-Python plateau search and the single-value test of the power-law fit against the
  numpy expressions they replace.
"""

from __future__ import annotations

import gzip
import json
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granet.io import load_packing, write_packing
from granet.network import analyze_packing, distance
from granet.network.analyze import RIGIDITY_VARIABLES
from granet.network.clusters import _single_value, connected_components
from granet.network.fractal import (
    DEFAULT_RADII,
    CellList,
    boundary_distance,
    box_counts_cbb_trials,
    box_counts_greedy_orders,
    euclidean_mass_profile,
    euclidean_mass_profiles,
    local_slopes,
    plateau_range,
)
from granet.network.graph import bulk_contacts
from granet.network.synthetic import periodic_square_packing
from granet.reproducibility import compare_arrays

from .identity_cases import CASES

PREVIOUS = Path(__file__).parent / "data" / "previous_metrics.json.gz"
STUDY_LIKE = np.union1d(np.round(np.arange(0, 61, 3) * 0.05, 3), [0.7, 0.925, 1.05, 1.175, 1.6])
SIZES = np.array([1, 2, 3, 4, 5, 6, 8, 11, 15, 20, 25])


@pytest.fixture(scope="module")
def previous():
    with gzip.open(PREVIOUS, "rt", encoding="ascii") as stream:
        return json.load(stream)


@pytest.mark.parametrize("case", sorted(CASES))
def test_every_variable_equals_the_previous_code(case, previous):
    make, thresholds, options = CASES[case]
    metrics = analyze_packing(make(), thresholds, **options)
    stored = previous[case]
    # every stored variable, and beside them only those added since (the rigidity variables)
    assert set(stored) <= set(metrics.data_vars)
    assert set(metrics.data_vars) - set(stored) == set(RIGIDITY_VARIABLES)
    for name, entry in stored.items():
        expected = np.array(entry["values"], dtype=entry["dtype"]).reshape(entry["shape"])
        assert metrics[name].dtype == expected.dtype, name
        verdict = compare_arrays(name, metrics[name].values, expected)
        assert verdict.ok, f"{case}/{name}: {verdict.describe()}"


@pytest.fixture(scope="module")
def dem_packings(dem_packing_file, tmp_path_factory):
    """DEM packings of 256 grains: sample A (conftest) and sample E (circular cell)."""
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing

    path = tmp_path_factory.mktemp("dem-e") / "E-256-0.nc"
    write_packing(simulate_packing(sample_parameters("E"), 256, seed=0), path)
    return {"A": dem_packing_file, "E": path}


def _periodic_packing():
    return periodic_square_packing(16, 14, seed=4, bond_fraction=0.85)


@pytest.mark.parametrize("which", ["A", "E", "periodic"])
def test_one_pass_mass_profiles_equal_the_per_network_kernel(dem_packings, which):
    packing = _periodic_packing() if which == "periodic" else load_packing(dem_packings[which])
    contacts = bulk_contacts(packing)
    cells = CellList(contacts.position, 2.0, box=contacts.box)
    boundary = boundary_distance(contacts.position, contacts.wall_position, contacts.box)
    labels = np.stack([connected_components(contacts.network(f)).label for f in STUDY_LIKE])
    every_centre = np.full(contacts.n_bulk, np.inf)
    for chunks in (1, 3):
        profiles = euclidean_mass_profiles(cells, labels, boundary, DEFAULT_RADII, chunks)
        for label, got in zip(labels, profiles, strict=True):
            same, every, centres = euclidean_mass_profile(cells, label, boundary, DEFAULT_RADII)
            all_centres, _, centres_all = euclidean_mass_profile(
                cells, label, every_centre, DEFAULT_RADII
            )
            expected = (same, every, centres, all_centres, centres_all)
            for mine, theirs in zip(got, expected, strict=True):
                assert mine.dtype == theirs.dtype
                np.testing.assert_array_equal(mine, theirs)


def test_mass_profiles_refuse_networks_that_are_not_nested(dem_packings):
    contacts = bulk_contacts(dem_packings["A"])
    cells = CellList(contacts.position, 2.0)
    boundary = boundary_distance(contacts.position, contacts.wall_position)
    labels = np.stack([connected_components(contacts.network(f)).label for f in (1.0, 0.0)])
    with pytest.raises(ValueError, match="nested"):
        euclidean_mass_profiles(cells, labels, boundary)


@pytest.mark.parametrize("which", ["A", "E"])
def test_table_coverings_equal_the_bounded_searches_on_dem_networks(dem_packings, which):
    contacts = bulk_contacts(dem_packings[which])
    for f in (0.0, 0.6, 1.1, 1.5):
        graph = contacts.network(f)
        clusters = connected_components(graph)
        largest = clusters.label == clusters.largest
        table = distance.distance_table(graph, int(SIZES[-1]) - 1)
        for subset in (None, largest):
            np.testing.assert_array_equal(
                box_counts_cbb_trials(graph, SIZES, range(3), table, subset),
                box_counts_cbb_trials(graph, SIZES, range(3), None, subset),
            )
            np.testing.assert_array_equal(
                box_counts_greedy_orders(graph, SIZES, range(2), table, subset),
                box_counts_greedy_orders(graph, SIZES, range(2), None, subset),
            )


@pytest.mark.parametrize("which", ["A", "E"])
def test_dem_analysis_is_the_same_by_table_bounded_searches_and_threads(
    dem_packings, which, monkeypatch
):
    thresholds = [1.3, 0.0, 0.45, 0.9, 1.0, 2.4]
    one = analyze_packing(dem_packings[which], thresholds)
    two = analyze_packing(dem_packings[which], thresholds, threads=2)
    xr.testing.assert_identical(one.drop_attrs(), two.drop_attrs())
    monkeypatch.setattr(distance, "TABLE_MAX_VERTICES", 0)
    xr.testing.assert_identical(one, analyze_packing(dem_packings[which], thresholds))


def _plateau_with_numpy(x, y, band, min_points=4):
    """plateau_range as the numpy expression it was, for the comparison."""
    slopes = local_slopes(x, y)
    n = x.size
    best = None
    for i in range(n):
        for j in range(i + min_points - 1, n):
            inner = slopes[i + 1 : j]
            if inner.size == 0 or not np.all(np.isfinite(inner)):
                break
            spread = float(inner.max() - inner.min())
            if spread > band:
                break
            key = (-(j - i), spread, i)
            if best is None or key < best[0]:
                best = (key, (i, j))
    return None if best is None else best[1]


def test_plateau_search_equals_the_numpy_expression():
    rng = np.random.default_rng(3)
    for _ in range(400):
        n = int(rng.integers(1, 16))
        x = np.sort(rng.choice(np.arange(1, 40), size=n, replace=False)).astype(np.float64)
        y = np.exp(-rng.uniform(0.5, 2.5) * np.log(x) + rng.normal(0, 0.2, n))
        if rng.random() < 0.2:
            y[rng.integers(n)] = 0.0  # a zero count: an infinite local slope
        for band in (0.05, 0.3, 2.0):
            for min_points in (1, 2, 3, 4, 6):
                with np.errstate(divide="ignore", invalid="ignore"):
                    assert plateau_range(x, y, band, min_points) == _plateau_with_numpy(
                        x, y, band, min_points
                    )


def test_single_value_test_is_that_of_np_unique():
    values = [1.0, 2.0, np.nan, np.inf, -np.inf, 0.0, -0.0]
    rng = np.random.default_rng(0)
    for _ in range(300):
        x = np.array(rng.choice(values, size=int(rng.integers(1, 5))))
        assert _single_value(x) == (np.unique(x).size < 2), x
