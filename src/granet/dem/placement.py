"""Step 1 of the protocol, for every cell: the random gas of the bulk grains.

N bulk discs (round(fraction_large·N) of diameter_large, the rest diameter_small, in random order)
are placed at random without overlap (random sequential addition) in a square of side L₀ (walled
square and periodic cells) or a disc of radius R₀ (circular cell) chosen so the bulk packing
fraction is initial_packing_fraction. The grains are then numbered along a cell grid (memory
locality). Velocities: each component Gaussian with standard deviation initial_speed, total
momentum removed; no rotation.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

from granet.dem.integrate import SimulationError, check_time_step, stability_limit
from granet.dem.law import ContactLaw
from granet.dem.neighbours import spatial_order
from granet.dem.parameters import SimulationParameters
from granet.dem.state import disc_mass


class PlacementError(SimulationError):
    """The random initial placement cannot fit the discs without overlap."""


def grain_radii(params: SimulationParameters, n: int, rng: np.random.Generator) -> np.ndarray:
    """Radii of n bulk discs: exactly round(fraction_large·n) large ones, in random order."""
    n_large = int(round(params.fraction_large * n))
    radii = np.full(n, 0.5 * params.diameter_small)
    radii[:n_large] = 0.5 * params.diameter_large
    return radii[rng.permutation(n)]


def bulk_radii(params: SimulationParameters, n: int | None = None) -> np.ndarray:
    """The distinct radii of the bulk discs of a packing of n grains, without drawing them.

    :func:`grain_radii` draws exactly n_L = round(fraction_large · n) large discs and n − n_L small
    ones; this is the same count in O(1) memory, so that checking a config with N = 10^8
    allocates nothing. ``n`` None: the radii a packing of some N may hold (small discs unless
    every disc is large, fraction_large = 1; large ones unless fraction_large = 0).

    Returns
    -------
    float64 array: d_small/2 if there are small discs, then d_large/2 if there are large ones
    """
    if n is None:
        small, large = params.fraction_large < 1.0, params.fraction_large > 0.0
    else:
        n_large = int(round(params.fraction_large * n))
        small, large = n_large < n, n_large > 0
    radii = []
    if small:
        radii.append(0.5 * params.diameter_small)
    if large:
        radii.append(0.5 * params.diameter_large)
    return np.array(radii, dtype=np.float64)


def _lightest_discs(params: SimulationParameters, n: int | None):
    """(law, masses, radii) of the distinct bulk discs (:func:`bulk_radii`) the stability
    limit is taken over."""
    radius = bulk_radii(params, n)
    return ContactLaw.from_parameters(params), disc_mass(radius, params.diameter_large), radius


def protocol_time_step_limit(params: SimulationParameters, n: int | None = None) -> float:
    """The largest time step the protocol accepts for ``params`` at N = n (None: at every N):
    :func:`granet.dem.integrate.stability_limit` of the law for the lightest bulk disc
    (:func:`bulk_radii`), the test :func:`random_gas` applies before anything moves [τ]."""
    law, mass, radius = _lightest_discs(params, n)
    return stability_limit(law, mass, params.stability_fraction, radius=radius)


def check_protocol_time_step(params: SimulationParameters, n: int | None = None) -> None:
    """Raise :class:`SimulationError` when the protocol would refuse ``params.time_step`` at
    N = n (None: at some N), with the message of :func:`granet.dem.integrate.check_time_step`;
    the one check that designs, the workflow's config check and ``granet simulate`` apply before
    a run."""
    law, mass, radius = _lightest_discs(params, n)
    check_time_step(law, mass, params.time_step, params.stability_fraction, radius=radius)


_PLACEMENT_ATTEMPTS = 2000


@njit(cache=True)
def _place(radius, uniforms, start, placed, cell, circle, half_size, grid_size, grid_head, next_in):
    """Random sequential addition of discs start.. from the uniforms; returns (next grain, used)."""
    n = radius.shape[0]
    used = 0
    k = start
    nu = uniforms.shape[0]
    while k < n and used < nu:
        reach = half_size - radius[k]
        x = (2.0 * uniforms[used, 0] - 1.0) * reach
        y = (2.0 * uniforms[used, 1] - 1.0) * reach
        used += 1
        if circle and x * x + y * y > reach * reach:
            continue
        cx = min(max(int((x + half_size) / cell), 0), grid_size - 1)
        cy = min(max(int((y + half_size) / cell), 0), grid_size - 1)
        free = True
        for oy in range(max(cy - 1, 0), min(cy + 2, grid_size)):
            for ox in range(max(cx - 1, 0), min(cx + 2, grid_size)):
                j = grid_head[oy * grid_size + ox]
                while j >= 0:
                    dx = x - placed[j, 0]
                    dy = y - placed[j, 1]
                    cut = radius[k] + radius[j]
                    if dx * dx + dy * dy < cut * cut:
                        free = False
                        break
                    j = next_in[j]
                if not free:
                    break
            if not free:
                break
        if free:
            placed[k, 0] = x
            placed[k, 1] = y
            c = cy * grid_size + cx
            next_in[k] = grid_head[c]
            grid_head[c] = k
            k += 1
    return k, used


def place_discs(
    radius: np.ndarray, half_size: float, circle: bool, rng: np.random.Generator
) -> np.ndarray:
    """Centres of discs placed at random without overlap inside a square [−h, h]² or a disc of
    radius h (random sequential addition, at most 2000 tries per disc on average).

    Raises :class:`PlacementError` when the discs do not fit.
    """
    n = radius.shape[0]
    cell = 2.0 * float(radius.max())
    grid_size = max(1, int(2.0 * half_size / cell) + 1)
    placed = np.zeros((n, 2))
    grid_head = np.full(grid_size * grid_size, -1, np.int64)
    next_in = np.full(n, -1, np.int64)
    k = 0
    budget = _PLACEMENT_ATTEMPTS * n
    spent = 0
    while k < n:
        if spent >= budget:
            area = math.pi * half_size**2 if circle else 4.0 * half_size**2
            fraction = float(np.sum(math.pi * radius**2)) / area
            raise PlacementError(
                f"cannot place {n} discs without overlap at packing fraction {fraction:.3f}: "
                f"only {k} fitted after {spent} random tries (random sequential addition of "
                "discs jams near 0.5); lower initial_packing_fraction"
            )
        batch = min(max(4096, 4 * (n - k)), budget - spent)
        uniforms = rng.random((batch, 2))
        k, used = _place(
            radius, uniforms, k, placed, cell, circle, half_size, grid_size, grid_head, next_in
        )
        spent += used
    return placed


@dataclass
class Gas:
    """The random initial gas of the bulk grains (step 1 of the protocol), numbered along a
    cell grid.

    Attributes
    ----------
    position, velocity : (n, 2) centres [d] and velocities [d/τ] (total momentum zero).
    radius, mass : (n,) radii [d] and masses [m].
    half_size : half side of the square (radius of the disc) the centres were placed in [d].
    bulk_area : total area of the grains [d²].
    """

    position: np.ndarray
    velocity: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    half_size: float
    bulk_area: float


def random_gas(params: SimulationParameters, n: int, seed: int) -> tuple[np.random.Generator, Gas]:
    """Step 1 of the protocol (module docstring): ``n`` bulk grains placed at random without
    overlap at packing fraction initial_packing_fraction in a square of side 2·half_size
    (``cell`` square or periodic) or a disc of radius half_size (circle), numbered along a cell
    grid, with Gaussian velocities of standard deviation initial_speed and no total momentum.

    Returns (rng, gas): the generator (the walls draw from it next) and the :class:`Gas`. Raises
    ValueError (n), :class:`SimulationError` (time step above the stability limit),
    :class:`PlacementError`.
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"number of grains must be a positive integer, got {n!r}")
    n = int(n)
    law = ContactLaw.from_parameters(params)
    rng = np.random.default_rng(seed)
    bulk_radius = grain_radii(params, n, rng)
    bulk_mass = disc_mass(bulk_radius, params.diameter_large)
    check_time_step(law, bulk_mass, params.time_step, params.stability_fraction, radius=bulk_radius)
    circle = params.cell == "circle"
    bulk_area = float(np.sum(math.pi * bulk_radius**2))
    if circle:
        half_size = math.sqrt(bulk_area / (math.pi * params.initial_packing_fraction))
    else:
        half_size = 0.5 * math.sqrt(bulk_area / params.initial_packing_fraction)
    bulk_position = place_discs(bulk_radius, half_size, circle, rng)
    order = spatial_order(bulk_position, 2.0 * float(bulk_radius.max()) + params.neighbour_skin)
    bulk_position = bulk_position[order]
    bulk_radius = bulk_radius[order]
    bulk_mass = bulk_mass[order]
    bulk_velocity = rng.normal(0.0, params.initial_speed, (n, 2))
    bulk_velocity -= np.sum(bulk_mass[:, None] * bulk_velocity, axis=0) / bulk_mass.sum()
    return rng, Gas(bulk_position, bulk_velocity, bulk_radius, bulk_mass, half_size, bulk_area)
