"""Step-by-step comparison of granet.dem with LAMMPS on the same states; prints a table.

    .venv/bin/python benchmarks/dem/compare_lammps.py [--n 512] [--steps 2000] [--stir 0.1]
    .venv/bin/python benchmarks/dem/compare_lammps.py --law hertz_mindlin

``--law hooke`` (the default) compares granet's Hooke law with ``pair gran/hooke/history``,
``--law hertz_mindlin`` its Hertz–Mindlin law with ``pair_style granular`` (``hertz``,
``damping viscoelastic``, ``tangential mindlin``: granet.testing.lammps.GranularHertzMindlin).
Cases (all with damping proportional to the reduced mass, LAMMPS' convention, and no clamp of the
attractive dashpot, as LAMMPS' default):

* ``head-on``: two discs (diameters 1 and 7/9) colliding head-on, followed through the collision;
  also the restitution coefficient of both codes against the damped-oscillator formula.
* ``oblique``: the same with an impact parameter and spin (tangential spring, sliding, rolling).
* ``--packing FILE``: a packing written by ``granet simulate`` (its wall grains held fixed),
  stirred and as it is, without and with friction.
* ``dense``: a jammed packing of ``--n`` grains with fixed edge grains
  (granet.testing.lammps.dense_packing), stirred with random velocities of ``--stir`` d/tau so
  that contacts open, close and slide, advanced ``--steps`` steps without friction (mu = 0) and
  with friction (mu = 0.5).

Differences are reported as max over grains of |Δx| [d], |Δv| [d/tau], |Δω| [1/tau].
"""

from __future__ import annotations

import argparse
import sys
import time
from dataclasses import dataclass

import dem_states
import numpy as np

from granet.testing import lammps
from granet.testing.lammps import restitution, restitution_formula, two_discs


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


#: the LAMMPS coefficients of each law, by granet's name of the law
LAWS = {"hooke": lammps.GranularLaw, "hertz_mindlin": lammps.GranularHertzMindlin}


def compare(
    system: lammps.DiscSystem,
    law: lammps.GranularLaw | lammps.GranularHertzMindlin,
    steps: int,
    time_step: float = 1e-4,
    lmp: str | None = None,
) -> tuple[Difference, lammps.LammpsResult, lammps.DiscSystem]:
    """Advance ``system`` in both codes; returns the differences, the LAMMPS result and granet's
    final system."""
    reference = lammps.run_lammps(system, law, steps, time_step, lmp=lmp)
    final, _, _ = lammps.advance_granet(system, law, steps, time_step)
    difference = Difference(
        position=float(np.abs(final.position - reference.position).max()),
        velocity=float(np.abs(final.velocity - reference.velocity).max()),
        omega=float(np.abs(final.omega - reference.omega).max()),
        moved=float(np.linalg.norm(reference.position - system.position, axis=1).max()),
    )
    return difference, reference, final


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=512, help="grains in the dense packing")
    parser.add_argument("--steps", type=int, default=2000, help="steps of the dense runs")
    parser.add_argument("--stir", type=float, default=0.1, help="stirring speed [d/tau]")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--law", choices=sorted(LAWS), default="hooke", help="the contact law")
    parser.add_argument(
        "--packing",
        action="append",
        default=[],
        help="also compare on this granet packing file (walls held fixed), stirred and as is",
    )
    args = parser.parse_args(argv)
    lmp = lammps.find_lmp()
    if lmp is None:
        print("LAMMPS not found: pip install '.[bench]' or set GRANET_LMP", file=sys.stderr)
        return 2
    started = time.perf_counter()
    print(HEADER)
    law_of = LAWS[args.law]
    law = law_of()
    collision_steps = 600  # the contact lasts ~ 0.008 tau = 80 steps; 0.05 d gap closes in 250
    head_on = two_discs()
    diff, reference, final = compare(head_on, law, collision_steps, lmp=lmp)
    print(diff.row("head-on", 2, collision_steps, law.friction))
    lines = [
        f"restitution head-on: LAMMPS {restitution(head_on, reference.system(head_on)):.6f}, "
        f"granet {restitution(head_on, final):.6f}"
    ]
    if args.law == "hooke":
        lines[0] += f", formula {restitution_formula(law, 1.0, head_on.mass[1]):.6f}"
    oblique = two_discs(impact_parameter=0.3, spin=3.0)
    diff, _, _ = compare(oblique, law, collision_steps, lmp=lmp)
    print(diff.row("oblique", 2, collision_steps, law.friction))
    dense = lammps.stir(lammps.dense_packing(args.n, seed=args.seed), args.stir, args.seed)
    for friction in (0.0, 0.5):
        friction_law = law_of(friction=friction)
        diff, _, _ = compare(dense, friction_law, args.steps, lmp=lmp)
        print(diff.row("dense, stirred", dense.n, args.steps, friction))
    still = lammps.dense_packing(args.n, seed=args.seed)
    diff, _, _ = compare(still, law, args.steps, lmp=lmp)
    print(diff.row("dense, as is", still.n, args.steps, law.friction))
    for path in args.packing:
        packing = dem_states.packing_system(path)
        for label, system in (
            ("packing, stir", lammps.stir(packing, args.stir, args.seed)),
            ("packing, as is", packing),
        ):
            for friction in (0.0, 0.5):
                friction_law = law_of(friction=friction)
                diff, _, _ = compare(system, friction_law, args.steps, lmp=lmp)
                print(diff.row(label, system.n, args.steps, friction))
        lines.append(f"packing file {path}: {packing.n} grains, {int(packing.fixed.sum())} walls")
    print()
    print("\n".join(lines))
    statistics = lammps.contact_statistics(still)
    print(f"law: {args.law}, LAMMPS {' / '.join(law.pair_lines())}")
    print(
        f"dense state: {still.n} grains, {int(still.fixed.sum())} fixed, mean overlap "
        f"{statistics['mean_overlap']:.2e} d, {statistics['contacts_per_bulk_grain']:.2f} "
        f"contacts per bulk grain, stirred at {args.stir} d/tau (seed {args.seed})"
    )
    print(f"({time.perf_counter() - started:.1f} s)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
