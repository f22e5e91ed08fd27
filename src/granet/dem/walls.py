"""The walled cells of the protocol: four straight walls of grains around a square, or a ring of
grains (``cell: square`` or ``circle``), as a :class:`granet.dem.cell.Cell`.

Walls made of grains of the same sizes (same mixture) as the bulk, touching each other. Square
cell: four straight walls, each a rigid body that moves along its inward normal, long enough
(L₀ + 4 d) to overlap at the corners at every stage (walls do not interact with each other), and a
corner grain of radius d (:data:`CORNER_RADIUS`) at each corner. Circular cell: a closed ring of
grains whose radius shrinks (a radial rigid motion). Wall grains are fixed grains: they feel the
bulk but move only with their wall.

The walls move as step 3 of the protocol says (granet.dem.protocol) and measure their pressure
after every step: past far_packing_fraction at approach_speed_factor × wall_speed until the mean
wall pressure first reaches approach_pressure_fraction × P* as a static pressure (the
approach), then at wall_speed.

The wall pressure is the total force the bulk exerts on the walls along their outward normals,
divided by the perimeter of the cell bounded by the wall-grain centre lines moved inward by the mean
wall-grain radius (2D pressure, m g / d); the packing fraction uses the same cell.
"""

from __future__ import annotations

import dataclasses
import math
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from granet.dem.cell import (
    COMPRESS_FAST,
    STOPPED,
    Cell,
    Reading,
    agitation,
    approach_update,
    approaching,
    control_phase,
    count_step,
    hand_over,
    register_cell,
    servo_drives,
    touching_energy,
    virial_pressure,
)
from granet.dem.integrate import STEPPED
from granet.dem.parameters import SimulationParameters
from granet.dem.placement import Gas
from granet.dem.state import State, disc_mass

#: radius of the corner grains [d_large]. A corner grain of a large grain's radius leaves a
#: pocket between the grains of the two walls where a bulk grain, wedged by the two walls closing
#: on it, is pinched with friction (measured: 4300 m g on one grain, a mean wall pressure of
#: 100 m g/d in a cell of loose grains; the threshold rule stopped in a gas). From this radius on
#: no bulk grain can touch the grains of both walls near a corner, and no notch between a
#: corner grain and the next grain of a wall is wider than a bulk grain
CORNER_RADIUS = 1.0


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
    ring_walls = np.stack([np.zeros(count, np.int64), np.full(count, -1)], axis=1)
    ring_directions = np.zeros((count, 2, 2))
    ring_directions[:, 0] = -unit
    return ring * unit, r, ring_walls, ring_directions, 1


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
    for w in range(wall_force.shape[0]):
        wall_force[w] = 0.0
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


class Walls(NamedTuple):
    """A walled cell as the compiled hooks read it (:meth:`WalledCell.kernel_cell`).

    ``driven`` (the wall grains) and ``box`` (None) are what the compiled step reads of every
    cell; the rest is :class:`WalledCell`'s and the wall control's (``wall_force``: scratch,
    the force on each wall)."""

    driven: np.ndarray
    box: None
    wall_of: np.ndarray
    base: np.ndarray
    direction: np.ndarray
    offset: np.ndarray
    speed: np.ndarray
    wall_force: np.ndarray
    circle: bool
    line0: float
    face: float
    wall_speed: float
    wall_speed_far: float
    together: bool


@dataclass
class WalledCell(Cell):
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

    blow_up_hint = "wall speed or time step too large?"

    @classmethod
    def around(
        cls, params: SimulationParameters, gas: Gas, rng: np.random.Generator
    ) -> tuple[State, WalledCell]:
        """Step 2 of the protocol: the walls around the random gas (module docstring), drawn
        from ``rng`` after the gas. Returns (state, cell): the bulk grains first, then the wall
        grains (fixed), the walls at wall_speed_far."""
        n = gas.radius.size
        wall_position, wall_radius, wall_of, wall_direction, n_walls = build_walls(
            params, gas.half_size, rng
        )
        n_wall = wall_radius.size
        radius = np.concatenate([gas.radius, wall_radius])
        mass = disc_mass(radius, params.diameter_large)
        fixed = np.zeros(n + n_wall, bool)
        fixed[n:] = True
        state = State(
            position=np.concatenate([gas.position, wall_position]),
            velocity=np.concatenate([gas.velocity, np.zeros((n_wall, 2))]),
            omega=np.zeros(n + n_wall),
            radius=radius,
            mass=mass,
            inertia=0.5 * mass * radius**2,
            fixed=fixed,
        )
        cell = cls(
            grains=np.arange(n, n + n_wall, dtype=np.int64),
            wall_of=wall_of,
            base=wall_position.copy(),
            direction=wall_direction,
            offset=np.zeros(n_walls),
            speed=np.full(n_walls, params.wall_speed_far),
            circle=params.cell == "circle",
            line0=gas.half_size + 0.5 * params.diameter_large,
            face=float(wall_radius.mean()),
            bulk_area=gas.bulk_area,
        )
        return state, cell

    def copy(self) -> WalledCell:
        """A copy whose arrays can be changed without touching this one."""
        return dataclasses.replace(
            self,
            **{
                name: getattr(self, name).copy()
                for name in ("grains", "wall_of", "base", "direction", "offset", "speed")
            },
        )

    def prepare(self, state: State, params: SimulationParameters, hold: bool) -> None:
        """The wall grains where their walls hold them, with their speed; other fixed grains (if
        any) held still with zero velocity and spin, as in granet.dem.advance. ``hold``: the
        wall speeds set to zero (the walls stay where they are)."""
        still = state.fixed.copy()
        still[self.grains] = False
        state.velocity[still] = 0.0
        state.omega[still] = 0.0
        if hold:
            self.speed[:] = 0.0
        _move_walls(
            state.position, state.velocity, self.grains, self.wall_of, self.base, self.direction,
            self.offset, self.speed, self.circle, self.line0,
        )  # fmt: skip

    def kernel_cell(self, params: SimulationParameters) -> Walls:
        return Walls(
            self.grains, None, self.wall_of, self.base, self.direction, self.offset, self.speed,
            np.zeros(self.offset.shape[0]), bool(self.circle), float(self.line0),
            float(self.face), float(params.wall_speed), float(params.wall_speed_far),
            params.wall_motion == "together",
        )  # fmt: skip

    def start(self, params: SimulationParameters) -> tuple[int, float]:
        _, area = _cell_geometry(self.offset, self.circle, self.line0, self.face)
        return COMPRESS_FAST, self.bulk_area / area

    def wall_pressures(self, force: np.ndarray) -> np.ndarray:
        """The pressure on each wall under the grain forces ``force``: its force along the
        outward normal over its length [m g / d]."""
        wall_force = np.zeros(self.offset.shape[0])
        _wall_forces(force, self.grains, self.wall_of, self.direction, wall_force)
        length, _ = _cell_geometry(self.offset, self.circle, self.line0, self.face)
        return wall_force / length

    def size(self) -> tuple[float, float]:
        """(width, height) of the cell inside the wall grains' faces [d] (the diameter twice
        for the circular cell)."""
        length, _ = _cell_geometry(self.offset, self.circle, self.line0, self.face)
        if self.circle:
            return float(length[0] / math.pi), float(length[0] / math.pi)
        return float(length[0]), float(length[2])

    def details(self, grains) -> dict:
        wall = np.zeros(grains.radius.size, bool)
        wall[self.grains] = True
        return {"wall": wall}

    def packing_attrs(self, run, contacts, normal_force) -> dict:
        params = run.params
        width, height = self.size()
        area = math.pi * width * width / 4.0 if self.circle else width * height
        return {
            "wall_pressure": float(run.pressure),
            "target_wall_pressure": float(params.pressure),
            "quasi_static_number": float(params.quasi_static_number),
            "kinetic_energy_per_grain": float(run.energy),
            "steps": int(run.steps),
            **run.step_counts(
                "steps_fast_walls",
                "steps_wall_speed",
                "steps_walls_stopped",
                "steps_approach_speed",
            ),
            "cell_width": width,
            "cell_height": height,
            "virial_pressure": virial_pressure(
                run.grains.position, contacts.i, contacts.j, normal_force, area
            ),
        }


@njit(cache=True)
def _start(cell, rules, control, reading):
    # the walls measure their pressure (and the phase) after every step: nothing carried over
    _, area = _cell_geometry(cell.offset, cell.circle, cell.line0, cell.face)
    return Reading(COMPRESS_FAST, 0.0, rules.bulk_area / area, reading.energy)


@njit(cache=True)
def _move(cell, grains, rules, step):
    """The walls' prescribed motion over the step."""
    offset = cell.offset
    speed = cell.speed
    for g in range(offset.shape[0]):
        offset[g] += speed[g] * rules.time_step
    # (before the opening pass of the step, which touches only the moving grains)
    _move_walls(
        grains.position, grains.velocity, cell.driven, cell.wall_of, cell.base, cell.direction,
        offset, speed, cell.circle, cell.line0,
    )  # fmt: skip
    return STEPPED, -1


@njit(cache=True)
def _control(cell, grains, pairs, law, rules, control, reading, check, touched):
    """The wall control after every step: wall pressure, hand-over, the end of the approach
    (on the mean pressure, whatever ``together``), phase, the wall speeds of the next step; the
    kinetic energies at a check."""
    counters = control.counters
    energy = reading.energy
    wall_force = cell.wall_force
    speed = cell.speed
    n_walls = speed.shape[0]
    target = rules.target
    _wall_forces(grains.force, cell.driven, cell.wall_of, cell.direction, wall_force)
    length, area = _cell_geometry(cell.offset, cell.circle, cell.line0, cell.face)
    fraction = rules.bulk_area / area
    total_force = 0.0
    total_length = 0.0
    for g in range(n_walls):
        total_force += wall_force[g]
        total_length += length[g]
    pressure = total_force / total_length
    # a hot gas (just swept by fast walls) has a large kinetic pressure: the hand-over waits for
    # a dense cell whose kinetic pressure n·E_k is far below P* (E_k of the last check)
    hand_over(
        rules, control, fraction, pressure, rules.n_bulk / area, control.best_energy[1], energy
    )
    approach_update(rules, control, fraction, pressure, rules.n_bulk / area, control.best_energy[1])
    phase = control_phase(counters, fraction, rules.far_fraction)
    count_step(rules, counters, phase)
    if phase == COMPRESS_FAST:
        free_speed = cell.wall_speed_far
    elif approaching(rules, counters):
        free_speed = cell.wall_speed * rules.approach_factor
    else:
        free_speed = cell.wall_speed
    if counters[0] == STOPPED:
        for g in range(n_walls):
            speed[g] = 0.0
    elif not rules.hold:
        for g in range(n_walls):
            if cell.together:
                ratio = 1.0 - pressure / target
            else:
                ratio = 1.0 - wall_force[g] / (length[g] * target)
            if servo_drives(counters, ratio, rules.threshold_rule):
                speed[g] = rules.servo_speed * min(max(ratio, -1.0), 1.0)
            else:
                speed[g] = free_speed
    if check:
        energy = touching_energy(grains, pairs, law, rules.time_step, touched)
        if counters[0] == 0 and (rules.threshold_rule or approaching(rules, counters)):
            # the agitation of every moving grain, rattlers and gas included (the energy above
            # leaves out the grains that touch nothing: in a gas, nearly all)
            control.best_energy[1] = agitation(grains, law, rules.time_step)
    return Reading(phase, pressure, fraction, energy)


register_cell(Walls, _start, _move, _control)
