"""Estimator variants: minimal coverings over orders, plateau fit range, Euclidean box
counting, all-centre mass profile, interior degrees, weak-contact fraction."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from granet.network import analyze_packing
from granet.network.clusters import connected_components
from granet.network.degree import interior_degree
from granet.network.distance import distance_table
from granet.network.fractal import (
    CellList,
    boundary_distance,
    box_counts_cbb,
    box_counts_cbb_trials,
    box_counts_greedy,
    box_counts_greedy_orders,
    box_dimension_plateau,
    euclidean_mass_profile,
    greedy_node_order,
    grid_box_counts,
    grid_box_dimension,
    local_slopes,
    plateau_range,
)
from granet.network.graph import bulk_contacts, csr_from_networkx

from .graphs import random_graphs

SIZES = np.array([1, 2, 3, 4, 5, 6, 8, 10, 13], dtype=np.int64)


# ---- Euclidean box counting -------------------------------------------------------------


def filled_square(side: float, spacing: float) -> np.ndarray:
    ticks = np.arange(0.0, side, spacing)
    x, y = np.meshgrid(ticks, ticks)
    return np.column_stack([x.ravel(), y.ravel()])


def sierpinski_carpet(level: int) -> np.ndarray:
    """Centres of the unit cells kept in the level-``level`` carpet (side 3^level)."""
    m = 3**level
    i, j = np.meshgrid(np.arange(m), np.arange(m))
    keep = np.ones_like(i, dtype=bool)
    a, b = i.copy(), j.copy()
    for _ in range(level):
        keep &= ~((a % 3 == 1) & (b % 3 == 1))
        a //= 3
        b //= 3
    return np.column_stack([i[keep] + 0.5, j[keep] + 0.5]).astype(np.float64)


def test_grid_boxes_of_a_filled_square_give_two():
    points = filled_square(64.0, 0.25)
    sides = np.array([2.0, 4.0, 8.0, 16.0])
    counts = grid_box_counts(points, sides)
    # sides dividing the square: exactly (64 / eps)^2 boxes
    np.testing.assert_array_equal(counts, (64 / sides) ** 2)
    assert grid_box_dimension(sides, counts).exponent == pytest.approx(2.0, abs=1e-12)
    # default sides 2 .. 16 (not all dividing 64): ceil(64/eps)^2 boxes at best, within 3%
    assert np.isnan(grid_box_dimension(sides, np.zeros(4)).exponent)  # no points: no fit
    default = grid_box_dimension(*_default(points))
    assert default.exponent == pytest.approx(2.0, abs=0.05)


def _default(points):
    from granet.network.fractal import DEFAULT_GRID_SIDES

    return DEFAULT_GRID_SIDES, grid_box_counts(points, DEFAULT_GRID_SIDES)


def test_grid_boxes_of_a_line_give_one():
    ticks = np.arange(0.0, 128.0, 0.1)
    points = np.column_stack([ticks, np.full_like(ticks, 3.3)])
    sides = np.array([2.0, 4.0, 8.0, 16.0])
    counts = grid_box_counts(points, sides)
    np.testing.assert_array_equal(counts, 128 / sides)
    assert grid_box_dimension(sides, counts).exponent == pytest.approx(1.0, abs=1e-12)
    # a diagonal line with the default sides
    diagonal = np.column_stack([ticks, 0.5 * ticks])
    assert grid_box_dimension(*_default(diagonal)).exponent == pytest.approx(1.0, abs=0.05)


def test_grid_boxes_of_a_sierpinski_carpet_give_ln8_over_ln3():
    points = sierpinski_carpet(5)
    sides = np.array([3.0, 9.0, 27.0, 81.0])
    counts = grid_box_counts(points, sides, offsets=1)
    np.testing.assert_array_equal(counts, 8 ** (5 - np.arange(1, 5)))
    fit = grid_box_dimension(sides, counts)
    assert fit.exponent == pytest.approx(math.log(8) / math.log(3), abs=1e-12)
    # other offsets can only lower the counts; the dimension stays that of the carpet
    shifted = grid_box_counts(points, sides, offsets=3)
    assert np.all(shifted <= counts)
    assert grid_box_dimension(sides, shifted).exponent == pytest.approx(1.8928, abs=0.05)


def test_grid_box_counts_against_brute_force():
    rng = np.random.default_rng(4)
    points = rng.random((300, 2)) * 20
    sides = np.array([1.5, 3.0, 7.0])
    counts = grid_box_counts(points, sides, offsets=3)
    low = points.min(axis=0)
    for side, count in zip(sides, counts, strict=True):
        best = min(
            len({tuple(c) for c in np.floor((points - low + side * np.array([a, b]) / 3) / side)})
            for a in range(3)
            for b in range(3)
        )
        assert count == best
    with pytest.raises(ValueError, match="increasing"):
        grid_box_counts(points, [3.0, 2.0])


# ---- plateau fit range ------------------------------------------------------------------


def test_local_slopes_and_plateau_of_a_kinked_law():
    x = np.arange(2.0, 21.0)
    # slope -1.2 up to x = 6, then -1.8 (continuous): the long straight part is the plateau
    y = np.where(x <= 6, 1e4 * x**-1.2, 1e4 * 6**0.6 * x**-1.8)
    slopes = local_slopes(x, y)
    assert np.isnan(slopes[0]) and np.isnan(slopes[-1])
    np.testing.assert_allclose(slopes[x >= 8][:-1], -1.8, atol=1e-12)
    i, j = plateau_range(x, y, band=0.05)
    assert x[i] == 6 and x[j] == 20  # the kink point itself joins the straight run
    fit = box_dimension_plateau(x, y, band=0.05, min_boxes=1)
    assert fit.exponent == pytest.approx(1.8, abs=1e-12)
    assert (fit.x_min, fit.x_max) == (6.0, 20.0)
    # a pure power law: the whole range
    assert plateau_range(x, x**-1.5, band=0.01) == (0, x.size - 1)
    # few boxes are left out; too few points give no fit
    assert np.isnan(box_dimension_plateau(x, y, min_boxes=10**6).exponent)


# ---- coverings over several orders ------------------------------------------------------


def _two_cluster_cases():
    cases = []
    for graph in random_graphs(6):
        csr, _ = csr_from_networkx(graph)
        clusters = connected_components(csr)
        if clusters.count < 2:
            continue
        cases.append((csr, clusters.label == clusters.largest))
    assert len(cases) >= 2
    return cases


def test_greedy_orders_and_the_largest_cluster_alone():
    for csr, largest in _two_cluster_cases():
        table = distance_table(csr, int(SIZES[-1]) - 1)
        counts, sub = box_counts_greedy_orders(csr, SIZES, range(3, 7), table, largest)
        for row, seed in enumerate(range(3, 7)):
            order = greedy_node_order(csr, seed)
            np.testing.assert_array_equal(counts[row], box_counts_greedy(csr, SIZES, order=order))
            # the covering of the largest cluster alone, in the same relative order
            alone = order[largest[order]]
            np.testing.assert_array_equal(sub[row], box_counts_greedy(csr, SIZES, order=alone))
        counts_bfs, sub_bfs = box_counts_greedy_orders(csr, SIZES, range(3, 7), None, largest)
        np.testing.assert_array_equal(counts_bfs, counts)
        np.testing.assert_array_equal(sub_bfs, sub)


def test_cbb_trials_split_over_clusters():
    for csr, largest in _two_cluster_cases():
        counts, sub = box_counts_cbb_trials(csr, SIZES, range(2, 5), None, largest)
        _, rest = box_counts_cbb_trials(csr, SIZES, range(2, 5), None, ~largest)
        np.testing.assert_array_equal(sub + rest, counts)
        for row, seed in enumerate(range(2, 5)):
            np.testing.assert_array_equal(counts[row], box_counts_cbb(csr, SIZES, seed=seed))
        # the boxes of the largest cluster: at least its nodes / (nodes a box of l_B = 1 holds)
        assert np.all(sub[:, 0] == np.count_nonzero(largest & csr.node_mask))
    with pytest.raises(ValueError, match="mask"):
        box_counts_cbb_trials(csr, SIZES, [0], None, largest[:-1])


# ---- mass profile with every node a centre ----------------------------------------------


GAUSS_NODES, GAUSS_WEIGHTS = np.polynomial.legendre.leggauss(2000)


def clipped_disc_area(centre, radius, low, high):
    """Area of the disc ∩ the square [low, high]^2, by Gauss–Legendre over its chords."""
    nodes, weights = GAUSS_NODES, GAUSS_WEIGHTS
    y0 = max(centre[1] - radius, low)
    y1 = min(centre[1] + radius, high)
    if y1 <= y0:
        return 0.0
    y = 0.5 * (y1 - y0) * nodes + 0.5 * (y1 + y0)
    half = np.sqrt(np.maximum(radius**2 - (y - centre[1]) ** 2, 0.0))
    chord = np.clip(np.minimum(centre[0] + half, high) - np.maximum(centre[0] - half, low), 0, None)
    return 0.5 * (y1 - y0) * float(np.dot(weights, chord))


def test_all_centre_mass_profile_on_a_lattice_matches_the_wall_cut_disc():
    m = 30
    i, j = np.meshgrid(np.arange(m), np.arange(m))
    position = np.column_stack([i.ravel(), j.ravel()]).astype(np.float64)
    label = np.zeros(m * m, dtype=np.int64)
    radii = np.array([2.0, 3.5, 5.0, 8.0, 12.0, 16.0])
    mass, mass_all, centres = euclidean_mass_profile(
        CellList(position, 2.0), label, np.full(m * m, np.inf), radii
    )
    np.testing.assert_array_equal(centres, m * m)
    np.testing.assert_array_equal(mass, mass_all)  # one cluster
    # each lattice point owns the unit cell around it; the cells tile [-1/2, m - 1/2]^2 and a
    # point within R has its cell inside the disc of radius R + sqrt(2)/2 and vice versa, so the
    # count lies between the mean clipped areas at R -+ sqrt(2)/2 (density 1)
    half_diagonal = math.sqrt(2) / 2
    for radius, value in zip(radii, mass, strict=True):

        def mean_area(r):
            return np.mean([clipped_disc_area(c, r, -0.5, m - 0.5) for c in position])

        exact = np.mean([np.count_nonzero(np.hypot(*(position - c).T) <= radius) for c in position])
        assert value == pytest.approx(exact, rel=1e-12)
        assert mean_area(radius - half_diagonal) <= value <= mean_area(radius + half_diagonal)
        # the walls cut the discs: from R = 8 d on, even the upper bound lies below the full disc
        if radius >= 8:
            assert mean_area(radius + half_diagonal) < math.pi * radius**2


# ---- interior degrees and weak contacts -------------------------------------------------


def test_interior_degree_against_networkx(packing_file):
    contacts = bulk_contacts(packing_file)
    boundary = boundary_distance(contacts.position, contacts.wall_position)
    interior = boundary > 2.0
    assert 0 < np.count_nonzero(interior) < contacts.n_bulk
    for f in (0.0, 0.7, 1.3):
        csr = contacts.network(f)
        keep = contacts.edge_mask(f)
        graph = nx.Graph()
        graph.add_edges_from(zip(contacts.first[keep], contacts.second[keep], strict=True))
        degrees = [d for v, d in graph.degree() if interior[v]]
        result = interior_degree(csr, interior, 16)
        assert result.n_nodes == len(degrees)
        assert result.mean_degree == pytest.approx(np.mean(degrees), rel=1e-12)
        expected = np.bincount(degrees, minlength=17) / len(degrees)
        np.testing.assert_allclose(result.degree_distribution, expected, rtol=1e-12)
    empty = interior_degree(contacts.network(0.0), np.zeros(contacts.n_bulk, bool), 16)
    assert empty.n_nodes == 0 and np.isnan(empty.mean_degree)


def test_analyze_packing_new_variables(packing_file):
    ds = analyze_packing(packing_file, [0.0, 0.5, 1.0, 2.0])
    contacts = bulk_contacts(packing_file)
    weak = np.count_nonzero(contacts.normal_force <= contacts.mean_force)
    assert float(ds.weak_contact_fraction) == weak / contacts.normal_force.size
    assert np.all(ds.box_count_min <= ds.box_count)
    assert np.all(ds.box_count_min <= ds.box_count_cbb)
    assert np.all(ds.box_count_largest <= ds.box_count_min)
    boundary = boundary_distance(contacts.position, contacts.wall_position)
    for f in ds.f.values:
        csr = contacts.network(f)
        interior = interior_degree(csr, boundary > 2.0, 16)
        assert int(ds.node_count_interior.sel(f=f)) == interior.n_nodes
        position = contacts.position[csr.node_mask]
        np.testing.assert_array_equal(
            ds.box_count_euclidean.sel(f=f), grid_box_counts(position, ds.eps.values)
        )
    # d_M with every node a centre: the walls cut the discs, so it lies below the excluded one
    assert float(ds.mass_dimension_all_centres.sel(f=0)) < float(ds.mass_dimension.sel(f=0))
    low, high = ds.box_dimension_min_fit_low.values, ds.box_dimension_min_fit_high.values
    fitted = np.isfinite(ds.box_dimension_min.values)
    assert np.all(low[fitted] < high[fitted])
    with pytest.raises(ValueError, match="greedy_orders"):
        analyze_packing(packing_file, [0.0], greedy_orders=0)
