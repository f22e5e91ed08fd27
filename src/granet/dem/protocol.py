"""The packing protocol: random gas, compression by walls of grains, relaxation, the packing file.

1. Placement: N bulk discs (round(fraction_large·N) of diameter_large, the rest diameter_small, in
   random order) at random without overlap (random sequential addition) in a square of side L₀ or a
   disc of radius R₀ chosen so the bulk packing fraction is initial_packing_fraction. The grains are
   then numbered along a cell grid (memory locality). Velocities: each component Gaussian with
   standard deviation initial_speed, total momentum removed; no rotation.
2. Walls made of grains of the same sizes (same mixture) as the bulk, touching each other:
   square cell: four straight walls, each a rigid body that moves along its inward normal, long
   enough (L₀ + 4 d) to overlap at the corners at every stage (walls do not interact with each
   other), and a corner grain of radius d (:data:`CORNER_RADIUS`) at each corner; circular
   cell: a closed ring of grains whose radius shrinks (a radial rigid motion).
   Wall grains are fixed grains: they feel the bulk but move only with their wall.
3. Compression: while the bulk packing fraction of the cell is below far_packing_fraction, every
   wall moves inward at wall_speed_far (walls fast while far from a dense state), then at
   wall_speed. When the wall pressure first reaches half the target P* = target_pressure ·
   pressure_factor while the packing is quasi-static (kinetic pressure n·E_k < 0.01 P*; a gas
   just swept by fast walls is hot), a pressure servo takes over: the walls move at
   v = v_s · clip(1 − P/P*, −1, 1) (inward when below the target, outward above), where P is
   the mean pressure on the four walls (``wall_motion = "together"``: one speed for all four,
   so the square cell stays square) or each wall's own pressure (``"independent"``, the
   protocol of granet 0.1: its cells ended up to 15 % longer one way than the other), with
   v_s = servo_gain · P*/√(k m) (``SimulationParameters.servo_speed``; k the contact law's
   stiffness at the force scale P* d, k_n for the Hooke law). If the jam gives way and the
   pressure falls below 0.1 P*, the walls go back to wall_speed until the next hand-over. Under
   the servo rule a wall whose pressure is above P* is always driven by the servo (it never
   pushes on past the target). Why the servo is slow: the
   wall feels the packing's answer to its motion only after a sound crossing time T = L/c
   (c ≈ d √(k/m)); with the packing's stiffness E ≈ k the loop gain of the servo is
   λT ≈ E v_s/(P* c) = servo_gain, and a delayed loop oscillates (pumping kinetic energy into
   the packing for ever) when λT approaches π/2. The servo stays on during relaxation, so the
   pressure is held while the grains settle (``stopping = "servo"``).
   The paper's rule instead (``stopping = "threshold"``): the walls advance (together) until the
   mean wall pressure first reaches P* in a dense, quasi-static cell (the servo's hand-over
   test: packing fraction at least far_packing_fraction and kinetic pressure below 0.01 P*,
   counting every moving grain;
   walls sweeping a hot gas feel a dynamic pressure above most targets and would stop in a
   gas), then stop for good at that step; the packing relaxes in the fixed cell, and
   its final pressure is whatever the relaxation leaves (below P*: the target was reached while
   the walls still pushed).
4. Relaxation ends when, at a check (every check_interval steps), the kinetic energy per bulk grain
   (of the grains touching something, rattlers left out: see
   :func:`kinetic_energy_per_grain`) is below kinetic_energy_tolerance and (servo rule) the wall
   pressure is within pressure_tolerance of P*, or (threshold rule) the walls have stopped.
   More than max_steps steps is an error, and so is a
   relaxation whose kinetic energy has not fallen by 10 % in ``stall_steps`` (an argument of
   :func:`simulate_packing`, 200000 by default) steps under the servo
   (a time step too large for the dashpots heats the packing for ever).

Each step of the protocol is the walls' motion, then :func:`granet.dem.integrate.verlet_step` (the
step of :func:`granet.dem.advance`), then the wall control; :class:`ProtocolRun` holds a run
between chunks of steps and can go on from any state (tests/dem/test_one_step.py).

The wall pressure is the total force the bulk exerts on the walls along their outward normals,
divided by the perimeter of the cell bounded by the wall-grain centre lines moved inward by the mean
wall-grain radius (2D pressure, m g / d); the packing fraction uses the same cell.
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import xarray as xr
from numba import njit

from granet import __version__
from granet.dem.integrate import (
    NONFINITE_GRAIN,
    OVERLAP_BLOW_UP,
    STEPPED,
    SimulationError,
    check_time_step,
    contacts_from_pairs,
    history_of_pairs,
    listed_pair_masses,
    pairs_with_history,
    raise_blow_up,
    setup_forces,
    verlet_step,
)
from granet.dem.law import ContactLaw
from granet.dem.neighbours import first_nonfinite, spatial_order
from granet.dem.parameters import SimulationParameters
from granet.dem.state import State, disc_mass
from granet.io import git_commit, minimum_image

#: protocol phases, as reported to the progress callback
PHASES = ("compress-fast", "compress", "relax", "done")
# the phase codes of the kernel, indices into PHASES (module-level ints: numba constants)
#: walls at wall_speed_far, the cell still below far_packing_fraction
COMPRESS_FAST = PHASES.index("compress-fast")
#: walls at wall_speed, or under the pressure servo
COMPRESS = PHASES.index("compress")
#: the wall pressure at the target within pressure_tolerance: waiting for the grains to settle
RELAX = PHASES.index("relax")
#: jammed: the run is over
DONE = PHASES.index("done")

# status codes of the protocol kernel, after those of the step (integrate.STEPPED = the chunk
# ended, NONFINITE_GRAIN, OVERLAP_BLOW_UP)
#: the packing is jammed (relaxed at the target pressure)
JAMMED = 3
#: under the servo, the kinetic energy stopped falling (stall_steps)
STALLED = 4

_PLACEMENT_ATTEMPTS = 2000

#: radius of the corner grains [d_large]. A corner grain of a large grain's radius leaves a
#: pocket between the grains of the two walls where a bulk grain, wedged by the two walls closing
#: on it, is pinched with friction (measured: 4300 m g on one grain, a mean wall pressure of
#: 100 m g/d in a cell of loose grains; the threshold rule stopped in a gas). From this radius on
#: no bulk grain can touch the grains of both walls near a corner, and no notch between a
#: corner grain and the next grain of a wall is wider than a bulk grain
CORNER_RADIUS = 1.0

#: control[0] under the threshold rule once the walls have stopped (0: walls move freely,
#: 1: the pressure servo drives them)
WALLS_STOPPED = 2

#: the servo takes over when the wall pressure first reaches this fraction of the target ...
SERVO_SWITCH = 0.5
#: and gives the walls back to wall_speed when the pressure falls below this fraction
SERVO_RELEASE = 0.1
#: ... while the kinetic pressure (grains per area × kinetic energy per grain) is below this
#: fraction of the target (the packing is then quasi-static)
QUASI_STATIC = 0.01


def virial_pressure(position, contact_i, contact_j, normal_force, area, box=None) -> float:
    """2D pressure of the grains from their contacts, P = Σ_c F_c ℓ_c / (2 A) [m g / d].

    The trace of the mean stress σ = (1/A) Σ_c f_c ⊗ ℓ_c of contacts c (force f_c, branch
    vector ℓ_c between the two centres; the tangential force is normal to ℓ_c and drops out of
    the trace) halved (2D). Unlike the wall pressure, it does not count what a single pinched
    grain does to two walls. ``box``: the bounds (xlo, xhi, ylo, yhi) of a periodic cell, whose
    branch vectors are minimum images (granet.io.minimum_image), or None.
    """
    if len(contact_i) == 0:
        return 0.0
    branch = minimum_image(position[contact_i] - position[contact_j], box)
    length = np.sqrt(np.sum(branch * branch, axis=1))
    return float(np.sum(normal_force * length) / (2.0 * area))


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
            radii.append(np.array([CORNER_RADIUS * params.diameter_large]))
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
    """Put every wall grain ``wall_grains[k]`` where its wall(s) at ``offset`` hold it, with
    their velocity.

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
    for k in range(wall_base.shape[0]):
        # every wall grain moves with wall_of[k, 0]; a corner grain also with wall_of[k, 1]
        # (unsigned indices: no negative-index wraparound code)
        g = np.uint64(wall_of[k, 0])
        nx = wall_direction[k, 0, 0]
        ny = wall_direction[k, 0, 1]
        px = wall_base[k, 0] + offset[g] * nx
        py = wall_base[k, 1] + offset[g] * ny
        vx = 0.0 + speed[g] * nx
        vy = 0.0 + speed[g] * ny
        if wall_of[k, 1] >= 0:
            h = np.uint64(wall_of[k, 1])
            px += offset[h] * wall_direction[k, 1, 0]
            py += offset[h] * wall_direction[k, 1, 1]
            vx += speed[h] * wall_direction[k, 1, 0]
            vy += speed[h] * wall_direction[k, 1, 1]
        elif not circle:
            along = px if g < 2 else py
            low = left if g < 2 else bottom
            high = right if g < 2 else top
            if along <= low or along >= high:
                px -= 3.0 * nx
                py -= 3.0 * ny
        i = np.uint64(wall_grains[k])
        position[i, 0] = px
        position[i, 1] = py
        velocity[i, 0] = vx
        velocity[i, 1] = vy


@njit(cache=True)
def _wall_forces(force, wall_grains, wall_of, wall_direction, wall_force):
    """The total force the grains exert on each wall along its outward normal, into
    ``wall_force`` (minus the force on the wall grains along the inward direction)."""
    for g in range(wall_force.shape[0]):
        wall_force[g] = 0.0
    for k in range(wall_grains.shape[0]):
        i = np.uint64(wall_grains[k])  # unsigned: no negative-index wraparound code
        fx = force[i, 0]
        fy = force[i, 1]
        g = np.uint64(wall_of[k, 0])
        wall_force[g] -= fx * wall_direction[k, 0, 0] + fy * wall_direction[k, 0, 1]
        if wall_of[k, 1] >= 0:
            h = np.uint64(wall_of[k, 1])
            wall_force[h] -= fx * wall_direction[k, 1, 0] + fy * wall_direction[k, 1, 1]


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
def mean_kinetic_energy(velocity, omega, mass, omega_kick, time_step, moving, rotate):
    """Kinetic energy per moving grain, every moving grain counted [m g d]."""
    energy = 0.0
    for k in range(moving.shape[0]):
        i = moving[k]
        energy += 0.5 * mass[i] * (velocity[i, 0] ** 2 + velocity[i, 1] ** 2)
        if rotate:
            energy += 0.5 * (0.5 * time_step / omega_kick[i]) * omega[i] ** 2
    return energy / max(moving.shape[0], 1)


@njit(cache=True)
def relaxation_check(
    threshold_rule,
    control,
    best_energy,
    phase,
    pressure,
    target,
    tolerance_pressure,
    energy,
    tolerance_energy,
    check_interval,
    stall_steps,
):
    """The end of relaxation at an energy check, for the walls and the periodic box alike:
    returns (phase, status), status :data:`JAMMED` when done, :data:`STALLED` when the kinetic
    energy has not fallen by 10 % for ``stall_steps`` steps since the hand-over (a run heated
    by its own integration), else :data:`STEPPED`.

    Threshold rule: done when the walls (box) have stopped (``control[0]`` =
    :data:`WALLS_STOPPED`) and the energy is below tolerance, whatever the pressure now. Servo
    rule: relaxing once the pressure is within ``tolerance_pressure`` of the target (in any
    phase: a tiny cell may jam below far_packing_fraction), done when the energy is below
    tolerance too.
    """
    if threshold_rule:
        if control[0] == WALLS_STOPPED and energy < tolerance_energy:
            return DONE, JAMMED
    elif abs(pressure / target - 1.0) < tolerance_pressure:
        phase = RELAX
        if energy < tolerance_energy:
            return DONE, JAMMED
    if control[0] != 0:
        if energy < 0.9 * best_energy[0]:
            best_energy[0] = energy
            control[4] = 0
        else:
            control[4] += check_interval
            if control[4] >= stall_steps:
                return phase, STALLED
    return phase, STEPPED


@njit(cache=True)
def _protocol_kernel(
    position, velocity, omega, radius, mass, fixed, moving, velocity_kick, omega_kick,
    wall_grains, wall_of, wall_base, wall_direction, offset, speed,
    law, time_step, skin, max_chunk, check_interval,
    pair_i, pair_j, row_start, n_pairs, history, pair_normal_force, pair_tangential_force,
    pair_mass, force, torque, reference,
    circle, line0, face, bulk_area, target, wall_speed, wall_speed_far, far_fraction,
    servo_speed, control, best_energy, stall_steps, tolerance_energy, tolerance_pressure, n_bulk,
    energy, hold_walls, together, threshold_rule, first_step,
):  # fmt: skip
    """Run up to max_chunk protocol steps: each is the walls' motion, then
    :func:`granet.dem.integrate.verlet_step` (the step of :func:`granet.dem.advance`), then the
    wall control (pressure, servo, phase, energy checks). With ``hold_walls`` the wall speeds
    are left as they are (zero: the walls stay where they are). With ``together`` every wall is
    driven by the mean pressure (one speed for all); with ``threshold_rule`` the walls stop for
    good (``control[0]`` = :data:`WALLS_STOPPED`) at the first step whose mean pressure reaches
    the target in a dense cell, and the run ends when the kinetic energy is below tolerance.

    Returns (status, where, steps, phase, pressure, kinetic energy per grain, packing fraction,
    pair arrays...): status :data:`STEPPED` (the chunk ended), :data:`JAMMED` (done),
    :data:`NONFINITE_GRAIN` / :data:`OVERLAP_BLOW_UP` (blow-up at grain / pair ``where``),
    :data:`STALLED` (relaxation stalled); phase one of :data:`COMPRESS_FAST` ... :data:`DONE`.
    The checks fall on the steps of the run (``first_step`` before this chunk) that are multiples
    of ``check_interval``, so that chunks of any length give the same run."""
    rotate = law.tangential
    touched = np.zeros(position.shape[0], np.bool_)
    n_walls = offset.shape[0]
    wall_force = np.zeros(n_walls)
    status = STEPPED
    where = -1
    done = 0
    phase = COMPRESS_FAST
    pressure = 0.0
    length, area = _cell_geometry(offset, circle, line0, face)
    fraction = bulk_area / area
    # the closing half kick of a step is deferred into the next step's opening pass
    # (the same bits), except where the velocities are read right away
    deferred = False
    for step in range(1, max_chunk + 1):
        # the prescribed motion of the wall grains over this step
        for g in range(n_walls):
            offset[g] += speed[g] * time_step
        # (before the opening pass of the step, which touches only the moving grains)
        _move_walls(
            position, velocity, wall_grains, wall_of, wall_base, wall_direction, offset, speed,
            circle, line0,
        )  # fmt: skip
        # the pair forces and the velocities are read at the energy checks and at a chunk's end
        close = (first_step + step) % check_interval == 0 or step == max_chunk
        (
            status, where, pair_i, pair_j, row_start, n_pairs, history,
            pair_normal_force, pair_tangential_force, pair_mass,
        ) = verlet_step(
            deferred, close, position, velocity, omega, radius, mass, fixed, moving, wall_grains,
            velocity_kick, omega_kick, law, time_step, skin, reference,
            pair_i, pair_j, row_start, n_pairs, history, pair_normal_force,
            pair_tangential_force, pair_mass, force, torque, None,
        )  # fmt: skip
        done = step
        if status != STEPPED:
            break
        deferred = not close
        # wall pressure and the servo for the next step
        _wall_forces(force, wall_grains, wall_of, wall_direction, wall_force)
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
        if threshold_rule:
            # the paper's rule: stop at the threshold, for good. Only in a dense, quasi-static
            # cell (the servo's hand-over test): walls sweeping a hot gas feel a dynamic
            # pressure above most targets, and would stop in a gas
            if (
                control[0] == 0
                and fraction >= far_fraction
                and pressure >= target
                and n_bulk / area * best_energy[1] < QUASI_STATIC * target
            ):
                control[0] = WALLS_STOPPED
                control[4] = 0
                best_energy[0] = np.inf
        elif (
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
        if control[0] == WALLS_STOPPED:
            phase = RELAX
        elif control[0] == 0 and fraction < far_fraction:
            phase = COMPRESS_FAST
        else:
            phase = COMPRESS
        # steps spent under the servo (control[3]), fast (control[1]), at wall_speed (control[2])
        if control[0] != 0:
            control[3] += 1
        elif phase == COMPRESS_FAST:
            control[1] += 1
        else:
            control[2] += 1
        free_speed = wall_speed_far if phase == COMPRESS_FAST else wall_speed
        if control[0] == WALLS_STOPPED:
            for g in range(n_walls):
                speed[g] = 0.0
        elif not hold_walls:
            for g in range(n_walls):
                if together:
                    ratio = 1.0 - pressure / target
                else:
                    ratio = 1.0 - wall_force[g] / (length[g] * target)
                if control[0] != 0 or (ratio < 0.0 and not threshold_rule):
                    # the servo; also, never push a wall on while its pressure is above target
                    speed[g] = servo_speed * min(max(ratio, -1.0), 1.0)
                else:
                    speed[g] = free_speed
        if (first_step + step) % check_interval == 0:
            energy = kinetic_energy_per_grain(
                velocity, omega, mass, omega_kick, time_step, moving, pair_i, pair_j, n_pairs,
                pair_normal_force, touched, rotate,
            )  # fmt: skip
            if threshold_rule and control[0] == 0:
                # the agitation of every moving grain, rattlers and gas included (the energy
                # above leaves out the grains that touch nothing: in a gas, nearly all)
                best_energy[1] = mean_kinetic_energy(velocity, omega, mass, omega_kick,
                                                     time_step, moving, rotate)  # fmt: skip
            phase, status = relaxation_check(
                threshold_rule, control, best_energy, phase, pressure, target,
                tolerance_pressure, energy, tolerance_energy, check_interval, stall_steps,
            )  # fmt: skip
            if status != STEPPED:
                break
    if status == STEPPED or status == JAMMED:
        grain = first_nonfinite(position, velocity)
        if grain >= 0:
            status = NONFINITE_GRAIN
            where = grain
    return (
        status, where, done, phase, pressure, energy, fraction,
        pair_i, pair_j, row_start, n_pairs, history, pair_normal_force, pair_tangential_force,
        pair_mass,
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


@dataclass
class Cell:
    """The confining cell: walls made of fixed grains that the protocol moves as rigid bodies.

    Attributes
    ----------
    grains : (w,) int64 indices of the wall grains among all grains.
    wall_of, base, direction : what :func:`build_walls` returns for them (the wall(s) each grain
        moves with, its position at zero offset, the inward unit vector(s)).
    offset : (walls,) how far each wall has moved inward since the start [d] (updated in place).
    speed : (walls,) the inward speed of each wall during the next step [d/τ] (in place).
    circle : a circular cell (one ring wall) rather than a square one (four walls).
    line0 : distance from the cell centre to the walls' centre lines at zero offset [d].
    face : mean wall-grain radius: the cell is bounded by the centre lines moved inward by it [d].
    bulk_area : total area of the bulk grains [d²] (the packing fraction is bulk_area / area).
    """

    grains: np.ndarray
    wall_of: np.ndarray
    base: np.ndarray
    direction: np.ndarray
    offset: np.ndarray
    speed: np.ndarray
    circle: bool
    line0: float
    face: float
    bulk_area: float

    def copy(self) -> Cell:
        """A copy whose arrays can be changed without touching this one."""
        return dataclasses.replace(
            self,
            **{
                name: getattr(self, name).copy()
                for name in ("grains", "wall_of", "base", "direction", "offset", "speed")
            },
        )


class ProtocolRun:
    """The packing protocol under way (module docstring): grains, cell, Verlet list and wall
    control, advanced chunk by chunk by :meth:`run`.

    Parameters
    ----------
    params : the simulation parameters (contact law, time step, skin, wall control).
    state : the grains (:class:`granet.dem.state.State`, copied); the wall grains are fixed
        grains, put where ``cell`` says; other fixed grains (if any) are held still with zero
        velocity and spin, as in :func:`granet.dem.advance`.
    cell : the :class:`Cell` (copied).
    stall_steps : see :func:`simulate_packing`.
    control : where the wall control stands, as :meth:`wall_control` returns it: (the counters
        [servo on, steps with the walls fast, at wall_speed, under the servo, steps since the
        kinetic energy last fell by 10 %], a 2-array: the lowest energy since the hand-over
        and the kinetic energy of every moving grain at the last check (threshold rule),
        the kinetic energy of the last check); None at the start of a protocol.
    hold_walls : set the wall speeds to zero and keep them there: the walls stay still, and
        :meth:`run` advances the grains as :func:`granet.dem.advance` would (the same step).

    Like :func:`granet.dem.advance`, the run starts with a force evaluation that leaves the
    tangential history untouched; the history of ``state`` is loaded by pair identity.
    """

    def __init__(
        self,
        params: SimulationParameters,
        state: State,
        cell: Cell,
        *,
        stall_steps: int = 200_000,
        control: tuple | None = None,
        hold_walls: bool = False,
    ):
        self.params = params
        self.law = ContactLaw.from_parameters(params).kernel_parameters()
        self.stall_steps = int(stall_steps)
        self.hold_walls = bool(hold_walls)
        state = state.copy()
        self.position, self.velocity, self.omega = state.position, state.velocity, state.omega
        self.radius, self.mass, self.inertia = state.radius, state.mass, state.inertia
        self.fixed = state.fixed
        self.cell = cell.copy()
        still = self.fixed.copy()
        still[cell.grains] = False
        self.velocity[still] = 0.0
        self.omega[still] = 0.0
        if self.hold_walls:
            self.cell.speed[:] = 0.0
        self.moving = np.flatnonzero(~self.fixed).astype(np.int64)
        self.velocity_kick = 0.5 * params.time_step / self.mass
        self.omega_kick = 0.5 * params.time_step / self.inertia
        self._place_walls()
        self.servo_speed = params.servo_speed
        if control is None:
            control = (np.zeros(5, np.int64), np.full(2, np.inf), math.inf)
        self.control = np.array(control[0], np.int64)
        self.best_energy = np.array(control[1], np.float64)
        self.energy = float(control[2])
        self.steps = 0
        self.phase = COMPRESS_FAST
        self.pressure = 0.0
        length, area = _cell_geometry(self.cell.offset, cell.circle, cell.line0, cell.face)
        self.fraction = cell.bulk_area / area
        self.reference = self.position.copy()
        (
            self.pair_i, self.pair_j, self.row_start, self.n_pairs, self.history
        ) = pairs_with_history(
            State(self.position, self.velocity, self.omega, self.radius, self.mass,
                  self.inertia, self.fixed, state.history_i, state.history_j, state.history),
            params.neighbour_skin,
        )  # fmt: skip
        size = self.pair_i.shape[0]
        self.pair_normal_force = np.zeros(size)
        self.pair_tangential_force = np.zeros(size)
        self.pair_mass = listed_pair_masses(
            self.mass, self.pair_i, self.pair_j, self.n_pairs, self.law.reduced_mass
        )
        self.force = np.zeros((state.n, 2))
        self.torque = np.zeros(state.n)
        status, where = setup_forces(
            self.position, self.velocity, self.omega, self.radius, self.mass, self.pair_i,
            self.pair_j, self.n_pairs, self.history, self.pair_normal_force,
            self.pair_tangential_force, self.pair_mass, self.law, params.time_step,
            self.force, self.torque, None,
        )  # fmt: skip
        if status != STEPPED:
            raise_blow_up(
                status, where, 0, self.pair_i, self.pair_j, self.radius, self.position,
                hint="the protocol cannot start from overlapping grains",
            )  # fmt: skip

    def _place_walls(self) -> None:
        cell = self.cell
        _move_walls(
            self.position, self.velocity, cell.grains, cell.wall_of, cell.base, cell.direction,
            cell.offset, cell.speed, cell.circle, cell.line0,
        )  # fmt: skip

    def run(self, steps: int) -> tuple[int, int]:
        """Advance by up to ``steps`` steps (fewer when the packing jams or the run fails).

        Returns (status, where): :data:`STEPPED` (all steps done), :data:`JAMMED`,
        :data:`STALLED`, or a blow-up (:data:`NONFINITE_GRAIN`, :data:`OVERLAP_BLOW_UP`) at
        grain or pair ``where``. ``steps``, ``phase``, ``pressure``, ``energy`` and ``fraction``
        are updated.
        """
        params, cell = self.params, self.cell
        (
            status, where, done, self.phase, self.pressure, self.energy, self.fraction,
            self.pair_i, self.pair_j, self.row_start, self.n_pairs, self.history,
            self.pair_normal_force, self.pair_tangential_force, self.pair_mass,
        ) = _protocol_kernel(
            self.position, self.velocity, self.omega, self.radius, self.mass, self.fixed,
            self.moving, self.velocity_kick, self.omega_kick,
            cell.grains, cell.wall_of, cell.base, cell.direction, cell.offset, cell.speed,
            self.law, params.time_step, params.neighbour_skin, int(steps),
            params.check_interval,
            self.pair_i, self.pair_j, self.row_start, self.n_pairs, self.history,
            self.pair_normal_force, self.pair_tangential_force, self.pair_mass,
            self.force, self.torque, self.reference,
            cell.circle, cell.line0, cell.face, cell.bulk_area, params.pressure,
            params.wall_speed, params.wall_speed_far, params.far_packing_fraction,
            self.servo_speed, self.control, self.best_energy, self.stall_steps,
            params.kinetic_energy_tolerance, params.pressure_tolerance,
            float(self.moving.size), self.energy, self.hold_walls,
            params.wall_motion == "together", params.stopping == "threshold", self.steps,
        )  # fmt: skip
        self.steps += done
        return int(status), int(where)

    @property
    def servo(self) -> bool:
        """Whether the pressure servo drives the walls."""
        return bool(self.control[0] == 1)

    @property
    def walls_stopped(self) -> bool:
        """Whether the walls have stopped for good (``stopping = "threshold"``)."""
        return bool(self.control[0] == WALLS_STOPPED)

    def wall_pressures(self) -> np.ndarray:
        """The pressure on each wall now: its force along the outward normal over its length
        [m g / d]."""
        cell = self.cell
        wall_force = np.zeros(cell.offset.shape[0])
        _wall_forces(self.force, cell.grains, cell.wall_of, cell.direction, wall_force)
        length, _ = _cell_geometry(cell.offset, cell.circle, cell.line0, cell.face)
        return wall_force / length

    def cell_size(self) -> tuple[float, float]:
        """(width, height) of the cell inside the wall grains' faces [d] (the diameter twice
        for the circular cell)."""
        cell = self.cell
        length, _ = _cell_geometry(cell.offset, cell.circle, cell.line0, cell.face)
        if cell.circle:
            return float(length[0] / math.pi), float(length[0] / math.pi)
        return float(length[0]), float(length[2])

    def wall_control(self) -> tuple:
        """Where the wall control stands: the ``control`` argument of a run that goes on from
        here."""
        return self.control.copy(), self.best_energy.copy(), self.energy

    def state(self) -> State:
        """The grains now (copies), with the tangential history of the touching pairs; the wall
        grains are fixed grains moving at their walls' speed."""
        hi, hj, xi = history_of_pairs(
            self.pair_i, self.pair_j, self.n_pairs, self.history, np.arange(self.radius.size)
        )
        return State(
            self.position.copy(), self.velocity.copy(), self.omega.copy(), self.radius.copy(),
            self.mass.copy(), self.inertia.copy(), self.fixed.copy(), hi, hj, xi,
        )  # fmt: skip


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


def start_protocol(
    params: SimulationParameters, n: int, seed: int, stall_steps: int = 200_000
) -> ProtocolRun:
    """Steps 1 and 2 of the protocol (module docstring): the random gas of ``n`` bulk grains
    (numbered along a cell grid) and the walls around it, as a :class:`ProtocolRun` at step 0.

    Grains: the n bulk grains first, then the wall grains (fixed). Same seed and parameters:
    bit-identical arrays. Raises :class:`PlacementError`, :class:`SimulationError` (unstable dt),
    ValueError (n).
    """
    circle = params.cell == "circle"
    rng, gas = random_gas(params, n, seed)
    n = gas.radius.size
    bulk_position, bulk_velocity, bulk_radius = gas.position, gas.velocity, gas.radius
    half_size, bulk_area = gas.half_size, gas.bulk_area

    wall_position, wall_radius, wall_of, wall_direction, n_walls = build_walls(
        params, half_size, rng
    )
    n_wall = wall_radius.size
    radius = np.concatenate([bulk_radius, wall_radius])
    mass = disc_mass(radius, params.diameter_large)
    fixed = np.zeros(n + n_wall, bool)
    fixed[n:] = True
    state = State(
        position=np.concatenate([bulk_position, wall_position]),
        velocity=np.concatenate([bulk_velocity, np.zeros((n_wall, 2))]),
        omega=np.zeros(n + n_wall),
        radius=radius,
        mass=mass,
        inertia=0.5 * mass * radius**2,
        fixed=fixed,
    )
    cell = Cell(
        grains=np.arange(n, n + n_wall, dtype=np.int64),
        wall_of=wall_of,
        base=wall_position.copy(),
        direction=wall_direction,
        offset=np.zeros(n_walls),
        speed=np.full(n_walls, params.wall_speed_far),
        circle=circle,
        line0=half_size + 0.5 * params.diameter_large,
        face=float(wall_radius.mean()),
        bulk_area=bulk_area,
    )
    return ProtocolRun(params, state, cell, stall_steps=stall_steps)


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

    ``params.cell == "periodic"``: the protocol of the periodic cell,
    :func:`granet.dem.periodic.simulate_periodic_packing` (no walls; its own attributes).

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
    if params.cell == "periodic":
        # (imported here: granet.dem.periodic builds on this module)
        from granet.dem.periodic import simulate_periodic_packing

        return simulate_periodic_packing(params, n, seed, progress, chunk_steps, stall_steps)
    started = time.perf_counter()
    started_cpu = time.process_time()
    run = start_protocol(params, n, seed, stall_steps)
    n = int(n)
    n_wall = run.cell.grains.size

    def snapshot() -> dict:
        # what the grains looked like when the run stopped, for a post-mortem
        return {"position": run.position.copy(), "velocity": run.velocity.copy(),
                "radius": run.radius, "wall": np.arange(n + n_wall) >= n,
                "steps": run.steps}  # fmt: skip

    energy0 = None
    while True:
        chunk = min(chunk_steps, params.max_steps - run.steps)
        if chunk <= 0:
            raise SimulationError(
                f"no jammed state after max_steps = {params.max_steps} steps "
                f"(pressure {run.pressure:.4g} for a target {params.pressure:.4g}, kinetic "
                f"energy per grain {run.energy:.3g} for a tolerance "
                f"{params.kinetic_energy_tolerance:.3g}, packing fraction {run.fraction:.4f}); "
                "raise max_steps or the tolerances",
                snapshot(),
            )
        status, where = run.run(chunk)
        phase, energy = run.phase, run.energy
        if status == STALLED:
            raise SimulationError(
                f"relaxation stalled at step {run.steps} (phase {PHASES[phase]}): the kinetic "
                f"energy per grain, {energy:.3g}, has not fallen by 10 % in {stall_steps} steps "
                f"(tolerance {params.kinetic_energy_tolerance:.3g}, pressure {run.pressure:.4g} "
                f"for a target {params.pressure:.4g}); the integration heats the packing: lower "
                f"time_step (now {params.time_step:g}) or the damping",
                snapshot(),
            )
        if status in (NONFINITE_GRAIN, OVERLAP_BLOW_UP):
            raise_blow_up(
                status, where, run.steps, run.pair_i, run.pair_j, run.radius, run.position,
                hint="wall speed or time step too large?", details=snapshot(),
            )  # fmt: skip
        if phase >= RELAX and energy0 is None:
            energy0 = energy
        if progress is not None:
            progress(
                {
                    "phase": PHASES[phase],
                    "step": run.steps,
                    "time": run.steps * params.time_step,
                    "packing_fraction": run.fraction,
                    "pressure": run.pressure,
                    "kinetic_energy": energy,
                    "progress": 1.0
                    if status == JAMMED
                    else _progress_estimate(phase, run.fraction, params, energy, energy0 or energy),
                }
            )
        if status == JAMMED:
            break

    position, velocity, omega, radius, mass = (
        run.position,
        run.velocity,
        run.omega,
        run.radius,
        run.mass,
    )
    steps, control, fraction, pressure, energy = (
        run.steps,
        run.control,
        run.fraction,
        run.pressure,
        run.energy,
    )
    contacts = contacts_from_pairs(
        position, radius, run.pair_i, run.pair_j, run.n_pairs, run.pair_normal_force,
        run.pair_tangential_force, run.force, run.torque, np.arange(n + n_wall),
    )  # fmt: skip
    wall = np.zeros(n + n_wall, np.int8)
    wall[n:] = 1
    # an attractive dashpot residue (possible only with limit_damping = false) is reported as 0
    normal_force = np.maximum(contacts.normal_force, 0.0)
    bulk_contacts = np.bincount(contacts.i[contacts.i < n], minlength=n) + np.bincount(
        contacts.j[contacts.j < n], minlength=n
    )
    seconds = time.perf_counter() - started
    width, height = run.cell_size()
    cell_area = math.pi * width * width / 4.0 if run.cell.circle else width * height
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
        quasi_static_number=float(params.quasi_static_number),
        kinetic_energy_per_grain=float(energy),
        steps=int(steps),
        steps_fast_walls=int(control[1]),
        steps_wall_speed=int(control[2]),
        # the steps after the hand-over: under the servo, or with the walls stopped
        steps_servo=int(control[3]) if params.stopping == "servo" else 0,
        steps_walls_stopped=int(control[3]) if params.stopping == "threshold" else 0,
        cell_width=width,
        cell_height=height,
        virial_pressure=virial_pressure(position, contacts.i, contacts.j, normal_force, cell_area),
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
