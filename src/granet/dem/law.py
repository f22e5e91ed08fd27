"""The contact law between two discs and its numba pair-force kernel.

Normal force (linear spring–dashpot), for an overlap δ = r_i + r_j − |x_i − x_j| > 0 and the unit
normal n = (x_i − x_j)/|x_i − x_j|::

    F_n = k_n δ − c γ_n (v_i − v_j)·n,
    c = 1 (absolute)  or  c = m_eff = m_i m_j/(m_i + m_j) (reduced_mass)

``absolute`` is the paper's convention (γ in m √(g/d), a damping force γ v); ``reduced_mass`` is the
one of LAMMPS ``pair gran/hooke/history`` (γ in 1/τ), so the two codes can be compared exactly.

An unloading dashpot may make F_n negative (attractive) while the grains separate. LAMMPS lets it
(its default); with ``limit_damping=True`` (granet's default, LAMMPS' ``limit_damping`` keyword)
F_n is clipped at 0: a contact pushes or does nothing, and no artificial cohesion appears.

Tangential force (Cundall–Strack): a spring on the tangential displacement ξ accumulated while the
contact lasts, plus a dashpot on the tangential velocity of the contact point v_t::

    ξ ← ξ + v_t dt,   ξ ← ξ − (ξ·n) n          (kept in the contact plane as the contact turns)
    F_t = −k_s ξ − c γ_s v_t,   |F_t| ≤ μ |F_n|

with v_t = (v_i − v_j)_t + (r_i ω_i + r_j ω_j) (n_y, −n_x). When |F_t| > μ|F_n| the force is
scaled to μ|F_n| and the spring is reset to the displacement that gives exactly that force,
ξ = (μ|F_n|/|F_t|)(ξ + c γ_s v_t/k_s) − c γ_s v_t/k_s. The history is zeroed when the contact
opens. Torques: τ_i = −r_i (n × F_t), τ_j = −r_j (n × F_t) (the same sign on both discs).
This is, operation by operation, the force of LAMMPS gran/hooke/history (Silbert et al.,
Phys. Rev. E 64, 051302 (2001)), so that the two agree to round-off step by step.

In a periodic cell (a box array, granet.dem.neighbours.box_array) x_i − x_j is the minimum-image
separation: the branch vector of the normal, the overlap, the tangential velocity and the
history projection.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from granet.dem.neighbours import BOX_LENGTH_X, BOX_LENGTH_Y, minimum_image_shift
from granet.dem.parameters import DAMPING_CONVENTIONS, SimulationParameters

#: the paper's parameters (SimulationParameters defaults): the one source of the law's defaults
_PAPER = SimulationParameters()


@dataclass(frozen=True)
class ContactLaw:
    """Parameters of the contact force between two discs (units of granet.dem.parameters).

    Attributes
    ----------
    normal_stiffness : k_n [m g / d].
    tangential_stiffness : k_s [m g / d] (> 0 when friction > 0).
    normal_damping : γ_n (m √(g/d) for absolute, 1/τ for reduced_mass).
    tangential_damping : γ_s, same units as γ_n.
    friction : Coulomb coefficient μ ≥ 0.
    damping : ``"absolute"`` or ``"reduced_mass"``.
    limit_damping : clip the total normal force at 0 (no attractive dashpot).
    frictionless_reduction : with μ = 0, skip the tangential history and rotation entirely
        (identical result: the capped tangential force is exactly 0).
    """

    normal_stiffness: float = _PAPER.normal_stiffness
    # k_s = 2/7 k_n (the paper) rounded as (2 k_n)/7, one ulp above k_n * the double 2/7 that
    # from_parameters gives; kept so that results built on ContactLaw() stay bit-identical
    tangential_stiffness: float = _PAPER.normal_stiffness * 2.0 / 7.0
    normal_damping: float = _PAPER.normal_damping
    tangential_damping: float = _PAPER.tangential_damping
    friction: float = _PAPER.friction
    damping: str = _PAPER.damping
    limit_damping: bool = _PAPER.limit_damping
    frictionless_reduction: bool = _PAPER.frictionless_reduction

    def __post_init__(self) -> None:
        if self.damping not in DAMPING_CONVENTIONS:
            raise ValueError(
                f"ContactLaw.damping must be one of {' | '.join(DAMPING_CONVENTIONS)}, "
                f"got {self.damping!r}"
            )
        for name in ("normal_stiffness", "tangential_stiffness"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(f"ContactLaw.{name} must be finite and > 0, got {value!r}")
        for name in ("normal_damping", "tangential_damping", "friction"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(f"ContactLaw.{name} must be finite and >= 0, got {value!r}")

    @classmethod
    def from_parameters(cls, params: SimulationParameters) -> ContactLaw:
        """The contact law of a set of simulation parameters."""
        return cls(
            normal_stiffness=params.normal_stiffness,
            tangential_stiffness=params.normal_stiffness * params.tangential_stiffness_ratio,
            normal_damping=params.normal_damping,
            tangential_damping=params.tangential_damping,
            friction=params.friction,
            damping=params.damping,
            limit_damping=params.limit_damping,
            frictionless_reduction=params.frictionless_reduction,
        )

    @property
    def tangential(self) -> bool:
        """Whether the tangential force, its history and the rotation are computed."""
        return not (self.friction == 0.0 and self.frictionless_reduction)

    def coefficients(self) -> np.ndarray:
        """The law as the float64 vector the kernel reads:
        (k_n, k_s, γ_n, γ_s, μ, reduced_mass, limit_damping, tangential)."""
        return np.array(
            [
                self.normal_stiffness,
                self.tangential_stiffness,
                self.normal_damping,
                self.tangential_damping,
                self.friction,
                1.0 if self.damping == "reduced_mass" else 0.0,
                1.0 if self.limit_damping else 0.0,
                1.0 if self.tangential else 0.0,
            ]
        )


@njit(cache=True)
def pair_reduced_masses(mass, pair_i, pair_j, n_pairs, out):
    """m_eff = m_i m_j/(m_i + m_j) of the first n_pairs listed pairs, written into ``out``.

    Filled once per list build, so that the pair kernel reads one contiguous value per pair in
    place of two gathers and a division at every step (the same expression: the same bits).
    """
    for p in range(n_pairs):
        mass_i = mass[pair_i[p]]
        mass_j = mass[pair_j[p]]
        out[p] = mass_i * mass_j / (mass_i + mass_j)


@njit(cache=True)
def contact_forces(
    position,
    velocity,
    omega,
    radius,
    mass,
    pair_i,
    pair_j,
    n_pairs,
    history,
    pair_normal_force,
    pair_tangential_force,
    coefficients,
    time_step,
    update_history,
    store_pairs,
    force,
    torque,
    box=None,
):
    """Zero and accumulate the contact forces and torques of every listed pair.

    Parameters
    ----------
    position, velocity : (n, 2); omega, radius, mass : (n,).
    pair_i, pair_j : candidate pairs (first n_pairs entries used); history : (≥n_pairs, 2)
        tangential displacement per pair, updated in place (zeroed for open pairs).
    pair_normal_force, pair_tangential_force : per-pair outputs: F_n (signed, > 0 repulsive) and
        F_t·t with t = (−n_y, n_x), F_t the tangential force on grain i; 0 for open pairs.
    coefficients : :meth:`ContactLaw.coefficients`.
    time_step : dt, for the history increment ξ += v_t dt.
    update_history : False at the set-up evaluation before a run (as LAMMPS' setup): the
        displacement is neither incremented nor projected.
    store_pairs : whether to write pair_normal_force and pair_tangential_force (only needed at
        the evaluations whose contacts are read).
    force (n, 2), torque (n,) : outputs, overwritten.
    box : None, or the box array of a cell periodic in x and y (minimum-image separations;
        centres at most a quarter of a box length outside the box).

    Returns
    -------
    The index of the first pair whose overlap exceeds the smaller radius (a blown-up run), or −1.
    The reduced masses are computed from ``mass`` here; :func:`listed_contact_forces` takes
    them per pair (:func:`pair_reduced_masses`), the same forces, faster in a loop of steps.
    """
    return listed_contact_forces(
        position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
        pair_normal_force, pair_tangential_force, coefficients, time_step, update_history,
        store_pairs, force, torque, np.empty(0), False, box,
    )  # fmt: skip


# error_model="numpy": a division by zero gives inf/nan (never reached: r > 0 for a touching
# pair, fs > fn ≥ 0 when it is divided) instead of a Python ZeroDivisionError check per division
@njit(cache=True, error_model="numpy")
def listed_contact_forces(
    position,
    velocity,
    omega,
    radius,
    mass,
    pair_i,
    pair_j,
    n_pairs,
    history,
    pair_normal_force,
    pair_tangential_force,
    coefficients,
    time_step,
    update_history,
    store_pairs,
    force,
    torque,
    pair_reduced_mass,
    use_pair_reduced_mass,
    box,
):
    """:func:`contact_forces` with, when ``use_pair_reduced_mass``, the reduced mass of pair p
    read from ``pair_reduced_mass[p]`` (:func:`pair_reduced_masses`; only read with
    ``damping: reduced_mass``). Same parameters, outputs and return value otherwise; with
    ``box`` None numba compiles the kernel without the minimum image."""
    normal_stiffness = coefficients[0]
    tangential_stiffness = coefficients[1]
    normal_damping = coefficients[2]
    tangential_damping = coefficients[3]
    friction = coefficients[4]
    reduced_mass = coefficients[5] != 0.0
    limit_damping = coefficients[6] != 0.0
    tangential = coefficients[7] != 0.0
    if box is not None:
        length_x = box[BOX_LENGTH_X]
        length_y = box[BOX_LENGTH_Y]
        half_x = 0.5 * length_x
        half_y = 0.5 * length_y
    n = position.shape[0]
    for k in range(n):
        force[k, 0] = 0.0
        force[k, 1] = 0.0
        torque[k] = 0.0
    bad_pair = -1
    for p in range(n_pairs):
        # unsigned indices: no negative-index wraparound code on each of the gathers below
        i = np.uint64(pair_i[p])
        j = np.uint64(pair_j[p])
        dx = position[i, 0] - position[j, 0]
        dy = position[i, 1] - position[j, 1]
        if box is not None:
            # one box length at most: the centres are wrapped into the box at each list build
            dx = minimum_image_shift(dx, length_x, half_x)
            dy = minimum_image_shift(dy, length_y, half_y)
        rsq = dx * dx + dy * dy
        radius_i = radius[i]
        radius_j = radius[j]
        radsum = radius_i + radius_j
        if rsq >= radsum * radsum:
            history[p, 0] = 0.0
            history[p, 1] = 0.0
            if store_pairs:
                pair_normal_force[p] = 0.0
                pair_tangential_force[p] = 0.0
            continue
        r = np.sqrt(rsq)
        rinv = 1.0 / r
        rsqinv = 1.0 / rsq
        if radsum - r > min(radius_i, radius_j) and bad_pair < 0:
            bad_pair = p
        vr1 = velocity[i, 0] - velocity[j, 0]
        vr2 = velocity[i, 1] - velocity[j, 1]
        vnnr = vr1 * dx + vr2 * dy
        if reduced_mass:
            if use_pair_reduced_mass:
                meff = pair_reduced_mass[p]
            else:
                meff = mass[i] * mass[j] / (mass[i] + mass[j])
        else:
            meff = 1.0
        damp = meff * normal_damping * vnnr * rsqinv
        ccel = normal_stiffness * (radsum - r) * rinv - damp
        if limit_damping and ccel < 0.0:
            ccel = 0.0
        fx = dx * ccel
        fy = dy * ccel
        tangential_force = 0.0
        if tangential:
            vt1 = vr1 - dx * vnnr * rsqinv
            vt2 = vr2 - dy * vnnr * rsqinv
            wr3 = (radius_i * omega[i] + radius_j * omega[j]) * rinv
            vtr1 = vt1 + dy * wr3
            vtr2 = vt2 - dx * wr3
            shear1 = history[p, 0]
            shear2 = history[p, 1]
            if update_history:
                shear1 += vtr1 * time_step
                shear2 += vtr2 * time_step
            # |ξ| before the projection is only compared with 0: so is its square (the same
            # answer, exactly: √s = 0 iff s = 0), one square root fewer per contact
            shear_square = shear1 * shear1 + shear2 * shear2
            rsht = (shear1 * dx + shear2 * dy) * rsqinv
            if update_history:
                shear1 -= rsht * dx
                shear2 -= rsht * dy
            damping_t = meff * tangential_damping
            fs1 = -(tangential_stiffness * shear1 + damping_t * vtr1)
            fs2 = -(tangential_stiffness * shear2 + damping_t * vtr2)
            force_square = fs1 * fs1 + fs2 * fs2
            fn = friction * abs(ccel * r)
            # A sticking contact, far enough below the cap that |F_t| ≤ μ|F_n| holds in any
            # rounding (F_t² < (1 − 1e-12) F_n²), needs no square root; the others take the
            # test as written, so the decision and the result are the same bits either way.
            # The bounds on fn keep fn² a normal number.
            if 1e-150 < fn < 1e150 and force_square < fn * fn * (1.0 - 1e-12):
                sliding = False
            else:
                fs = np.sqrt(force_square)
                sliding = fs > fn
            if sliding:
                if shear_square != 0.0:
                    scale = fn / fs
                    # the spring that gives exactly the capped force with the same dashpot
                    dashpot1 = damping_t * vtr1 / tangential_stiffness
                    dashpot2 = damping_t * vtr2 / tangential_stiffness
                    shear1 = scale * (shear1 + dashpot1) - dashpot1
                    shear2 = scale * (shear2 + dashpot2) - dashpot2
                    fs1 *= scale
                    fs2 *= scale
                else:
                    fs1 = 0.0
                    fs2 = 0.0
            history[p, 0] = shear1
            history[p, 1] = shear2
            fx += fs1
            fy += fs2
            tor3 = rinv * (dx * fs2 - dy * fs1)
            torque[i] -= radius_i * tor3
            torque[j] -= radius_j * tor3
            tangential_force = tor3  # F_t·t: the same product (IEEE multiplication commutes)
        force[i, 0] += fx
        force[i, 1] += fy
        force[j, 0] -= fx
        force[j, 1] -= fy
        if store_pairs:
            pair_normal_force[p] = ccel * r
            pair_tangential_force[p] = tangential_force
    return bad_pair
