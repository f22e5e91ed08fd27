"""All-pairs geodesic distances (bit-parallel BFS) against networkx and closed forms."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings

from granet.network.clusters import connected_components
from granet.network.distance import (
    FAR,
    compact_source_order,
    distance_histograms,
    distance_table,
    distances_and_table,
)
from granet.network.graph import bulk_contacts, csr_from_edges, csr_from_networkx

from .graphs import (
    graph_from_pairs,
    random_graphs,
    small_graph_cases,
    square_lattice,
    triangular_rhombus,
)


def networkx_histogram(graph, sources=None):
    counts = np.zeros(graph.number_of_nodes() + 1, dtype=np.int64)
    for source in graph if sources is None else sources:
        lengths = np.fromiter(nx.single_source_shortest_path_length(graph, source).values(), int)
        counts[: lengths.max() + 1] += np.bincount(lengths)
    counts[0] = 0
    nonzero = np.flatnonzero(counts)
    return counts[: nonzero[-1] + 1 if nonzero.size else 1]


def check_against_networkx(graph, full=True):
    """Histograms against networkx BFS; with ``full`` also nx.diameter / average path length."""
    csr, nodes = csr_from_networkx(graph)
    clusters = connected_components(csr)
    largest = (clusters.label == clusters.largest) & (clusters.largest >= 0)
    every, in_largest = distance_histograms(csr, largest)
    np.testing.assert_array_equal(every.counts, networkx_histogram(graph))
    sources = {nodes[v] for v in np.flatnonzero(largest)}
    np.testing.assert_array_equal(in_largest.counts, networkx_histogram(graph, sources))
    if not full:
        return
    if sources:
        sub = graph.subgraph(sources)
        assert in_largest.diameter == nx.diameter(sub)
        if len(sources) > 1:
            assert in_largest.mean == pytest.approx(nx.average_shortest_path_length(sub), rel=1e-12)
    diameters = [
        nx.diameter(graph.subgraph(c)) for c in nx.connected_components(graph) if len(c) > 1
    ]
    if diameters:
        assert every.diameter == max(diameters)


def test_random_graphs_match_networkx():
    for graph in random_graphs():
        check_against_networkx(graph)


@settings(max_examples=40, deadline=None)
@given(small_graph_cases())
def test_hypothesis_graphs_match_networkx(case):
    check_against_networkx(graph_from_pairs(*case))


def test_large_sparse_graph_over_several_batches():
    # more than 512 sources: several batches, partial last batch, many components
    graph = nx.random_geometric_graph(700, 0.045, seed=5)
    check_against_networkx(graph, full=False)


def test_packing_graphs_match_networkx(packing_files):
    for path in packing_files[:2]:
        contacts = bulk_contacts(path)
        for f in (0.0, 0.8):
            csr = contacts.network(f)
            check_against_networkx(
                nx.Graph(list(zip(*np.nonzero(np.triu(_dense(csr))), strict=True)))
            )


def _dense(csr):
    n = csr.n_vertices
    dense = np.zeros((n, n), dtype=bool)
    rows = np.repeat(np.arange(n), csr.degree)
    dense[rows, csr.indices] = True
    return dense


@pytest.mark.parametrize("n", [2, 3, 17, 64, 65, 600])
def test_path_closed_form(n):
    csr = csr_from_edges(n, np.arange(n - 1), np.arange(1, n))
    every, _ = distance_histograms(csr)
    # ordered pairs at distance d on a path: 2 (n - d)
    np.testing.assert_array_equal(every.counts[1:], 2 * (n - np.arange(1, n)))
    assert every.mean == pytest.approx((n + 1) / 3, rel=1e-13)
    assert every.diameter == n - 1


@pytest.mark.parametrize("m", [2, 5, 24, 40])
def test_square_lattice_closed_form(m):
    csr, _ = csr_from_networkx(square_lattice(m))
    every, _ = distance_histograms(csr)
    # l = (1 / (m^2 (m^2 - 1))) sum |dx| + |dy| = 2 m / 3, D = 2 (m - 1)
    assert every.mean == pytest.approx(2 * m / 3, rel=1e-13)
    assert every.diameter == 2 * (m - 1)


@pytest.mark.parametrize("m", [2, 6, 23, 35])
def test_triangular_lattice_closed_form(m):
    csr, _ = csr_from_networkx(triangular_rhombus(m))
    every, _ = distance_histograms(csr)
    # axial coordinates: l_ij = (|da| + |db| + |da + db|) / 2; pairs at (da, db): (m-|da|)(m-|db|)
    d = np.arange(-(m - 1), m)
    da, db = np.meshgrid(d, d, indexing="ij")
    weight = (m - np.abs(da)) * (m - np.abs(db))
    length = (np.abs(da) + np.abs(db) + np.abs(da + db)) // 2
    expected_mean = (weight * length).sum() / (m * m * (m * m - 1))
    assert every.mean == pytest.approx(expected_mean, rel=1e-13)
    assert every.diameter == 2 * (m - 1)
    expected_counts = np.bincount(length.ravel(), weights=weight.ravel()).astype(np.int64)
    expected_counts[0] = 0
    np.testing.assert_array_equal(every.counts, expected_counts)


def test_tree_single_edge_and_empty():
    tree = nx.random_labeled_tree(200, seed=3) if hasattr(nx, "random_labeled_tree") else None
    if tree is None:
        tree = nx.random_tree(200, seed=3)
    check_against_networkx(tree)
    single, _ = distance_histograms(csr_from_edges(4, [1], [3]))
    assert single.mean == 1 and single.diameter == 1 and single.n_pairs == 1
    empty, largest = distance_histograms(csr_from_edges(4, [], []))
    assert np.isnan(empty.mean) and np.isnan(empty.diameter) and empty.n_pairs == 0
    assert np.isnan(largest.mean)


def test_all_clusters_diameter_can_exceed_the_largest_clusters():
    # a long path (a small cluster with a long diameter) beside a big compact cluster
    graph = nx.disjoint_union(nx.complete_graph(30), nx.path_graph(10))
    csr, _ = csr_from_networkx(graph)
    clusters = connected_components(csr)
    every, largest = distance_histograms(csr, clusters.label == clusters.largest)
    assert every.diameter == 9 and largest.diameter == 1


def test_source_order_is_a_permutation_of_the_nodes():
    graph = nx.random_geometric_graph(700, 0.05, seed=2)
    csr, _ = csr_from_networkx(graph)
    order = compact_source_order(csr, 64)
    np.testing.assert_array_equal(np.sort(order), np.flatnonzero(csr.degree > 0))


def test_distance_table_matches_networkx():
    graphs = random_graphs(6) + [square_lattice(9)]
    graphs[0].add_nodes_from([1000, 1001])  # vertices without edges
    for graph in graphs:
        csr, nodes = csr_from_networkx(graph)
        has_edges = csr.degree > 0
        for depth in (1, 3, 20):
            table = distance_table(csr, depth)
            assert table.depth == depth
            np.testing.assert_array_equal(table.position[~has_edges], -1)
            rows = table.position[has_edges]
            np.testing.assert_array_equal(np.sort(rows), np.arange(csr.n_nodes))
            expected = np.full((len(nodes), len(nodes)), FAR, dtype=np.uint8)
            for a, u in enumerate(nodes):
                if graph.degree(u) == 0:
                    continue
                for v, length in nx.single_source_shortest_path_length(graph, u, depth).items():
                    expected[a, nodes.index(v)] = length
            np.testing.assert_array_equal(
                table.values[np.ix_(rows, rows)], expected[np.ix_(has_edges, has_edges)]
            )
            isolated = np.flatnonzero(~has_edges)
            if isolated.size:
                assert table.distance(isolated[0], isolated[0]) == FAR
            assert table.distance(0, 0) == (0 if has_edges[0] else FAR)


def test_table_comes_with_unchanged_histograms(packing_files):
    contacts = bulk_contacts(packing_files[2])
    for f in (0.0, 0.8):
        csr = contacts.network(f)
        clusters = connected_components(csr)
        largest = clusters.label == clusters.largest
        plain = distance_histograms(csr, largest)
        every, in_largest, table = distances_and_table(csr, largest, 24)
        np.testing.assert_array_equal(every.counts, plain[0].counts)
        np.testing.assert_array_equal(in_largest.counts, plain[1].counts)
        assert table.values.shape == (csr.n_nodes, csr.n_nodes)
    assert distances_and_table(csr, largest, 0)[2] is None
    for bad in (-1, FAR):
        with pytest.raises(ValueError, match="table_depth"):
            distances_and_table(csr, None, bad)
    with pytest.raises(ValueError, match="depth"):
        distance_table(csr, 0)
