"""Where the pebble game's floppy modes and the exact ``k N - rank(R)`` of rigidity matrices differ.

Disc contacts are not generic body–bar frameworks (every normal bar passes through both centres,
the contact point lies on the line of centres), so the (3, 3) count can exceed rank(R) and the
game can miss floppy modes. The game's F is never above the exact one; this script counts where
it is below:

* random disc networks: N = 2..15 discs of radii U(0.4, 0.6) at uniform positions in a square of
  side 0.9 sqrt(N), contacts = overlapping pairs, each contact sliding with probability p, for
  p in ``--sliding``; ``--cases`` networks per p; both games (the (2, 3) game must agree always);
* a 3 x 3 square of touching discs, every contact non-sliding (counter-rotating gears);
* DEM packings (files given with ``--packings``): both games at the thresholds of ``--thresholds``,
  the exact rank per connected component of the threshold network (R is block diagonal over
  them; the largest component at small f makes a dense SVD of up to 3 N columns).

    PYTHONPATH=src .venv/bin/python benchmarks/network/rigidity_caveat.py \\
        --packings /tmp/rigidity-A-256-0.nc /tmp/rigidity-A-2048-0.nc
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from granet.network.clusters import connected_components
from granet.network.graph import bulk_contacts, csr_from_edges
from granet.network.rigidity import (
    GAMES,
    contact_bonds,
    rank_floppy_modes,
    rigid_clusters_edges,
    rigidity_sweep,
)


def disc_network(n, rng):
    """Random overlapping discs with at least one contact."""
    while True:
        position = rng.uniform(0.0, 0.9 * np.sqrt(n), (n, 2))
        radius = rng.uniform(0.4, 0.6, n)
        first, second = np.triu_indices(n, 1)
        gap = np.hypot(*(position[first] - position[second]).T)
        touching = gap < radius[first] + radius[second]
        if touching.any():
            return position, radius, first[touching], second[touching]


def random_networks(sliding_probabilities, cases, seed):
    rng = np.random.default_rng(seed)
    rows = []
    for probability in sliding_probabilities:
        differences = {}
        frictionless_differences = {}
        for _ in range(cases):
            n = int(rng.integers(2, 16))
            position, radius, first, second = disc_network(n, rng)
            bonds = np.where(rng.uniform(size=first.size) < probability, 1, 2)
            game = rigid_clusters_edges(n, first, second, bonds).floppy_modes
            exact = rank_floppy_modes(position, radius, first, second, bonds)
            differences[exact - game] = differences.get(exact - game, 0) + 1
            game = rigid_clusters_edges(n, first, second, game="frictionless").floppy_modes
            exact = rank_floppy_modes(position, radius, first, second, game="frictionless")
            key = exact - game
            frictionless_differences[key] = frictionless_differences.get(key, 0) + 1
        rows.append(
            {
                "sliding_probability": probability,
                "cases": cases,
                "frictional_rank_minus_game": dict(sorted(differences.items())),
                "frictionless_rank_minus_game": dict(sorted(frictionless_differences.items())),
            }
        )
    return rows


def square_of_gears(side=3):
    position = np.array([(x, y) for y in range(side) for x in range(side)], dtype=np.float64)
    radius = np.full(side * side, 0.5)
    first, second = [], []
    for y in range(side):
        for x in range(side):
            here = y * side + x
            if x + 1 < side:
                first.append(here)
                second.append(here + 1)
            if y + 1 < side:
                first.append(here)
                second.append(here + side)
    game = rigid_clusters_edges(side * side, first, second).floppy_modes
    exact = rank_floppy_modes(position, radius, first, second)
    return {"side": side, "game_floppy_modes": game, "rank_floppy_modes": exact}


def component_rank_floppy(contacts, keep, bonds, game):
    """k N - rank(R), the rank summed over the connected components of the network."""
    k = GAMES[game][0]
    graph = csr_from_edges(contacts.n_bulk, contacts.first[keep], contacts.second[keep])
    label = connected_components(graph).label
    first = contacts.first[keep]
    second = contacts.second[keep]
    bonds = bonds[keep]
    rank = 0
    for cluster in range(int(label.max()) + 1 if label.size else 0):
        grains = np.flatnonzero(label == cluster)
        local = np.full(contacts.n_bulk, -1, dtype=np.int64)
        local[grains] = np.arange(grains.size)
        inside = label[first] == cluster
        rows = local[first[inside]], local[second[inside]]
        floppy = rank_floppy_modes(contacts.position[grains], contacts.radius[grains], *rows,
                                   bonds[inside], game, contacts.box)  # fmt: skip
        rank += k * grains.size - floppy
    return k * contacts.n_bulk - rank


def packings(paths, thresholds):
    rows = []
    for path in paths:
        contacts = bulk_contacts(path)
        sliding = contact_bonds(contacts) == 1
        for game in GAMES:
            sweep = rigidity_sweep(contacts, game=game)
            bonds = contact_bonds(contacts, game)
            at = sweep.at(thresholds)
            for f, game_floppy in zip(thresholds, at["floppy_modes"].values.tolist(),
                                      strict=True):  # fmt: skip
                keep = contacts.edge_mask(f)
                wall = time.perf_counter()
                exact = component_rank_floppy(contacts, keep, bonds, game)
                rows.append(
                    {
                        "packing": str(path),
                        "n_bulk": contacts.n_bulk,
                        "game": game,
                        "f": f,
                        "contacts": int(keep.sum()),
                        "sliding": int(np.count_nonzero(sliding[keep])),
                        "game_floppy_modes": int(game_floppy),
                        "rank_floppy_modes": int(exact),
                        "rank_seconds": round(time.perf_counter() - wall, 2),
                    }
                )
                print(json.dumps(rows[-1]), flush=True)
    return rows


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cases", type=int, default=500)
    parser.add_argument("--sliding", type=float, nargs="+", default=[0.0, 0.1, 0.3, 0.5, 1.0])
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--packings", nargs="*", default=[])
    parser.add_argument("--thresholds", type=float, nargs="+",
                        default=[0.0, 0.25, 0.5, 0.75, 1.0, 1.5, 2.0])  # fmt: skip
    args = parser.parse_args()
    for row in random_networks(args.sliding, args.cases, args.seed):
        print(json.dumps({str(key): value for key, value in row.items()}, default=str))
    print(json.dumps(square_of_gears()))
    packings(args.packings, args.thresholds)


if __name__ == "__main__":
    main()
