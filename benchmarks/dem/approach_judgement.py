"""The approach reduction ("fast until loaded") judged by the trade study's contract.

    echo 10 > /proc/self/autogroup
    nice .venv/bin/python benchmarks/dem/approach_judgement.py [--out /tmp/approach] [--jobs 2]

The reduction: past far_packing_fraction the walls move at ``approach_speed_factor`` ×
wall_speed until a static mean wall pressure first reaches ``approach_pressure_fraction`` × P*,
then at wall_speed (granet.dem.cell.approach_update). Two candidates, fixed before any result:
factor 4 and factor 10, both at approach_pressure_fraction 0.01 (:data:`CANDIDATES`).

What it computes. Each candidate and the unreduced default, ``paper`` (the parameters of
config.yaml's ``dem:`` block and its samples, as the trade study resolves them:
granet.study.tradeoff.design), are simulated with granet.dem.simulate_packing at samples A and B,
N = 512, seeds 0..19 (the same seeds, hence the same initial placements, for every setting),
and measured by the trade study's measurement (granet.study.tradeoff.measure.run_point:
granet.network.analyze_packing at the thresholds of config/tradeoff.yaml, then its eight
headlines). The points are gathered with granet.study.tradeoff.gather.gather, whose statistics
are granet.study.statistics.compare_with_reference against ``paper``: per headline the bias of
the seed mean b, its Welch interval and b / SD_paper; a headline passes when |b| < 0.25 SD_paper
or its 95 % family-wise interval (Bonferroni over the 8 headlines of a case) holds 0, a case when
every headline passes and every seed jammed (the contract of config/tradeoff.yaml). A candidate
passes when it passes both cases; of those that pass, the one with the fewest steps per packing
(summed over the two cases) is kept, else none.

Printed (and written to ``<out>/judgement.md``): per candidate and case, the steps and CPU time
per packing against paper's (candidate / paper), every headline's b / SD_paper with its
family-wise interval in the same unit, the verdict; then the choice. Also written: the one-seed
points (``<out>/seeds/``, reused when the script is run again) and the gathered dataset
(``<out>/judgement.nc``). Nothing is written under results/. Cost: 120 packings of 512 grains,
about 3–5 CPU-s each at the default.
"""

from __future__ import annotations

import argparse
import concurrent.futures
import multiprocessing
import sys
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet.study.tradeoff.design import PAPER, read_grid, workflow_design
from granet.study.tradeoff.gather import family_confidence, gather, write_tradeoff
from granet.study.tradeoff.measure import HEADLINES, load_point, run_point, write_point

ROOT = Path(__file__).resolve().parents[2]
#: the two candidates, chosen before any result (issue 25 item 1)
CANDIDATES = {
    "approach-4": {"approach_speed_factor": 4.0, "approach_pressure_fraction": 0.01},
    "approach-10": {"approach_speed_factor": 10.0, "approach_pressure_fraction": 0.01},
}
CASES = {"A": [512], "B": [512]}
SEEDS = list(range(20))


def design():
    """The trade design of the judgement: config/tradeoff.yaml's thresholds and contract,
    paper as the reference, the candidates as reductions, on config.yaml."""
    trade = read_grid(ROOT / "config" / "tradeoff.yaml")
    study = yaml.safe_load((ROOT / "config.yaml").read_text(encoding="utf-8"))
    grid = {
        "cases": CASES,
        "seeds": SEEDS,
        "thresholds": trade["thresholds"],
        "contract": trade["contract"],
        "reference": PAPER,
        "settings": {
            name: {"kind": "reduction", "overrides": overrides, "reference": PAPER}
            for name, overrides in CANDIDATES.items()
        },
    }
    return workflow_design(grid, study)


def _seed_path(out: Path, setting: str, sample: str, n: int, seed: int) -> Path:
    return out / "seeds" / f"{setting}_{sample}{n}_seed{seed}.nc"


def run_seed(out: Path, sample: str, n: int, seed: int) -> list[str]:
    """Every setting at one (sample, N, seed), each written as a one-seed point; the order of
    the settings turns with the seed, so that none always runs first."""
    plan = design()
    names = list(plan.names)
    shift = seed % len(names)
    lines = []
    for setting in names[shift:] + names[:shift]:
        path = _seed_path(out, setting, sample, n, seed)
        if path.exists():
            continue
        point = run_point(
            plan.parameters(setting, sample), n, [seed], plan.thresholds, setting, sample,
            log=lines.append,
        )  # fmt: skip
        write_point(point, path)
    return lines


def points(out: Path, plan) -> list[xr.Dataset]:
    """The (setting, sample, N) points of the design from the one-seed files."""
    gathered = []
    for setting, sample, n in plan.points():
        seeds = [load_point(_seed_path(out, setting, sample, n, s)) for s in SEEDS]
        point = xr.concat(seeds, dim="seed")
        point.attrs = dict(seeds[0].attrs)
        gathered.append(point)
    return gathered


def _sd_units(ds: xr.Dataset, name: str, setting: str, case: str) -> tuple[float, float, float]:
    """(b, low, high) of a headline in SD_paper, the interval at the family-wise level."""
    cell = ds.sel(setting=setting, case=case)
    sd = float(ds[f"{name}_sd"].sel(setting=PAPER, case=case))
    bias = float(cell[f"{name}_bias"])
    half = float(cell[f"{name}_bias_halfwidth_family"])
    return bias / sd, (bias - half) / sd, (bias + half) / sd


def report(ds: xr.Dataset, plan) -> str:
    """The judgement as markdown: one table per candidate, then the choice."""
    family = family_confidence(float(ds.attrs["confidence"]), len(HEADLINES))
    cases = [str(c) for c in ds["case"].values]
    lines = [
        "# The approach reduction against paper (benchmarks/dem/approach_judgement.py)",
        "",
        f"Cases {', '.join(cases)}; seeds {SEEDS[0]}..{SEEDS[-1]}, the same for every setting. "
        f"A headline passes when |b| < {ds.attrs['tolerance']:g} SD_paper or its "
        f"{100 * float(ds.attrs['confidence']):g} % family-wise interval "
        f"({100 * family:.3g} % each, Bonferroni over {len(HEADLINES)}) holds 0. "
        "Cells: b / SD_paper [family-wise interval in SD_paper]; bold: fails.",
        "",
    ]
    for case in cases:
        jammed = int(np.nansum(ds["jammed"].sel(setting=PAPER, case=case).values))
        steps = float(ds["steps_per_packing"].sel(setting=PAPER, case=case))
        cpu = float(ds["cpu_seconds_per_packing"].sel(setting=PAPER, case=case))
        lines.append(
            f"- paper at {case}: {steps:.0f} steps, {cpu:.2f} CPU-s per packing, "
            f"{jammed}/{len(SEEDS)} jammed"
        )
    lines.append("")
    header = "| case | steps ×paper | CPU ×paper | jammed | " + " | ".join(
        label for _, _, label in HEADLINES.values()
    )
    passing = {}
    for setting, overrides in CANDIDATES.items():
        lines += [f"## `{setting}` {overrides}", "", header + " | verdict |"]
        lines.append("|" + "---|" * (len(HEADLINES) + 5))
        met = True
        total_steps = 0.0
        for case in cases:
            cell = ds.sel(setting=setting, case=case)
            steps = float(cell["steps_per_packing"])
            total_steps += steps
            steps_ratio = steps / float(ds["steps_per_packing"].sel(setting=PAPER, case=case))
            cpu_ratio = float(cell["cpu_seconds_per_packing"]) / float(
                ds["cpu_seconds_per_packing"].sel(setting=PAPER, case=case)
            )
            jammed = int(np.nansum(cell["jammed"].values))
            cells = []
            for name in HEADLINES:
                value, low, high = _sd_units(ds, name, setting, case)
                text = f"{value:+.2f} [{low:+.2f}, {high:+.2f}]"
                cells.append(text if int(cell[f"{name}_within"]) else f"**{text}**")
            verdict = "pass" if int(cell["contract_met"]) else "FAIL"
            met &= verdict == "pass"
            lines.append(
                f"| {case} | ×{steps_ratio:.3f} | ×{cpu_ratio:.3f} | {jammed}/{len(SEEDS)} | "
                + " | ".join(cells)
                + f" | {verdict} |"
            )
        lines.append("")
        lines.append(f"`{setting}`: {'passes' if met else 'fails'} the contract.")
        lines.append("")
        if met:
            passing[setting] = total_steps
    if passing:
        kept = min(passing, key=passing.get)
        lines.append(
            f"Choice: `{kept}` (passing: {', '.join(passing)}; fewest steps per packing over "
            "the cases)."
        )
    else:
        lines.append("Choice: none passes; the default (approach_speed_factor 1) stays.")
    return "\n".join(lines) + "\n"


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=Path("/tmp/approach"))
    parser.add_argument("--jobs", type=int, default=1, help="worker processes (one per core)")
    args = parser.parse_args(argv)
    out = args.out.resolve()
    if out == ROOT / "results" or (ROOT / "results") in out.parents:
        parser.error("--out must not be under results/ (the committed results)")
    (out / "seeds").mkdir(parents=True, exist_ok=True)
    plan = design()
    tasks = [(out, sample, n, seed) for sample, sizes in CASES.items() for n in sizes
             for seed in SEEDS]  # fmt: skip
    context = multiprocessing.get_context("spawn")
    with concurrent.futures.ProcessPoolExecutor(args.jobs, mp_context=context) as pool:
        for lines in pool.map(run_seed, *zip(*tasks, strict=True)):
            for line in lines:
                print(line, flush=True)
    ds = gather(points(out, plan), plan)
    write_tradeoff(ds, out / "judgement.nc")
    text = report(ds, plan)
    (out / "judgement.md").write_text(text, encoding="utf-8")
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
