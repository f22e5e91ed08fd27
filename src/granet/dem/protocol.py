"""The packing protocol: random gas, compression by the cell, relaxation, the packing file; one
driver for every cell.

1. Placement: N bulk discs (round(fraction_large·N) of diameter_large, the rest diameter_small, in
   random order) at random without overlap in a square of side L₀ or a disc of radius R₀ chosen
   so the bulk packing fraction is initial_packing_fraction (granet.dem.placement).
2. The cell (``cell``, a :class:`granet.dem.cell.Cell`): walls made of grains of the same sizes as
   the bulk around a square (four straight walls) or a ring of them
   (:class:`granet.dem.walls.WalledCell`), or a periodic box that the protocol deforms affinely
   (:class:`granet.dem.periodic.PeriodicCell`, whose module docstring gives its own steps).
3. Compression (walled cells; the box follows the same rules with a strain rate): while the bulk
   packing fraction of the cell is below far_packing_fraction, every wall moves inward at
   wall_speed_far (walls fast while far from a dense state), then at wall_speed. The approach
   (``approach_speed_factor`` > 1; none at the default 1): past far_packing_fraction the walls
   move at approach_speed_factor × wall_speed until the mean wall pressure first reaches
   ``approach_pressure_fraction`` × P* as a static pressure (the kinetic pressure n·E_k of every
   moving grain below 1 % of it: the gas just swept by the fast walls presses on them by its
   collisions), then at wall_speed for the rest of the compression, whatever the pressure does
   (latched: granet.dem.cell.approach_update). When the wall
   pressure first reaches half the target P* = target_pressure · pressure_factor while the packing
   is quasi-static (kinetic pressure n·E_k < 0.01 P*; a gas just swept by fast walls is hot), a
   pressure servo takes over: the walls move at v = v_s · clip(1 − P/P*, −1, 1) (inward when below
   the target, outward above), where P is the mean pressure on the four walls (``wall_motion =
   "together"``: one speed for all four, so the square cell stays square) or each wall's own
   pressure (``"independent"``, the protocol of granet 0.1: its cells ended up to 15 % longer one
   way than the other), with v_s = servo_gain · P*/√(k m) (``SimulationParameters.servo_speed``; k
   the contact law's stiffness at the force scale P* d, k_n for the Hooke law). If the jam gives way
   and the pressure falls below 0.1 P*, the walls go back to wall_speed until the next hand-over.
   Under the servo rule a wall whose pressure is above P* is always driven by the servo (it never
   pushes on past the target). Why the servo is slow: the wall feels the packing's answer to its
   motion only after a sound crossing time T = L/c (c ≈ d √(k/m)); with the packing's stiffness E ≈
   k the loop gain of the servo is λT ≈ E v_s/(P* c) = servo_gain, and a delayed loop oscillates
   (pumping kinetic energy into the packing for ever) when λT approaches π/2. The servo stays on
   during relaxation, so the pressure is held while the grains settle (``stopping = "servo"``).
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

Each step of the protocol is the cell's motion, then :func:`granet.dem.integrate.verlet_step` (the
step of :func:`granet.dem.advance`), then the cell's measurement and the control
(granet.dem.cell); :class:`ProtocolRun` holds a run between chunks of steps and can go on from
any state (tests/dem/test_one_step.py), and :func:`simulate_packing` runs it to the packing file,
for every cell.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable

import numpy as np
import xarray as xr
from numba import njit

from granet import __version__
from granet.dem.cell import (
    COMPRESS,
    COMPRESS_FAST,
    COUNTERS,
    DONE,
    JAMMED,
    PHASES,
    RELAX,
    SERVO_ON,
    STALLED,
    STOPPED,
    Cell,
    Control,
    Reading,
    Rules,
    control_cell,
    kinetic_energy_per_grain,
    move_cell,
    relaxation_check,
    start_cell,
    virial_pressure,
)
from granet.dem.integrate import (
    NONFINITE_GRAIN,
    OVERLAP_BLOW_UP,
    STEPPED,
    SimulationError,
    contacts_from_pairs,
    history_of_pairs,
    kernel_grains,
    raise_blow_up,
    setup_forces,
    verlet_list,
    verlet_step,
)
from granet.dem.law import ContactLaw
from granet.dem.neighbours import first_nonfinite
from granet.dem.parameters import SimulationParameters
from granet.dem.periodic import PeriodicCell
from granet.dem.placement import Gas, PlacementError, grain_radii, place_discs, random_gas
from granet.dem.state import State
from granet.dem.walls import CORNER_RADIUS, WalledCell
from granet.provenance import git_commit

__all__ = [
    "COMPRESS",
    "COMPRESS_FAST",
    "CORNER_RADIUS",
    "DONE",
    "JAMMED",
    "PHASES",
    "RELAX",
    "STALLED",
    "STEPPED",
    "Gas",
    "PeriodicCell",
    "PlacementError",
    "ProtocolRun",
    "WalledCell",
    "grain_radii",
    "kinetic_energy_per_grain",
    "place_discs",
    "random_gas",
    "simulate_packing",
    "start_protocol",
    "virial_pressure",
]


@njit(cache=True)
def _protocol_kernel(grains, pairs, law, cell, rules, control, reading, first_step, steps):
    """Run up to ``steps`` protocol steps: each is the cell's motion (:func:`move_cell`), then
    :func:`granet.dem.integrate.verlet_step` (the step of :func:`granet.dem.advance`), then the
    cell's measurement and the control (:func:`control_cell`), and at every energy check the
    end of relaxation (:func:`granet.dem.cell.relaxation_check`).

    ``grains`` (granet.dem.integrate.Grains), ``pairs`` (VerletList), ``law`` (the kernel
    parameters of the contact law), ``cell`` (a cell's kernel view), ``rules``
    (granet.dem.cell.Rules), ``control`` (granet.dem.cell.Control) and ``reading`` (the
    granet.dem.cell.Reading the run last made) as :class:`ProtocolRun` holds them.

    Returns (status, where, steps, reading, pairs): status :data:`STEPPED` (the chunk ended),
    :data:`JAMMED` (done), :data:`NONFINITE_GRAIN` / :data:`OVERLAP_BLOW_UP` (blow-up at grain /
    pair ``where``), :data:`STALLED` (relaxation stalled), or one of the cell's own; the reading's
    phase one of :data:`COMPRESS_FAST` ... :data:`DONE`. The checks fall on the steps of the run
    (``first_step`` before this chunk) that are multiples of ``check_interval``, so that chunks of
    any length give the same run."""
    touched = np.zeros(grains.position.shape[0], np.bool_)
    status = STEPPED
    where = -1
    done = 0
    driven = cell.driven
    box = cell.box
    reading = start_cell(cell, rules, control, reading)
    # the closing half kick of a step is deferred into the next step's opening pass
    # (the same bits), except where the velocities are read right away
    deferred = False
    for step in range(1, steps + 1):
        status, where = move_cell(cell, grains, rules, first_step + step)
        if status != STEPPED:
            break
        # the pair forces and the velocities are read at the energy checks and at a chunk's end
        check = (first_step + step) % rules.check_interval == 0
        close = check or step == steps
        status, where, pairs = verlet_step(
            deferred, close, grains, pairs, law, rules.time_step, rules.skin, driven, box
        )
        done = step
        if status != STEPPED:
            break
        deferred = not close
        reading = control_cell(cell, grains, pairs, law, rules, control, reading, check, touched)
        if check:
            phase, status = relaxation_check(rules, control, reading)
            reading = Reading(phase, reading.pressure, reading.fraction, reading.energy)
            if status != STEPPED:
                break
    if status == STEPPED or status == JAMMED:
        grain = first_nonfinite(grains.position, grains.velocity)
        if grain >= 0:
            status = NONFINITE_GRAIN
            where = grain
    return status, where, done, reading, pairs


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


class ProtocolRun:
    """The packing protocol under way (module docstring): grains, cell, Verlet list and control,
    advanced chunk by chunk by :meth:`run`.

    Parameters
    ----------
    params : the simulation parameters (contact law, time step, skin, control).
    state : the grains (:class:`granet.dem.state.State`, copied). Walled cell: the wall grains
        are fixed grains, put where ``cell`` says; other fixed grains (if any) are held still
        with zero velocity and spin, as in :func:`granet.dem.advance`. Periodic cell: no fixed
        grain; the centres are wrapped into the box.
    cell : the :class:`granet.dem.cell.Cell` (copied): a :class:`WalledCell` or a
        :class:`PeriodicCell`.
    stall_steps : see :func:`simulate_packing`.
    control : where the control stands, as :meth:`control` returns it: (the counters
        [servo on, steps fast, slow, after the hand-over, steps since the kinetic energy last
        fell by 10 %, steps of the approach, approach over], a 2-array: the lowest energy since
        the hand-over and the kinetic energy of every moving grain at the last check (walls,
        threshold rule), the kinetic energy of the last check); None at the start of a
        protocol.
    hold : hold the cell where it is (wall speeds, strain rate zero, and kept there): :meth:`run`
        then advances the grains as :func:`granet.dem.advance` would (the same step; with the
        same box for a periodic cell).

    Like :func:`granet.dem.advance`, the run starts with a force evaluation that leaves the
    tangential history untouched; the history of ``state`` is loaded by pair identity.

    Attributes
    ----------
    grains, pairs : the kernel's grains (granet.dem.integrate.Grains) and Verlet list.
    cell : the run's cell (its walls or its box move with the run).
    steps, phase, pressure, energy, fraction : where the run is (:meth:`run`).
    """

    def __init__(
        self,
        params: SimulationParameters,
        state: State,
        cell: Cell,
        *,
        stall_steps: int = 200_000,
        control: tuple | None = None,
        hold: bool = False,
    ):
        self.params = params
        self.law = ContactLaw.from_parameters(params).kernel_parameters()
        self.stall_steps = int(stall_steps)
        self.hold = bool(hold)
        state = state.copy()
        self.cell = cell.copy()
        self.cell.prepare(state, params, self.hold)
        self.inertia = state.inertia
        moving = np.flatnonzero(~state.fixed).astype(np.int64)
        self.grains = kernel_grains(state, moving, params.time_step)
        if control is None:
            control = (np.zeros(COUNTERS, np.int64), np.full(2, np.inf), math.inf)
        self.counters = np.array(control[0], np.int64)
        if self.counters.shape != (COUNTERS,):
            # the kernel indexes the counters unchecked
            raise ValueError(
                f"control: expected {COUNTERS} counters (ProtocolRun.control()), got "
                f"{self.counters.shape}"
            )
        self.best_energy = np.array(control[1], np.float64)
        self.kernel_control = Control(self.counters, self.best_energy)
        self.energy = float(control[2])
        self.steps = 0
        self.pressure = 0.0
        self.phase, self.fraction = self.cell.start(params)
        self.rules = Rules(
            time_step=float(params.time_step),
            skin=float(params.neighbour_skin),
            check_interval=int(params.check_interval),
            target=float(params.pressure),
            far_fraction=float(params.far_packing_fraction),
            approach_factor=float(params.approach_speed_factor),
            approach_pressure=float(params.approach_pressure_fraction * params.pressure),
            servo_speed=float(params.servo_speed),
            stall_steps=self.stall_steps,
            tolerance_energy=float(params.kinetic_energy_tolerance),
            tolerance_pressure=float(params.pressure_tolerance),
            n_bulk=float(moving.size),
            bulk_area=float(self.cell.bulk_area),
            threshold_rule=params.stopping == "threshold",
            hold=self.hold,
        )
        self.kernel_cell = self.cell.kernel_cell(params)
        box = self.cell.box
        self.pairs = verlet_list(state, params.neighbour_skin, self.law.reduced_mass, box)
        status, where = setup_forces(self.grains, self.pairs, self.law, params.time_step, box)
        if status != STEPPED:
            raise_blow_up(
                status, where, 0, self.grains, self.pairs,
                hint="the protocol cannot start from overlapping grains", box=box,
            )  # fmt: skip

    def run(self, steps: int) -> tuple[int, int]:
        """Advance by up to ``steps`` steps (fewer when the packing jams or the run fails).

        Returns (status, where): :data:`STEPPED` (all steps done), :data:`JAMMED`,
        :data:`STALLED`, a blow-up (:data:`NONFINITE_GRAIN`, :data:`OVERLAP_BLOW_UP`) at grain
        or pair ``where``, or a status of the cell's own
        (granet.dem.periodic.BOX_TOO_SMALL at step ``where``). ``steps``, ``phase``,
        ``pressure``, ``energy`` and ``fraction`` are updated.
        """
        reading = Reading(int(self.phase), self.pressure, self.fraction, self.energy)
        status, where, done, reading, self.pairs = _protocol_kernel(
            self.grains,
            self.pairs,
            self.law,
            self.kernel_cell,
            self.rules,
            self.kernel_control,
            reading,
            self.steps,
            int(steps),
        )
        self.phase, self.pressure, self.fraction, self.energy = reading
        self.steps += done
        return int(status), int(where)

    @property
    def servo(self) -> bool:
        """Whether the pressure servo drives the cell."""
        return bool(self.counters[0] == SERVO_ON)

    @property
    def stopped(self) -> bool:
        """Whether the walls (the box) have stopped for good (``stopping = "threshold"``)."""
        return bool(self.counters[0] == STOPPED)

    def control(self) -> tuple:
        """Where the control stands: the ``control`` argument of a run that goes on from here."""
        return self.counters.copy(), self.best_energy.copy(), self.energy

    def step_counts(self, fast: str, slow: str, stopped: str, approach: str) -> dict:
        """The step counts of the run under their names in the packing file: fast and slow
        compression, under the servo (steps_servo) or stopped (threshold rule), and the
        approach (the slow compression at approach_speed_factor times its speed)."""
        counters = self.counters
        return {
            fast: int(counters[1]),
            slow: int(counters[2]),
            "steps_servo": int(counters[3]) if self.params.stopping == "servo" else 0,
            stopped: int(counters[3]) if self.params.stopping == "threshold" else 0,
            approach: int(counters[5]),
        }

    @property
    def loaded(self) -> bool:
        """Whether the approach is over: a static pressure has reached
        approach_pressure_fraction of the target in a dense cell (once reached, for good)."""
        return bool(self.counters[6] == 1)

    def state(self) -> State:
        """The grains now (copies; in a periodic cell the centres as they are, within skin/2 of
        the box), with the tangential history of the touching pairs; the wall grains are fixed
        grains moving at their walls' speed."""
        grains = self.grains
        hi, hj, xi = history_of_pairs(self.pairs, np.arange(grains.radius.size))
        return State(
            grains.position.copy(), grains.velocity.copy(), grains.omega.copy(),
            grains.radius.copy(), grains.mass.copy(), self.inertia.copy(), grains.fixed.copy(),
            hi, hj, xi,
        )  # fmt: skip


def start_protocol(
    params: SimulationParameters, n: int, seed: int, stall_steps: int = 200_000
) -> ProtocolRun:
    """Steps 1 and 2 of the protocol (module docstring): the random gas of ``n`` bulk grains
    (numbered along a cell grid) and the cell around it (``params.cell``), as a
    :class:`ProtocolRun` at step 0.

    Walled cells: the n bulk grains first, then the wall grains (fixed). Periodic cell: the gas
    of the square cell for the same parameters and seed (same radii, centres and velocities) in
    a periodic square box centred on the origin. Same seed and parameters: bit-identical arrays.
    Raises :class:`PlacementError`, :class:`SimulationError` (unstable dt), ValueError (n; too
    few grains for a periodic box: the box of the densest packing must exceed twice the
    neighbour reach 2 r_max + skin).
    """
    rng, gas = random_gas(params, n, seed)
    cell: Cell
    if params.cell == "periodic":
        state, cell = PeriodicCell.around(params, gas)
    else:
        state, cell = WalledCell.around(params, gas, rng)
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
    params : the simulation parameters (:func:`granet.dem.sample_parameters`); ``params.cell``
        chooses the cell.
    n : number of bulk grains (≥ 1).
    seed : seed of the placement, sizes and velocities (numpy PCG64); same seed and parameters
        give bit-identical arrays.
    progress : called every ``chunk_steps`` steps and at the end with a dict: phase (one of
        :data:`PHASES`), step, time [τ], packing_fraction, pressure [m g / d] (the wall
        pressure, or the virial pressure of a periodic cell), kinetic_energy [m g d per grain],
        progress (a rough 0..1 estimate).
    chunk_steps : steps between two progress calls (does not change the result).
    stall_steps : the run stops with an error when, under the pressure servo, the kinetic energy
        has not fallen by 10 % for this many steps (a packing heated by its own integration).

    Returns
    -------
    The packing dataset in the format of :mod:`granet.io` (dims grain, contact, xy; bulk grains
    first, then wall grains with ``wall = 1``; contacts bulk–bulk and bulk–wall), with attributes:
    every parameter, seed, n_bulk, n_wall, granet_version, git_commit, packing_fraction, and

    * walled cells: wall_pressure, target_wall_pressure, quasi_static_number,
      kinetic_energy_per_grain, steps (of which steps_fast_walls, steps_approach_speed,
      steps_wall_speed, steps_servo, steps_walls_stopped), cell_width, cell_height,
      virial_pressure;
    * periodic cell (every grain a bulk grain, centres wrapped into the box, contacts by minimum
      image, the variable ``periodic_box`` (xlo, xhi, ylo, yhi) [d], which granet.network then
      reads): pressure (the controlled virial pressure of the contacts at the last check, signed
      normal forces), virial_pressure (the same from the stored contacts, normal forces clipped
      at 0), kinetic_pressure (Σ m v²/(2A)), target_virial_pressure (P*),
      kinetic_energy_per_grain, steps (of which steps_compress_fast,
      steps_compress_approach, steps_compress, steps_servo, steps_box_stopped), cell_width,
      cell_height (the box sides);

    then simulated_time, wall_seconds, cpu_seconds (process CPU time: the machine may be
    shared), mean_overlap, mean_normal_force, mean_contacts_per_grain.

    Raises
    ------
    PlacementError, SimulationError (unstable dt, blow-up, stalled relaxation, max_steps reached,
    a periodic box too small for the minimum image), ValueError (n).
    """
    started = time.perf_counter()
    started_cpu = time.process_time()
    run = start_protocol(params, n, seed, stall_steps)
    n = int(n)
    cell, grains = run.cell, run.grains

    def snapshot() -> dict:
        # what the grains looked like when the run stopped, for a post-mortem
        return {"position": grains.position.copy(), "velocity": grains.velocity.copy(),
                "radius": grains.radius, **cell.details(grains), "steps": run.steps}  # fmt: skip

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
        refusal = cell.refusal(status, where, run)
        if refusal is not None:
            raise SimulationError(refusal, snapshot())
        if status in (NONFINITE_GRAIN, OVERLAP_BLOW_UP):
            raise_blow_up(
                status, where, run.steps, grains, run.pairs, hint=cell.blow_up_hint,
                details=snapshot(), box=cell.box,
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

    cell.finish(grains)
    n_grains = grains.radius.size
    contacts = contacts_from_pairs(grains, run.pairs, np.arange(n_grains), cell.box)
    wall = np.zeros(n_grains, np.int8)
    wall[n:] = 1
    # an attractive dashpot residue (possible only with limit_damping = false) is reported as 0
    normal_force = np.maximum(contacts.normal_force, 0.0)
    bulk_contacts = np.bincount(contacts.i[contacts.i < n], minlength=n) + np.bincount(
        contacts.j[contacts.j < n], minlength=n
    )
    attrs = params.to_attrs()
    attrs.update(
        seed=int(seed),
        n_bulk=n,
        n_wall=int(n_grains - n),
        granet_version=__version__,
        git_commit=git_commit(),
        packing_fraction=float(run.fraction),
        **cell.packing_attrs(run, contacts, normal_force),
        simulated_time=float(run.steps * params.time_step),
        wall_seconds=float(time.perf_counter() - started),
        cpu_seconds=float(time.process_time() - started_cpu),
        mean_overlap=float(contacts.overlap.mean()) if len(contacts) else 0.0,
        mean_normal_force=float(normal_force.mean()) if len(contacts) else 0.0,
        mean_contacts_per_grain=float(bulk_contacts.mean()),
    )
    variables = {
        "position": (("grain", "xy"), grains.position.copy(), {"units": "d"}),
        "velocity": (("grain", "xy"), grains.velocity.copy(), {"units": "d/tau"}),
        "omega": (("grain",), grains.omega.copy(), {"units": "1/tau"}),
        "radius": (("grain",), grains.radius, {"units": "d"}),
        "mass": (("grain",), grains.mass, {"units": "m"}),
        "wall": (("grain",), wall, {"meaning": "1 for wall grains, 0 for bulk grains"}),
        "contact_i": (("contact",), contacts.i),
        "contact_j": (("contact",), contacts.j),
        "normal_force": (("contact",), normal_force, {"units": "m g"}),
        "tangential_force": (("contact",), contacts.tangential_force, {"units": "m g"}),
        "overlap": (("contact",), contacts.overlap, {"units": "d"}),
        **cell.packing_variables(),
    }
    return xr.Dataset(
        {name: xr.Variable(*spec) for name, spec in variables.items()},
        coords={"xy": ["x", "y"]},
        attrs=attrs,
    )
