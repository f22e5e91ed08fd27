"""The cost of a finished study run, per part, from its own records.

    .venv/bin/python benchmarks/study/budget.py [RESULTS]      (default: results)

Reads the Snakemake benchmark files of the run (RESULTS/benchmarks/**.tsv: wall seconds ``s``
and ``cpu_time`` of every job) and the packing files (RESULTS/packings/**.nc: the ``steps``
and ``n_bulk`` attributes), and prints a Markdown table: jobs, wall seconds summed over jobs
and CPU seconds per rule, then the work of the simulations in bulk particle-steps
(sum over packings of steps x N). CPU seconds are the steadier figure on a shared machine;
the run's own wall time is what `time snakemake ...` printed, not a sum over jobs.
"""

from __future__ import annotations

import csv
import sys
from collections import defaultdict
from pathlib import Path

import xarray as xr


def job_costs(results: Path) -> dict[str, list[float]]:
    """rule -> [jobs, wall seconds, CPU seconds], the rule named by the benchmark's folder."""
    costs: dict[str, list[float]] = defaultdict(lambda: [0, 0.0, 0.0])
    root = results / "benchmarks"
    for path in sorted(root.rglob("*.tsv")):
        relative = path.relative_to(root)
        rule = relative.parts[0] if len(relative.parts) > 1 else relative.stem
        with path.open(newline="") as handle:
            rows = list(csv.DictReader(handle, delimiter="\t"))
        for row in rows:
            entry = costs[rule]
            entry[0] += 1
            entry[1] += float(row["s"])
            entry[2] += (
                float(row["cpu_time"]) if row.get("cpu_time") not in (None, "", "NA") else 0.0
            )
    return dict(costs)


def particle_steps(results: Path) -> tuple[int, int]:
    """(packings, sum of steps x n_bulk) over the run's packing files."""
    count, total = 0, 0
    for path in sorted((results / "packings").rglob("*.nc")):
        with xr.open_dataset(path) as packing:
            total += int(packing.attrs["steps"]) * int(packing.attrs["n_bulk"])
        count += 1
    return count, total


def main(argv: list[str]) -> int:
    results = Path(argv[0] if argv else "results")
    costs = job_costs(results)
    print("| rule | jobs | wall s (sum over jobs) | CPU s |")
    print("|---|---|---|---|")
    for rule, (jobs, wall, cpu) in sorted(costs.items(), key=lambda item: -item[1][2]):
        print(f"| {rule} | {jobs} | {wall:.0f} | {cpu:.0f} |")
    total_cpu = sum(entry[2] for entry in costs.values())
    print(f"| all | {sum(int(e[0]) for e in costs.values())} | | {total_cpu:.0f} |")
    count, work = particle_steps(results)
    print(f"\n{count} packings, {work / 1e9:.1f} G bulk particle-steps")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
