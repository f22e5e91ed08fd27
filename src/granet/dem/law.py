"""The contact laws between two discs and their numba pair-force kernels.

A contact law is a frozen dataclass derived from :class:`ContactLaw`, whose fields are its named
parameters. It is selected by name (``SimulationParameters.contact_law``, :data:`LAWS`) and gives
the engine everything the engine knows of it:

* :meth:`ContactLaw.kernel_parameters`: its parameters as a ``NamedTuple`` that the compiled pair
  kernel reads by name. Each law has its own tuple class, which numba sees as a type of its own:
  :func:`listed_contact_forces` dispatches on it at compile time (:data:`_PAIR_KERNELS`), so the
  engine's compiled step is specialised to the law, with no branch or indirection per pair. The
  engine reads two fields of the tuple, the same in every law: ``reduced_mass`` (whether the
  kernel reads per-pair reduced masses) and ``tangential`` (whether grains turn).
* :meth:`ContactLaw.stability_rates`: the highest contact frequency and the fastest dashpot rate,
  which the time-step check of granet.dem.integrate turns into the largest stable time step.
* :meth:`ContactLaw.contact_stiffness`: the stiffness of a contact carrying a given force, the
  scale of the pressure servo's speed and of the quasi-static number
  (``SimulationParameters.servo_speed``, ``quasi_static_number``).

The Hooke law (:class:`ContactLaw`, ``contact_law: hooke``, granet's default). Normal force
(linear spring–dashpot), for an overlap δ = r_i + r_j − |x_i − x_j| > 0 and the unit normal
n = (x_i − x_j)/|x_i − x_j|::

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

The Hertz–Mindlin law (:class:`HertzMindlinLaw`, ``contact_law: hertz_mindlin``): springs
∝ √δ, LAMMPS ``pair_style granular`` with ``hertz``, ``damping viscoelastic`` and ``tangential
mindlin``.

In a periodic cell (a box array, granet.dem.neighbours.box_array) x_i − x_j is the minimum-image
separation: the branch vector of the normal, the overlap, the tangential velocity and the
history projection.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import ClassVar, NamedTuple

import numpy as np
from numba import njit
from numba.extending import overload

from granet.dem.neighbours import BOX_LENGTH_X, BOX_LENGTH_Y, minimum_image_shift
from granet.dem.parameters import DAMPING_CONVENTIONS, SimulationParameters

#: the paper's parameters (SimulationParameters defaults): the one source of the law's defaults
_PAPER = SimulationParameters()


class HookeParameters(NamedTuple):
    """The Hooke law as its compiled kernel reads it (:meth:`ContactLaw.kernel_parameters`)."""

    normal_stiffness: float
    tangential_stiffness: float
    normal_damping: float
    tangential_damping: float
    friction: float
    reduced_mass: bool
    limit_damping: bool
    tangential: bool


@dataclass(frozen=True)
class ContactLaw:
    """The Hooke contact law (linear springs, module docstring) and the interface of every law.

    Units of granet.dem.parameters. A law derived from this class keeps these named parameters
    (their meaning may change with the law: see its docstring) and overrides :attr:`name`,
    :meth:`kernel_parameters`, :meth:`stability_rates`, :meth:`stability_text` and
    :meth:`contact_stiffness`; it is registered in :data:`LAWS` and its kernel in
    :data:`_PAIR_KERNELS`.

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

    #: the value of ``SimulationParameters.contact_law`` that selects the law
    name: ClassVar[str] = "hooke"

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
                f"{type(self).__name__}.damping must be one of {' | '.join(DAMPING_CONVENTIONS)}, "
                f"got {self.damping!r}"
            )
        for name in ("normal_stiffness", "tangential_stiffness"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value > 0):
                raise ValueError(
                    f"{type(self).__name__}.{name} must be finite and > 0, got {value!r}"
                )
        for name in ("normal_damping", "tangential_damping", "friction"):
            value = getattr(self, name)
            if not (np.isfinite(value) and value >= 0):
                raise ValueError(
                    f"{type(self).__name__}.{name} must be finite and >= 0, got {value!r}"
                )

    @classmethod
    def from_parameters(cls, params: SimulationParameters) -> ContactLaw:
        """The contact law that ``params.contact_law`` selects, with its parameters from
        ``params`` (k_s = k_n · tangential_stiffness_ratio).

        Raises ValueError when called on a law class other than the selected one (or a base
        of it)."""
        law = LAWS[params.contact_law]
        if not issubclass(law, cls):
            raise ValueError(
                f"the parameters select contact_law = {params.contact_law!r}, not {cls.name!r}"
            )
        return law(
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

    def kernel_parameters(self) -> HookeParameters | HertzMindlinParameters:
        """The law's parameters as the compiled pair kernel reads them."""
        return HookeParameters(
            normal_stiffness=float(self.normal_stiffness),
            tangential_stiffness=float(self.tangential_stiffness),
            normal_damping=float(self.normal_damping),
            tangential_damping=float(self.tangential_damping),
            friction=float(self.friction),
            reduced_mass=self.damping == "reduced_mass",
            limit_damping=bool(self.limit_damping),
            tangential=self.tangential,
        )

    def stability_rates(self, mass: np.ndarray, radius: np.ndarray) -> tuple[float, float]:
        """(ω_max, c_max): the fastest oscillation and the fastest damping of one contact between
        grains of these masses and radii (the moving ones) [1/τ].

        ω_max = √(k_n / m_eff) for two of the lightest grains (m_eff = m_min/2). c_max is the
        largest velocity-relaxation rate of a dashpot: γ_n/m_eff for the normal one, and, when
        there is friction, 3 γ_s/m_eff for the tangential one (the factor 3 = 1 + m r²/I: the
        contact point of a disc also moves by turning); with ``damping: reduced_mass`` m_eff
        cancels (γ_n, 3 γ_s). The radii play no part in a linear spring.
        """
        reduced = 0.5 * float(np.min(mass))
        omega_max = np.sqrt(self.normal_stiffness / reduced)
        scale = 1.0 if self.damping == "reduced_mass" else 1.0 / reduced
        rate = self.normal_damping * scale
        if self.friction > 0:
            rate = max(rate, 3.0 * self.tangential_damping * scale)
        return float(omega_max), float(rate)

    def stability_text(self, mass: np.ndarray, radius: np.ndarray) -> str:
        """How :meth:`stability_rates` came about, for the message of a refused time step."""
        omega_max, rate = self.stability_rates(mass, radius)
        return (
            f"contact frequency omega_max = sqrt(2 k_n / m_min) = {omega_max:.4g}/tau, dashpot "
            f"rate c_max = {rate:.4g}/tau, with k_n = {self.normal_stiffness:g}, "
            f"m_min = {float(np.min(mass)):.4g}"
        )

    def contact_stiffness(self, force: float, radius: float) -> float:
        """dF_n/dδ of a contact between two discs of radius ``radius`` [d] carrying the normal
        force ``force`` [m g]: k_n, whatever the force and the radius [m g / d]."""
        return self.normal_stiffness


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
    law,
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
    law : the law's :meth:`ContactLaw.kernel_parameters` (it picks the law's kernel).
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
        pair_normal_force, pair_tangential_force, law, time_step, update_history,
        store_pairs, force, torque, np.empty(0), False, box,
    )  # fmt: skip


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
    law,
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
    ``box`` None numba compiles the kernel without the minimum image.

    Compiled code only: numba replaces this call by the pair kernel of the law whose
    :meth:`ContactLaw.kernel_parameters` ``law`` is (:data:`_PAIR_KERNELS`)."""
    raise TypeError(
        "listed_contact_forces runs inside compiled code; from Python call contact_forces"
    )


# prefer_literal: the kernel is compiled for the constant flags of each call site (update_history
# True in a step, False at the set-up), as a direct call would be, and drops the dead branches
@overload(listed_contact_forces, prefer_literal=True)
def _law_kernel(
    position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history, pair_normal_force,
    pair_tangential_force, law, time_step, update_history, store_pairs, force, torque,
    pair_reduced_mass, use_pair_reduced_mass, box,
):  # fmt: skip
    view_class = getattr(law, "instance_class", None)
    kernel = None if view_class is None else _PAIR_KERNELS.get(view_class)
    if kernel is None:
        return None

    def pair_loop(
        position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
        pair_normal_force, pair_tangential_force, law, time_step, update_history, store_pairs,
        force, torque, pair_reduced_mass, use_pair_reduced_mass, box,
    ):  # fmt: skip
        return kernel(
            position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
            pair_normal_force, pair_tangential_force, law, time_step, update_history,
            store_pairs, force, torque, pair_reduced_mass, use_pair_reduced_mass, box,
        )  # fmt: skip

    return pair_loop


# error_model="numpy": a division by zero gives inf/nan (never reached: r > 0 for a touching
# pair, fs > fn ≥ 0 when it is divided) instead of a Python ZeroDivisionError check per division
@njit(cache=True, error_model="numpy")
def hooke_contact_forces(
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
    law,
    time_step,
    update_history,
    store_pairs,
    force,
    torque,
    pair_reduced_mass,
    use_pair_reduced_mass,
    box,
):
    """:func:`listed_contact_forces` of the Hooke law (``law``: :class:`HookeParameters`)."""
    normal_stiffness = law.normal_stiffness
    tangential_stiffness = law.tangential_stiffness
    normal_damping = law.normal_damping
    tangential_damping = law.tangential_damping
    friction = law.friction
    reduced_mass = law.reduced_mass
    limit_damping = law.limit_damping
    tangential = law.tangential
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


class HertzMindlinParameters(NamedTuple):
    """The Hertz–Mindlin law as its compiled kernel reads it (:class:`HertzMindlinLaw`)."""

    normal_stiffness: float
    tangential_stiffness: float
    normal_damping: float
    tangential_damping: float
    friction: float
    reduced_mass: bool
    limit_damping: bool
    tangential: bool


#: the relative threshold below which LAMMPS' Mindlin model leaves the spring where it is instead
#: of turning it into the contact plane (|ξ·n| k_t a ≤ 1e-10 μ|F_n|: ``EPSILON`` of
#: gran_sub_mod_tangential.cpp)
FRAME_UPDATE_TOLERANCE = 1e-10


@dataclass(frozen=True)
class HertzMindlinLaw(ContactLaw):
    """The Hertz–Mindlin law (``contact_law: hertz_mindlin``): springs stiffening as the contact
    grows, with the contact radius a = √(R_eff δ), R_eff = r_i r_j/(r_i + r_j).

    Normal force (Hertz, with the viscoelastic dashpot that scales with the contact)::

        F_n = k_n a δ − c γ_n a v_n,     dF_n/dδ = 3/2 k_n a ∝ √δ

    Tangential force (Mindlin's no-slip stiffness k_t a ∝ √δ on the displacement ξ, Coulomb cap)::

        ξ ← |ξ| (ξ − (ξ·n) n)/|ξ − (ξ·n) n|   (turned into the contact plane, length kept)
        ξ ← ξ + v_t dt
        F_t = −k_t a ξ − c γ_s a v_t,   |F_t| ≤ μ |F_n|

    When |F_t| > μ|F_n| the force is scaled to μ|F_n| and ξ reset to the displacement that gives
    it, ξ = −(F_t + c γ_s a v_t)/(k_t a). c, v_n, v_t, the clip of an attractive F_n
    (``limit_damping``) and the zeroed history of an open contact are those of the Hooke law
    (:class:`ContactLaw`). Torques τ_i = −(r_i − δ/2)(n × F_t), τ_j = −(r_j − δ/2)(n × F_t): the
    lever arm is the distance to the contact point.

    This is, operation by operation, LAMMPS ``pair_style granular`` with ``hertz k_n γ_n damping
    viscoelastic tangential mindlin k_t γ_s/γ_n μ`` (LAMMPS 22 Jul 2025), so that the two agree
    to round-off step by step (tests/dem/test_lammps.py). The springs are those of the Hertz
    contact of two spheres, applied to discs as LAMMPS does in 2D: k_n = 4/3 E* and
    k_t = 8 G* for elastic spheres (the law of cylinders, logarithmic, is not used).

    The parameters are those of :class:`ContactLaw` in this law's units: ``normal_stiffness`` k_n
    and ``tangential_stiffness`` k_t [m g / d²], ``normal_damping`` γ_n and
    ``tangential_damping`` γ_s [m √(g/d) / d for absolute, 1/(τ d) for reduced_mass].
    """

    name: ClassVar[str] = "hertz_mindlin"

    def kernel_parameters(self) -> HertzMindlinParameters:
        """The law's parameters as the compiled pair kernel reads them."""
        return HertzMindlinParameters(*super().kernel_parameters())

    def _stiffest_contact(self, mass: np.ndarray, radius: np.ndarray) -> tuple[float, float]:
        # (a/m_eff, a) at the largest overlap a run accepts, the smaller radius (beyond it the run
        # stops as blown up), for two equal grains: a = √(r/2 · r) = r/√2, m_eff = m/2; the
        # grains with the largest r/m give the largest a/m_eff, the largest ones the largest a
        per_mass = float(np.max(np.asarray(radius) / np.asarray(mass)))
        return np.sqrt(2.0) * per_mass, float(np.max(radius)) / np.sqrt(2.0)

    def stability_rates(self, mass: np.ndarray, radius: np.ndarray) -> tuple[float, float]:
        """(ω_max, c_max) [1/τ] at the stiffest contact a run allows: two equal grains
        overlapping by their radius r (a larger overlap stops the run), a = r/√2.

        ω_max² = max(3/2 k_n, 3 k_t) a/m_eff (the normal spring dF/dδ = 3/2 k_n a; the
        tangential one k_t a, its rate × 3 = 1 + m r²/I as the contact point also moves by
        turning; k_t only with friction), for the grains of largest r/m. c_max: the normal
        dashpot's c γ_n a/m_eff and, with friction, 3 c γ_s a/m_eff (reduced_mass: γ_n a and
        3 γ_s a for the largest grains). Stiffer than any contact of a dense packing, whose
        overlaps δ ≪ r: the spring by (r/δ)^(1/4), the dashpot by (r/δ)^(1/2).
        """
        per_mass, largest = self._stiffest_contact(mass, radius)
        spring = 1.5 * self.normal_stiffness
        if self.friction > 0:
            spring = max(spring, 3.0 * self.tangential_stiffness)
        omega_max = np.sqrt(spring * per_mass)
        # reduced_mass: the dashpot c γ a with c = m_eff relaxes at γ a
        scale = largest if self.damping == "reduced_mass" else per_mass
        rate = self.normal_damping * scale
        if self.friction > 0:
            rate = max(rate, 3.0 * self.tangential_damping * scale)
        return float(omega_max), float(rate)

    def stability_text(self, mass: np.ndarray, radius: np.ndarray) -> str:
        """How :meth:`stability_rates` came about, for the message of a refused time step."""
        omega_max, rate = self.stability_rates(mass, radius)
        return (
            f"contact frequency omega_max = sqrt(max(3/2 k_n, 3 k_t) a / m_eff) = "
            f"{omega_max:.4g}/tau and dashpot rate c_max = {rate:.4g}/tau of two equal grains "
            f"overlapping by their radius (contact radius a = r/sqrt(2)), with k_n = "
            f"{self.normal_stiffness:g}, k_t = {self.tangential_stiffness:g}, largest r/m = "
            f"{float(np.max(np.asarray(radius) / np.asarray(mass))):.4g}"
        )

    def contact_stiffness(self, force: float, radius: float) -> float:
        """dF_n/dδ = 3/2 k_n a of a contact between two discs of radius ``radius`` [d]
        carrying the normal force ``force`` [m g] (the dashpot at rest): R_eff = r/2,
        δ = (F/(k_n √R_eff))^(2/3) [m g / d]."""
        effective_radius = 0.5 * radius
        overlap = (force / (self.normal_stiffness * np.sqrt(effective_radius))) ** (2.0 / 3.0)
        return float(1.5 * self.normal_stiffness * np.sqrt(effective_radius * overlap))


@njit(cache=True, error_model="numpy")
def hertz_mindlin_contact_forces(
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
    law,
    time_step,
    update_history,
    store_pairs,
    force,
    torque,
    pair_reduced_mass,
    use_pair_reduced_mass,
    box,
):
    """:func:`listed_contact_forces` of the Hertz–Mindlin law (``law``:
    :class:`HertzMindlinParameters`), in the order of operations of LAMMPS' GranularModel."""
    normal_stiffness = law.normal_stiffness
    tangential_stiffness = law.tangential_stiffness
    normal_damping = law.normal_damping
    tangential_damping = law.tangential_damping
    friction = law.friction
    reduced_mass = law.reduced_mass
    limit_damping = law.limit_damping
    tangential = law.tangential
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
        overlap = radsum - r
        if overlap > min(radius_i, radius_j) and bad_pair < 0:
            bad_pair = p
        effective_radius = radius_i * radius_j / radsum
        contact_radius = np.sqrt(overlap * effective_radius)
        nx = dx * rinv
        ny = dy * rinv
        vr1 = velocity[i, 0] - velocity[j, 0]
        vr2 = velocity[i, 1] - velocity[j, 1]
        vnnr = vr1 * nx + vr2 * ny
        if reduced_mass:
            if use_pair_reduced_mass:
                meff = pair_reduced_mass[p]
            else:
                meff = mass[i] * mass[j] / (mass[i] + mass[j])
        else:
            meff = 1.0
        normal_dashpot = normal_damping * meff * contact_radius
        normal_force = normal_stiffness * contact_radius * overlap - normal_dashpot * vnnr
        if limit_damping and normal_force < 0.0:
            normal_force = 0.0
        fx = normal_force * nx
        fy = normal_force * ny
        tangential_force = 0.0
        if tangential:
            vt1 = vr1 - vnnr * nx
            vt2 = vr2 - vnnr * ny
            spin = radius_i * omega[i] + radius_j * omega[j]
            vtr1 = vt1 + spin * ny
            vtr2 = vt2 - spin * nx
            shear1 = history[p, 0]
            shear2 = history[p, 1]
            spring = tangential_stiffness * contact_radius
            dashpot = tangential_damping * meff * contact_radius
            cap = abs(normal_force) * friction
            if update_history:
                # turn the spring into the present contact plane, keeping its length, unless it
                # is already there to within the tolerance (LAMMPS' rotate_rescale_vec)
                along = shear1 * nx + shear2 * ny
                if abs(along) * spring > FRAME_UPDATE_TOLERANCE * cap:
                    length = np.sqrt(shear1 * shear1 + shear2 * shear2)
                    shear1 -= along * nx
                    shear2 -= along * ny
                    projected = np.sqrt(shear1 * shear1 + shear2 * shear2)
                    stretch = length / projected if projected > 0.0 else 0.0
                    shear1 *= stretch
                    shear2 *= stretch
                shear1 += time_step * vtr1
                shear2 += time_step * vtr2
            damping1 = -(dashpot * vtr1)
            damping2 = -(dashpot * vtr2)
            fs1 = -(spring * shear1) + damping1
            fs2 = -(spring * shear2) + damping2
            force_square = fs1 * fs1 + fs2 * fs2
            # below the cap by a margin that no rounding crosses, no square root is needed
            # (the same decision as the test written out; bounds keep cap² a normal number)
            if 1e-150 < cap < 1e150 and force_square < cap * cap * (1.0 - 1e-12):
                sliding = False
            else:
                sliding = np.sqrt(force_square) > cap
            if sliding:
                if shear1 * shear1 + shear2 * shear2 != 0.0:
                    scale = cap / np.sqrt(force_square)
                    fs1 *= scale
                    fs2 *= scale
                    # the spring of the capped force with the same dashpot
                    unstretch = -1.0 / spring
                    shear1 = (fs1 - damping1) * unstretch
                    shear2 = (fs2 - damping2) * unstretch
                else:
                    fs1 = 0.0
                    fs2 = 0.0
            history[p, 0] = shear1
            history[p, 1] = shear2
            fx += fs1
            fy += fs2
            moment = nx * fs2 - ny * fs1  # n × F_t, which is also F_t·t
            torque[i] -= (radius_i - 0.5 * overlap) * moment
            torque[j] -= (radius_j - 0.5 * overlap) * moment
            tangential_force = moment
        force[i, 0] += fx
        force[i, 1] += fy
        force[j, 0] -= fx
        force[j, 1] -= fy
        if store_pairs:
            pair_normal_force[p] = normal_force
            pair_tangential_force[p] = tangential_force
    return bad_pair


#: the contact laws by the name ``SimulationParameters.contact_law`` selects them with
LAWS: dict[str, type[ContactLaw]] = {law.name: law for law in (ContactLaw, HertzMindlinLaw)}

#: the pair kernel of each law, by the class of its kernel parameters (:func:`_law_kernel`)
_PAIR_KERNELS = {
    HookeParameters: hooke_contact_forces,
    HertzMindlinParameters: hertz_mindlin_contact_forces,
}
