"""Third-order loops (triangles), local clustering and transitivity of a contact network.

A third-order loop is a closed walk of three steps, i.e. a triangle of mutually touching grains
(Arévalo, Zuriguel & Maza 2007, section 3.6). Their number is ``T = trace(A^3) / 6``; it is
counted here without forming A^3, by intersecting the sorted neighbour lists of the two end points
of every edge (O(sum_v k_v^2)).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from granet.network.graph import CSRGraph


@njit(cache=True, nogil=True)
def _triangles_per_vertex(indptr, indices):
    n = indptr.size - 1
    per_vertex = np.zeros(n, dtype=np.int64)
    for v in range(n):
        for p in range(indptr[v], indptr[v + 1]):
            u = indices[p]
            if u <= v:
                continue
            # common neighbours w > u of v and u: each triangle v < u < w is found exactly once
            a = indptr[v]
            a_end = indptr[v + 1]
            b = indptr[u]
            b_end = indptr[u + 1]
            while a < a_end and b < b_end:
                wa = indices[a]
                wb = indices[b]
                if wa < wb:
                    a += 1
                elif wb < wa:
                    b += 1
                else:
                    if wa > u:
                        per_vertex[v] += 1
                        per_vertex[u] += 1
                        per_vertex[wa] += 1
                    a += 1
                    b += 1
    return per_vertex


def triangles_per_vertex(graph: CSRGraph) -> np.ndarray:
    """Number of triangles t_v each vertex belongs to (int64 (n,)); ``sum_v t_v = 3 T``."""
    return _triangles_per_vertex(graph.indptr, graph.indices)


@dataclass(frozen=True)
class LoopStatistics:
    """Triangles and clustering of a network.

    Attributes
    ----------
    triangles : T = trace(A^3) / 6 = (1/3) sum_v t_v
    clustering : average local clustering over the nodes,
        ``C = (1/n_nodes) sum_v c_v`` with ``c_v = 2 t_v / (k_v (k_v - 1))`` and ``c_v = 0`` for
        k_v < 2 (networkx ``average_clustering`` convention, count_zeros=True); NaN without nodes
    transitivity : ``3 T / (number of connected triples) = 3 T / sum_v k_v (k_v - 1) / 2``
        (networkx convention: 0 when there is no connected triple); NaN without nodes
    """

    triangles: int
    clustering: float
    transitivity: float


def loop_statistics(graph: CSRGraph) -> LoopStatistics:
    """Triangles, average clustering and transitivity of ``graph``.

    References: D. J. Watts & S. H. Strogatz, Nature 393, 440 (1998) (local clustering);
    M. E. J. Newman, SIAM Review 45, 167 (2003), eq. (3) (transitivity);
    K.-I. Goh et al., PNAS 99, 12583 (2002) (loops from the trace of A^3).
    """
    per_vertex = triangles_per_vertex(graph)
    degree = graph.degree
    node = degree > 0
    triangles = int(per_vertex.sum() // 3)
    n_nodes = int(np.count_nonzero(node))
    if n_nodes == 0:
        return LoopStatistics(triangles, float("nan"), float("nan"))
    pairs = degree * (degree - 1)
    local = np.zeros(degree.size, dtype=np.float64)
    has_pairs = degree >= 2
    local[has_pairs] = 2.0 * per_vertex[has_pairs] / pairs[has_pairs]
    clustering = float(local[node].sum() / n_nodes)
    triples = int(pairs.sum() // 2)
    transitivity = 3.0 * triangles / triples if triples else 0.0
    return LoopStatistics(triangles, clustering, float(transitivity))
