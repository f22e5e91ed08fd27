"""The contact network at a force threshold as a GraphML file (networkx, Gephi, igraph)."""

from __future__ import annotations

from pathlib import Path

import xarray as xr

from granet.io import PARTICLE_ID, atomic_output, load_packing, packing_box


def export_graph(packing: xr.Dataset | str | Path, threshold: float):
    """The network at f/<F> = ``threshold`` as written by :func:`write_graphml`: the graph of
    :func:`granet.network.threshold_graph` (bulk grains with an edge, bulk–bulk contacts with
    F > f <F>), with what the packing adds:

    * node attribute ``particle_id`` (int), the grain's id in its source (LAMMPS atom id, CSV
      ``id``), when the packing has ids;
    * graph attributes ``periodic`` (True), ``xlo``, ``xhi``, ``ylo``, ``yhi`` [d], when the
      packing has a periodic box.

    Every attribute is a number or a boolean, so ``nx.write_graphml`` and ``nx.write_gexf`` write
    the graph as it is.
    """
    from granet.network.graph import threshold_graph

    if not isinstance(packing, xr.Dataset):
        packing = load_packing(packing)
    graph = threshold_graph(packing, threshold)
    if PARTICLE_ID in packing:
        ids = packing[PARTICLE_ID].values
        # a Python int: networkx declares it as a GraphML long (64 bits), an np.int64 as an int
        for node, attributes in graph.nodes(data=True):
            attributes[PARTICLE_ID] = int(ids[node])
    box = packing_box(packing)
    if box is not None:
        xlo, xhi, ylo, yhi = (float(bound) for bound in box)
        graph.graph.update(periodic=True, xlo=xlo, xhi=xhi, ylo=ylo, yhi=yhi)
    return graph


def write_graphml(packing: xr.Dataset | str | Path, path: str | Path, threshold: float) -> Path:
    """Write the network at f/<F> = ``threshold`` (:func:`export_graph`) as GraphML, atomically.

    Node ids are the packing's grain indices; node attributes ``x``, ``y``, ``radius`` [d],
    ``wall`` and, for a packing with ids, ``particle_id``; edge attributes ``normal_force`` (and
    ``tangential_force`` when the packing has it); graph attributes ``mean_force``,
    ``threshold``, ``n_bulk`` and, for a periodic packing, ``periodic``, ``xlo``, ``xhi``,
    ``ylo``, ``yhi``. ``networkx.read_graphml(path, node_type=int)`` reads it back.
    """
    import networkx as nx

    graph = export_graph(packing, threshold)
    with atomic_output(path) as tmp:
        nx.write_graphml(graph, tmp)
    return Path(path)
