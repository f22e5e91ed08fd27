"""The pair kernel of another checkout against this one, in one process, on the same arrays.

    .venv/bin/python benchmarks/dem/pair_kernel_ab.py --before <checkout>/src [--sizes 2048 8192]

The module ``granet/dem/law.py`` of ``--before`` is loaded under another name next to this
checkout's ``granet.dem.law``; each kernel is called ``--steps`` times in a compiled loop over the
pair list of a LAMMPS-built dense packing (granet.testing.lammps.dense_packing, the paper's law
with damping ~ reduced mass, the reduced masses per pair, as in a run), the two alternating
``--rounds`` times. Reported: the CPU time per particle-step of each (best and median) and the
median of the per-round ratios after/before, the comparison that a shared machine leaves
meaningful at the few-percent level (docs/benchmarks-dem.md). The kernel parameters are what each
checkout's law gives: ``coefficients()`` (a vector) before the named interface,
``kernel_parameters()`` after. ``--periodic``: the LAMMPS packing kept in its periodic box (the
kernel with the minimum image); ``--absolute``: the paper's damping convention (no reduced
masses). After the rounds each kernel is run once more from the same arrays, and whether the two
give the same forces, torques, pair forces and springs, bit for bit, is printed.

The ``--before`` module's compiled kernels are cached in its checkout's ``granet/dem/__pycache__``
under the module name it is loaded with here; numba cannot load them in a process that imports
that checkout as ``granet`` (ModuleNotFoundError), so delete that folder before running the
checkout itself.
"""

from __future__ import annotations

import argparse
import importlib.util
import statistics
import sys
import time
from dataclasses import fields
from pathlib import Path

import numpy as np
from numba import njit

from granet.dem import law as after_law
from granet.dem.integrate import listed_pair_masses, pairs_with_history, permuted
from granet.dem.neighbours import box_array, spatial_order, wrap_positions
from granet.testing import lammps


def load_law(source: Path):
    """The law module of the checkout whose ``src`` folder is ``source``."""
    path = source / "granet" / "dem" / "law.py"
    spec = importlib.util.spec_from_file_location("granet_dem_law_before", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # (dataclasses look their module up there)
    spec.loader.exec_module(module)
    return module


def pair_loop(kernel):
    """A compiled loop of ``steps`` calls of ``kernel`` (a law module's listed_contact_forces)."""

    @njit
    def loop(steps, position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
             normal, tangential, law, time_step, force, torque, pair_mass, box):  # fmt: skip
        for step in range(steps):
            # the pair forces stored at the last call only, as in a run
            if step == steps - 1:
                kernel(
                    position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
                    normal, tangential, law, time_step, True, True, force, torque, pair_mass,
                    True, box,
                )  # fmt: skip
            else:
                kernel(
                    position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
                    normal, tangential, law, time_step, True, False, force, torque, pair_mass,
                    True, box,
                )  # fmt: skip

    return loop


def kernel_parameters(law):
    if hasattr(law, "kernel_parameters"):
        return law.kernel_parameters()
    return law.coefficients()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, required=True, help="src folder of the checkout")
    parser.add_argument("--sizes", type=int, nargs="*", default=[2048, 8192])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=15)
    parser.add_argument("--periodic", action="store_true", help="the packing in its periodic box")
    parser.add_argument("--absolute", action="store_true", help="damping: absolute")
    parser.add_argument("--friction", type=float, default=None, help="replace the law's mu")
    args = parser.parse_args(argv)
    before_law = load_law(args.before)
    print(f"before: {args.before}; after: {Path(after_law.__file__).parents[2]}")
    print("| N | pairs | touching | before CPU ns best / median | after best / median | "
          "after/before, median of rounds |")  # fmt: skip
    print("|---|---|---|---|---|---|")
    for n in args.sizes:
        packing = lammps.dense_packing(n, seed=1, periodic=args.periodic)
        system = lammps.stir(packing, 0.1, seed=1)
        state = lammps.granet_state(system)
        box = None
        if args.periodic:
            box = box_array(system.box)
            wrap_positions(state.position, box)
        order = spatial_order(state.position, 2.0 * float(state.radius.max()) + 0.2)
        work = permuted(state, order)
        pair_i, pair_j, _, n_pairs, history = pairs_with_history(work, 0.2, box)
        pair_mass = listed_pair_masses(work.mass, pair_i, pair_j, n_pairs, not args.absolute)
        force = np.zeros((work.n, 2))
        torque = np.zeros(work.n)
        normal = np.zeros(pair_i.shape[0])
        tangential = np.zeros(pair_i.shape[0])
        runs = {}
        for label, module in (("before", before_law), ("after", after_law)):
            law = lammps.granet_law(lammps.GranularLaw())
            values = {f.name: getattr(law, f.name) for f in fields(law)}
            if args.absolute:
                values["damping"] = "absolute"
            if args.friction is not None:
                values["friction"] = args.friction
            law = module.ContactLaw(**values)
            loop = pair_loop(module.listed_contact_forces)
            arguments = (
                work.position, work.velocity, work.omega, work.radius, work.mass, pair_i,
                pair_j, n_pairs, history.copy(), normal, tangential,
                kernel_parameters(law), 1e-4, force, torque, pair_mass, box,
            )  # fmt: skip
            loop(1, *arguments)  # compile
            runs[label] = (loop, arguments)
        results = {}
        for label, (loop, arguments) in runs.items():
            # the same start for both: a copy of the springs, fresh outputs
            outputs = (history.copy(), np.zeros_like(normal), np.zeros_like(tangential))
            forces = (np.zeros_like(force), np.zeros_like(torque))
            loop(
                args.steps, *arguments[:8], *outputs, *arguments[11:13], *forces,
                *arguments[15:],
            )  # fmt: skip
            results[label] = (*outputs, *forces)
        same = all(
            np.array_equal(a, b) for a, b in zip(results["before"], results["after"], strict=True)
        )
        times = {"before": [], "after": []}
        for _ in range(args.rounds):
            for label in ("before", "after"):
                loop, arguments = runs[label]
                started = time.process_time()
                loop(args.steps, *arguments)
                times[label].append((time.process_time() - started) * 1e9 / (args.steps * n))
        ratios = [a / b for a, b in zip(times["after"], times["before"], strict=True)]
        gap = work.position[pair_i[:n_pairs]] - work.position[pair_j[:n_pairs]]
        reach = work.radius[pair_i[:n_pairs]] + work.radius[pair_j[:n_pairs]]
        touching = int(np.count_nonzero(np.einsum("ij,ij->i", gap, gap) < reach**2))
        print(
            f"| {n} | {n_pairs} | {touching} | {min(times['before']):.2f} / "
            f"{statistics.median(times['before']):.2f} | {min(times['after']):.2f} / "
            f"{statistics.median(times['after']):.2f} | {statistics.median(ratios):.3f} "
            f"({min(ratios):.3f}-{max(ratios):.3f}) | same bits: {'yes' if same else 'NO'}",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
