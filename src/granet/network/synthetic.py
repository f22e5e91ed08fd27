"""Synthetic packing-like inputs for tests and benchmarks of the network metrics.

:func:`lattice_packing` builds a dataset in the packing format of :mod:`granet.io` without any
dynamics: discs on a jittered triangular lattice with a few vacancies, contacts between the closest
lattice neighbours (so that the mean degree is close to that of a frictional jammed packing,
≈ 3.8), a rectangle of wall grains around them, and normal forces drawn from Exp(1). It is *not* a
mechanically equilibrated packing; it only has the shape and the statistics that matter for the
network code (local 2D connectivity, rattlers, wall contacts to be excluded).
"""

from __future__ import annotations

import numpy as np
import xarray as xr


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
    pairs = []
    for r, c in zip(row[keep], col[keep], strict=True):
        here = site_of[r * n_x + c]
        shift = r % 2  # odd rows are shifted right by half a spacing
        for dr, dc in ((0, 1), (1, shift - 1), (1, shift)):
            rr, cc = r + dr, c + dc
            if 0 <= rr < n_y and 0 <= cc < n_x and site_of[rr * n_x + cc] >= 0:
                pairs.append((here, site_of[rr * n_x + cc]))
    pairs = np.asarray(pairs, dtype=np.int64)
    gap = np.hypot(*(position[pairs[:, 0]] - position[pairs[:, 1]]).T)
    n_contacts = min(pairs.shape[0], int(round(mean_degree * n_bulk / 2.0)))
    chosen = np.sort(np.argsort(gap, kind="stable")[:n_contacts])
    bulk_pairs = pairs[chosen]
    radius_value = 0.5 * gap[chosen].max()

    # walls: grains one spacing outside the lattice's bounding box
    low = position.min(axis=0) - 1.0
    high = position.max(axis=0) + 1.0
    wall = []
    for t in np.arange(low[0], high[0] + 1e-9, 1.0):
        wall += [(t, low[1]), (t, high[1])]
    for t in np.arange(low[1] + 1.0, high[1] - 1e-9, 1.0):
        wall += [(low[0], t), (high[0], t)]
    wall = np.asarray(wall)
    all_position = np.vstack([position, wall])
    n_grain = all_position.shape[0]
    is_wall = np.zeros(n_grain, dtype=np.int8)
    is_wall[n_bulk:] = 1

    # bulk-wall and wall-wall contacts: pairs within 1.05 spacings involving a wall grain
    extra = []
    for w in range(n_bulk, n_grain):
        distance = np.hypot(*(all_position - all_position[w]).T)
        for j in np.flatnonzero((distance < 1.05) & (np.arange(n_grain) != w)):
            extra.append((min(j, w), max(j, w)))
    extra = np.unique(np.asarray(extra, dtype=np.int64).reshape(-1, 2), axis=0)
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
