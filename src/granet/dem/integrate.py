"""Time integration: velocity Verlet for discs, and :func:`advance`, the engine's public step.

:func:`verlet_step` is the one compiled step of the engine: :func:`advance` is a loop of it, and
so is the packing protocol (:mod:`granet.dem.protocol`), which moves its cell (walls of fixed
grains, or a periodic box) before each step and runs the cell's control after it.

The integrator is that of LAMMPS ``fix nve/sphere`` (with the ``disc`` inertia), in its order, so
that a step-by-step comparison can agree to round-off:

1. half kick  v ← v + (dt/2) F/m,  ω ← ω + (dt/2) T/I   (moving grains)
2. drift      x ← x + dt v
3. forces     F, T from the positions x(t+dt) and the half-step velocities v(t+dt/2)
4. half kick  v ← v + (dt/2) F/m,  ω ← ω + (dt/2) T/I

Before the first step the forces are evaluated once without touching the tangential history
(LAMMPS' ``setup``). The energy error of the scheme is O(dt²) (tests/dem/test_integrate.py
measures the order). The force law lives in :mod:`granet.dem.law`; this module only calls it.
Steps 4 and 1 of consecutive steps are fused into one pass (the same bits) wherever the
velocities are not read in between.

Stability: the run is refused before it starts when dt > stability_fraction · min(2/ω_max,
2/c_max), with ω_max the highest contact frequency of two moving grains (velocity Verlet
diverges for ω dt > 2) and c_max the fastest dashpot rate (an explicit dashpot diverges for
c dt > 2), both given by the contact law (``ContactLaw.stability_rates``; Hooke: ω_max =
√(2 k_n / m_min), two of the lightest grains); several contacts per grain lower the bound, hence
the fraction, 0.3 by default (measured: the protocol still relaxes at 2e-4 τ, heats up and never
settles at 3e-4 τ, with the paper's damping). During a run, a non-finite position or velocity, or an
overlap larger than the smaller radius of a pair, stops it with an error naming the step and
the grain(s).
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import NamedTuple

import numpy as np
from numba import njit

from granet.dem.geometry import minimum_image
from granet.dem.law import ContactLaw, listed_contact_forces, pair_reduced_masses
from granet.dem.neighbours import (
    BOX_BUILT_X,
    BOX_BUILT_Y,
    BOX_LENGTH_X,
    BOX_LENGTH_Y,
    BOX_REACH,
    box_array,
    box_bounds,
    build_pairs,
    build_periodic_pairs,
    carry_history,
    first_nonfinite,
    history_rows,
    spatial_order,
    wrap_positions,
)
from granet.dem.state import State, disc_radius

# Status codes of the compiled kernels (module-level ints: numba reads them as compile-time
# constants). The protocol adds its own after these (granet.dem.cell.JAMMED, STALLED).
#: the step, or the chunk of steps, went through
STEPPED = 0
#: a grain (``where``) has a non-finite position or velocity
NONFINITE_GRAIN = 1
#: a listed pair (``where``) overlaps by more than the smaller of its radii
OVERLAP_BLOW_UP = 2


class SimulationError(RuntimeError):
    """A run that cannot go on or cannot start: unstable time step, blow-up, impossible setup.

    ``details`` (a dict, possibly empty) holds the grains' state when the run stopped.
    """

    def __init__(self, message: str, details: dict | None = None):
        super().__init__(message)
        self.details = details or {}


@dataclass
class Contacts:
    """Every touching pair at the end of a run (overlap > 0), sorted by (i, j), i < j.

    Attributes
    ----------
    i, j : (c,) int64 grain indices.
    normal_force : (c,) F_n, spring and dashpot [m g] (> 0 repulsive; ≥ 0 with limit_damping).
    tangential_force : (c,) F_t·t, F_t the tangential force on grain i, t = (−n_y, n_x),
        n = (x_i − x_j)/|x_i − x_j| [m g].
    overlap : (c,) δ = r_i + r_j − |x_i − x_j| [d].
    normal : (c, 2) the unit vector n.
    grain_force : (n, 2) total contact force on each grain at the last evaluation [m g].
    grain_torque : (n,) total contact torque on each grain [m g d].
    """

    i: np.ndarray
    j: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    overlap: np.ndarray
    normal: np.ndarray
    grain_force: np.ndarray
    grain_torque: np.ndarray

    def __len__(self) -> int:
        return int(self.i.shape[0])


class Grains(NamedTuple):
    """The grains as the compiled step reads them: arrays shared with the caller, changed in
    place by the step.

    Attributes
    ----------
    position, velocity : (n, 2) [d], [d/τ].
    omega, radius, mass : (n,) [1/τ], [d], [m].
    fixed : (n,) bool, grains that do not integrate their motion (walls, held grains).
    moving : (k,) int64 indices of the grains that do.
    velocity_kick, omega_kick : (n,) (dt/2)/m and (dt/2)/I.
    force, torque : (n, 2), (n,) the contact forces and torques of the last evaluation.
    reference : (n, 2) the centres at the last Verlet-list build.
    """

    position: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    fixed: np.ndarray
    moving: np.ndarray
    velocity_kick: np.ndarray
    omega_kick: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    reference: np.ndarray


class VerletList(NamedTuple):
    """A Verlet list (granet.dem.neighbours) with the per-pair arrays the step fills; a list
    build makes a new one, so a kernel returns the list it ends with.

    Attributes
    ----------
    pair_i, pair_j, row_start, n_pairs : the pairs (arrays may be longer than n_pairs).
    history : (size, 2) the tangential springs of the pairs.
    normal_force, tangential_force : (size,) the pair forces of the last evaluation that stored
        them (the signed F_n and F_t·t).
    pair_mass : the per-pair reduced masses (:func:`listed_pair_masses`).
    """

    pair_i: np.ndarray
    pair_j: np.ndarray
    row_start: np.ndarray
    n_pairs: int
    history: np.ndarray
    normal_force: np.ndarray
    tangential_force: np.ndarray
    pair_mass: np.ndarray


def kernel_grains(state: State, moving: np.ndarray, time_step: float) -> Grains:
    """The :class:`Grains` of ``state``, sharing its arrays (the step changes them), with zero
    forces and the present centres as the list reference."""
    return Grains(
        state.position, state.velocity, state.omega, state.radius, state.mass, state.fixed,
        moving, 0.5 * time_step / state.mass, 0.5 * time_step / state.inertia,
        np.zeros((state.n, 2)), np.zeros(state.n), state.position.copy(),
    )  # fmt: skip


def _radii(mass: np.ndarray, radius: np.ndarray | None) -> np.ndarray:
    # grains given by their masses alone are discs of granet's density (state.disc_mass)
    return disc_radius(mass) if radius is None else np.asarray(radius, dtype=np.float64)


def stability_rates(
    law: ContactLaw, mass: np.ndarray, radius: np.ndarray | None = None
) -> tuple[float, float]:
    """(ω_max, c_max): the fastest oscillation and the fastest damping of one contact between
    moving grains of masses ``mass`` and radii ``radius`` [1/τ], as the contact law gives them
    (:meth:`granet.dem.law.ContactLaw.stability_rates`). ``radius`` None: discs of granet's
    density (mass 1 for diameter 1)."""
    return law.stability_rates(np.asarray(mass, dtype=np.float64), _radii(mass, radius))


def stability_limit(
    law: ContactLaw,
    mass: np.ndarray,
    stability_fraction: float = 0.3,
    *,
    radius: np.ndarray | None = None,
) -> float:
    """The largest accepted time step: stability_fraction · min(2/ω_max, 2/c_max).

    Velocity Verlet diverges for ω dt > 2 and an explicit dashpot for c dt > 2 (see
    :func:`stability_rates`); several contacts per grain add up, hence the fraction. ``mass``
    (and ``radius``) are those of the moving grains (an empty array gives +inf).
    """
    if mass.size == 0:
        return float("inf")
    omega_max, rate = stability_rates(law, mass, radius)
    bound = 2.0 / omega_max if rate == 0 else min(2.0 / omega_max, 2.0 / rate)
    return float(stability_fraction * bound)


def check_time_step(
    law: ContactLaw,
    mass: np.ndarray,
    time_step: float,
    stability_fraction: float = 0.3,
    *,
    radius: np.ndarray | None = None,
) -> None:
    """Raise :class:`SimulationError` when ``time_step`` is above :func:`stability_limit`."""
    if not (np.isfinite(time_step) and time_step > 0):
        raise SimulationError(f"time step must be finite and > 0, got {time_step!r}")
    limit = stability_limit(law, mass, stability_fraction, radius=radius)
    if time_step > limit:
        rates = law.stability_text(np.asarray(mass, dtype=np.float64), _radii(mass, radius))
        raise SimulationError(
            f"time step {time_step:g} is above the stability limit {limit:.4g} "
            f"(= {stability_fraction:g} x min(2/omega_max, 2/c_max), {rates}); "
            f"use time_step <= {limit:.4g}"
        )


@njit(cache=True)
def half_kick(velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate):
    """v += velocity_kick · F and (if rotate) ω += omega_kick · T for the grains in ``moving``,
    velocity_kick = (dt/2)/m, omega_kick = (dt/2)/I."""
    for k in range(moving.shape[0]):
        i = np.uint64(moving[k])  # unsigned: no negative-index wraparound code
        velocity[i, 0] += velocity_kick[i] * force[i, 0]
        velocity[i, 1] += velocity_kick[i] * force[i, 1]
        if rotate:
            omega[i] += omega_kick[i] * torque[i]


@njit(cache=True)
def kick_drift(
    position, velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate,
    time_step, reference, half_skin,
):  # fmt: skip
    """Steps 1 and 2 in one pass over the moving grains: half kick, drift, and the Verlet-list
    check. Returns True when one of them moved more than half_skin since ``reference`` (or holds
    a non-finite position, which also expires the list)."""
    limit = half_skin * half_skin
    expired = False
    for k in range(moving.shape[0]):
        i = np.uint64(moving[k])  # unsigned: no negative-index wraparound code
        vx = velocity[i, 0] + velocity_kick[i] * force[i, 0]
        vy = velocity[i, 1] + velocity_kick[i] * force[i, 1]
        velocity[i, 0] = vx
        velocity[i, 1] = vy
        if rotate:
            omega[i] += omega_kick[i] * torque[i]
        x = position[i, 0] + time_step * vx
        y = position[i, 1] + time_step * vy
        position[i, 0] = x
        position[i, 1] = y
        dx = x - reference[i, 0]
        dy = y - reference[i, 1]
        if not (dx * dx + dy * dy <= limit):
            expired = True
    return expired


@njit(cache=True)
def kick_kick_drift(
    position, velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate,
    time_step, reference, half_skin,
):  # fmt: skip
    """Step 4 of one step and steps 1 and 2 of the next in one pass over the moving grains:
    two half kicks with the same F (v ← (v + kF) + kF, the same bits as :func:`half_kick` then
    :func:`kick_drift`), the drift and the Verlet-list check; returns what kick_drift returns."""
    limit = half_skin * half_skin
    expired = False
    for k in range(moving.shape[0]):
        i = np.uint64(moving[k])  # unsigned: no negative-index wraparound code
        kick_x = velocity_kick[i] * force[i, 0]
        kick_y = velocity_kick[i] * force[i, 1]
        vx = (velocity[i, 0] + kick_x) + kick_x
        vy = (velocity[i, 1] + kick_y) + kick_y
        velocity[i, 0] = vx
        velocity[i, 1] = vy
        if rotate:
            turn = omega_kick[i] * torque[i]
            omega[i] = (omega[i] + turn) + turn
        x = position[i, 0] + time_step * vx
        y = position[i, 1] + time_step * vy
        position[i, 0] = x
        position[i, 1] = y
        dx = x - reference[i, 0]
        dy = y - reference[i, 1]
        if not (dx * dx + dy * dy <= limit):
            expired = True
    return expired


@njit(cache=True)
def opening_pass(
    deferred, position, velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate,
    time_step, reference, half_skin,
):  # fmt: skip
    """The opening pass of a step: :func:`kick_kick_drift` when the previous step's closing half
    kick was deferred into it, else :func:`kick_drift`; returns whether the list expired."""
    if deferred:
        return kick_kick_drift(
            position, velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate,
            time_step, reference, half_skin,
        )  # fmt: skip
    return kick_drift(
        position, velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate,
        time_step, reference, half_skin,
    )  # fmt: skip


@njit(cache=True)
def listed_pair_masses(mass, pair_i, pair_j, n_pairs, reduced_mass):
    """The per-pair reduced masses that :func:`listed_contact_forces` reads (empty unless the law
    damps with the reduced mass: its kernel parameters' ``reduced_mass``)."""
    out = np.empty(pair_i.shape[0] if reduced_mass else 0)
    if reduced_mass:
        pair_reduced_masses(mass, pair_i, pair_j, n_pairs, out)
    return out


@njit(cache=True)
def refresh_pairs(grains, pairs, skin, reduced_mass, box):
    """Rebuild the Verlet list around the present positions (which become the reference) and
    carry the tangential history over by pair identity. In a periodic cell (``box`` not None)
    the centres are first wrapped into the box.

    Returns the new :class:`VerletList`.
    """
    position = grains.position
    if box is None:
        new_i, new_j, new_start, new_n = build_pairs(
            position, grains.radius, grains.fixed, skin, pairs.n_pairs + 16
        )
    else:
        wrap_positions(position, box)
        new_i, new_j, new_start, new_n = build_periodic_pairs(
            position, grains.radius, grains.fixed, skin, pairs.n_pairs + 16, box
        )
    new_history = np.zeros((new_i.shape[0], 2))
    carry_history(pairs.row_start, pairs.pair_j, pairs.history, new_start, new_j, new_history)
    grains.reference[:] = position
    size = new_i.shape[0]
    pair_mass = listed_pair_masses(grains.mass, new_i, new_j, new_n, reduced_mass)
    return VerletList(
        new_i, new_j, new_start, new_n, new_history, np.zeros(size), np.zeros(size), pair_mass
    )


@njit(cache=True)
def setup_forces(grains, pairs, law, time_step, box):
    """The force evaluation before a run's first step (LAMMPS' ``setup``): forces, torques and
    pair forces from the present positions and velocities, the tangential history untouched.

    Returns the status: :data:`STEPPED`, or :data:`OVERLAP_BLOW_UP` with the pair as second
    value (else −1)."""
    # the flags as constants at the call: the law's kernel is compiled without the dead branches
    bad = listed_contact_forces(
        grains.position, grains.velocity, grains.omega, grains.radius, grains.mass,
        pairs.pair_i, pairs.pair_j, pairs.n_pairs, pairs.history, pairs.normal_force,
        pairs.tangential_force, law, time_step, False, True, grains.force, grains.torque,
        pairs.pair_mass, law.reduced_mass, box,
    )  # fmt: skip
    if bad >= 0:
        return OVERLAP_BLOW_UP, bad
    return STEPPED, -1


@njit(cache=True)
def half_skin_left(skin, box):
    """(half the skin that the grains may still move, squeezed): skin/2, less in a periodic
    ``box`` compressed since the last list build (the compression uses up part of the skin;
    squeezed: none is left, the list must be rebuilt). With ``box`` None numba compiles it
    without the box."""
    half_skin = 0.5 * skin
    squeezed = False
    if box is not None:
        shrink = min(box[BOX_LENGTH_X] / box[BOX_BUILT_X], box[BOX_LENGTH_Y] / box[BOX_BUILT_Y])
        if shrink < 1.0:
            half_skin = 0.5 * (skin - (1.0 - shrink) * box[BOX_REACH])
            if half_skin <= 0.0:
                half_skin = 0.0
                squeezed = True
    return half_skin, squeezed


# inlined into the kernels that loop over it: a call per step that passes the grains and the
# pair list costs a few percent of a small run's step
@njit(cache=True, inline="always")
def verlet_step(deferred, close, grains, pairs, law, time_step, skin, driven, box):
    """One velocity-Verlet step of every grain: the one step of :func:`advance` and of the
    packing protocol (:mod:`granet.dem.protocol`).

    1. Opening pass over the moving grains (:func:`opening_pass`): the half kick with the
       forces of the previous step (twice when ``deferred``: the previous step's closing half
       kick was left to this one) and the drift x ← x + dt v.
    2. Prescribed motion: the fixed grains ``driven`` (the walls of the protocol; none for
       :func:`advance`, whose fixed grains never move) are where the caller put them for
       t+dt, with their velocities: the caller moves them before the call (the opening pass
       touches only the moving grains, so before or after it is the same).
    3. Verlet list: when a moving or driven grain moved more than skin/2 since ``reference``,
       the list is rebuilt (:func:`refresh_pairs`) after a check for non-finite grains.
       In a periodic cell (``box``, a box array; None: no periodic cell, and numba compiles
       the step without any of this) the list is rebuilt in the wrapping cell grid, the
       centres wrapped into the box, and the forces use minimum images. The caller may have
       deformed the box affinely since the last build (the protocol's compression, centres and
       ``reference`` scaled with the box): a compression by s < 1 brings listed-distance pairs
       closer by up to (1 − s)·reach (reach = 2 r_max + skin), which is taken from the skin,
       so the list expires when a grain moved more than (skin − (1 − s)·reach)/2 from its
       scaled reference.
    4. Forces and torques of the contact law from x(t+dt) and v(t+dt/2)
       (:func:`granet.dem.law.listed_contact_forces`: the integrator knows nothing else of it).
    5. With ``close``, the closing half kick v ← v + (dt/2) F/m and the per-pair forces are
       stored (the state is then complete at t+dt); otherwise the closing kick is deferred to
       the next step's opening pass, the same bits (:func:`kick_kick_drift`).

    ``grains`` (:class:`Grains`) and ``pairs`` (:class:`VerletList`) as the caller holds them.
    Returns (status, where, pairs): status :data:`STEPPED`, :data:`NONFINITE_GRAIN` (grain
    ``where``) or :data:`OVERLAP_BLOW_UP` (listed pair ``where``), and the (possibly rebuilt)
    pair list.
    """
    position = grains.position
    velocity = grains.velocity
    omega = grains.omega
    force = grains.force
    torque = grains.torque
    velocity_kick = grains.velocity_kick
    omega_kick = grains.omega_kick
    moving = grains.moving
    reference = grains.reference
    rotate = law.tangential
    reduced_mass = law.reduced_mass
    half_skin, squeezed = half_skin_left(skin, box)
    expired = opening_pass(
        deferred, position, velocity, omega, force, torque, velocity_kick, omega_kick, moving,
        rotate, time_step, reference, half_skin,
    )  # fmt: skip
    if squeezed:
        expired = True
    limit = half_skin * half_skin
    for k in range(driven.shape[0]):
        i = np.uint64(driven[k])  # unsigned: no negative-index wraparound code
        dx = position[i, 0] - reference[i, 0]
        dy = position[i, 1] - reference[i, 1]
        if not (dx * dx + dy * dy <= limit):
            expired = True
    if expired:
        grain = first_nonfinite(position, velocity)
        if grain >= 0:
            return NONFINITE_GRAIN, grain, pairs
        pairs = refresh_pairs(grains, pairs, skin, reduced_mass, box)
    bad = listed_contact_forces(
        position, velocity, omega, grains.radius, grains.mass, pairs.pair_i, pairs.pair_j,
        pairs.n_pairs, pairs.history, pairs.normal_force, pairs.tangential_force, law,
        time_step, True, close, force, torque, pairs.pair_mass, reduced_mass, box,
    )  # fmt: skip
    status = STEPPED
    if bad >= 0:
        status = OVERLAP_BLOW_UP
    elif close:
        half_kick(velocity, omega, force, torque, velocity_kick, omega_kick, moving, rotate)
    return status, bad, pairs


@njit(cache=True)
def _advance_kernel(grains, pairs, law, time_step, skin, steps, box):
    # fixed grains never move here: nothing is driven
    driven = np.zeros(0, np.int64)
    done = 0
    status, where = setup_forces(grains, pairs, law, time_step, box)
    if status == STEPPED:
        for step in range(1, steps + 1):
            # every closing half kick but the last is fused into the next step's opening pass
            status, where, pairs = verlet_step(
                step > 1, step == steps, grains, pairs, law, time_step, skin, driven, box
            )
            done = step
            if status != STEPPED:
                break
        if status == STEPPED:
            grain = first_nonfinite(grains.position, grains.velocity)
            if grain >= 0:
                status = NONFINITE_GRAIN
                where = grain
    return status, where, done, pairs


def raise_blow_up(
    status, where, step, grains, pairs, grain_ids=None,
    hint="time step too large, or an initial state with overlapping grains?", details=None,
    box=None,
):  # fmt: skip
    """Raise the :class:`SimulationError` of a blown-up run (kernel status
    :data:`NONFINITE_GRAIN`: grain ``where`` is not finite; :data:`OVERLAP_BLOW_UP`: listed pair
    ``where`` overlaps by more than the smaller radius).

    ``grain_ids`` maps kernel indices to the caller's grain numbers (None: the same); ``hint`` ends
    the overlap message; ``details`` goes to the error; ``box`` the box array of a periodic cell
    (minimum-image distance in the message).
    """

    def grain(k):
        return int(k if grain_ids is None else grain_ids[k])

    if status == NONFINITE_GRAIN:
        raise SimulationError(
            f"blow-up at step {step}: grain {grain(where)} has a non-finite position or velocity "
            "(time step too large for the contact stiffness?)",
            details,
        )
    radius = grains.radius
    i, j = int(pairs.pair_i[where]), int(pairs.pair_j[where])
    delta = grains.position[i] - grains.position[j]
    if box is not None:
        delta = minimum_image(delta, box_bounds(box))
    overlap = radius[i] + radius[j] - float(np.hypot(*delta))
    raise SimulationError(
        f"blow-up at step {step}: grains {grain(i)} and {grain(j)} overlap by {overlap:.4g} d, "
        f"more than the smaller radius {min(radius[i], radius[j]):.4g} d ({hint})",
        details,
    )


def check_box_side(box: np.ndarray, reach: float) -> None:
    """Raise ValueError unless both sides of the periodic ``box`` (a box array) exceed twice the
    largest listed centre distance ``reach`` = 2 r_max + skin: below that a pair could be listed
    through two images, and the minimum image would be ambiguous."""
    shortest = float(min(box[BOX_LENGTH_X], box[BOX_LENGTH_Y]))
    if not shortest > 2.0 * reach:
        raise ValueError(
            f"periodic box side {shortest:.6g} d is not longer than twice the neighbour reach "
            f"2 r_max + skin = {reach:.6g} d: the minimum image of a pair would be ambiguous "
            "(use a larger box or more grains)"
        )


def permuted(state: State, order: np.ndarray) -> State:
    """The state with grains reordered: new grain k is old grain order[k]; history remapped."""
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    return State(
        state.position[order],
        state.velocity[order],
        state.omega[order],
        state.radius[order],
        state.mass[order],
        state.inertia[order],
        state.fixed[order],
        inverse[state.history_i],
        inverse[state.history_j],
        state.history,
    )


def pairs_with_history(state: State, skin: float, box: np.ndarray | None = None):
    """Initial Verlet list of ``state`` with its tangential history loaded by pair identity.

    ``box``: the box array of a periodic cell (the state's positions must lie in the box:
    :func:`granet.dem.neighbours.wrap_positions`), or None.

    Returns (pair_i, pair_j, row_start, n_pairs, history).
    """
    if box is None:
        pair_i, pair_j, row_start, n_pairs = build_pairs(
            state.position, state.radius, state.fixed, float(skin), 8 * state.n
        )
    else:
        pair_i, pair_j, row_start, n_pairs = build_periodic_pairs(
            state.position, state.radius, state.fixed, float(skin), 8 * state.n, box
        )
    history = np.zeros((pair_i.shape[0], 2))
    if state.history_i.size:
        old_start, old_j, old_history = history_rows(
            state.n, state.history_i, state.history_j, state.history
        )
        carry_history(old_start, old_j, old_history, row_start, pair_j, history)
    return pair_i, pair_j, row_start, n_pairs, history


def verlet_list(state: State, skin: float, reduced_mass: bool, box=None) -> VerletList:
    """The initial :class:`VerletList` of ``state`` (:func:`pairs_with_history`), pair forces
    zero, with the reduced masses when the law reads them (``reduced_mass``)."""
    pair_i, pair_j, row_start, n_pairs, history = pairs_with_history(state, skin, box)
    size = pair_i.shape[0]
    return VerletList(
        pair_i, pair_j, row_start, n_pairs, history, np.zeros(size), np.zeros(size),
        listed_pair_masses(state.mass, pair_i, pair_j, n_pairs, reduced_mass),
    )  # fmt: skip


def contacts_from_pairs(grains: Grains, pairs: VerletList, grain_ids, box=None) -> Contacts:
    """The touching pairs of a pair list, in original grain numbering (``grain_ids``); ``box``:
    the box array of a periodic cell (minimum-image overlaps and normals), or None."""
    position, radius, n_pairs = grains.position, grains.radius, pairs.n_pairs
    pi = pairs.pair_i[:n_pairs]
    pj = pairs.pair_j[:n_pairs]
    delta = position[pi] - position[pj]
    if box is not None:
        delta = minimum_image(delta, box_bounds(box))
    distance = np.hypot(delta[:, 0], delta[:, 1])
    overlap = radius[pi] + radius[pj] - distance
    touching = overlap > 0
    gi = grain_ids[pi[touching]]
    gj = grain_ids[pj[touching]]
    normal = delta[touching] / distance[touching, None]
    swap = gi > gj
    normal[swap] *= -1.0  # n points from the second grain to the first; F_t·t is unchanged
    ci = np.where(swap, gj, gi)
    cj = np.where(swap, gi, gj)
    order = np.lexsort((cj, ci))
    n = position.shape[0]
    grain_force = np.empty((n, 2))
    grain_torque = np.empty(n)
    grain_force[grain_ids] = grains.force
    grain_torque[grain_ids] = grains.torque
    return Contacts(
        i=ci[order].astype(np.int64),
        j=cj[order].astype(np.int64),
        normal_force=pairs.normal_force[:n_pairs][touching][order],
        tangential_force=pairs.tangential_force[:n_pairs][touching][order],
        overlap=overlap[touching][order],
        normal=np.ascontiguousarray(normal[order]),
        grain_force=grain_force,
        grain_torque=grain_torque,
    )


def history_of_pairs(pairs: VerletList, grain_ids):
    """The nonzero tangential springs of a pair list as (history_i, history_j, history), in
    the grain numbering ``grain_ids``."""
    pair_i, pair_j, n_pairs, history = pairs.pair_i, pairs.pair_j, pairs.n_pairs, pairs.history
    keep = np.any(history[:n_pairs] != 0.0, axis=1)
    hi = grain_ids[pair_i[:n_pairs][keep]]
    hj = grain_ids[pair_j[:n_pairs][keep]]
    xi = history[:n_pairs][keep]
    swap = hi > hj
    xi = np.where(swap[:, None], -xi, xi)
    hi, hj = np.where(swap, hj, hi), np.where(swap, hi, hj)
    order = np.lexsort((hj, hi))
    return hi[order], hj[order], np.ascontiguousarray(xi[order])


def advance(
    state: State,
    law: ContactLaw,
    steps: int,
    time_step: float = 1.0e-4,
    *,
    neighbour_skin: float = 0.2,
    stability_fraction: float = 0.3,
    box=None,
) -> tuple[State, Contacts]:
    """Advance ``state`` by ``steps`` velocity-Verlet steps of ``time_step`` under ``law``.

    Parameters
    ----------
    state : positions, velocities, angular velocities, radii, masses, inertias, fixed mask and
        tangential history (:class:`granet.dem.state.State`); not modified.
    law : :class:`granet.dem.law.ContactLaw`.
    steps : number of steps (≥ 0); all of them run inside one compiled loop.
    time_step : dt [τ]; refused when above :func:`stability_limit`.
    neighbour_skin : Verlet skin [d] (rebuild when a grain moved more than skin/2).
    stability_fraction : see :func:`stability_limit`.
    box : None, or the bounds (xlo, xhi, ylo, yhi) [d] of a cell periodic in x and y (the
        ``periodic_box`` of granet.io): minimum-image contacts, the cell grid wraps around, the
        centres are wrapped into the box (at the start, at each list build and at the end).
        Each side must exceed 2 (2 r_max + skin), so that a pair has one image in the list.

    Returns
    -------
    (new_state, contacts): the state after the steps (fixed grains unmoved, their velocity and
    angular velocity zero) and the :class:`Contacts` of the last force evaluation. With
    ``steps = 0`` the contacts are those of the set-up evaluation. In a periodic cell a contact's
    ``normal`` and ``overlap`` are those of the minimum image.

    Notes
    -----
    Fixed grains are held still: they feel forces but neither move nor turn; their velocities are
    taken as zero. The step is velocity Verlet in LAMMPS ``fix nve/sphere`` order (module
    docstring); the first force evaluation leaves the tangential history untouched, as LAMMPS'
    run set-up. Within a call the grains are reordered along a cell grid for memory locality; the
    returned state has the original order. Deterministic: same input, bit-identical output.

    Raises
    ------
    SimulationError : time step above the stability limit; a blow-up (non-finite values, or an
        overlap above the smaller radius), naming the step and the grain(s).
    ValueError : bad steps, skin or box (naming it).
    """
    steps = int(steps)
    if steps < 0:
        raise ValueError(f"steps must be >= 0, got {steps}")
    if not (np.isfinite(neighbour_skin) and neighbour_skin > 0):
        raise ValueError(f"neighbour_skin must be > 0, got {neighbour_skin!r}")
    moving_mask = ~state.fixed
    check_time_step(
        law, state.mass[moving_mask], time_step, stability_fraction,
        radius=state.radius[moving_mask],
    )  # fmt: skip
    reach = 2.0 * float(np.max(state.radius, initial=0.5)) + neighbour_skin
    periodic = None
    if box is not None:
        periodic = box_array(box)
        check_box_side(periodic, reach)
        state = state.copy()
        wrap_positions(state.position, periodic)
    order = spatial_order(state.position, reach)
    work = permuted(state, order)
    work.velocity[work.fixed] = 0.0
    work.omega[work.fixed] = 0.0
    moving = np.flatnonzero(~work.fixed).astype(np.int64)
    grains = kernel_grains(work, moving, time_step)
    law_parameters = law.kernel_parameters()
    pairs = verlet_list(work, neighbour_skin, law_parameters.reduced_mass, periodic)
    status, where, done, pairs = _advance_kernel(
        grains, pairs, law_parameters, float(time_step), float(neighbour_skin), steps, periodic
    )
    if status != STEPPED:
        raise_blow_up(status, where, done, grains, pairs, order, box=periodic)
    if periodic is not None:
        wrap_positions(work.position, periodic)
    contacts = contacts_from_pairs(grains, pairs, order, periodic)
    hi, hj, xi = history_of_pairs(pairs, order)
    inverse = np.empty_like(order)
    inverse[order] = np.arange(order.size)
    new_state = State(
        work.position[inverse],
        work.velocity[inverse],
        work.omega[inverse],
        state.radius.copy(),
        state.mass.copy(),
        state.inertia.copy(),
        state.fixed.copy(),
        hi,
        hj,
        xi,
    )
    return new_state, contacts
