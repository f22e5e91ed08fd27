"""The contact network at a force threshold as a GraphML file (networkx, Gephi, igraph)."""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from granet.io import atomic_output


def write_graphml(packing: xr.Dataset | str | Path, path: str | Path, threshold: float) -> Path:
    """Write the network at f/<F> = ``threshold`` (:func:`granet.network.threshold_graph`:
    bulk grains with an edge, bulk–bulk contacts with F > f <F>) as GraphML, atomically.

    Node ids are the packing's grain indices; node attributes ``x``, ``y``, ``radius`` [d],
    ``wall``; edge attributes ``normal_force`` (and ``tangential_force`` when the packing has
    it); graph attributes ``mean_force``, ``threshold``, ``n_bulk``. ``networkx.read_graphml(path,
    node_type=int)`` reads it back.
    """
    import networkx as nx

    from granet.network.graph import threshold_graph

    graph = threshold_graph(packing, threshold)
    with atomic_output(path) as tmp:
        nx.write_graphml(graph, tmp)
    return Path(path)
