"""analyze_packing on a real DEM packing, every graph metric against networkx and direct formulas.

The network is built here straight from the packing arrays (bulk grains, bulk–bulk contacts with
F > f <F>), independently of granet.network.graph.
"""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from granet.io import load_packing
from granet.network import analyze_packing
from granet.network.fractal import greedy_node_order
from granet.network.graph import bulk_contacts

from .test_fractal import cbb_reference, greedy_reference

THRESHOLDS = [0.0, 0.5, 1.0, 1.3, 2.0]
BOX_SIZES = [1, 2, 3, 4, 6, 9, 13]


def networkx_network(packing, f):
    bulk = packing["wall"].values == 0
    first, second = packing["contact_i"].values, packing["contact_j"].values
    force = packing["normal_force"].values
    inside = bulk[first] & bulk[second]
    mean_force = force[inside].mean()
    keep = inside & ((force > f * mean_force) if f > 0 else True)
    graph = nx.Graph()
    graph.add_edges_from(zip(first[keep].tolist(), second[keep].tolist(), strict=True))
    return graph, int(bulk.sum())


@pytest.fixture(scope="module")
def dem_metrics(dem_packing_file):
    return analyze_packing(dem_packing_file, THRESHOLDS, box_sizes=BOX_SIZES, cbb_trials=2)


def test_packing_is_a_real_jammed_network(dem_metrics):
    at_zero = dem_metrics.sel(f=0.0)
    # a jammed frictional packing: most grains carry load, <k> between 3 and 4 (isostatic 3-4)
    assert 0.7 < float(at_zero.node_fraction) <= 1.0
    assert 2.8 < float(at_zero.mean_degree) < 4.0
    assert float(at_zero.largest_cluster_fraction) > 0.6


def test_counts_degrees_and_clusters_match_networkx(dem_packing_file, dem_metrics):
    packing = load_packing(dem_packing_file)
    for f in THRESHOLDS:
        graph, n_bulk = networkx_network(packing, f)
        row = dem_metrics.sel(f=f)
        assert int(row.node_count) == graph.number_of_nodes()
        assert int(row.edge_count) == graph.number_of_edges()
        histogram = np.array(nx.degree_histogram(graph), dtype=float)
        expected = np.zeros(row.k.size)
        expected[: histogram.size] = histogram / max(graph.number_of_nodes(), 1)
        np.testing.assert_allclose(row.degree_distribution.values, expected, rtol=0, atol=1e-15)
        components = sorted((len(c) for c in nx.connected_components(graph)), reverse=True)
        assert int(row.cluster_count) == len(components)
        assert float(row.largest_cluster_fraction) == components[0] / n_bulk
        n_s = row.cluster_size_distribution.values * n_bulk
        finite = np.bincount(components[1:], minlength=n_bulk + 1)[1:]
        np.testing.assert_allclose(n_s, finite, rtol=0, atol=1e-9)


def test_distances_loops_and_clustering_match_networkx(dem_packing_file, dem_metrics):
    packing = load_packing(dem_packing_file)
    for f in THRESHOLDS:
        graph, _ = networkx_network(packing, f)
        row = dem_metrics.sel(f=f)
        lengths = [
            d
            for source, targets in nx.all_pairs_shortest_path_length(graph)
            for target, d in targets.items()
            if target != source
        ]
        assert float(row.geodesic_distance) == pytest.approx(np.mean(lengths), rel=1e-12)
        assert float(row.diameter) == max(lengths)
        largest = graph.subgraph(max(nx.connected_components(graph), key=len))
        assert float(row.diameter_largest) == nx.diameter(largest)
        assert float(row.geodesic_distance_largest) == pytest.approx(
            nx.average_shortest_path_length(largest), rel=1e-12
        )
        assert int(row.triangles) == sum(nx.triangles(graph).values()) // 3
        assert float(row.clustering) == pytest.approx(nx.average_clustering(graph), abs=1e-14)
        assert float(row.transitivity) == pytest.approx(nx.transitivity(graph), abs=1e-14)


def test_box_counts_match_plain_implementations(dem_packing_file, dem_metrics):
    # analyze_packing reads its distances from the distance table on a network of this size
    contacts = bulk_contacts(dem_packing_file)
    packing = load_packing(dem_packing_file)
    for f in THRESHOLDS:
        csr = contacts.network(f)
        graph, _ = networkx_network(packing, f)
        nodes = contacts.grain.tolist()  # vertex v of the CSR graph is grain nodes[v]
        graph.add_nodes_from(nodes)
        order = greedy_node_order(csr, 0)
        row = dem_metrics.sel(f=f)
        np.testing.assert_array_equal(
            row.box_count.values, greedy_reference(graph, nodes, order, BOX_SIZES)
        )
        best = np.minimum(cbb_reference(csr, BOX_SIZES, 0), cbb_reference(csr, BOX_SIZES, 1))
        np.testing.assert_array_equal(row.box_count_cbb.values, best)


def test_mass_profiles_match_direct_counts(dem_packing_file, dem_metrics):
    # <M(R)>: same-cluster nodes within R of a node, over the centres at least R from the nearest
    # wall-grain centre; <M(l)>: nodes within l edges, over the centres at least l b from it
    packing = load_packing(dem_packing_file)
    bulk = packing["wall"].values == 0
    position = packing["position"].values
    gap = np.linalg.norm(position[bulk][:, None] - position[~bulk][None], axis=2).min(axis=1)
    boundary = dict(zip(np.flatnonzero(bulk).tolist(), gap.tolist(), strict=True))
    pair = np.linalg.norm(position[:, None] - position[None], axis=2)
    graph_zero, _ = networkx_network(packing, 0.0)
    longest = max(pair[u, v] for u, v in graph_zero.edges)
    for f in (0.0, 1.0):
        graph, _ = networkx_network(packing, f)
        row = dem_metrics.sel(f=f)
        cluster = {
            v: c for c, members in enumerate(nx.connected_components(graph)) for v in members
        }
        nodes = np.array(sorted(graph.nodes))
        for a, radius in enumerate(row.R.values):
            centres = [i for i in nodes if boundary[i] >= radius]
            assert int(row.mass_profile_centres[a]) == len(centres)
            if not centres:
                continue
            counts = [
                sum(cluster[j] == cluster[i] for j in nodes[pair[i, nodes] <= radius])
                for i in centres
            ]
            assert float(row.mass_profile[a]) == pytest.approx(np.mean(counts), rel=1e-12)
        lengths = {i: nx.single_source_shortest_path_length(graph, i) for i in nodes}
        for a, length in enumerate(row.l.values):
            centres = [i for i in nodes if boundary[i] >= length * longest]
            assert int(row.mass_profile_chemical_centres[a]) == len(centres)
            if centres:
                counts = [sum(d <= length for d in lengths[i].values()) for i in centres]
                assert float(row.mass_profile_chemical[a]) == pytest.approx(
                    np.mean(counts), rel=1e-12
                )
