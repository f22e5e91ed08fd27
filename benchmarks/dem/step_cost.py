"""The packing protocol's cost per particle-step against granet.dem.advance, on the same state.

    .venv/bin/python benchmarks/dem/step_cost.py [--n 2048] [--settle 10000] [--steps 2000]
        [--repeats 5]

The state: the protocol for sample A under the servo rule at P* = 100 m g/d
(``start_protocol(params, n, seed)``, with a kinetic-energy tolerance it cannot reach, so that it
never stops) run until the servo holds the wall pressure at
the target (the relax phase: a dense packing whose grains still move), then ``--settle`` steps
more. From that state, alternately, ``--repeats`` times each:

* protocol: a :class:`granet.dem.protocol.ProtocolRun` continued from the state, its wall control
  included (the servo moves the walls, wall pressure every step, energy checks every
  check_interval steps), ``run(--steps)``;
* held: the same with ``hold=True``: every step of the protocol loop, wall motion and
  pressure included, but the wall speeds stay zero, so the grains follow advance's trajectory bit
  for bit (tests/dem/test_one_step.py): the same work, the loop's own cost compared;
* advance: ``granet.dem.advance(state, law, --steps)`` on the same state (walls as fixed grains
  that do not move).

All start with one force evaluation and a fresh Verlet list, and run the same compiled step
(``granet.dem.integrate.verlet_step``). Cost: process CPU time of the call / (steps × N), N = the
bulk grains (the same N for all, so the ratios do not depend on that choice); a warm-up call of
each compiles first. Printed: every repeat, the best and the median of each, the ratios to
advance (the median over the repeats of the ratio within a repeat, the figure to quote on a
loaded machine; the ratio of the medians; the ratio of the bests), and the touching contacts at
the end of each run (the servo keeps the packing loaded; with the walls still it relaxes a little).
"""

from __future__ import annotations

import argparse
import os
import platform
import statistics
import time

import numpy as np

from granet.dem import ContactLaw, advance, sample_parameters
from granet.dem.integrate import STEPPED, contacts_from_pairs
from granet.dem.protocol import RELAX, ProtocolRun, start_protocol


def servo_state(n: int, seed: int, settle: int):
    """(params, state, cell, control, step) of the protocol ``settle`` steps after it first
    reached the relax phase under the servo."""
    # the servo protocol at P* = 100 (tests/dem/protocols.py), whatever the defaults: the state
    # is one under the servo; a tolerance it cannot reach, so that it never stops
    servo = {"stopping": "servo", "target_pressure": 100.0, "wall_speed": 2.0}
    params = sample_parameters("A", {**servo, "kinetic_energy_tolerance": 1e-12})
    run = start_protocol(params, n, seed)
    while not (run.servo and run.phase == RELAX):
        status, _ = run.run(params.check_interval)
        if status != STEPPED or run.steps > params.max_steps:
            raise RuntimeError(f"the protocol stopped before the relax phase (status {status})")
    status, _ = run.run(settle)
    if status != STEPPED:
        raise RuntimeError(f"the protocol stopped under the servo (status {status})")
    return params, run.state(), run.cell, run.control(), run.steps


def time_protocol(params, state, cell, control, steps: int, hold: bool):
    """(CPU seconds, touching contacts at the end) of ``steps`` protocol steps from the state."""
    run = ProtocolRun(params, state, cell, control=control, hold=hold)
    started = time.process_time()
    status, _ = run.run(steps)
    seconds = time.process_time() - started
    if status != STEPPED or run.steps != steps:
        raise RuntimeError(f"the protocol stopped after {run.steps} steps (status {status})")
    contacts = contacts_from_pairs(run.grains, run.pairs, np.arange(run.grains.radius.size))
    return seconds, len(contacts)


def time_advance(params, state, steps: int):
    """(CPU seconds, touching contacts at the end) of one ``advance`` call on the state."""
    law = ContactLaw.from_parameters(params)
    started = time.process_time()
    _, contacts = advance(
        state, law, steps, params.time_step, neighbour_skin=params.neighbour_skin,
        stability_fraction=params.stability_fraction,
    )  # fmt: skip
    return time.process_time() - started, len(contacts)


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2048, help="bulk grains")
    parser.add_argument("--seed", type=int, default=0)
    parser.add_argument(
        "--settle", type=int, default=10000, help="steps after the relax phase began"
    )
    parser.add_argument("--steps", type=int, default=2000, help="timed steps per call")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)

    params, state, cell, control, at_step = servo_state(args.n, args.seed, args.settle)
    n_bulk = int(np.sum(~state.fixed))
    print(
        f"state: sample A, n = {n_bulk} bulk + {state.n - n_bulk} wall grains, seed {args.seed}, "
        f"protocol step {at_step} (servo on, relax phase); {args.steps} steps per call; "
        f"{platform.processor() or platform.machine()}, {os.cpu_count()} CPUs, "
        f"NUMBA_NUM_THREADS={os.environ.get('NUMBA_NUM_THREADS', 'default')}"
    )
    runs = {
        "protocol": lambda: time_protocol(params, state, cell, control, args.steps, False),
        "held": lambda: time_protocol(params, state, cell, control, args.steps, True),
        "advance": lambda: time_advance(params, state, args.steps),
    }
    time_protocol(params, state, cell, control, 10, False)  # compile / load the kernels
    time_advance(params, state, 10)
    scale = 1e9 / (args.steps * n_bulk)
    costs = {name: [] for name in runs}
    for repeat in range(args.repeats):
        line = []
        for name, call in runs.items():
            seconds, touching = call()
            costs[name].append(seconds * scale)
            line.append(f"{name} {costs[name][-1]:.1f} ns ({touching} contacts)")
        print(f"repeat {repeat + 1}: " + ", ".join(line))
    best = {name: min(values) for name, values in costs.items()}
    median = {name: statistics.median(values) for name, values in costs.items()}
    for name in runs:
        # the machine's load drifts: the ratio within a repeat (calls next to each other) is the
        # steadier figure, its median over the repeats the one to quote
        ratios = [p / a for p, a in zip(costs[name], costs["advance"], strict=True)]
        paired = statistics.median(ratios)
        print(
            f"{name:>8}: best {best[name]:.1f}, median {median[name]:.1f} ns per particle-step "
            f"(CPU); / advance: {paired:.3f} (median of the per-repeat ratios), "
            f"{median[name] / median['advance']:.3f} (medians), "
            f"{best[name] / best['advance']:.3f} (bests)"
        )
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
