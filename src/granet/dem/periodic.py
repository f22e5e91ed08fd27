"""The periodic-cell protocol: random gas, affine compression of the box, pressure servo,
relaxation (``cell: periodic``; every grain is a bulk grain, no walls), as a
:class:`granet.dem.cell.Cell` of the one protocol driver (granet.dem.protocol).

1. Placement: the random gas of the square cell (granet.dem.placement.random_gas: N discs at
   packing fraction initial_packing_fraction in a square of side L₀, numbered along a cell grid,
   Gaussian velocities, no total momentum). The square becomes a box periodic in x and y
   centred on the origin. Centres are placed at least a radius from the square's edges, so no
   two discs overlap across the boundary either.
2. Compression: an affine deformation of the box, as LAMMPS ``fix deform ... remap x``: before
   each step the side L is multiplied by s = 1 − ε̇ dt and so is every centre (x ← s x, the box
   centred on the origin); the velocities are peculiar velocities, left unchanged by the remap.
   The strain rate ε̇ = −(1/L) dL/dt is strain_rate_far (1/τ) while the packing fraction is
   below far_packing_fraction (a gas has no force chains: fast), then strain_rate (0.1/τ: walls
   at 2 d/τ on a 45 d cell, N = 2048; the calibrated walls, 0.05 d/τ, compress 40 times
   slower), both independent of N, so every N sees the same compression history. Neighbouring
   grains are brought together at ε̇ d, 1 and 0.1 d/τ. Measured (sample A, seed 0,
   N = 1024–32768): the fast phase takes 9750–9950 steps (ln √7 ≈ 0.97 of strain), the slow
   one 6000–7000 under the servo rule at P* = 100 and 10500 under the threshold rule at
   P* = 3000. The approach of the walled cells applies to the box too: past
   far_packing_fraction it shrinks at approach_speed_factor × strain_rate until the virial
   pressure first reaches approach_pressure_fraction × P* at a check as a static pressure (the
   kinetic pressure n·E_k of every grain below 1 % of it), then at strain_rate
   (``steps_compress_approach``; a factor of 1, the default, leaves no approach).
3. Pressure: the virial pressure of the contacts, P = Σ_c F_c ℓ_c / (2 A) (F_c the normal force
   of contact c, ℓ_c the minimum-image distance of its centres, A = L²; the tangential force is
   normal to ℓ_c and drops out), measured every check_interval steps. The kinetic part
   Σ m v² / (2 A) is not in the controlled pressure; it is reported as ``kinetic_pressure``
   (a few 1e-6 of P* in the final packings).
4. Stopping rule (``stopping``, as in the walled cells). The pressure servo (``"servo"``): when
   P first reaches half of the target P* = target_pressure ·
   pressure_factor while the packing is dense (packing fraction ≥ far_packing_fraction) and
   quasi-static (kinetic pressure n·E_k < 0.01 P*, the hand-over test of the walled cells), the
   servo drives the box: ε̇ = ε̇_s · clip(1 − P/P*, −1, 1) (compression below the target,
   expansion above), with ε̇_s = 2 v_s / L and v_s = servo_gain · P*/√(k m) the maximum speed
   of the wall servo (``SimulationParameters.servo_speed``): the box side moves at most as fast
   as the side of a walled cell whose two walls move at v_s (v_s = 0.19 d/τ at P* = 100 m g/d:
   ε̇_s = 0.015/τ at N = 1024, 0.0037/τ at N = 16384; v_s ∝ P*). The remap loads every contact
   at once, so the pressure answers the box without the walls' sound-crossing delay, but the
   non-affine relaxation of the packing, whose slowest modes take a crossing time T = L/c
   (c ≈ d √(k/m)), does not: with this ε̇_s the loop gain against that time,
   λT ≈ E ε̇_s T/P* = 2 servo_gain (stiffness E ≈ k), is
   independent of N and P*, as for the walls (granet.dem.protocol). Measured (sample A, seed 0,
   P* = 100): an
   N-independent ε̇_s (0.0105/τ, that of a 36 d box, N ≈ 2048, at every N) gave 29950, 43300
   and 76900 steps at N = 1024, 4096 and 16384, this one 38550, 41850 and 77850: no gain
   beyond the scatter of a chaotic trajectory; at large N the final relaxation of the kinetic
   energy (1e-4 to 1e-5 m g d per grain: 25000 steps at N = 16384), not the servo, sets the
   count. At P* = 100 the hand-over came at φ ≈ 0.77, P ≈ P*/2 (the collisional pressure of
   the dense gas; N = 1024–16384, seed 0), and the pressure then rose to P* under the servo
   without overshoot; at P* = 3000 (N = 256 and 1024) the servo rule ends in 19850 and 20900
   steps. If the jam gives way (P < 0.1 P*), the box goes back to strain_rate; above P* before
   the hand-over the servo expands the box.
   The paper's rule instead (``stopping = "threshold"``, as in the walled cells): the box
   shrinks until the first check at which P ≥ P* in a dense (φ ≥ far_packing_fraction),
   quasi-static cell (kinetic pressure of every grain, rattlers included, below 0.01 P*), then
   stops for good, and the packing relaxes in that box; its final pressure is whatever the
   relaxation leaves. P is read at the checks only, so the box stops up to one check late: P
   may pass P* by up to E ε̇ · check_interval · dt (E ≈ 0.8 k_n, the affine stiffness of a
   jammed packing: 40 m g/d at the defaults, 1.3 % of the default P* = 3000 m g/d; lower
   strain_rate for a small P*).
5. Relaxation ends at the first check where the kinetic energy per grain (of the grains touching
   something, rattlers left out: granet.dem.cell.kinetic_energy_per_grain) is below
   kinetic_energy_tolerance and (servo rule) |P/P* − 1| < pressure_tolerance, or (threshold
   rule) the box has stopped. max_steps and stall_steps as in the walled cells.

Each step is the box's deformation, then :func:`granet.dem.integrate.verlet_step` with the box
(minimum images in the list and the law, centres wrapped into the box at each list build), then
the box control at the checks (the box measures its pressure at the checks only, the
walls after every step). A compression since the last list build uses up skin
(verlet_step), so the list is rebuilt more often while the box shrinks fast.
"""

from __future__ import annotations

import copy
import math
from typing import NamedTuple

import numpy as np
from numba import njit

from granet.dem.cell import (
    COMPRESS,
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
from granet.dem.integrate import STEPPED, check_box_side
from granet.dem.neighbours import (
    BOX_CENTRE_X,
    BOX_CENTRE_Y,
    BOX_LENGTH_X,
    BOX_LENGTH_Y,
    BOX_REACH,
    box_array,
    box_bounds,
    minimum_image_shift,
    wrap_positions,
)
from granet.dem.parameters import SimulationParameters
from granet.dem.placement import Gas
from granet.dem.state import State

#: status of the kernel, the box's own: the box side fell below twice the neighbour reach
#: (``where``: the step)
BOX_TOO_SMALL = 5
#: a periodic packing is refused when its box would be smaller than this at the densest packing
#: fraction a disc packing can reach (the hexagonal one, 0.9069): the box must exceed twice the
#: neighbour reach 2 r_max + skin for the minimum image to be unique
DENSEST_PACKING_FRACTION = math.pi / (2.0 * math.sqrt(3.0))


@njit(cache=True)
def contact_pressure(position, pair_i, pair_j, n_pairs, pair_normal_force, box):
    """Virial pressure of the listed pairs, Σ_p F_p |ℓ_p| / (2 L_x L_y) [m g / d], with F_p the
    stored (signed) normal force and ℓ_p the minimum-image branch vector."""
    length_x = box[BOX_LENGTH_X]
    length_y = box[BOX_LENGTH_Y]
    half_x = 0.5 * length_x
    half_y = 0.5 * length_y
    total = 0.0
    for p in range(n_pairs):
        normal_force = pair_normal_force[p]
        if normal_force != 0.0:
            i = pair_i[p]
            j = pair_j[p]
            dx = minimum_image_shift(position[i, 0] - position[j, 0], length_x, half_x)
            dy = minimum_image_shift(position[i, 1] - position[j, 1], length_y, half_y)
            total += normal_force * np.sqrt(dx * dx + dy * dy)
    return total / (2.0 * length_x * length_y)


@njit(cache=True)
def remap(position, reference, box, scale):
    """The affine deformation of the box by ``scale`` (LAMMPS ``fix deform ... remap x``): the
    sides and every centre (and its list reference) scaled about the box centre; velocities
    are left as they are (peculiar velocities)."""
    centre_x = box[BOX_CENTRE_X]
    centre_y = box[BOX_CENTRE_Y]
    for i in range(position.shape[0]):
        position[i, 0] = centre_x + scale * (position[i, 0] - centre_x)
        position[i, 1] = centre_y + scale * (position[i, 1] - centre_y)
        reference[i, 0] = centre_x + scale * (reference[i, 0] - centre_x)
        reference[i, 1] = centre_y + scale * (reference[i, 1] - centre_y)
    box[BOX_LENGTH_X] *= scale
    box[BOX_LENGTH_Y] *= scale


class PeriodicBox(NamedTuple):
    """A periodic cell as the compiled hooks read it (:meth:`PeriodicCell.kernel_cell`).

    ``driven`` (no grain: the box moves them all) and ``box`` (the box array) are what the
    compiled step reads of every cell; ``rate`` (1,) is the strain rate of the next step [1/τ]
    (changed in place)."""

    driven: np.ndarray
    box: np.ndarray
    rate: np.ndarray
    strain_rate_far: float
    strain_rate: float


class PeriodicCell(Cell):
    """A box periodic in x and y that the protocol deforms affinely (module docstring).

    Parameters
    ----------
    bounds : (xlo, xhi, ylo, yhi) of the box [d].
    rate : the strain rate −(1/L) dL/dt of the next step [1/τ] (strain_rate_far at the start of
        a protocol).

    Attributes
    ----------
    box : the box array (granet.dem.neighbours.box_array), changed in place by the run.
    rate : (1,) the strain rate of the next step, changed in place.
    bulk_area, reach : the total area of the grains [d²] and the largest listed centre distance
        2 r_max + skin [d], set when a run prepares its grains.
    """

    blow_up_hint = "strain rate or time step too large?"
    box: np.ndarray  # always set: the cell is periodic

    def __init__(self, bounds, rate: float):
        self.box = box_array(bounds)
        self.rate = np.array([float(rate)])
        self.bulk_area = math.nan
        self.reach = math.nan

    @classmethod
    def around(cls, params: SimulationParameters, gas: Gas) -> tuple[State, PeriodicCell]:
        """The random gas in a periodic square box centred on the origin, compressed at
        strain_rate_far. Raises ValueError when the grains are too few for a periodic box (the
        box of the densest packing must exceed twice the neighbour reach 2 r_max + skin)."""
        reach = 2.0 * float(gas.radius.max()) + params.neighbour_skin
        densest_side = math.sqrt(gas.bulk_area / DENSEST_PACKING_FRACTION)
        if not densest_side > 2.0 * reach:
            raise ValueError(
                f"{gas.radius.size} grains are too few for a periodic cell: at the densest "
                f"packing its side would be {densest_side:.3g} d, not more than twice the "
                f"neighbour reach 2 r_max + skin = {reach:.3g} d (the minimum image would be "
                "ambiguous)"
            )
        half = gas.half_size
        state = State(
            position=gas.position,
            velocity=gas.velocity,
            omega=np.zeros(gas.radius.size),
            radius=gas.radius,
            mass=gas.mass,
            inertia=0.5 * gas.mass * gas.radius**2,
            fixed=np.zeros(gas.radius.size, bool),
        )
        return state, cls((-half, half, -half, half), params.strain_rate_far)

    def copy(self) -> PeriodicCell:
        """A copy whose arrays can be changed without touching this one."""
        cell = copy.copy(self)
        cell.box = self.box.copy()
        cell.rate = self.rate.copy()
        return cell

    def prepare(self, state: State, params: SimulationParameters, hold: bool) -> None:
        """Refuse fixed grains (the box moves every grain) and a box too small for the minimum
        image; wrap the centres into the box. ``hold``: the strain rate set to zero."""
        if np.any(state.fixed):
            raise ValueError("the periodic protocol moves every grain: the state has fixed grains")
        self.reach = 2.0 * float(state.radius.max()) + params.neighbour_skin
        check_box_side(self.box, self.reach)
        wrap_positions(state.position, self.box)
        self.bulk_area = float(np.sum(math.pi * state.radius**2))
        if hold:
            self.rate[0] = 0.0

    def kernel_cell(self, params: SimulationParameters) -> PeriodicBox:
        return PeriodicBox(
            np.zeros(0, np.int64), self.box, self.rate, float(params.strain_rate_far),
            float(params.strain_rate),
        )  # fmt: skip

    def start(self, params: SimulationParameters) -> tuple[int, float]:
        fraction = self.bulk_area / float(self.box[BOX_LENGTH_X] * self.box[BOX_LENGTH_Y])
        return COMPRESS_FAST if fraction < params.far_packing_fraction else COMPRESS, fraction

    def bounds(self) -> np.ndarray:
        """(xlo, xhi, ylo, yhi) of the box now [d]."""
        return box_bounds(self.box)

    def size(self) -> tuple[float, float]:
        """(width, height) of the box now [d]."""
        return float(self.box[BOX_LENGTH_X]), float(self.box[BOX_LENGTH_Y])

    def details(self, grains) -> dict:
        return {"bounds": self.bounds()}

    def refusal(self, status: int, where: int, run) -> str | None:
        if status != BOX_TOO_SMALL:
            return None
        return (
            f"at step {where} the periodic box side {min(self.box[2:4]):.4g} d fell below "
            f"twice the neighbour reach {self.reach:.4g} d (packing fraction "
            f"{run.fraction:.4f}): too few grains for this pressure"
        )

    def finish(self, grains) -> None:
        # the packing file's centres lie in the box (its contacts are computed from them)
        wrap_positions(grains.position, self.box)

    def packing_attrs(self, run, contacts, normal_force) -> dict:
        params = run.params
        width, height = self.size()
        area = width * height
        grains = run.grains
        kinetic = 0.5 * float(np.sum(grains.mass * np.sum(grains.velocity**2, axis=1))) / area
        return {
            "pressure": float(run.pressure),
            "virial_pressure": virial_pressure(
                grains.position, contacts.i, contacts.j, normal_force, area, self.bounds()
            ),
            "kinetic_pressure": kinetic,
            "target_virial_pressure": float(params.pressure),
            "kinetic_energy_per_grain": float(run.energy),
            "steps": int(run.steps),
            **run.step_counts(
                "steps_compress_fast",
                "steps_compress",
                "steps_box_stopped",
                "steps_compress_approach",
            ),
            "cell_width": width,
            "cell_height": height,
        }

    def packing_variables(self) -> dict:
        return {"periodic_box": (("bound",), self.bounds(), {"units": "d"})}


@njit(cache=True)
def _start(cell, rules, control, reading):
    box = cell.box
    fraction = rules.bulk_area / (box[BOX_LENGTH_X] * box[BOX_LENGTH_Y])
    phase = control_phase(control.counters, fraction, rules.far_fraction)
    return Reading(phase, reading.pressure, fraction, reading.energy)


@njit(cache=True)
def _move(cell, grains, rules, step):
    """The box's affine deformation at the strain rate of the step."""
    box = cell.box
    rate = cell.rate[0]
    if rate != 0.0:
        remap(grains.position, grains.reference, box, 1.0 - rate * rules.time_step)
        shortest = min(box[BOX_LENGTH_X], box[BOX_LENGTH_Y])
        if not shortest > 2.0 * box[BOX_REACH]:
            return BOX_TOO_SMALL, step
    return STEPPED, -1


@njit(cache=True)
def _control(cell, grains, pairs, law, rules, control, reading, check, touched):
    """The box control: the step counted in the phase it ran in; at a check, the virial
    pressure and the kinetic energies, hand-over, phase, the strain rate of the next steps."""
    counters = control.counters
    # (in the phase and approach the last check set the strain rate by)
    count_step(rules, counters, reading.phase)
    if not check:
        return reading
    box = cell.box
    area = box[BOX_LENGTH_X] * box[BOX_LENGTH_Y]
    fraction = rules.bulk_area / area
    pressure = contact_pressure(
        grains.position, pairs.pair_i, pairs.pair_j, pairs.n_pairs, pairs.normal_force, box
    )
    energy = touching_energy(grains, pairs, law, rules.time_step, touched)
    # the quasi-static tests of the threshold rule and of the approach count every grain (the
    # energy above leaves out the gas)
    every = 0.0
    if counters[0] == 0 and (rules.threshold_rule or approaching(rules, counters)):
        every = agitation(grains, law, rules.time_step)
    hand_over(rules, control, fraction, pressure, rules.n_bulk / area, every, energy)
    approach_update(rules, control, fraction, pressure, rules.n_bulk / area, every)
    phase = control_phase(counters, fraction, rules.far_fraction)
    ratio = 1.0 - pressure / rules.target
    rate = cell.rate
    if rules.hold or counters[0] == STOPPED:
        rate[0] = 0.0
    elif servo_drives(counters, ratio, rules.threshold_rule):
        rate[0] = 2.0 * rules.servo_speed / box[BOX_LENGTH_X] * min(max(ratio, -1.0), 1.0)
    elif phase == COMPRESS_FAST:
        rate[0] = cell.strain_rate_far
    elif approaching(rules, counters):
        rate[0] = cell.strain_rate * rules.approach_factor
    else:
        rate[0] = cell.strain_rate
    return Reading(phase, pressure, fraction, energy)


register_cell(PeriodicBox, _start, _move, _control)
