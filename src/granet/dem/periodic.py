"""The periodic-cell protocol: random gas, affine compression of the box, pressure servo,
relaxation, the packing file (``cell: periodic``; every grain is a bulk grain, no walls).

1. Placement: the random gas of the square cell (granet.dem.protocol.random_gas: N discs at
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
   P* = 3000.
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
   something, rattlers left out: granet.dem.protocol.kinetic_energy_per_grain) is below
   kinetic_energy_tolerance and (servo rule) |P/P* − 1| < pressure_tolerance, or (threshold
   rule) the box has stopped. max_steps and stall_steps as in the walled cells.

Each step is the box's deformation, then :func:`granet.dem.integrate.verlet_step` with the box
(minimum images in the list and the law, centres wrapped into the box at each list build), then
the box control at the checks. A compression since the last list build uses up skin
(verlet_step), so the list is rebuilt more often while the box shrinks fast.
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
    NONFINITE_GRAIN,
    OVERLAP_BLOW_UP,
    STEPPED,
    SimulationError,
    check_box_side,
    contacts_from_pairs,
    history_of_pairs,
    listed_pair_masses,
    pairs_with_history,
    raise_blow_up,
    setup_forces,
    verlet_step,
)
from granet.dem.law import ContactLaw
from granet.dem.neighbours import (
    BOX_CENTRE_X,
    BOX_CENTRE_Y,
    BOX_LENGTH_X,
    BOX_LENGTH_Y,
    BOX_REACH,
    box_array,
    box_bounds,
    first_nonfinite,
    minimum_image_shift,
    wrap_positions,
)
from granet.dem.parameters import SimulationParameters
from granet.dem.protocol import (
    COMPRESS,
    COMPRESS_FAST,
    JAMMED,
    PHASES,
    QUASI_STATIC,
    RELAX,
    SERVO_RELEASE,
    SERVO_SWITCH,
    STALLED,
    WALLS_STOPPED,
    _progress_estimate,
    kinetic_energy_per_grain,
    mean_kinetic_energy,
    random_gas,
    relaxation_check,
    virial_pressure,
)
from granet.dem.state import State
from granet.io import git_commit

#: status of the kernel: the box side fell below twice the neighbour reach (``where``: the step)
BOX_TOO_SMALL = 5
#: control[0] once the box has stopped for good (threshold rule): the code of the walled cells
BOX_STOPPED = WALLS_STOPPED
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


@njit(cache=True)
def _periodic_kernel(
    position, velocity, omega, radius, mass, fixed, moving, velocity_kick, omega_kick,
    law, time_step, skin, max_chunk, check_interval,
    pair_i, pair_j, row_start, n_pairs, history, pair_normal_force, pair_tangential_force,
    pair_mass, force, torque, reference, box, rate,
    bulk_area, target, strain_rate_far, strain_rate, far_fraction, servo_speed,
    control, best_energy, stall_steps, tolerance_energy, tolerance_pressure, n_bulk,
    energy, pressure, hold_box, threshold_rule, first_step,
):  # fmt: skip
    """Run up to max_chunk steps of the periodic protocol: each is the box's deformation at the
    strain rate ``rate[0]``, then :func:`granet.dem.integrate.verlet_step` with the box, then
    (every check_interval steps of the run, counted from ``first_step``) the box control:
    pressure, servo, phase, energy checks. With ``hold_box`` the box is left as it is; with
    ``threshold_rule`` the box stops for good (``control[0]`` = :data:`BOX_STOPPED`) at the first
    check whose pressure reaches the target in a dense, quasi-static cell, and the run ends when
    the kinetic energy is below tolerance.

    Returns (status, where, steps, phase, pressure, kinetic energy per grain, packing fraction,
    pair arrays...) as granet.dem.protocol's kernel, status also :data:`BOX_TOO_SMALL`."""
    rotate = law.tangential
    touched = np.zeros(position.shape[0], np.bool_)
    status = STEPPED
    where = -1
    done = 0
    fraction = bulk_area / (box[BOX_LENGTH_X] * box[BOX_LENGTH_Y])
    if control[0] == BOX_STOPPED:
        phase = RELAX
    elif control[0] == 0 and fraction < far_fraction:
        phase = COMPRESS_FAST
    else:
        phase = COMPRESS
    deferred = False
    driven = np.zeros(0, np.int64)  # no grain moves by prescription: the box does
    for step in range(1, max_chunk + 1):
        if rate[0] != 0.0 and not hold_box:
            remap(position, reference, box, 1.0 - rate[0] * time_step)
            shortest = min(box[BOX_LENGTH_X], box[BOX_LENGTH_Y])
            if not shortest > 2.0 * box[BOX_REACH]:
                status = BOX_TOO_SMALL
                where = first_step + step
                break
        check = (first_step + step) % check_interval == 0
        close = check or step == max_chunk
        (
            status, where, pair_i, pair_j, row_start, n_pairs, history,
            pair_normal_force, pair_tangential_force, pair_mass,
        ) = verlet_step(
            deferred, close, position, velocity, omega, radius, mass, fixed, moving, driven,
            velocity_kick, omega_kick, law, time_step, skin, reference,
            pair_i, pair_j, row_start, n_pairs, history, pair_normal_force,
            pair_tangential_force, pair_mass, force, torque, box,
        )  # fmt: skip
        done = step
        if status != STEPPED:
            break
        deferred = not close
        # steps under the servo or in the stopped box (control[3]), fast (control[1]), slow
        # (control[2])
        if control[0] != 0:
            control[3] += 1
        elif phase == COMPRESS_FAST:
            control[1] += 1
        else:
            control[2] += 1
        if not check:
            continue
        area = box[BOX_LENGTH_X] * box[BOX_LENGTH_Y]
        fraction = bulk_area / area
        pressure = contact_pressure(position, pair_i, pair_j, n_pairs, pair_normal_force, box)
        energy = kinetic_energy_per_grain(
            velocity, omega, mass, omega_kick, time_step, moving, pair_i, pair_j, n_pairs,
            pair_normal_force, touched, rotate,
        )  # fmt: skip
        if threshold_rule:
            # the paper's rule: stop at the threshold, for good, in a dense cell whose grains,
            # every one of them (the energy above leaves out the gas), are quasi-static
            if (
                control[0] == 0
                and fraction >= far_fraction
                and pressure >= target
                and n_bulk
                / area
                * mean_kinetic_energy(velocity, omega, mass, omega_kick, time_step, moving, rotate)
                < QUASI_STATIC * target
            ):
                control[0] = BOX_STOPPED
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
        elif control[0] == 1 and pressure < SERVO_RELEASE * target:
            control[0] = 0  # a transient jam that gave way: compress at strain_rate again
        if control[0] == BOX_STOPPED:
            phase = RELAX
        elif control[0] == 0 and fraction < far_fraction:
            phase = COMPRESS_FAST
        else:
            phase = COMPRESS
        ratio = 1.0 - pressure / target
        if hold_box or control[0] == BOX_STOPPED:
            rate[0] = 0.0
        elif control[0] == 1 or (ratio < 0.0 and not threshold_rule):
            # the servo; also, never compress on while the pressure is above the target
            rate[0] = 2.0 * servo_speed / box[BOX_LENGTH_X] * min(max(ratio, -1.0), 1.0)
        elif phase == COMPRESS_FAST:
            rate[0] = strain_rate_far
        else:
            rate[0] = strain_rate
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


class PeriodicRun:
    """The periodic protocol under way (module docstring): grains, box, Verlet list and box
    control, advanced chunk by chunk by :meth:`run`.

    Parameters
    ----------
    params : the simulation parameters (contact law, time step, skin, box control).
    state : the grains (:class:`granet.dem.state.State`, copied; none of them fixed), wrapped
        into the box here.
    bounds : (xlo, xhi, ylo, yhi) of the periodic box [d] (copied).
    stall_steps : see :func:`simulate_periodic_packing`.
    control : where the box control stands, as :meth:`box_control` returns it; None at the
        start of a protocol (compression at strain_rate_far).
    hold_box : keep the box as it is: :meth:`run` then advances the grains as
        :func:`granet.dem.advance` with the same box would (the same step).

    Like :func:`granet.dem.advance`, the run starts with a force evaluation that leaves the
    tangential history untouched; the history of ``state`` is loaded by pair identity.
    """

    def __init__(
        self,
        params: SimulationParameters,
        state: State,
        bounds,
        *,
        stall_steps: int = 200_000,
        control: tuple | None = None,
        hold_box: bool = False,
    ):
        if np.any(state.fixed):
            raise ValueError("the periodic protocol moves every grain: the state has fixed grains")
        self.params = params
        self.law = ContactLaw.from_parameters(params).kernel_parameters()
        self.stall_steps = int(stall_steps)
        self.hold_box = bool(hold_box)
        state = state.copy()
        self.box = box_array(bounds)
        self.reach = 2.0 * float(state.radius.max()) + params.neighbour_skin
        check_box_side(self.box, self.reach)
        wrap_positions(state.position, self.box)
        self.position, self.velocity, self.omega = state.position, state.velocity, state.omega
        self.radius, self.mass, self.inertia = state.radius, state.mass, state.inertia
        self.fixed = state.fixed
        self.moving = np.arange(state.n, dtype=np.int64)
        self.velocity_kick = 0.5 * params.time_step / self.mass
        self.omega_kick = 0.5 * params.time_step / self.inertia
        self.bulk_area = float(np.sum(math.pi * self.radius**2))
        self.servo_speed = params.servo_speed
        if control is None:
            control = (np.zeros(5, np.int64), np.full(2, np.inf), math.inf, params.strain_rate_far)
        self.control = np.array(control[0], np.int64)
        self.best_energy = np.array(control[1], np.float64)
        self.energy = float(control[2])
        self.rate = np.array([0.0 if self.hold_box else float(control[3])])
        self.steps = 0
        self.pressure = 0.0
        self.fraction = self.bulk_area / float(self.box[BOX_LENGTH_X] * self.box[BOX_LENGTH_Y])
        self.phase = COMPRESS_FAST if self.fraction < params.far_packing_fraction else COMPRESS
        self.reference = self.position.copy()
        (
            self.pair_i, self.pair_j, self.row_start, self.n_pairs, self.history
        ) = pairs_with_history(state, params.neighbour_skin, self.box)  # fmt: skip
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
            self.force, self.torque, self.box,
        )  # fmt: skip
        if status != STEPPED:
            raise_blow_up(
                status, where, 0, self.pair_i, self.pair_j, self.radius, self.position,
                hint="the protocol cannot start from overlapping grains", box=self.box,
            )  # fmt: skip

    def run(self, steps: int) -> tuple[int, int]:
        """Advance by up to ``steps`` steps (fewer when the packing jams or the run fails).

        Returns (status, where): :data:`STEPPED` (all steps done), :data:`JAMMED`,
        :data:`STALLED`, :data:`BOX_TOO_SMALL` (at step ``where``), or a blow-up
        (:data:`NONFINITE_GRAIN`, :data:`OVERLAP_BLOW_UP`) at grain or pair ``where``.
        ``steps``, ``phase``, ``pressure``, ``energy`` and ``fraction`` are updated.
        """
        params = self.params
        (
            status, where, done, self.phase, self.pressure, self.energy, self.fraction,
            self.pair_i, self.pair_j, self.row_start, self.n_pairs, self.history,
            self.pair_normal_force, self.pair_tangential_force, self.pair_mass,
        ) = _periodic_kernel(
            self.position, self.velocity, self.omega, self.radius, self.mass, self.fixed,
            self.moving, self.velocity_kick, self.omega_kick,
            self.law, params.time_step, params.neighbour_skin, int(steps),
            params.check_interval,
            self.pair_i, self.pair_j, self.row_start, self.n_pairs, self.history,
            self.pair_normal_force, self.pair_tangential_force, self.pair_mass,
            self.force, self.torque, self.reference, self.box, self.rate,
            self.bulk_area, params.pressure, params.strain_rate_far, params.strain_rate,
            params.far_packing_fraction, self.servo_speed, self.control, self.best_energy,
            self.stall_steps, params.kinetic_energy_tolerance, params.pressure_tolerance,
            float(self.moving.size), self.energy, self.pressure, self.hold_box,
            params.stopping == "threshold", self.steps,
        )  # fmt: skip
        self.steps += done
        return int(status), int(where)

    @property
    def servo(self) -> bool:
        """Whether the pressure servo drives the box."""
        return bool(self.control[0] == 1)

    @property
    def box_stopped(self) -> bool:
        """Whether the box has stopped for good (``stopping = "threshold"``)."""
        return bool(self.control[0] == BOX_STOPPED)

    def bounds(self) -> np.ndarray:
        """(xlo, xhi, ylo, yhi) of the box now [d]."""
        return box_bounds(self.box)

    def box_control(self) -> tuple:
        """Where the box control stands: the ``control`` argument of a run that goes on from
        here (counters, lowest energy, last energy, strain rate of the next step)."""
        return self.control.copy(), self.best_energy.copy(), self.energy, float(self.rate[0])

    def state(self) -> State:
        """The grains now (copies; centres as they are, within skin/2 of the box), with the
        tangential history of the touching pairs."""
        hi, hj, xi = history_of_pairs(
            self.pair_i, self.pair_j, self.n_pairs, self.history, np.arange(self.radius.size)
        )
        return State(
            self.position.copy(), self.velocity.copy(), self.omega.copy(), self.radius.copy(),
            self.mass.copy(), self.inertia.copy(), self.fixed.copy(), hi, hj, xi,
        )  # fmt: skip


def start_periodic(
    params: SimulationParameters, n: int, seed: int, stall_steps: int = 200_000
) -> PeriodicRun:
    """Step 1 of the periodic protocol (module docstring): the random gas of ``n`` grains in a
    periodic square box centred on the origin, as a :class:`PeriodicRun` at step 0.

    The gas is that of the square cell for the same parameters and seed (same radii, centres and
    velocities). Raises :class:`granet.dem.PlacementError`, :class:`SimulationError` (unstable
    dt), ValueError (n; too few grains for a periodic box: the box of the densest packing must
    exceed twice the neighbour reach 2 r_max + skin).
    """
    _, gas = random_gas(params, n, seed)
    reach = 2.0 * float(gas.radius.max()) + params.neighbour_skin
    densest_side = math.sqrt(gas.bulk_area / DENSEST_PACKING_FRACTION)
    if not densest_side > 2.0 * reach:
        raise ValueError(
            f"{gas.radius.size} grains are too few for a periodic cell: at the densest packing "
            f"its side would be {densest_side:.3g} d, not more than twice the neighbour reach "
            f"2 r_max + skin = {reach:.3g} d (the minimum image would be ambiguous)"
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
    return PeriodicRun(params, state, (-half, half, -half, half), stall_steps=stall_steps)


def simulate_periodic_packing(
    params: SimulationParameters,
    n: int,
    seed: int,
    progress: Callable[[dict], None] | None = None,
    chunk_steps: int = 5000,
    stall_steps: int = 200_000,
) -> xr.Dataset:
    """Run the periodic protocol (module docstring) for ``n`` grains and return the packing
    (what :func:`granet.dem.simulate_packing` returns for ``cell: periodic``).

    Parameters
    ----------
    params : the simulation parameters (``cell`` need not be ``"periodic"`` here).
    n : number of grains (every one a bulk grain).
    seed : seed of the placement, sizes and velocities (numpy PCG64); same seed and parameters
        give bit-identical arrays.
    progress, chunk_steps, stall_steps : as :func:`granet.dem.simulate_packing` (the progress
        dict's ``pressure`` is the virial pressure).

    Returns
    -------
    The packing dataset of :mod:`granet.io` with the variable ``periodic_box`` (xlo, xhi, ylo,
    yhi) [d] (granet.network then uses minimum images), centres wrapped into the box, ``wall``
    all 0, contacts by minimum image (a contact across the boundary is listed like any other),
    and attributes: every parameter, seed, n_bulk, n_wall (0), granet_version, git_commit,
    packing_fraction, pressure (the controlled virial pressure of the contacts at the last
    check, signed normal forces), virial_pressure (the same from the stored contacts, normal
    forces clipped at 0), kinetic_pressure (Σ m v²/(2A)), target_virial_pressure (P*),
    kinetic_energy_per_grain, steps (of which steps_compress_fast, steps_compress, steps_servo,
    steps_box_stopped), cell_width, cell_height (the box sides), simulated_time, wall_seconds,
    cpu_seconds, mean_overlap, mean_normal_force, mean_contacts_per_grain.

    Raises
    ------
    PlacementError, SimulationError (unstable dt, blow-up, stalled relaxation, max_steps, a box
    too small for the minimum image), ValueError (n).
    """
    started = time.perf_counter()
    started_cpu = time.process_time()
    run = start_periodic(params, n, seed, stall_steps)
    n = int(n)

    def snapshot() -> dict:
        return {"position": run.position.copy(), "velocity": run.velocity.copy(),
                "radius": run.radius, "bounds": run.bounds(), "steps": run.steps}  # fmt: skip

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
        if status == BOX_TOO_SMALL:
            raise SimulationError(
                f"at step {where} the periodic box side {min(run.box[2:4]):.4g} d fell below "
                f"twice the neighbour reach {run.reach:.4g} d (packing fraction "
                f"{run.fraction:.4f}): too few grains for this pressure",
                snapshot(),
            )
        if status in (NONFINITE_GRAIN, OVERLAP_BLOW_UP):
            raise_blow_up(
                status, where, run.steps, run.pair_i, run.pair_j, run.radius, run.position,
                hint="strain rate or time step too large?", details=snapshot(), box=run.box,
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

    # the packing file's centres lie in the box (the contacts below are computed from them)
    wrap_positions(run.position, run.box)
    bounds = run.bounds()
    contacts = contacts_from_pairs(
        run.position, run.radius, run.pair_i, run.pair_j, run.n_pairs, run.pair_normal_force,
        run.pair_tangential_force, run.force, run.torque, np.arange(n), run.box,
    )  # fmt: skip
    normal_force = np.maximum(contacts.normal_force, 0.0)
    per_grain = np.bincount(contacts.i, minlength=n) + np.bincount(contacts.j, minlength=n)
    width, height = float(run.box[BOX_LENGTH_X]), float(run.box[BOX_LENGTH_Y])
    area = width * height
    kinetic = 0.5 * float(np.sum(run.mass * np.sum(run.velocity**2, axis=1))) / area
    control = run.control
    attrs = params.to_attrs()
    attrs.update(
        seed=int(seed),
        n_bulk=n,
        n_wall=0,
        granet_version=__version__,
        git_commit=git_commit(),
        packing_fraction=float(run.fraction),
        pressure=float(run.pressure),
        virial_pressure=virial_pressure(
            run.position, contacts.i, contacts.j, normal_force, area, bounds
        ),
        kinetic_pressure=kinetic,
        target_virial_pressure=float(params.pressure),
        kinetic_energy_per_grain=float(run.energy),
        steps=int(run.steps),
        steps_compress_fast=int(control[1]),
        steps_compress=int(control[2]),
        # the steps after the hand-over: under the servo, or in the stopped box
        steps_servo=int(control[3]) if params.stopping == "servo" else 0,
        steps_box_stopped=int(control[3]) if params.stopping == "threshold" else 0,
        cell_width=width,
        cell_height=height,
        simulated_time=float(run.steps * params.time_step),
        wall_seconds=float(time.perf_counter() - started),
        cpu_seconds=float(time.process_time() - started_cpu),
        mean_overlap=float(contacts.overlap.mean()) if len(contacts) else 0.0,
        mean_normal_force=float(normal_force.mean()) if len(contacts) else 0.0,
        mean_contacts_per_grain=float(per_grain.mean()),
    )
    variables = {
        "position": (("grain", "xy"), run.position.copy(), {"units": "d"}),
        "velocity": (("grain", "xy"), run.velocity.copy(), {"units": "d/tau"}),
        "omega": (("grain",), run.omega.copy(), {"units": "1/tau"}),
        "radius": (("grain",), run.radius, {"units": "d"}),
        "mass": (("grain",), run.mass, {"units": "m"}),
        "wall": (
            ("grain",),
            np.zeros(n, np.int8),
            {"meaning": "1 for wall grains, 0 for bulk grains"},
        ),
        "contact_i": (("contact",), contacts.i),
        "contact_j": (("contact",), contacts.j),
        "normal_force": (("contact",), normal_force, {"units": "m g"}),
        "tangential_force": (("contact",), contacts.tangential_force, {"units": "m g"}),
        "overlap": (("contact",), contacts.overlap, {"units": "d"}),
        "periodic_box": (("bound",), bounds, {"units": "d"}),
    }
    return xr.Dataset(
        {name: xr.Variable(*spec) for name, spec in variables.items()},
        coords={"xy": ["x", "y"]},
        attrs=attrs,
    )
