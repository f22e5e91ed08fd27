"""Check that the current code reproduces stored trade-study points (not a rule).

    .venv/bin/python workflow/scripts/tradeoff_verify.py paper:512 fast_c:1024 --seeds 0

Recomputes the given (setting:N) points of config/tradeoff.yaml for the given seeds and compares
every headline value and the step count with results/tradeoff/points/<setting>/N<N>.nc, bit for
bit. Exit status 1 if any differs. When an engine change only refactors (all identical), the
points can be marked up to date with `snakemake --touch` instead of a full rerun.
"""

import argparse
import sys

import numpy as np
import yaml

from granet import tradeoff

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("points", nargs="+", help="setting:N, e.g. paper:512")
parser.add_argument("--seeds", type=int, nargs="+", default=[0])
parser.add_argument("--grid", default="config/tradeoff.yaml")
parser.add_argument("--config", default="config.yaml")
args = parser.parse_args()
with open(args.config) as handle:
    design = tradeoff.workflow_design(tradeoff.read_grid(args.grid), yaml.safe_load(handle))
status = 0
for point in args.points:
    setting, n = point.split(":")
    stored = tradeoff.load_point(f"results/tradeoff/points/{setting}/N{n}.nc").sel(seed=args.seeds)
    fresh = tradeoff.run_point(design.parameters(setting), int(n), args.seeds, design.thresholds)
    differ = [
        name
        for name in [*tradeoff.HEADLINES, "steps", "jammed"]
        if not np.array_equal(stored[name].values, fresh[name].values, equal_nan=True)
    ]
    print(
        f"{setting} N={n} seeds {args.seeds}: " + (f"DIFFERENT {differ}" if differ else "identical")
    )
    status |= bool(differ)
sys.exit(status)
