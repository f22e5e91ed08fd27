"""What a listed pair costs the pair kernel, open against touching: the kernel on the full Verlet
list and on the list of its touching pairs alone, alternating, in one process.

    .venv/bin/python benchmarks/dem/pair_cost_split.py [--sizes 2048 8192] [--periodic]

The state is that of ``pair_kernel_ab.py`` (the stirred LAMMPS dense packing, the paper's law in
LAMMPS' damping convention, reduced masses per pair). The touching-only list holds the same
touching pairs in the same order, so it gives the same forces, bit for bit (checked): the open
pairs add nothing but their cost. Reported: CPU ns per touching pair on each list (best and
median of ``--rounds``), and what an open pair costs, (full − touching-only) / open pairs, its
test, its zeroed spring and the mispredicted branch of a pair that is open one time in three.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time

import numpy as np
from numba import njit

from granet.dem.integrate import listed_pair_masses, pairs_with_history, permuted
from granet.dem.law import listed_contact_forces
from granet.dem.neighbours import box_array, spatial_order, wrap_positions
from granet.testing import lammps


@njit
def kernel_loop(steps, position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
                normal, tangential, law, force, torque, pair_mass, box):  # fmt: skip
    for _ in range(steps):
        listed_contact_forces(
            position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history, normal,
            tangential, law, 1e-4, True, False, force, torque, pair_mass, True, box,
        )  # fmt: skip


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[2048, 8192])
    parser.add_argument("--steps", type=int, default=200)
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--periodic", action="store_true")
    args = parser.parse_args(argv)
    print("| N | listed | touching | full list: ns per touching pair, best / median | "
          "touching only | an open pair costs, ns (median of rounds) | same forces |")  # fmt: skip
    print("|---|---|---|---|---|---|---|")
    for n in args.sizes:
        system = lammps.stir(lammps.dense_packing(n, seed=1, periodic=args.periodic), 0.1, seed=1)
        state = lammps.granet_state(system)
        box = None
        if args.periodic:
            box = box_array(system.box)
            wrap_positions(state.position, box)
        order = spatial_order(state.position, 2.0 * float(state.radius.max()) + 0.2)
        work = permuted(state, order)
        pair_i, pair_j, _, n_pairs, history = pairs_with_history(work, 0.2, box)
        pair_i, pair_j = pair_i[:n_pairs], pair_j[:n_pairs]
        gap = work.position[pair_i] - work.position[pair_j]
        if box is not None:
            length = box[2:4]
            gap -= length * np.round(gap / length)
        reach = work.radius[pair_i] + work.radius[pair_j]
        touching = np.einsum("ij,ij->i", gap, gap) < reach**2
        law = lammps.granet_law(lammps.GranularLaw()).kernel_parameters()
        lists = {
            "full": (pair_i, pair_j, history[:n_pairs]),
            "touching": (pair_i[touching], pair_j[touching], history[:n_pairs][touching]),
        }
        runs = {}
        for label, (pi, pj, hist) in lists.items():
            pi = np.ascontiguousarray(pi)
            pj = np.ascontiguousarray(pj)
            pair_mass = listed_pair_masses(work.mass, pi, pj, pi.size, True)
            arguments = [
                work.position, work.velocity, work.omega, work.radius, work.mass, pi, pj,
                pi.size, np.ascontiguousarray(hist), np.zeros(pi.size), np.zeros(pi.size), law,
                np.zeros((work.n, 2)), np.zeros(work.n), pair_mass, box,
            ]  # fmt: skip
            kernel_loop(1, *arguments)
            runs[label] = arguments
        same = np.array_equal(runs["full"][12], runs["touching"][12]) and np.array_equal(
            runs["full"][13], runs["touching"][13]
        )
        count = int(np.count_nonzero(touching))
        open_pairs = n_pairs - count
        times = {"full": [], "touching": []}
        for _ in range(args.rounds):
            for label in ("full", "touching"):
                started = time.process_time()
                kernel_loop(args.steps, *runs[label])
                times[label].append((time.process_time() - started) * 1e9 / args.steps)
        per_open = [
            (full - alone) / open_pairs
            for full, alone in zip(times["full"], times["touching"], strict=True)
        ]
        full = [t / count for t in times["full"]]
        alone = [t / count for t in times["touching"]]
        print(
            f"| {n} | {n_pairs} | {count} | {min(full):.2f} / {statistics.median(full):.2f} | "
            f"{min(alone):.2f} / {statistics.median(alone):.2f} | "
            f"{statistics.median(per_open):.2f} | {'yes' if same else 'NO'} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
