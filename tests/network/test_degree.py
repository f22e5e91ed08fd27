"""Degree distribution and mean degree against networkx and direct counts."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from granet.network.degree import degree_distribution, mean_degree
from granet.network.graph import bulk_contacts, csr_from_edges, csr_from_networkx, threshold_graph

from .graphs import random_graphs


def test_degree_distribution_matches_networkx():
    for graph in random_graphs():
        csr, _ = csr_from_networkx(graph)
        nodes = [v for v in graph if graph.degree(v) > 0]
        histogram = np.asarray(nx.degree_histogram(graph.subgraph(nodes)), dtype=float)
        p_k = degree_distribution(csr)
        np.testing.assert_allclose(p_k, histogram / len(nodes), rtol=1e-15, atol=0)
        assert p_k[0] == 0
        assert mean_degree(csr) == pytest.approx(2 * graph.number_of_edges() / len(nodes))


def test_packing_degrees(packing_files):
    for path in packing_files:
        contacts = bulk_contacts(path)
        for f in (0.0, 0.7, 1.4):
            graph = threshold_graph(contacts, f)
            csr = contacts.network(f)
            counts = np.bincount([d for _, d in graph.degree], minlength=17)
            p_k = degree_distribution(csr, 16)
            np.testing.assert_allclose(p_k * graph.number_of_nodes(), counts, rtol=1e-13)


def test_fixed_length_and_too_large_degree():
    star = csr_from_edges(6, [0, 0, 0, 0, 0], [1, 2, 3, 4, 5])
    p_k = degree_distribution(star, 16)
    assert p_k.size == 17 and p_k[1] == pytest.approx(5 / 6) and p_k[5] == pytest.approx(1 / 6)
    with pytest.raises(ValueError, match="k_max"):
        degree_distribution(star, 4)


def test_empty_network_is_undefined():
    empty = csr_from_edges(5, [], [])
    assert np.all(np.isnan(degree_distribution(empty, 16)))
    assert np.isnan(mean_degree(empty))
