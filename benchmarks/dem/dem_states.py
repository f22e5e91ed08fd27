"""Disc systems for the speed benchmarks and comparisons, beside those of granet.testing.lammps.

Both codes must run the *same* state, and granet has no periodic boundaries, so every state is
confined by fixed grains. The dense jammed packing built by LAMMPS is
:func:`granet.testing.lammps.dense_packing` (the tests use it too); here:

* :func:`dilute_gas` — discs placed at random without overlap at packing fraction 0.1 in a square
  whose edges are rows of touching fixed discs of diameter d, with Gaussian velocities.

Composition (sample A): a fraction 0.15 of discs of diameter 1 (mass 1), the rest of diameter 7/9
(mass (7/9)^2: mass proportional to area).
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from granet.dem.state import disc_mass
from granet.testing.lammps import DIAMETER_LARGE, DIAMETER_SMALL, DiscSystem


def composition(n: int, fraction_large: float, rng: np.random.Generator) -> np.ndarray:
    """Radii of ``n`` discs: round(fraction_large n) of diameter 1, the rest 7/9, shuffled."""
    n_large = int(round(fraction_large * n))
    diameters = np.full(n, DIAMETER_SMALL)
    diameters[:n_large] = DIAMETER_LARGE
    rng.shuffle(diameters)
    return 0.5 * diameters


def dilute_gas(
    n: int,
    seed: int = 1,
    packing_fraction: float = 0.1,
    fraction_large: float = 0.15,
    speed: float = 1.0,
) -> DiscSystem:
    """A gas of discs at ``packing_fraction`` inside a square of fixed wall discs; ``n`` total.

    Wall: rows of discs of diameter 1 whose centres sit 1/2 outside the square's edges, spaced
    1 + 1e-9 apart (touching, not overlapping, no gap a disc could pass). Bulk: discs placed one
    by one uniformly at random in the square with no overlap (rejection on a cell grid), velocity
    components Gaussian with standard deviation ``speed`` [d/tau], total momentum zero, no spin.

    Returns
    -------
    DiscSystem, bulk grains first, then the wall grains.
    """
    if not 0.0 < packing_fraction <= 0.3:
        raise ValueError(f"dilute_gas needs 0 < packing_fraction <= 0.3, got {packing_fraction}")
    rng = np.random.default_rng(seed)
    mean_area = (
        math.pi
        / 4
        * (fraction_large * DIAMETER_LARGE**2 + (1 - fraction_large) * DIAMETER_SMALL**2)
    )
    # k wall discs per edge, spaced 1 + 1e-9 (touching, never overlapping): the square's side
    # is k spacing - 1; pick k so that the n - 4k bulk discs come closest to packing_fraction
    spacing = 1.0 + 1e-9

    def fraction_error(k: int) -> float:
        side = k * spacing - 1.0
        return abs((n - 4 * k) * mean_area / side**2 - packing_fraction)

    candidates = [k for k in range(2, n // 4) if n - 4 * k >= 1]
    if not candidates:
        raise ValueError(f"dilute_gas: n = {n} is too small to hold a wall and a bulk")
    per_edge = min(candidates, key=fraction_error)
    n_wall = 4 * per_edge
    n_bulk = n - n_wall
    side = per_edge * spacing - 1.0
    low, high = -0.5, side + 0.5
    step = spacing * np.arange(per_edge)
    wall = np.concatenate(
        [
            np.column_stack([low + step, np.full(per_edge, low)]),  # bottom, left to right
            np.column_stack([np.full(per_edge, high), low + step]),  # right, upwards
            np.column_stack([high - step, np.full(per_edge, high)]),  # top, right to left
            np.column_stack([np.full(per_edge, low), high - step]),  # left, downwards
        ]
    )
    radius_bulk = composition(n_bulk, fraction_large, rng)
    cell = DIAMETER_LARGE
    cells: dict[tuple[int, int], list[int]] = {}
    position_bulk = np.empty((n_bulk, 2))
    for i in range(n_bulk):
        for _ in range(100000):
            candidate = rng.uniform(radius_bulk[i], side - radius_bulk[i], size=2)
            cx, cy = int(candidate[0] // cell), int(candidate[1] // cell)
            clear = True
            for gx in range(cx - 1, cx + 2):
                for gy in range(cy - 1, cy + 2):
                    for j in cells.get((gx, gy), ()):
                        gap = candidate - position_bulk[j]
                        if gap @ gap < (radius_bulk[i] + radius_bulk[j]) ** 2:
                            clear = False
                            break
                    if not clear:
                        break
                if not clear:
                    break
            if clear:
                position_bulk[i] = candidate
                cells.setdefault((cx, cy), []).append(i)
                break
        else:
            raise ValueError("dilute_gas: no free place found (packing fraction too high?)")
    velocity_bulk = rng.normal(0.0, speed, size=(n_bulk, 2))
    velocity_bulk -= velocity_bulk.mean(axis=0)
    radius = np.concatenate([radius_bulk, np.full(n_wall, 0.5 * DIAMETER_LARGE)])
    return DiscSystem(
        position=np.concatenate([position_bulk, wall]),
        velocity=np.concatenate([velocity_bulk, np.zeros((n_wall, 2))]),
        omega=np.zeros(n),
        radius=radius,
        mass=disc_mass(radius),
        fixed=np.concatenate([np.zeros(n_bulk, bool), np.ones(n_wall, bool)]),
    )


def packing_system(path: str | Path) -> DiscSystem:
    """The disc system of a granet packing file (``granet simulate`` output): wall grains become
    fixed grains with zero velocity and spin (in the protocol they moved as rigid walls)."""
    from granet.io import load_packing

    with load_packing(path) as packing:
        fixed = packing["wall"].values.astype(bool)
        velocity = np.array(packing["velocity"].values, dtype=np.float64)
        omega = np.array(packing["omega"].values, dtype=np.float64)
        velocity[fixed] = 0.0
        omega[fixed] = 0.0
        return DiscSystem(
            position=np.array(packing["position"].values, dtype=np.float64),
            velocity=velocity,
            omega=omega,
            radius=np.array(packing["radius"].values, dtype=np.float64),
            mass=np.array(packing["mass"].values, dtype=np.float64),
            fixed=fixed,
        )
