"""How the rigidity of the force network moves with the final pressure P*.

    .venv/bin/python benchmarks/network/rigidity_pressure.py [--n 512] [--seeds 3] [--jobs 2]

Sample A, N = ``--n``, seeds 0 .. ``--seeds``-1, the threshold protocol at P* = 100, 300, 1000,
3000 m g/d with walls at quasi-static number u = 0.05 (the protocol scan's fastest column:
granet.study.calibration.design.wall_speed sets v from u; the relaxation tolerance scaled with
(P*/3000)^2, as the scan does) and dt = 2e-4 (the scan's). For every packing, the frictional
(3, 3) pebble game on the stored forces (granet.network.rigidity.rigidity_statistics) on a
0.001 grid of f/<F>: the largest rigid cluster's share of the grains at f = 0, the floppy modes
per grain at f = 0, the first f where the rigid share falls below 1/2 and below 0.1, and the
first f where the largest connected cluster falls below N/2 (f_half). Prints a Markdown table of
seed means and SDs per P*. Writes nothing.
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor

import numpy as np

from granet.dem import sample_parameters, simulate_packing
from granet.network.clusters import connected_components
from granet.network.graph import bulk_contacts
from granet.network.rigidity import rigidity_statistics
from granet.study.calibration.design import wall_speed

PRESSURES = (100.0, 300.0, 1000.0, 3000.0)
QUASI_STATIC = 0.05
GRID = np.round(np.arange(0, 3001) * 0.001, 3)


def first_below(values: np.ndarray, level: float) -> float:
    below = np.flatnonzero(values < level)
    return float(GRID[below[0]]) if below.size else float("nan")


def measure(task: tuple[float, int, int]) -> tuple[float, int, dict]:
    pressure, n, seed = task
    base = sample_parameters("A").replace(time_step=2e-4, max_steps=8_000_000)
    params = base.replace(
        target_pressure=pressure,
        kinetic_energy_tolerance=base.kinetic_energy_tolerance
        * (pressure / base.target_pressure) ** 2,
    )
    params = params.replace(wall_speed=wall_speed(params, QUASI_STATIC))
    packing = simulate_packing(params, n, seed=seed)
    contacts = bulk_contacts(packing)
    stats = rigidity_statistics(contacts, GRID)
    rigid = stats["rigid_fraction"].values
    connected = np.array(
        [connected_components(contacts.network(f)).largest_size / contacts.n_bulk for f in GRID]
    )
    return (
        pressure,
        seed,
        {
            "rigid_f0": float(rigid[0]),
            "floppy_f0": float(stats["floppy_modes_per_grain"].values[0]),
            "f_rigid_half": first_below(rigid, 0.5),
            "f_rigid_tenth": first_below(rigid, 0.1),
            "f_half": first_below(connected, 0.5),
            "steps": int(packing.attrs["steps"]),
        },
    )


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=512)
    parser.add_argument("--seeds", type=int, default=3)
    parser.add_argument("--jobs", type=int, default=2)
    args = parser.parse_args()
    tasks = [(p, args.n, s) for p in PRESSURES for s in range(args.seeds)]
    with ProcessPoolExecutor(args.jobs) as pool:
        results = list(pool.map(measure, tasks))
    keys = ["rigid_f0", "floppy_f0", "f_rigid_half", "f_rigid_tenth", "f_half", "steps"]
    print(f"A/{args.n}, {args.seeds} seeds, u = {QUASI_STATIC}, dt = 2e-4: seed mean (SD)\n")
    print("| P* | " + " | ".join(keys) + " |")
    print("|---" * (len(keys) + 1) + "|")
    for pressure in PRESSURES:
        rows = [r for p, _, r in results if p == pressure]
        cells = []
        for key in keys:
            values = np.array([r[key] for r in rows], dtype=float)
            sd = values.std(ddof=1) if values.size > 1 else float("nan")
            cells.append(f"{values.mean():.3g} ({sd:.2g})")
        print(f"| {pressure:g} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    main()
