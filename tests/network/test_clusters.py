"""Clusters, the finite-cluster size distribution, mean sizes and the exponent alpha."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings

from granet.network.clusters import (
    Clusters,
    cluster_exponent,
    cluster_size_distribution,
    connected_components,
    fit_power_law,
    mean_cluster_size,
)
from granet.network.graph import bulk_contacts, csr_from_edges, csr_from_networkx

from .graphs import graph_from_pairs, random_graphs, small_graph_cases


def test_components_match_networkx():
    for graph in random_graphs():
        csr, nodes = csr_from_networkx(graph)
        clusters = connected_components(csr)
        expected = sorted(len(c) for c in nx.connected_components(graph) if len(c) > 1)
        assert sorted(clusters.sizes.tolist()) == expected
        for component in nx.connected_components(graph):
            labels = {clusters.label[nodes.index(v)] for v in component}
            assert len(labels) == 1
            assert (labels == {-1}) == (len(component) == 1)
        if expected:
            assert clusters.largest_size == expected[-1]


def test_size_distribution_and_means_direct_formulas(packing_files):
    for path in packing_files:
        contacts = bulk_contacts(path)
        n = contacts.n_bulk
        for f in (0.6, 1.0, 1.6):
            clusters = connected_components(contacts.network(f))
            n_s = cluster_size_distribution(clusters, n)
            s = np.arange(1, n + 1)
            finite = np.sort(clusters.sizes)[:-1]
            assert n_s.size == n and n_s[0] == 0
            assert (n_s * n).sum() == pytest.approx(finite.size)
            assert (s * n_s * n).sum() == pytest.approx(finite.sum())
            mean, weighted = mean_cluster_size(clusters)
            assert mean == pytest.approx((s * n_s).sum() / n_s.sum(), rel=1e-13)
            assert weighted == pytest.approx((s**2 * n_s).sum() / (s * n_s).sum(), rel=1e-13)
            assert weighted >= mean


def test_largest_cluster_removed_once_among_equal_sizes():
    # two triangles and an edge: one triangle is "the largest", the other stays
    csr = csr_from_edges(8, [0, 1, 0, 3, 4, 3, 6], [1, 2, 2, 4, 5, 5, 7])
    clusters = connected_components(csr)
    assert clusters.largest_size == 3 and sorted(clusters.finite_sizes.tolist()) == [2, 3]
    n_s = cluster_size_distribution(clusters, 8)
    np.testing.assert_allclose(n_s[:3], [0, 1 / 8, 1 / 8])
    assert mean_cluster_size(clusters) == pytest.approx((2.5, 13 / 5))


def test_no_finite_cluster():
    single = connected_components(csr_from_edges(5, [0, 1], [1, 2]))
    assert np.isnan(mean_cluster_size(single)).all()
    assert np.isnan(cluster_exponent(single, 5).exponent)
    empty = connected_components(csr_from_edges(5, [], []))
    assert empty.count == 0 and empty.largest_size == 0 and empty.largest == -1


def test_power_law_fit_exact():
    x = np.array([1.0, 2.0, 5.0, 11.0])
    fit = fit_power_law(x, 3.0 * x**-1.7)
    assert fit.exponent == pytest.approx(-1.7, abs=1e-12)
    assert fit.stderr == pytest.approx(0.0, abs=1e-12)
    noisy = fit_power_law(x, 3.0 * x**-1.7 * np.array([1.1, 0.9, 1.05, 0.97]))
    assert noisy.stderr > 0
    assert np.isnan(fit_power_law(x[:2], x[:2]).exponent)


def test_cluster_exponent_recovers_a_planted_power_law():
    # n(s) = A s^-2.2 per unit size: counts per size from a large N, summed by the log bins
    # complete bins [2, 4), [4, 8), ..., [256, 512)
    s = np.arange(2, 512)
    sizes = np.repeat(s, np.round(4e7 * s**-2.2).astype(np.int64))
    big = sizes.max() + 1000
    clusters = Clusters(
        label=np.zeros(0, np.int64), sizes=np.append(sizes, big), largest=sizes.size
    )
    fit = cluster_exponent(clusters, n_grains=10**8)
    assert fit.exponent == pytest.approx(-2.2, abs=0.03)
    assert fit.x_min == 2 and fit.x_max == 511 and fit.n_points == 8
    assert fit.stderr < 0.05


@settings(max_examples=40, deadline=None)
@given(small_graph_cases())
def test_hypothesis_components(case):
    graph = graph_from_pairs(*case)
    clusters = connected_components(csr_from_networkx(graph)[0])
    expected = sorted(len(c) for c in nx.connected_components(graph) if len(c) > 1)
    assert sorted(clusters.sizes.tolist()) == expected
