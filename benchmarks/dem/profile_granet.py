"""Where granet.dem.advance spends its time, kernel by kernel, on the benchmark states.

    .venv/bin/python benchmarks/dem/profile_granet.py --sizes 2048 --steps 2000

It prepares the arrays the way ``advance`` does (spatial order, Verlet list) and times, separately,
the pieces of one step called in a compiled loop: the pair force (``contact_forces``, per-pair
outputs off as inside a run), the fused half kick + drift + list-expiry check (``kick_drift``) and
the second half kick, plus one list rebuild and the Python-side set-up and tear-down of
``advance`` (``steps = 0``). Reports ns per particle-step of each and of the full ``advance``, in
CPU time of this process. It reads granet.dem's internal kernels: a diagnostic for the engine, not
an interface.
"""

from __future__ import annotations

import os
import sys

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import argparse  # noqa: E402
import time  # noqa: E402

import dem_states  # noqa: E402
import numpy as np  # noqa: E402
from numba import njit  # noqa: E402

from granet.dem.integrate import half_kick, kick_drift  # noqa: E402
from granet.dem.law import contact_forces  # noqa: E402
from granet.testing import lammps  # noqa: E402


@njit
def _loop_forces(steps, position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs,
                 history, normal, tangential, law, time_step, force, torque):  # fmt: skip
    for _ in range(steps):
        contact_forces(
            position, velocity, omega, radius, mass, pair_i, pair_j, n_pairs, history,
            normal, tangential, law, time_step, True, False, force, torque,
        )  # fmt: skip


@njit
def _loop_integrate(steps, position, velocity, omega, force, torque, velocity_kick, omega_kick,
                    moving, time_step, reference, half_skin):  # fmt: skip
    expired = 0
    for _ in range(steps):
        expired += kick_drift(
            position, velocity, omega, force, torque, velocity_kick, omega_kick, moving, True,
            time_step, reference, half_skin,
        )  # fmt: skip
        half_kick(velocity, omega, force, torque, velocity_kick, omega_kick, moving, True)
    return expired


def profile(system: lammps.DiscSystem, steps: int, time_step: float = 1e-4) -> dict:
    """ns per particle-step of each piece (see module docstring) for one state."""
    from granet.dem import advance
    from granet.dem.integrate import pairs_with_history, permuted
    from granet.dem.neighbours import build_pairs, spatial_order

    law = lammps.granet_law(lammps.GranularLaw())
    state = lammps.granet_state(system)
    skin = 0.2
    per = 1e9 / (steps * system.n)
    advance(state, law, 10, time_step)  # compile everything once
    started = time.process_time()
    advance(state, law, steps, time_step)
    full = (time.process_time() - started) * per
    started = time.process_time()
    for _ in range(5):
        advance(state, law, 0, time_step)
    overhead = (time.process_time() - started) / 5 * 1e9 / system.n
    order = spatial_order(state.position, 2.0 * float(state.radius.max()) + skin)
    work = permuted(state, order)
    pair_i, pair_j, row_start, n_pairs, history = pairs_with_history(work, skin)
    force = np.zeros((work.n, 2))
    torque = np.zeros(work.n)
    normal = np.zeros(pair_i.shape[0])
    tangential = np.zeros(pair_i.shape[0])
    arguments = (work.position, work.velocity, work.omega, work.radius, work.mass, pair_i,
                 pair_j, n_pairs, history, normal, tangential, law.kernel_parameters(), time_step,
                 force, torque)  # fmt: skip
    _loop_forces(1, *arguments)
    started = time.process_time()
    _loop_forces(steps, *arguments)
    forces = (time.process_time() - started) * per
    gap = work.position[pair_i[:n_pairs]] - work.position[pair_j[:n_pairs]]
    reach = work.radius[pair_i[:n_pairs]] + work.radius[pair_j[:n_pairs]]
    touching = int(np.count_nonzero(np.einsum("ij,ij->i", gap, gap) < reach**2))
    moving = np.flatnonzero(~work.fixed).astype(np.int64)
    kicks = (
        work.velocity, work.omega, force * 0.0, torque * 0.0, 0.5 * time_step / work.mass,
        0.5 * time_step / work.inertia, moving, time_step, work.position.copy(), 0.1,
    )  # fmt: skip
    _loop_integrate(1, work.position.copy(), *kicks)
    started = time.process_time()
    _loop_integrate(steps, work.position.copy(), *kicks)
    integrate = (time.process_time() - started) * per
    build_pairs(work.position, work.radius, work.fixed, skin, 8 * work.n)
    started = time.process_time()
    for _ in range(5):
        build_pairs(work.position, work.radius, work.fixed, skin, 8 * work.n)
    rebuild = (time.process_time() - started) / 5 * 1e9 / system.n
    return {
        "n": system.n,
        "pairs_listed": int(n_pairs),
        "pairs_touching": touching,
        "advance_ns": full,
        "contact_forces_ns": forces,
        "kicks_drift_expiry_ns": integrate,
        "setup_teardown_ns_per_grain_per_call": overhead,
        "one_rebuild_ns_per_grain": rebuild,
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[512, 2048, 8192])
    parser.add_argument("--gas-n", type=int, default=0)
    parser.add_argument("--steps", type=int, default=2000)
    args = parser.parse_args(argv)
    cases = [("dense", n, lammps.dense_packing(n)) for n in args.sizes]
    if args.gas_n:
        cases.append(("gas", args.gas_n, dem_states.dilute_gas(args.gas_n)))
    print(
        "| case  |     N | pairs listed | touching | advance ns | contact_forces ns | "
        "kicks+drift+check ns | set-up+tear-down ns/grain/call | one rebuild ns/grain |"
    )
    print("|---|---|---|---|---|---|---|---|---|")
    for name, n, system in cases:
        row = profile(system, args.steps)
        print(
            f"| {name} | {n} | {row['pairs_listed']} | {row['pairs_touching']} | "
            f"{row['advance_ns']:.1f} | {row['contact_forces_ns']:.1f} | "
            f"{row['kicks_drift_expiry_ns']:.1f} | "
            f"{row['setup_teardown_ns_per_grain_per_call']:.0f} | "
            f"{row['one_rebuild_ns_per_grain']:.0f} |",
            flush=True,
        )
    return 0


if __name__ == "__main__":
    sys.exit(main())
