"""Step-by-step comparison of granet.dem with LAMMPS on the same states; prints a table.

    .venv/bin/python benchmarks/dem/compare_lammps.py [--n 512] [--steps 2000] [--stir 0.1]

Cases (all with damping proportional to the reduced mass, LAMMPS' convention, and no clamp of the
attractive dashpot, as LAMMPS' default):

* ``head-on``: two discs (diameters 1 and 7/9) colliding head-on, followed through the collision;
  also the restitution coefficient of both codes against the damped-oscillator formula.
* ``oblique``: the same with an impact parameter and spin (tangential spring, sliding, rolling).
* ``--packing FILE``: a packing written by ``granet simulate`` (its wall grains held fixed),
  stirred and as it is, without and with friction.
* ``dense``: a jammed packing of ``--n`` grains with fixed edge grains (dem_states.dense_packing),
  stirred with random velocities of ``--stir`` d/tau so that contacts open, close and slide,
  advanced ``--steps`` steps without friction (mu = 0) and with friction (mu = 0.5).

Differences are reported as max over grains of |Δx| [d], |Δv| [d/tau], |Δω| [1/tau].
"""

from __future__ import annotations

import argparse
import math
import sys
import time
from dataclasses import dataclass

import dem_states
import granet_side
import lammps_io
import numpy as np


@dataclass
class Difference:
    """Largest per-grain differences between two final states."""

    position: float
    velocity: float
    omega: float
    moved: float  # largest displacement of a grain during the run [d], for scale

    def row(self, case: str, n: int, steps: int, friction: float) -> str:
        return (
            f"| {case:<14} | {n:>5} | {steps:>5} | {friction:>4} | {self.moved:9.3e} | "
            f"{self.position:9.2e} | {self.velocity:9.2e} | {self.omega:9.2e} |"
        )


HEADER = (
    "| case           |     N | steps |   mu | max moved |  max |Δx| |  max |Δv| |  max |Δω| |\n"
    "|----------------|-------|-------|------|-----------|-----------|-----------|-----------|"
)


def compare(
    system: lammps_io.DiscSystem,
    law: lammps_io.GranularLaw,
    steps: int,
    time_step: float = 1e-4,
    lmp: str | None = None,
) -> tuple[Difference, lammps_io.LammpsResult, lammps_io.DiscSystem]:
    """Advance ``system`` in both codes; returns the differences, the LAMMPS result and granet's
    final system."""
    reference = lammps_io.run_lammps(system, law, steps, time_step, lmp=lmp)
    final, _, _ = granet_side.advance_granet(system, law, steps, time_step)
    difference = Difference(
        position=float(np.abs(final.position - reference.position).max()),
        velocity=float(np.abs(final.velocity - reference.velocity).max()),
        omega=float(np.abs(final.omega - reference.omega).max()),
        moved=float(np.linalg.norm(reference.position - system.position, axis=1).max()),
    )
    return difference, reference, final


def two_discs(impact_parameter: float = 0.0, spin: float = 0.0) -> lammps_io.DiscSystem:
    """A disc of diameter 1 and one of diameter 7/9, 0.05 d apart, approaching at relative
    speed 2 d/tau; ``impact_parameter`` offsets the second one sideways [d]."""
    r1, r2 = 0.5, 7.0 / 18.0
    gap = 0.05
    return lammps_io.DiscSystem(
        position=[[-r1 - gap / 2, 0.0], [r2 + gap / 2, impact_parameter]],
        velocity=[[1.0, 0.0], [-1.0, 0.0]],
        omega=[spin, 0.0],
        radius=[r1, r2],
        mass=[1.0, (2 * r2) ** 2],
        fixed=[False, False],
    )


def restitution_formula(law: lammps_io.GranularLaw, mass_1: float, mass_2: float) -> float:
    """Normal restitution of a linear spring-dashpot with damping force m_eff γ v:
    e = exp(-π β / sqrt(1 - β²)), β = γ / (2 ω0), ω0 = sqrt(k / m_eff) — the dashpot allowed
    to pull, contact ending when the overlap returns to zero."""
    reduced = mass_1 * mass_2 / (mass_1 + mass_2)
    omega0 = math.sqrt(law.normal_stiffness / reduced)
    beta = law.normal_damping / (2.0 * omega0)
    return math.exp(-math.pi * beta / math.sqrt(1.0 - beta * beta))


def restitution(system: lammps_io.DiscSystem, final: lammps_io.DiscSystem) -> float:
    """-(relative normal velocity after)/(before) along the line of centres, for two discs."""
    before = system.velocity[0, 0] - system.velocity[1, 0]
    after = final.velocity[0, 0] - final.velocity[1, 0]
    return -after / before


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=512, help="grains in the dense packing")
    parser.add_argument("--steps", type=int, default=2000, help="steps of the dense runs")
    parser.add_argument("--stir", type=float, default=0.1, help="stirring speed [d/tau]")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument(
        "--packing",
        action="append",
        default=[],
        help="also compare on this granet packing file (walls held fixed), stirred and as is",
    )
    args = parser.parse_args(argv)
    lmp = lammps_io.find_lmp()
    if lmp is None:
        print("LAMMPS not found: pip install '.[bench]' or set GRANET_LMP", file=sys.stderr)
        return 2
    started = time.perf_counter()
    print(HEADER)
    law = lammps_io.GranularLaw()
    collision_steps = 600  # the contact lasts ~ 0.008 tau = 80 steps; 0.05 d gap closes in 250
    head_on = two_discs()
    diff, reference, final = compare(head_on, law, collision_steps, lmp=lmp)
    print(diff.row("head-on", 2, collision_steps, law.friction))
    lines = [
        f"restitution head-on: formula {restitution_formula(law, 1.0, head_on.mass[1]):.6f}, "
        f"LAMMPS {restitution(head_on, reference.system(head_on)):.6f}, "
        f"granet {restitution(head_on, final):.6f}"
    ]
    oblique = two_discs(impact_parameter=0.3, spin=3.0)
    diff, _, _ = compare(oblique, law, collision_steps, lmp=lmp)
    print(diff.row("oblique", 2, collision_steps, law.friction))
    dense = dem_states.stir(dem_states.dense_packing(args.n, seed=args.seed), args.stir, args.seed)
    for friction in (0.0, 0.5):
        friction_law = lammps_io.GranularLaw(friction=friction)
        diff, _, _ = compare(dense, friction_law, args.steps, lmp=lmp)
        print(diff.row("dense, stirred", dense.n, args.steps, friction))
    still = dem_states.dense_packing(args.n, seed=args.seed)
    diff, _, _ = compare(still, law, args.steps, lmp=lmp)
    print(diff.row("dense, as is", still.n, args.steps, law.friction))
    for path in args.packing:
        packing = dem_states.packing_system(path)
        for label, system in (
            ("packing, stir", dem_states.stir(packing, args.stir, args.seed)),
            ("packing, as is", packing),
        ):
            for friction in (0.0, 0.5):
                friction_law = lammps_io.GranularLaw(friction=friction)
                diff, _, _ = compare(system, friction_law, args.steps, lmp=lmp)
                print(diff.row(label, system.n, args.steps, friction))
        lines.append(f"packing file {path}: {packing.n} grains, {int(packing.fixed.sum())} walls")
    print()
    print("\n".join(lines))
    statistics = dem_states.contact_statistics(still)
    print(
        f"dense state: {still.n} grains, {int(still.fixed.sum())} fixed, mean overlap "
        f"{statistics['mean_overlap']:.2e} d, {statistics['contacts_per_bulk_grain']:.2f} "
        f"contacts per bulk grain, stirred at {args.stir} d/tau (seed {args.seed})"
    )
    print(f"({time.perf_counter() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
