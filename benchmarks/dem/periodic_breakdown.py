"""Where the CPU time of a periodic ``advance`` goes: the pair kernel against the rest.

    .venv/bin/python benchmarks/dem/periodic_breakdown.py [--n 8192] [--steps 2000] [--repeats 5]

On the dense periodic state of benchmarks/dem/periodic_cost.py (the LAMMPS-built packing of
granet.testing.lammps.dense_packing(N, periodic=True), cached), three timings per repeat, CPU
ns per particle-step (process time / (steps x N), NUMBA_NUM_THREADS=1):

* ``advance``: the whole call of ``steps`` steps (as periodic_cost.py times it);
* ``set-up``: ``advance`` of 0 steps (checks, wrap, spatial sort, first list build, the
  set-up force evaluation, contacts and history out), spread over ``steps`` steps;
* ``per-grain passes``: ``steps`` times the per-grain work of a step (the zeroing of forces and
  torques and the fused kick-kick-drift pass with its Verlet-list check) on the same arrays.

The pair kernel (granet.dem.law.listed_contact_forces) and the rare list rebuilds are the rest:
advance − set-up − per-grain passes, also given per contact.
"""

from __future__ import annotations

import os

os.environ.setdefault("NUMBA_NUM_THREADS", "1")  # before anything imports numba

import argparse  # noqa: E402
import statistics  # noqa: E402
import time  # noqa: E402
from datetime import UTC, datetime  # noqa: E402

import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from granet.dem import advance  # noqa: E402
from granet.dem.integrate import kick_kick_drift  # noqa: E402
from granet.provenance import git_commit  # noqa: E402
from granet.testing import lammps  # noqa: E402


@njit(cache=True)
def per_grain_passes(steps, position, velocity, omega, force, torque, kick, turn, moving, ref):
    """``steps`` times: forces and torques zeroed, then the fused kick-kick-drift pass."""
    for _ in range(steps):
        for i in range(force.shape[0]):
            force[i, 0] = 0.0
            force[i, 1] = 0.0
            torque[i] = 0.0
        kick_kick_drift(
            position, velocity, omega, force, torque, kick, turn, moving, True, 1e-4, ref, 0.1
        )


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=8192)
    parser.add_argument("--steps", type=int, default=2000)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--time-step", type=float, default=1e-4)
    args = parser.parse_args(argv)
    system = lammps.dense_packing(args.n, seed=1, periodic=True)
    law = lammps.granet_law(lammps.GranularLaw())
    state = lammps.granet_state(system)
    n = state.n
    per = 1e9 / (args.steps * n)
    _, contacts = advance(state, law, 10, args.time_step, box=system.box)  # compile / load
    arrays = (
        state.position.copy(), np.zeros((n, 2)), np.zeros(n), np.zeros((n, 2)), np.zeros(n),
        np.full(n, 0.5 * args.time_step), np.full(n, 0.5 * args.time_step),
        np.arange(n, dtype=np.int64), state.position.copy(),
    )  # fmt: skip
    per_grain_passes(1, *arrays)
    print(
        f"{datetime.now(UTC):%Y-%m-%d %H:%M UTC}, granet {git_commit()}, load "
        f"{os.getloadavg()[0]:.2f}; N = {n}, {args.steps} steps, {len(contacts)} contacts"
    )
    rows: dict[str, list[float]] = {"advance": [], "set-up": [], "per-grain passes": []}
    for _ in range(args.repeats):
        started = time.process_time()
        advance(state, law, args.steps, args.time_step, box=system.box)
        rows["advance"].append((time.process_time() - started) * per)
        started = time.process_time()
        advance(state, law, 0, args.time_step, box=system.box)
        rows["set-up"].append((time.process_time() - started) * per)
        started = time.process_time()
        per_grain_passes(args.steps, *arrays)
        rows["per-grain passes"].append((time.process_time() - started) * per)
    medians = {name: statistics.median(values) for name, values in rows.items()}
    for name, values in rows.items():
        print(f"{name}: median {medians[name]:.2f} CPU ns per particle-step "
              f"({', '.join(f'{v:.2f}' for v in values)})")  # fmt: skip
    rest = medians["advance"] - medians["set-up"] - medians["per-grain passes"]
    print(
        f"pair kernel and list rebuilds (the rest): {rest:.2f} CPU ns per particle-step, "
        f"{100 * rest / medians['advance']:.0f} % of advance, "
        f"{rest * n / len(contacts):.2f} ns per contact"
    )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
