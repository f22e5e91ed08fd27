"""Mass dimensions and box covering against brute force, networkx, and known fractals."""

from __future__ import annotations

import math

import networkx as nx
import numpy as np
import pytest

from granet.network.clusters import connected_components
from granet.network.distance import FAR, distance_table
from granet.network.fractal import (
    CellList,
    boundary_distance,
    box_counts_cbb,
    box_counts_greedy,
    box_dimension,
    chemical_mass_profile,
    euclidean_mass_profile,
    greedy_node_order,
    mass_dimension,
)
from granet.network.graph import bulk_contacts, csr_from_edges, csr_from_networkx

from .graphs import random_graphs, sierpinski_gasket, square_lattice

MASK = (1 << 64) - 1


def swap_remove(uncovered, where, v):
    """Remove v from the list by moving the last entry into its slot (as the kernel does)."""
    slot = where.pop(v)
    last = uncovered.pop()
    if last != v:
        uncovered[slot] = last
        where[last] = slot


def splitmix(state):
    state = (state + 0x9E3779B97F4A7C15) & MASK
    z = state
    z = ((z ^ (z >> 30)) * 0xBF58476D1CE4E5B9) & MASK
    z = ((z ^ (z >> 27)) * 0x94D049BB133111EB) & MASK
    return state, z ^ (z >> 31)


def bounded_bfs(csr, source, depth):
    """BFS order and distances from ``source`` up to ``depth`` (neighbours in CSR order)."""
    distance = {source: 0}
    order = [source]
    head = 0
    while head < len(order):
        u = order[head]
        head += 1
        if distance[u] == depth:
            continue
        for v in csr.indices[csr.indptr[u] : csr.indptr[u + 1]].tolist():
            if v not in distance:
                distance[v] = distance[u] + 1
                order.append(v)
    return order, distance


def cbb_reference(csr, box_sizes, seed):
    """Compact-box-burning written out plainly (same random stream as the compiled one)."""
    nodes = np.flatnonzero(csr.degree > 0).tolist()
    state = seed
    counts = []
    for size in box_sizes:
        depth = size - 1
        uncovered = list(nodes)
        where = {v: i for i, v in enumerate(uncovered)}

        n_boxes = 0
        while uncovered:
            state, bits = splitmix(state)
            p = uncovered[bits % len(uncovered)]
            swap_remove(uncovered, where, p)
            n_boxes += 1
            if depth == 0:
                continue
            order, _ = bounded_bfs(csr, p, depth)
            candidates = [v for v in order[1:] if v in where]
            while candidates:
                state, bits = splitmix(state)
                r = bits % len(candidates)
                q = candidates[r]
                candidates[r] = candidates[-1]
                candidates.pop()
                swap_remove(uncovered, where, q)
                _, near_q = bounded_bfs(csr, q, depth)
                candidates = [c for c in candidates if c in near_q]
        counts.append(n_boxes)
    return np.array(counts)


def greedy_reference(graph, nodes, order, box_sizes):
    """Greedy colouring of the dual graph (i ~ j iff l_ij >= l_B) by networkx."""
    lengths = dict(nx.all_pairs_shortest_path_length(graph))
    labels = [nodes[v] for v in order]
    counts = []
    for size in box_sizes:
        dual = nx.Graph()
        dual.add_nodes_from(labels)
        for a, i in enumerate(labels):
            for j in labels[a + 1 :]:
                if lengths[i].get(j, math.inf) >= size:
                    dual.add_edge(i, j)
        colouring = nx.greedy_color(dual, strategy=lambda g, colors: iter(labels))
        counts.append(max(colouring.values()) + 1 if colouring else 0)
    return np.array(counts)


BOX_SIZES = np.array([1, 2, 3, 4, 6, 9, 13])


def test_greedy_matches_networkx_colouring_of_the_dual_graph(packing_files):
    graphs = random_graphs(8)
    contacts = bulk_contacts(packing_files[0])
    for f in (0.0, 0.6):
        csr = contacts.network(f)
        graphs.append(nx.Graph(list(zip(*np.nonzero(_upper(csr)), strict=True))))
    for graph in graphs:
        csr, nodes = csr_from_networkx(graph)
        for seed in (0, 1):
            order = greedy_node_order(csr, seed)
            counts = box_counts_greedy(csr, BOX_SIZES, order=order)
            np.testing.assert_array_equal(counts, greedy_reference(graph, nodes, order, BOX_SIZES))


def _upper(csr):
    n = csr.n_vertices
    dense = np.zeros((n, n), dtype=bool)
    dense[np.repeat(np.arange(n), csr.degree), csr.indices] = True
    return np.triu(dense)


def test_cbb_matches_plain_implementation(packing_files):
    graphs = [csr_from_networkx(g)[0] for g in random_graphs(6)]
    contacts = bulk_contacts(packing_files[1])
    graphs += [contacts.network(f) for f in (0.0, 0.5, 1.0)]
    for csr in graphs:
        for seed in (0, 7):
            np.testing.assert_array_equal(
                box_counts_cbb(csr, BOX_SIZES, seed=seed), cbb_reference(csr, BOX_SIZES, seed)
            )


def test_box_count_limits(packing_file):
    contacts = bulk_contacts(packing_file)
    for f in (0.0, 0.9):
        csr = contacts.network(f)
        clusters = connected_components(csr)
        big = np.array([1, 2, 500])
        for counts in (box_counts_greedy(csr, big), box_counts_cbb(csr, big, trials=2)):
            # l_B = 1: one node per box; l_B above every diameter: one box per cluster
            assert counts[0] == csr.n_nodes and counts[2] == clusters.count
            # l_B = 2: boxes are cliques, and disc contact networks hold no K4
            assert csr.n_nodes / 3 <= counts[1] <= counts[0]
    empty = csr_from_edges(4, [], [])
    np.testing.assert_array_equal(box_counts_greedy(empty, big), 0)
    np.testing.assert_array_equal(box_counts_cbb(empty, big), 0)
    assert np.isnan(box_dimension(big, box_counts_greedy(empty, big)).exponent)


def test_deterministic_and_seeded():
    csr, _ = csr_from_networkx(square_lattice(20))
    sizes = np.arange(1, 12)
    np.testing.assert_array_equal(
        box_counts_cbb(csr, sizes, seed=3), box_counts_cbb(csr, sizes, seed=3)
    )
    trials = box_counts_cbb(csr, sizes, seed=3, trials=4)
    single = [box_counts_cbb(csr, sizes, seed=3 + t) for t in range(4)]
    np.testing.assert_array_equal(trials, np.min(single, axis=0))


def test_sierpinski_gasket_dimension():
    csr, _ = csr_from_networkx(sierpinski_gasket(6))
    sizes = np.arange(1, 34)
    expected = math.log(3) / math.log(2)
    # the minimum over realisations approaches the optimal covering (one realisation is ~0.07 low)
    cbb = box_counts_cbb(csr, sizes, seed=0, trials=8)
    fit = box_dimension(sizes, cbb, fit_range=(3, 33))
    assert fit.exponent == pytest.approx(expected, abs=0.05)
    greedy = np.min([box_counts_greedy(csr, sizes, seed=s) for s in range(8)], axis=0)
    assert box_dimension(sizes, greedy, fit_range=(3, 33)).exponent == pytest.approx(
        expected, abs=0.05
    )


def test_square_lattice_dimension_approaches_two():
    dimensions = []
    for m in (16, 32, 64):
        csr, _ = csr_from_networkx(square_lattice(m))
        sizes = np.arange(1, m // 4 + 1)
        dimensions.append(box_dimension(sizes, box_counts_greedy(csr, sizes), (2, m // 4)).exponent)
    assert dimensions[0] < dimensions[1] < dimensions[2] < 2.0
    assert dimensions[2] > 1.6


def test_euclidean_mass_against_brute_force(packing_files):
    radii = np.array([1.0, 1.5, 2.5, 4.0, 6.0])
    for path in packing_files[:2]:
        contacts = bulk_contacts(path)
        boundary = boundary_distance(contacts.position, contacts.wall_position)
        gap = np.linalg.norm(contacts.position[:, None] - contacts.wall_position[None], axis=2)
        np.testing.assert_allclose(boundary, gap.min(axis=1), rtol=1e-14)
        cells = CellList(contacts.position, 2.0)
        pair = np.linalg.norm(contacts.position[:, None] - contacts.position[None], axis=2)
        for f in (0.0, 0.8, 5.0):
            label = connected_components(contacts.network(f)).label
            same, every, centres = euclidean_mass_profile(cells, label, boundary, radii)
            node = label >= 0
            for r, radius in enumerate(radii):
                centre = node & (boundary >= radius)
                assert centres[r] == np.count_nonzero(centre)
                if not centre.any():
                    assert np.isnan(same[r]) and np.isnan(every[r])
                    continue
                within = (pair[centre] <= radius) & node[None, :]
                same_cluster = label[centre][:, None] == label[None, :]
                assert same[r] == pytest.approx((within & same_cluster).sum(1).mean(), rel=1e-13)
                assert every[r] == pytest.approx(within.sum(1).mean(), rel=1e-13)


def test_chemical_mass_against_networkx(packing_file):
    contacts = bulk_contacts(packing_file)
    boundary = boundary_distance(contacts.position, contacts.wall_position)
    distances = np.array([1, 2, 4, 7])
    for f in (0.0, 0.7):
        csr = contacts.network(f)
        graph = nx.Graph(list(zip(*np.nonzero(_upper(csr)), strict=True)))
        for bound, step in ((None, 1.0), (boundary, 0.9)):
            mass, centres = chemical_mass_profile(csr, distances, bound, step)
            for a, length in enumerate(distances):
                allowed = [v for v in graph if bound is None or bound[v] >= length * step]
                assert centres[a] == len(allowed)
                sizes = [
                    len(nx.single_source_shortest_path_length(graph, v, cutoff=int(length)))
                    for v in allowed
                ]
                assert mass[a] == pytest.approx(np.mean(sizes), rel=1e-13)


def test_mass_dimension_of_a_dense_packing_is_two(packing_files):
    contacts = bulk_contacts(packing_files[2])
    boundary = boundary_distance(contacts.position, contacts.wall_position)
    radii = 2.0 ** (np.arange(13) / 4.0)
    label = connected_components(contacts.network(0.0)).label
    same, every, centres = euclidean_mass_profile(
        CellList(contacts.position), label, boundary, radii
    )
    fit = mass_dimension(radii, every, centres, fit_range=(2.0, 6.0))
    assert fit.exponent == pytest.approx(2.0, abs=0.15)
    assert fit.n_points >= 3
    too_few = mass_dimension(radii, every, np.minimum(centres, 3), fit_range=(2.0, 6.0))
    assert np.isnan(too_few.exponent)


def test_square_lattice_chemical_dimension():
    # on Z^2, M(l) = 2 l^2 + 2 l + 1 away from the edges: local slope -> 2
    csr, _ = csr_from_networkx(square_lattice(41))
    position = np.array([(v // 41, v % 41) for v in range(41 * 41)], dtype=float)
    boundary = boundary_distance(position, np.zeros((0, 2)))
    distances = np.arange(1, 15)
    mass, centres = chemical_mass_profile(csr, distances, boundary, step=1.0)
    np.testing.assert_allclose(mass, 2 * distances**2 + 2 * distances + 1)
    fit = mass_dimension(distances, mass, centres, fit_range=(4, 14))
    assert 1.7 < fit.exponent < 2.0


# spans the small-ball colouring (l_B - 1 <= SMALL_BALL_DEPTH) and the colour scan of the table
TABLE_BOX_SIZES = np.array([1, 2, 3, 4, 5, 6, 8, 11, 15, 20])


def _table_cases(packing_files):
    graphs = [csr_from_networkx(g)[0] for g in random_graphs(8)]
    graphs.append(csr_from_networkx(square_lattice(15))[0])
    contacts = bulk_contacts(packing_files[2])
    graphs += [contacts.network(f) for f in (0.0, 0.4, 0.9, 1.6)]
    return graphs


def test_greedy_with_distance_table_gives_the_same_colouring(packing_files):
    for csr in _table_cases(packing_files):
        table = distance_table(csr, int(TABLE_BOX_SIZES[-1]) - 1)
        for seed in (0, 3):
            order = greedy_node_order(csr, seed)
            np.testing.assert_array_equal(
                box_counts_greedy(csr, TABLE_BOX_SIZES, order=order, table=table),
                box_counts_greedy(csr, TABLE_BOX_SIZES, order=order),
            )
    # and against the networkx colouring of the dual graph directly
    graph = random_graphs(2)[1]
    csr, nodes = csr_from_networkx(graph)
    order = greedy_node_order(csr, 5)
    np.testing.assert_array_equal(
        box_counts_greedy(csr, BOX_SIZES, order=order, table=distance_table(csr, 12)),
        greedy_reference(graph, nodes, order, BOX_SIZES),
    )


def test_cbb_with_distance_table_gives_the_same_boxes(packing_files):
    for csr in _table_cases(packing_files):
        table = distance_table(csr, int(TABLE_BOX_SIZES[-1]) - 1)
        for seed in (0, 7):
            np.testing.assert_array_equal(
                box_counts_cbb(csr, TABLE_BOX_SIZES, seed=seed, trials=2, table=table),
                box_counts_cbb(csr, TABLE_BOX_SIZES, seed=seed, trials=2),
            )
    csr, _ = csr_from_networkx(random_graphs(1)[0])
    np.testing.assert_array_equal(
        box_counts_cbb(csr, BOX_SIZES, seed=4, table=distance_table(csr, 12)),
        cbb_reference(csr, BOX_SIZES, 4),
    )


def test_distance_table_that_does_not_fit_is_refused():
    csr, _ = csr_from_networkx(square_lattice(6))
    shallow = distance_table(csr, 5)
    other, _ = csr_from_networkx(square_lattice(5))
    for count in (box_counts_greedy, box_counts_cbb):
        with pytest.raises(ValueError, match="depth 5, 12 needed"):
            count(csr, BOX_SIZES, table=shallow)
        with pytest.raises(ValueError, match="shape"):
            count(other, [1, 2, 3], table=shallow)
    # a vertex without edges has no row, and nodes of different clusters are FAR apart
    two = csr_from_edges(5, np.array([0, 3]), np.array([1, 4]))
    apart = distance_table(two, 3)
    assert (apart.distance(0, 1), apart.distance(0, 3), apart.distance(2, 2)) == (1, FAR, FAR)


def test_greedy_order_must_list_nodes_once():
    csr = csr_from_edges(6, np.array([0, 1, 2]), np.array([1, 2, 3]))  # vertices 4, 5: no edges
    table = distance_table(csr, 12)
    for bad, words in (
        ([0, 4, 1], "without edges"),
        ([0, 1, 1], "more than once"),
        ([0, 9], "outside"),
    ):
        for with_table in (None, table):
            with pytest.raises(ValueError, match=words):
                box_counts_greedy(csr, BOX_SIZES, order=np.array(bad), table=with_table)


def test_table_of_another_network_is_refused():
    one = csr_from_edges(5, np.array([0, 1, 3]), np.array([1, 2, 4]))
    other = csr_from_edges(5, np.array([0, 2, 3]), np.array([1, 3, 4]))  # same nodes and edge count
    table = distance_table(one, 12)
    for count in (box_counts_greedy, box_counts_cbb):
        with pytest.raises(ValueError, match="another network"):
            count(other, BOX_SIZES, table=table)
