"""Packing-like inputs for the network tests: synthetic lattice packings written as real files."""

from __future__ import annotations

import networkx as nx
import pytest

from granet.io import write_packing
from granet.network.synthetic import lattice_packing


@pytest.fixture(scope="session")
def packing_file(tmp_path_factory):
    """A 400-grain packing file (jittered triangular lattice, walls, Exp(1) forces)."""
    path = tmp_path_factory.mktemp("packings") / "lattice-400.nc"
    write_packing(lattice_packing(400, seed=11), path)
    return path


@pytest.fixture(scope="session")
def packing_files(tmp_path_factory):
    """Three packing files of different sizes and seeds."""
    folder = tmp_path_factory.mktemp("packings-many")
    paths = []
    for n_bulk, seed in ((120, 1), (300, 2), (700, 3)):
        path = folder / f"lattice-{n_bulk}-{seed}.nc"
        write_packing(lattice_packing(n_bulk, seed=seed), path)
        paths.append(path)
    return paths


def random_graphs(count: int = 12):
    """Random graphs of several families and densities (seeded), for comparisons with networkx."""
    graphs = []
    for seed in range(count):
        kind = seed % 4
        if kind == 0:
            graph = nx.gnm_random_graph(60 + 7 * seed, 70 + 9 * seed, seed=seed)
        elif kind == 1:
            graph = nx.random_geometric_graph(80 + 5 * seed, 0.13, seed=seed)
        elif kind == 2:
            graph = nx.gnp_random_graph(40 + seed, 0.08, seed=seed)
        else:
            graph = nx.random_regular_graph(3, 50 + 2 * seed, seed=seed)
        graphs.append(nx.convert_node_labels_to_integers(graph))
    return graphs
