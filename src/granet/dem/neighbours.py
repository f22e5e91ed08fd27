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

Periodic cells: a *box array* (:func:`box_array`, layout ``BOX_*``) describes a square or
rectangular cell periodic in x and y. :func:`build_periodic_pairs` finds the pairs on a cell grid
that wraps around the box, with minimum-image distances (M. P. Allen & D. J. Tildesley, *Computer
Simulation of Liquids*, 2nd ed., section 1.6); :func:`wrap_positions` puts the centres back into
the box (done at each list build, as LAMMPS does at each re-neighbouring, so that between two
builds a centre lies at most skin/2 outside the box and one image shift per coordinate gives the
minimum image of any listed pair). The kernels take ``box = None`` for a cell that is not
periodic: numba then compiles them without the periodic branches (``box is None`` is resolved
when the types are).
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


# layout of the periodic box array (float64, BOX_SIZE entries) read by the compiled kernels
#: centre of the box [d]
BOX_CENTRE_X = 0
BOX_CENTRE_Y = 1
#: side lengths L_x, L_y now [d]
BOX_LENGTH_X = 2
BOX_LENGTH_Y = 3
#: side lengths at the last Verlet-list build (an affine deformation since then uses up skin)
BOX_BUILT_X = 4
BOX_BUILT_Y = 5
#: largest listed centre distance at the last build, 2 r_max + skin [d]
BOX_REACH = 6
BOX_SIZE = 7


def box_array(bounds) -> np.ndarray:
    """The box array of a cell periodic in x and y with ``bounds`` (xlo, xhi, ylo, yhi) [d]
    (the ``periodic_box`` of a packing file, granet.io), as the kernels read it.

    Raises ValueError for bounds that are not finite with xlo < xhi, ylo < yhi.
    """
    xlo, xhi, ylo, yhi = (float(value) for value in bounds)
    if not (np.all(np.isfinite([xlo, xhi, ylo, yhi])) and xlo < xhi and ylo < yhi):
        raise ValueError(
            f"periodic box {[xlo, xhi, ylo, yhi]}: expected finite bounds xlo < xhi, ylo < yhi"
        )
    box = np.zeros(BOX_SIZE)
    box[BOX_CENTRE_X] = 0.5 * (xlo + xhi)
    box[BOX_CENTRE_Y] = 0.5 * (ylo + yhi)
    box[BOX_LENGTH_X] = box[BOX_BUILT_X] = xhi - xlo
    box[BOX_LENGTH_Y] = box[BOX_BUILT_Y] = yhi - ylo
    return box


def box_bounds(box: np.ndarray) -> np.ndarray:
    """(xlo, xhi, ylo, yhi) [d] of a box array: the ``periodic_box`` of granet.io."""
    half_x = 0.5 * box[BOX_LENGTH_X]
    half_y = 0.5 * box[BOX_LENGTH_Y]
    return np.array(
        [
            box[BOX_CENTRE_X] - half_x,
            box[BOX_CENTRE_X] + half_x,
            box[BOX_CENTRE_Y] - half_y,
            box[BOX_CENTRE_Y] + half_y,
        ]
    )


@njit(cache=True)
def wrap_positions(position, box):
    """Put every centre into the periodic box [c − L/2, c + L/2) (in place):
    x ← x − L floor((x − c + L/2)/L), the same in y. A centre already inside is left untouched
    (bit for bit)."""
    for axis in range(2):
        centre = box[BOX_CENTRE_X + axis]
        length = box[BOX_LENGTH_X + axis]
        low = centre - 0.5 * length
        for i in range(position.shape[0]):
            x = position[i, axis]
            shift = np.floor((x - low) / length)
            if shift != 0.0:
                position[i, axis] = x - shift * length


@njit(cache=True)
def minimum_image_shift(delta, length, half_length):
    """delta reduced by one box length when it exceeds half of it (either sign): the minimum
    image of a separation |delta| < 3 L/2 (centres at most L/2 outside the box)."""
    if delta > half_length:
        return delta - length
    if delta < -half_length:
        return delta + length
    return delta


@njit(cache=True)
def _periodic_grid(box, cell_size, max_cells):
    """(nx, ny, cell_x, cell_y): a grid of the box with cells at least ``cell_size`` wide, at
    most ``max_cells`` of them."""
    length_x = box[BOX_LENGTH_X]
    length_y = box[BOX_LENGTH_Y]
    while True:
        nx = max(int(length_x / cell_size), 1)
        ny = max(int(length_y / cell_size), 1)
        if nx * ny <= max_cells:
            break
        cell_size *= 1.5
    return nx, ny, length_x / nx, length_y / ny


@njit(cache=True)
def build_periodic_pairs(position, radius, fixed, skin, capacity, box):
    """:func:`build_pairs` in a cell periodic in x and y: all pairs i < j whose minimum-image
    distance is below r_i + r_j + skin, not both fixed.

    Parameters as :func:`build_pairs`, plus ``box`` (:func:`box_array`); its
    ``BOX_BUILT_*`` entries are set to the present side lengths and ``BOX_REACH`` to
    2 r_max + skin. The centres must lie in the box (:func:`wrap_positions`). The box sides
    must exceed twice that reach (checked by the callers), so that a pair has one image within
    reach and the 3 × 3 cells around a grain are distinct (a side of fewer than three cells is
    scanned once, whole).

    Returns (pair_i, pair_j, row_start, n_pairs) as :func:`build_pairs`.
    """
    n = position.shape[0]
    rmax = 0.0
    for i in range(n):
        rmax = max(rmax, radius[i])
    reach = 2.0 * rmax + skin
    box[BOX_BUILT_X] = box[BOX_LENGTH_X]
    box[BOX_BUILT_Y] = box[BOX_LENGTH_Y]
    box[BOX_REACH] = reach
    length_x = box[BOX_LENGTH_X]
    length_y = box[BOX_LENGTH_Y]
    half_x = 0.5 * length_x
    half_y = 0.5 * length_y
    low_x = box[BOX_CENTRE_X] - half_x
    low_y = box[BOX_CENTRE_Y] - half_y
    nx, ny, cell_x, cell_y = _periodic_grid(box, reach, 4 * n + 16)
    n_cells = nx * ny
    cell_of = np.empty(n, np.int64)
    count = np.zeros(n_cells + 1, np.int64)
    for i in range(n):
        # (a centre wrapped to exactly the upper bound belongs to the last cell)
        cx = min(max(int((position[i, 0] - low_x) / cell_x), 0), nx - 1)
        cy = min(max(int((position[i, 1] - low_y) / cell_y), 0), ny - 1)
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
    # the columns (rows) of cells next to a cell: three distinct ones, or the whole side
    span_x = 3 if nx >= 3 else nx
    span_y = 3 if ny >= 3 else ny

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
        first_x = cx - 1 if nx >= 3 else 0
        first_y = cy - 1 if ny >= 3 else 0
        xi = position[i, 0]
        yi = position[i, 1]
        ri = radius[i] + skin
        fixed_i = fixed[i]
        found = 0
        for a in range(span_y):
            # the neighbouring row, wrapped (a comparison: an integer modulo costs more)
            oy = first_y + a
            if oy < 0:
                oy += ny
            elif oy >= ny:
                oy -= ny
            for b in range(span_x):
                ox = first_x + b
                if ox < 0:
                    ox += nx
                elif ox >= nx:
                    ox -= nx
                oc = oy * nx + ox
                for k in range(count[oc], count[oc + 1]):
                    j = cell_grains[k]
                    if j <= i or (fixed_i and fixed[j]):
                        continue
                    dx = xi - position[j, 0]
                    dy = yi - position[j, 1]
                    dx = minimum_image_shift(dx, length_x, half_x)
                    dy = minimum_image_shift(dy, length_y, half_y)
                    cut = ri + radius[j]
                    if dx * dx + dy * dy < cut * cut:
                        # (the row assembly of build_pairs, written out: a helper function
                        # returning its buffer made the builds 30-60 % slower in numba)
                        if found == buffer.shape[0]:
                            bigger = np.empty(2 * found, np.int64)
                            bigger[:found] = buffer
                            buffer = bigger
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
