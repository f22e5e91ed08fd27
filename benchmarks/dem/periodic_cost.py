"""granet.dem.advance in a periodic box against LAMMPS on the same dense periodic state, one run.

    .venv/bin/python benchmarks/dem/periodic_cost.py [--n 8192] [--steps 2000] [--repeats 3]
        [--warmup 1000] [--stir 0.0] [--lammps-suffix omp]

The state: a jammed packing of N discs of sample A's composition in a periodic square box,
built by LAMMPS (granet.testing.lammps.dense_packing(N, periodic=True): random gas at packing
fraction 0.1, ``fix deform ... remap x`` to 0.82 in 20000 steps, 10000 steps of relaxation,
the paper's law with mu = 0.5; cached). No grain is fixed: every grain is a bulk grain, as in
the periodic protocol. ``--stir`` adds random velocities and spins (std in d/tau) so that
contacts open and slide during the timed run.

Both codes advance the same state with the same law (damping proportional to the reduced mass,
attractive dashpot allowed: LAMMPS gran/hooke/history) and the same skin (0.2 d, list checked
every step), each after ``--warmup`` untimed steps, ``--repeats`` times, alternating:

* LAMMPS: one MPI rank, one OpenMP thread, ``-sf omp`` (gran/hooke/history/omp; ``--lammps-suffix
  plain`` for the plain style), ``boundary p p p``; CPU time = its "Loop time" x its "% CPU use".
* granet: ``advance(state, law, steps, box=(xlo, xhi, ylo, yhi))`` with NUMBA_NUM_THREADS=1;
  CPU time = process time of the call (its set-up, first list build and contacts included).

Cost: CPU ns per particle-step = CPU time / (steps x N). Printed: every repeat, the best of
each code, and the ratio granet / LAMMPS of the bests and the median of the per-repeat ratios
(the calls of one repeat run next to each other: on a shared machine the steadier figure). The
final states are also compared (largest minimum-image difference of the centres after the
timed run). With the plain style they agree to round-off (3e-11 d after 3000 steps at
N = 8192). With ``-sf omp`` they do not (4e-2 d): LAMMPS' ``fix nve/sphere/omp`` turns the
discs with the moment of inertia of a sphere, 2/5 m r², not the 1/2 m r² that ``fix
nve/sphere disc`` asks for (measured: granet given 2/5 m r² agrees with it to 7e-13 d after
1000 steps at N = 512); the work per step is the same, so the timing stands.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # before anything imports numba

import argparse  # noqa: E402
import platform  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from datetime import UTC, datetime  # noqa: E402

import numpy as np  # noqa: E402

from granet.dem import advance  # noqa: E402
from granet.provenance import git_commit  # noqa: E402
from granet.testing import lammps  # noqa: E402


def time_granet(system, law, steps: int, warmup: int, time_step: float):
    """(CPU seconds, final DiscSystem, touching contacts) of one ``advance`` of ``steps`` steps
    in the periodic box, after an untimed advance of ``warmup`` steps."""
    granet_law = lammps.granet_law(law)
    state = lammps.granet_state(system)
    if warmup:
        state, _ = advance(state, granet_law, warmup, time_step, box=system.box)
    started = time.process_time()
    state, contacts = advance(state, granet_law, steps, time_step, box=system.box)
    seconds = time.process_time() - started
    return seconds, lammps.system_of(state, system.box), len(contacts)


def time_lammps(system, law, steps: int, warmup: int, time_step: float, suffix):
    """(CPU seconds of the timed run, final DiscSystem, LammpsResult)."""
    result = lammps.run_lammps(
        system, law, steps, time_step, warmup_steps=warmup, suffix=suffix, threads=1
    )
    return result.loop_seconds * result.cpu_fraction, result.system(system), result


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=8192, help="grains (all of them move)")
    parser.add_argument("--steps", type=int, default=2000, help="timed steps per call")
    parser.add_argument("--warmup", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=3)
    parser.add_argument("--time-step", type=float, default=1e-4)
    parser.add_argument("--stir", type=float, default=0.0, help="added velocity std [d/tau]")
    parser.add_argument("--seed", type=int, default=1, help="LAMMPS placement seed")
    parser.add_argument("--lammps-suffix", dest="suffix", default="omp")
    args = parser.parse_args(argv)
    suffix = None if args.suffix in ("plain", "none", "") else args.suffix
    if lammps.find_lmp() is None:
        print("LAMMPS not found: pip install '.[bench]' or set GRANET_LMP", file=sys.stderr)
        return 2
    system = lammps.dense_packing(args.n, seed=args.seed, periodic=True)
    if args.stir:
        system = lammps.stir(system, args.stir, seed=1)
    law = lammps.GranularLaw()  # the paper's law in LAMMPS' damping convention, mu = 0.5
    print(
        f"{datetime.now(UTC):%Y-%m-%d %H:%M UTC}, granet {git_commit()}, "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, load "
        f"{os.getloadavg()[0]:.2f}; state: LAMMPS dense periodic packing, N = {system.n}, box "
        f"side {system.box[1] - system.box[0]:.4f} d, stir {args.stir}; {args.steps} steps after "
        f"{args.warmup} warm-up steps; LAMMPS suffix {suffix or 'plain'}"
    )
    time_granet(system, law, 10, 0, args.time_step)  # compile / load the kernels
    per = 1e9 / (args.steps * system.n)
    costs: dict[str, list[float]] = {"lammps": [], "granet": []}
    for repeat in range(args.repeats):
        lammps_seconds, lammps_final, result = time_lammps(
            system, law, args.steps, args.warmup, args.time_step, suffix
        )
        granet_seconds, granet_final, touching = time_granet(
            system, law, args.steps, args.warmup, args.time_step
        )
        costs["lammps"].append(lammps_seconds * per)
        costs["granet"].append(granet_seconds * per)
        difference = float(np.abs(lammps.position_difference(lammps_final, granet_final)).max())
        print(
            f"repeat {repeat + 1}: LAMMPS {costs['lammps'][-1]:.1f} CPU ns (loop "
            f"{result.loop_seconds:.2f} s at {100 * result.cpu_fraction:.0f} % CPU, pair "
            f"{100 * result.pair_seconds / result.loop_seconds:.0f} %, "
            f"{result.neighbour_builds} list builds), granet {costs['granet'][-1]:.1f} CPU ns, "
            f"ratio {costs['granet'][-1] / costs['lammps'][-1]:.3f}; {touching} contacts, "
            f"max |dx| between the codes {difference:.2e} d"
            + (" (-sf omp: sphere inertia, see the docstring)" if suffix == "omp" else ""),
            flush=True,
        )
    best = {name: min(values) for name, values in costs.items()}
    paired = statistics.median(g / m for g, m in zip(costs["granet"], costs["lammps"], strict=True))
    print(
        f"best: LAMMPS {best['lammps']:.1f}, granet {best['granet']:.1f} CPU ns per "
        f"particle-step; granet / LAMMPS {best['granet'] / best['lammps']:.3f} (bests), "
        f"{paired:.3f} (median of the per-repeat ratios)"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
