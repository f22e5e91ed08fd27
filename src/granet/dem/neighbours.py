"""Cell lists and Verlet pair lists with a skin, and the carry-over of per-pair history.

A Verlet list holds every pair (i < j) with |x_i − x_j| < r_i + r_j + skin, found through a grid of
square cells of side 2 r_max + skin (so that candidates lie in the 3 × 3 block of cells around a
grain): O(N) per build, nothing O(N²). The list stays valid while no grain has moved more than
skin/2 since the build (two grains then approached by at most one skin); the integrator checks that
every step and rebuilds when it fails. Pairs of two fixed grains are left out (they exert forces on
nothing that moves).

Rows are stored CSR-like: the pairs of grain i are ``pair_j[row_start[i]:row_start[i+1]]``, in
increasing j, so that the tangential history of a surviving pair is found again after a rebuild by
merging old and new rows (pair identity, O(pairs)).
"""

from __future__ import annotations

import numpy as np
from numba import njit


@njit(cache=True)
def _grid(position, cell_size, max_cells):
    n = position.shape[0]
    xmin = np.inf
    ymin = np.inf
    xmax = -np.inf
    ymax = -np.inf
    for i in range(n):
        xmin = min(xmin, position[i, 0])
        xmax = max(xmax, position[i, 0])
        ymin = min(ymin, position[i, 1])
        ymax = max(ymax, position[i, 1])
    if n == 0:
        xmin = ymin = xmax = ymax = 0.0
    # a very sparse set (a wide gas) would need too many cells: make them larger
    while True:
        nx = int((xmax - xmin) / cell_size) + 1
        ny = int((ymax - ymin) / cell_size) + 1
        if nx * ny <= max_cells:
            break
        cell_size *= 1.5
    return xmin, ymin, cell_size, nx, ny


@njit(cache=True)
def cell_keys(position, cell_size, max_cells):
    """Row-major cell index of every grain on a grid of side ``cell_size`` (≤ max_cells cells)."""
    n = position.shape[0]
    xmin, ymin, cell_size, nx, ny = _grid(position, cell_size, max_cells)
    keys = np.empty(n, np.int64)
    for i in range(n):
        cx = min(int((position[i, 0] - xmin) / cell_size), nx - 1)
        cy = min(int((position[i, 1] - ymin) / cell_size), ny - 1)
        keys[i] = cy * nx + cx
    return keys


@njit(cache=True)
def build_pairs(position, radius, fixed, skin, capacity):
    """All pairs i < j closer than r_i + r_j + skin, not both fixed.

    Parameters
    ----------
    position (n, 2), radius (n,), fixed (n,) bool, skin [d], capacity : initial size guess.

    Returns
    -------
    (pair_i, pair_j, row_start, n_pairs): int64 arrays (pair arrays may be longer than n_pairs);
    rows ordered by i, j increasing within a row.
    """
    n = position.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, radius[i])
    xmin, ymin, cell_size, nx, ny = _grid(position, 2.0 * rmax + skin, 4 * n + 16)
    n_cells = nx * ny
    cell_of = np.empty(n, np.int64)
    count = np.zeros(n_cells + 1, np.int64)
    for i in range(n):
        cx = min(int((position[i, 0] - xmin) / cell_size), nx - 1)
        cy = min(int((position[i, 1] - ymin) / cell_size), ny - 1)
        c = cy * nx + cx
        cell_of[i] = c
        count[c + 1] += 1
    for c in range(n_cells):
        count[c + 1] += count[c]
    cell_grains = np.empty(n, np.int64)
    fill = count[:-1].copy()
    for i in range(n):
        c = cell_of[i]
        cell_grains[fill[c]] = i
        fill[c] += 1

    capacity = max(capacity, 16)
    pair_i = np.empty(capacity, np.int64)
    pair_j = np.empty(capacity, np.int64)
    row_start = np.empty(n + 1, np.int64)
    buffer = np.empty(64, np.int64)
    n_pairs = 0
    for i in range(n):
        row_start[i] = n_pairs
        c = cell_of[i]
        cx = c % nx
        cy = c // nx
        xi = position[i, 0]
        yi = position[i, 1]
        ri = radius[i] + skin
        fixed_i = fixed[i]
        found = 0
        for oy in range(max(cy - 1, 0), min(cy + 2, ny)):
            for ox in range(max(cx - 1, 0), min(cx + 2, nx)):
                oc = oy * nx + ox
                for k in range(count[oc], count[oc + 1]):
                    j = cell_grains[k]
                    if j <= i or (fixed_i and fixed[j]):
                        continue
                    dx = xi - position[j, 0]
                    dy = yi - position[j, 1]
                    cut = ri + radius[j]
                    if dx * dx + dy * dy < cut * cut:
                        if found == buffer.shape[0]:
                            bigger = np.empty(2 * found, np.int64)
                            bigger[:found] = buffer
                            buffer = bigger
                        # insertion keeps the row sorted by j
                        m = found
                        while m > 0 and buffer[m - 1] > j:
                            buffer[m] = buffer[m - 1]
                            m -= 1
                        buffer[m] = j
                        found += 1
        if n_pairs + found > pair_i.shape[0]:
            new_capacity = max(2 * pair_i.shape[0], n_pairs + found)
            grown_i = np.empty(new_capacity, np.int64)
            grown_j = np.empty(new_capacity, np.int64)
            grown_i[:n_pairs] = pair_i[:n_pairs]
            grown_j[:n_pairs] = pair_j[:n_pairs]
            pair_i = grown_i
            pair_j = grown_j
        for m in range(found):
            pair_i[n_pairs] = i
            pair_j[n_pairs] = buffer[m]
            n_pairs += 1
    row_start[n] = n_pairs
    return pair_i, pair_j, row_start, n_pairs


@njit(cache=True)
def carry_history(old_row_start, old_pair_j, old_history, new_row_start, new_pair_j, new_history):
    """Copy the per-pair history of every pair present in both lists (by identity), zero the rest.

    Both lists are CSR rows over the same grains with j increasing within a row; ``old_history``
    and ``new_history`` are (pairs, width) arrays aligned with their lists.
    """
    n = new_row_start.shape[0] - 1
    width = new_history.shape[1]
    for i in range(n):
        a = old_row_start[i]
        a_end = old_row_start[i + 1]
        for b in range(new_row_start[i], new_row_start[i + 1]):
            j = new_pair_j[b]
            while a < a_end and old_pair_j[a] < j:
                a += 1
            if a < a_end and old_pair_j[a] == j:
                for w in range(width):
                    new_history[b, w] = old_history[a, w]
            else:
                for w in range(width):
                    new_history[b, w] = 0.0


@njit(cache=True)
def first_nonfinite(position, velocity):
    """Index of the first grain with a non-finite position or velocity, or −1."""
    for i in range(position.shape[0]):
        if not (
            np.isfinite(position[i, 0])
            and np.isfinite(position[i, 1])
            and np.isfinite(velocity[i, 0])
            and np.isfinite(velocity[i, 1])
        ):
            return i
    return -1


def history_rows(n: int, history_i: np.ndarray, history_j: np.ndarray, history: np.ndarray):
    """CSR rows (row_start, pair_j, history) of a pair-keyed history (pairs i < j, any order)."""
    order = np.lexsort((history_j, history_i))
    hi = history_i[order]
    row_start = np.searchsorted(hi, np.arange(n + 1)).astype(np.int64)
    return row_start, np.ascontiguousarray(history_j[order]), np.ascontiguousarray(history[order])


def spatial_order(position: np.ndarray, cell_size: float) -> np.ndarray:
    """A permutation putting grains of the same cell next to each other (memory locality)."""
    n = position.shape[0]
    keys = cell_keys(np.ascontiguousarray(position), float(cell_size), 4 * n + 16)
    return np.argsort(keys, kind="stable")
