"""Check that the current code reproduces stored trade-study points (not a rule).

    .venv/bin/python workflow/scripts/tradeoff_verify.py paper:512 fast_c:1024 --seeds 0

Recomputes the given (setting:N) points of config/tradeoff.yaml for the given seeds and compares
every headline value and the step count with results/tradeoff/points/<setting>/N<N>.nc, bit for
bit (with the point's slice of results/tradeoff.nc where the point file is not kept). Exit
status 1 if any differs. When an engine change only refactors (all identical), the points can be
marked up to date with `snakemake --touch` instead of a full rerun.
"""

import argparse
import sys
from pathlib import Path

import numpy as np
import yaml

from granet.study.tradeoff.dataset import load_tradeoff
from granet.study.tradeoff.grid import read_grid, workflow_design
from granet.study.tradeoff.measure import HEADLINES, load_point, run_point

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("points", nargs="+", help="setting:N, e.g. paper:512")
parser.add_argument("--seeds", type=int, nargs="+", default=[0])
parser.add_argument("--grid", default="config/tradeoff.yaml")
parser.add_argument("--config", default="config.yaml")
parser.add_argument("--dataset", default="results/tradeoff.nc")
args = parser.parse_args()
with open(args.config) as handle:
    design = workflow_design(read_grid(args.grid), yaml.safe_load(handle))
status = 0
for point in args.points:
    setting, n = point.split(":")
    path = Path(f"results/tradeoff/points/{setting}/N{n}.nc")
    if path.is_file():
        stored = load_point(path).sel(seed=args.seeds)
    else:
        stored = load_tradeoff(args.dataset).sel(setting=setting, N=int(n), seed=args.seeds)
    fresh = run_point(design.parameters(setting), int(n), args.seeds, design.thresholds)
    differ = [
        name
        for name in [*HEADLINES, "steps", "jammed"]
        if not np.array_equal(stored[name].values, fresh[name].values, equal_nan=True)
    ]
    print(
        f"{setting} N={n} seeds {args.seeds}: " + (f"DIFFERENT {differ}" if differ else "identical")
    )
    status |= bool(differ)
sys.exit(status)
