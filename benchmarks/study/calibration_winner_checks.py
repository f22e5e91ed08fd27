"""The calibration winner's two checks (docs/calibration.md, "The winner's checks"): its
convergence in u (P* = 100 m g/d, u = 0.005 of the scan against u = 0.0025) and its time step
(u = 0.005 at the study's dt = 1e-4 against the scan's 2e-4, paired by seed), A/1024, seeds 0-9,
through the calibration's own design, run_point and claims, judged by the rule written before
the scan with its own functions (granet.study.calibration.choice.convergence: |Δ| ≤ 2 σ_Δ;
time_step_rows: every 95 % paired interval holds 0).

    .venv/bin/python benchmarks/study/calibration_winner_checks.py --out /tmp/winner --jobs 2
    .venv/bin/python benchmarks/study/calibration_winner_checks.py --out /tmp/winner --report-only

About 45 CPU-min (two settings of 10 packings of about 6 million steps each). The scan's own
point (P* = 100, u = 0.005 at dt = 2e-4) is read from results/calibration.nc, not rerun: the
same seeds give the same packings (the run checks that the parameters are the scan's).
"""

from __future__ import annotations

import argparse
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet.dem import SimulationParameters
from granet.study.calibration import run_point, write_point
from granet.study.calibration.choice import HEADLINES, convergence, time_step_rows
from granet.study.calibration.design import calibration_design
from granet.study.calibration.measure import VERDICT_CODES, load_point, setting_claims

PRESSURE, NUMBER, SLOWER, CHECK_DT = 100.0, 0.005, 0.0025, 1.0e-4
DESIGN = {
    "cases": [["A", 1024]],
    "seeds": 10,
    "pressures": [PRESSURE],
    "quasi_static": [SLOWER, NUMBER],
    "overrides": {"time_step": 2.0e-4, "max_steps": 16_000_000},
    "runner_up": None,
    "time_step_check": {"pressure": PRESSURE, "quasi_static": NUMBER, "time_step": CHECK_DT},
}
SLOW, CHECK = f"P100_u{SLOWER:g}", f"P100_u{NUMBER:g}_dt{CHECK_DT:g}"


def _design():
    with open("config.yaml") as handle:
        return calibration_design(DESIGN, yaml.safe_load(handle))


def _run(setting: str, out: Path) -> str:
    design = _design()
    params = SimulationParameters(**design.records[setting]["A"])
    folder = out / setting
    folder.mkdir(parents=True, exist_ok=True)
    block, point = run_point(
        params, "A", 1024, list(design.seeds), design.thresholds,
        lambda seed: folder / f"seed{seed}.nc", setting=setting, log=print,
    )  # fmt: skip
    write_point(point, block, folder / "point.nc", folder / "block.nc")
    return setting


def checks_dataset(scan: xr.Dataset, slow: xr.Dataset, check: xr.Dataset) -> xr.Dataset:
    """The scan's winner with the slower point beside it along ``quasi_static`` and the time-step
    check's values as ``<quantity>_time_step_check``: the form the rule's own functions read
    (:func:`granet.study.calibration.choice.convergence`, :func:`~.choice.time_step_rows`)."""
    here = scan[list(HEADLINES)].sel(pressure=[PRESSURE], quasi_static=[NUMBER], case=["A/1024"])
    slower = here.copy(deep=True).assign_coords(quasi_static=[SLOWER])
    for q in HEADLINES:
        slower[q].values[0, 0, 0] = slow[q].values
    ds = xr.concat([slower, here], dim="quasi_static")
    for q in HEADLINES:
        ds[f"{q}_time_step_check"] = (("case", "seed"), check[q].values[None, :])
    ds.attrs["time_step_check"] = CHECK
    return ds


def report(out: Path) -> str:
    """The two checks' tables, the claims that change, and the costs, as markdown."""
    scan = xr.open_dataset("results/calibration.nc")
    here = dict(pressure=PRESSURE, quasi_static=NUMBER)
    scan_parameters = yaml.safe_load(scan.attrs["parameters"])[f"P100_u{NUMBER:g}"]["A"]
    ours = _design().records[f"P100_u{NUMBER:g}"]["A"]
    changed = {k for k in set(ours) | set(scan_parameters) if ours.get(k) != scan_parameters.get(k)}
    # max_steps is a bound; the approach knobs at their defaults are the scan's protocol
    if changed - {"max_steps", "approach_speed_factor", "approach_pressure_fraction"}:
        raise SystemExit(f"the scan's winner had other parameters: {sorted(changed)}")
    slow, check = load_point(out / SLOW / "point.nc"), load_point(out / CHECK / "point.nc")
    if not list(slow.seed.values) == list(scan.seed.values) == list(check.seed.values):
        raise SystemExit("the checks ran other seeds than the scan's")
    ds = checks_dataset(scan, slow, check)
    lines = [f"## Convergence in u: u = {NUMBER:g} (scan) against u = {SLOWER:g}", ""]
    lines += ["| quantity | u = 0.005 | u = 0.0025 | Δ | 2σ_Δ | Δ / seed SD | converged |"]
    lines += ["|---|---|---|---|---|---|---|"]
    for row in convergence(ds, PRESSURE, NUMBER) or []:
        sd = float(np.nanstd(ds[row["quantity"]].sel(**here).values, ddof=1))
        lines.append(
            f"| {HEADLINES[row['quantity']][2]} | {row['here']:.4g} | {row['slower']:.4g} | "
            f"{row['delta']:+.3g} | {2 * row['sigma']:.3g} | {row['delta'] / sd:+.2f} | "
            f"{'yes' if row['converged'] else '**no**'} |"
        )
    lines += ["", f"## Time step: u = {NUMBER:g} at dt = {CHECK_DT:g} against 2e-4, by seed", ""]
    lines += [
        "| quantity | bias | 95 % interval | bias / seed SD | holds 0 |",
        "|---|---|---|---|---|",
    ]
    for row in time_step_rows(ds) or []:
        holds = "yes" if row["low"] <= 0 <= row["high"] else "**no**"
        lines.append(
            f"| {HEADLINES[row['quantity']][2]} | {row['bias']:+.3g} | [{row['low']:+.3g}, "
            f"{row['high']:+.3g}] | {row['bias_sd']:+.2f} | {holds} |"
        )
    words = {code: word for word, code in VERDICT_CODES.items()}
    claims = {
        name: setting_claims([out / name / "point.nc"], [out / name / "block.nc"], name)
        for name in (SLOW, CHECK)
    }
    lines += ["", "## The claims", ""]
    lines += ["| claim | scan (u = 0.005, dt 2e-4) | u = 0.0025 | dt = 1e-4 |", "|---|---|---|---|"]
    overall = scan["claim_overall"].sel(**here).values
    for i, key in enumerate(scan["claim"].values):
        row = [words[int(overall[i])]] + [
            words[int(claims[n]["overall"].values[i])] for n in claims
        ]
        if row[0] != "not available" and len(set(row)) > 1:
            lines.append(f"| {key} | " + " | ".join(row) + " |")
    score = float(scan["score"].sel(**here).values)
    lines += [
        "",
        f"Score (reproduced + ½ partly): scan {score:g}, "
        + ", ".join(f"{name} {claims[name].attrs['score']:g}" for name in claims)
        + f" (of {claims[SLOW].attrs['available']} available).",
    ]
    steps = np.nanmean(scan["steps"].sel(**here).values)
    cpu = np.nanmean(scan["cpu_seconds"].sel(**here).values)
    costs = [f"scan {steps:.0f} steps, {cpu:.0f} CPU-s a packing"]
    for name, point in ((SLOW, slow), (CHECK, check)):
        costs.append(
            f"{name} {np.nanmean(point.steps.values):.0f} steps, "
            f"{np.nanmean(point.cpu_seconds.values):.0f} CPU-s "
            f"({int(np.nansum(point.jammed.values))} of 10 jammed)"
        )
    lines += ["", "Cost: " + "; ".join(costs) + "."]
    return "\n".join(lines) + "\n"


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, required=True, help="folder of the runs' files")
    parser.add_argument("--jobs", type=int, default=2, help="settings run at once (1 or 2)")
    parser.add_argument("--report-only", action="store_true", help="only the tables")
    args = parser.parse_args()
    if not args.report_only:
        with ProcessPoolExecutor(max_workers=max(1, min(args.jobs, 2))) as pool:
            for done in pool.map(_run, (SLOW, CHECK), (args.out, args.out)):
                print(f"{done}: done", flush=True)
    print(report(args.out), end="")


if __name__ == "__main__":
    main()
