"""The cell of the packing protocol: the interface every cell offers the one driver
(granet.dem.protocol), and the pressure control that every cell shares.

A cell is what confines the grains and how it moves: walls of grains around a square or a ring
(:class:`granet.dem.walls.WalledCell`), or a periodic box
(:class:`granet.dem.periodic.PeriodicCell`). It offers two faces:

* In Python, a :class:`Cell`: it prepares the grains of a run, gives its kernel view (a
  ``NamedTuple`` of arrays and numbers, its own class for each kind of cell), and writes what is
  its own in an error, in the snapshot of a failed run and in the packing file.
* In compiled code, three hooks that the driver's kernel calls on the kernel view, dispatched at
  compile time on its class (:func:`register_cell`): :func:`start_cell` (the cell's readings at
  the start of a chunk), :func:`move_cell` (its motion before each step) and
  :func:`control_cell` (its measurement after each step, and what the control makes of it). The
  compiled step (granet.dem.integrate.verlet_step) reads two fields of every kernel view:
  ``driven``, the grains the cell moves, and ``box``, the periodic box array or None.

A cell measures its own pressure and packing fraction and moves its own boundary; what the
measurement decides (hand-over to the servo, stop at the threshold, phase, end of relaxation) is
decided here, the same way for walls of grains and for a periodic box.

The control state of a run is ``counters`` (int64, :data:`COUNTERS` entries) and ``best_energy``
(float64, 2 entries), changed in place by the compiled kernel:

* counters[0]: 0 the boundary moves freely, :data:`SERVO_ON` the pressure servo drives it,
  :data:`STOPPED` it has stopped for good (threshold rule);
* counters[1], [2], [3]: steps in the fast compression, in the slow one, after the hand-over
  (under the servo, or stopped);
* counters[4]: steps since the kinetic energy last fell by 10 % (the stall test);
* counters[5]: steps of the approach, the slow compression at approach_speed_factor times its
  speed before the cell is loaded (:func:`approaching`; none when the factor is 1);
* counters[6]: 1 once a static pressure has reached approach_pressure_fraction of the target
  in a dense cell (:func:`approach_update`), for good; 0 before;
* best_energy[0]: the lowest kinetic energy since the hand-over;
* best_energy[1]: the kinetic energy of every moving grain at the last check (walls, threshold
  rule or in the approach).
"""

from __future__ import annotations

import functools
from abc import ABC, abstractmethod
from typing import TYPE_CHECKING, Any, ClassVar, NamedTuple

import numpy as np
from numba import njit
from numba.extending import overload

from granet.dem.geometry import minimum_image
from granet.dem.integrate import STEPPED

if TYPE_CHECKING:
    from granet.dem.integrate import Contacts, Grains
    from granet.dem.parameters import SimulationParameters
    from granet.dem.state import State

#: protocol phases, as reported to the progress callback
PHASES = ("compress-fast", "compress", "relax", "done")
# the phase codes of the kernel, indices into PHASES (module-level ints: numba constants)
#: the boundary moves fast, the cell still below far_packing_fraction
COMPRESS_FAST = PHASES.index("compress-fast")
#: the boundary moves slowly, or under the pressure servo
COMPRESS = PHASES.index("compress")
#: the pressure at the target within pressure_tolerance: waiting for the grains to settle
RELAX = PHASES.index("relax")
#: jammed: the run is over
DONE = PHASES.index("done")

# status codes of the protocol kernel, after those of the step (integrate.STEPPED = the chunk
# ended, NONFINITE_GRAIN, OVERLAP_BLOW_UP); a cell may add its own after these
#: the packing is jammed (relaxed at the target pressure)
JAMMED = 3
#: under the servo, the kinetic energy stopped falling (stall_steps)
STALLED = 4

#: entries of the counters array
COUNTERS = 7
#: counters[0] while the pressure servo drives the boundary
SERVO_ON = 1
#: counters[0] under the threshold rule once the boundary has stopped (0: it moves freely)
STOPPED = 2

#: the servo takes over when the pressure first reaches this fraction of the target ...
SERVO_SWITCH = 0.5
#: and gives the boundary back to its free speed when the pressure falls below this fraction
SERVO_RELEASE = 0.1
#: ... while the kinetic pressure (grains per area × kinetic energy per grain) is below this
#: fraction of the target (the packing is then quasi-static)
QUASI_STATIC = 0.01


class Rules(NamedTuple):
    """The protocol's settings as the compiled kernel reads them (``SimulationParameters``).

    Attributes
    ----------
    time_step, skin : dt [τ] and the Verlet skin [d].
    check_interval : steps between two energy checks.
    target : the target pressure P* [m g / d].
    far_fraction : far_packing_fraction.
    approach_factor : approach_speed_factor (1: no approach).
    approach_pressure : approach_pressure_fraction × P* [m g / d]: the pressure that ends the
        approach.
    servo_speed : v_s [d/τ] (``SimulationParameters.servo_speed``).
    stall_steps : the stall test's span [steps].
    tolerance_energy, tolerance_pressure : kinetic_energy_tolerance, pressure_tolerance.
    n_bulk : the number of moving grains (float: it divides an area).
    bulk_area : their total area [d²] (the packing fraction is bulk_area / area).
    threshold_rule : ``stopping = "threshold"`` (else the servo rule).
    hold : the boundary is held where it is (the run then steps as granet.dem.advance).
    """

    time_step: float
    skin: float
    check_interval: int
    target: float
    far_fraction: float
    approach_factor: float
    approach_pressure: float
    servo_speed: float
    stall_steps: int
    tolerance_energy: float
    tolerance_pressure: float
    n_bulk: float
    bulk_area: float
    threshold_rule: bool
    hold: bool


class Control(NamedTuple):
    """The control state of a run: the counters and best_energy arrays (module docstring),
    changed in place by the kernel."""

    counters: np.ndarray
    best_energy: np.ndarray


class Reading(NamedTuple):
    """What the control last read: the phase, the pressure [m g / d] and packing fraction of the
    last measurement, the kinetic energy per grain of the last check [m g d]."""

    phase: int
    pressure: float
    fraction: float
    energy: float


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


# the helpers below run inside the protocol's kernel, most of them every step: inlined there by
# numba, so that no call passes the grains, the pair list or the rules every step


@njit(cache=True, inline="always")
def touching_energy(grains, pairs, law, time_step, touched):
    """:func:`kinetic_energy_per_grain` of the grains (granet.dem.integrate.Grains) now."""
    return kinetic_energy_per_grain(
        grains.velocity, grains.omega, grains.mass, grains.omega_kick, time_step, grains.moving,
        pairs.pair_i, pairs.pair_j, pairs.n_pairs, pairs.normal_force, touched, law.tangential,
    )  # fmt: skip


@njit(cache=True, inline="always")
def agitation(grains, law, time_step):
    """:func:`mean_kinetic_energy` of the grains now: every moving grain, rattlers and gas
    included."""
    return mean_kinetic_energy(
        grains.velocity, grains.omega, grains.mass, grains.omega_kick, time_step, grains.moving,
        law.tangential,
    )  # fmt: skip


@njit(cache=True, inline="always")
def hand_over(rules, control, fraction, pressure, density, every, energy):
    """The decision after a measurement of the pressure: under the threshold rule, stop for good
    (counters[0] = :data:`STOPPED`) at the first measurement whose pressure reaches the target
    in a dense cell whose grains, every one of them (``every``: their kinetic energy per
    grain), are quasi-static; under the servo rule, hand the boundary over to the servo
    (:data:`SERVO_ON`) when the pressure first reaches :data:`SERVO_SWITCH` of the target in a
    dense, quasi-static cell (``energy``: the kinetic energy per grain of the grains that touch),
    and give it back when the pressure falls below :data:`SERVO_RELEASE` of the target (a
    transient jam that gave way). ``density``: grains per area."""
    counters = control.counters
    best_energy = control.best_energy
    target = rules.target
    if rules.threshold_rule:
        # walls (or a box) sweeping a hot gas feel a dynamic pressure above most targets, and
        # would stop in a gas: the cell must be dense and quasi-static
        if (
            counters[0] == 0
            and fraction >= rules.far_fraction
            and pressure >= target
            and density * every < QUASI_STATIC * target
        ):
            counters[0] = STOPPED
            counters[4] = 0
            best_energy[0] = np.inf
    elif (
        counters[0] == 0
        and fraction >= rules.far_fraction
        and pressure >= SERVO_SWITCH * target
        and density * energy < QUASI_STATIC * target
    ):
        counters[0] = SERVO_ON
        counters[4] = 0
        best_energy[0] = np.inf
    elif counters[0] == SERVO_ON and pressure < SERVO_RELEASE * target:
        counters[0] = 0


@njit(cache=True, inline="always")
def control_phase(counters, fraction, far_fraction):
    """The phase the control is in: :data:`RELAX` once stopped, :data:`COMPRESS_FAST` while the
    boundary moves freely in a cell below far_fraction, else :data:`COMPRESS`."""
    if counters[0] == STOPPED:
        return RELAX
    if counters[0] == 0 and fraction < far_fraction:
        return COMPRESS_FAST
    return COMPRESS


@njit(cache=True, inline="always")
def approach_update(rules, control, fraction, pressure, density, every):
    """End the approach for good (counters[6] = 1) at the first measurement whose pressure
    reaches ``rules.approach_pressure`` in a dense cell (packing fraction at least far_fraction)
    and is a static one: the kinetic pressure ``density`` · ``every`` (``every``: the kinetic
    energy per grain of every moving grain at the last check) below :data:`QUASI_STATIC` of
    it. From then on the slow compression is at its own speed, whatever the pressure does.

    The gas the fast boundary has just swept is hot, and its collisions press on the walls far
    more than its kinetic pressure n·E_k (A, N = 128, seed 0, at the defaults: 670 m g/d at
    φ = 0.700, still 420 when n·E_k has fallen to 16, 0.5 % of P*; 10 m g/d at φ = 0.703, 3 n·E_k).
    Tested on the pressure alone, or with n·E_k against 0.01 P* as the hand-over does, the
    approach ended within 500 steps of φ = 0.7, in the gas; a loaded assembly carries its
    pressure by enduring contacts: 30–60 m g/d at φ ≈ 0.77 with n·E_k ≈ 0.03."""
    counters = control.counters
    if (
        counters[6] == 0
        and fraction >= rules.far_fraction
        and pressure >= rules.approach_pressure
        and density * every < QUASI_STATIC * pressure
    ):
        counters[6] = 1


@njit(cache=True, inline="always")
def approaching(rules, counters):
    """Whether a freely moving boundary past far_fraction is in the approach: it then moves at
    approach_factor times its slow speed (the walls' wall_speed, the box's strain_rate). The
    assembly does not resist it yet; with a factor of 1 there is no approach."""
    return rules.approach_factor != 1.0 and counters[6] == 0


@njit(cache=True, inline="always")
def count_step(rules, counters, phase):
    """Count a step: after the hand-over (counters[3]), fast (counters[1]), in the approach
    (counters[5]) or slow (counters[2])."""
    if counters[0] != 0:
        counters[3] += 1
    elif phase == COMPRESS_FAST:
        counters[1] += 1
    elif approaching(rules, counters):
        counters[5] += 1
    else:
        counters[2] += 1


@njit(cache=True, inline="always")
def servo_drives(counters, ratio, threshold_rule):
    """Whether the servo drives a boundary whose pressure is (1 − ratio) P*: under the servo,
    and also, under the servo rule, whenever the pressure is above the target (a boundary never
    pushes on past it). It then moves at clip(ratio, −1, 1) times the servo's speed."""
    return counters[0] != 0 or (ratio < 0.0 and not threshold_rule)


@njit(cache=True, inline="always")
def relaxation_check(rules, control, reading):
    """The end of relaxation at an energy check of ``reading``: returns (phase, status), status
    :data:`JAMMED` when done, :data:`STALLED` when the kinetic energy has not fallen by 10 % for
    ``stall_steps`` steps since the hand-over (a run heated by its own integration), else
    :data:`STEPPED`.

    Threshold rule: done when the boundary has stopped (counters[0] = :data:`STOPPED`) and the
    energy is below tolerance, whatever the pressure now. Servo rule: relaxing once the pressure
    is within ``tolerance_pressure`` of the target (in any phase: a tiny cell may jam below
    far_packing_fraction), done when the energy is below tolerance too.
    """
    counters = control.counters
    best_energy = control.best_energy
    phase, pressure, energy = reading.phase, reading.pressure, reading.energy
    if rules.threshold_rule:
        if counters[0] == STOPPED and energy < rules.tolerance_energy:
            return DONE, JAMMED
    elif abs(pressure / rules.target - 1.0) < rules.tolerance_pressure:
        phase = RELAX
        if energy < rules.tolerance_energy:
            return DONE, JAMMED
    if counters[0] != 0:
        if energy < 0.9 * best_energy[0]:
            best_energy[0] = energy
            counters[4] = 0
        else:
            counters[4] += rules.check_interval
            if counters[4] >= rules.stall_steps:
                return phase, STALLED
    return phase, STEPPED


def virial_pressure(position, contact_i, contact_j, normal_force, area, box=None) -> float:
    """2D pressure of the grains from their contacts, P = Σ_c F_c ℓ_c / (2 A) [m g / d].

    The trace of the mean stress σ = (1/A) Σ_c f_c ⊗ ℓ_c of contacts c (force f_c, branch
    vector ℓ_c between the two centres; the tangential force is normal to ℓ_c and drops out of
    the trace) halved (2D). Unlike the wall pressure, it does not count what a single pinched
    grain does to two walls. ``box``: the bounds (xlo, xhi, ylo, yhi) of a periodic cell, whose
    branch vectors are minimum images (granet.dem.geometry.minimum_image), or None.
    """
    if len(contact_i) == 0:
        return 0.0
    branch = minimum_image(position[contact_i] - position[contact_j], box)
    length = np.sqrt(np.sum(branch * branch, axis=1))
    return float(np.sum(normal_force * length) / (2.0 * area))


class Cell(ABC):
    """A cell of the protocol as the driver (granet.dem.protocol.ProtocolRun) sees it.

    A run copies the cell it is given and changes the copy (the walls move, the box shrinks).
    """

    #: the periodic box array of the cell (granet.dem.neighbours.box_array), None if the cell
    #: is not periodic: the pair lists, the law and the contacts then use minimum images
    box: np.ndarray | None = None
    #: the hint a blow-up message ends with
    blow_up_hint: ClassVar[str] = "time step too large?"
    #: the total area of the moving grains [d²] (set by :meth:`prepare` at the latest): the
    #: packing fraction is bulk_area over the cell's area
    bulk_area: float

    @abstractmethod
    def copy(self) -> Cell:
        """A copy whose arrays can be changed without touching this one."""

    @abstractmethod
    def prepare(self, state: State, params: SimulationParameters, hold: bool) -> None:
        """Make ``state`` (the run's own copy) and the cell ready for a run: put the grains the
        cell moves where it holds them; ``hold``: the boundary stays where it is."""

    @abstractmethod
    def kernel_cell(self, params: SimulationParameters) -> tuple:
        """The cell as the compiled hooks read it (its arrays shared, not copied)."""

    @abstractmethod
    def start(self, params: SimulationParameters) -> tuple[int, float]:
        """(phase, packing fraction) of a run before its first step."""

    @abstractmethod
    def size(self) -> tuple[float, float]:
        """(width, height) of the cell now [d]."""

    @abstractmethod
    def details(self, grains: Grains) -> dict:
        """What the snapshot of a failed run holds of the cell."""

    def refusal(self, status: int, where: int, run: Any) -> str | None:
        """The error message of a kernel status that is the cell's own, or None."""
        return None

    def finish(self, grains: Grains) -> None:
        """Bring the grains into the form of the packing file once the run has ended (nothing
        to do by default)."""
        return None

    @abstractmethod
    def packing_attrs(self, run: Any, contacts: Contacts, normal_force: np.ndarray) -> dict:
        """The cell's attributes of the packing file, in their order: its pressures, the kinetic
        energy per grain, the step counts and the cell's size."""

    def packing_variables(self) -> dict:
        """Variables of the packing file that are the cell's own (name: (dims, values, attrs))."""
        return {}


class CellHooks(NamedTuple):
    """The compiled hooks of one kind of cell (module docstring; signatures of
    :func:`start_cell`, :func:`move_cell`, :func:`control_cell`)."""

    start: Any
    move: Any
    control: Any


#: the compiled hooks of each kind of cell, by the class of its kernel view
_HOOKS: dict[type, CellHooks] = {}


def register_cell(view_class: type, start, move, control) -> None:
    """Make the compiled hooks (numba functions) of the cells whose kernel view is a
    ``view_class`` the ones that :func:`start_cell`, :func:`move_cell` and :func:`control_cell`
    call on it. They are inlined where they are called: a call that passes the grains and the
    cell every step costs a few percent of a small run's step."""
    _HOOKS[view_class] = CellHooks(start, move, control)


def _hooks(cell) -> CellHooks | None:
    view_class = getattr(cell, "instance_class", None)
    return None if view_class is None else _HOOKS.get(view_class)


def start_cell(cell, rules, control, reading):
    """The :class:`Reading` at the start of a chunk of steps, from the cell and the run's last
    ``reading``.

    Compiled code only, as :func:`move_cell` and :func:`control_cell`: numba replaces the call
    by the hook registered for the class of ``cell`` (:func:`register_cell`)."""
    raise TypeError("the cell hooks run inside compiled code")


def move_cell(cell, grains, rules, step):
    """The cell's motion before step ``step`` of the run (the grains it moves put where it
    holds them for t+dt); returns (status, where): :data:`STEPPED`, or a status of the cell's own
    when it cannot go on."""
    raise TypeError("the cell hooks run inside compiled code")


def control_cell(cell, grains, pairs, law, rules, control, reading, check, touched):
    """After a step: the cell's measurement and the control's decision on it (:func:`hand_over`,
    the phase, the boundary's next speed), the kinetic energy per grain at an energy check
    (``check``); returns the new :class:`Reading`. ``touched``: a scratch bool array, one entry
    per grain."""
    raise TypeError("the cell hooks run inside compiled code")


def _dispatch(stub, hook: str) -> None:
    """Have numba replace calls of ``stub`` by the hook of that name registered for the class
    of their ``cell`` argument, inlined."""

    @functools.wraps(stub)  # (numba checks the typing function's signature against the hook's)
    def typing(cell, *args):
        hooks = _hooks(cell)
        return None if hooks is None else getattr(hooks, hook).py_func

    overload(stub, inline="always")(typing)


for _stub, _hook in ((start_cell, "start"), (move_cell, "move"), (control_cell, "control")):
    _dispatch(_stub, _hook)
