"""Fractal dimensions of a contact network: mass (Euclidean and chemical) and box counting.

Definitions (Arévalo, Zuriguel & Maza 2007, section 3.5; C. Song, S. Havlin & H. A. Makse,
Nature 433, 392 (2005); C. Song, L. K. Gallos, S. Havlin & H. A. Makse, J. Stat. Mech. P03006
(2007)):

* Euclidean mass dimension d_M: ``M_i(R)`` = number of nodes of the cluster of node i whose centres
  lie within Euclidean distance R of the centre of i (i itself included); ``<M(R)>`` is its mean
  over the centres i; ``<M(R)> ∝ R^{d_M}``. Variant ``_all``: every node of the network within R is
  counted, whatever its cluster. To keep the discs outside the cell out of the average, centre i
  enters ``<M(R)>`` only if its distance to the boundary (nearest wall-grain centre) is >= R.
* Chemical mass dimension (cluster growing): ``M_i(l)`` = number of nodes within geodesic distance
  l of node i, ``<M(l)> ∝ l^{d_f}``; centre i enters ``<M(l)>`` only if its distance to the
  boundary is >= l * b with b the longest contact (centre distance) of the packing, so that the
  whole chemical ball lies in the cell.
* Box counting d_B: the smallest number N_B(l_B) of boxes of diameter < l_B (any two nodes of a
  box at geodesic distance <= l_B - 1) that cover all nodes; ``N_B ∝ l_B^{-d_B}``. The minimum is
  estimated by the two methods of Song et al. (2007): greedy colouring of the dual graph (i and j
  joined when l_ij >= l_B) and compact-box-burning (CBB). Both read the distances they need either
  from BFS bounded at depth l_B - 1 (memory O(n), any size) or, when given one, from a
  :class:`~granet.network.distance.DistanceTable` of the distances up to l_B,max - 1 (n^2 bytes;
  :func:`~granet.network.analyze_packing` builds it for networks of up to
  :data:`~granet.network.distance.TABLE_MAX_VERTICES` vertices). Both ways give the same boxes.
  Nodes of different clusters are at infinite distance, so a box never spans two clusters.
* Variants: the minimum N_B over several greedy orders and CBB trials, for the network and for
  the largest cluster, fitted over the plateau of the local slope (:func:`plateau_range`); the
  Euclidean box dimension of the node centres (:func:`grid_box_counts`). Definitions and rules
  in ``docs/network.md``, "Estimator variants".

Every dimension comes from an ordinary least-squares fit in log–log over a fixed (or, for the
plateau variants, chosen) range of R, l or l_B (see
:func:`granet.network.clusters.fit_power_law`); too few usable points give NaN.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

from granet.network.clusters import NO_FIT, PowerLawFit, fit_power_law
from granet.network.distance import DistanceTable
from granet.network.graph import CSRGraph

#: default box sizes l_B (edges)
DEFAULT_BOX_SIZES = np.array(
    [1, 2, 3, 4, 5, 6, 7, 8, 9, 10, 11, 12, 14, 16, 18, 20, 22, 25], dtype=np.int64
)
#: default radii R for the Euclidean mass profile, in units of the large diameter d: 2^(i/4)
DEFAULT_RADII = 2.0 ** (np.arange(17) / 4.0)
#: default chemical distances l for the cluster-growing profile
DEFAULT_CHEMICAL_DISTANCES = np.arange(1, 33, dtype=np.int64)


#: unsigned index type: numba adds negative-index wraparound code to every signed array access,
#: not to unsigned ones; the hot kernels below index through U(...) (all indices are >= 0)
U = np.uint64


@njit(cache=True, nogil=True)
def _bounded_ball(indptr, indices, source, depth, distance, ball):
    """BFS from ``source`` up to ``depth``; fills ``ball`` (returns its length) and ``distance``.

    ``distance`` must be -1 everywhere on entry; the caller resets it on the ball afterwards.
    """
    distance[U(source)] = 0
    ball[0] = source
    head = 0
    tail = 1
    while head < tail:
        u = ball[U(head)]
        head += 1
        du = distance[U(u)]
        if du == depth:
            continue
        for p in range(indptr[U(u)], indptr[U(u) + U(1)]):
            v = indices[U(p)]
            if distance[U(v)] < 0:
                distance[U(v)] = du + 1
                ball[U(tail)] = v
                tail += 1
    return tail


@njit(cache=True, nogil=True)
def _stamped_ball(indptr, indices, source, depth, seen, origin, ball):
    """:func:`_bounded_ball` (the same ball in the same order) for searches run one after another.

    The distance of v in this search is ``seen[v] - origin``; a value below ``origin`` is left
    from an earlier search, so nothing is reset afterwards. The caller moves ``origin`` past
    ``origin + depth`` before the next search. Every neighbour is written at ``ball[tail]`` and
    kept only if new, so ``ball`` needs one entry more than there are vertices: whether a
    neighbour is new follows no pattern the processor could predict, and a store and an add
    cost less than the mispredictions.
    """
    seen[U(source)] = origin
    ball[0] = source
    head = 0
    tail = 1
    last = origin + depth
    while head < tail:
        u = ball[U(head)]
        head += 1
        su = seen[U(u)]
        if su == last:
            break  # the ball is in order of distance: the rest lie at this depth too
        for p in range(indptr[U(u)], indptr[U(u) + U(1)]):
            v = indices[U(p)]
            sv = seen[U(v)]
            new = sv < origin
            ball[U(tail)] = v
            seen[U(v)] = su + 1 if new else sv
            tail += new
    return tail


@njit(cache=True, nogil=True)
def _greedy_box_counts(indptr, indices, order, box_sizes):
    n = indptr.size - 1
    n_sizes = box_sizes.size
    depth = box_sizes[n_sizes - 1] - 1
    # first size index with l_B > d, for every distance d <= depth
    first_size = np.empty(depth + 1, dtype=np.int64)
    for d in range(depth + 1):
        k = 0
        while k < n_sizes and box_sizes[k] <= d:
            k += 1
        first_size[d] = k
    # int32 tables: half the memory traffic of the scattered updates below
    colour = np.full((n, n_sizes), -1, dtype=np.int32)
    members = np.zeros((n, n_sizes), dtype=np.int32)
    near = np.zeros((n, n_sizes), dtype=np.int32)
    n_colours = np.zeros(n_sizes, dtype=np.int64)
    best = np.empty(n_sizes, dtype=np.int64)
    distance = np.full(n, -1, dtype=np.int64)
    ball = np.empty(n, dtype=np.int64)
    # distinct (colour, size) pairs met in the current ball
    pair_colour = np.empty(n * n_sizes, dtype=np.int64)
    pair_size = np.empty(n * n_sizes, dtype=np.int64)
    for i in order:
        size = _bounded_ball(indptr, indices, i, depth, distance, ball)
        # colour c is allowed for i at l_B iff every earlier node of colour c is within l_B - 1,
        # i.e. iff the members of c met in the ball at distance < l_B are all its members
        n_pairs = 0
        for a in range(1, size):
            j = U(ball[U(a)])
            if colour[j, U(0)] < 0:
                continue
            for k in range(first_size[U(distance[j])], n_sizes):
                ku = U(k)
                c = U(colour[j, ku])
                if near[c, ku] == 0:
                    pair_colour[U(n_pairs)] = c
                    pair_size[U(n_pairs)] = k
                    n_pairs += 1
                near[c, ku] += 1
        for k in range(n_sizes):
            best[U(k)] = n
        for a in range(n_pairs):
            c = pair_colour[U(a)]
            k = pair_size[U(a)]
            cu = U(c)
            ku = U(k)
            if c < best[ku] and near[cu, ku] == members[cu, ku]:
                best[ku] = c
            near[cu, ku] = 0
        for k in range(n_sizes):
            ku = U(k)
            c = best[ku]
            if c == n:
                c = n_colours[ku]
                n_colours[ku] += 1
            colour[U(i), ku] = c
            members[U(c), ku] += 1
        for a in range(size):
            distance[U(ball[U(a)])] = -1
    return n_colours, colour


#: box sizes with l_B - 1 <= this depth are coloured from a small BFS ball in the table kernel
SMALL_BALL_DEPTH = 4


@njit(cache=True, nogil=True)
def _greedy_box_counts_table(indptr, indices, order, box_sizes, table, small_depth):
    """The colouring of :func:`_greedy_box_counts`, with distances read from a distance table.

    The network is numbered as the table's rows (:attr:`DistanceTable.rows`, ``order`` and the
    returned colours over rows). For l_B - 1 <= ``small_depth`` the colours met in a BFS ball
    are counted as in the BFS kernel (few nodes). Otherwise the colours are tried in increasing
    order: colour c is refused at once if its first member s is at l_is >= l_B, accepted at once
    if l_is + r_c <= l_B - 1 (r_c = largest l_sm over its members m: triangle inequality), and
    else checked member by member. Both ways give the smallest allowed colour, so the colouring
    is the same.

    The members of each colour lie in one run of ``pool[k]`` (moved to a run twice as long at
    its end when full: at most 8 n entries per size), so the member check reads them in order
    instead of chasing a list.
    """
    n = indptr.size - 1
    n_sizes = box_sizes.size
    colour = np.full((n, n_sizes), -1, dtype=np.int32)
    members = np.zeros((n_sizes, n), dtype=np.int64)
    first_member = np.empty((n_sizes, n), dtype=np.int64)
    run_start = np.zeros((n_sizes, n), dtype=np.int64)
    run_room = np.zeros((n_sizes, n), dtype=np.int64)
    pool = np.empty((n_sizes, 8 * n + 8), dtype=np.int32)
    pool_used = np.zeros(n_sizes, dtype=np.int64)
    radius = np.zeros((n_sizes, n), dtype=np.int64)
    n_colours = np.zeros(n_sizes, dtype=np.int64)
    near = np.zeros(n, dtype=np.int32)
    met = np.empty(n, dtype=np.int64)
    seen = np.zeros(n, dtype=np.int64)
    origin = 1
    ball = np.empty(n + 1, dtype=np.int64)
    within = np.zeros(small_depth + 1, dtype=np.int64)
    for i in order:
        iu = U(i)
        row = table[iu]
        size = _stamped_ball(indptr, indices, i, small_depth, seen, origin, ball)
        # within[d] = ball nodes at distance <= d (BFS order: they are ball[:within[d]])
        within[:] = 0
        for a in range(size):
            within[U(seen[U(ball[U(a)])] - origin)] += 1
        origin += small_depth + 1
        for d in range(1, small_depth + 1):
            within[U(d)] += within[U(d - 1)]
        for k in range(n_sizes):
            ku = U(k)
            limit = box_sizes[ku] - 1
            chosen = -1
            if limit <= small_depth and within[U(limit)] - 1 <= n_colours[ku]:
                n_met = 0
                for a in range(1, within[U(limit)]):
                    c = colour[U(ball[U(a)]), ku]
                    if c < 0:
                        continue
                    if near[U(c)] == 0:
                        met[U(n_met)] = c
                        n_met += 1
                    near[U(c)] += 1
                best = n
                for a in range(n_met):
                    c = met[U(a)]
                    if c < best and near[U(c)] == members[ku, U(c)]:
                        best = c
                    near[U(c)] = 0
                if best < n:
                    chosen = best
            else:
                for c in range(n_colours[ku]):
                    cu = U(c)
                    to_first = np.int64(row[U(first_member[ku, cu])])
                    if to_first > limit:
                        continue
                    if to_first + radius[ku, cu] <= limit:
                        chosen = c
                        break
                    allowed = True
                    first = run_start[ku, cu]
                    for a in range(first + 1, first + members[ku, cu]):
                        if np.int64(row[U(pool[ku, U(a)])]) > limit:
                            allowed = False
                            break
                    if allowed:
                        chosen = c
                        break
            if chosen < 0:
                chosen = n_colours[ku]
                n_colours[ku] += 1
                first_member[ku, U(chosen)] = i
            else:
                to_first = np.int64(row[U(first_member[ku, U(chosen)])])
                if to_first > radius[ku, U(chosen)]:
                    radius[ku, U(chosen)] = to_first
            cu = U(chosen)
            count = members[ku, cu]
            if count == run_room[ku, cu]:
                # full (or new): the run moves to the end of the pool, twice as long
                start = pool_used[ku]
                old = run_start[ku, cu]
                for a in range(count):
                    pool[ku, U(start + a)] = pool[ku, U(old + a)]
                run_start[ku, cu] = start
                run_room[ku, cu] = max(2 * count, 4)
                pool_used[ku] += run_room[ku, cu]
            pool[ku, U(run_start[ku, cu] + count)] = i
            colour[iu, ku] = chosen
            members[ku, cu] = count + 1
    return n_colours, colour


def _check_box_sizes(box_sizes) -> np.ndarray:
    box_sizes = np.asarray(box_sizes, dtype=np.int64)
    if box_sizes.ndim != 1 or box_sizes.size == 0:
        raise ValueError("box sizes must be a non-empty one-dimensional array")
    if box_sizes.min() < 1 or np.any(np.diff(box_sizes) <= 0):
        raise ValueError(f"box sizes must be increasing integers >= 1, got {box_sizes.tolist()}")
    return box_sizes


def _check_order(graph: CSRGraph, order: np.ndarray) -> None:
    """Raise ValueError unless ``order`` lists nodes (vertices with edges), each at most once."""
    if order.ndim != 1:
        raise ValueError("order must be a one-dimensional array of node indices")
    if order.size and (order.min() < 0 or order.max() >= graph.n_vertices):
        raise ValueError(f"order holds indices outside 0..{graph.n_vertices - 1}")
    if np.any(graph.degree[order] == 0):
        raise ValueError("order holds vertices without edges (not nodes of the network)")
    if np.unique(order).size != order.size:
        raise ValueError("order lists a node more than once")


def greedy_node_order(graph: CSRGraph, seed: int = 0) -> np.ndarray:
    """The nodes of ``graph`` in a random order drawn from ``seed`` (greedy colouring order)."""
    nodes = np.flatnonzero(graph.node_mask)
    return np.random.default_rng(seed).permutation(nodes)


def box_counts_greedy(
    graph: CSRGraph,
    box_sizes=DEFAULT_BOX_SIZES,
    order: np.ndarray | None = None,
    seed: int = 0,
    table: DistanceTable | None = None,
) -> np.ndarray:
    """Number of boxes N_B(l_B) by greedy colouring (Song et al. 2007, section 3.1).

    Nodes are visited in ``order`` (default :func:`greedy_node_order` with ``seed``); node i gets,
    for each l_B, the smallest colour that no earlier node j with ``l_ij >= l_B`` carries. The
    colours are the boxes: nodes of one colour are pairwise closer than l_B. This is exactly the
    greedy colouring of the dual graph, computed with one BFS bounded at l_B,max - 1 per node
    instead of the distance matrix: a colour is allowed iff all its earlier nodes lie in the ball.
    With a :class:`~granet.network.distance.DistanceTable` of depth >= l_B,max - 1 the distances
    are read from it instead (faster on small networks; the same colouring).

    Returns
    -------
    int64 array (len(box_sizes),): N_B for each l_B (0 for a network without nodes).
    """
    box_sizes = _check_box_sizes(box_sizes)
    if order is None:
        order = greedy_node_order(graph, seed)
    order = np.ascontiguousarray(order, dtype=np.int64)
    _check_order(graph, order)
    return _greedy_colouring(graph, box_sizes, order, table)[0]


def _greedy_colouring(graph, box_sizes, order, table):
    """(N_B per l_B, colour (n_vertices, len(box_sizes))) of the greedy colouring in ``order``.

    With a table the colours are over its rows (``colour[table.position[v]]`` for vertex v)."""
    if table is not None:
        table.check(graph, int(box_sizes[-1]) - 1)
        return _greedy_box_counts_table(
            table.rows.indptr,
            table.rows.indices,
            table.position[order],
            box_sizes,
            table.values,
            SMALL_BALL_DEPTH,
        )
    return _greedy_box_counts(graph.indptr, graph.indices, order, box_sizes)


@njit(cache=True, nogil=True)
def _colours_in(colour, vertices, n_colours):
    """Number of distinct colours among ``vertices``, per box size (column of ``colour``)."""
    n_sizes = colour.shape[1]
    out = np.zeros(n_sizes, dtype=np.int64)
    seen = np.zeros(max(n_colours.max(), 1), dtype=np.bool_)
    for k in range(n_sizes):
        seen[:] = False
        for v in vertices:
            c = colour[v, k]
            if not seen[c]:
                seen[c] = True
                out[k] += 1
    return out


def box_counts_greedy_orders(
    graph: CSRGraph,
    box_sizes=DEFAULT_BOX_SIZES,
    seeds=range(10),
    table: DistanceTable | None = None,
    subset: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """N_B(l_B) of greedy colourings in several orders, for the network and for a subset.

    One greedy colouring (:func:`box_counts_greedy`) per seed in ``seeds`` (order
    :func:`greedy_node_order` of that seed). A box never spans two clusters and the colouring of
    a cluster depends only on the relative order of its own nodes, so the boxes of a cluster are
    a greedy covering of that cluster alone: with ``subset`` (boolean mask over the vertices
    holding whole clusters, e.g. the largest cluster) the number of distinct colours among its
    nodes is its N_B in the same order. The smallest N_B over the orders (``.min(axis=0)``) is
    the estimate of the minimal covering (Song et al. 2007, section 3.1, use the minimum over
    random orders).

    Returns
    -------
    (N_B of the network, N_B of the subset): int64 arrays (len(seeds), len(box_sizes)); row 0
    equals ``box_counts_greedy(graph, box_sizes, seed=seeds[0])``; the second is all zero
    without a subset.
    """
    box_sizes = _check_box_sizes(box_sizes)
    seeds = [int(seed) for seed in seeds]
    if not seeds:
        raise ValueError("seeds must hold at least one greedy-order seed")
    vertices = None
    if subset is not None:
        subset = np.asarray(subset, dtype=bool)
        if subset.shape != (graph.n_vertices,):
            raise ValueError("subset must be a boolean mask over the vertices of the graph")
        vertices = np.flatnonzero(subset & graph.node_mask)
        if table is not None:
            table.check(graph, int(box_sizes[-1]) - 1)
            vertices = table.position[vertices]
    counts = np.zeros((len(seeds), box_sizes.size), dtype=np.int64)
    subset_counts = np.zeros_like(counts)
    for row, seed in enumerate(seeds):
        order = greedy_node_order(graph, seed)
        counts[row], colour = _greedy_colouring(graph, box_sizes, order, table)
        if vertices is not None and vertices.size:
            subset_counts[row] = _colours_in(colour, vertices, counts[row])
    return counts, subset_counts


@njit(cache=True, nogil=True)
def _next_random(state):
    """splitmix64 step: returns (new state, 64 random bits)."""
    state = state + np.uint64(0x9E3779B97F4A7C15)
    z = state
    z = (z ^ (z >> np.uint64(30))) * np.uint64(0xBF58476D1CE4E5B9)
    z = (z ^ (z >> np.uint64(27))) * np.uint64(0x94D049BB133111EB)
    return state, z ^ (z >> np.uint64(31))


#: box members whose full BFS is kept in CBB as triangle-inequality certificates (speed only)
CBB_CENTRES = 8


@njit(cache=True, nogil=True)
def _cbb_box_counts(indptr, indices, nodes, box_sizes, seed, subset):
    """N_B for each l_B by compact-box-burning (the kernel of :func:`box_counts_cbb`).

    The candidates left by a new member q are found by the certificate-aided BFS below
    (:func:`_cbb_box_counts_rows` reads them from a distance table instead: same random stream
    and candidate order, so the same boxes). With a non-empty boolean ``subset`` (over the
    vertices, whole clusters) the boxes opened by its nodes are counted too: a box lies in the
    cluster of its opener.
    """
    with_subset = subset.size > 0
    subset_counts = np.zeros(box_sizes.size, dtype=np.int64)
    n_centres = CBB_CENTRES
    n = indptr.size - 1
    n_sizes = box_sizes.size
    counts = np.zeros(n_sizes, dtype=np.int64)
    uncovered = np.empty(nodes.size, dtype=np.int64)
    where = np.full(n, -1, dtype=np.int64)
    candidates = np.empty(n, dtype=np.int64)
    distance = np.full(n, -1, dtype=np.int64)
    ball = np.empty(n, dtype=np.int64)
    is_candidate = np.zeros(n, dtype=np.int64)
    centre_dist = np.full((n_centres, n), -1, dtype=np.int64)
    centre_ball = np.empty((n_centres, n), dtype=np.int64)
    centre_size = np.zeros(n_centres, dtype=np.int64)
    stamp = 0
    state = np.uint64(seed)
    for k in range(n_sizes):
        depth = box_sizes[k] - 1
        for a in range(nodes.size):
            uncovered[U(a)] = nodes[U(a)]
            where[U(nodes[U(a)])] = a
        n_uncovered = nodes.size
        n_boxes = 0
        while n_uncovered > 0:
            # a random uncovered node p opens the box ...
            state, bits = _next_random(state)
            r = np.int64(bits % np.uint64(n_uncovered))
            p = uncovered[U(r)]
            last = uncovered[U(n_uncovered - 1)]
            uncovered[U(r)] = last
            where[U(last)] = r
            where[U(p)] = -1
            n_uncovered -= 1
            n_boxes += 1
            if with_subset and subset[U(p)]:
                subset_counts[k] += 1
            if depth == 0:
                continue
            # ... the candidates are the uncovered nodes within l_B - 1 of p ...
            centre_size[0] = _bounded_ball(
                indptr, indices, p, depth, centre_dist[0], centre_ball[0]
            )
            used = 1
            n_candidates = 0
            for a in range(1, centre_size[0]):
                v = centre_ball[U(0), U(a)]
                if where[U(v)] >= 0:
                    candidates[U(n_candidates)] = v
                    n_candidates += 1
            while n_candidates > 0:
                # ... a random candidate q joins, and those at l_B or more from q drop out
                state, bits = _next_random(state)
                r = np.int64(bits % np.uint64(n_candidates))
                q = candidates[U(r)]
                candidates[U(r)] = candidates[U(n_candidates - 1)]
                n_candidates -= 1
                slot = where[U(q)]
                last = uncovered[U(n_uncovered - 1)]
                uncovered[U(slot)] = last
                where[U(last)] = slot
                where[U(q)] = -1
                n_uncovered -= 1
                if n_candidates == 0:
                    break
                if used < n_centres:
                    # the first members get a full BFS each and become certificate centres
                    m = used
                    used += 1
                    centre_size[m] = _bounded_ball(
                        indptr, indices, q, depth, centre_dist[m], centre_ball[m]
                    )
                    kept = 0
                    for a in range(n_candidates):
                        v = candidates[U(a)]
                        if centre_dist[U(m), U(v)] >= 0:
                            candidates[U(kept)] = v
                            kept += 1
                    n_candidates = kept
                    continue
                # l_qv <= l_mq + l_mv for every centre m: such v surely stay; only the others
                # need a BFS from q, stopped as soon as all of them are reached
                stamp += 1
                n_uncertain = 0
                for a in range(n_candidates):
                    v = candidates[U(a)]
                    certain = False
                    for m in range(used):
                        if centre_dist[U(m), U(q)] + centre_dist[U(m), U(v)] <= depth:
                            certain = True
                            break
                    if not certain:
                        is_candidate[U(v)] = stamp
                        n_uncertain += 1
                if n_uncertain == 0:
                    continue
                found = 0
                distance[U(q)] = 0
                ball[0] = q
                head = 0
                tail = 1
                while head < tail and found < n_uncertain:
                    u = ball[U(head)]
                    head += 1
                    du = distance[U(u)]
                    if du == depth:
                        continue
                    for e in range(indptr[U(u)], indptr[U(u) + U(1)]):
                        v = indices[U(e)]
                        if distance[U(v)] < 0:
                            distance[U(v)] = du + 1
                            ball[U(tail)] = v
                            tail += 1
                            if is_candidate[U(v)] == stamp:
                                is_candidate[U(v)] = -stamp
                                found += 1
                for a in range(tail):
                    distance[U(ball[U(a)])] = -1
                if found < n_uncertain:
                    kept = 0
                    for a in range(n_candidates):
                        v = candidates[U(a)]
                        if is_candidate[U(v)] != stamp:
                            candidates[U(kept)] = v
                            kept += 1
                    n_candidates = kept
            for m in range(used):
                for a in range(centre_size[m]):
                    centre_dist[U(m), U(centre_ball[U(m), U(a)])] = -1
        counts[k] = n_boxes
    return counts, subset_counts


@njit(cache=True, nogil=True)
def _skip_random(state, count):
    """The splitmix64 state after ``count`` steps of :func:`_next_random` (it adds a constant)."""
    return state + np.uint64(count) * np.uint64(0x9E3779B97F4A7C15)


@njit(cache=True, nogil=True)
def _cbb_box_counts_rows(indptr, indices, nodes, box_sizes, seed, table, subset):
    """:func:`_cbb_box_counts` with a distance table, on the network numbered as its rows.

    ``indptr``, ``indices``: :attr:`DistanceTable.rows`; ``nodes``: the rows of the nodes in the
    order :func:`_cbb_box_counts` gets them; ``subset``: over the rows (or empty). The searches
    visit the same nodes in the same order and the random stream is the same, so are the boxes;
    table rows and columns are read without a lookup of the row of each vertex.
    """
    with_subset = subset.size > 0
    subset_counts = np.zeros(box_sizes.size, dtype=np.int64)
    n = indptr.size - 1
    n_sizes = box_sizes.size
    counts = np.zeros(n_sizes, dtype=np.int64)
    uncovered = np.empty(nodes.size, dtype=np.int64)
    where = np.full(n, -1, dtype=np.int64)
    candidates = np.empty(n + 1, dtype=np.int64)
    seen = np.zeros(n, dtype=np.int64)
    origin = 1
    ball = np.empty(n + 1, dtype=np.int64)
    n_subset = 0
    if with_subset:
        for a in range(nodes.size):
            n_subset += subset[U(nodes[U(a)])]
    state = np.uint64(seed)
    for k in range(n_sizes):
        depth = box_sizes[k] - 1
        if depth == 0:
            # every node is a box of its own, opened by one draw each
            state = _skip_random(state, nodes.size)
            counts[k] = nodes.size
            subset_counts[k] = n_subset
            continue
        for a in range(nodes.size):
            uncovered[U(a)] = nodes[U(a)]
            where[U(nodes[U(a)])] = a
        n_uncovered = nodes.size
        n_boxes = 0
        while n_uncovered > 0:
            # a random uncovered node p opens the box ...
            state, bits = _next_random(state)
            r = np.int64(bits % np.uint64(n_uncovered))
            p = uncovered[U(r)]
            last = uncovered[U(n_uncovered - 1)]
            uncovered[U(r)] = last
            where[U(last)] = r
            where[U(p)] = -1
            n_uncovered -= 1
            n_boxes += 1
            if with_subset and subset[U(p)]:
                subset_counts[k] += 1
            # ... the candidates are the uncovered nodes within l_B - 1 of p, in the order of
            # the search (that of _stamped_ball), collected as it finds them ...
            seen[U(p)] = origin
            ball[0] = p
            head = 0
            tail = 1
            n_candidates = 0
            last_level = origin + depth
            while head < tail:
                u = ball[U(head)]
                head += 1
                su = seen[U(u)]
                if su == last_level:
                    break
                for e in range(indptr[U(u)], indptr[U(u) + U(1)]):
                    v = indices[U(e)]
                    sv = seen[U(v)]
                    new = sv < origin
                    ball[U(tail)] = v
                    candidates[U(n_candidates)] = v
                    seen[U(v)] = su + 1 if new else sv
                    tail += new
                    n_candidates += new & (where[U(v)] >= 0)
            origin += depth + 1
            while n_candidates > 0:
                # ... a random candidate q joins, and those at l_B or more from q drop out
                state, bits = _next_random(state)
                r = np.int64(bits % np.uint64(n_candidates))
                q = candidates[U(r)]
                candidates[U(r)] = candidates[U(n_candidates - 1)]
                n_candidates -= 1
                slot = where[U(q)]
                last = uncovered[U(n_uncovered - 1)]
                uncovered[U(slot)] = last
                where[U(last)] = slot
                where[U(q)] = -1
                n_uncovered -= 1
                row = table[U(q)]
                kept = 0
                for a in range(n_candidates):
                    v = candidates[U(a)]
                    if np.int64(row[U(v)]) <= depth:
                        candidates[U(kept)] = v
                        kept += 1
                n_candidates = kept
        counts[k] = n_boxes
    return counts, subset_counts


def box_counts_cbb(
    graph: CSRGraph,
    box_sizes=DEFAULT_BOX_SIZES,
    seed: int = 0,
    trials: int = 1,
    table: DistanceTable | None = None,
) -> np.ndarray:
    """Number of boxes N_B(l_B) by compact-box-burning (Song et al. 2007, section 3.2).

    For each l_B, until every node is covered: a random uncovered node p opens a box; the candidate
    set C is the uncovered nodes within distance l_B - 1 of p; repeatedly a random q in C joins the
    box and the nodes at distance >= l_B from q leave C. Boxes are compact (diameter < l_B). The
    random choices come from a splitmix64 stream seeded with ``seed`` (deterministic); with
    ``trials`` > 1 the minimum over trials with seeds seed, seed + 1, ... is returned.

    Implementation: the full BFS (depth l_B - 1) of p and of the first members of the box (up to
    :data:`CBB_CENTRES` in all) is kept; for a later member q, a candidate v with
    ``l_mq + l_mv <= l_B - 1`` for a kept centre m surely stays (triangle inequality), so the BFS
    from q only has to find the other candidates and stops once it has. The boxes are exactly
    those of the plain algorithm. With a :class:`~granet.network.distance.DistanceTable` of
    depth >= l_B,max - 1 the candidates are filtered by the table row of q instead (same boxes).

    Returns
    -------
    int64 array (len(box_sizes),): N_B for each l_B.
    """
    if trials < 1:
        raise ValueError(f"trials must be >= 1, got {trials}")
    counts, _ = box_counts_cbb_trials(graph, box_sizes, range(seed, seed + trials), table)
    return counts.min(axis=0)


def box_counts_cbb_trials(
    graph: CSRGraph,
    box_sizes=DEFAULT_BOX_SIZES,
    seeds=range(10),
    table: DistanceTable | None = None,
    subset: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """N_B(l_B) of compact-box-burning coverings with several seeds, for the network and a subset.

    One covering of :func:`box_counts_cbb` (``trials=1``) per seed in ``seeds``. A box lies in
    one cluster (that of the node that opens it), so with ``subset`` (boolean mask over the
    vertices holding whole clusters, e.g. the largest cluster) the boxes opened by its nodes are
    a covering of the subset; their number is its N_B in the same covering.

    Returns
    -------
    (N_B of the network, N_B of the subset): int64 arrays (len(seeds), len(box_sizes)); the
    second is all zero without a subset.
    """
    box_sizes = _check_box_sizes(box_sizes)
    seeds = [int(seed) for seed in seeds]
    if not seeds:
        raise ValueError("seeds must hold at least one seed")
    nodes = np.flatnonzero(graph.node_mask).astype(np.int64)
    if table is not None:
        table.check(graph, int(box_sizes[-1]) - 1)
    if subset is None:
        mask = np.zeros(0, dtype=np.bool_)
    else:
        mask = np.ascontiguousarray(subset, dtype=np.bool_)
        if mask.shape != (graph.n_vertices,):
            raise ValueError("subset must be a boolean mask over the vertices of the graph")
    counts = np.zeros((len(seeds), box_sizes.size), dtype=np.int64)
    subset_counts = np.zeros_like(counts)
    if table is not None:
        rows = table.rows
        nodes = table.position[nodes]
        mask = mask[table.vertex] if mask.size else mask
        for row, seed in enumerate(seeds):
            counts[row], subset_counts[row] = _cbb_box_counts_rows(
                rows.indptr, rows.indices, nodes, box_sizes, seed, table.values, mask
            )
        return counts, subset_counts
    for row, seed in enumerate(seeds):
        counts[row], subset_counts[row] = _cbb_box_counts(
            graph.indptr, graph.indices, nodes, box_sizes, seed, mask
        )
    return counts, subset_counts


def box_dimension(box_sizes, box_counts, fit_range=(2, 10)) -> PowerLawFit:
    """Box-counting dimension from ``N_B ∝ l_B^{-d_B}``.

    Fit of log N_B on log l_B over l_B in ``fit_range`` (inclusive), using the points with
    N_B >= 2 (one box carries no information on the scaling); needs 3 points, else NaN.

    Returns
    -------
    PowerLawFit with exponent = d_B (sign flipped so that d_B > 0) and its standard error.
    """
    box_sizes = np.asarray(box_sizes, dtype=np.float64)
    box_counts = np.asarray(box_counts, dtype=np.float64)
    use = (box_sizes >= fit_range[0]) & (box_sizes <= fit_range[1]) & (box_counts >= 2)
    fit = fit_power_law(box_sizes[use], box_counts[use])
    if fit.n_points == 0:
        return NO_FIT
    return PowerLawFit(-fit.exponent, fit.stderr, fit.x_min, fit.x_max, fit.n_points)


#: fewest boxes for a point of N_B(l_B) to enter the local-slope fit range: with few boxes the
#: integer counts make the local slope jump (40 halves the seed-to-seed spread of d_B at f = 0
#: against 10, docs/network.md)
DEFAULT_MIN_BOXES = 40
#: largest spread (max - min) of the local slopes inside the fit range
DEFAULT_SLOPE_BAND = 0.3


def local_slopes(x, y) -> np.ndarray:
    """Local slope of ln y against ln x at each point: the least-squares slope of the point and
    its two neighbours (NaN at both ends)."""
    lx = np.log(np.asarray(x, dtype=np.float64))
    ly = np.log(np.asarray(y, dtype=np.float64))
    out = np.full(lx.size, np.nan)
    for i in range(1, lx.size - 1):
        dx = lx[i - 1 : i + 2] - lx[i - 1 : i + 2].mean()
        out[i] = np.dot(dx, ly[i - 1 : i + 2]) / np.dot(dx, dx)
    return out


def plateau_range(x, y, band: float = DEFAULT_SLOPE_BAND, min_points: int = 4):
    """The fit range chosen from the local slope: the widest plateau.

    Rule: among runs of consecutive points (y > 0) whose inner local slopes (:func:`local_slopes`
    at every point of the run but its two ends, so only points of the run enter) have
    ``max - min <= band``, the run with the most points (at least ``min_points``); ties go to
    the smaller spread, then to the smaller x. Returns (i, j) with the run x[i..j] (inclusive
    indices), or None when no run qualifies.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    # Python floats: the runs' spreads are maxima, minima and one difference, exact either way
    slopes = local_slopes(x, y).tolist()
    n = x.size
    best = None
    for i in range(n):
        # the inner slopes of run i..j are slopes[i + 1 : j], grown one at a time with j
        low = high = None
        for j in range(i + 1, n):
            if j - 1 >= i + 1:
                value = slopes[j - 1]
                if not math.isfinite(value):
                    break
                low = value if low is None else min(low, value)
                high = value if high is None else max(high, value)
            if j < i + min_points - 1:
                continue
            if low is None:
                break  # no inner slope
            spread = high - low
            if spread > band:
                break  # a longer run only widens the spread
            key = (-(j - i), spread, i)
            if best is None or key < best[0]:
                best = (key, (i, j))
    return None if best is None else best[1]


def box_dimension_plateau(
    box_sizes,
    box_counts,
    band: float = DEFAULT_SLOPE_BAND,
    min_boxes: int = DEFAULT_MIN_BOXES,
    min_l_b: int = 2,
) -> PowerLawFit:
    """d_B fitted over the plateau of the local slope of N_B(l_B).

    The candidate points are l_B >= ``min_l_b`` with N_B >= ``min_boxes`` (below, the integer
    count of few boxes makes the slope jump); the range is :func:`plateau_range` of ``-ln N_B``
    against ``ln l_B`` over them, and d_B the least-squares slope over that range (its x_min and
    x_max are the range). NaN when fewer than 4 points qualify or no plateau exists.
    """
    box_sizes = np.asarray(box_sizes, dtype=np.float64)
    box_counts = np.asarray(box_counts, dtype=np.float64)
    use = (box_sizes >= min_l_b) & (box_counts >= min_boxes)
    x, y = box_sizes[use], box_counts[use]
    chosen = plateau_range(x, y, band)
    if chosen is None:
        return NO_FIT
    i, j = chosen
    fit = fit_power_law(x[i : j + 1], y[i : j + 1])
    if fit.n_points == 0:
        return NO_FIT
    return PowerLawFit(-fit.exponent, fit.stderr, fit.x_min, fit.x_max, fit.n_points)


#: default sides of the Euclidean box grid, in units of the large diameter d: 2 .. 16
DEFAULT_GRID_SIDES = 2.0 ** (np.arange(2, 9) / 2.0)
#: grid offsets per axis (fractions 0, 1/n, ..., (n-1)/n of a side)
DEFAULT_GRID_OFFSETS = 4


@njit(cache=True, nogil=True)
def _occupied_boxes(column, row, n_y, occupied):
    """Fewest occupied boxes over the grid offsets: ``column[ox, i]``, ``row[oy, i]`` are the box
    indices of point i in the grid shifted by (ox, oy) (each index computed once per offset)."""
    n_offsets, n = column.shape
    best = n + 1
    for ox in range(n_offsets):
        for oy in range(n_offsets):
            occupied[:] = False
            count = 0
            for i in range(n):
                c = column[ox, i] * n_y + row[oy, i]
                count += not occupied[c]
                occupied[c] = True
            if count < best:
                best = count
    return best


@njit(cache=True, nogil=True)
def _grid_box_counts(position, sides, n_offsets):
    n = position.shape[0]
    out = np.zeros(sides.size, dtype=np.int64)
    if n == 0:
        return out
    x0 = position[:, 0].min()
    y0 = position[:, 1].min()
    width = position[:, 0].max() - x0
    height = position[:, 1].max() - y0
    column = np.empty((n_offsets, n), dtype=np.int64)
    row = np.empty((n_offsets, n), dtype=np.int64)
    for k in range(sides.size):
        side = sides[k]
        n_x = int(width / side) + 2
        n_y = int(height / side) + 2
        # the grid is shifted by (ox, oy) / n_offsets of a side, towards negative x, y
        for o in range(n_offsets):
            shift = side * o / n_offsets
            for i in range(n):
                column[o, i] = int((position[i, 0] - x0 + shift) / side)
                row[o, i] = int((position[i, 1] - y0 + shift) / side)
        occupied = np.zeros(n_x * n_y, dtype=np.bool_)
        out[k] = _occupied_boxes(column, row, n_y, occupied)
    return out


@njit(cache=True, nogil=True)
def _grid_box_counts_periodic(position, sides, n_offsets, low, length):
    n = position.shape[0]
    out = np.zeros(sides.size, dtype=np.int64)
    if n == 0:
        return out
    column = np.empty((n_offsets, n), dtype=np.int64)
    row = np.empty((n_offsets, n), dtype=np.int64)
    for k in range(sides.size):
        side = sides[k]
        # the boxes tile the torus: the last box of a row or column is cut by the seam
        n_x = max(int(np.ceil(length[0] / side)), 1)
        n_y = max(int(np.ceil(length[1] / side)), 1)
        for o in range(n_offsets):
            shift = side * o / n_offsets
            for i in range(n):
                ux = (position[i, 0] - low[0] + shift) % length[0]
                uy = (position[i, 1] - low[1] + shift) % length[1]
                column[o, i] = min(int(ux / side), n_x - 1)
                row[o, i] = min(int(uy / side), n_y - 1)
        occupied = np.zeros(n_x * n_y, dtype=np.bool_)
        out[k] = _occupied_boxes(column, row, n_y, occupied)
    return out


def grid_box_counts(
    position: np.ndarray,
    sides=DEFAULT_GRID_SIDES,
    offsets: int = DEFAULT_GRID_OFFSETS,
    box: np.ndarray | None = None,
) -> np.ndarray:
    """Euclidean box counting: fewest square grid boxes of side eps holding all the points.

    For each side eps the points (node centres, in d) are binned in a square grid of boxes of
    side eps whose origin is shifted by (a, b) eps / ``offsets`` (a, b = 0 .. offsets - 1) from
    the lower left point; N(eps) is the smallest number of occupied boxes over the offsets.

    In a periodic ``box`` (xlo, xhi, ylo, yhi) the grid lies on the torus: it starts at
    (xlo, ylo) shifted likewise, box indices wrap around, and the boxes at the seam are cut to
    what is left of a side, so a cluster across the boundary fills the same boxes as one inside.

    Returns
    -------
    int64 array (len(sides),): N(eps) (0 without points).

    Reference: the box-counting dimension of a point set, e.g. T. Vicsek, *Fractal Growth
    Phenomena* (World Scientific, 1992), section 2.1; the minimum over grid offsets reduces the
    overcount of a grid placed at random.
    """
    sides = np.ascontiguousarray(sides, dtype=np.float64)
    if sides.ndim != 1 or sides.size == 0 or sides[0] <= 0 or np.any(np.diff(sides) <= 0):
        raise ValueError("grid sides must be positive and increasing")
    if offsets < 1:
        raise ValueError(f"offsets must be >= 1, got {offsets}")
    position = np.ascontiguousarray(position, dtype=np.float64).reshape(-1, 2)
    if box is not None:
        low, length = _box_low_length(box)
        return _grid_box_counts_periodic(position, sides, int(offsets), low, length)
    return _grid_box_counts(position, sides, int(offsets))


def _box_low_length(box) -> tuple[np.ndarray, np.ndarray]:
    box = np.asarray(box, dtype=np.float64)
    return np.array([box[0], box[2]]), np.array([box[1] - box[0], box[3] - box[2]])


def grid_box_dimension(sides, counts) -> PowerLawFit:
    """Euclidean box dimension from ``N(eps) ∝ eps^{-D}``: least squares of log N on log eps
    over all sides with N >= 2 (needs 3 points, else NaN); exponent = D > 0."""
    sides = np.asarray(sides, dtype=np.float64)
    counts = np.asarray(counts, dtype=np.float64)
    use = counts >= 2
    fit = fit_power_law(sides[use], counts[use])
    if fit.n_points == 0:
        return NO_FIT
    return PowerLawFit(-fit.exponent, fit.stderr, fit.x_min, fit.x_max, fit.n_points)


@njit(cache=True, nogil=True)
def _boundary_distance(position, wall_position):
    n = position.shape[0]
    out = np.empty(n, dtype=np.float64)
    for i in range(n):
        best = np.inf
        for w in range(wall_position.shape[0]):
            dx = position[i, 0] - wall_position[w, 0]
            dy = position[i, 1] - wall_position[w, 1]
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
        out[i] = np.sqrt(best)
    return out


@njit(cache=True, nogil=True)
def _boundary_distance_periodic(position, wall_position, length, reach):
    n = position.shape[0]
    out = np.empty(n, dtype=np.float64)
    for i in range(n):
        best = reach * reach
        for w in range(wall_position.shape[0]):
            dx = position[i, 0] - wall_position[w, 0]
            dy = position[i, 1] - wall_position[w, 1]
            dx -= length[0] * np.round(dx / length[0])
            dy -= length[1] * np.round(dy / length[1])
            d2 = dx * dx + dy * dy
            if d2 < best:
                best = d2
        out[i] = np.sqrt(best)
    return out


def boundary_distance(
    position: np.ndarray, wall_position: np.ndarray, box: np.ndarray | None = None
) -> np.ndarray:
    """Distance [d] of every grain centre to the cell boundary.

    The boundary is the set of wall-grain centres when there are wall grains; without them, the
    bounding box of ``position``. In a periodic ``box`` (xlo, xhi, ylo, yhi) there is no boundary:
    the distance is half the shorter box side, ``min(L_x, L_y) / 2``, the largest radius at which
    a minimum-image disc around a centre is still a whole disc (or the minimum-image distance to
    the nearest wall grain, if closer), so that R and l b never exceed it in the mass profiles.
    """
    position = np.ascontiguousarray(position, dtype=np.float64)
    wall_position = np.ascontiguousarray(wall_position, dtype=np.float64).reshape(-1, 2)
    if box is not None:
        _, length = _box_low_length(box)
        reach = 0.5 * float(length.min())
        return _boundary_distance_periodic(position, wall_position, length, reach)
    if wall_position.shape[0]:
        return _boundary_distance(position, wall_position)
    low = position.min(axis=0)
    high = position.max(axis=0)
    return np.minimum(position - low, high - position).min(axis=1)


class CellList:
    """Square cells of side ``cell_size`` over the grain centres (built once per packing).

    Attributes: position (n, 2), origin (2,), cell_size, shape (n_x, n_y) and cell (n,), the cell
    ``ix * n_y + iy`` of every grain; box (xlo, xhi, ylo, yhi) or None. In a periodic ``box``
    (positions inside it, see :func:`granet.network.graph.wrap_into_box`) the cells tile the
    box: ``floor(L / cell_size)`` per axis (at least 1), each at least ``cell_size`` wide.
    """

    def __init__(self, position: np.ndarray, cell_size: float = 2.0, box: np.ndarray | None = None):
        position = np.ascontiguousarray(position, dtype=np.float64).reshape(-1, 2)
        self.position = position
        self.cell_size = float(cell_size)
        self.box = None if box is None else np.asarray(box, dtype=np.float64)
        if self.box is not None:
            self.origin, length = _box_low_length(self.box)
            self.shape = tuple(max(int(e // self.cell_size), 1) for e in length)
            cell_xy = np.floor((position - self.origin) / (length / self.shape)).astype(np.int64)
            cell_xy = np.clip(cell_xy, 0, np.array(self.shape) - 1)
            self.cell = cell_xy[:, 0] * self.shape[1] + cell_xy[:, 1]
            return
        if position.shape[0] == 0:
            self.origin = np.zeros(2)
            self.shape = (1, 1)
        else:
            self.origin = position.min(axis=0)
            extent = position.max(axis=0) - self.origin
            self.shape = tuple(int(e // self.cell_size) + 1 for e in extent)
        cell_xy = np.floor((position - self.origin) / self.cell_size).astype(np.int64)
        self.cell = cell_xy[:, 0] * self.shape[1] + cell_xy[:, 1]


@njit(cache=True, nogil=True)
def _node_cells(label, cell, n_cells):
    """Cell lists of the nodes (label >= 0): the nodes of cell c are items[start[c]:start[c+1]]."""
    n = label.size
    start = np.zeros(n_cells + 1, dtype=np.int64)
    for i in range(n):
        if label[i] >= 0:
            start[cell[i] + 1] += 1
    for c in range(n_cells):
        start[c + 1] += start[c]
    fill = start[:-1].copy()
    items = np.empty(start[n_cells], dtype=np.int64)
    for i in range(n):
        if label[i] >= 0:
            items[fill[cell[i]]] = i
            fill[cell[i]] += 1
    return start, items


@njit(cache=True, nogil=True)
def _add_centre(local_same, local_all, radii, boundary_i, sum_same, sum_all, n_centres):
    """Add one centre's counts per radius shell, as cumulative counts, at every R <= its
    boundary distance."""
    cum_same = 0
    cum_all = 0
    for r in range(radii.size):
        cum_same += local_same[r]
        cum_all += local_all[r]
        if radii[r] <= boundary_i:
            sum_same[r] += cum_same
            sum_all[r] += cum_all
            n_centres[r] += 1


@njit(cache=True, nogil=True)
def _euclidean_mass(position, label, boundary, radii, cell, cell_size, n_x, n_y):
    n = position.shape[0]
    n_radii = radii.size
    radii2 = radii * radii
    # cell lists of the nodes only (grains that are not nodes never count)
    start, items = _node_cells(label, cell, n_x * n_y)
    sum_same = np.zeros(n_radii, dtype=np.int64)
    sum_all = np.zeros(n_radii, dtype=np.int64)
    n_centres = np.zeros(n_radii, dtype=np.int64)
    local_same = np.zeros(n_radii, dtype=np.int64)
    local_all = np.zeros(n_radii, dtype=np.int64)
    # lookup of the first radius index with R^2 >= d^2 from d^2 on a fine grid (then a short scan)
    n_table = 4096
    table_step = radii2[n_radii - 1] / n_table
    table = np.empty(n_table + 1, dtype=np.int64)
    for q in range(n_table + 1):
        table[q] = np.searchsorted(radii2, q * table_step)
    for i in range(n):
        if label[i] < 0 or boundary[i] < radii[0]:
            continue
        reach = min(radii[n_radii - 1], boundary[i])
        reach2 = reach * reach
        local_same[:] = 0
        local_all[:] = 0
        cx = cell[i] // n_y
        cy = cell[i] % n_y
        span = int(np.ceil(reach / cell_size))
        xi = position[i, 0]
        yi = position[i, 1]
        li = label[i]
        for ix in range(max(cx - span, 0), min(cx + span + 1, n_x)):
            for iy in range(max(cy - span, 0), min(cy + span + 1, n_y)):
                c = ix * n_y + iy
                for a in range(start[U(c)], start[U(c) + U(1)]):
                    j = U(items[U(a)])
                    dx = position[j, U(0)] - xi
                    dy = position[j, U(1)] - yi
                    d2 = dx * dx + dy * dy
                    if d2 > reach2:
                        continue
                    r = table[U(int(d2 / table_step))]
                    while radii2[U(r)] < d2:
                        r += 1
                    local_all[U(r)] += 1
                    if label[j] == li:
                        local_same[U(r)] += 1
        _add_centre(local_same, local_all, radii, boundary[i], sum_same, sum_all, n_centres)
    return sum_same, sum_all, n_centres


@njit(cache=True, nogil=True)
def _euclidean_mass_periodic(position, label, boundary, radii, cell, n_x, n_y, length):
    # as _euclidean_mass, on the torus: cell indices wrap, separations are minimum images; the
    # reach never exceeds half a box side (boundary_distance), and a cell is visited once
    n = position.shape[0]
    n_radii = radii.size
    radii2 = radii * radii
    start, items = _node_cells(label, cell, n_x * n_y)
    sum_same = np.zeros(n_radii, dtype=np.int64)
    sum_all = np.zeros(n_radii, dtype=np.int64)
    n_centres = np.zeros(n_radii, dtype=np.int64)
    local_same = np.zeros(n_radii, dtype=np.int64)
    local_all = np.zeros(n_radii, dtype=np.int64)
    side_x = length[0] / n_x
    side_y = length[1] / n_y
    for i in range(n):
        if label[i] < 0 or boundary[i] < radii[0]:
            continue
        reach = min(radii[n_radii - 1], boundary[i])
        reach2 = reach * reach
        local_same[:] = 0
        local_all[:] = 0
        cx = cell[i] // n_y
        cy = cell[i] % n_y
        span_x = int(np.ceil(reach / side_x))
        span_y = int(np.ceil(reach / side_y))
        # every cell once, even where the span wraps all the way round
        lo_x, hi_x = (cx - span_x, cx + span_x) if 2 * span_x + 1 < n_x else (0, n_x - 1)
        lo_y, hi_y = (cy - span_y, cy + span_y) if 2 * span_y + 1 < n_y else (0, n_y - 1)
        xi = position[i, 0]
        yi = position[i, 1]
        li = label[i]
        for jx in range(lo_x, hi_x + 1):
            ix = jx % n_x
            for jy in range(lo_y, hi_y + 1):
                c = ix * n_y + jy % n_y
                for a in range(start[c], start[c + 1]):
                    j = items[a]
                    dx = position[j, 0] - xi
                    dy = position[j, 1] - yi
                    dx -= length[0] * np.round(dx / length[0])
                    dy -= length[1] * np.round(dy / length[1])
                    d2 = dx * dx + dy * dy
                    if d2 > reach2:
                        continue
                    r = np.searchsorted(radii2, d2)
                    local_all[r] += 1
                    if label[j] == li:
                        local_same[r] += 1
        _add_centre(local_same, local_all, radii, boundary[i], sum_same, sum_all, n_centres)
    return sum_same, sum_all, n_centres


def euclidean_mass_profile(
    cells: CellList, label: np.ndarray, boundary: np.ndarray, radii=DEFAULT_RADII
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Mean number of nodes within Euclidean distance R of a node (the node itself included).

    Parameters
    ----------
    cells : cell list of all grain centres (see :class:`CellList`)
    label : int64 (n,) cluster of each grain, -1 for grains that are not nodes
    boundary : float (n,) distance of each grain to the boundary; centre i enters R only if
        ``boundary[i] >= R``
    radii : increasing radii R [d]

    In a periodic cell list (``cells.box``) distances are minimum-image distances.

    Returns
    -------
    (M_same, M_all, n_centres): ``<M(R)>`` counting the nodes of the centre's cluster, counting
    all nodes, and the number of centres at each R; NaN where no centre qualifies.
    """
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if radii.ndim != 1 or radii.size == 0 or radii[0] <= 0 or np.any(np.diff(radii) <= 0):
        raise ValueError("radii must be positive and increasing")
    if cells.box is not None:
        sum_same, sum_all, n_centres = _euclidean_mass_periodic(
            cells.position,
            np.ascontiguousarray(label, dtype=np.int64),
            np.ascontiguousarray(boundary, dtype=np.float64),
            radii,
            cells.cell,
            cells.shape[0],
            cells.shape[1],
            _box_low_length(cells.box)[1],
        )
        return _mean_profiles(sum_same, sum_all, n_centres)
    sum_same, sum_all, n_centres = _euclidean_mass(
        cells.position,
        np.ascontiguousarray(label, dtype=np.int64),
        np.ascontiguousarray(boundary, dtype=np.float64),
        radii,
        cells.cell,
        cells.cell_size,
        cells.shape[0],
        cells.shape[1],
    )
    return _mean_profiles(sum_same, sum_all, n_centres)


def _mean_profiles(sum_same, sum_all, n_centres):
    with np.errstate(invalid="ignore", divide="ignore"):
        mean_same = np.where(n_centres > 0, sum_same / np.maximum(n_centres, 1), np.nan)
        mean_all = np.where(n_centres > 0, sum_all / np.maximum(n_centres, 1), np.nan)
    return mean_same, mean_all, n_centres


@njit(cache=True, nogil=True)
def _euclidean_mass_nested(
    position, labels, boundary, radii, cell, cell_size, n_x, n_y, length, first, stop
):
    """Sums of both Euclidean mass profiles of nested networks, for the centres first..stop-1.

    ``labels[t]`` are the cluster labels of network t (-1: not a node); the nodes of network
    t + 1 are nodes of network t. The neighbours of a centre within the largest radius are found
    once (cell lists of the nodes of network 0) and, network after network, cut down to the
    nodes of the next one. With ``length`` empty the cells are those of :func:`_euclidean_mass`
    (shell found from a lookup table), else those of :func:`_euclidean_mass_periodic` on the
    torus (shell by binary search), so each pair lands in the same shell as there.

    Returns int64 (T, R) arrays: sum_same, sum_all and n_centres with centres kept at R <= their
    boundary distance, and sum_same with every node a centre at every R.
    """
    n_networks, n = labels.shape
    n_radii = radii.size
    radii2 = radii * radii
    reach = radii[n_radii - 1]
    reach2 = reach * reach
    periodic = length.size > 0
    start, items = _node_cells(labels[0], cell, n_x * n_y)
    sum_same = np.zeros((n_networks, n_radii), dtype=np.int64)
    sum_all = np.zeros((n_networks, n_radii), dtype=np.int64)
    n_centres = np.zeros((n_networks, n_radii), dtype=np.int64)
    sum_every = np.zeros((n_networks, n_radii), dtype=np.int64)
    shell_count = np.zeros(n_radii, dtype=np.int64)
    run_end = np.zeros(n_radii, dtype=np.int64)
    fill = np.zeros(n_radii, dtype=np.int64)
    near = np.empty(n, dtype=np.int64)
    shell = np.empty(n, dtype=np.int64)
    by_shell = np.empty(n, dtype=np.int32)
    n_table = 4096
    table_step = radii2[n_radii - 1] / n_table
    table = np.empty(n_table + 1, dtype=np.int64)
    for q in range(n_table + 1):
        table[q] = np.searchsorted(radii2, q * table_step)
    for i in range(first, stop):
        if labels[0, i] < 0:
            continue
        xi = position[i, 0]
        yi = position[i, 1]
        n_near = 0
        if periodic:
            side_x = length[0] / n_x
            side_y = length[1] / n_y
            cx = cell[i] // n_y
            cy = cell[i] % n_y
            span_x = int(np.ceil(reach / side_x))
            span_y = int(np.ceil(reach / side_y))
            lo_x, hi_x = (cx - span_x, cx + span_x) if 2 * span_x + 1 < n_x else (0, n_x - 1)
            lo_y, hi_y = (cy - span_y, cy + span_y) if 2 * span_y + 1 < n_y else (0, n_y - 1)
            for jx in range(lo_x, hi_x + 1):
                ix = jx % n_x
                for jy in range(lo_y, hi_y + 1):
                    c = ix * n_y + jy % n_y
                    for a in range(start[c], start[c + 1]):
                        j = items[a]
                        dx = position[j, 0] - xi
                        dy = position[j, 1] - yi
                        dx -= length[0] * np.round(dx / length[0])
                        dy -= length[1] * np.round(dy / length[1])
                        d2 = dx * dx + dy * dy
                        if d2 > reach2:
                            continue
                        near[n_near] = j
                        shell[n_near] = np.searchsorted(radii2, d2)
                        n_near += 1
        else:
            cx = cell[i] // n_y
            cy = cell[i] % n_y
            span = int(np.ceil(reach / cell_size))
            for ix in range(max(cx - span, 0), min(cx + span + 1, n_x)):
                for iy in range(max(cy - span, 0), min(cy + span + 1, n_y)):
                    c = ix * n_y + iy
                    for a in range(start[U(c)], start[U(c) + U(1)]):
                        j = U(items[U(a)])
                        dx = position[j, U(0)] - xi
                        dy = position[j, U(1)] - yi
                        d2 = dx * dx + dy * dy
                        if d2 > reach2:
                            continue
                        r = table[U(int(d2 / table_step))]
                        while radii2[U(r)] < d2:
                            r += 1
                        near[U(n_near)] = j
                        shell[U(n_near)] = r
                        n_near += 1
        # the neighbours by shell (counting sort): per network, each shell's counts are then
        # sums over a run, kept in registers instead of increments of one memory cell
        shell_count[:] = 0
        for a in range(n_near):
            shell_count[U(shell[U(a)])] += 1
        run_end[0] = shell_count[0]
        for r in range(1, n_radii):
            run_end[r] = run_end[r - 1] + shell_count[r]
        for r in range(n_radii):
            fill[r] = run_end[r] - shell_count[r]
        for a in range(n_near):
            r = shell[U(a)]
            by_shell[U(fill[r])] = near[U(a)]
            fill[r] += 1
        # radii at which the centre's disc lies inside the cell (none below the first radius)
        n_inside = 0
        if boundary[i] >= radii[0]:
            while n_inside < n_radii and radii[n_inside] <= boundary[i]:
                n_inside += 1
        for t in range(n_networks):
            li = labels[U(t), U(i)]
            if li < 0:
                break  # nested: not a node of any later network either
            labels_t = labels[U(t)]
            kept = 0
            begin = 0
            cum_same = 0
            cum_all = 0
            for r in range(n_radii):
                n_all = 0
                n_same = 0
                for a in range(begin, run_end[r]):
                    j = by_shell[U(a)]
                    lj = labels_t[U(j)]
                    # branch-free: the pairs of a centre are kept or dropped in no pattern
                    by_shell[U(kept)] = j
                    kept += lj >= 0
                    n_all += lj >= 0
                    n_same += lj == li
                begin = run_end[r]
                run_end[r] = kept
                cum_same += n_same
                cum_all += n_all
                sum_every[t, r] += cum_same
                if r < n_inside:
                    sum_same[t, r] += cum_same
                    sum_all[t, r] += cum_all
                    n_centres[t, r] += 1
    return sum_same, sum_all, n_centres, sum_every


def euclidean_mass_profiles(
    cells: CellList,
    labels: np.ndarray,
    boundary: np.ndarray,
    radii=DEFAULT_RADII,
    chunks: int = 1,
    map_chunks=map,
) -> list[tuple[np.ndarray, ...]]:
    """:func:`euclidean_mass_profile` of nested networks, with and without the boundary rule.

    Parameters
    ----------
    cells, boundary, radii : as for :func:`euclidean_mass_profile`
    labels : int (T, n) cluster labels of T networks on the same grains (-1: not a node); the
        nodes of network t + 1 must be nodes of network t (networks at increasing thresholds)
    chunks : the centres are split into this many runs, summed afterwards (same numbers)
    map_chunks : how the runs are evaluated (``map``, or a thread pool's ``map``)

    Returns
    -------
    For each network: (M_same, M_all, n_centres) of ``euclidean_mass_profile(cells, label,
    boundary, radii)`` followed by (M_same, n_centres) of the same call with every node a centre
    at every R (boundary = inf). Equal, bit for bit, to those calls: the counts are integer sums.
    """
    radii = np.ascontiguousarray(radii, dtype=np.float64)
    if radii.ndim != 1 or radii.size == 0 or radii[0] <= 0 or np.any(np.diff(radii) <= 0):
        raise ValueError("radii must be positive and increasing")
    # int32 labels (any cluster index of fewer than 2^31 grains): half the memory traffic
    labels = np.ascontiguousarray(labels, dtype=np.int32)
    if labels.ndim != 2 or labels.shape[1] != cells.position.shape[0]:
        raise ValueError("labels must be an int array (networks, grains)")
    node = labels >= 0
    if np.any(node[1:] & ~node[:-1]):
        raise ValueError("the networks are not nested: a node of one is no node of the one before")
    boundary = np.ascontiguousarray(boundary, dtype=np.float64)
    length = np.empty(0) if cells.box is None else _box_low_length(cells.box)[1]
    n = labels.shape[1]
    edges = np.linspace(0, n, max(int(chunks), 1) + 1).astype(np.int64)

    def run(bounds):
        return _euclidean_mass_nested(
            cells.position, labels, boundary, radii, cells.cell, cells.cell_size,
            cells.shape[0], cells.shape[1], length, bounds[0], bounds[1],
        )  # fmt: skip

    parts = list(map_chunks(run, list(zip(edges[:-1], edges[1:], strict=True))))
    # int64 counts: the chunks' sums add up exactly in any order
    sum_same, sum_all, n_centres, sum_every = (
        np.sum([part[k] for part in parts], axis=0) for k in range(4)
    )
    n_nodes = np.count_nonzero(node, axis=1)
    every_centres = np.repeat(n_nodes[:, np.newaxis], radii.size, axis=1).astype(np.int64)
    out: list[tuple[np.ndarray, ...]] = []
    for t in range(labels.shape[0]):
        same, every, centres = _mean_profiles(sum_same[t], sum_all[t], n_centres[t])
        same_all_centres, _, _ = _mean_profiles(sum_every[t], sum_every[t], every_centres[t])
        out.append((same, every, centres, same_all_centres, every_centres[t].copy()))
    return out


@njit(cache=True, nogil=True)
def _chemical_mass(indptr, indices, eligible_depth, max_depth):
    n = indptr.size - 1
    total = np.zeros(max_depth + 1, dtype=np.float64)
    n_centres = np.zeros(max_depth + 1, dtype=np.int64)
    per_level = np.zeros(max_depth + 1, dtype=np.int64)
    seen = np.zeros(n, dtype=np.int64)
    origin = 1
    ball = np.empty(n + 1, dtype=np.int64)
    for i in range(n):
        if indptr[i + 1] == indptr[i]:
            continue
        depth = min(max_depth, eligible_depth[i])
        if depth < 1:
            continue
        size = _stamped_ball(indptr, indices, i, depth, seen, origin, ball)
        per_level[: depth + 1] = 0
        for a in range(size):
            per_level[U(seen[U(ball[U(a)])] - origin)] += 1
        origin += depth + 1
        cumulative = 0
        for d in range(depth + 1):
            cumulative += per_level[d]
            total[d] += cumulative
            n_centres[d] += 1
    return total, n_centres


def chemical_mass_profile(
    graph: CSRGraph,
    distances=DEFAULT_CHEMICAL_DISTANCES,
    boundary: np.ndarray | None = None,
    step: float = 1.0,
) -> tuple[np.ndarray, np.ndarray]:
    """Cluster growing: mean number of nodes within geodesic distance l of a node.

    Formula: ``<M(l)> = (1/n_l) sum_i #{j : l_ij <= l}`` over the n_l centres i allowed at l; with
    ``boundary`` given, centre i is allowed at l iff ``boundary[i] >= l * step``; else every node.

    Returns
    -------
    (M, n_centres) at each l in ``distances``; M is NaN where no centre qualifies.

    Reference: Song, Havlin & Makse, Nature 433, 392 (2005), "cluster-growing method".
    """
    distances = np.asarray(distances, dtype=np.int64)
    if distances.ndim != 1 or distances.size == 0 or distances.min() < 1:
        raise ValueError("chemical distances must be integers >= 1")
    max_depth = int(distances.max())
    n = graph.n_vertices
    if boundary is None:
        eligible = np.full(n, max_depth, dtype=np.int64)
    else:
        if step <= 0:
            raise ValueError(f"step must be positive, got {step}")
        eligible = np.floor(np.asarray(boundary, dtype=np.float64) / step).astype(np.int64)
        eligible = np.clip(eligible, -1, max_depth)
    total, n_centres = _chemical_mass(graph.indptr, graph.indices, eligible, max_depth)
    centres = n_centres[distances]
    with np.errstate(invalid="ignore", divide="ignore"):
        mean = np.where(centres > 0, total[distances] / np.maximum(centres, 1), np.nan)
    return mean, centres


def mass_dimension(
    scale, mass, n_centres, fit_range=(2.0, 8.0), min_centres: int = 10
) -> PowerLawFit:
    """Mass dimension from ``<M> ∝ scale^{d_M}`` (scale = R or l).

    Fit of log <M> on log scale over ``fit_range`` (inclusive), at the points with at least
    ``min_centres`` centres and ``<M>`` > 0; needs 3 points, else NaN.
    """
    scale = np.asarray(scale, dtype=np.float64)
    mass = np.asarray(mass, dtype=np.float64)
    n_centres = np.asarray(n_centres)
    use = (
        (scale >= fit_range[0] - 1e-12)
        & (scale <= fit_range[1] + 1e-12)
        & (n_centres >= min_centres)
        & np.isfinite(mass)
        & (mass > 0)
    )
    return fit_power_law(scale[use], mass[use])
