"""Threshold networks: bulk contacts only, F > f <F>, CSR arrays, networkx export."""

from __future__ import annotations

import numpy as np
import pytest

from granet.io import GranetFileError
from granet.network.graph import (
    bulk_contacts,
    csr_from_edges,
    csr_from_networkx,
    csr_to_networkx,
    threshold_graph,
)
from granet.network.synthetic import lattice_packing

from .graphs import random_graphs


def test_walls_never_enter_and_mean_force_is_bulk_only(packing_file):
    import xarray as xr

    ds = xr.open_dataset(packing_file).load()
    wall = ds["wall"].values == 1
    ci, cj = ds["contact_i"].values, ds["contact_j"].values
    bulk_pair = ~wall[ci] & ~wall[cj]
    assert np.any(~bulk_pair), "fixture must have wall contacts to exclude"
    contacts = bulk_contacts(packing_file)
    assert contacts.n_bulk == np.count_nonzero(~wall)
    assert contacts.normal_force.size == np.count_nonzero(bulk_pair)
    assert contacts.mean_force == pytest.approx(ds["normal_force"].values[bulk_pair].mean())
    assert contacts.mean_force != pytest.approx(ds["normal_force"].values.mean())
    wall_grains = set(np.flatnonzero(wall).tolist())
    graph = threshold_graph(packing_file, 0.0)
    assert not wall_grains & set(graph.nodes)


def test_threshold_rule(packing_file):
    contacts = bulk_contacts(packing_file)
    for f in (0.0, 0.3, 1.0, 2.5):
        graph = threshold_graph(contacts, f)
        expected = contacts.normal_force > f * contacts.mean_force if f > 0 else None
        n_expected = contacts.normal_force.size if f == 0 else np.count_nonzero(expected)
        assert graph.number_of_edges() == n_expected
        assert all(d["normal_force"] > f * contacts.mean_force for *_, d in graph.edges(data=True))
        assert all(graph.degree(v) >= 1 for v in graph.nodes)
        assert graph.graph["mean_force"] == contacts.mean_force
    nested = [contacts.network(f).n_edges for f in np.linspace(0, 3, 13)]
    assert nested == sorted(nested, reverse=True)


def test_zero_force_contacts_are_edges_only_at_f_zero():
    ds = lattice_packing(60, seed=4)
    force = ds["normal_force"].values.copy()
    force[:5] = 0.0
    ds["normal_force"] = ("contact", force)
    contacts = bulk_contacts(ds)
    assert contacts.network(0.0).n_edges == contacts.normal_force.size
    above = contacts.normal_force > 1e-9 * contacts.mean_force
    assert contacts.network(1e-9).n_edges == np.count_nonzero(above)
    assert contacts.network(1e-9).n_edges < contacts.normal_force.size


def test_node_and_edge_attributes(packing_file):
    import xarray as xr

    ds = xr.open_dataset(packing_file).load()
    graph = threshold_graph(packing_file, 0.5)
    ci, cj = ds["contact_i"].values, ds["contact_j"].values
    lookup = {(a, b): k for k, (a, b) in enumerate(zip(ci.tolist(), cj.tolist(), strict=True))}
    for a, b, data in graph.edges(data=True):
        k = lookup[(min(a, b), max(a, b))]
        assert data["normal_force"] == ds["normal_force"].values[k]
        assert data["tangential_force"] == ds["tangential_force"].values[k]
    for v, data in graph.nodes(data=True):
        assert (data["x"], data["y"]) == tuple(ds["position"].values[v])
        assert data["radius"] == ds["radius"].values[v]
        assert data["wall"] == ds["wall"].values[v] == 0


def test_threshold_graph_writes_as_graphml_and_gexf(packing_file, tmp_path):
    import networkx as nx

    graph = threshold_graph(packing_file, 1.0)
    nx.write_graphml(graph, tmp_path / "g.graphml")
    nx.write_gexf(graph, tmp_path / "g.gexf")
    back = nx.read_graphml(tmp_path / "g.graphml", node_type=int)
    assert sorted(back.nodes) == sorted(graph.nodes)
    assert back.number_of_edges() == graph.number_of_edges()
    for a, b, data in graph.edges(data=True):
        assert back.edges[a, b]["normal_force"] == data["normal_force"]
    for v, data in graph.nodes(data=True):
        assert back.nodes[v]["x"] == data["x"] and back.nodes[v]["radius"] == data["radius"]


def test_negative_or_nan_threshold_is_refused(packing_file):
    for bad in (-1.0, np.nan, np.inf):
        with pytest.raises(ValueError, match="threshold"):
            threshold_graph(packing_file, bad)


def test_missing_file_is_named(tmp_path):
    with pytest.raises(GranetFileError, match="nothing.nc"):
        threshold_graph(tmp_path / "nothing.nc", 0.0)


def test_csr_round_trip_and_sorted_rows():
    for graph in random_graphs(8):
        csr, nodes = csr_from_networkx(graph)
        assert nodes == list(graph.nodes)
        back = csr_to_networkx(csr)
        assert set(back.nodes) == set(graph.nodes)
        assert {frozenset(e) for e in back.edges} == {frozenset(e) for e in graph.edges}
        for v in range(csr.n_vertices):
            row = csr.indices[csr.indptr[v] : csr.indptr[v + 1]]
            assert np.all(np.diff(row) > 0)
        assert csr.n_edges == graph.number_of_edges()
        np.testing.assert_array_equal(csr.degree, [graph.degree(v) for v in nodes])


def test_csr_refuses_bad_edge_lists():
    with pytest.raises(ValueError, match="self loop"):
        csr_from_edges(3, [0, 1], [1, 1])
    with pytest.raises(ValueError, match="repeated"):
        csr_from_edges(3, [0, 1], [1, 0])
    with pytest.raises(ValueError, match="outside"):
        csr_from_edges(3, [0], [3])


def test_repeated_contact_in_packing_is_refused():
    ds = lattice_packing(40, seed=1)
    doubled = ds.isel(contact=np.r_[np.arange(ds.sizes["contact"]), 0])
    with pytest.raises(ValueError, match="more than one contact"):
        bulk_contacts(doubled)
