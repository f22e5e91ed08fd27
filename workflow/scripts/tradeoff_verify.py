"""Check that the current code reproduces stored trade-study points, and that config.yaml's preset
contracts are the stored dataset's (not a rule).

    .venv/bin/python workflow/scripts/tradeoff_verify.py paper:A:512 fast:C:2048 --seeds 0
    .venv/bin/python workflow/scripts/tradeoff_verify.py --contract

Recomputes the given (setting:sample:N) points for the given seeds and compares every quantity,
the step count and the jammed flag with results/tradeoff/points/<setting>/<sample>/N<N>.nc (with
the point's slice of results/tradeoff.nc where the point file is not kept): bit for bit, except
the fitted dimensions, which granet.reproducibility names exact only to rounding across machines
and which must agree to its relative tolerance. The
parameters and thresholds are those the dataset records (its design attribute: paper's
parameters per sample and each setting's changes), so the check is of the code, whatever the
grid or config.yaml say now; where the current grid resolves a point to other parameters, that
is printed too. --contract compares every preset contract of config.yaml with the one the
dataset measures (granet.study.tradeoff.choice.contract_mismatches). Exit status 1 if anything
differs. When an engine change only refactors (all identical), the points can be marked up to
date with `snakemake --touch` instead of a full rerun.
"""

import argparse
import sys
from pathlib import Path

import yaml

from granet.dem import SimulationParameters
from granet.reproducibility import compare_arrays
from granet.study.sweep import case_label
from granet.study.tradeoff.choice import contract_mismatches
from granet.study.tradeoff.dataset import load_tradeoff
from granet.study.tradeoff.grid import TradeoffConfigError, read_grid, workflow_design
from granet.study.tradeoff.measure import QUANTITIES, load_point, run_point

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("points", nargs="*", help="setting:sample:N, e.g. paper:A:512")
parser.add_argument("--seeds", type=int, nargs="+", default=[0])
parser.add_argument("--grid", default="config/tradeoff.yaml")
parser.add_argument("--config", default="config.yaml")
parser.add_argument("--dataset", default="results/tradeoff.nc")
parser.add_argument("--contract", action="store_true", help="check config.yaml's contracts")
args = parser.parse_args()
if not args.points and not args.contract:
    parser.error("give points (setting:sample:N) and/or --contract")
dataset = load_tradeoff(args.dataset)
design = yaml.safe_load(dataset.attrs["design"])
settings = {s["name"]: s for s in design["settings"]}
with open(args.config) as handle:
    study_config = yaml.safe_load(handle)
try:
    current = workflow_design(read_grid(args.grid), study_config)
except (TradeoffConfigError, TypeError) as exc:
    current = None
    print(f"(the current grid {args.grid} does not expand on {args.config}: {exc})")
status = 0
for point in args.points:
    setting, sample, n = point.split(":")
    if setting not in settings:
        sys.exit(f"{point}: the dataset has no setting {setting!r} (has {', '.join(settings)})")
    record = dict(design["paper_parameters"][sample], **settings[setting]["changes"][sample])
    if current is not None and setting in current.names:
        now = current.parameter_record(setting, sample)
        changed = sorted(k for k in record if now.get(k) != record[k])
        if changed:
            print(f"{point}: the current grid gives other values of {', '.join(changed)}")
    path = Path(f"results/tradeoff/points/{setting}/{sample}/N{n}.nc")
    if path.is_file():
        stored = load_point(path).sel(seed=args.seeds)
    else:
        case = case_label(sample, int(n))
        stored = dataset.sel(setting=setting, case=case, seed=args.seeds)
    fresh = run_point(
        SimulationParameters(**record), int(n), args.seeds, design["thresholds"], setting, sample
    )
    verdicts = [
        compare_arrays(name, fresh[name].values, stored[name].values)
        for name in [*QUANTITIES, "steps", "jammed"]
    ]
    differ = [f"{v.name}: {v.describe()}" for v in verdicts if not v.ok]
    rounding = [v.name for v in verdicts if v.ok and not v.identical]
    summary = f"DIFFERENT {differ}" if differ else "identical"
    if rounding:
        summary += f"; equal to rounding only: {', '.join(rounding)}"
    print(f"{point} seeds {args.seeds}: {summary}")
    status |= bool(differ)
if args.contract:
    lines = contract_mismatches(study_config, dataset)
    print("\n".join(lines) if lines else f"every preset contract of {args.config} is the dataset's")
    status |= bool(lines)
sys.exit(status)
