"""DEM speed: granet.dem.advance against LAMMPS on the same states, in the same run.

    .venv/bin/python benchmarks/dem/speed.py          # all sizes, gas, compile, protocol
    .venv/bin/python benchmarks/dem/speed.py --sizes 512 2048 --steps 2000 --no-protocol

Cost is reported in ns per particle-step: wall time of the timed run / (steps × N), N counting
every grain (the fixed edge grains too: both codes compute their contacts, neither moves them).

* dense: a jammed packing at packing fraction 0.82 (sample A's composition;
  granet.testing.lammps.dense_packing: built by LAMMPS in a periodic box, edge grains then
  fixed), N = --sizes.
* gas: discs at packing fraction 0.1 in a square of fixed wall discs, Gaussian velocities of
  std 1 d/tau (dem_states.dilute_gas), N = --gas-n.

Both codes run ``--warmup`` untimed steps first (granet: numba compilation and a first call;
LAMMPS: its atom sort, done every 1000 steps), then ``--steps`` timed steps from there, best of
``--repeats``, the two codes alternating. LAMMPS: one MPI rank, one OpenMP thread, ``-sf omp``
(``gran/hooke/history/omp``; 5-10 % faster than the plain style with one thread here, and there is
no ``opt`` variant; ``--lammps-suffix plain`` for the plain one), its own "Loop time". granet:
wall time of one ``advance`` call (its set-up and first list build included), with
NUMBA_NUM_THREADS=--threads.
Both wall and CPU times are reported (LAMMPS: Loop time x its "% CPU use"; granet: process
time): on a shared machine the CPU-time ratio is the steadier one.

``--compile`` times the first ``advance`` of a fresh process with an empty numba cache (compile)
and with the cache filled (load); the protocol part runs ``simulate_packing`` for sample A at
``--protocol-n`` (what ``granet simulate --sample A --n 2048 --seed 0`` runs) and reports its wall
time, step count and steps per phase (``--no-protocol`` skips it).
"""

from __future__ import annotations

import argparse
import os
import sys


def _early_threads(argv: list[str]) -> None:
    # numba reads NUMBA_NUM_THREADS at import: set it before anything imports granet
    threads = "1"
    for k, arg in enumerate(argv):
        if arg == "--threads" and k + 1 < len(argv):
            threads = argv[k + 1]
        elif arg.startswith("--threads="):
            threads = arg.split("=", 1)[1]
    os.environ.setdefault("NUMBA_NUM_THREADS", threads)


_early_threads(sys.argv[1:])

import json  # noqa: E402
import platform  # noqa: E402
import subprocess  # noqa: E402
import tempfile  # noqa: E402
import textwrap  # noqa: E402
import time  # noqa: E402
from datetime import UTC, datetime  # noqa: E402
from pathlib import Path  # noqa: E402

import dem_states  # noqa: E402

from granet.testing import lammps  # noqa: E402


def machine() -> dict:
    """nproc, CPU model, Python, date: printed with every result."""
    model = "unknown"
    try:
        with open("/proc/cpuinfo") as cpuinfo:
            for line in cpuinfo:
                if line.startswith("model name"):
                    model = line.split(":", 1)[1].strip()
                    break
    except OSError:
        pass
    return {
        "nproc": os.cpu_count(),
        "cpu": model,
        "python": platform.python_version(),
        "date": datetime.now(UTC).strftime("%Y-%m-%d %H:%M UTC"),
        "numba_threads": os.environ.get("NUMBA_NUM_THREADS"),
        "granet_commit": _granet_commit(),
    }


def _granet_commit() -> str:
    try:
        from granet.provenance import git_commit

        return git_commit()
    except ImportError:
        return "unknown"


def time_granet(system, law, steps: int, warmup: int, time_step: float):
    """(wall seconds, CPU seconds, contacts) of one ``advance`` of ``steps`` steps, started from
    the state after ``warmup``."""
    from granet.dem import advance

    granet_law = lammps.granet_law(law)
    state = lammps.granet_state(system)
    if warmup:
        state, _ = advance(state, granet_law, warmup, time_step)
    started = time.perf_counter()
    cpu_started = time.process_time()
    state, contacts = advance(state, granet_law, steps, time_step)
    cpu = time.process_time() - cpu_started
    return time.perf_counter() - started, cpu, contacts


def time_lammps(system, law, steps: int, warmup: int, time_step: float, suffix: str | None):
    """LAMMPS' Loop time of the timed run (after a warm-up run of ``warmup`` steps)."""
    result = lammps.run_lammps(
        system,
        law,
        steps,
        time_step,
        warmup_steps=warmup,
        suffix=suffix,
        threads=1,
        read_back=False,
    )
    return result


def bench_case(name, system, law, args) -> dict:
    """Best-of-repeats timings of one state in both codes."""
    granet_wall = granet_cpu = lammps_cpu = float("inf")
    lammps_best = None
    for _ in range(args.repeats):
        result = time_lammps(system, law, args.steps, args.warmup, args.time_step, args.suffix)
        if lammps_best is None or result.loop_seconds < lammps_best.loop_seconds:
            lammps_best = result
        lammps_cpu = min(lammps_cpu, result.loop_seconds * result.cpu_fraction)
        wall, cpu, contacts = time_granet(system, law, args.steps, args.warmup, args.time_step)
        granet_wall = min(granet_wall, wall)
        granet_cpu = min(granet_cpu, cpu)
    per = 1e9 / (args.steps * system.n)
    row = {
        "case": name,
        "n": system.n,
        "fixed": int(system.fixed.sum()),
        "steps": args.steps,
        "lammps_ns": lammps_best.loop_seconds * per,
        "lammps_cpu_ns": lammps_cpu * per,
        "lammps_pair_fraction": lammps_best.pair_seconds / lammps_best.loop_seconds,
        "lammps_neighbour_builds": lammps_best.neighbour_builds,
        "granet_ns": granet_wall * per,
        "granet_cpu_ns": granet_cpu * per,
        "contacts_at_end": len(contacts),
    }
    row["ratio"] = row["granet_ns"] / row["lammps_ns"]
    row["cpu_ratio"] = row["granet_cpu_ns"] / row["lammps_cpu_ns"]
    return row


COMPILE_PROBE = textwrap.dedent(
    """
    import time
    t0 = time.perf_counter()
    import numpy as np
    from granet.dem import ContactLaw, State, advance
    t1 = time.perf_counter()
    position = np.array([[0.0, 0.0], [0.99, 0.0], [0.5, 0.9], [-5.0, -5.0]])
    state = State.create(position, 0.5, fixed=[False, False, False, True])
    for law in (ContactLaw(), ContactLaw(damping="reduced_mass", limit_damping=False)):
        advance(state, law, 10, 1e-4)
    t2 = time.perf_counter()
    print(t1 - t0, t2 - t1)
    """
)


def compile_times() -> dict:
    """First-call seconds of a fresh process, with an empty and then a filled numba cache."""
    with tempfile.TemporaryDirectory(prefix="granet-numba-cache-") as cache:
        environment = dict(os.environ, NUMBA_CACHE_DIR=cache)
        out = {}
        for label in ("cold", "cached"):
            done = subprocess.run(
                [sys.executable, "-c", COMPILE_PROBE],
                capture_output=True,
                text=True,
                env=environment,
                check=True,
            )
            import_seconds, first_call = (float(x) for x in done.stdout.split())
            out[f"import_{label}_s"] = import_seconds
            out[f"first_call_{label}_s"] = first_call
    return out


def protocol_run(n: int, sample: str, seed: int, keep: Path | None = None) -> dict:
    """Wall time, step count and steps per phase of one full protocol: ``simulate_packing`` (the
    function behind ``granet simulate --sample A --n N --seed S``), in this process, after a run at
    N = 64 that compiles the kernels; ``keep``: also write the packing file there."""
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing

    last_step: dict[str, int] = {}

    def record(report: dict) -> None:
        last_step[report["phase"]] = int(report["step"])

    # compile (or load from the cache) every kernel of the protocol first, on a tiny system
    simulate_packing(sample_parameters(sample), 64, seed)
    started = time.perf_counter()
    cpu_started = time.process_time()
    packing = simulate_packing(sample_parameters(sample), n, seed, progress=record)
    cpu = time.process_time() - cpu_started
    wall = time.perf_counter() - started
    attrs = dict(packing.attrs)
    if keep is not None:
        from granet.io import write_packing

        write_packing(packing, keep)
    phases, previous = {}, 0
    for phase, step in last_step.items():  # reports arrive in phase order
        # "done" is the last chunk, the one in which the relaxation criterion was met
        name = "relax" if phase == "done" else phase
        phases[name] = phases.get(name, 0) + step - previous
        previous = step
    return {
        "sample": sample,
        "n": n,
        "seed": seed,
        "wall_s": wall,
        "cpu_s": cpu,
        "steps": int(attrs.get("steps", -1)),
        "phase_steps": phases,
        "n_wall": int(attrs.get("n_wall", -1)),
        "packing_fraction": float(attrs.get("packing_fraction", float("nan"))),
        "mean_overlap": float(attrs.get("mean_overlap", float("nan"))),
        "mean_contacts_per_grain": float(attrs.get("mean_contacts_per_grain", float("nan"))),
    }


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[512, 2048, 8192, 32768])
    parser.add_argument("--gas-n", type=int, default=2048, help="gas size (0: no gas case)")
    parser.add_argument("--steps", type=int, default=5000)
    parser.add_argument("--warmup", type=int, default=1000)
    parser.add_argument("--repeats", type=int, default=1)
    parser.add_argument("--time-step", type=float, default=1e-4)
    parser.add_argument("--threads", type=int, default=1, help="granet numba threads")
    parser.add_argument(
        "--lammps-suffix",
        dest="suffix",
        default="omp",
        help="LAMMPS accelerator suffix, 'plain' for none (default omp: with one thread it was "
        "5-10 %% faster than plain here; gran styles have no opt variant)",
    )
    parser.add_argument("--no-compile", dest="compile", action="store_false")
    parser.add_argument("--no-protocol", dest="protocol", action="store_false")
    parser.add_argument("--protocol-n", type=int, default=2048)
    parser.add_argument("--protocol-output", type=Path, help="keep the protocol's packing there")
    parser.add_argument("--json", type=Path, help="also write the results there")
    args = parser.parse_args(argv)
    if args.suffix in ("plain", "none", ""):
        args.suffix = None
    if lammps.find_lmp() is None:
        print("LAMMPS not found: pip install '.[bench]' or set GRANET_LMP", file=sys.stderr)
        return 2
    info = machine()
    print(f"machine: {info}")
    results: dict = {"machine": info, "args": {k: str(v) for k, v in vars(args).items()}}
    law = lammps.GranularLaw()  # the paper's law in LAMMPS' damping convention
    rows = []
    print(
        "| case  |     N | fixed | steps | LAMMPS ns | granet ns | ratio (wall) | "
        "LAMMPS CPU ns | granet CPU ns | ratio (CPU) | LAMMPS pair % | LAMMPS builds |"
    )
    print("|---|---|---|---|---|---|---|---|---|---|---|---|")
    cases = [("dense", n) for n in args.sizes]
    if args.gas_n:
        cases.append(("gas", args.gas_n))
    for name, n in cases:
        if name == "dense":
            system = lammps.dense_packing(n)
        else:
            system = dem_states.dilute_gas(n)
        row = bench_case(name, system, law, args)
        rows.append(row)
        print(
            f"| {name:<5} | {row['n']:>5} | {row['fixed']:>5} | {row['steps']:>5} | "
            f"{row['lammps_ns']:9.1f} | {row['granet_ns']:9.1f} | {row['ratio']:12.2f} | "
            f"{row['lammps_cpu_ns']:13.1f} | {row['granet_cpu_ns']:13.1f} | "
            f"{row['cpu_ratio']:11.2f} | {100 * row['lammps_pair_fraction']:13.0f} | "
            f"{row['lammps_neighbour_builds']:>13} |",
            flush=True,
        )
    results["cases"] = rows
    dense = {row["n"]: row for row in rows if row["case"] == "dense"}
    if 2048 in dense and 32768 in dense:
        growth = dense[32768]["granet_cpu_ns"] / dense[2048]["granet_cpu_ns"]
        lammps_growth = dense[32768]["lammps_cpu_ns"] / dense[2048]["lammps_cpu_ns"]
        results["growth_2048_to_32768"] = {"granet": growth, "lammps": lammps_growth}
        print(
            f"CPU cost per particle-step 2048 -> 32768: granet x{growth:.2f}, "
            f"LAMMPS x{lammps_growth:.2f}"
        )
    if args.compile:
        compile_info = compile_times()
        results["compile"] = compile_info
        print(
            "numba: first advance in a fresh process "
            f"{compile_info['first_call_cold_s']:.1f} s with an empty cache (compile), "
            f"{compile_info['first_call_cached_s']:.2f} s cached; import "
            f"{compile_info['import_cold_s']:.2f} s / {compile_info['import_cached_s']:.2f} s"
        )
    if args.protocol:
        protocol = protocol_run(args.protocol_n, "A", 0, args.protocol_output)
        results["protocol"] = protocol
        print(
            f"protocol: simulate_packing(sample A, n={protocol['n']}, seed=0): "
            f"{protocol['wall_s']:.1f} s wall ({protocol['cpu_s']:.1f} s CPU), "
            f"{protocol['steps']} steps "
            f"({protocol['phase_steps']}), {protocol['n_wall']} wall grains, packing fraction "
            f"{protocol['packing_fraction']:.4f}, mean overlap {protocol['mean_overlap']:.2e} d, "
            f"{protocol['mean_contacts_per_grain']:.2f} contacts per grain"
        )
    if args.json:
        args.json.write_text(json.dumps(results, indent=2) + "\n")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
