"""The contact network of a packing at a force threshold, as CSR arrays and as a networkx graph.

Definitions (Arévalo, Zuriguel & Maza 2007, section 3):

* Only *bulk* grains (``wall == 0``) and *bulk–bulk* contacts enter; wall grains and every contact
  touching a wall grain are dropped before anything else.
* The force scale is the mean normal force over bulk–bulk contacts,
  ``<F> = (1 / C) * sum_c F_c`` (C = number of bulk–bulk contacts, zero-force contacts included).
* At threshold ``f`` (given in units of <F>) the edges are the bulk–bulk contacts with
  ``F_c > f * <F>``; at ``f = 0`` every touching bulk pair is an edge (also those with F_c = 0).
* The nodes are the bulk grains with at least one edge. Grains with no edge are not nodes; the
  CSR arrays below still carry them (degree 0) so that grain indices stay fixed across thresholds.

The compiled kernels of :mod:`granet.network` work on :class:`CSRGraph`: ``indptr`` (n + 1,) and
``indices`` (2 E,), both int64, neighbours of each vertex sorted ascending, no self loops, no
multi-edges.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np
import xarray as xr

from granet.io import load_packing, packing_box, validate_packing

if TYPE_CHECKING:  # networkx is imported where it is used: a metric job never needs it
    import networkx as nx


@dataclass(frozen=True)
class CSRGraph:
    """An undirected simple graph on vertices ``0..n-1`` in compressed sparse row form.

    Attributes
    ----------
    indptr : int64 array (n + 1,); the neighbours of ``v`` are ``indices[indptr[v]:indptr[v+1]]``
    indices : int64 array (2 E,), sorted ascending within each row
    """

    indptr: np.ndarray
    indices: np.ndarray

    @property
    def n_vertices(self) -> int:
        """Number of vertices, nodes and isolated grains together."""
        return int(self.indptr.size - 1)

    @property
    def n_edges(self) -> int:
        """Number of undirected edges E."""
        return int(self.indices.size // 2)

    @property
    def degree(self) -> np.ndarray:
        """Degree k_v of every vertex (int64)."""
        return np.diff(self.indptr)

    @property
    def node_mask(self) -> np.ndarray:
        """True for the vertices with at least one edge (the nodes of the network)."""
        return self.degree > 0

    @property
    def n_nodes(self) -> int:
        """Number of nodes (vertices with degree >= 1)."""
        return int(np.count_nonzero(self.degree))


def csr_from_edges(n_vertices: int, first: np.ndarray, second: np.ndarray) -> CSRGraph:
    """Build a :class:`CSRGraph` from an undirected edge list.

    Parameters
    ----------
    n_vertices : number of vertices n
    first, second : integer arrays (E,) of edge end points in ``0..n-1``; each edge listed once

    Returns
    -------
    CSRGraph with rows sorted ascending (deterministic whatever the edge order).

    Raises
    ------
    ValueError for self loops, repeated edges or indices out of range.
    """
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    if first.shape != second.shape or first.ndim != 1:
        raise ValueError("edge end point arrays must be one-dimensional and of equal length")
    low = min(first.min(), second.min()) if first.size else 0
    high = max(first.max(), second.max()) if first.size else 0
    if first.size and (low < 0 or high >= n_vertices):
        raise ValueError(f"edge end points outside 0..{n_vertices - 1}")
    if np.any(first == second):
        raise ValueError("self loop in edge list")
    rows = np.concatenate([first, second])
    cols = np.concatenate([second, first])
    # one stable sort by (row, col) gives sorted rows
    order = np.lexsort((cols, rows))
    rows = rows[order]
    cols = cols[order]
    if rows.size > 1 and np.any((rows[1:] == rows[:-1]) & (cols[1:] == cols[:-1])):
        raise ValueError("repeated edge in edge list")
    indptr = np.zeros(n_vertices + 1, dtype=np.int64)
    np.cumsum(np.bincount(rows, minlength=n_vertices), out=indptr[1:])
    return CSRGraph(indptr=indptr, indices=cols)


def csr_from_networkx(graph: nx.Graph) -> tuple[CSRGraph, list]:
    """Convert a networkx graph to :class:`CSRGraph`.

    Returns
    -------
    (csr, nodes): vertex ``v`` of ``csr`` is ``nodes[v]``, nodes in ``graph.nodes`` order.
    Self loops are not allowed (the contact network has none).
    """
    nodes = list(graph.nodes)
    index = {node: v for v, node in enumerate(nodes)}
    if graph.number_of_edges():
        edges = np.array([(index[a], index[b]) for a, b in graph.edges], dtype=np.int64)
    else:
        edges = np.zeros((0, 2), dtype=np.int64)
    return csr_from_edges(len(nodes), edges[:, 0], edges[:, 1]), nodes


def csr_to_networkx(csr: CSRGraph, with_isolated: bool = True) -> nx.Graph:
    """The networkx graph of ``csr`` (vertex labels 0..n-1; isolated vertices kept if asked)."""
    import networkx as nx

    graph: nx.Graph[int] = nx.Graph()
    degree = csr.degree
    if with_isolated:
        graph.add_nodes_from(range(csr.n_vertices))
    else:
        graph.add_nodes_from(np.flatnonzero(degree > 0).tolist())
    rows = np.repeat(np.arange(csr.n_vertices), degree)
    upper = rows < csr.indices
    graph.add_edges_from(zip(rows[upper].tolist(), csr.indices[upper].tolist(), strict=True))
    return graph


@dataclass(frozen=True)
class BulkContacts:
    """The bulk part of a packing: bulk grains renumbered 0..N-1 and their bulk–bulk contacts.

    Attributes
    ----------
    grain : int64 (N,) index in the packing file of each bulk grain
    position : float64 (N, 2) disc centres [d]
    radius : float64 (N,) [d]
    wall_position : float64 (W, 2) centres of the wall grains [d] (for boundary distances)
    first, second : int64 (C,) bulk indices of each bulk–bulk contact (first < second)
    normal_force, tangential_force : float64 (C,) [m g]; tangential_force is NaN when the
        packing has none
    mean_force : <F>, mean normal force over the C bulk–bulk contacts [m g]
    attrs : the packing's global attributes
    source : file name of the packing, or "" for an in-memory dataset
    box : periodic bounds (xlo, xhi, ylo, yhi) [d] as float64 (4,), or None; with a box,
        ``position`` and ``wall_position`` are wrapped into it and every Euclidean measure uses
        minimum-image distances
    """

    grain: np.ndarray
    position: np.ndarray
    radius: np.ndarray
    wall_position: np.ndarray
    first: np.ndarray
    second: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    mean_force: float
    attrs: dict
    source: str
    box: np.ndarray | None = None

    @property
    def n_bulk(self) -> int:
        """N, the number of bulk grains."""
        return int(self.grain.size)

    def edge_mask(self, threshold: float) -> np.ndarray:
        """Contacts that are edges at ``threshold`` = f/<F>: ``F > f <F>``, all of them at f = 0."""
        threshold = check_threshold(threshold)
        if threshold == 0.0:
            return np.ones(self.normal_force.size, dtype=bool)
        return self.normal_force > threshold * self.mean_force

    def network(self, threshold: float) -> CSRGraph:
        """The threshold network at f/<F> = ``threshold`` on the N bulk grains."""
        keep = self.edge_mask(threshold)
        return csr_from_edges(self.n_bulk, self.first[keep], self.second[keep])


def check_threshold(threshold: float) -> float:
    """Return ``threshold`` as a float, refusing negative, NaN or infinite values."""
    value = float(threshold)
    if not np.isfinite(value) or value < 0:
        raise ValueError(f"force threshold f/<F> must be finite and >= 0, got {threshold!r}")
    return value


def mean_normal_force(force: np.ndarray) -> float:
    """<F> = (1 / C) sum_c F_c of finite forces (float64 (C,)), without overflow.

    The plain mean wherever it is finite, so that every result of ordinary forces stays
    bit-identical. Only where the sum overflows (forces near the largest float, e.g. 1e307 in
    an absurd unit) is it taken as max|F| * mean(F / max|F|): the same <F> to rounding, finite,
    and exactly proportional to a change of unit by a power of two, so f/<F> does not depend on
    the force unit.
    """
    force = np.asarray(force, dtype=np.float64)
    with np.errstate(over="ignore", invalid="ignore"):
        mean = float(force.mean())
    if np.isfinite(mean) or not np.all(np.isfinite(force)):
        return mean
    scale = float(np.abs(force).max())
    return float((force / scale).mean()) * scale


def bulk_contacts(packing: xr.Dataset | str | os.PathLike) -> BulkContacts:
    """Read a packing (file or dataset) and keep its bulk grains and bulk–bulk contacts.

    Parameters
    ----------
    packing : a packing file path or an ``xr.Dataset`` in the format of :mod:`granet.io`

    Returns
    -------
    BulkContacts, with <F> = mean normal force over bulk–bulk contacts. Reads only ``position``,
    ``radius``, ``contact_i``, ``contact_j``, ``normal_force`` and, when present, ``wall`` (else
    no wall grain), ``tangential_force`` (else NaN) and ``periodic_box`` (positions then wrapped
    into the box).

    Raises
    ------
    granet.io.GranetFileError for a missing, truncated or invalid file; ValueError for a packing
    with no bulk grain, no bulk–bulk contact, a non-positive <F> or a repeated contact.
    """
    if isinstance(packing, xr.Dataset):
        source = str(packing.encoding.get("source", ""))
        ds = validate_packing(packing, source or "<packing dataset>")
    else:
        source = str(packing)
        ds = load_packing(packing)
    label = source or "<packing dataset>"
    n_grain = ds.sizes["grain"]
    wall = np.asarray(ds["wall"].values) != 0 if "wall" in ds else np.zeros(n_grain, dtype=bool)
    bulk = np.flatnonzero(~wall)
    if bulk.size == 0:
        raise ValueError(f"{label}: packing has no bulk grain")
    renumber = np.full(wall.size, -1, dtype=np.int64)
    renumber[bulk] = np.arange(bulk.size)
    ci = np.asarray(ds["contact_i"].values, dtype=np.int64)
    cj = np.asarray(ds["contact_j"].values, dtype=np.int64)
    both_bulk = ~wall[ci] & ~wall[cj]
    first = renumber[ci[both_bulk]]
    second = renumber[cj[both_bulk]]
    low = np.minimum(first, second)
    high = np.maximum(first, second)
    normal_force = np.asarray(ds["normal_force"].values, dtype=np.float64)[both_bulk]
    if "tangential_force" in ds:
        tangential_force = np.asarray(ds["tangential_force"].values, dtype=np.float64)[both_bulk]
    else:
        tangential_force = np.full(normal_force.size, np.nan)
    if normal_force.size == 0:
        raise ValueError(f"{label}: packing has no bulk-bulk contact, <F> is undefined")
    pair_key = low * bulk.size + high
    if np.unique(pair_key).size != pair_key.size:
        raise ValueError(f"{label}: a pair of grains is listed as more than one contact")
    mean_force = mean_normal_force(normal_force)
    if not mean_force > 0:
        raise ValueError(f"{label}: mean bulk-bulk normal force <F> = {mean_force} is not positive")
    position = np.asarray(ds["position"].values, dtype=np.float64)
    box = packing_box(ds, label)
    if box is not None:
        position = wrap_into_box(position, box)
    return BulkContacts(
        grain=bulk,
        position=position[bulk],
        radius=np.asarray(ds["radius"].values, dtype=np.float64)[bulk],
        wall_position=position[wall],
        first=low,
        second=high,
        normal_force=normal_force,
        tangential_force=tangential_force,
        mean_force=mean_force,
        attrs=dict(ds.attrs),
        source=source,
        box=box,
    )


def wrap_into_box(position: np.ndarray, box: np.ndarray) -> np.ndarray:
    """Positions (n, 2) moved by whole box lengths into the periodic ``box`` (xlo, xhi, ylo,
    yhi): ``lo + (x - lo) mod L``, every coordinate then in ``[lo, hi)``."""
    low = np.array([box[0], box[2]], dtype=np.float64)
    length = np.array([box[1] - box[0], box[3] - box[2]], dtype=np.float64)
    wrapped = low + np.mod(np.asarray(position, dtype=np.float64) - low, length)
    # (x - lo) mod L can round up to L itself for x just below lo
    return np.where(wrapped >= low + length, low, wrapped)


def threshold_graph(packing: xr.Dataset | str | os.PathLike | BulkContacts, f: float) -> nx.Graph:
    """The contact network at force threshold ``f`` (in units of <F>) as a networkx graph.

    Parameters
    ----------
    packing : packing file, packing dataset, or :class:`BulkContacts`
    f : threshold f/<F> >= 0; edges are bulk–bulk contacts with ``F > f <F>`` (all at f = 0)

    Returns
    -------
    networkx.Graph whose nodes are the packing's grain indices (as in the file) of the bulk grains
    with at least one edge, with scalar node attributes ``x``, ``y``, ``radius`` [d] and ``wall``
    (0: the network holds bulk grains only), edge attributes ``normal_force`` and, when the
    packing has it, ``tangential_force`` [m g]. Graph attributes: ``mean_force`` (<F>),
    ``threshold`` (f), ``n_bulk`` (N). Every attribute is a number, so ``nx.write_graphml`` and
    ``nx.write_gexf`` write the graph as it is.
    """
    contacts = packing if isinstance(packing, BulkContacts) else bulk_contacts(packing)
    keep = contacts.edge_mask(f)
    import networkx as nx

    graph: nx.Graph[int] = nx.Graph(
        mean_force=contacts.mean_force, threshold=float(f), n_bulk=contacts.n_bulk
    )
    first = contacts.first[keep]
    second = contacts.second[keep]
    nodes = np.unique(np.concatenate([first, second]))
    for v in nodes.tolist():
        graph.add_node(
            int(contacts.grain[v]),
            x=float(contacts.position[v, 0]),
            y=float(contacts.position[v, 1]),
            radius=float(contacts.radius[v]),
            wall=0,
        )
    grain = contacts.grain
    tangential = contacts.tangential_force[keep]
    with_tangential = not np.all(np.isnan(tangential))
    for a, b, fn, ft in zip(
        grain[first].tolist(),
        grain[second].tolist(),
        contacts.normal_force[keep].tolist(),
        tangential.tolist(),
        strict=True,
    ):
        if with_tangential:
            graph.add_edge(a, b, normal_force=fn, tangential_force=ft)
        else:
            graph.add_edge(a, b, normal_force=fn)
    return graph
