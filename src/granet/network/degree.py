"""Degree distribution P(k) and mean degree <k> of a contact network.

The degree k_v of a node is its number of edges (contacts above the threshold). Averages run over
the *nodes* (vertices with k >= 1), as in Arévalo, Zuriguel & Maza (2007), section 3.1, so
P(0) = 0 always and grains without an edge do not enter.
"""

from __future__ import annotations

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
