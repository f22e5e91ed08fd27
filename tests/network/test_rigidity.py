"""The pebble games against the rank of rigidity matrices, brute-force rigid clusters, known cases.

Generic frameworks (random bar lines) make the pebble game exact: Laman's theorem for the (2, 3)
bar–joint game, Tay's theorem for the (3, 3) body–bar game. Disc contacts are special positions
of body–bar frameworks, where the game can only count too few floppy modes.
"""

from __future__ import annotations

import numpy as np
import pytest
import xarray as xr
from hypothesis import given, settings
from hypothesis import strategies as st

from granet.interop.csv import read_csv_packing
from granet.io import packing_from_arrays
from granet.network.graph import bulk_contacts
from granet.network.rigidity import (
    RANK_MAX_GRAINS,
    SLIDING_TOLERANCE,
    contact_bonds,
    packing_rank_floppy_modes,
    rank_floppy_modes,
    rigid_clusters,
    rigid_clusters_edges,
    rigidity_matrix,
    rigidity_statistics,
    rigidity_sweep,
    rigidity_sweep_edges,
    sliding_contacts,
)

# ---------------------------------------------------------------------------------------------
# generic frameworks and their ranks


def bar_joint_rows(position, first, second):
    """Rows of bars between points (2 columns a vertex)."""
    n = position.shape[0]
    rows = np.zeros((len(first), 2 * n))
    for row, (i, j) in enumerate(zip(first, second, strict=True)):
        direction = position[j] - position[i]
        rows[row, 2 * i : 2 * i + 2] = -direction
        rows[row, 2 * j : 2 * j + 2] = direction
    return rows


def body_bar_rows(n, first, second, rng):
    """Rows of bars on random lines between bodies (x, y, θ columns a body, one common frame):
    the bar through point p along d gives d·(u_j - u_i) + (p × d)(θ_j - θ_i)."""
    rows = np.zeros((len(first), 3 * n))
    for row, (i, j) in enumerate(zip(first, second, strict=True)):
        point = rng.normal(size=2)
        direction = rng.normal(size=2)
        moment = point[0] * direction[1] - point[1] * direction[0]
        rows[row, 3 * i : 3 * i + 3] = [-direction[0], -direction[1], -moment]
        rows[row, 3 * j : 3 * j + 3] = [direction[0], direction[1], moment]
    return rows


def rank(matrix):
    return int(np.linalg.matrix_rank(matrix)) if matrix.shape[0] else 0


def bond_lists(first, second, bonds):
    """One (i, j) per bond: a contact with 2 bonds twice."""
    repeat = np.asarray(bonds)
    return np.repeat(first, repeat), np.repeat(second, repeat)


@st.composite
def networks(draw, max_vertices=10, max_edges=None):
    """(n, first, second, bonds, seed): a random simple graph with 1 or 2 bonds per edge."""
    n = draw(st.integers(2, max_vertices))
    pairs = [(i, j) for i in range(n) for j in range(i + 1, n)]
    chosen = draw(
        st.lists(
            st.sampled_from(range(len(pairs))),
            min_size=1,
            max_size=min(len(pairs), max_edges or 3 * n),
            unique=True,
        )
    )
    first = np.array([pairs[c][0] for c in chosen], dtype=np.int64)
    second = np.array([pairs[c][1] for c in chosen], dtype=np.int64)
    if draw(st.booleans()):  # i > j as often as i < j
        first, second = second, first
    bonds = np.array(draw(st.lists(st.integers(1, 2), min_size=first.size,
                                   max_size=first.size)), dtype=np.int64)  # fmt: skip
    return n, first, second, bonds, draw(st.integers(0, 2**32 - 1))


@st.composite
def clustered_networks(draw, max_vertices=10):
    """(n, first, second, bonds, seed): groups of about four grains, dense inside and sparsely
    linked, so that rigid clusters, hinges and floppy links all occur."""
    n = draw(st.integers(min(6, max_vertices), max_vertices))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    group = np.sort(rng.integers(0, n // 4 + 1, n))
    inside = draw(st.sampled_from([0.6, 0.8, 1.0]))
    between = draw(st.sampled_from([0.0, 0.03, 0.08, 0.2]))
    first, second = np.triu_indices(n, 1)
    chance = np.where(group[first] == group[second], inside, between)
    keep = rng.uniform(size=first.size) < chance
    keep[rng.integers(first.size)] = True
    first, second = first[keep], second[keep]
    sliding = draw(st.sampled_from([0.0, 0.2, 0.5]))
    bonds = np.where(rng.uniform(size=first.size) < sliding, 1, 2).astype(np.int64)
    return n, first.astype(np.int64), second.astype(np.int64), bonds, int(rng.integers(2**32))


def any_networks(max_vertices):
    return st.one_of(networks(max_vertices=max_vertices), clustered_networks(max_vertices))


@settings(max_examples=300, deadline=None)
@given(any_networks(12))
def test_bar_joint_game_is_the_generic_rank(case):
    n, first, second, _, seed = case
    rng = np.random.default_rng(seed)
    generic = max(rank(bar_joint_rows(rng.normal(size=(n, 2)), first, second)) for _ in range(2))
    result = rigid_clusters_edges(n, first, second, game="frictionless")
    assert result.independent_constraints == generic
    assert result.floppy_modes == 2 * n - generic
    assert result.redundant_constraints == first.size - generic


@settings(max_examples=300, deadline=None)
@given(any_networks(10))
def test_body_bar_game_is_the_generic_rank(case):
    n, first, second, bonds, seed = case
    rng = np.random.default_rng(seed)
    bar_first, bar_second = bond_lists(first, second, bonds)
    generic = max(rank(body_bar_rows(n, bar_first, bar_second, rng)) for _ in range(2))
    result = rigid_clusters_edges(n, first, second, bonds)
    assert result.independent_constraints == generic
    assert result.floppy_modes == 3 * n - generic
    assert result.bond_count == bonds.sum()


def expected_clusters_bar_joint(n, first, second, rng):
    """Per edge, the grains rigid with it: w joins edge uv when bars uw and vw add no rank."""
    position = rng.normal(size=(n, 2))
    base = bar_joint_rows(position, first, second)
    base_rank = rank(base)
    clusters = []
    for u, v in zip(first, second, strict=True):
        grains = {int(u), int(v)}
        for w in range(n):
            if w not in grains:
                extra = bar_joint_rows(position, [u, v], [w, w])
                if rank(np.vstack([base, extra])) == base_rank:
                    grains.add(w)
        clusters.append(grains)
    return clusters, base, base_rank


def expected_clusters_body_bar(n, first, second, bonds, rng):
    """Per contact, the grains rigid with both ends (None when its ends are not rigid together):
    two bodies are rigid together when 3 more bars between them add no rank."""
    bar_first, bar_second = bond_lists(first, second, bonds)
    base = body_bar_rows(n, bar_first, bar_second, rng)
    base_rank = rank(base)

    def rigid(a, b):
        extra = body_bar_rows(n, [a] * 3, [b] * 3, rng)
        return rank(np.vstack([base, extra])) == base_rank

    clusters = []
    for u, v in zip(first, second, strict=True):
        if not rigid(u, v):
            clusters.append(None)
            continue
        clusters.append({int(u), int(v)} | {w for w in range(n) if w not in (u, v) and rigid(u, w)})
    return clusters, base, base_rank


def overconstrained_by_rank(base, base_rank, bonds):
    """A contact is overconstrained when removing one of its bond rows keeps the rank."""
    result = []
    row = 0
    for count in bonds:
        rows = range(row, row + count)
        result.append(any(rank(np.delete(base, r, axis=0)) == base_rank for r in rows))
        row += count
    return np.array(result)


@settings(max_examples=150, deadline=None)
@given(any_networks(9))
def test_bar_joint_clusters_and_stress_match_brute_force(case):
    n, first, second, _, seed = case
    expected, base, base_rank = expected_clusters_bar_joint(
        n, first, second, np.random.default_rng(seed)
    )
    result = rigid_clusters_edges(n, first, second, game="frictionless")
    assert result.grain_cluster is None
    assert np.all(result.contact_cluster >= 0)  # every bar is in a cluster
    for c, grains in enumerate(expected):
        assert set(result.grains(result.contact_cluster[c]).tolist()) == grains
    assert np.array_equal(result.cluster_grains,
                          [len(result.grains(k)) for k in range(result.cluster_count)])  # fmt: skip
    assert result.cluster_redundant.sum() == result.redundant_constraints
    ones = np.ones(first.size, dtype=np.int64)
    assert np.array_equal(result.overconstrained, overconstrained_by_rank(base, base_rank, ones))


@settings(max_examples=150, deadline=None)
@given(any_networks(9))
def test_body_bar_clusters_and_stress_match_brute_force(case):
    n, first, second, bonds, seed = case
    expected, base, base_rank = expected_clusters_body_bar(
        n, first, second, bonds, np.random.default_rng(seed)
    )
    result = rigid_clusters_edges(n, first, second, bonds)
    for c, grains in enumerate(expected):
        label = result.contact_cluster[c]
        if grains is None:
            assert label == -1
        else:
            assert label >= 0 and set(result.grains(label).tolist()) == grains
            assert np.all(result.grain_cluster[list(grains)] == label)
    in_cluster = set().union(*(g for g in expected if g is not None))
    assert np.array_equal(result.grain_cluster >= 0, np.isin(np.arange(n), list(in_cluster)))
    assert np.all(result.cluster_grains >= 3)
    assert result.cluster_redundant.sum() == result.redundant_constraints
    assert np.array_equal(result.overconstrained, overconstrained_by_rank(base, base_rank, bonds))


# ---------------------------------------------------------------------------------------------
# disc contacts: the rigidity matrix of disc positions


@st.composite
def disc_networks(draw, max_discs=12):
    """(position, radius, first, second, bonds): overlapping random discs, random sliding."""
    n = draw(st.integers(2, max_discs))
    rng = np.random.default_rng(draw(st.integers(0, 2**32 - 1)))
    sliding_probability = draw(st.sampled_from([0.0, 0.2, 0.5, 1.0]))
    while True:
        position = rng.uniform(0.0, 0.9 * np.sqrt(n), (n, 2))
        radius = rng.uniform(0.4, 0.6, n)
        first, second = np.triu_indices(n, 1)
        touching = np.hypot(*(position[first] - position[second]).T) < (
            radius[first] + radius[second]
        )
        if touching.any():
            break
    first, second = first[touching], second[touching]
    bonds = np.where(rng.uniform(size=first.size) < sliding_probability, 1, 2)
    return position, radius, first, second, bonds


@settings(max_examples=300, deadline=None)
@given(disc_networks())
def test_disc_networks_never_have_fewer_floppy_modes_than_the_game(case):
    position, radius, first, second, bonds = case
    n = position.shape[0]
    game = rigid_clusters_edges(n, first, second, bonds)
    exact = rank_floppy_modes(position, radius, first, second, bonds)
    assert exact >= game.floppy_modes
    if np.all(bonds == 1):
        # every normal bar of a grain passes through its centre: each grain keeps its rotation
        bars = rigid_clusters_edges(n, first, second, game="frictionless")
        assert exact == bars.floppy_modes + n
    bars = rank_floppy_modes(position, radius, first, second, game="frictionless")
    assert bars == rigid_clusters_edges(n, first, second, game="frictionless").floppy_modes


def test_rigidity_matrix_rows():
    # two touching discs along x, overlap 0.2: the contact point is the middle of the overlap
    position = np.array([[0.0, 0.0], [0.8, 0.0]])
    radius = np.array([0.5, 0.5])
    matrix = rigidity_matrix(position, radius, [0], [1], [2])
    np.testing.assert_allclose(matrix, [[-1, 0, 0, 1, 0, 0], [0, -1, -0.4, 0, 1, -0.4]])
    bars = rigidity_matrix(position, radius, [0], [1], game="frictionless")
    np.testing.assert_allclose(bars, [[-1, 0, 1, 0]])
    # periodic: the minimum image across the box
    box = np.array([0.0, 10.0, 0.0, 10.0])
    wrapped = rigidity_matrix(np.array([[0.2, 5.0], [9.4, 5.0]]), radius, [0], [1], [1], box=box)
    np.testing.assert_allclose(wrapped, [[1, 0, 0, -1, 0, 0]])


# ---------------------------------------------------------------------------------------------
# known cases


def triangle():
    position = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, np.sqrt(3) / 2]])
    return position, np.full(3, 0.5), np.array([0, 1, 0]), np.array([1, 2, 2])


def test_triangle_of_sticking_discs_is_rigid():
    position, radius, first, second = triangle()
    result = rigid_clusters_edges(3, first, second)
    assert result.floppy_modes == 3 == rank_floppy_modes(position, radius, first, second)
    assert result.cluster_count == 1 and result.largest_grains == 3
    assert result.largest_grain_fraction == 1.0 and result.largest_contact_fraction == 1.0
    assert np.array_equal(result.grain_cluster, [0, 0, 0])
    assert result.redundant_constraints == 0 and not result.overconstrained.any()


def test_triangle_of_sliding_discs_keeps_three_rotations():
    position, radius, first, second = triangle()
    bonds = np.ones(3, dtype=np.int64)
    result = rigid_clusters_edges(3, first, second, bonds)
    # the game counts 3 N - 3 bonds = 6, the matrix too: the centres form a rigid triangle
    # and each disc still turns
    assert result.floppy_modes == 6 == rank_floppy_modes(position, radius, first, second, bonds)
    assert result.cluster_count == 0 and np.all(result.contact_cluster == -1)


@pytest.mark.parametrize("n", [2, 3, 5, 8])
def test_chain_mode_counts(n):
    position = np.column_stack([np.arange(n, dtype=float), 0.3 * (np.arange(n) % 2)])
    radius = np.full(n, 0.5)
    first = np.arange(n - 1)
    second = first + 1
    # sticking: 3 n - 2 (n - 1) = n + 2 (3 trivial + n - 1 rolling/hinge modes)
    stick = rigid_clusters_edges(n, first, second)
    assert stick.floppy_modes == n + 2
    assert rank_floppy_modes(position, radius, first, second) == n + 2
    # sliding: 3 n - (n - 1) = 2 n + 1
    bonds = np.ones(n - 1, dtype=np.int64)
    slide = rigid_clusters_edges(n, first, second, bonds)
    assert slide.floppy_modes == 2 * n + 1
    assert rank_floppy_modes(position, radius, first, second, bonds) == 2 * n + 1
    # bars: 2 n - (n - 1) = n + 1, every bar its own rigid cluster
    bars = rigid_clusters_edges(n, first, second, game="frictionless")
    assert bars.floppy_modes == n + 1
    assert bars.cluster_count == n - 1 and np.all(bars.cluster_grains == 2)
    assert stick.cluster_count == 0 and slide.cluster_count == 0


def square_lattice(m, diagonals=False):
    position = np.array([(x, y) for y in range(m) for x in range(m)], dtype=np.float64)
    first, second = [], []
    for y in range(m):
        for x in range(m):
            here = y * m + x
            if x + 1 < m:
                first.append(here)
                second.append(here + 1)
            if y + 1 < m:
                first.append(here)
                second.append(here + m)
            if diagonals and x + 1 < m and y + 1 < m:
                first.append(here)
                second.append(here + m + 1)
    return position, np.array(first), np.array(second)


@pytest.mark.parametrize("m", [2, 3, 6])
def test_square_lattice_of_bars_is_floppy_and_the_triangulated_one_rigid(m):
    position, first, second = square_lattice(m)
    square = rigid_clusters_edges(m * m, first, second, game="frictionless")
    # 2 m^2 - 2 m (m - 1) = 2 m; each bar is a cluster of its own
    assert square.floppy_modes == 2 * m
    assert square.cluster_count == first.size and square.largest_grains == 2
    position, first, second = square_lattice(m, diagonals=True)
    triangulated = rigid_clusters_edges(m * m, first, second, game="frictionless")
    # 3 m^2 - 4 m + 1 bars, (m - 2)^2 more than the 2 m^2 - 3 of a minimally rigid one
    assert triangulated.floppy_modes == 3
    assert triangulated.cluster_count == 1 and triangulated.largest_grains == m * m
    assert triangulated.redundant_constraints == (m - 2) ** 2
    radius = np.full(m * m, 0.5)
    assert rank_floppy_modes(position, radius, first, second, game="frictionless") == 3


def test_overconstrained_bars_are_the_circuit():
    # K4 on 0..3 (one bar too many), a triangle 2-3-4 hinged on it, a dangling bar 4-5
    first = np.array([0, 0, 0, 1, 1, 2, 2, 3, 4])
    second = np.array([1, 2, 3, 2, 3, 3, 4, 4, 5])
    result = rigid_clusters_edges(6, first, second, game="frictionless")
    assert result.redundant_constraints == 1 and result.floppy_modes == 4
    assert result.overconstrained.tolist() == [True] * 6 + [False] * 3
    assert result.cluster_count == 2
    assert result.grains(result.contact_cluster[0]).tolist() == [0, 1, 2, 3, 4]
    assert result.grains(result.contact_cluster[-1]).tolist() == [4, 5]
    assert result.cluster_redundant.tolist() == [1, 0]


def test_hinged_triangles_are_two_clusters():
    # two bar triangles sharing grain 2 (a hinge): two clusters, grain 2 in both
    result = rigid_clusters_edges(5, [0, 1, 0, 2, 3, 2], [1, 2, 2, 3, 4, 4], game="frictionless")
    assert result.floppy_modes == 4 and result.cluster_count == 2
    assert np.array_equal(result.contact_cluster, [0, 0, 0, 1, 1, 1])
    assert result.grains(0).tolist() == [0, 1, 2] and result.grains(1).tolist() == [2, 3, 4]
    # as discs the two triangles share a body and are rigid together
    discs = rigid_clusters_edges(5, [0, 1, 0, 2, 3, 2], [1, 2, 2, 3, 4, 4])
    assert discs.floppy_modes == 3 and discs.cluster_count == 1 and discs.largest_grains == 5


def test_square_of_sticking_discs_has_a_gear_mode_the_game_misses():
    # a 3 x 3 square of touching discs, every contact non-sliding: 24 bonds = 3 N - 3, so the
    # (3, 3) count calls it rigid; the discs can still counter-rotate like gears
    position, first, second = square_lattice(3)
    radius = np.full(9, 0.5)
    game = rigid_clusters_edges(9, first, second)
    assert game.floppy_modes == 3 and game.largest_grains == 9
    assert rank_floppy_modes(position, radius, first, second) == 4


# ---------------------------------------------------------------------------------------------
# the sweep


@settings(max_examples=100, deadline=None)
@given(any_networks(14), st.sampled_from(["frictional", "frictionless"]))
def test_sweep_equals_a_fresh_game_at_every_force(case, game):
    n, first, second, bonds, seed = case
    rng = np.random.default_rng(seed)
    force = rng.integers(0, 4, first.size) * 0.5  # ties, and zero forces at f = 0 only
    force[0] = 1.5
    thresholds = np.array([0.0, 0.2, 0.5, 0.9, 1.3, 5.0])
    sweep = rigidity_sweep_edges(n, first, second, force, bonds, thresholds, game)
    for k, value in enumerate(sweep.force):
        keep = force >= value
        fresh = rigid_clusters_edges(n, first[keep], second[keep], bonds[keep], game)
        assert sweep.independent_constraints[k] == fresh.independent_constraints
        assert sweep.floppy_modes[k] == fresh.floppy_modes
        assert sweep.bond_count[k] == fresh.bond_count
        assert sweep.overconstrained_count[k] == fresh.overconstrained_count
        assert sweep.edge_count[k] == keep.sum()
        assert sweep.node_count[k] == np.unique(np.concatenate([first[keep], second[keep]])).size
    at = sweep.at(thresholds)
    for f, clusters, floppy in zip(thresholds, sweep.clusters, at["floppy_modes"].values,
                                   strict=True):  # fmt: skip
        keep = force > f * sweep.mean_force if f > 0 else np.ones(first.size, dtype=bool)
        assert clusters.floppy_modes == floppy
        if not keep.any():
            assert clusters.cluster_count == 0 and floppy == GAMES_K[game] * n
            continue
        fresh = rigid_clusters_edges(n, first[keep], second[keep], bonds[keep], game)
        assert partition(clusters.contact_cluster[keep]) == partition(fresh.contact_cluster)
        assert np.array_equal(clusters.overconstrained[keep], fresh.overconstrained)
        assert np.all(clusters.contact_cluster[~keep] == -1)
        assert sorted(clusters.cluster_grains.tolist()) == sorted(fresh.cluster_grains.tolist())


GAMES_K = {"frictional": 3, "frictionless": 2}


def partition(labels):
    """Contacts grouped by label, as a set of frozensets (-1: each contact alone, marked)."""
    groups = {}
    for c, label in enumerate(labels.tolist()):
        groups.setdefault(label if label >= 0 else ("none", c), set()).add(c)
    return {(key[0] if isinstance(key, tuple) else "cluster", frozenset(v))
            for key, v in groups.items()}  # fmt: skip


def test_sweep_index_follows_the_threshold_rule():
    sweep = rigidity_sweep_edges(4, [0, 1, 2], [1, 2, 3], [3.0, 2.0, 1.0], mean_force=2.0)
    assert sweep.threshold.tolist() == [1.5, 1.0, 0.5]
    assert sweep.index([0.0, 0.5, 0.49, 1.0, 1.5, 2.0]).tolist() == [2, 1, 2, 0, -1, -1]
    at = sweep.at([2.0, 0.0])
    assert at["floppy_modes"].values.tolist() == [12, 6]
    assert at["floppy_modes_per_grain"].values.tolist() == [3.0, 1.5]
    assert sweep.node_floppy_modes.tolist() == [4, 5, 6]
    with pytest.raises(ValueError, match="finite and >= 0"):
        sweep.at([-1.0])


# ---------------------------------------------------------------------------------------------
# packings


def test_dem_packing_sweep_and_exact_rank(dem_packing_file):
    contacts = bulk_contacts(dem_packing_file)
    thresholds = np.array([0.0, 0.5, 1.0, 2.0])
    sweep = rigidity_sweep(contacts, thresholds)
    bonds = contact_bonds(contacts)
    sliding = sliding_contacts(contacts.normal_force, contacts.tangential_force,
                               contacts.attrs["friction"])  # fmt: skip
    assert np.array_equal(bonds == 1, sliding)
    for f, clusters in zip(thresholds, sweep.clusters, strict=True):
        fresh = rigid_clusters(contacts, f)
        assert fresh.floppy_modes == clusters.floppy_modes
        assert np.array_equal(fresh.contact_cluster >= 0, clusters.contact_cluster >= 0)
        assert fresh.largest_grains == clusters.largest_grains
        assert clusters.bond_count == bonds[contacts.edge_mask(f)].sum()
    # the jammed packing at f = 0: mostly one rigid cluster, few floppy modes
    at_zero = sweep.clusters[0]
    assert at_zero.largest_grain_fraction > 0.8
    assert packing_rank_floppy_modes(contacts, 0.0) >= at_zero.floppy_modes
    assert sweep.floppy_modes[-1] == at_zero.floppy_modes
    assert np.all(np.diff(sweep.floppy_modes) <= 0)  # adding contacts only removes modes
    bars = rigidity_sweep(contacts, [0.0], game="frictionless")
    assert bars.clusters[0].floppy_modes == packing_rank_floppy_modes(
        contacts, 0.0, game="frictionless"
    )


@pytest.mark.parametrize("game", ["frictional", "frictionless"])
def test_statistics_equal_the_sweeps_cluster_dataset(dem_packing_file, game):
    # unsorted, repeated networks (0.45 and 0.4500001), the empty network (50 and 60)
    thresholds = np.array([1.3, 0.0, 0.45, 0.9, 1.0, 2.4, 50.0, 0.4500001, 60.0])
    contacts = bulk_contacts(dem_packing_file)
    expected = rigidity_sweep(contacts, thresholds, game=game).cluster_dataset()
    got = rigidity_statistics(contacts, thresholds, game=game)
    xr.testing.assert_identical(got, expected)
    assert got["rigid_cluster_count"].dtype == np.int64
    one = rigidity_statistics(dem_packing_file, 0.9, game=game)
    xr.testing.assert_identical(one, expected.isel(f=[3]))
    with pytest.raises(ValueError, match="finite and >= 0"):
        rigidity_statistics(contacts, [0.0, -1.0])


def test_sliding_reads_the_tolerance():
    normal = np.array([1.0, 1.0, 1.0, 2.0, 0.0, 1.0])
    tangential = np.array([0.5, -0.5, 0.5 * (1 - 1e-9), 0.3, 0.0, np.nan])
    np.testing.assert_array_equal(
        sliding_contacts(normal, tangential, 0.5), [True, True, True, False, True, False]
    )
    np.testing.assert_array_equal(
        sliding_contacts(normal, tangential, 0.5, tolerance=0.0),
        [True, True, False, False, True, False],
    )
    assert SLIDING_TOLERANCE == 1e-6
    with pytest.raises(ValueError, match="tolerance"):
        sliding_contacts(normal, tangential, 0.5, tolerance=1.0)
    with pytest.raises(ValueError, match="friction"):
        sliding_contacts(normal, tangential, -0.1)


def four_discs(tangential_force=None, attrs=None):
    """Four touching discs in a rhombus (two triangles sharing the diagonal 1-2)."""
    position = np.array([[0.0, 0.0], [1.0, 0.0], [0.5, 0.866], [1.5, 0.866]])
    return packing_from_arrays(
        position,
        np.full(4, 0.5),
        [0, 0, 1, 1, 2],
        [1, 2, 2, 3, 3],
        [1.0, 2.0, 3.0, 1.5, 1.0],
        tangential_force=tangential_force,
        attrs=attrs,
    )


def test_packings_without_tangential_forces_stick_unless_told():
    packing = four_discs()
    assert np.array_equal(contact_bonds(bulk_contacts(packing)), [2] * 5)
    stick = rigid_clusters(packing)
    assert stick.floppy_modes == 3 and stick.largest_grains == 4
    assert stick.redundant_constraints == 1
    slide = rigid_clusters(packing, without_tangential="slide")
    assert slide.bond_count == 5 and slide.floppy_modes == 7 and slide.cluster_count == 0
    with pytest.raises(ValueError, match="without_tangential"):
        rigid_clusters(packing, without_tangential="maybe")


def test_friction_comes_from_the_packing_or_the_caller():
    tangential = [0.5, 0.0, 0.0, 0.75, 0.5]  # |F_t| = F_n / 2 on contacts 0, 3, 4
    with pytest.raises(ValueError, match="friction"):
        contact_bonds(bulk_contacts(four_discs(tangential)))
    with_attribute = bulk_contacts(four_discs(tangential, attrs={"friction": 0.5}))
    assert contact_bonds(with_attribute).tolist() == [1, 2, 2, 1, 1]
    assert contact_bonds(with_attribute, friction=0.8).tolist() == [2] * 5
    mask = np.array([True, False, False, False, False])
    assert contact_bonds(with_attribute, sliding=mask).tolist() == [1, 2, 2, 2, 2]
    assert contact_bonds(with_attribute, game="frictionless").tolist() == [1] * 5
    result = rigid_clusters(with_attribute)
    # triangle 0-1-2 has one sliding side (5 bonds), 1-2-3 two (4 bonds): 7 independent bonds
    assert result.bond_count == 7 and result.floppy_modes == 5


def test_csv_import_with_and_without_tangential_forces(tmp_path):
    particles = tmp_path / "particles.csv"
    particles.write_text(
        "id,x,y,radius\n10,0.0,0.0,0.5\n11,1.0,0.0,0.5\n12,0.5,0.866,0.5\n13,1.5,0.866,0.5\n"
    )
    plain = tmp_path / "contacts.csv"
    plain.write_text("i,j,normal_force\n10,11,1.0\n10,12,2.0\n11,12,3.0\n11,13,1.5\n12,13,1.0\n")
    packing = read_csv_packing(particles, plain)
    assert rigid_clusters(packing).bond_count == 10  # no tangential force: every contact sticks
    assert rigid_clusters(packing, without_tangential="slide").bond_count == 5
    with_tangential = tmp_path / "contacts-tangential.csv"
    with_tangential.write_text(
        "i,j,normal_force,tangential_force\n10,11,1.0,0.5\n10,12,2.0,0.0\n11,12,3.0,0.0\n"
        "11,13,1.5,0.75\n12,13,1.0,-0.5\n"
    )
    packing = read_csv_packing(particles, with_tangential)
    with pytest.raises(ValueError, match="friction"):
        rigid_clusters(packing)
    assert rigid_clusters(packing, friction=0.5).bond_count == 7
    assert rigid_clusters(packing, friction=0.5).floppy_modes == 5


def test_refusals():
    with pytest.raises(ValueError, match="unknown game"):
        rigid_clusters_edges(3, [0], [1], game="elastic")
    with pytest.raises(ValueError, match="self loop"):
        rigid_clusters_edges(3, [0], [0])
    with pytest.raises(ValueError, match="repeated edge"):
        rigid_clusters_edges(3, [0, 1], [1, 0])
    with pytest.raises(ValueError, match="bonds"):
        rigid_clusters_edges(3, [0], [1], bonds=[3])
    with pytest.raises(ValueError, match="outside"):
        rigid_clusters_edges(3, [0], [5])
    with pytest.raises(ValueError, match="empty"):
        rigidity_sweep_edges(3, [], [], [])
    with pytest.raises(ValueError, match="limit"):
        rigidity_matrix(np.zeros((RANK_MAX_GRAINS + 1, 2)), np.ones(RANK_MAX_GRAINS + 1), [], [])
    with pytest.raises(ValueError, match="no rigid cluster"):
        rigid_clusters_edges(3, [0], [1]).grains(0)
