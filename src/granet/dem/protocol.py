"""The packing protocol: random gas, compression by walls of grains, relaxation, the packing file.

1. Placement: N bulk discs (round(fraction_large·N) of diameter_large, the rest diameter_small, in
   random order) at random without overlap (random sequential addition) in a square of side L₀ or a
   disc of radius R₀ chosen so the bulk packing fraction is initial_packing_fraction. The grains are
   then numbered along a cell grid (memory locality). Velocities: each component Gaussian with
   standard deviation initial_speed, total momentum removed; no rotation.
2. Walls made of grains of the same sizes (same mixture) as the bulk, touching each other:
   square cell: four straight walls, each a rigid body that moves along its inward normal, long
   enough (L₀ + 4 d) to overlap at the corners at every stage (walls do not interact with each
   other); circular cell: a closed ring of grains whose radius shrinks (a radial rigid motion).
   Wall grains are fixed grains: they feel the bulk but move only with their wall.
3. Compression: while the bulk packing fraction of the cell is below far_packing_fraction, every
   wall moves inward at wall_speed_far (walls fast while far from a dense state), then at
   wall_speed. When the wall pressure first reaches half the target P* = target_pressure ·
   pressure_factor while the packing is quasi-static (kinetic pressure n·E_k < 0.01 P*; a gas
   just swept by fast walls is hot), a pressure servo takes over: each wall moves at
   v = v_s · clip(1 − P_wall/P*, −1, 1) (inward when below the target, outward above), with
   v_s = servo_gain · P*/√(k_n m). If the jam gives way and the pressure falls below 0.1 P*, the
   walls go back to wall_speed until the next hand-over. A wall whose pressure is above P* is
   always driven by the servo (it never pushes on past the target). Why the servo is slow: the
   wall feels the packing's answer to its motion only after a sound crossing time T = L/c
   (c ≈ d √(k_n/m)); with the packing's stiffness E ≈ k_n the loop gain of the servo is
   λT ≈ E v_s/(P* c) = servo_gain, and a delayed loop oscillates (pumping kinetic energy into
   the packing for ever) when λT approaches π/2. The servo stays on during relaxation, so the
   pressure is held while the grains settle.
4. Relaxation ends when, at a check (every check_interval steps), the kinetic energy per bulk grain
   (of the grains touching something, rattlers left out: see
   :func:`kinetic_energy_per_grain`) is below kinetic_energy_tolerance and the wall pressure is
   within pressure_tolerance of P*. More than max_steps steps is an error, and so is a
   relaxation whose kinetic energy has not fallen by 10 % in ``stall_steps`` (an argument of
   :func:`simulate_packing`, 200000 by default) steps under the servo
   (a time step too large for the dashpots heats the packing for ever).

The wall pressure is the total force the bulk exerts on the walls along their outward normals,
divided by the perimeter of the cell bounded by the wall-grain centre lines moved inward by the mean
wall-grain radius (2D pressure, m g / d); the packing fraction uses the same cell.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
import xarray as xr
from numba import njit

from granet import __version__
from granet.dem.integrate import (
    SimulationError,
    check_time_step,
    contacts_from_pairs,
    half_kick,
    listed_pair_masses,
    opening_pass,
    raise_blow_up,
    refresh_pairs,
)
from granet.dem.law import ContactLaw, contact_forces, listed_contact_forces
from granet.dem.neighbours import build_pairs, first_nonfinite, list_expired, spatial_order
from granet.dem.parameters import SimulationParameters
from granet.dem.state import disc_mass
from granet.io import git_commit

#: protocol phases, as reported to the progress callback
PHASES = ("compress-fast", "compress", "relax", "done")

_PLACEMENT_ATTEMPTS = 2000

#: the servo takes over when the wall pressure first reaches this fraction of the target ...
SERVO_SWITCH = 0.5
#: and gives the walls back to wall_speed when the pressure falls below this fraction
SERVO_RELEASE = 0.1
#: ... while the kinetic pressure (grains per area × kinetic energy per grain) is below this
#: fraction of the target (the packing is then quasi-static)
QUASI_STATIC = 0.01


class PlacementError(SimulationError):
    """The random initial placement cannot fit the discs without overlap."""


def grain_radii(params: SimulationParameters, n: int, rng: np.random.Generator) -> np.ndarray:
    """Radii of n bulk discs: exactly round(fraction_large·n) large ones, in random order."""
    n_large = int(round(params.fraction_large * n))
    radii = np.full(n, 0.5 * params.diameter_small)
    radii[:n_large] = 0.5 * params.diameter_large
    return radii[rng.permutation(n)]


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


def _wall_radii(count: int, params: SimulationParameters, rng: np.random.Generator) -> np.ndarray:
    large = rng.random(count) < params.fraction_large
    return np.where(large, 0.5 * params.diameter_large, 0.5 * params.diameter_small)


def build_walls(params: SimulationParameters, half_size: float, rng: np.random.Generator):
    """Wall grains around a cell of half side (or radius) ``half_size``.

    Returns (position (w, 2), radius (w,), wall_of (w, 2), direction (w, 2, 2), n_walls):
    each wall grain moves with the wall(s) ``wall_of[k]`` (second entry −1 if only one) along the
    inward unit vector(s) ``direction[k]``. Square: walls 0..3 = bottom, top, left, right, plus
    one corner grain per corner that moves with both of its walls. Circle: one ring, wall 0.
    """
    r_max = 0.5 * params.diameter_large
    if params.cell == "square":
        margin = 2.0 * params.diameter_large
        count = int((2.0 * half_size + 2.0 * margin) / params.diameter_small) + 2
        positions, radii, walls, directions = [], [], [], []
        normals = np.array([[0.0, 1.0], [0.0, -1.0], [1.0, 0.0], [-1.0, 0.0]])
        line = half_size + r_max
        for wall, (nx, ny) in enumerate(normals):
            r = _wall_radii(count, params, rng)
            # touching neighbours along the wall: centre spacing r_k + r_{k+1}
            s = -(half_size + margin) + np.concatenate(([0.0], np.cumsum(r[:-1] + r[1:])))
            keep = s <= half_size + margin
            s, r = s[keep], r[keep]
            # the point of the wall's line closest to the centre is −line·n
            positions.append(np.stack([-line * nx - s * ny, -line * ny + s * nx], axis=1))
            radii.append(r)
            walls.append(np.stack([np.full(r.size, wall), np.full(r.size, -1)], axis=1))
            pair = np.zeros((r.size, 2, 2))
            pair[:, 0] = (nx, ny)
            directions.append(pair)
        # corner grains: (bottom|top, left|right) at the crossing of the two centre lines
        for horizontal, vertical in ((0, 2), (0, 3), (1, 2), (1, 3)):
            corner = -line * (normals[horizontal] + normals[vertical])
            positions.append(corner[None, :])
            radii.append(np.array([r_max]))
            walls.append(np.array([[horizontal, vertical]]))
            directions.append(np.stack([normals[horizontal], normals[vertical]])[None])
        return (
            np.concatenate(positions),
            np.concatenate(radii),
            np.concatenate(walls).astype(np.int64),
            np.ascontiguousarray(np.concatenate(directions)),
            4,
        )
    ring = half_size + r_max
    guess = int(2.0 * math.pi * ring / params.diameter_small) + 4
    r = _wall_radii(guess, params, rng)
    steps = 2.0 * np.arcsin(np.minimum((r + np.roll(r, -1)) / (2.0 * ring), 1.0))
    count = int(np.searchsorted(np.cumsum(steps), 2.0 * math.pi)) + 1
    r = r[:count]
    steps = 2.0 * np.arcsin(np.minimum((r + np.roll(r, -1)) / (2.0 * ring), 1.0))
    # scale the angles so the ring closes: every gap is then a (slight) overlap, never a hole
    steps *= 2.0 * math.pi / steps.sum()
    angle = np.concatenate(([0.0], np.cumsum(steps[:-1])))
    unit = np.stack([np.cos(angle), np.sin(angle)], axis=1)
    walls = np.stack([np.zeros(count, np.int64), np.full(count, -1)], axis=1)
    directions = np.zeros((count, 2, 2))
    directions[:, 0] = -unit
    return ring * unit, r, walls, directions, 1


@njit(cache=True)
def _move_walls(position, velocity, wall_grains, wall_of, wall_base, wall_direction, offset,
                speed, circle, line0):  # fmt: skip
    """Put every wall grain where its wall(s) are, with their velocity.

    Square cell: a grain of a straight wall whose centre has passed the centre line of a
    perpendicular wall is parked 3 d behind its own wall (outside the cell, touching nothing);
    otherwise the grains of two walls would slide into each other at the corners and squeeze any
    bulk grain caught between them. The corner grains close the corners.
    """
    bottom = -line0 + offset[0]
    if not circle:
        top = line0 - offset[1]
        left = -line0 + offset[2]
        right = line0 - offset[3]
    for k in range(wall_grains.shape[0]):
        i = wall_grains[k]
        px = wall_base[k, 0]
        py = wall_base[k, 1]
        vx = 0.0
        vy = 0.0
        for m in range(2):
            g = wall_of[k, m]
            if g >= 0:
                px += offset[g] * wall_direction[k, m, 0]
                py += offset[g] * wall_direction[k, m, 1]
                vx += speed[g] * wall_direction[k, m, 0]
                vy += speed[g] * wall_direction[k, m, 1]
        if not circle and wall_of[k, 1] < 0:
            g = wall_of[k, 0]
            along = px if g < 2 else py
            low = left if g < 2 else bottom
            high = right if g < 2 else top
            if along <= low or along >= high:
                px -= 3.0 * wall_direction[k, 0, 0]
                py -= 3.0 * wall_direction[k, 0, 1]
        position[i, 0] = px
        position[i, 1] = py
        velocity[i, 0] = vx
        velocity[i, 1] = vy


@njit(cache=True)
def _cell_geometry(offset, circle, line0, face):
    """(perimeter length per wall, cell area) for walls moved inward by ``offset``."""
    n_walls = offset.shape[0]
    length = np.empty(n_walls)
    if circle:
        inner = line0 - offset[0] - face
        length[0] = 2.0 * np.pi * inner
        return length, np.pi * inner * inner
    width = 2.0 * line0 - offset[2] - offset[3] - 2.0 * face
    height = 2.0 * line0 - offset[0] - offset[1] - 2.0 * face
    length[0] = width
    length[1] = width
    length[2] = height
    length[3] = height
    return length, width * height


@njit(cache=True)
def kinetic_energy_per_grain(velocity, omega, mass, omega_kick, time_step, moving, pair_i, pair_j,
                             n_pairs, pair_normal_force, touched, rotate):  # fmt: skip
    """Kinetic energy per moving grain that decides the end of relaxation [m g d]: the
    translational and rotational energy of the moving grains that touch something, divided by
    the number of moving grains.

    Rattlers (grains touching nothing at that moment) are left out: they carry no force, a
    spinning rattler keeps its spin for ever, and one bouncing slowly in its cage is hit too
    rarely to settle in any reasonable time; when they do touch a grain, they count.
    """
    for k in range(touched.shape[0]):
        touched[k] = False
    for p in range(n_pairs):
        if pair_normal_force[p] != 0.0:
            touched[pair_i[p]] = True
            touched[pair_j[p]] = True
    energy = 0.0
    for k in range(moving.shape[0]):
        i = moving[k]
        if touched[i]:
            energy += 0.5 * mass[i] * (velocity[i, 0] ** 2 + velocity[i, 1] ** 2)
            if rotate:
                # I = (dt/2) / omega_kick
                energy += 0.5 * (0.5 * time_step / omega_kick[i]) * omega[i] ** 2
    return energy / max(moving.shape[0], 1)


@njit(cache=True)
def _protocol_kernel(
    position, velocity, omega, radius, mass, fixed, moving, velocity_kick, omega_kick,
    wall_grains, wall_of, wall_base, wall_direction, offset, speed,
    coefficients, time_step, skin, max_chunk, check_interval,
    pair_i, pair_j, row_start, n_pairs, history, pair_normal_force, pair_tangential_force,
    force, torque, reference,
    circle, line0, face, bulk_area, target, wall_speed, wall_speed_far, far_fraction,
    servo_speed, control, best_energy, stall_steps, tolerance_energy, tolerance_pressure, n_bulk,
    energy,
):  # fmt: skip
    """Run up to max_chunk protocol steps; returns (status, where, steps, phase, pressure,
    kinetic energy per grain, packing fraction, pair arrays...). status 0: chunk ended, 3: jammed
    (done), 1/2: blow-up at grain / pair ``where``, 4: relaxation stalled."""
    rotate = coefficients[7] != 0.0
    reduced_mass = coefficients[5] != 0.0
    pair_mass = listed_pair_masses(mass, pair_i, pair_j, n_pairs, reduced_mass)
    # the moving (bulk) grains come first, the wall grains after them
    n_moving = moving.shape[0]
    touched = np.zeros(position.shape[0], np.bool_)
    n_walls = offset.shape[0]
    wall_force = np.zeros(n_walls)
    status = 0
    where = -1
    done = 0
    phase = 0
    pressure = 0.0
    length, area = _cell_geometry(offset, circle, line0, face)
    fraction = bulk_area / area
    # the closing half kick of a step is deferred into the next step's opening pass
    # (kick_kick_drift: the same bits), except where the velocities are read right away
    deferred = False
    for step in range(1, max_chunk + 1):
        expired = opening_pass(
            deferred, position, velocity, omega, force, torque, velocity_kick, omega_kick, moving,
            rotate, time_step, reference, 0.5 * skin,
        )  # fmt: skip
        deferred = False
        for g in range(n_walls):
            offset[g] += speed[g] * time_step
        _move_walls(
            position, velocity, wall_grains, wall_of, wall_base, wall_direction, offset, speed,
            circle, line0,
        )  # fmt: skip
        if expired or list_expired(position[n_moving:], reference[n_moving:], 0.5 * skin):
            grain = first_nonfinite(position, velocity)
            if grain >= 0:
                status = 1
                where = grain
                done = step
                break
            (
                pair_i, pair_j, row_start, n_pairs, history,
                pair_normal_force, pair_tangential_force, pair_mass,
            ) = refresh_pairs(
                position, radius, mass, fixed, skin, pair_i, pair_j, row_start, n_pairs,
                history, reference, reduced_mass,
            )  # fmt: skip
        # the pair forces and the velocities are read at the energy checks and at a chunk's end
        read_now = step % check_interval == 0 or step == max_chunk
        bad = listed_contact_forces(
            position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
            pair_normal_force, pair_tangential_force, coefficients, time_step, True,
            read_now, force, torque, pair_mass, reduced_mass,
        )  # fmt: skip
        done = step
        if bad >= 0:
            status = 2
            where = bad
            break
        if read_now:
            half_kick(velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate)
        else:
            deferred = True
        # wall pressure and the servo for the next step
        for g in range(n_walls):
            wall_force[g] = 0.0
        for k in range(wall_grains.shape[0]):
            i = wall_grains[k]
            for m in range(2):
                g = wall_of[k, m]
                if g >= 0:
                    wall_force[g] -= (
                        force[i, 0] * wall_direction[k, m, 0]
                        + force[i, 1] * wall_direction[k, m, 1]
                    )
        length, area = _cell_geometry(offset, circle, line0, face)
        fraction = bulk_area / area
        total_force = 0.0
        total_length = 0.0
        for g in range(n_walls):
            total_force += wall_force[g]
            total_length += length[g]
        pressure = total_force / total_length
        # a hot gas (just swept by fast walls) has a large kinetic pressure: hand over to the
        # servo only once the cell is dense and the kinetic pressure n·E_k is far below P*
        if (
            control[0] == 0
            and fraction >= far_fraction
            and pressure >= SERVO_SWITCH * target
            and n_bulk / area * energy < QUASI_STATIC * target
        ):
            control[0] = 1
            control[4] = 0
            best_energy[0] = np.inf
        elif control[0] != 0 and pressure < SERVO_RELEASE * target:
            control[0] = 0  # it was a transient jam that gave way: compress at wall_speed again
        phase = 0 if control[0] == 0 and fraction < far_fraction else 1
        # steps spent fast, at wall_speed, under the servo
        control[1 + (2 if control[0] != 0 else phase)] += 1
        free_speed = wall_speed_far if phase == 0 else wall_speed
        for g in range(n_walls):
            ratio = 1.0 - wall_force[g] / (length[g] * target)
            if control[0] != 0 or ratio < 0.0:
                # the servo; also, never push a wall on while its pressure is above the target
                speed[g] = servo_speed * min(max(ratio, -1.0), 1.0)
            else:
                speed[g] = free_speed
        if step % check_interval == 0:
            energy = kinetic_energy_per_grain(
                velocity, omega, mass, omega_kick, time_step, moving, pair_i, pair_j, n_pairs,
                pair_normal_force, touched, rotate,
            )  # fmt: skip
            # (any phase: a tiny cell may jam below far_packing_fraction)
            if abs(pressure / target - 1.0) < tolerance_pressure:
                phase = 2
                if energy < tolerance_energy:
                    phase = 3
                    status = 3
                    break
            if control[0] != 0:
                # under the servo the kinetic energy must keep falling: a run whose energy has
                # not dropped by 10 % for stall_steps steps is heated by its own integration
                if energy < 0.9 * best_energy[0]:
                    best_energy[0] = energy
                    control[4] = 0
                else:
                    control[4] += check_interval
                    if control[4] >= stall_steps:
                        status = 4
                        break
    if status == 0 or status == 3:
        grain = first_nonfinite(position, velocity)
        if grain >= 0:
            status = 1
            where = grain
    return (
        status, where, done, phase, pressure, energy, fraction,
        pair_i, pair_j, row_start, n_pairs, history, pair_normal_force, pair_tangential_force,
    )  # fmt: skip


def _progress_estimate(phase: int, fraction: float, params, energy: float, energy0: float):
    if phase == 0:
        span = max(params.far_packing_fraction - params.initial_packing_fraction, 1e-9)
        return 0.4 * min(max((fraction - params.initial_packing_fraction) / span, 0.0), 1.0)
    if phase == 1:
        return 0.5
    if energy <= 0 or energy0 <= params.kinetic_energy_tolerance:
        return 0.99
    decades = math.log(max(energy0, energy) / params.kinetic_energy_tolerance)
    left = math.log(max(energy, params.kinetic_energy_tolerance) / params.kinetic_energy_tolerance)
    return 0.5 + 0.5 * min(max(1.0 - left / decades, 0.0), 1.0)


def simulate_packing(
    params: SimulationParameters,
    n: int,
    seed: int,
    progress: Callable[[dict], None] | None = None,
    chunk_steps: int = 5000,
    stall_steps: int = 200_000,
) -> xr.Dataset:
    """Run the full protocol (module docstring) for ``n`` bulk grains and return the packing.

    Parameters
    ----------
    params : the simulation parameters (:func:`granet.dem.sample_parameters`).
    n : number of bulk grains (≥ 1).
    seed : seed of the placement, sizes and velocities (numpy PCG64); same seed and parameters
        give bit-identical arrays.
    progress : called every ``chunk_steps`` steps and at the end with a dict: phase (one of
        :data:`PHASES`), step, time [τ], packing_fraction, pressure [m g / d],
        kinetic_energy [m g d per grain], progress (a rough 0..1 estimate).
    chunk_steps : steps between two progress calls (does not change the result).
    stall_steps : the run stops with an error when, under the pressure servo, the kinetic energy
        has not fallen by 10 % for this many steps (a packing heated by its own integration).

    Returns
    -------
    The packing dataset in the format of :mod:`granet.io` (dims grain, contact, xy; bulk grains
    first, then wall grains with ``wall = 1``; contacts bulk–bulk and bulk–wall), with attributes:
    every parameter, seed, n_bulk, granet_version, git_commit, packing_fraction, wall_pressure,
    target_wall_pressure, kinetic_energy_per_grain, steps (of which steps_fast_walls,
    steps_wall_speed, steps_servo), simulated_time, wall_seconds,
    cpu_seconds (process CPU time: the machine may be shared), mean_overlap, mean_normal_force,
    mean_contacts_per_grain.

    Raises
    ------
    PlacementError, SimulationError (unstable dt, blow-up, max_steps reached), ValueError (n).
    """
    if isinstance(n, bool) or int(n) != n or n < 1:
        raise ValueError(f"number of grains must be a positive integer, got {n!r}")
    n = int(n)
    started = time.perf_counter()
    started_cpu = time.process_time()
    law = ContactLaw.from_parameters(params)
    rng = np.random.default_rng(seed)
    bulk_radius = grain_radii(params, n, rng)
    bulk_mass = disc_mass(bulk_radius, params.diameter_large)
    check_time_step(law, bulk_mass, params.time_step, params.stability_fraction)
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

    wall_position, wall_radius, wall_of, wall_direction, n_walls = build_walls(
        params, half_size, rng
    )
    n_wall = wall_radius.size
    position = np.ascontiguousarray(np.concatenate([bulk_position, wall_position]))
    radius = np.concatenate([bulk_radius, wall_radius])
    mass = disc_mass(radius, params.diameter_large)
    inertia = 0.5 * mass * radius**2
    velocity = np.ascontiguousarray(np.concatenate([bulk_velocity, np.zeros((n_wall, 2))]))
    omega = np.zeros(n + n_wall)
    fixed = np.zeros(n + n_wall, bool)
    fixed[n:] = True
    moving = np.arange(n, dtype=np.int64)
    wall_grains = np.arange(n, n + n_wall, dtype=np.int64)
    wall_base = wall_position.copy()
    offset = np.zeros(n_walls)
    speed = np.full(n_walls, params.wall_speed_far)
    velocity_kick = 0.5 * params.time_step / mass
    omega_kick = 0.5 * params.time_step / inertia
    line0 = half_size + 0.5 * params.diameter_large
    face = float(wall_radius.mean())
    coefficients = law.coefficients()
    skin = params.neighbour_skin
    _move_walls(
        position, velocity, wall_grains, wall_of, wall_base, wall_direction, offset, speed,
        circle, line0,
    )  # fmt: skip
    servo_speed = params.servo_gain * params.pressure / math.sqrt(params.normal_stiffness)
    # [servo on?, steps with the walls fast, at wall_speed, under the servo, steps under the
    # servo since the kinetic energy last fell by 10 %]; the lowest energy since the hand-over
    control = np.zeros(5, np.int64)
    best_energy = np.full(1, np.inf)

    pair_i, pair_j, row_start, n_pairs = build_pairs(
        position, radius, fixed, skin, 8 * (n + n_wall)
    )
    history = np.zeros((pair_i.shape[0], 2))
    pair_normal_force = np.zeros(pair_i.shape[0])
    pair_tangential_force = np.zeros(pair_i.shape[0])
    force = np.zeros((n + n_wall, 2))
    torque = np.zeros(n + n_wall)
    reference = position.copy()
    bad = contact_forces(
        position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
        pair_normal_force, pair_tangential_force, coefficients, params.time_step, False, True,
        force, torque,
    )  # fmt: skip
    if bad >= 0:
        raise SimulationError("initial placement has overlapping grains")  # cannot happen

    def snapshot() -> dict:
        # what the grains looked like when the run stopped, for a post-mortem
        return {"position": position.copy(), "velocity": velocity.copy(), "radius": radius,
                "wall": np.arange(n + n_wall) >= n, "steps": steps}  # fmt: skip

    steps = 0
    energy0 = None
    pressure = 0.0
    energy = math.inf
    fraction = params.initial_packing_fraction
    while True:
        chunk = min(chunk_steps, params.max_steps - steps)
        if chunk <= 0:
            raise SimulationError(
                f"no jammed state after max_steps = {params.max_steps} steps "
                f"(pressure {pressure:.4g} for a target {params.pressure:.4g}, kinetic energy "
                f"per grain {energy:.3g} for a tolerance {params.kinetic_energy_tolerance:.3g}, "
                f"packing fraction {fraction:.4f}); raise max_steps or the tolerances",
                snapshot(),
            )
        (
            status, where, done, phase, pressure, energy, fraction,
            pair_i, pair_j, row_start, n_pairs, history, pair_normal_force, pair_tangential_force,
        ) = _protocol_kernel(
            position, velocity, omega, radius, mass, fixed, moving, velocity_kick, omega_kick,
            wall_grains, wall_of, wall_base, wall_direction, offset, speed,
            coefficients, params.time_step, skin, chunk, params.check_interval,
            pair_i, pair_j, row_start, n_pairs, history, pair_normal_force, pair_tangential_force,
            force, torque, reference,
            circle, line0, face, bulk_area, params.pressure, params.wall_speed,
            params.wall_speed_far, params.far_packing_fraction,
            servo_speed, control, best_energy, stall_steps, params.kinetic_energy_tolerance,
            params.pressure_tolerance, float(n), energy,
        )  # fmt: skip
        steps += done
        if status == 4:
            raise SimulationError(
                f"relaxation stalled at step {steps} (phase {PHASES[phase]}): the kinetic energy "
                f"per grain, {energy:.3g}, has not fallen by 10 % in {stall_steps} steps "
                f"(tolerance {params.kinetic_energy_tolerance:.3g}, pressure {pressure:.4g} for "
                f"a target {params.pressure:.4g}); the integration heats the packing: lower "
                f"time_step (now {params.time_step:g}) or the damping",
                snapshot(),
            )
        if status in (1, 2):
            raise_blow_up(
                status, where, steps, pair_i, pair_j, radius, position,
                hint="wall speed or time step too large?", details=snapshot(),
            )  # fmt: skip
        if phase >= 2 and energy0 is None:
            energy0 = energy
        if progress is not None:
            progress(
                {
                    "phase": PHASES[phase],
                    "step": steps,
                    "time": steps * params.time_step,
                    "packing_fraction": fraction,
                    "pressure": pressure,
                    "kinetic_energy": energy,
                    "progress": 1.0
                    if status == 3
                    else _progress_estimate(phase, fraction, params, energy, energy0 or energy),
                }
            )
        if status == 3:
            break

    contacts = contacts_from_pairs(
        position, radius, pair_i, pair_j, n_pairs, pair_normal_force, pair_tangential_force,
        force, torque, np.arange(n + n_wall),
    )  # fmt: skip
    wall = np.zeros(n + n_wall, np.int8)
    wall[n:] = 1
    # an attractive dashpot residue (possible only with limit_damping = false) is reported as 0
    normal_force = np.maximum(contacts.normal_force, 0.0)
    bulk_contacts = np.bincount(contacts.i[contacts.i < n], minlength=n) + np.bincount(
        contacts.j[contacts.j < n], minlength=n
    )
    seconds = time.perf_counter() - started
    attrs = params.to_attrs()
    attrs.update(
        seed=int(seed),
        n_bulk=n,
        n_wall=int(n_wall),
        granet_version=__version__,
        git_commit=git_commit(),
        packing_fraction=float(fraction),
        wall_pressure=float(pressure),
        target_wall_pressure=float(params.pressure),
        kinetic_energy_per_grain=float(energy),
        steps=int(steps),
        steps_fast_walls=int(control[1]),
        steps_wall_speed=int(control[2]),
        steps_servo=int(control[3]),
        simulated_time=float(steps * params.time_step),
        wall_seconds=float(seconds),
        cpu_seconds=float(time.process_time() - started_cpu),
        mean_overlap=float(contacts.overlap.mean()) if len(contacts) else 0.0,
        mean_normal_force=float(normal_force.mean()) if len(contacts) else 0.0,
        mean_contacts_per_grain=float(bulk_contacts.mean()),
    )
    variables = {
        "position": (("grain", "xy"), position.copy(), {"units": "d"}),
        "velocity": (("grain", "xy"), velocity.copy(), {"units": "d/tau"}),
        "omega": (("grain",), omega.copy(), {"units": "1/tau"}),
        "radius": (("grain",), radius, {"units": "d"}),
        "mass": (("grain",), mass, {"units": "m"}),
        "wall": (("grain",), wall, {"meaning": "1 for wall grains, 0 for bulk grains"}),
        "contact_i": (("contact",), contacts.i),
        "contact_j": (("contact",), contacts.j),
        "normal_force": (("contact",), normal_force, {"units": "m g"}),
        "tangential_force": (("contact",), contacts.tangential_force, {"units": "m g"}),
        "overlap": (("contact",), contacts.overlap, {"units": "d"}),
    }
    return xr.Dataset(
        {name: xr.Variable(*spec) for name, spec in variables.items()},
        coords={"xy": ["x", "y"]},
        attrs=attrs,
    )
