"""Triangles, clustering and transitivity against networkx and trace(A^3) / 6."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings

from granet.network.graph import bulk_contacts, csr_from_edges, csr_from_networkx, threshold_graph
from granet.network.loops import loop_statistics, triangles_per_vertex

from .graphs import (
    graph_from_pairs,
    random_graphs,
    small_graph_cases,
    square_lattice,
    triangular_rhombus,
)


def check(graph):
    csr, nodes = csr_from_networkx(graph)
    stats = loop_statistics(csr)
    adjacency = nx.to_numpy_array(graph, nodelist=nodes)
    assert stats.triangles == round(np.trace(adjacency @ adjacency @ adjacency) / 6)
    assert stats.triangles == sum(nx.triangles(graph).values()) // 3
    np.testing.assert_array_equal(
        triangles_per_vertex(csr), [nx.triangles(graph, v) for v in nodes]
    )
    with_edges = graph.subgraph([v for v in graph if graph.degree(v) > 0])
    if with_edges.number_of_nodes():
        assert stats.clustering == pytest.approx(nx.average_clustering(with_edges), rel=1e-12)
        assert stats.transitivity == pytest.approx(nx.transitivity(with_edges), rel=1e-12)


def test_random_graphs():
    for graph in random_graphs():
        check(graph)
    check(nx.complete_graph(9))


def test_packing_graphs(packing_files):
    for path in packing_files:
        contacts = bulk_contacts(path)
        for f in (0.0, 0.5, 1.2):
            check(threshold_graph(contacts, f))


@pytest.mark.parametrize("m", [2, 7, 20])
def test_lattices_closed_form(m):
    assert loop_statistics(csr_from_networkx(square_lattice(m))[0]).triangles == 0
    # the rhombus holds (m - 1)^2 cells of two triangles each
    triangular = loop_statistics(csr_from_networkx(triangular_rhombus(m))[0])
    assert triangular.triangles == 2 * (m - 1) ** 2


def test_empty_and_single_edge():
    empty = loop_statistics(csr_from_edges(3, [], []))
    assert empty.triangles == 0 and np.isnan(empty.clustering) and np.isnan(empty.transitivity)
    edge = loop_statistics(csr_from_edges(3, [0], [2]))
    assert edge.triangles == 0 and edge.clustering == 0 and edge.transitivity == 0


@settings(max_examples=40, deadline=None)
@given(small_graph_cases())
def test_hypothesis_graphs(case):
    check(graph_from_pairs(*case))
