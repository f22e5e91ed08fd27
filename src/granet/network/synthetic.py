"""Synthetic packing-like inputs for tests and benchmarks of the network metrics.

:func:`lattice_packing` builds a dataset in the packing format of :mod:`granet.io` without any
dynamics: discs on a jittered triangular lattice with a few vacancies, contacts between the closest
lattice neighbours (so that the mean degree is close to that of a frictional jammed packing,
≈ 3.8), a rectangle of wall grains around them, and normal forces drawn from Exp(1). It is *not* a
mechanically equilibrated packing; it only has the shape and the statistics that matter for the
network code (local 2D connectivity, rattlers, wall contacts to be excluded).

:func:`square_lattice_bonds` gives the bonds of a square lattice on a torus (the input of
ordinary bond percolation), :func:`periodic_square_packing` a periodic packing-format dataset on
it (jittered positions, Exp(1) forces, no walls).
"""

from __future__ import annotations

import numpy as np
import xarray as xr

from granet.io import packing_from_arrays
from granet.network.graph import wrap_into_box


def lattice_packing(
    n_bulk: int,
    seed: int = 0,
    vacancy_fraction: float = 0.02,
    mean_degree: float = 3.8,
    jitter: float = 0.06,
) -> xr.Dataset:
    """A packing-format dataset of ``n_bulk`` bulk discs on a jittered triangular lattice.

    Parameters
    ----------
    n_bulk : number of bulk grains N
    seed : seed of every random choice (positions, vacancies, forces); same seed, same dataset
    vacancy_fraction : fraction of lattice sites left empty
    mean_degree : target mean number of bulk–bulk contacts per bulk grain
    jitter : standard deviation of the position noise [d]

    Returns
    -------
    xr.Dataset with the variables of :data:`granet.io.PACKING_VARIABLES`. Bulk–bulk contacts are
    the ``mean_degree * N / 2`` closest pairs among lattice neighbours; each disc has the radius
    half the largest contact distance, so every listed contact has overlap >= 0. Wall grains sit
    one spacing outside the lattice; bulk–wall and wall–wall contacts are listed too.
    """
    if n_bulk < 2:
        raise ValueError("n_bulk must be >= 2")
    rng = np.random.default_rng(seed)
    n_sites = int(np.ceil(n_bulk / (1.0 - vacancy_fraction)))
    n_x = max(2, int(round(np.sqrt(n_sites * 2.0 / np.sqrt(3.0)))))
    n_y = int(np.ceil(n_sites / n_x))
    row, col = np.divmod(np.arange(n_x * n_y), n_x)
    x = col + 0.5 * (row % 2)
    y = row * np.sqrt(3.0) / 2.0
    keep = np.sort(rng.choice(n_x * n_y, size=n_bulk, replace=False))
    site_of = np.full(n_x * n_y, -1, dtype=np.int64)
    site_of[keep] = np.arange(n_bulk)
    position = np.column_stack([x[keep], y[keep]]) + rng.normal(0.0, jitter, size=(n_bulk, 2))

    # lattice neighbours: right, and the two sites of the next row
    lattice_pairs = []
    for r, c in zip(row[keep], col[keep], strict=True):
        here = site_of[r * n_x + c]
        shift = r % 2  # odd rows are shifted right by half a spacing
        for dr, dc in ((0, 1), (1, shift - 1), (1, shift)):
            rr, cc = r + dr, c + dc
            if 0 <= rr < n_y and 0 <= cc < n_x and site_of[rr * n_x + cc] >= 0:
                lattice_pairs.append((here, site_of[rr * n_x + cc]))
    pairs = np.asarray(lattice_pairs, dtype=np.int64)
    gap = np.hypot(*(position[pairs[:, 0]] - position[pairs[:, 1]]).T)
    n_contacts = min(pairs.shape[0], int(round(mean_degree * n_bulk / 2.0)))
    chosen = np.sort(np.argsort(gap, kind="stable")[:n_contacts])
    bulk_pairs = pairs[chosen]
    radius_value = 0.5 * gap[chosen].max()

    # walls: grains one spacing outside the lattice's bounding box
    low = position.min(axis=0) - 1.0
    high = position.max(axis=0) + 1.0
    wall_points = []
    for t in np.arange(low[0], high[0] + 1e-9, 1.0):
        wall_points += [(t, low[1]), (t, high[1])]
    for t in np.arange(low[1] + 1.0, high[1] - 1e-9, 1.0):
        wall_points += [(low[0], t), (high[0], t)]
    wall = np.asarray(wall_points)
    all_position = np.vstack([position, wall])
    n_grain = all_position.shape[0]
    is_wall = np.zeros(n_grain, dtype=np.int8)
    is_wall[n_bulk:] = 1

    # bulk-wall and wall-wall contacts: pairs within 1.05 spacings involving a wall grain
    wall_pairs = []
    for w in range(n_bulk, n_grain):
        distance = np.hypot(*(all_position - all_position[w]).T)
        for j in np.flatnonzero((distance < 1.05) & (np.arange(n_grain) != w)):
            wall_pairs.append((min(j, w), max(j, w)))
    extra = np.unique(np.asarray(wall_pairs, dtype=np.int64).reshape(-1, 2), axis=0)
    contacts = np.vstack([np.sort(bulk_pairs, axis=1), extra])
    n_contact = contacts.shape[0]
    normal_force = rng.exponential(1.0, size=n_contact)
    tangential_force = rng.uniform(-0.25, 0.25, size=n_contact) * normal_force
    distance = np.hypot(*(all_position[contacts[:, 0]] - all_position[contacts[:, 1]]).T)
    radius = np.full(n_grain, radius_value)
    overlap = np.maximum(2.0 * radius_value - distance, 0.0)
    return xr.Dataset(
        {
            "position": (("grain", "xy"), all_position),
            "velocity": (("grain", "xy"), np.zeros((n_grain, 2))),
            "omega": (("grain",), np.zeros(n_grain)),
            "radius": (("grain",), radius),
            "mass": (("grain",), np.ones(n_grain)),
            "wall": (("grain",), is_wall),
            "contact_i": (("contact",), contacts[:, 0]),
            "contact_j": (("contact",), contacts[:, 1]),
            "normal_force": (("contact",), normal_force),
            "tangential_force": (("contact",), tangential_force),
            "overlap": (("contact",), overlap),
        },
        attrs={
            "generator": "granet.network.synthetic.lattice_packing",
            "seed": int(seed),
            "n_bulk": int(n_bulk),
            "vacancy_fraction": float(vacancy_fraction),
            "target_mean_degree": float(mean_degree),
        },
    )


def square_lattice_bonds(n_x: int, n_y: int | None = None) -> tuple[np.ndarray, ...]:
    """The bonds of an ``n_x`` by ``n_y`` square lattice on a torus (periodic in x and y).

    Site ``(i, j)`` (0 <= i < n_x, 0 <= j < n_y) has index ``i n_y + j`` and sits at
    ``(i + 1/2, j + 1/2)`` in the periodic box ``[0, n_x) x [0, n_y)`` (unit spacing); its bonds
    go to ``(i + 1 mod n_x, j)`` and ``(i, j + 1 mod n_y)``, so every site has four neighbours
    and the lattice has ``2 n_x n_y`` bonds, those across the seam joined through their minimum
    image. Both sides must be >= 3 (with 2 sites a side, the two bonds of a pair would coincide).

    Returns
    -------
    (position (n, 2) float64, first (2n,) int64, second (2n,) int64, box (4,) float64
    = (0, n_x, 0, n_y)), bonds listed as all x bonds then all y bonds, ``first < second`` not
    guaranteed.
    """
    n_y = n_x if n_y is None else n_y
    if n_x < 3 or n_y < 3:
        raise ValueError(f"a periodic square lattice needs >= 3 sites a side, got {n_x} x {n_y}")
    ix, iy = np.meshgrid(np.arange(n_x), np.arange(n_y), indexing="ij")
    position = np.column_stack([ix.ravel(), iy.ravel()]).astype(np.float64) + 0.5
    index = (ix * n_y + iy).ravel()
    right = (((ix + 1) % n_x) * n_y + iy).ravel()
    up = (ix * n_y + (iy + 1) % n_y).ravel()
    first = np.concatenate([index, index]).astype(np.int64)
    second = np.concatenate([right, up]).astype(np.int64)
    box = np.array([0.0, n_x, 0.0, n_y], dtype=np.float64)
    return position, first, second, box


def periodic_square_packing(
    n_x: int,
    n_y: int | None = None,
    seed: int = 0,
    bond_fraction: float = 1.0,
    jitter: float = 0.05,
) -> xr.Dataset:
    """A periodic packing-format dataset: discs on a jittered square lattice on a torus.

    Parameters
    ----------
    n_x, n_y : lattice sides (sites; n_y defaults to n_x), both >= 3; N = n_x n_y bulk grains
        and no wall grain
    seed : seed of the jitter, the bond choice and the forces; same seed, same dataset
    bond_fraction : fraction of the ``2 N`` lattice bonds kept as contacts (chosen at random)
    jitter : standard deviation of the position noise [d] (positions wrapped into the box)

    Returns
    -------
    xr.Dataset in the format of :mod:`granet.io` with ``periodic_box = (0, n_x, 0, n_y)``,
    radius 1/2 for every disc, the bonds of :func:`square_lattice_bonds` as contacts and normal
    forces drawn from Exp(1). Like :func:`lattice_packing`, not a mechanically equilibrated
    packing: a periodic input with the connectivity of a 2D contact network (about 2 contacts
    per grain at ``bond_fraction = 1``).
    """
    if not 0.0 < bond_fraction <= 1.0:
        raise ValueError(f"bond_fraction must be in (0, 1], got {bond_fraction}")
    rng = np.random.default_rng(seed)
    position, first, second, box = square_lattice_bonds(n_x, n_y)
    position = position + rng.normal(0.0, jitter, size=position.shape)
    position = wrap_into_box(position, box)
    n_kept = int(round(bond_fraction * first.size))
    kept = np.sort(rng.choice(first.size, size=n_kept, replace=False))
    normal_force = rng.exponential(1.0, size=n_kept)
    return packing_from_arrays(
        position,
        np.full(position.shape[0], 0.5),
        first[kept],
        second[kept],
        normal_force,
        box=tuple(box.tolist()),
        attrs={
            "generator": "granet.network.synthetic.periodic_square_packing",
            "seed": int(seed),
            "bond_fraction": float(bond_fraction),
        },
    )
