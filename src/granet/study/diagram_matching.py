"""Exact bottleneck and Wasserstein-1 distances between persistence diagrams (ground metric L∞).

A diagram is a set of finite points (x, y); a point is matched to a point of the other diagram at
cost ``max(|x1 - x2|, |y1 - y2|)`` or to the diagonal at cost ``h``, its L∞ distance to its
projection ``((x + y) / 2, (x + y) / 2)`` (half its persistence). The costs are computed as GUDHI
computes them, so the candidate values are the same doubles.

The diagrams of the force filtration have a structure both algorithms use: most β1 points are
essential loops, all with death 0, i.e. on one horizontal line, where the L∞ distance is the
distance in x. Sorted by x, the points within r of a point in x are a contiguous range (found by
bisection with the same floating-point differences as the costs; rounding is monotone).

* :func:`bottleneck_distance`: the smallest r at which some matching costs at most r everywhere.
  By the Mendelsohn-Dulmage theorem that is the larger of two one-sided thresholds: the smallest
  r at which the points of one diagram with h > r can all be matched within r. Each is found by
  augmenting paths from below: r starts at a lower bound (no point can be matched closer than
  its nearest neighbour or the diagonal) and is raised only to the next cost at which a blocked
  search can go on, so the result is exactly one of the costs. (GUDHI's exact mode,
  ``gudhi.bottleneck_distance(..., e=0)``, returns the same double on most diagrams and a larger
  cost on a few.) Line columns already reached are skipped with a union-find, so a search costs
  about its number of rows, not rows times range. A blocked search goes on from what it reached:
  each reached row keeps a lower bound of its cheapest edge to an unreached column in a heap,
  and only the rows with an edge at the raised threshold are searched again.
* :func:`wasserstein_1_distance`: the minimum total cost, a min-cost flow. When most points lie
  on one line: the line points form a path (gap costs), every path node can exchange with the
  diagonal, and the exact dynamic programme over the flow on each gap (:func:`_line_flow`)
  solves that part in O(points × largest flow). The other points are joined to it exactly:
  every path node within their distance to the line at that distance (two 4-ary trees over
  the path, and path nodes at the ends of that window), the other diagram's such points
  directly, the diagonal; the off-line points of the supplying diagram only send and those of
  the other only receive (a unit passing through one is never cheaper than the direct route).
  Their units are then routed by shortest augmenting paths from the path's optimal flow, with
  potentials tightened towards the deficits first and the sources taken by decreasing
  potential. Otherwise the dense shortest-augmenting-path assignment (Jonker-Volgenant /
  Crouse) with the diagonal as a private column of every row, from a row reduction, on each
  row's edges cheaper than the diagonal. Both are optimal up to floating-point rounding.
"""

from __future__ import annotations

import numpy as np
from numba import njit

__all__ = ["bottleneck_distance", "wasserstein_1_distance"]

#: a diagram pair goes through the line when at least this fraction of its points lies on it
LINE_FRACTION = 0.5

#: children of a node of the trees over the path (a wide tree: fewer nodes for a search to
#: pass through on its way down to the path or up from it)
TREE_ARITY = 4


@njit(cache=True, nogil=True, inline="always")
def _linf(x1, y1, x2, y2):
    dx = abs(x1 - x2)
    dy = abs(y1 - y2)
    return dx if dx >= dy else dy


@njit(cache=True, nogil=True)
def _diagonal_costs(x, y):
    h = np.empty(x.size)
    for i in range(x.size):
        mid = (x[i] + y[i]) / 2.0
        h[i] = _linf(x[i], y[i], mid, mid)
    return h


@njit(cache=True, nogil=True, inline="always")
def _range_start(sx, x, r):
    """First k of sorted ``sx`` with not ``x - sx[k] > r``."""
    lo, hi = 0, sx.size
    while lo < hi:
        mid = (lo + hi) // 2
        if x - sx[mid] > r:
            lo = mid + 1
        else:
            hi = mid
    return lo


@njit(cache=True, nogil=True, inline="always")
def _range_end(sx, x, r):
    """First k of sorted ``sx`` with ``sx[k] - x > r``."""
    lo, hi = 0, sx.size
    while lo < hi:
        mid = (lo + hi) // 2
        if sx[mid] - x > r:
            hi = mid
        else:
            lo = mid + 1
    return lo


@njit(cache=True, nogil=True)
def _line_value(y1, y2):
    """The death shared by most points of both diagrams (NaN if no two points share one): those
    points lie on one horizontal line, where the L∞ distance is the distance in birth."""
    y = np.sort(np.concatenate((y1, y2)))
    best, count, value = 1, 1, np.nan
    for k in range(1, y.size):
        count = count + 1 if y[k] == y[k - 1] else 1
        if count > best:
            best, value = count, y[k]
    return value


@njit(cache=True, nogil=True, inline="always")
def _find_next(nxt, ver, stamp, k, end):
    """First line column >= k not visited in search ``stamp`` (``end`` if none)."""
    root = k
    while root < end and ver[root] == stamp:
        root = nxt[root]
    while k < end and ver[k] == stamp and nxt[k] != root:
        following = nxt[k]
        nxt[k] = root
        k = following
    return root


@njit(cache=True, nogil=True, inline="always")
def _find_previous(prv, ver, stamp, k):
    """Last line column <= k not visited in search ``stamp`` (-1 if none)."""
    root = k
    while root >= 0 and ver[root] == stamp:
        root = prv[root]
    while k >= 0 and ver[k] == stamp and prv[k] != root:
        following = prv[k]
        prv[k] = root
        k = following
    return root


@njit(cache=True, nogil=True)
def _lower_bound(rx, ry, rh, lx, yline, ox, oy):
    """max over rows of min(h, nearest column): below it some row has nothing to go to. Columns:
    ``lx`` on the line y = yline and ``(ox, oy)`` off it, each sorted by x."""
    bound = 0.0
    for i in range(rx.size):
        best = rh[i]
        offset = abs(ry[i] - yline)
        if lx.size and offset < best:
            at = _range_start(lx, rx[i], 0.0)
            for k in (at - 1, at):
                if 0 <= k < lx.size:
                    c = max(abs(rx[i] - lx[k]), offset)
                    if c < best:
                        best = c
        start = _range_start(ox, rx[i], 0.0)
        k = start
        while k < ox.size and ox[k] - rx[i] < best:
            c = _linf(rx[i], ry[i], ox[k], oy[k])
            if c < best:
                best = c
            k += 1
        k = start - 1
        while k >= 0 and rx[i] - ox[k] < best:
            c = _linf(rx[i], ry[i], ox[k], oy[k])
            if c < best:
                best = c
            k -= 1
        if best > bound:
            bound = best
    return bound


@njit(cache=True, nogil=True, inline="always")
def _next_edge(i, cap, rx, ry, lx, yline, ox, oy, nxt, prv, col_stamp, stamp):
    """The cheapest edge from row i to a column not reached in search ``stamp``, or ``cap`` if
    none is cheaper (the columns as in :func:`_cover_threshold`)."""
    n_line = lx.size
    best = cap
    if n_line:
        offset = abs(ry[i] - yline)
        at = _range_start(lx, rx[i], 0.0)
        right = _find_next(nxt, col_stamp, stamp, min(at, n_line), n_line)
        if right < n_line:
            c = max(abs(lx[right] - rx[i]), offset)
            if c < best:
                best = c
        left = _find_previous(prv, col_stamp, stamp, at - 1)
        if left >= 0:
            c = max(abs(rx[i] - lx[left]), offset)
            if c < best:
                best = c
    start = _range_start(ox, rx[i], 0.0)
    k = start
    while k < ox.size and ox[k] - rx[i] < best:
        if col_stamp[n_line + k] != stamp:
            c = _linf(rx[i], ry[i], ox[k], oy[k])
            if c < best:
                best = c
        k += 1
    k = start - 1
    while k >= 0 and rx[i] - ox[k] < best:
        if col_stamp[n_line + k] != stamp:
            c = _linf(rx[i], ry[i], ox[k], oy[k])
            if c < best:
                best = c
        k -= 1
    return best


@njit(cache=True, nogil=True)
def _cover_threshold(rx, ry, rh, lx, yline, ox, oy, r):
    """Smallest threshold >= r at which every row with h > threshold can be matched to its own
    column within the threshold; r must not exceed it. Rows sorted by x; columns: ``lx`` on the
    line y = yline (0 .. len(lx)-1) and ``(ox, oy)`` off it (after them), each sorted by x."""
    n = rx.size
    n_line = lx.size
    m = n_line + ox.size
    row4col = np.full(m, -1, dtype=np.int64)
    col4row = np.full(n, -1, dtype=np.int64)
    col_stamp = np.zeros(m, dtype=np.int64)
    row_stamp = np.zeros(n, dtype=np.int64)
    col_from = np.zeros(m, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    pending = np.empty(n, dtype=np.int64)
    rescanned = np.empty(n, dtype=np.int64)
    heap_keys = np.empty(n)
    heap_rows = np.empty(n, dtype=np.int64)
    # skip structure over visited line columns (versioned by search)
    nxt = np.arange(1, n_line + 1, dtype=np.int64)
    prv = np.arange(-1, n_line - 1, dtype=np.int64)
    stamp = 0
    for root in range(n):
        if rh[root] <= r:
            continue
        stamp += 1
        row_stamp[root] = stamp
        queue[0] = root
        head, tail = 0, 1
        end_col, end_row = -1, -1
        n_heap, evaluated, lightest, n_pending, n_rescanned = 0, 0, np.inf, 0, 0
        while rh[root] > r:
            while (n_pending > 0 or head < tail) and end_col < 0:
                if n_pending > 0:
                    n_pending -= 1
                    i = pending[n_pending]
                    rescanned[n_rescanned] = i
                    n_rescanned += 1
                else:
                    i = queue[head]
                    head += 1
                k_line = n_line
                if n_line and abs(ry[i] - yline) <= r:
                    k_line = _find_next(nxt, col_stamp, stamp, _range_start(lx, rx[i], r), n_line)
                    stop = _range_end(lx, rx[i], r)
                    if k_line >= stop:
                        k_line = n_line
                k_off = _range_start(ox, rx[i], r)
                stop_off = _range_end(ox, rx[i], r)
                while True:
                    # the next reachable column: line columns through the skip structure, then
                    # the off-line ones in range
                    if k_line < n_line:
                        k = k_line
                        col_stamp[k] = stamp
                        nxt[k] = k + 1
                        prv[k] = k - 1
                        k_line = _find_next(nxt, col_stamp, stamp, k + 1, n_line)
                        if k_line >= stop:
                            k_line = n_line
                    else:
                        while k_off < stop_off and (
                            col_stamp[n_line + k_off] == stamp or abs(oy[k_off] - ry[i]) > r
                        ):
                            k_off += 1
                        if k_off >= stop_off:
                            break
                        k = n_line + k_off
                        col_stamp[k] = stamp
                        k_off += 1
                    col_from[k] = i
                    owner = row4col[k]
                    if owner < 0:
                        end_col = k
                        break
                    if rh[owner] <= r:
                        # a row that may go to the diagonal gives its column up
                        end_col, end_row = k, owner
                        break
                    if row_stamp[owner] != stamp:
                        row_stamp[owner] = stamp
                        queue[tail] = owner
                        tail += 1
            if end_col >= 0:
                if end_row >= 0:
                    col4row[end_row] = -1
                k = end_col
                while True:
                    i = col_from[k]
                    previous = col4row[i]
                    row4col[k] = i
                    col4row[i] = k
                    if i == root:
                        break
                    k = previous
                break
            # blocked: the next threshold at which this search reaches further, i.e. the cheapest
            # edge from a reached row to an unreached column, or a reached row turning light.
            # Every reached row keeps a lower bound of its cheapest edge in a heap (columns
            # reached only raise it): the smallest is recomputed until it holds
            for q in range(evaluated, tail):
                if rh[queue[q]] < lightest:
                    lightest = rh[queue[q]]
            following = lightest
            for q in range(evaluated, tail):
                i = queue[q]
                c = _next_edge(i, following, rx, ry, lx, yline, ox, oy, nxt, prv, col_stamp, stamp)
                n_heap = _heap_push(heap_keys, heap_rows, n_heap, c, i)
            evaluated = tail
            for q in range(n_rescanned):
                i = rescanned[q]
                c = _next_edge(i, following, rx, ry, lx, yline, ox, oy, nxt, prv, col_stamp, stamp)
                n_heap = _heap_push(heap_keys, heap_rows, n_heap, c, i)
            n_rescanned = 0
            while n_heap > 0 and heap_keys[0] < following:
                i = heap_rows[0]
                c = _next_edge(i, following, rx, ry, lx, yline, ox, oy, nxt, prv, col_stamp, stamp)
                if c == heap_keys[0]:
                    following = c
                    break
                n_heap = _heap_pop(heap_keys, heap_rows, n_heap)
                n_heap = _heap_push(heap_keys, heap_rows, n_heap, c, i)
            r = following
            # the search goes on at the larger threshold, where it reaches what it reached:
            # a reached row that may now go to the diagonal gives its column up, else the rows
            # with an edge at r are searched again (the columns reached are skipped)
            for q in range(1, tail):
                if rh[queue[q]] <= r:
                    end_row = queue[q]
                    end_col = col4row[end_row]
                    break
            while n_heap > 0 and heap_keys[0] <= r:
                pending[n_pending] = heap_rows[0]
                n_pending += 1
                n_heap = _heap_pop(heap_keys, heap_rows, n_heap)
    return r


@njit(cache=True, nogil=True)
def _bottleneck(x1, y1, x2, y2):
    yline = _line_value(y1, y2)
    sides = []
    for xr, yr, xc, yc in ((x1, y1, x2, y2), (x2, y2, x1, y1)):
        order = np.argsort(xr, kind="mergesort")
        rx, ry = xr[order], yr[order]
        rh = _diagonal_costs(rx, ry)
        on = yc == yline
        lx = np.sort(xc[on])
        off = np.flatnonzero(~on)
        off = off[np.argsort(xc[off], kind="mergesort")]
        ox, oy = xc[off], yc[off]
        sides.append((rx, ry, rh, lx, ox, oy, _lower_bound(rx, ry, rh, lx, yline, ox, oy)))
    # the bottleneck distance is the larger one-sided threshold: the side with the larger lower
    # bound first, the other then only from there on
    if sides[1][6] > sides[0][6]:
        sides.reverse()
    rx, ry, rh, lx, ox, oy, bound = sides[0]
    first = _cover_threshold(rx, ry, rh, lx, yline, ox, oy, bound)
    rx, ry, rh, lx, ox, oy, bound = sides[1]
    return _cover_threshold(rx, ry, rh, lx, yline, ox, oy, max(bound, first))


@njit(cache=True, nogil=True, inline="always")
def _heap_push(keys, values, size, key, value):
    k = size
    while k > 0:
        parent = (k - 1) // 2
        if keys[parent] <= key:
            break
        keys[k] = keys[parent]
        values[k] = values[parent]
        k = parent
    keys[k] = key
    values[k] = value
    return size + 1


@njit(cache=True, nogil=True, inline="always")
def _heap_pop(keys, values, size):
    """Remove the root; the caller has read it. Returns the new size."""
    size -= 1
    key = keys[size]
    value = values[size]
    k = 0
    while True:
        child = 2 * k + 1
        if child >= size:
            break
        if child + 1 < size and keys[child + 1] < keys[child]:
            child += 1
        if keys[child] >= key:
            break
        keys[k] = keys[child]
        values[k] = values[child]
        k = child
    if size > 0:
        keys[k] = key
        values[k] = value
    return size


@njit(cache=True, nogil=True)
def _dense_assign(x1, y1, h1, x2, y2, h2):
    """Shortest augmenting paths (Jonker-Volgenant / Crouse) for the minimum-cost matching of
    the rows (diagram 1) to the columns (diagram 2, then a private diagonal column per row), on
    the edges cheaper than both points' diagonals (the others never beat the diagonal), costs
    less both diagonal costs. Returns the column of every row (>= m: its diagonal)."""
    n = x1.size
    m = x2.size
    ncol = m + n
    u = np.zeros(n)
    v = np.zeros(ncol)
    col4row = np.full(n, -1, dtype=np.int64)
    row4col = np.full(ncol, -1, dtype=np.int64)
    dist = np.empty(ncol)
    path = np.empty(ncol, dtype=np.int64)
    final = np.zeros(ncol, dtype=np.bool_)
    visited_rows = np.empty(n, dtype=np.int64)
    visited_cols = np.empty(ncol, dtype=np.int64)
    # the edges of every row (columns ascending), and row reduction: every row's price is its
    # cheapest edge (its diagonal if none is cheaper), which it takes if that column is free;
    # the prices are feasible, the edges taken tight and the free columns' prices zero, so the
    # searches start from there (the edge lists grow by doubling: only the edges are stored)
    edge_ptr = np.zeros(n + 1, dtype=np.int64)
    edge_col = np.empty(16 * n + 16, dtype=np.int64)
    edge_cost = np.empty(16 * n + 16)
    z = 0
    for i in range(n):
        best, pick = 0.0, m + i
        for j in range(m):
            c = _linf(x1[i], y1[i], x2[j], y2[j]) - h1[i] - h2[j]
            if c < 0.0:
                if z == edge_col.size:
                    edge_col = np.concatenate((edge_col, np.empty(z, dtype=np.int64)))
                    edge_cost = np.concatenate((edge_cost, np.empty(z)))
                edge_col[z] = j
                edge_cost[z] = c
                z += 1
            if c < best:
                best, pick = c, j
        edge_ptr[i + 1] = z
        u[i] = best
        if row4col[pick] < 0:
            col4row[i] = pick
            row4col[pick] = i
    for current in range(n):
        if col4row[current] >= 0:
            continue
        dist[:] = np.inf
        final[:] = False
        i = current
        low = 0.0
        n_rows, n_cols = 1, 0
        visited_rows[0] = current
        while True:
            base = low - u[i]
            # relax row i's edges, then pick the nearest column (labels only decrease)
            for z in range(edge_ptr[i], edge_ptr[i + 1]):
                j = edge_col[z]
                if not final[j] and base + edge_cost[z] - v[j] < dist[j]:
                    dist[j] = base + edge_cost[z] - v[j]
                    path[j] = i
            best, pick = np.inf, -1
            for j in range(m):
                if not final[j]:
                    if dist[j] < best or (dist[j] == best and row4col[j] < 0):
                        best, pick = dist[j], j
            j = m + i
            if base - v[j] < dist[j]:
                dist[j] = base - v[j]
                path[j] = i
            for q in range(n_rows):
                j = m + visited_rows[q]
                if not final[j] and dist[j] < best:
                    best, pick = dist[j], j
            j = pick
            final[j] = True
            visited_cols[n_cols] = j
            n_cols += 1
            low = best
            if row4col[j] < 0:
                break
            i = row4col[j]
            visited_rows[n_rows] = i
            n_rows += 1
        u[current] += low
        for q in range(1, n_rows):
            i = visited_rows[q]
            u[i] += low - dist[col4row[i]]
        for q in range(n_cols):
            c = visited_cols[q]
            v[c] -= low - dist[c]
        while True:
            i = path[j]
            row4col[j] = i
            previous = col4row[i]
            col4row[i] = j
            if i == current:
                break
            j = previous
    return col4row


@njit(cache=True, nogil=True)
def _matching_cost(x1, y1, h1, x2, y2, h2, col4row):
    m = x2.size
    taken = np.zeros(m, dtype=np.bool_)
    total = 0.0
    for i in range(x1.size):
        j = col4row[i]
        if j < m:
            taken[j] = True
            total += _linf(x1[i], y1[i], x2[j], y2[j])
        else:
            total += h1[i]
    for j in range(m):
        if not taken[j]:
            total += h2[j]
    return total


@njit(cache=True, nogil=True)
def _line_flow(gap, supply, diagonal, bound):
    """Min-cost flow on a path with a diagonal node: node k has ``supply[k]`` (+1, -1 or 0), may
    send to or take from the diagonal at ``diagonal[k]`` per unit, and moves
    units to its neighbour at ``gap[k]`` per unit. Exact dynamic programme over the flow F_k on
    gap k, restricted to |F_k| < bound. Returns (ok, F, y, cost), y_k the flow k -> diagonal;
    ok is False if the restriction binds (then call again with a larger bound)."""
    p = supply.size
    width = 2 * bound + 1
    values = np.full(width, np.inf)
    values[bound] = 0.0
    moved = np.empty(width)
    source = np.empty(width, dtype=np.int64)
    origin = np.empty((p, width), dtype=np.int32)
    for k in range(p):
        h = diagonal[k]
        # inf-convolution with h|.| (the node's exchange with the diagonal), with its argmin
        for z in range(width):
            moved[z] = values[z]
            source[z] = z
        for z in range(1, width):
            c = moved[z - 1] + h
            if c < moved[z]:
                moved[z] = c
                source[z] = source[z - 1]
        for z in range(width - 2, -1, -1):
            c = moved[z + 1] + h
            if c < moved[z]:
                moved[z] = c
                source[z] = source[z + 1]
        # out-flow F = in-flow + supply - y: shift by the supply, then pay the next gap
        s = supply[k]
        for z in range(width):
            at = z - s
            if 0 <= at < width:
                values[z] = moved[at]
                origin[k, z] = source[at]
            else:
                values[z] = np.inf
                origin[k, z] = bound
            if k < p - 1:
                values[z] += gap[k] * abs(z - bound)
    cost = values[bound]
    flow = np.zeros(max(p - 1, 0), dtype=np.int64)
    y = np.zeros(p, dtype=np.int64)
    after = bound
    ok = True
    for k in range(p - 1, -1, -1):
        before = origin[k, after]
        y[k] = supply[k] + (before - bound) - (after - bound)
        if k > 0:
            flow[k - 1] = before - bound
            if abs(before - bound) >= bound:
                ok = False
        after = before
    return ok, flow, y, cost


@njit(cache=True, nogil=True)
def _tree_levels(p, arity):
    """Levels of a tree of the given arity over leaves 0 .. p-1: (start, count, n_levels), node i
    of level l having the global number start[l] + i (level 0: the leaves themselves)."""
    start = np.zeros(64, dtype=np.int64)
    count = np.zeros(64, dtype=np.int64)
    count[0] = p
    n_levels = 1
    while count[n_levels - 1] > 1:
        start[n_levels] = start[n_levels - 1] + count[n_levels - 1]
        count[n_levels] = (count[n_levels - 1] + arity - 1) // arity
        n_levels += 1
    return start, count, n_levels


@njit(cache=True, nogil=True)
def _cover_nodes(start, count, n_levels, arity, lo, hi, out):
    """Global numbers of tree nodes whose leaf ranges partition [lo, hi]; returns how many were
    written to ``out``."""
    written = 0
    level = 0
    while lo <= hi:
        if level == n_levels - 1:
            for i in range(lo, hi + 1):
                out[written] = start[level] + i
                written += 1
            break
        while lo <= hi and lo % arity:
            out[written] = start[level] + lo
            written += 1
            lo += 1
        while lo <= hi and (hi + 1) % arity and hi != count[level] - 1:
            out[written] = start[level] + hi
            written += 1
            hi -= 1
        if lo > hi:
            break
        lo //= arity
        hi = hi // arity
        level += 1
    return written


@njit(cache=True, nogil=True)
def _line_graph_wasserstein(x1, y1, x2, y2, yline):
    """W1 with the points on the line y = yline as a path (their L∞ distance is the distance
    in x): the path's optimal flow comes from :func:`_line_flow`; the other points reach the
    path through two trees over it (every path node within their distance to the line,
    at that distance), the other diagram's off-line points directly, and the diagonal; their
    units are then routed by shortest augmenting paths from the path's optimal potentials.
    Returns (W1, ok); ok is False if the potentials were not feasible (not expected)."""
    n1 = x1.size
    n2 = x2.size
    h1 = _diagonal_costs(x1, y1)
    h2 = _diagonal_costs(x2, y2)
    on1 = y1 == yline
    on2 = y2 == yline
    off1 = np.flatnonzero(~on1)
    off2 = np.flatnonzero(~on2)
    n_off = off1.size + off2.size
    # every point: (x, y, h, +1 first diagram / -1 second)
    px = np.concatenate((x1, x2))
    py = np.concatenate((y1, y2))
    ph = np.concatenate((h1, h2))
    offs = np.concatenate((off1, n1 + off2))
    n_line = n1 + n2 - n_off
    # path nodes: the line points and, for each off-line point, the ends of its window
    p = n_line + 2 * n_off
    position = np.empty(p)
    owner = np.full(p, -1, dtype=np.int64)
    k = 0
    for q in range(n1 + n2):
        if py[q] == yline:
            position[k] = px[q]
            owner[k] = q
            k += 1
    reach = np.empty(n_off)
    for q in range(n_off):
        o = offs[q]
        reach[q] = abs(py[o] - yline)
        position[k] = px[o] - reach[q]
        position[k + 1] = px[o] + reach[q]
        k += 2
    order = np.argsort(position, kind="mergesort")
    position = position[order]
    owner = owner[order]
    gap = np.empty(max(p - 1, 0))
    for k in range(p - 1):
        gap[k] = position[k + 1] - position[k]
    supply = np.zeros(p, dtype=np.int64)
    # the window ends reach the diagonal too (at their own distance): without that, paths
    # through an off-line point would be shorter than the path's own distances to them
    diagonal = _diagonal_costs(position, np.full(p, yline))
    node_of = np.full(n1 + n2, -1, dtype=np.int64)
    for k in range(p):
        q = owner[k]
        if q >= 0:
            supply[k] = 1 if q < n1 else -1
            diagonal[k] = ph[q]
            node_of[q] = k
    bound = 32
    while True:
        ok, flow, y, _ = _line_flow(gap, supply, diagonal, bound)
        if ok:
            break
        bound *= 2
    # potentials of the path's optimal flow: shortest distances from the diagonal in its
    # residual graph (paths along the line can be taken monotone, so two sweeps suffice)
    potential_line = np.empty(p)
    for k in range(p):
        h = diagonal[k]
        potential_line[k] = -h if y[k] > 0 else h
    for k in range(p - 1):
        w = -gap[k] if flow[k] < 0 else gap[k]
        if potential_line[k] + w < potential_line[k + 1]:
            potential_line[k + 1] = potential_line[k] + w
    for k in range(p - 2, -1, -1):
        w = -gap[k] if flow[k] > 0 else gap[k]
        if potential_line[k + 1] + w < potential_line[k]:
            potential_line[k] = potential_line[k + 1] + w
    if n_off == 0:
        return _flow_cost_line(gap, diagonal, flow, y), True
    # graph: path 0..p-1, two trees over it of internal nodes p + t (down: every node reaches
    # the path nodes under it; up: they reach it), t = tree number - p; then the off-line
    # points and the diagonal
    start, count, n_levels = _tree_levels(p, TREE_ARITY)
    n_tree = start[n_levels - 1] + count[n_levels - 1]
    base_down = 0
    base_up = n_tree - p
    base_off = p + 2 * (n_tree - p)
    diag = base_off + n_off
    n_nodes = diag + 1
    for q in range(n_off):
        node_of[offs[q]] = base_off + q
    covers = np.empty((n_off, 2 * TREE_ARITY * n_levels + TREE_ARITY), dtype=np.int64)
    n_cover = np.zeros(n_off, dtype=np.int64)
    for q in range(n_off):
        o = offs[q]
        lo = _range_start(position, px[o] - reach[q], 0.0)
        hi = _range_end(position, px[o] + reach[q], 0.0) - 1
        n_cover[q] = _cover_nodes(start, count, n_levels, TREE_ARITY, lo, hi, covers[q])
    # parent of every tree node, children of every internal one
    parent_of = np.full(n_tree, -1, dtype=np.int64)
    for level in range(n_levels - 1):
        for i in range(count[level]):
            parent_of[start[level] + i] = start[level + 1] + i // TREE_ARITY
    # off-line pairs of the two diagrams that can beat the diagonal
    pair_first = np.empty(off1.size * off2.size, dtype=np.int64)
    pair_second = np.empty(off1.size * off2.size, dtype=np.int64)
    pair_cost = np.empty(off1.size * off2.size)
    n_pairs = 0
    for qa in range(off1.size):
        a = off1[qa]
        for qb in range(off2.size):
            b = off2[qb]
            c = _linf(x1[a], y1[a], x2[b], y2[b])
            if c < h1[a] + h2[b]:
                pair_first[n_pairs] = qa
                pair_second[n_pairs] = off1.size + qb
                pair_cost[n_pairs] = c
                n_pairs += 1
    n_arcs = 2 * (p - 1) + 2 * n_tree + 2 * (p + n_off) + 2 * n_cover.sum() + 2 * n_pairs
    tail = np.empty(n_arcs, dtype=np.int64)
    head = np.empty(n_arcs, dtype=np.int64)
    cost = np.empty(n_arcs)
    start_flow = np.zeros(n_arcs, dtype=np.int64)
    e = 0
    for k in range(p - 1):
        tail[e], head[e], cost[e] = k, k + 1, gap[k]
        start_flow[e] = max(flow[k], 0)
        tail[e + 1], head[e + 1], cost[e + 1] = k + 1, k, gap[k]
        start_flow[e + 1] = max(-flow[k], 0)
        e += 2
    for t in range(n_tree):
        up = parent_of[t]
        if up >= 0:
            child_down = t if t < p else base_down + t
            child_up = t if t < p else base_up + t
            tail[e], head[e], cost[e] = base_down + up, child_down, 0.0
            tail[e + 1], head[e + 1], cost[e + 1] = child_up, base_up + up, 0.0
            e += 2
    for k in range(p):
        tail[e], head[e], cost[e] = k, diag, diagonal[k]
        tail[e + 1], head[e + 1], cost[e + 1] = diag, k, diagonal[k]
        start_flow[e] = max(y[k], 0)
        start_flow[e + 1] = max(-y[k], 0)
        e += 2
    # an off-line point of the first diagram only sends (to the diagonal, the path below it, the
    # other diagram's points), one of the second only receives: a unit passing through one is
    # never cheaper than the direct route (triangle inequality), so those arcs are left out
    for q in range(n_off):
        o = offs[q]
        if q < off1.size:
            tail[e], head[e], cost[e] = base_off + q, diag, ph[o]
        else:
            tail[e], head[e], cost[e] = diag, base_off + q, ph[o]
        e += 1
    for q in range(n_off):
        for z in range(n_cover[q]):
            t = covers[q, z]
            if q < off1.size:
                tail[e], head[e] = base_off + q, t if t < p else base_down + t
            else:
                tail[e], head[e] = t if t < p else base_up + t, base_off + q
            cost[e] = reach[q]
            e += 1
    for z in range(n_pairs):
        tail[e], head[e] = base_off + pair_first[z], base_off + pair_second[z]
        cost[e] = pair_cost[z]
        e += 1
    n_arcs = e
    # potentials of the nodes off the path: shortest distances from the path and the diagonal
    # over arcs of zero flow (they keep every reduced cost >= 0)
    potential = np.full(n_nodes, np.inf)
    potential[:p] = potential_line
    potential[diag] = 0.0
    # up tree: the smallest potential below (children come before their parent)
    for t in range(p, n_tree):
        potential[base_up + t] = np.inf
    for t in range(n_tree - 1):
        value = potential[t] if t < p else potential[base_up + t]
        up = base_up + parent_of[t]
        potential[up] = min(potential[up], value)
    for q in range(n_off):
        best = ph[offs[q]]
        for z in range(n_cover[q]):
            t = covers[q, z]
            value = potential[t] if t < p else potential[base_up + t]
            best = min(best, value + reach[q])
        potential[base_off + q] = best
    # then through the off-line pairs (Dijkstra over the off-line points, labels as sources)
    pair_ptr = np.zeros(n_off + 1, dtype=np.int64)
    for z in range(n_pairs):
        pair_ptr[pair_first[z] + 1] += 1
        pair_ptr[pair_second[z] + 1] += 1
    for q in range(n_off):
        pair_ptr[q + 1] += pair_ptr[q]
    pair_fill = pair_ptr[:-1].copy()
    pair_other = np.empty(2 * n_pairs, dtype=np.int64)
    pair_length = np.empty(2 * n_pairs)
    for z in range(n_pairs):
        for u, v in ((pair_first[z], pair_second[z]), (pair_second[z], pair_first[z])):
            pair_other[pair_fill[u]] = v
            pair_length[pair_fill[u]] = pair_cost[z]
            pair_fill[u] += 1
    settled_off = np.zeros(n_off, dtype=np.bool_)
    for _ in range(n_off):
        best, u = np.inf, -1
        for q in range(n_off):
            if not settled_off[q] and potential[base_off + q] < best:
                best, u = potential[base_off + q], q
        if u < 0:
            break
        settled_off[u] = True
        for z in range(pair_ptr[u], pair_ptr[u + 1]):
            v = pair_other[z]
            if best + pair_length[z] < potential[base_off + v]:
                potential[base_off + v] = best + pair_length[z]
    # down tree: the smallest of its parent and the off-line points that reach it, or (reached
    # by none) the largest potential below, which keeps its arcs to its children feasible
    largest = np.full(n_tree, -np.inf)
    largest[:p] = potential[:p]
    for t in range(n_tree - 1):
        largest[parent_of[t]] = max(largest[parent_of[t]], largest[t])
    reached = np.full(n_tree, np.inf)
    for q in range(n_off):
        for z in range(n_cover[q]):
            t = covers[q, z]
            if t >= p:
                reached[t] = min(reached[t], potential[base_off + q] + reach[q])
    for t in range(n_tree - 1, p - 1, -1):
        best = reached[t]
        if parent_of[t] >= 0:
            best = min(best, potential[base_down + parent_of[t]])
        potential[base_down + t] = best if best < np.inf else largest[t]
    # residual graph: arc 2e forward (capacity unbounded), 2e + 1 its reverse
    n_res = 2 * n_arcs
    unbounded = n1 + n2 + 1
    res_tail = np.empty(n_res, dtype=np.int64)
    res_head = np.empty(n_res, dtype=np.int64)
    res_cost = np.empty(n_res)
    capacity = np.empty(n_res, dtype=np.int64)
    for a in range(n_arcs):
        res_tail[2 * a], res_head[2 * a], res_cost[2 * a] = tail[a], head[a], cost[a]
        res_tail[2 * a + 1], res_head[2 * a + 1], res_cost[2 * a + 1] = head[a], tail[a], -cost[a]
        capacity[2 * a] = unbounded - start_flow[a]
        capacity[2 * a + 1] = start_flow[a]
    scale = 1.0 + ph.sum()
    for a in range(n_res):
        if capacity[a] > 0:
            u, v = res_tail[a], res_head[a]
            if not (res_cost[a] + potential[u] - potential[v] >= -1e-9 * scale):
                return 0.0, False
    # the residual arcs stored in the order of their tails (a search reads a node's arcs in one
    # run of memory), each with the place of its reverse
    ptr, place = _bucket_order(res_tail, n_nodes)
    arc_tail = np.empty(n_res, dtype=np.int64)
    arc_head = np.empty(n_res, dtype=np.int64)
    arc_cost = np.empty(n_res)
    arc_capacity = np.empty(n_res, dtype=np.int64)
    arc_reverse = np.empty(n_res, dtype=np.int64)
    for a in range(n_res):
        z = place[a]
        arc_tail[z], arc_head[z], arc_cost[z] = res_tail[a], res_head[a], res_cost[a]
        arc_capacity[z] = capacity[a]
        arc_reverse[z] = place[a ^ 1]
    excess = np.zeros(n_nodes, dtype=np.int64)
    for a in off1:
        excess[node_of[a]] += 1
    for b in off2:
        excess[node_of[n1 + b]] -= 1
    excess[diag] += off2.size - off1.size
    _toward_deficits(n_nodes, arc_tail, arc_head, arc_cost, arc_capacity, potential, excess)
    # the second diagram's off-line points only receive (one unit each)
    receiver = np.zeros(n_nodes, dtype=np.bool_)
    receiver[base_off + off1.size : base_off + n_off] = True
    _route(
        n_nodes,
        ptr,
        arc_tail,
        arc_head,
        arc_cost,
        arc_capacity,
        arc_reverse,
        potential,
        excess,
        receiver,
    )
    total = 0.0
    for a in range(n_arcs):
        total += arc_capacity[place[2 * a + 1]] * cost[a]
    return total, True


@njit(cache=True, nogil=True)
def _bucket_order(keys, n_buckets):
    """A stable counting sort of items by ``keys`` (each in 0..n_buckets-1): ``ptr`` with the
    slots of key k at ptr[k]..ptr[k+1]-1, and ``slot[i]`` the slot of item i (items of one key
    in their order)."""
    ptr = np.zeros(n_buckets + 1, dtype=np.int64)
    for i in range(keys.size):
        ptr[keys[i] + 1] += 1
    for k in range(n_buckets):
        ptr[k + 1] += ptr[k]
    fill = ptr[:-1].copy()
    slot = np.empty(keys.size, dtype=np.int64)
    for i in range(keys.size):
        slot[i] = fill[keys[i]]
        fill[keys[i]] += 1
    return ptr, slot


@njit(cache=True, nogil=True)
def _flow_cost_line(gap, diagonal, flow, y):
    total = 0.0
    for k in range(flow.size):
        total += abs(flow[k]) * gap[k]
    for k in range(y.size):
        if y[k] != 0:
            total += abs(y[k]) * diagonal[k]
    return total


@njit(cache=True, nogil=True)
def _toward_deficits(n_nodes, arc_tail, arc_head, arc_cost, capacity, potential, excess):
    """Lower every potential by its node's reduced distance to the nearest node with deficit
    (Dijkstra backwards from them; nodes not reached by the largest one settled): the reduced
    costs stay >= 0 and the routes to the deficits cost nothing, so the searches of
    :func:`_route` start tight."""
    n_res = arc_tail.size
    in_ptr, slot = _bucket_order(arc_head, n_nodes)
    incoming = np.empty(n_res, dtype=np.int64)
    for a in range(n_res):
        incoming[slot[a]] = a
    dist = np.full(n_nodes, np.inf)
    done = np.zeros(n_nodes, dtype=np.bool_)
    heap_keys = np.empty(n_res + n_nodes)
    heap_values = np.empty(n_res + n_nodes, dtype=np.int64)
    size = 0
    for v in range(n_nodes):
        if excess[v] < 0:
            dist[v] = 0.0
            size = _heap_push(heap_keys, heap_values, size, 0.0, v)
    last = 0.0
    while size > 0:
        d = heap_keys[0]
        v = heap_values[0]
        size = _heap_pop(heap_keys, heap_values, size)
        if done[v] or d > dist[v]:
            continue
        done[v] = True
        last = d
        for z in range(in_ptr[v], in_ptr[v + 1]):
            a = incoming[z]
            if capacity[a] <= 0:
                continue
            u = arc_tail[a]
            if done[u]:
                continue
            # a reduced cost below zero is rounding: taken as zero
            nd = d + max(arc_cost[a] + potential[u] - potential[v], 0.0)
            if nd < dist[u]:
                dist[u] = nd
                size = _heap_push(heap_keys, heap_values, size, nd, u)
    for u in range(n_nodes):
        potential[u] -= dist[u] if done[u] else last


@njit(cache=True, nogil=True)
def _route(
    n_nodes, ptr, arc_tail, arc_head, arc_cost, capacity, reverse, potential, excess, receiver
):
    """Successive shortest augmenting paths (Dijkstra on reduced costs) from every node with
    excess to the nearest node with deficit, until none is left. Nodes reached at no extra
    reduced cost (the path's flow-carrying stretches) go on a stack instead of the heap. The arcs
    of node u are ``ptr[u] .. ptr[u + 1] - 1``; ``reverse`` is the place of each one's reverse.
    A ``receiver`` node has no arc out but the reverses of its arcs in and a deficit of one
    unit: at most one of them has capacity (that of the arc its unit came by), the only one read."""
    feeder = np.full(n_nodes, -1, dtype=np.int64)
    dist = np.zeros(n_nodes)
    parent = np.full(n_nodes, -1, dtype=np.int64)
    seen = np.zeros(n_nodes, dtype=np.int64)
    done = np.zeros(n_nodes, dtype=np.int64)
    settled = np.empty(n_nodes, dtype=np.int64)
    heap_keys = np.empty(arc_tail.size + n_nodes)
    heap_values = np.empty(arc_tail.size + n_nodes, dtype=np.int64)
    stack = np.empty(arc_tail.size + n_nodes, dtype=np.int64)
    stamp = 0
    sources = np.flatnonzero(excess > 0)
    sources = sources[np.argsort(-potential[sources], kind="mergesort")]
    for s in sources:
        while excess[s] > 0:
            stamp += 1
            dist[s] = 0.0
            seen[s] = stamp
            size = 0
            stack[0] = s
            top = 1
            n_settled = 0
            target = -1
            # the shortest distance to a deficit found so far: nothing at or beyond it is settled
            # before the search ends, so it is not queued
            ceiling = np.inf
            while size > 0 or top > 0:
                if top > 0:
                    top -= 1
                    u = stack[top]
                    d = dist[u]
                    if done[u] == stamp:
                        continue
                else:
                    d = heap_keys[0]
                    u = heap_values[0]
                    size = _heap_pop(heap_keys, heap_values, size)
                    if done[u] == stamp or d > dist[u]:
                        continue
                done[u] = stamp
                settled[n_settled] = u
                n_settled += 1
                if excess[u] < 0:
                    target = u
                    break
                first, last = ptr[u], ptr[u + 1]
                if receiver[u]:
                    first = feeder[u] if feeder[u] >= 0 else last
                    last = first + 1 if feeder[u] >= 0 else last
                for a in range(first, last):
                    if capacity[a] <= 0:
                        continue
                    v = arc_head[a]
                    if done[v] == stamp:
                        continue
                    nd = d + arc_cost[a] + potential[u] - potential[v]
                    if nd >= ceiling:
                        continue
                    if seen[v] != stamp or nd < dist[v]:
                        seen[v] = stamp
                        dist[v] = nd
                        parent[v] = a
                        if excess[v] < 0:
                            ceiling = nd
                        if nd <= d:
                            stack[top] = v
                            top += 1
                            if excess[v] < 0:
                                # no node is nearer: it is settled next, as the target
                                break
                        else:
                            size = _heap_push(heap_keys, heap_values, size, nd, v)
            far = dist[target]
            for z in range(n_settled):
                u = settled[z]
                potential[u] += dist[u] - far
            amount = min(excess[s], -excess[target])
            v = target
            while v != s:
                a = parent[v]
                amount = min(amount, capacity[a])
                v = arc_tail[a]
            v = target
            while v != s:
                a = parent[v]
                capacity[a] -= amount
                capacity[reverse[a]] += amount
                if receiver[v]:
                    feeder[v] = reverse[a]
                v = arc_tail[a]
            excess[s] -= amount
            excess[target] += amount


@njit(cache=True, nogil=True)
def _assignment_wasserstein(x1, y1, x2, y2):
    """W1 by the dense shortest-augmenting-path assignment. Rows are taken in a scrambled
    order: in birth order each new row pushes a long chain of earlier ones along."""
    order = np.argsort((np.arange(x1.size) * 0.6180339887498949) % 1.0)
    x1 = x1[order]
    y1 = y1[order]
    h1 = _diagonal_costs(x1, y1)
    h2 = _diagonal_costs(x2, y2)
    return _matching_cost(x1, y1, h1, x2, y2, h2, _dense_assign(x1, y1, h1, x2, y2, h2))


@njit(cache=True, nogil=True)
def _wasserstein(x1, y1, x2, y2):
    """(W1, method): 0 through the line (most points on one line), 1 the dense assignment."""
    yline = _line_value(y1, y2)
    n_line = np.count_nonzero(y1 == yline) + np.count_nonzero(y2 == yline)
    if n_line > 0 and n_line >= LINE_FRACTION * (x1.size + x2.size):
        # the diagram with more off-line points supplies: the diagonal then only absorbs, and
        # a search never starts from it (it reaches every point)
        if np.count_nonzero(y1 != yline) < np.count_nonzero(y2 != yline):
            x1, y1, x2, y2 = x2, y2, x1, y1
        value, ok = _line_graph_wasserstein(x1, y1, x2, y2, yline)
        if ok:
            return value, 0
    return _assignment_wasserstein(x1, y1, x2, y2), 1


def _points(diagram: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    points = np.ascontiguousarray(diagram, dtype=np.float64).reshape(-1, 2)
    if not np.isfinite(points).all():
        raise ValueError("diagram distances: every point of a diagram must be finite")
    return np.ascontiguousarray(points[:, 0]), np.ascontiguousarray(points[:, 1])


def bottleneck_distance(first: np.ndarray, second: np.ndarray) -> float:
    """Exact bottleneck distance between two diagrams of finite (x, y) points (ground metric L∞):
    the smallest cost at which a matching costs at most that everywhere, one of the costs."""
    x1, y1 = _points(first)
    x2, y2 = _points(second)
    return float(_bottleneck(x1, y1, x2, y2))


def wasserstein_1_distance(first: np.ndarray, second: np.ndarray) -> float:
    """Exact Wasserstein-1 distance between two diagrams of finite (x, y) points (ground metric
    L∞): the cost of a minimum-cost matching, optimal up to floating-point rounding."""
    x1, y1 = _points(first)
    x2, y2 = _points(second)
    value, _ = _wasserstein(x1, y1, x2, y2)
    return float(value)
