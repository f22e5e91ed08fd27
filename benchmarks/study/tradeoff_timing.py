"""Same-moment timing of two trade-study settings (the machine is shared, so the times of the
grid's jobs, run at different moments, carry different loads).

    .venv/bin/python benchmarks/study/tradeoff_timing.py paper fast --sample A \
        --out results/tradeoff_timing.txt

Simulates each setting of config/tradeoff.yaml on one sample at each size and seed, interleaved
and repeated, and prints the summed wall time, CPU time and steps and their ratios (first /
second). The file of --out is what results/tradeoff.md shows as its same-moment timing (the
tradeoff_report rule reads it when it exists); its first line names this script and the settings.
"""

import argparse

import yaml

from granet.dem.protocol import simulate_packing
from granet.io import write_text_atomic
from granet.study.tradeoff.design import read_grid, workflow_design

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("reference")
parser.add_argument("setting")
parser.add_argument("--sample", default="A")
parser.add_argument("--sizes", type=int, nargs="+", default=[512, 1024])
parser.add_argument("--seeds", type=int, nargs="+", default=[0, 1])
parser.add_argument("--repeats", type=int, default=2)
parser.add_argument("--grid", default="config/tradeoff.yaml")
parser.add_argument("--config", default="config.yaml")
parser.add_argument("--out", help="also write the lines to this file (results/tradeoff_timing.txt)")
args = parser.parse_args()
with open(args.config) as handle:
    design = workflow_design(read_grid(args.grid), yaml.safe_load(handle))
names = (args.reference, args.setting)
totals = {(name, n): [0.0, 0.0, 0] for name in names for n in args.sizes}
for _ in range(args.repeats):
    for n in args.sizes:
        for seed in args.seeds:
            for name in names:  # interleaved: both see the same load
                packing = simulate_packing(design.parameters(name, args.sample), n, seed)
                total = totals[(name, n)]
                total[0] += packing.attrs["wall_seconds"]
                total[1] += packing.attrs["cpu_seconds"]
                total[2] += packing.attrs["steps"]
lines = []
for n in [*args.sizes, "all"]:
    sizes = args.sizes if n == "all" else [n]
    a, b = ([sum(totals[(name, m)][k] for m in sizes) for k in range(3)] for name in names)
    lines.append(
        f"N={n}: {names[0]} wall {a[0]:.2f} s, CPU {a[1]:.2f} s, {a[2]} steps; {names[1]} wall "
        f"{b[0]:.2f} s, CPU {b[1]:.2f} s, {b[2]} steps; ratio wall {a[0] / b[0]:.2f}, CPU "
        f"{a[1] / b[1]:.2f}, steps {a[2] / b[2]:.2f}"
    )
print("\n".join(lines))
if args.out:
    header = (
        f"# tradeoff_timing.py {names[0]} {names[1]} --sample {args.sample} "
        f"--sizes {' '.join(map(str, args.sizes))} "
        f"--seeds {' '.join(map(str, args.seeds))} --repeats {args.repeats}\n"
    )
    write_text_atomic(header + "\n".join(lines) + "\n", args.out)
