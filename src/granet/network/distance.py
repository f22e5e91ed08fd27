"""Geodesic distances of a contact network: all-pairs breadth-first search, 64 sources per word.

The geodesic (chemical) distance l_ij is the smallest number of edges joining i and j (Arévalo,
Zuriguel & Maza 2007, section 3.2). All of them are needed for the mean geodesic distance and the
diameter, but only their *histogram* is kept: h(d) = number of ordered pairs (i, j), i != j, at
distance d. Memory is O(n) whatever the size.

Algorithm: bit-parallel multi-source BFS. Sources are processed 512 or 1024 at a time (8 or 16
uint64 words per vertex); bit b of ``visited[v]`` and ``frontier[v]`` says whether vertex v has
been reached by / lies on the current BFS front of source b. One level step is
``next[v] = OR_{u ~ v} frontier[u] & ~visited[v]`` over the vertices adjacent to the front only,
and the pairs found at distance d are the population count of the new front. Batches are made
of *compact* groups of sources (grown by BFS, see :func:`compact_source_order`) so that their
fronts overlap and each word operation advances many searches at once. See e.g. M. Then et al.,
"The more the merrier: efficient multi-source graph traversal", PVLDB 8, 449 (2014).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from llvmlite import ir
from numba import njit, types
from numba.extending import intrinsic

from granet.network.graph import CSRGraph

WORD_BITS = 64
#: unsigned index type (no negative-index wraparound code in the hot loops)
U = np.uint64


@intrinsic
def _popcount(typingctx, value):
    """Population count of a uint64 (LLVM ctpop: one POPCNT instruction where available)."""
    if value != types.uint64:
        return None
    signature = types.uint64(types.uint64)

    def codegen(context, builder, sig, args):
        function = builder.module.declare_intrinsic("llvm.ctpop", [ir.IntType(64)])
        return builder.call(function, args)

    return signature, codegen


@njit(cache=True, nogil=True)
def popcount(value):
    """Number of set bits of a uint64."""
    # numba passes the typing context of the intrinsic itself: the kernel gives only the value
    return _popcount(value)  # type: ignore[call-arg]


@njit(cache=True, nogil=True)
def _compact_source_order(indptr, indices, group):
    """Order the nodes so that consecutive runs of ``group`` form compact blobs.

    Each blob is grown by BFS from the smallest unassigned node through unassigned nodes until
    the run holds ``group`` nodes; an exhausted blob is continued from the next unassigned node.
    """
    n = indptr.size - 1
    assigned = np.zeros(n, dtype=np.bool_)
    queued = np.zeros(n, dtype=np.int64)
    order = np.empty(n, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    n_order = 0
    stamp = 0
    for seed in range(n):
        if assigned[seed] or indptr[seed + 1] == indptr[seed]:
            continue
        stamp += 1
        queue[0] = seed
        queued[seed] = stamp
        head = 0
        tail = 1
        while head < tail:
            u = queue[head]
            head += 1
            assigned[u] = True
            order[n_order] = u
            n_order += 1
            if n_order % group == 0:
                # run complete: the rest of this queue is released and grows later blobs
                break
            for p in range(indptr[u], indptr[u + 1]):
                v = indices[p]
                if not assigned[v] and queued[v] != stamp:
                    queued[v] = stamp
                    queue[tail] = v
                    tail += 1
    return order[:n_order].copy()


def compact_source_order(graph: CSRGraph, group: int = WORD_BITS) -> np.ndarray:
    """All nodes (degree >= 1) ordered in compact runs of ``group`` nodes (int64 array)."""
    return _compact_source_order(graph.indptr, graph.indices, group)


def node_graph(graph: CSRGraph, vertices: np.ndarray) -> CSRGraph:
    """The network on the given nodes, node ``vertices[a]`` renumbered ``a``.

    ``vertices`` must hold every node of ``graph`` (each once). Each row keeps the neighbour
    order of the original row (ascending original index, not ascending new index), so a search
    on the result visits the nodes in the same order as on ``graph``.
    """
    vertices = np.asarray(vertices, dtype=np.int64)
    position = np.full(graph.n_vertices, -1, dtype=np.int64)
    position[vertices] = np.arange(vertices.size)
    degree = graph.degree[vertices]
    indptr = np.zeros(vertices.size + 1, dtype=np.int64)
    np.cumsum(degree, out=indptr[1:])
    entry = np.repeat(graph.indptr[vertices] - indptr[:-1], degree) + np.arange(indptr[-1])
    return CSRGraph(indptr=indptr, indices=position[graph.indices[entry]])


#: uint64 words per vertex: 64 * words sources advance together; larger networks gain from wider
#: batches (fronts overlap more), small and stringy ones from narrower ones
WORDS_SMALL = 8
WORDS_LARGE = 16
LARGE_CLUSTER = 1024


#: table entry for pairs farther apart than the table's depth (or in different clusters)
FAR = 255


@njit(cache=True, nogil=True, inline="always")
def _write_level(table, row, new_bits, v, start, level):
    """``table[row, start + b] = level`` for every bit b set in ``new_bits[v]`` (b = 64 w + bit)."""
    one = np.uint64(1)
    value = np.uint8(level)
    for w in range(new_bits.shape[1]):
        bits = new_bits[U(v), U(w)]
        base = start + WORD_BITS * w
        while bits != np.uint64(0):
            lowest = bits & (~bits + one)
            table[U(row), U(base) + popcount(lowest - one)] = value
            bits ^= lowest


@njit(cache=True, nogil=True)
def _distance_histograms(indptr, indices, sources, marked, words, table, table_depth, position):
    """h(d) over ordered pairs from ``sources``, and the same for the sources flagged ``marked``.

    Batches of 64 * ``words`` sources; bit t of word w of ``visited[v]`` says whether source
    64 w + t of the batch has reached v. One pass per level: every front vertex u ORs its new bits
    into its neighbours' ``visited`` and ``upcoming`` words (sources reaching v at this level
    through different u are at the same distance, so updating ``visited`` at once is exact).
    With ``table_depth`` > 0, ``table[a, b]`` (filled with FAR on entry) receives the distance
    between ``sources[a]`` and ``sources[b]`` wherever it is <= table_depth; ``position`` maps
    each vertex to its index in ``sources``.
    """
    n = indptr.size - 1
    visited = np.zeros((n, words), dtype=np.uint64)
    frontier = np.zeros((n, words), dtype=np.uint64)
    upcoming = np.zeros((n, words), dtype=np.uint64)
    in_next = np.zeros(n, dtype=np.bool_)
    reached_in = np.full(n, -1, dtype=np.int64)
    current = np.empty(n, dtype=np.int64)
    following = np.empty(n, dtype=np.int64)
    reached = np.empty(n, dtype=np.int64)
    mask = np.zeros(words, dtype=np.uint64)
    hist_all = np.zeros(n + 1, dtype=np.int64)
    hist_marked = np.zeros(n + 1, dtype=np.int64)
    zero = np.uint64(0)
    one = np.uint64(1)
    batch_size = WORD_BITS * words
    n_sources = sources.size
    for batch, start in enumerate(range(0, n_sources, batch_size)):
        stop = min(start + batch_size, n_sources)
        n_current = 0
        n_reached = 0
        mask[:] = zero
        for t in range(stop - start):
            s = sources[start + t]
            word = t // WORD_BITS
            bit = one << np.uint64(t % WORD_BITS)
            visited[s, word] = bit
            frontier[s, word] = bit
            current[n_current] = s
            n_current += 1
            reached[n_reached] = s
            n_reached += 1
            reached_in[s] = batch
            if marked[s]:
                mask[word] |= bit
            if table_depth > 0:
                table[start + t, start + t] = 0
        level = 0
        while n_current > 0:
            level += 1
            n_next = 0
            for a in range(n_current):
                u = U(current[U(a)])
                for p in range(indptr[u], indptr[u + U(1)]):
                    v = U(indices[U(p)])
                    any_new = zero
                    for w in range(words):
                        wu = U(w)
                        new = frontier[u, wu] & ~visited[v, wu]
                        visited[v, wu] |= new
                        upcoming[v, wu] |= new
                        any_new |= new
                    if any_new != zero and not in_next[v]:
                        in_next[v] = True
                        following[U(n_next)] = v
                        n_next += 1
            count_all = 0
            count_marked = 0
            for a in range(n_current):
                u = U(current[U(a)])
                for w in range(words):
                    frontier[u, U(w)] = zero
            for a in range(n_next):
                v = U(following[U(a)])
                in_next[v] = False
                if reached_in[v] != batch:
                    reached_in[v] = batch
                    reached[U(n_reached)] = v
                    n_reached += 1
                for w in range(words):
                    new = upcoming[v, U(w)]
                    count_all += popcount(new)
                    count_marked += popcount(new & mask[U(w)])
                if level <= table_depth:
                    _write_level(table, position[v], upcoming, v, start, level)
            hist_all[level] += count_all
            hist_marked[level] += count_marked
            frontier, upcoming = upcoming, frontier
            current, following = following, current
            n_current = n_next
        for a in range(n_reached):
            v = reached[a]
            for w in range(words):
                visited[v, w] = zero
    return hist_all, hist_marked


@dataclass(frozen=True)
class DistanceHistogram:
    """Histogram of geodesic distances and the quantities derived from it.

    Attributes
    ----------
    counts : int64 (D + 1,), counts[d] = number of ordered pairs (i, j), i != j, at distance d
        (counts[0] = 0); each unordered pair counts twice, which leaves means unchanged
    """

    counts: np.ndarray

    @property
    def n_pairs(self) -> int:
        """Number of unordered connected pairs, ``sum_d h(d) / 2``."""
        return int(self.counts.sum() // 2)

    @property
    def mean(self) -> float:
        """Mean geodesic distance ``l = sum_d d h(d) / sum_d h(d)``; NaN without connected pair."""
        total = self.counts.sum()
        if total == 0:
            return float("nan")
        return float((np.arange(self.counts.size) * self.counts).sum() / total)

    @property
    def diameter(self) -> float:
        """Diameter ``D = max {d : h(d) > 0}`` (as float); NaN without connected pair."""
        nonzero = np.flatnonzero(self.counts)
        return float(nonzero[-1]) if nonzero.size else float("nan")


def _trim(counts: np.ndarray) -> np.ndarray:
    nonzero = np.flatnonzero(counts)
    return counts[: (nonzero[-1] + 1 if nonzero.size else 1)].copy()


@dataclass(frozen=True)
class DistanceTable:
    """Geodesic distances up to a depth, as a dense table (for networks of a few thousand nodes).

    Attributes
    ----------
    values : uint8 (m, m) over the m nodes; ``values[position[i], position[j]]`` = l_ij where
        l_ij <= depth, :data:`FAR` otherwise (farther, or in another cluster)
    position : int64 (n,), row of each vertex in ``values``; -1 for vertices without edges. Rows
        follow :func:`compact_source_order`, so that nodes close in the network are close in memory
    depth : the largest distance stored (1 <= depth < FAR)
    graph : the network it was built from (checked by :meth:`check`: a table read on another
        network would give wrong boxes without any error)
    rows : the same network on its m nodes numbered as the rows (:func:`node_graph`), for
        kernels that read the table without going through ``position``
    vertex : int64 (m,), the vertex of each row (``position[vertex[a]] == a``)
    """

    values: np.ndarray
    position: np.ndarray
    depth: int
    graph: CSRGraph
    rows: CSRGraph
    vertex: np.ndarray

    def check(self, graph: CSRGraph, depth: int) -> None:
        """Raise ValueError unless the table fits ``graph`` and holds distances up to ``depth``."""
        n = graph.n_vertices
        m = graph.n_nodes
        if (
            self.values.shape != (m, m)
            or self.values.dtype != np.uint8
            or self.position.shape != (n,)
        ):
            raise ValueError(f"distance table must be uint8 of shape ({m}, {m}) with {n} positions")
        if graph is not self.graph and not (
            np.array_equal(graph.indptr, self.graph.indptr)
            and np.array_equal(graph.indices, self.graph.indices)
        ):
            raise ValueError("distance table was built from another network")
        if self.depth < depth:
            raise ValueError(f"distance table holds depth {self.depth}, {depth} needed")

    def distance(self, i: int, j: int) -> int:
        """l_ij if it is <= depth, else FAR (also for a vertex without edges)."""
        a, b = self.position[i], self.position[j]
        return FAR if a < 0 or b < 0 else int(self.values[a, b])


#: largest vertex count for which :func:`analyze_packing` builds a :class:`DistanceTable`
#: (n^2 bytes: 16 MiB at the limit); larger networks use bounded BFS (same results)
TABLE_MAX_VERTICES = 4096


def distance_histograms(
    graph: CSRGraph, marked: np.ndarray | None = None
) -> tuple[DistanceHistogram, DistanceHistogram]:
    """All-pairs geodesic distance histograms by bit-parallel multi-source BFS.

    Parameters
    ----------
    graph : the network
    marked : bool (n,) flags a subset of nodes (e.g. the largest cluster); None marks none

    Returns
    -------
    (over all nodes, over the marked nodes as sources). If the marked set is a union of clusters
    the second histogram is exactly that of the subgraph it induces.

    Cost: O((n / 64) * (n + E)) word operations at worst, far less on spatial networks because
    compact source groups share their fronts; memory O(n).
    """
    every, largest, _ = distances_and_table(graph, marked, 0)
    return every, largest


def distances_and_table(
    graph: CSRGraph, marked: np.ndarray | None = None, table_depth: int = 0
) -> tuple[DistanceHistogram, DistanceHistogram, DistanceTable | None]:
    """:func:`distance_histograms` and, from the same searches, a :class:`DistanceTable`.

    With ``table_depth`` = 0 no table is built (None is returned, memory O(n)); otherwise the
    table holds every distance <= ``table_depth`` (< :data:`FAR`) and costs m^2 bytes (m nodes).
    """
    n = graph.n_vertices
    if marked is None:
        marked = np.zeros(n, dtype=np.bool_)
    marked = np.ascontiguousarray(marked, dtype=np.bool_)
    if marked.shape != (n,):
        raise ValueError(f"marked must have shape ({n},), got {marked.shape}")
    table_depth = int(table_depth)
    if not 0 <= table_depth < FAR:
        raise ValueError(f"table_depth must be in 0..{FAR - 1}, got {table_depth}")
    biggest = int(np.count_nonzero(marked)) or graph.n_nodes
    words = WORDS_LARGE if biggest >= LARGE_CLUSTER else WORDS_SMALL
    sources = compact_source_order(graph, WORD_BITS * words)
    position = np.full(n, -1, dtype=np.int64)
    position[sources] = np.arange(sources.size)
    # the searches run on the nodes renumbered in source order: a batch's fronts then lie close
    # in memory (same histograms and table, which are sums and entries over pairs)
    rows = node_graph(graph, sources)
    order = np.arange(sources.size)
    m = sources.size if table_depth else 0
    table = np.full((m, m), FAR, dtype=np.uint8)
    hist_all, hist_marked = _distance_histograms(
        rows.indptr, rows.indices, order, marked[sources], words, table, table_depth, order
    )
    distances = None
    if table_depth:
        distances = DistanceTable(table, position, table_depth, graph, rows, sources)
    return DistanceHistogram(_trim(hist_all)), DistanceHistogram(_trim(hist_marked)), distances


def distance_table(graph: CSRGraph, depth: int) -> DistanceTable:
    """Every geodesic distance up to ``depth`` (1 <= depth < FAR) as a :class:`DistanceTable`."""
    if int(depth) < 1:
        raise ValueError(f"depth must be >= 1, got {depth}")
    table = distances_and_table(graph, None, depth)[2]
    if table is None:  # a depth >= 1 always builds the table
        raise RuntimeError(f"no distance table was built at depth {depth}")
    return table
