"""The protocol kernel of another checkout against this one, on the same trajectory, in one run.

    .venv/bin/python benchmarks/dem/protocol_ab.py --before <checkout>/src [--n 2048]
        [--settle 5000] [--steps 1000] [--rounds 9] [--cells square periodic]

For each cell, two worker processes, one importing granet from ``--before`` and one from this
checkout, start the same protocol (sample A under the servo rule at P* = 100 m g/d, with a
kinetic-energy tolerance it cannot reach, so that it never stops), run it until the servo holds
the pressure at the target (the relax phase), then ``--settle`` steps more. Then, ``--rounds``
times, each worker continues its run by ``--steps`` steps and reports the process CPU time of
that call, the two taking turns (which goes first alternates). The two checkouts give the same
packings bit for bit (benchmarks/dem/law_bit_identity.py), so both run the same steps of the same
trajectory in every round: the same work. A third pair times ``granet.dem.advance`` of
``--steps`` steps from the walled state (walls as fixed grains) in each round.

Printed: the CPU ns per particle-step (N bulk grains) of each, best and median, and the median
(min-max) of the per-round ratios after/before, the figure a shared machine leaves meaningful at
the few-percent level. Workers run with NUMBA_NUM_THREADS=1; the first call of each compiles (or
loads its cache) before the rounds.
"""

from __future__ import annotations

import argparse
import os
import statistics
import subprocess
import sys
import time
from pathlib import Path

#: the servo protocol at P* = 100 (tests/dem/protocols.py), never jamming
SERVO = {
    "stopping": "servo",
    "target_pressure": 100.0,
    "wall_speed": 2.0,
    "kinetic_energy_tolerance": 1e-300,
}


def _start(cell: str, n: int, seed: int):
    """(params, run) of a fresh protocol for ``cell``, in whichever interface the granet that
    this worker imports has (a run class per cell before the one driver)."""
    import granet.dem.periodic as periodic
    from granet.dem import sample_parameters
    from granet.dem.protocol import start_protocol

    params = sample_parameters("A", {**SERVO, "cell": cell})
    if cell == "periodic" and hasattr(periodic, "start_periodic"):
        return params, periodic.start_periodic(params, n, seed)
    return params, start_protocol(params, n, seed)


def worker(cell: str, n: int, seed: int, settle: int) -> None:
    """Answer 'run K' with the CPU seconds of K more steps of the run ('advance K': of advance
    from the settled state), until 'quit'."""
    from granet.dem import ContactLaw, advance
    from granet.dem.protocol import RELAX

    params, run = _start(cell, n, seed)
    while not (run.servo and run.phase == RELAX):
        status, _ = run.run(params.check_interval)
        if status != 0 or run.steps > params.max_steps:
            raise RuntimeError(f"the protocol stopped before the relax phase (status {status})")
    if run.run(settle)[0] != 0:
        raise RuntimeError("the protocol stopped under the servo")
    state = run.state()
    law = ContactLaw.from_parameters(params)
    run.run(10)  # compile or load the kernels
    advance(state, law, 10, params.time_step, neighbour_skin=params.neighbour_skin)
    print("ready", flush=True)
    for line in sys.stdin:
        command, *argument = line.split()
        if command == "quit":
            return
        steps = int(argument[0])
        started = time.process_time()
        if command == "run":
            status, _ = run.run(steps)
            if status != 0:
                raise RuntimeError(f"the protocol stopped (status {status})")
        else:
            advance(state, law, steps, params.time_step, neighbour_skin=params.neighbour_skin)
        print(time.process_time() - started, flush=True)


class Worker:
    def __init__(self, source: Path, cell: str, args):
        env = dict(os.environ, PYTHONPATH=str(source), NUMBA_NUM_THREADS="1")
        command = [sys.executable, __file__, "--worker", cell, str(args.n), str(args.seed),
                   str(args.settle)]  # fmt: skip
        self.process = subprocess.Popen(
            command, env=env, stdin=subprocess.PIPE, stdout=subprocess.PIPE, text=True
        )
        if self.process.stdout.readline().strip() != "ready":
            raise RuntimeError(f"the worker on {source} did not start")

    def time(self, command: str, steps: int) -> float:
        self.process.stdin.write(f"{command} {steps}\n")
        self.process.stdin.flush()
        return float(self.process.stdout.readline())

    def close(self) -> None:
        self.process.stdin.write("quit\n")
        self.process.stdin.flush()
        self.process.wait()


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--before", type=Path, help="src folder of the checkout (required)")
    parser.add_argument(
        "--after", type=Path, default=Path(__file__).resolve().parents[2] / "src",
        help="src folder of the other checkout (default: this one)",
    )  # fmt: skip
    parser.add_argument("--n", type=int, default=2048, help="bulk grains")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument("--settle", type=int, default=5000)
    parser.add_argument("--steps", type=int, default=1000, help="timed steps per call")
    parser.add_argument("--rounds", type=int, default=9)
    parser.add_argument("--cells", nargs="*", default=["square", "periodic"])
    parser.add_argument("--worker", nargs=4, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    if args.worker:
        cell, n, seed, settle = args.worker
        worker(cell, int(n), int(seed), int(settle))
        return 0
    if args.before is None:
        parser.error("--before is required")
    after = args.after
    print(f"before: {args.before}; after: {after}; N = {args.n}, {args.steps} steps per call")
    print("| cell | timed | before CPU ns best / median | after best / median | "
          "after/before, median of rounds (min-max) |")  # fmt: skip
    print("|---|---|---|---|---|")
    for cell in args.cells:
        workers = {"before": Worker(args.before, cell, args), "after": Worker(after, cell, args)}
        timed = [("run", "protocol")] + ([("advance", "advance")] if cell != "periodic" else [])
        for command, label in timed:
            costs = {"before": [], "after": []}
            for round_ in range(args.rounds):
                order = ("before", "after") if round_ % 2 == 0 else ("after", "before")
                for name in order:
                    seconds = workers[name].time(command, args.steps)
                    costs[name].append(seconds * 1e9 / (args.steps * args.n))
            ratios = [a / b for a, b in zip(costs["after"], costs["before"], strict=True)]
            print(
                f"| {cell} | {label} | {min(costs['before']):.1f} / "
                f"{statistics.median(costs['before']):.1f} | {min(costs['after']):.1f} / "
                f"{statistics.median(costs['after']):.1f} | {statistics.median(ratios):.3f} "
                f"({min(ratios):.3f}-{max(ratios):.3f}) |",
                flush=True,
            )
        for process in workers.values():
            process.close()
    return 0


if __name__ == "__main__":
    sys.exit(main())
