"""Estimate the cost of the trade design before running it (not a rule).

    .venv/bin/python workflow/scripts/tradeoff_cost.py --grid config/tradeoff.yaml
        [--config config.yaml] [--packings results/packings] [--tradeoff results/tradeoff.nc]
        [--cores 2] [--simulate-paper]

From the CPU time per packing of the study's own packings (preset paper) and the step ratios of
an earlier trade dataset (granet.study.tradeoff.cost; none: the time step's 1/dt): CPU time per
setting, the total and the wall time on the given cores. paper's points cost their analysis only
(the workflow reads the study's packings) unless --simulate-paper.
"""

import argparse

import yaml

from granet.study.tradeoff.cost import estimate_cost, paper_costs, step_ratios
from granet.study.tradeoff.design import read_grid, workflow_design
from granet.study.tradeoff.gather import load_tradeoff

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument(
    "--grid",
    required=True,
    help="the grid file (the studies.tradeoff of config.yaml, e.g. config/tradeoff.yaml)",
)
parser.add_argument("--config", default="config.yaml")
parser.add_argument("--packings", default="results/packings")
parser.add_argument("--tradeoff", default="results/tradeoff.nc", help="'' for none")
parser.add_argument("--cores", type=int, default=2)
parser.add_argument(
    "--simulate-paper",
    action="store_true",
    help="count paper's points as simulated (a clone without the study's packings)",
)
args = parser.parse_args()
grid = read_grid(args.grid)
if grid is None:
    parser.error(f"--grid {args.grid}: no such file")
with open(args.config) as handle:
    design = workflow_design(grid, yaml.safe_load(handle))
costs = paper_costs(args.packings)
measured = step_ratios(load_tradeoff(args.tradeoff)) if args.tradeoff else []
estimate = estimate_cost(
    design, costs, measured, cores=args.cores, study_packings=not args.simulate_paper
)
print("paper's CPU time per packing (seed mean of the study's packings):")
for (sample, n), cost in sorted(costs.items()):
    print(
        f"  {sample}/{n}: {cost['cpu_seconds']:.2f} s, {cost['steps']:.0f} steps "
        f"({cost['packings']:.0f} packings)"
    )
print(f"\n{'setting':32s} {'kind':12s} {'points':>6s} {'CPU min':>8s}  step ratio to paper")
for row in estimate.rows:
    print(
        f"{row['setting']:32s} {row['kind']:12s} {row['points']:6d} "
        f"{row['cpu_seconds'] / 60:8.1f}  {row['ratio_note']}"
    )
print(
    f"\ntotal {estimate.total_cpu / 60:.1f} CPU-min over {len(estimate.points)} points; wall on "
    f"{estimate.cores} cores {estimate.wall_low / 60:.1f}-{estimate.wall_high / 60:.1f} min"
)
