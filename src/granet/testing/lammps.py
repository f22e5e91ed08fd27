"""LAMMPS as the reference of granet's DEM: disc systems run in LAMMPS, the same systems in granet.

Support code for tests/dem/test_lammps.py and the scripts under benchmarks/dem/ (not part of the
stable API). :func:`run_lammps` runs a 2D disc system in LAMMPS (``pair gran/hooke/history``,
:class:`GranularLaw`, or ``pair_style granular`` with the Hertz–Mindlin model,
:class:`GranularHertzMindlin`) and reads the result back; :func:`granet_state`,
:func:`granet_law` and :func:`advance_granet` give granet the same system and law;
:func:`dense_packing` (a jammed packing built by LAMMPS), :func:`stir`,
:func:`contact_statistics`, :func:`two_discs` and the restitution helpers build and check the
compared states.

This is the reference side of the granet DEM checks: a set of discs (positions, velocities, angular
velocities, radii, masses, which grains are held fixed) is written as a LAMMPS data file, an input
script advances it with the same contact law and time step as granet, and the final positions,
velocities, angular velocities, forces and torques are read back in the original grain order.

LAMMPS facts this module relies on (LAMMPS 22 Jul 2025, GRANULAR package; checked here):

* ``atom_style sphere`` data lines are ``id type diameter density x y z``. The density is a volume
  density even with ``dimension 2``: LAMMPS sets ``mass = density * 4/3 pi r^3``. To get the masses
  bit for bit, grains are grouped into atom types by (mass, fixed) and each type gets its mass with
  ``set type T mass M`` (a per-grain ``set atom`` file when there are many distinct masses).
* ``pair_style gran/hooke/history Kn Kt gamma_n gamma_t xmu 1``: for a touching pair
  (``|x_ij| < r_i + r_j``, ``x_ij = x_i - x_j``, ``n = x_ij/|x_ij|``,
  ``delta = r_i + r_j - |x_ij|``)

      F_n   = (Kn delta - m_eff gamma_n v_n) n,        v_n = (v_i - v_j) . n
      v_t   = (v_i - v_j) - v_n n - x_ij x (r_i w_i + r_j w_j) / |x_ij|
      xi   += v_t dt, then xi -= (xi . x_ij) x_ij / |x_ij|^2      (history projected each step)
      F_t   = -(Kt xi + m_eff gamma_t v_t),  if |F_t| > mu |F_n|: F_t scaled to mu |F_n| and
      xi    = (mu|F_n|/|F_t|) (xi + m_eff gamma_t v_t / Kt) - m_eff gamma_t v_t / Kt
      torque_i = -r_i (n x F_t),  torque_j = -r_j (n x F_t)

  with ``m_eff = m_i m_j / (m_i + m_j)`` (damping proportional to the reduced mass, granet's
  ``damping: reduced_mass``), ``|F_n|`` including the dashpot, and no clamp of an attractive F_n.
  The history of a pair is zeroed as soon as it stops touching. The force evaluation at the start
  of a ``run`` (setup) does not increment the history.
* ``pair_style granular`` with ``pair_coeff * * hertz Kn gamma_n damping viscoelastic tangential
  mindlin Kt x_gamma_t xmu`` (and ``limit_damping`` if asked): with ``a = sqrt(delta R_eff)``,
  ``R_eff = r_i r_j / (r_i + r_j)``,

      F_n   = (Kn a delta - m_eff gamma_n a v_n) n     (clipped at 0 with limit_damping)
      xi    = |xi| P(xi)/|P(xi)|, P(xi) = xi - (xi . n) n, when |xi . n| Kt a > 1e-10 mu |F_n|
      xi   += v_t dt
      F_t   = -(Kt a xi + x_gamma_t m_eff gamma_n a v_t),  if |F_t| > mu |F_n|: F_t scaled to
      mu |F_n| and xi = -(F_t + x_gamma_t m_eff gamma_n a v_t) / (Kt a)
      torque_i = -(r_i - delta/2) (n x F_t),  torque_j = -(r_j - delta/2) (n x F_t)

  with v_n, v_t as above: granet's Hertz–Mindlin law (granet.dem.law.HertzMindlinLaw) with
  ``damping: reduced_mass`` and gamma_s = x_gamma_t gamma_n. A grain in a ``fix freeze`` group would
  make ``m_eff`` the other grain's mass; fixed grains here are instead simply left out of the
  integrator, so ``m_eff`` keeps the two-body formula.
* ``fix nve/sphere disc`` is velocity Verlet with moment of inertia ``m r^2 / 2``: half kick,
  drift, force with the half-step velocities, half kick; ``fix enforce2d`` keeps it planar.
* A system with a ``box`` runs in a box periodic in x and y (``boundary p p p``): LAMMPS puts
  the centres back into the box at each re-neighbouring and computes the pairs across the
  boundary with ghost images, x_j ± L; granet with minimum images, (x_i − x_j) ∓ L. The two
  agree to round-off; positions are compared by minimum image (granet.io.minimum_image).

Everything is in granet's reduced units (``units lj``: m = 1, d = 1, tau = 1).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from granet.dem import ContactLaw, State, advance
from granet.dem.geometry import minimum_image
from granet.dem.law import HertzMindlinLaw
from granet.dem.state import disc_mass

#: more distinct masses than this and masses are set grain by grain instead of by atom type
MAX_MASS_TYPES = 32


class LammpsError(RuntimeError):
    """LAMMPS is missing, failed, or wrote output that does not match the system given to it."""


@dataclass
class DiscSystem:
    """A 2D disc system as both codes see it (all arrays float64 except ``fixed``).

    Parameters
    ----------
    position : (n, 2) array   disc centres [d]
    velocity : (n, 2) array   translational velocities [d/tau]
    omega : (n,) array        angular velocities about z [1/tau]
    radius : (n,) array       radii [d]
    mass : (n,) array         masses [m]
    fixed : (n,) bool array   grains held fixed (zero velocity, never moved)
    box : None, or (xlo, xhi, ylo, yhi) [d] of a box periodic in x and y
    """

    position: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    fixed: np.ndarray
    box: tuple[float, float, float, float] | None = None

    def __post_init__(self) -> None:
        self.position = np.ascontiguousarray(self.position, dtype=np.float64)
        self.velocity = np.ascontiguousarray(self.velocity, dtype=np.float64)
        self.omega = np.ascontiguousarray(self.omega, dtype=np.float64)
        self.radius = np.ascontiguousarray(self.radius, dtype=np.float64)
        self.mass = np.ascontiguousarray(self.mass, dtype=np.float64)
        self.fixed = np.ascontiguousarray(self.fixed, dtype=bool)
        n = len(self.radius)
        expected = {
            "position": (n, 2),
            "velocity": (n, 2),
            "omega": (n,),
            "mass": (n,),
            "fixed": (n,),
        }
        for name, shape in expected.items():
            if getattr(self, name).shape != shape:
                raise ValueError(
                    f"DiscSystem.{name} has shape {getattr(self, name).shape}, expected {shape}"
                )
        for name in ("position", "velocity", "omega", "radius", "mass"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"DiscSystem.{name} holds non-finite values")
        if n == 0:
            raise ValueError("DiscSystem has no grains")
        if np.any(self.radius <= 0) or np.any(self.mass <= 0):
            raise ValueError("DiscSystem radii and masses must be positive")
        if self.box is not None:
            box = tuple(float(value) for value in self.box)
            if len(box) != 4 or not (
                np.all(np.isfinite(box)) and box[0] < box[1] and box[2] < box[3]
            ):
                raise ValueError(f"DiscSystem.box {self.box!r}: expected xlo < xhi, ylo < yhi")
            self.box = box

    @property
    def n(self) -> int:
        """Number of grains."""
        return len(self.radius)

    @classmethod
    def from_state(cls, state, box=None) -> DiscSystem:
        """Copy the arrays of a ``granet.dem.State`` (position, velocity, omega, radius, mass,
        fixed); the tangential history is not carried (LAMMPS data files cannot hold it).
        ``box``: the periodic box, if any."""
        return cls(
            position=np.array(state.position, dtype=np.float64),
            velocity=np.array(state.velocity, dtype=np.float64),
            omega=np.array(state.omega, dtype=np.float64),
            radius=np.array(state.radius, dtype=np.float64),
            mass=np.array(state.mass, dtype=np.float64),
            fixed=np.array(state.fixed, dtype=bool),
            box=box,
        )

    def copy(self) -> DiscSystem:
        """A deep copy."""
        return DiscSystem(
            self.position.copy(),
            self.velocity.copy(),
            self.omega.copy(),
            self.radius.copy(),
            self.mass.copy(),
            self.fixed.copy(),
            self.box,
        )


@dataclass(frozen=True)
class GranularLaw:
    """``pair gran/hooke/history`` coefficients in LAMMPS' convention (damping ~ reduced mass).

    Parameters
    ----------
    normal_stiffness : Kn [m g / d]
    tangential_stiffness : Kt [m g / d]
    normal_damping : gamma_n [1/tau]; the dashpot force is m_eff gamma_n v_n
    tangential_damping : gamma_t [1/tau]
    friction : xmu, the Coulomb coefficient
    """

    normal_stiffness: float = 1e5
    tangential_stiffness: float = 2.0 / 7.0 * 1e5
    normal_damping: float = 150.0
    tangential_damping: float = 300.0
    friction: float = 0.5

    @classmethod
    def from_contact_law(cls, law) -> GranularLaw:
        """The LAMMPS coefficients of a ``granet.dem.ContactLaw``.

        Only ``damping == "reduced_mass"`` has a LAMMPS equivalent (gamma copied unchanged); the
        paper's ``absolute`` convention (dashpot force gamma v) does not, and raises ValueError.
        """
        damping = getattr(law, "damping", "reduced_mass")
        if damping != "reduced_mass":
            raise ValueError(
                f"LAMMPS gran/hooke/history damps with m_eff*gamma*v: it matches only "
                f"damping='reduced_mass', not damping={damping!r}"
            )
        return cls(
            normal_stiffness=float(law.normal_stiffness),
            tangential_stiffness=float(law.tangential_stiffness),
            normal_damping=float(law.normal_damping),
            tangential_damping=float(law.tangential_damping),
            friction=float(law.friction),
        )

    def pair_style(self) -> str:
        """The ``pair_style`` line (tangential damping on: dampflag 1)."""
        for name in ("normal_stiffness", "tangential_stiffness", "normal_damping"):
            if getattr(self, name) < 0:
                raise ValueError(f"GranularLaw.{name} must be >= 0")
        if self.tangential_damping < 0 or not 0 <= self.friction <= 1e4:
            raise ValueError("GranularLaw: tangential_damping >= 0 and 0 <= friction <= 1e4 needed")
        return (
            f"pair_style gran/hooke/history {_num(self.normal_stiffness)} "
            f"{_num(self.tangential_stiffness)} {_num(self.normal_damping)} "
            f"{_num(self.tangential_damping)} {_num(self.friction)} 1"
        )

    def pair_lines(self) -> list[str]:
        """The ``pair_style`` and ``pair_coeff`` lines."""
        return [self.pair_style(), "pair_coeff * *"]

    def contact_law(self, frictionless_reduction: bool = True):
        """The ``granet.dem.ContactLaw`` (Hooke) equal to these coefficients: damping
        proportional to the reduced mass, attractive dashpot allowed (LAMMPS' default)."""
        return ContactLaw(
            normal_stiffness=self.normal_stiffness,
            tangential_stiffness=self.tangential_stiffness,
            normal_damping=self.normal_damping,
            tangential_damping=self.tangential_damping,
            friction=self.friction,
            damping="reduced_mass",
            limit_damping=False,
            frictionless_reduction=frictionless_reduction,
        )


@dataclass(frozen=True)
class GranularHertzMindlin:
    """``pair_style granular`` Hertz–Mindlin coefficients (``hertz``, ``damping viscoelastic``,
    ``tangential mindlin``), damping ~ reduced mass and contact radius.

    Parameters
    ----------
    normal_stiffness : Kn [m g / d^2]; F_n = Kn a delta
    tangential_stiffness : Kt [m g / d^2]; the Mindlin spring Kt a
    normal_damping : gamma_n [1/(tau d)]; the dashpot m_eff gamma_n a v_n
    tangential_damping : gamma_t [1/(tau d)]; LAMMPS is given x_gamma_t = gamma_t / gamma_n
    friction : xmu, the Coulomb coefficient
    limit_damping : LAMMPS' ``limit_damping`` keyword (an attractive F_n clipped at 0)
    """

    normal_stiffness: float = 3e6
    tangential_stiffness: float = 2.0 / 7.0 * 3e6
    normal_damping: float = 3000.0
    tangential_damping: float = 1500.0
    friction: float = 0.5
    limit_damping: bool = False

    @classmethod
    def from_contact_law(cls, law) -> GranularHertzMindlin:
        """The LAMMPS coefficients of a ``granet.dem.law.HertzMindlinLaw``; only
        ``damping == "reduced_mass"`` has a LAMMPS equivalent (ValueError otherwise)."""
        if law.damping != "reduced_mass":
            raise ValueError(
                f"LAMMPS' viscoelastic damping is m_eff*gamma*a*v: it matches only "
                f"damping='reduced_mass', not damping={law.damping!r}"
            )
        return cls(
            normal_stiffness=float(law.normal_stiffness),
            tangential_stiffness=float(law.tangential_stiffness),
            normal_damping=float(law.normal_damping),
            tangential_damping=float(law.tangential_damping),
            friction=float(law.friction),
            limit_damping=bool(law.limit_damping),
        )

    def pair_lines(self) -> list[str]:
        """The ``pair_style`` and ``pair_coeff`` lines."""
        if not self.normal_damping > 0:
            raise ValueError("GranularHertzMindlin.normal_damping must be > 0 (x_gamma_t)")
        ratio = self.tangential_damping / self.normal_damping
        coefficients = (
            f"hertz {_num(self.normal_stiffness)} {_num(self.normal_damping)} "
            f"damping viscoelastic tangential mindlin {_num(self.tangential_stiffness)} "
            f"{_num(ratio)} {_num(self.friction)}"
        )
        if self.limit_damping:
            coefficients += " limit_damping"
        return ["pair_style granular", f"pair_coeff * * {coefficients}"]

    def contact_law(self, frictionless_reduction: bool = True):
        """The ``granet.dem.law.HertzMindlinLaw`` equal to these coefficients."""
        return HertzMindlinLaw(
            normal_stiffness=self.normal_stiffness,
            tangential_stiffness=self.tangential_stiffness,
            normal_damping=self.normal_damping,
            tangential_damping=self.tangential_damping,
            friction=self.friction,
            damping="reduced_mass",
            limit_damping=self.limit_damping,
            frictionless_reduction=frictionless_reduction,
        )


@dataclass
class LammpsResult:
    """What a LAMMPS run gives back, in the grain order of the input system.

    ``position``, ``velocity``, ``force`` are (n, 2), ``omega``, ``torque`` (n,). ``loop_seconds``
    is LAMMPS' own "Loop time" of the last ``run`` (the timed one), ``cpu_fraction`` its "% CPU
    use" / 100 (below 1 when the machine is shared: loop_seconds * cpu_fraction is the CPU time),
    ``pair_seconds`` the Pair row of its timing breakdown, ``neighbour_builds`` the number of
    neighbour-list rebuilds in it.
    """

    position: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    force: np.ndarray
    torque: np.ndarray
    steps: int
    loop_seconds: float
    pair_seconds: float = float("nan")
    neighbour_builds: int = -1
    cpu_fraction: float = float("nan")
    log: str = field(default="", repr=False)

    def system(self, template: DiscSystem) -> DiscSystem:
        """The final state as a DiscSystem (radii, masses, fixed mask, box from ``template``)."""
        return DiscSystem(
            self.position, self.velocity, self.omega, template.radius, template.mass,
            template.fixed, template.box,
        )  # fmt: skip


def find_lmp() -> str | None:
    """Path of a runnable LAMMPS executable, or None.

    Looks at ``$GRANET_LMP``, then ``lmp`` next to the running Python (the ``lammps`` PyPI
    package installs it there), then ``lmp`` on PATH; each candidate must answer ``lmp -h``.
    """
    candidates = []
    if os.environ.get("GRANET_LMP"):
        candidates.append(os.environ["GRANET_LMP"])
    candidates.append(str(Path(sys.executable).parent / "lmp"))
    on_path = shutil.which("lmp")
    if on_path:
        candidates.append(on_path)
    for candidate in candidates:
        if not (os.path.isfile(candidate) and os.access(candidate, os.X_OK)):
            continue
        try:
            probe = subprocess.run(
                [candidate, "-h"],
                capture_output=True,
                text=True,
                timeout=60,
                stdin=subprocess.DEVNULL,
            )
        except (OSError, subprocess.SubprocessError):
            continue
        if probe.returncode == 0 and "gran/hooke/history" in probe.stdout:
            return candidate
    return None


def _num(value: float) -> str:
    """A float as the shortest text that reads back to the same double."""
    return repr(float(value))


def _box(system: DiscSystem, margin: float) -> tuple[float, float, float, float]:
    low = (system.position - system.radius[:, None]).min(axis=0) - margin
    high = (system.position + system.radius[:, None]).max(axis=0) + margin
    return float(low[0]), float(high[0]), float(low[1]), float(high[1])


def _atom_types(system: DiscSystem) -> tuple[np.ndarray, list[tuple[float, bool]]]:
    """Atom type (1-based) of each grain, one type per distinct (mass, fixed) pair."""
    keys = sorted({(float(m), bool(f)) for m, f in zip(system.mass, system.fixed, strict=True)})
    if len(keys) > MAX_MASS_TYPES:
        # too many distinct masses for one type each: two types (mobile, fixed), masses per grain
        keys = [(float("nan"), False), (float("nan"), True)]
        types = np.where(system.fixed, 2, 1)
        return types, keys
    index = {key: t + 1 for t, key in enumerate(keys)}
    types = np.array(
        [index[(float(m), bool(f))] for m, f in zip(system.mass, system.fixed, strict=True)]
    )
    return types, keys


def write_data_file(path: str | Path, system: DiscSystem, margin: float = 2.0) -> list:
    """Write ``system`` as a LAMMPS ``atom_style sphere`` data file with a Velocities section.

    Grain i gets atom id i + 1. The density column is a placeholder (1.0); the exact masses are
    set by the input script (see :func:`write_input_script`). Without ``system.box`` the box is
    fixed (``boundary f f p``) and encloses every disc with ``margin`` [d] to spare; with it, the
    box is the periodic one (LAMMPS puts centres outside it back in). z spans [-0.5, 0.5].

    Returns the list of (mass, fixed) keys of the atom types, in type order.
    """
    types, keys = _atom_types(system)
    if system.box is None:
        xlo, xhi, ylo, yhi = _box(system, margin)
    else:
        xlo, xhi, ylo, yhi = system.box
    with open(path, "w") as out:
        out.write("granet disc system\n\n")
        out.write(f"{system.n} atoms\n{len(keys)} atom types\n\n")
        out.write(f"{_num(xlo)} {_num(xhi)} xlo xhi\n{_num(ylo)} {_num(yhi)} ylo yhi\n")
        out.write("-0.5 0.5 zlo zhi\n\n")
        out.write("Atoms # sphere\n\n")
        for i in range(system.n):
            x, y = system.position[i]
            out.write(
                f"{i + 1} {types[i]} {_num(2.0 * system.radius[i])} 1.0 {_num(x)} {_num(y)} 0.0\n"
            )
        out.write("\nVelocities\n\n")
        for i in range(system.n):
            vx, vy = system.velocity[i]
            out.write(f"{i + 1} {_num(vx)} {_num(vy)} 0.0 0.0 0.0 {_num(system.omega[i])}\n")
    return keys


def write_input_script(
    path: str | Path,
    data_file: str,
    keys: list,
    system: DiscSystem,
    law: GranularLaw,
    steps: int,
    time_step: float,
    dump_file: str | None,
    neighbour_skin: float = 0.2,
    warmup_steps: int = 0,
) -> None:
    """Write the input script that advances the data file ``steps`` steps (``boundary p p p``
    when ``system.box`` is set, else ``f f p``).

    Fixed grains (a ``fixed`` group) are left out of ``fix nve/sphere disc``: they keep their
    positions and velocities. With ``warmup_steps`` > 0 a first ``run`` of that many steps comes
    before the timed one (it lets LAMMPS sort atoms and settle caches; the history carries over).
    The final state is written with ``write_dump`` sorted by id at full double precision.
    """
    if steps < 0 or warmup_steps < 0:
        raise ValueError("steps and warmup_steps must be >= 0")
    if not time_step > 0:
        raise ValueError("time_step must be > 0")
    lines = [
        "units lj",
        "dimension 2",
        "boundary f f p" if system.box is None else "boundary p p p",
        "atom_style sphere",
        "atom_modify map array",
        "comm_modify vel yes",
        f"read_data {data_file}",
    ]
    per_grain_masses = any(np.isnan(mass) for mass, _ in keys)
    if per_grain_masses:
        mass_file = str(path) + ".masses"
        with open(mass_file, "w") as out:
            for i in range(system.n):
                out.write(f"set atom {i + 1} mass {_num(system.mass[i])}\n")
        lines.append(f"include {mass_file}")
    else:
        for t, (mass, _) in enumerate(keys):
            lines.append(f"set type {t + 1} mass {_num(mass)}")
    fixed_types = [str(t + 1) for t, (_, fixed) in enumerate(keys) if fixed]
    lines += [
        *law.pair_lines(),
        f"neighbor {_num(neighbour_skin)} bin",
        "neigh_modify delay 0 every 1 check yes",
        f"timestep {_num(time_step)}",
    ]
    if fixed_types:
        lines += [f"group fixed type {' '.join(fixed_types)}", "group mobile subtract all fixed"]
    else:
        lines += ["group mobile union all"]
    lines += [
        "fix integrate mobile nve/sphere disc",
        "fix planar all enforce2d",
        "thermo_style custom step ke",
        f"thermo {max(steps, 1)}",
    ]
    if warmup_steps:
        lines.append(f"run {warmup_steps}")
    lines.append(f"run {steps}")
    if dump_file is not None:
        lines.append(
            f"write_dump all custom {dump_file} id x y vx vy omegaz fx fy tqz "
            "modify sort id format float %.17g"
        )
    Path(path).write_text("\n".join(lines) + "\n")


_LOOP = re.compile(r"Loop time of ([0-9.eE+-]+) on \d+ procs for (\d+) steps with (\d+) atoms")
_CPU = re.compile(r"([0-9.]+)% CPU use with")
_PAIR = re.compile(r"^Pair\s*\|\s*([0-9.eE+-]+)", re.MULTILINE)
_BUILDS = re.compile(r"Neighbor list builds = (\d+)")


def read_dump(path: str | Path, n: int) -> dict[str, np.ndarray]:
    """Read a ``write_dump ... custom id x y vx vy omegaz fx fy tqz`` file of ``n`` atoms."""
    with open(path) as dump:
        text = dump.read().splitlines()
    try:
        start = next(k for k, line in enumerate(text) if line.startswith("ITEM: ATOMS"))
    except StopIteration:
        raise LammpsError(f"{path}: no ITEM: ATOMS section") from None
    columns = text[start].split()[2:]
    rows = np.loadtxt(text[start + 1 :], dtype=np.float64, ndmin=2)
    if rows.shape != (n, len(columns)):
        raise LammpsError(f"{path}: {rows.shape[0]} atoms read, {n} expected")
    data = dict(zip(columns, rows.T, strict=True))
    if not np.array_equal(data["id"], np.arange(1, n + 1)):
        raise LammpsError(f"{path}: atom ids are not 1..{n} (atoms lost?)")
    return data


def run_lammps(
    system: DiscSystem,
    law: GranularLaw,
    steps: int,
    time_step: float = 1e-4,
    *,
    neighbour_skin: float = 0.2,
    warmup_steps: int = 0,
    suffix: str | None = None,
    threads: int = 1,
    read_back: bool = True,
    workdir: str | Path | None = None,
    lmp: str | None = None,
    timeout: float = 3600.0,
) -> LammpsResult:
    """Advance ``system`` by ``steps`` steps of ``time_step`` in LAMMPS (one MPI rank).

    Parameters
    ----------
    system : the discs; fixed grains must have zero velocity and angular velocity to be
        equivalent to granet's fixed grains (they are not moved either way).
    law : contact coefficients in LAMMPS' convention (:class:`GranularLaw`,
        :class:`GranularHertzMindlin`).
    steps, time_step : number of velocity-Verlet steps and dt [tau].
    neighbour_skin : LAMMPS ``neighbor`` skin [d] (affects speed only).
    warmup_steps : an untimed run of that many steps before the timed one.
    suffix : ``-sf`` accelerator suffix ("omp", "opt") or None for plain styles.
    threads : OpenMP threads (``OMP_NUM_THREADS``).
    read_back : False skips the dump (for timing); then the arrays are empty.
    workdir : keep the files there instead of a temporary directory.
    lmp : LAMMPS executable; default :func:`find_lmp`.

    Returns
    -------
    LammpsResult with the final arrays in the input grain order, LAMMPS' loop and pair times.
    """
    lmp = lmp or find_lmp()
    if lmp is None:
        raise LammpsError("no runnable LAMMPS found: pip install 'lammps[mpi]' or set GRANET_LMP")
    with tempfile.TemporaryDirectory(prefix="granet-lammps-") as scratch:
        where = Path(workdir) if workdir is not None else Path(scratch)
        where.mkdir(parents=True, exist_ok=True)
        keys = write_data_file(where / "system.data", system)
        write_input_script(
            where / "in.granet",
            "system.data",
            keys,
            system,
            law,
            steps,
            time_step,
            "final.dump" if read_back else None,
            neighbour_skin=neighbour_skin,
            warmup_steps=warmup_steps,
        )
        command = [lmp, "-in", "in.granet", "-log", "log.lammps", "-screen", "none", "-nocite"]
        if suffix:
            command += ["-sf", suffix]
            if suffix == "omp":
                command += ["-pk", "omp", str(threads)]
        environment = dict(os.environ, OMP_NUM_THREADS=str(threads))
        try:
            finished = subprocess.run(
                command,
                cwd=where,
                capture_output=True,
                text=True,
                timeout=timeout,
                env=environment,
                stdin=subprocess.DEVNULL,
            )
        except subprocess.TimeoutExpired as exc:
            raise LammpsError(f"LAMMPS did not finish within {timeout} s") from exc
        log_path = where / "log.lammps"
        log = log_path.read_text() if log_path.exists() else ""
        if finished.returncode != 0 or "ERROR" in log:
            errors = [line for line in log.splitlines() if "ERROR" in line]
            raise LammpsError(
                f"LAMMPS failed (exit {finished.returncode}): "
                f"{'; '.join(errors) or finished.stderr.strip()[-2000:]}"
            )
        loops = _LOOP.findall(log)
        if not loops or int(loops[-1][1]) != steps:
            raise LammpsError(f"LAMMPS log has no loop time for the {steps}-step run")
        loop_seconds = float(loops[-1][0])
        pairs = _PAIR.findall(log)
        pair_seconds = float(pairs[-1]) if pairs else float("nan")
        cpu = _CPU.findall(log)
        cpu_fraction = float(cpu[-1]) / 100.0 if cpu else float("nan")
        builds = _BUILDS.findall(log)
        neighbour_builds = int(builds[-1]) if builds else -1
        n = system.n
        if read_back:
            data = read_dump(where / "final.dump", n)
            position = np.column_stack([data["x"], data["y"]])
            velocity = np.column_stack([data["vx"], data["vy"]])
            omega = data["omegaz"].copy()
            force = np.column_stack([data["fx"], data["fy"]])
            torque = data["tqz"].copy()
        else:
            position = velocity = force = np.empty((0, 2))
            omega = torque = np.empty(0)
        return LammpsResult(
            position=position,
            velocity=velocity,
            omega=omega,
            force=force,
            torque=torque,
            steps=steps,
            loop_seconds=loop_seconds,
            pair_seconds=pair_seconds,
            neighbour_builds=neighbour_builds,
            cpu_fraction=cpu_fraction,
            log=log,
        )


# --- states compared in both codes --------------------------------------------------------

#: the disc diameters of the compared states (sample A's: 1 and 7/9)
DIAMETER_LARGE = 1.0
DIAMETER_SMALL = 7.0 / 9.0


def default_cache_dir() -> Path:
    """Where built packings are kept between runs (``$GRANET_BENCH_CACHE`` or the temp dir)."""
    return Path(
        os.environ.get("GRANET_BENCH_CACHE", Path(tempfile.gettempdir()) / "granet-bench-cache")
    )


def run_input(
    lmp: str,
    where: str | Path,
    script: str,
    name: str = "in.lmp",
    what: str = "LAMMPS run",
    timeout: float | None = None,
) -> str:
    """Run the input ``script`` (text) with ``lmp`` in the folder ``where`` on one thread.

    Returns the log; raises :class:`LammpsError` naming the log's ERROR lines (or the end of
    stderr) when LAMMPS fails.
    """
    Path(where, name).write_text(script.rstrip("\n") + "\n")
    done = subprocess.run(
        [lmp, "-in", name, "-log", "log.lammps", "-screen", "none", "-nocite"],
        cwd=where,
        capture_output=True,
        text=True,
        env=dict(os.environ, OMP_NUM_THREADS="1"),
        stdin=subprocess.DEVNULL,
        timeout=timeout,
    )
    log = Path(where, "log.lammps").read_text() if Path(where, "log.lammps").exists() else ""
    if done.returncode != 0 or "ERROR" in log:
        errors = [line for line in log.splitlines() if "ERROR" in line]
        raise LammpsError(f"{what} failed: {'; '.join(errors) or done.stderr[-2000:]}")
    return log


def _periodic_packing_script(
    n: int,
    side_initial: float,
    side_final: float,
    n_large: int,
    seed: int,
    law: GranularLaw,
    compress_steps: int,
    relax_steps: int,
    time_step: float,
) -> str:
    half0 = 0.5 * side_initial
    half1 = 0.5 * side_final
    mass_small = DIAMETER_SMALL**2
    return "\n".join(
        [
            "units lj",
            "dimension 2",
            "boundary p p p",
            "atom_style sphere",
            "atom_modify map array",
            "comm_modify vel yes",
            f"region box block {-half0!r} {half0!r} {-half0!r} {half0!r} -0.5 0.5",
            "create_box 2 box",
            # the overlap keyword keeps new centres at least one large diameter apart
            f"create_atoms 1 random {n_large} {seed} NULL overlap 1.0 maxtry 1000",
            f"create_atoms 2 random {n - n_large} {seed + 1} NULL overlap 1.0 maxtry 1000",
            f"set type 1 diameter {DIAMETER_LARGE!r}",
            f"set type 2 diameter {DIAMETER_SMALL!r}",
            "set type 1 mass 1.0",
            f"set type 2 mass {mass_small!r}",
            law.pair_style(),
            "pair_coeff * *",
            "neighbor 0.2 bin",
            "neigh_modify delay 0 every 1 check yes",
            f"timestep {time_step!r}",
            "fix integrate all nve/sphere disc",
            "fix planar all enforce2d",
            f"fix compress all deform 1 x final {-half1!r} {half1!r} "
            f"y final {-half1!r} {half1!r} remap x",
            "thermo_style custom step ke press",
            f"thermo {max(compress_steps, 1)}",
            f"run {compress_steps}",
            "unfix compress",
            f"run {relax_steps}",
            "write_dump all custom packing.dump id type radius x y vx vy omegaz fx fy tqz "
            "modify sort id format float %.17g",
        ]
    )


def dense_packing(
    n: int,
    seed: int = 1,
    packing_fraction: float = 0.82,
    fraction_large: float = 0.15,
    wall_width: float = 1.0,
    compress_steps: int = 20000,
    relax_steps: int = 10000,
    time_step: float = 1e-4,
    law: GranularLaw | None = None,
    cache_dir: str | Path | None = None,
    periodic: bool = False,
) -> DiscSystem:
    """A jammed packing of ``n`` discs, fixed grains along its edges (see module docstring), or
    with ``periodic`` the packing in its periodic box (no grain fixed, ``box`` set).

    Parameters
    ----------
    n : total number of grains (bulk + fixed edge grains).
    seed : LAMMPS random seed for the placement.
    packing_fraction : final fraction of the periodic box covered by discs.
    fraction_large : fraction of discs of diameter 1 (the rest 7/9).
    wall_width : grains with centres closer than this to the box edge are fixed [d].
    compress_steps, relax_steps, time_step : the LAMMPS protocol.
    law : contact law for the preparation (default: the paper's, mu = 0.5).
    cache_dir : built packings are stored there as .npz keyed by every argument.
    periodic : keep the periodic box instead of fixing the edge grains (``wall_width`` unused).

    Returns
    -------
    DiscSystem with the grains in LAMMPS id order (placement order: spatially random).
    """
    if n < 16:
        raise ValueError(f"dense_packing needs n >= 16, got {n}")
    if not 0.1 < packing_fraction < 0.9:
        raise ValueError(f"packing_fraction {packing_fraction} outside (0.1, 0.9)")
    law = law or GranularLaw()
    settings = dict(
        n=n,
        seed=seed,
        packing_fraction=packing_fraction,
        fraction_large=fraction_large,
        wall_width=wall_width,
        compress_steps=compress_steps,
        relax_steps=relax_steps,
        time_step=time_step,
        law=law.pair_style(),
        version=2,
    )
    if periodic:
        settings["periodic"] = True  # (the walled packings keep their cache keys)
    key = hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    cached = cache / f"dense-{n}-{key}.npz"
    if cached.exists():
        with np.load(cached) as stored:
            arrays = {name: stored[name] for name in stored.files}
        box = arrays.pop("box", None)
        return DiscSystem(**arrays, box=None if box is None else tuple(box.tolist()))

    n_large = int(round(fraction_large * n))
    area = math.pi * (n_large * 0.25 * DIAMETER_LARGE**2 + (n - n_large) * 0.25 * DIAMETER_SMALL**2)
    side_final = math.sqrt(area / packing_fraction)
    side_initial = math.sqrt(area / 0.1)
    lmp = find_lmp()
    if lmp is None:
        raise LammpsError("dense_packing builds its packings with LAMMPS, which was not found")
    with tempfile.TemporaryDirectory(prefix="granet-pack-") as where:
        script = _periodic_packing_script(
            n,
            side_initial,
            side_final,
            n_large,
            seed,
            law,
            compress_steps,
            relax_steps,
            time_step,
        )
        run_input(lmp, where, script, name="in.pack", what="LAMMPS packing")
        data = read_dump(Path(where, "packing.dump"), n)

    radius = data["radius"].copy()
    position = np.column_stack([data["x"], data["y"]])
    half = 0.5 * side_final
    velocity = np.column_stack([data["vx"], data["vy"]])
    omega = data["omegaz"].copy()
    box = None
    if periodic:
        fixed = np.zeros(n, bool)
        box = (-half, half, -half, half)
    else:
        # positions are wrapped into [-half, half); drop the periodicity by fixing the edge grains
        edge_distance = half - np.abs(position).max(axis=1)
        fixed = edge_distance < wall_width
        velocity[fixed] = 0.0
        omega[fixed] = 0.0
    system = DiscSystem(position, velocity, omega, radius, disc_mass(radius), fixed, box)
    cache.mkdir(parents=True, exist_ok=True)
    partial = cached.with_suffix(".tmp.npz")
    # Any: a mapping to arrays would clash, for the type checker, with savez's allow_pickle flag
    extra: dict[str, Any] = {} if box is None else {"box": np.array(box)}
    np.savez(
        partial,
        position=system.position,
        velocity=system.velocity,
        omega=system.omega,
        radius=system.radius,
        mass=system.mass,
        fixed=system.fixed,
        **extra,
    )
    os.replace(partial, cached)
    return system


def stir(system: DiscSystem, speed: float, seed: int = 0) -> DiscSystem:
    """A copy with Gaussian random velocities (std ``speed`` [d/tau]) and spins (std
    ``speed`` / r) added to the mobile grains: makes contacts open, close and slide during a
    comparison run instead of sitting still."""
    rng = np.random.default_rng(seed)
    stirred = system.copy()
    mobile = ~stirred.fixed
    stirred.velocity[mobile] += rng.normal(0.0, speed, size=(int(mobile.sum()), 2))
    stirred.omega[mobile] += rng.normal(0.0, speed, size=int(mobile.sum())) / stirred.radius[mobile]
    return stirred


def contact_statistics(system: DiscSystem) -> dict[str, float]:
    """Mean overlap [d], mean contacts per bulk grain, and fraction of bulk grains with fewer
    than 2 contacts (rattlers) — to check that a dense state is jammed. O(n) with a cell grid."""
    position, radius = system.position, system.radius
    cell = 2.0 * radius.max()
    keys = np.floor(position / cell).astype(np.int64)
    buckets: dict[tuple[int, int], list[int]] = {}
    for i, (kx, ky) in enumerate(keys):
        buckets.setdefault((int(kx), int(ky)), []).append(i)
    contacts = np.zeros(system.n, dtype=np.int64)
    overlaps = []
    for (kx, ky), members in buckets.items():
        for gx in range(kx - 1, kx + 2):
            for gy in range(ky - 1, ky + 2):
                for j in buckets.get((gx, gy), ()):
                    for i in members:
                        if j <= i:
                            continue
                        gap = position[i] - position[j]
                        overlap = radius[i] + radius[j] - math.sqrt(gap @ gap)
                        if overlap > 0:
                            contacts[i] += 1
                            contacts[j] += 1
                            if not (system.fixed[i] and system.fixed[j]):
                                overlaps.append(overlap)
    bulk = ~system.fixed
    return {
        "mean_overlap": float(np.mean(overlaps)) if overlaps else 0.0,
        "contacts_per_bulk_grain": float(contacts[bulk].mean()),
        "rattler_fraction": float(np.mean(contacts[bulk] < 2)),
        "fixed_fraction": float(np.mean(system.fixed)),
    }


def two_discs(impact_parameter: float = 0.0, spin: float = 0.0) -> DiscSystem:
    """A disc of diameter 1 and one of diameter 7/9, 0.05 d apart, approaching at relative
    speed 2 d/tau; ``impact_parameter`` offsets the second one sideways [d]."""
    r1, r2 = 0.5, 7.0 / 18.0
    gap = 0.05
    return DiscSystem(
        position=np.array([[-r1 - gap / 2, 0.0], [r2 + gap / 2, impact_parameter]]),
        velocity=np.array([[1.0, 0.0], [-1.0, 0.0]]),
        omega=np.array([spin, 0.0]),
        radius=np.array([r1, r2]),
        mass=np.array([1.0, (2 * r2) ** 2]),
        fixed=np.array([False, False]),
    )


def restitution_formula(law: GranularLaw, mass_1: float, mass_2: float) -> float:
    """Normal restitution of a linear spring-dashpot with damping force m_eff γ v:
    e = exp(-π β / sqrt(1 - β²)), β = γ / (2 ω0), ω0 = sqrt(k / m_eff) — the dashpot allowed
    to pull, contact ending when the overlap returns to zero."""
    reduced = mass_1 * mass_2 / (mass_1 + mass_2)
    omega0 = math.sqrt(law.normal_stiffness / reduced)
    beta = law.normal_damping / (2.0 * omega0)
    return math.exp(-math.pi * beta / math.sqrt(1.0 - beta * beta))


def restitution(system: DiscSystem, final: DiscSystem) -> float:
    """-(relative normal velocity after)/(before) along the line of centres, for two discs."""
    before = system.velocity[0, 0] - system.velocity[1, 0]
    after = final.velocity[0, 0] - final.velocity[1, 0]
    return -after / before


# --- the granet side: the same system and law in granet.dem ------------------------------


def granet_state(system: DiscSystem):
    """A fresh ``granet.dem.State`` (no tangential history, inertia m r^2/2) of ``system``."""
    return State(
        position=system.position.copy(),
        velocity=system.velocity.copy(),
        omega=system.omega.copy(),
        radius=system.radius.copy(),
        mass=system.mass.copy(),
        inertia=0.5 * system.mass * system.radius**2,
        fixed=system.fixed.copy(),
    )


def granet_law(law: GranularLaw | GranularHertzMindlin, frictionless_reduction: bool = True):
    """The granet contact law equal to the LAMMPS coefficients ``law`` (damping proportional to
    the reduced mass; :meth:`GranularLaw.contact_law`, :meth:`GranularHertzMindlin.contact_law`)."""
    return law.contact_law(frictionless_reduction)


def system_of(state, box=None) -> DiscSystem:
    """The DiscSystem of a granet State (history dropped), with the periodic ``box`` if any."""
    return DiscSystem(
        position=np.array(state.position),
        velocity=np.array(state.velocity),
        omega=np.array(state.omega),
        radius=np.array(state.radius),
        mass=np.array(state.mass),
        fixed=np.array(state.fixed),
        box=box,
    )


def advance_granet(
    system: DiscSystem,
    law: GranularLaw | GranularHertzMindlin,
    steps: int,
    time_step: float = 1e-4,
):
    """Advance ``system`` in granet (in its periodic box, if any); returns (final DiscSystem,
    granet State, granet Contacts)."""
    state, contacts = advance(
        granet_state(system), granet_law(law), steps, time_step, box=system.box
    )
    return system_of(state, system.box), state, contacts


def position_difference(first: DiscSystem, second: DiscSystem) -> np.ndarray:
    """(n, 2) differences of the centres of two states of one system, by minimum image when the
    first has a periodic box (a centre wrapped by one code and not yet by the other is where it
    was)."""
    box = None if first.box is None else np.asarray(first.box, dtype=np.float64)
    return minimum_image(first.position - second.position, box)
