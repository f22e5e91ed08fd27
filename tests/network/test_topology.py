"""Persistent homology of the force filtration: diagrams against hand results and union-find."""

from __future__ import annotations

from pathlib import Path

import networkx as nx
import numpy as np
import pytest

from granet.network import analyze_packing, bulk_contacts
from granet.network.clusters import connected_components
from granet.network.graph import BulkContacts, csr_to_networkx
from granet.network.synthetic import lattice_packing
from granet.network.topology import (
    betti_curves,
    diagram_betti,
    force_diagram,
    force_simplex_tree,
)

REFERENCE = Path("/work/studyrun/results/packings")
THRESHOLDS = np.round(np.arange(0.0, 3.001, 0.05), 3)


def make_contacts(first, second, force, mean_force=1.0) -> BulkContacts:
    """A BulkContacts from a contact list (positions unused by the topology code)."""
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    n = int(max(first.max(), second.max())) + 1
    return BulkContacts(
        grain=np.arange(n),
        position=np.zeros((n, 2)),
        radius=np.full(n, 0.5),
        wall_position=np.zeros((0, 2)),
        first=np.minimum(first, second),
        second=np.maximum(first, second),
        normal_force=np.asarray(force, dtype=np.float64) * mean_force,
        tangential_force=np.zeros(first.size),
        mean_force=float(mean_force),
        attrs={},
        source="",
    )


def union_find_pairs(contacts: BulkContacts) -> list[tuple[float, float]]:
    """β0 pairs of the superlevel filtration by a plain union-find (elder rule), an oracle."""
    force = contacts.normal_force / contacts.mean_force
    parent: dict[int, int] = {}
    birth: dict[int, float] = {}

    def root(v):
        while parent[v] != v:
            parent[v] = parent[parent[v]]
            v = parent[v]
        return v

    pairs = []
    for c in np.argsort(-force, kind="stable"):
        value = float(force[c])
        ends = []
        for v in (int(contacts.first[c]), int(contacts.second[c])):
            if v not in parent:
                parent[v] = v
                birth[v] = value
            ends.append(root(v))
        a, b = ends
        if a == b:
            continue
        # elder rule: the component born at the smaller force dies here
        young, old = (a, b) if birth[a] < birth[b] else (b, a)
        if birth[young] > value:
            pairs.append((birth[young], value))
        parent[young] = old
    # essential components die at f = 0 (one born at F = 0 has zero persistence)
    pairs += [(birth[v], 0.0) for v in parent if root(v) == v and birth[v] > 0]
    return sorted(pairs)


def packings():
    """(label, BulkContacts): two lattice packings, and the reference DEM packings if present."""
    out = [
        ("lattice-400", bulk_contacts(lattice_packing(400, seed=11))),
        ("lattice-2000", bulk_contacts(lattice_packing(2000, seed=3))),
    ]
    for sample in "ABCDE":
        path = REFERENCE / sample / "N2048" / "seed0.nc"
        if path.exists():
            out.append((f"{sample}-2048", bulk_contacts(path)))
    return out


PACKINGS = packings()


def test_hand_built_complex():
    # a square 0-1-2-3 (forces 5, 4, 3, 2), its diagonal 1-3 (force 1) closing two triangles,
    # a second component 4-5 (1.5) joined to the first by 3-4 (0.5); <F> = 2 checks the units
    contacts = make_contacts(
        [0, 1, 2, 0, 4, 1, 3], [1, 2, 3, 3, 5, 3, 4], [5, 4, 3, 2, 1.5, 1, 0.5], mean_force=2.0
    )
    diagram = force_diagram(contacts)
    # the square's loop is born at 2 and filled by the triangles at 1; the component born at
    # 1.5 is the younger one when 3-4 enters at 0.5; the component born at 5 is essential
    np.testing.assert_array_equal(diagram.pairs(0), [[5.0, 0.0], [1.5, 0.5]])
    np.testing.assert_array_equal(diagram.pairs(1), [[2.0, 1.0]])
    assert (diagram.n_vertices, diagram.n_edges, diagram.n_triangles) == (6, 7, 2)
    tree = force_simplex_tree(contacts.first, contacts.second, contacts.normal_force / 2.0)
    assert tree.filtration([0]) == -5.0 and tree.filtration([3]) == -3.0
    assert tree.filtration([0, 1, 3]) == -1.0 and tree.filtration([4]) == -1.5


def test_essential_loop_dies_at_zero():
    # a square with no diagonal: its loop is never filled
    diagram = force_diagram(make_contacts([0, 1, 2, 0], [1, 2, 3, 3], [4, 3, 2, 1]))
    np.testing.assert_array_equal(diagram.pairs(1), [[1.0, 0.0]])
    np.testing.assert_array_equal(diagram.pairs(0), [[4.0, 0.0]])


def test_k4_is_refused():
    first, second = zip(*[(0, 1), (0, 2), (0, 3), (1, 2), (1, 3), (2, 3)], strict=True)
    with pytest.raises(ValueError, match="K4"):
        force_diagram(make_contacts(first, second, np.arange(1.0, 7.0)))


@pytest.mark.parametrize(("label", "contacts"), PACKINGS, ids=[p[0] for p in PACKINGS])
def test_no_k4_in_packings(label, contacts):
    graph = csr_to_networkx(contacts.network(0.0), with_isolated=False)
    assert not any(len(c) >= 4 for c in nx.find_cliques(graph)), label


@pytest.mark.parametrize(("label", "contacts"), PACKINGS, ids=[p[0] for p in PACKINGS])
def test_beta0_pairs_equal_union_find(label, contacts):
    diagram = force_diagram(contacts)
    gudhi_pairs = sorted(map(tuple, diagram.pairs(0).tolist()))
    assert gudhi_pairs == union_find_pairs(contacts), label


@pytest.mark.parametrize(("label", "contacts"), PACKINGS, ids=[p[0] for p in PACKINGS])
def test_betti_curves_against_clusters_networkx_and_the_diagram(label, contacts):
    beta_0, beta_1 = betti_curves(contacts, THRESHOLDS)
    diagram = force_diagram(contacts)
    for i, f in enumerate(THRESHOLDS):
        graph = contacts.network(float(f))
        assert beta_0[i] == connected_components(graph).count
        g = csr_to_networkx(graph, with_isolated=False)
        assert beta_0[i] == nx.number_connected_components(g)
        triangles = sum(nx.triangles(g).values()) // 3
        assert beta_1[i] == len(nx.cycle_basis(g)) - triangles
        assert beta_1[i] == g.number_of_edges() - g.number_of_nodes() + beta_0[i] - triangles
    # GUDHI's diagram gives the same Betti numbers at f > 0, and at f = 0 unless a contact has
    # F = 0 (what it adds at f = 0 has zero persistence)
    check = THRESHOLDS > 0 if np.any(contacts.normal_force == 0) else THRESHOLDS >= 0
    np.testing.assert_array_equal(diagram_betti(diagram, THRESHOLDS, 0)[check], beta_0[check])
    np.testing.assert_array_equal(diagram_betti(diagram, THRESHOLDS, 1)[check], beta_1[check])
    assert np.all(diagram.birth > diagram.death) and np.all(diagram.death >= 0)


def test_dem_packing_betti_and_union_find(dem_packing_file):
    contacts = bulk_contacts(dem_packing_file)
    diagram = force_diagram(contacts)
    assert sorted(map(tuple, diagram.pairs(0).tolist())) == union_find_pairs(contacts)
    beta_0, beta_1 = betti_curves(contacts, THRESHOLDS)
    positive = THRESHOLDS > 0
    np.testing.assert_array_equal(diagram_betti(diagram, THRESHOLDS, 0)[positive], beta_0[positive])
    np.testing.assert_array_equal(diagram_betti(diagram, THRESHOLDS, 1)[positive], beta_1[positive])


def test_analyze_packing_carries_betti_and_diagram(packing_file):
    thresholds = [0.0, 0.5, 1.0, 1.5, 100.0]
    metrics = analyze_packing(packing_file, thresholds)
    contacts = bulk_contacts(packing_file)
    beta_0, beta_1 = betti_curves(contacts, thresholds)
    np.testing.assert_array_equal(metrics["betti_0"].values, beta_0)
    np.testing.assert_array_equal(metrics["betti_1"].values, beta_1)
    assert metrics["betti_0"].dtype == np.int64
    diagram = force_diagram(contacts)
    np.testing.assert_array_equal(metrics["diagram_birth"].values, diagram.birth)
    np.testing.assert_array_equal(metrics["diagram_death"].values, diagram.death)
    np.testing.assert_array_equal(metrics["diagram_homology"].values, diagram.homology)
    assert metrics.sizes["pair"] == diagram.birth.size > 0
    assert metrics["betti_0"].sel(f=100.0) == 0 and metrics["betti_1"].sel(f=100.0) == 0


def test_missing_gudhi_names_the_install_command(monkeypatch):
    import sys

    from granet.network.topology import import_gudhi

    monkeypatch.setitem(sys.modules, "gudhi", None)  # an import of gudhi now fails
    with pytest.raises(ImportError, match="pip install gudhi"):
        import_gudhi()
