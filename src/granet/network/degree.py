"""Degree distribution P(k) and mean degree <k> of a contact network.

The degree k_v of a node is its number of edges (contacts above the threshold). Averages run over
the *nodes* (vertices with k >= 1), as in Arévalo, Zuriguel & Maza (2007), section 3.1, so
P(0) = 0 always and grains without an edge do not enter.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granet.network.graph import CSRGraph


def degree_distribution(graph: CSRGraph, k_max: int | None = None) -> np.ndarray:
    """The degree distribution over the nodes.

    Formula: ``P(k) = #{v : k_v = k} / n_nodes`` for k = 0..k_max, nodes = vertices with k_v >= 1.

    Parameters
    ----------
    graph : the network
    k_max : length of the result minus one; None gives ``max k_v``. A node with k_v > k_max is
        an error (it would silently fall out of the normalisation).

    Returns
    -------
    float64 array (k_max + 1,); all NaN when the network has no node (P is undefined).

    Reference: M. E. J. Newman, SIAM Review 45, 167 (2003), section III.C.
    """
    degree = graph.degree
    node_degree = degree[degree > 0]
    largest = int(node_degree.max()) if node_degree.size else 0
    if k_max is None:
        k_max = largest
    if largest > k_max:
        raise ValueError(f"a node has degree {largest} > k_max = {k_max}")
    counts = np.bincount(node_degree, minlength=k_max + 1).astype(np.float64)
    if node_degree.size == 0:
        return np.full(k_max + 1, np.nan)
    return counts / node_degree.size


def mean_degree(graph: CSRGraph) -> float:
    """Mean degree over the nodes, ``<k> = 2 E / n_nodes``; NaN for a network with no node."""
    n_nodes = graph.n_nodes
    if n_nodes == 0:
        return float("nan")
    return 2.0 * graph.n_edges / n_nodes


@dataclass(frozen=True)
class InteriorDegree:
    """Degree statistics over the interior nodes: P(k) (k = 0..k_max), <k> and their number."""

    degree_distribution: np.ndarray
    mean_degree: float
    n_nodes: int


def interior_degree(graph: CSRGraph, interior: np.ndarray, k_max: int) -> InteriorDegree:
    """P(k) and <k> over the nodes (k_v >= 1) of ``graph`` inside the ``interior`` mask.

    Formula: ``P_int(k) = #{v interior : k_v = k} / n_int`` with n_int the interior nodes, and
    ``<k>_int = sum_{v interior} k_v / n_int``. The interior (grains farther than 2 d from every
    wall grain in :func:`granet.network.analyze_packing`) keeps out the boundary grains, which
    lose their wall contacts in the bulk network. NaN when there is no interior node.
    """
    interior = np.asarray(interior, dtype=bool)
    if interior.shape != (graph.n_vertices,):
        raise ValueError("interior must be a boolean mask over the vertices of the graph")
    degree = graph.degree[interior]
    node_degree = degree[degree > 0]
    if node_degree.size and int(node_degree.max()) > k_max:
        raise ValueError(f"a node has degree {int(node_degree.max())} > k_max = {k_max}")
    if node_degree.size == 0:
        return InteriorDegree(np.full(k_max + 1, np.nan), float("nan"), 0)
    counts = np.bincount(node_degree, minlength=k_max + 1).astype(np.float64)
    return InteriorDegree(
        counts / node_degree.size, float(node_degree.mean()), int(node_degree.size)
    )
