"""Check that the current code reproduces stored points of the protocol scan (not a rule).

    .venv/bin/python workflow/scripts/calibration_verify.py P3000_u0.05 [P1000_u0.05 ...]

Each named grid setting's point (sample A at N = 1024, every seed) is simulated and analysed
again with config/calibration.yaml and config.yaml, and compared with
results/calibration/points/<setting>/A/N1024.nc and results/calibration/blocks/<setting>/A/N1024.nc
of a run of `snakemake --cores 2 calibration` (kept on the machine that ran it, not committed):
every point variable but the timings, and every variable of the metric block, by the rule of
granet.reproducibility. Exit status 1 if anything differs.
"""

import argparse
import sys
import tempfile
from pathlib import Path

import yaml

from granet.io import load_metrics
from granet.reproducibility import compare_arrays
from granet.study.calibration import calibration_design, load_point, run_point
from granet.study.calibration.measure import POINT_VARIABLES

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("settings", nargs="+", help="grid settings, e.g. P3000_u0.05")
parser.add_argument("--sample", default="A")
parser.add_argument("--n", type=int, default=1024)
args = parser.parse_args()
design = calibration_design(
    yaml.safe_load(Path("config/calibration.yaml").read_text()),
    yaml.safe_load(Path("config.yaml").read_text()),
)
TIMINGS = {"wall_seconds", "cpu_seconds"}
status = 0
for setting in args.settings:
    scratch = Path(tempfile.mkdtemp(prefix="calibration-verify-"))
    block, point = run_point(
        design.parameters(setting, args.sample), args.sample, args.n, design.seeds,
        design.thresholds, lambda seed, folder=scratch: folder / f"seed{seed}.nc", setting,
    )  # fmt: skip
    where = f"{setting}/{args.sample}/N{args.n}.nc"
    stored = load_point(f"results/calibration/points/{where}")
    stored_block = load_metrics(f"results/calibration/blocks/{where}")
    names = [n for n in [*POINT_VARIABLES, "local_slope"] if n not in TIMINGS]
    verdicts = [compare_arrays(n, point[n].values, stored[n].values) for n in names]
    verdicts += [
        compare_arrays(n, block[n].values, stored_block[n].transpose(*block[n].dims).values)
        for n in stored_block.data_vars
    ]
    differ = [f"{v.name}: {v.describe()}" for v in verdicts if not v.ok]
    rounding = [v.name for v in verdicts if v.ok and not v.identical]
    summary = f"DIFFERENT {differ}" if differ else "identical"
    if rounding:
        summary += f"; equal to rounding only: {', '.join(rounding)}"
    print(f"{setting} {args.sample}/N{args.n}: {len(verdicts)} variables, {summary}", flush=True)
    status |= bool(differ)
sys.exit(status)
