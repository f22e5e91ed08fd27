"""Check that the current code reproduces the study's stored packings, metric blocks and
results/dataset.nc (not a rule).

    .venv/bin/python workflow/scripts/study_verify.py A:512 [D:2048:7 C:2048:3 ...]

The first argument is a (sample, N) whose first seed block is regenerated whole: every packing
of it simulated again with config.yaml's parameters and compared, array by array and attribute
by attribute (timings and the commit left out), with results/packings/<sample>/N<N>/seed<k>.nc;
then its metric blocks (every threshold batch) computed from the regenerated packings and
compared with results/metrics/<sample>/N<N>/block0/f<batch>.nc and with the same cells of
results/dataset.nc: bit for bit, except the values granet.reproducibility names exact only to
rounding across machines (fits, diagram distances), which must agree to its relative tolerance.
Further sample:N:seed arguments regenerate single packings.
An attribute a stored packing does not record (written by a version without that knob) is
listed, not counted as a difference. Exit status 1 if anything differs.
"""

import argparse
import sys
import tempfile
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet.dem.protocol import simulate_packing
from granet.io import load_packing, write_packing
from granet.reproducibility import compare_arrays
from granet.study.blocks import analyze_block, load_block
from granet.study.config import simulation_parameters
from granet.study.design import study_design

#: packing attributes that differ from run to run or commit to commit
UNCOMPARED = ("wall_seconds", "cpu_seconds", "git_commit", "granet_version")

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("block", help="sample:N whose first seed block is regenerated, e.g. A:512")
parser.add_argument("packings", nargs="*", help="further sample:N:seed packings")
parser.add_argument("--config", default="config.yaml")
parser.add_argument("--results", default="results")
args = parser.parse_args()
config = yaml.safe_load(Path(args.config).read_text())
design = study_design(config)
results = Path(args.results)
scratch = Path(tempfile.mkdtemp(prefix="study-verify-"))
failed = False


def regenerate(sample: str, n: int, seed: int) -> Path:
    """Simulate one packing again, compare it with the stored one, return its new file."""
    global failed
    path = scratch / f"{sample}-N{n}-seed{seed}.nc"
    write_packing(simulate_packing(simulation_parameters(config, sample), n, seed), path)
    new, stored = (
        load_packing(path),
        load_packing(results / "packings" / sample / f"N{n}" / f"seed{seed}.nc"),
    )
    arrays = [
        k
        for k in stored.data_vars
        if not np.array_equal(new[k].values, stored[k].values, equal_nan=True)
    ]
    attrs = [
        k
        for k in new.attrs
        if k not in UNCOMPARED and k in stored.attrs and str(new.attrs[k]) != str(stored.attrs[k])
    ]
    unrecorded = sorted(k for k in new.attrs if k not in stored.attrs)
    failed |= bool(arrays or attrs or set(stored.data_vars) != set(new.data_vars))
    verdict = f"DIFFERENT arrays {arrays} attributes {attrs}" if arrays or attrs else "identical"
    note = f"; not recorded by the stored file: {', '.join(unrecorded)}" if unrecorded else ""
    print(
        f"packing {sample}/N{n}/seed{seed} ({len(stored.data_vars)} arrays, "
        f"{stored.attrs['steps']} steps): {verdict}{note}",
        flush=True,
    )
    return path


sample, n = args.block.split(":")
n = int(n)
seeds = design.seed_blocks()[0]
paths = [regenerate(sample, n, seed) for seed in seeds]
for spec in args.packings:
    other, size, seed = spec.split(":")
    regenerate(other, int(size), int(seed))
dataset = xr.open_dataset(results / "dataset.nc")
for batch, millis in design.batches().items():
    block = analyze_block(paths, seeds, [m / 1000 for m in millis], sample, n)
    stored = load_block(results / "metrics" / sample / f"N{n}" / "block0" / f"f{batch}.nc")
    cells = dataset.sel(sample=sample, N=n, seed=list(seeds), f=block["f"].values)
    for label, other in (("metric block", stored), ("results/dataset.nc", cells)):
        names = [k for k in block.data_vars if k in other.data_vars]
        differ, rounding = [], []
        for name in names:
            mine = block[name]
            theirs = other[name].transpose(*mine.dims, ...)
            theirs = theirs.sel({d: mine[d].values for d in mine.dims if d in mine.coords})
            verdict = compare_arrays(name, mine.values, theirs.values)
            if not verdict.ok:
                differ.append(f"{name}: {verdict.describe()}")
            elif not verdict.identical:
                rounding.append(name)
        failed |= bool(differ) or not names
        summary = f"DIFFERENT {differ}" if differ else "identical"
        if rounding:
            summary += f"; equal to rounding only: {', '.join(rounding)}"
        print(f"{sample}/N{n} block 0, f {batch}, against {label}: {len(names)} variables, "
              f"{summary}", flush=True)  # fmt: skip
sys.exit(1 if failed else 0)
