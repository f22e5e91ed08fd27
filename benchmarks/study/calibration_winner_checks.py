"""The calibration winner's two checks (docs/calibration.md, "The winner's checks"): its
convergence in u (P* = 100 m g/d, u = 0.005 of the scan against u = 0.0025) and its time step
(u = 0.005 at the study's dt = 1e-4 against the scan's 2e-4, paired by seed), A/1024, seeds 0-9,
through the calibration's own design, run_point and claims, judged by the rule written before
the scan (granet.study.calibration.choice: |Δ| ≤ 2 σ_Δ; every 95 % paired interval holds 0).

    .venv/bin/python benchmarks/study/calibration_winner_checks.py --out /tmp/winner --jobs 2
    .venv/bin/python benchmarks/study/calibration_winner_checks.py --out /tmp/winner --report-only

About 45 CPU-min (two settings of 10 packings of about 6 million steps each). The scan's own
point (P* = 100, u = 0.005 at dt = 2e-4) is read from results/calibration.nc, not rerun: the
same seeds give the same packings (the run checks that the parameters are the scan's).
"""

from __future__ import annotations

import argparse
import math
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet.dem import SimulationParameters
from granet.study.calibration import run_point, write_point
from granet.study.calibration.choice import HEADLINES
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
T95_9 = 2.262  # Student's t, 95 %, 9 degrees of freedom (10 paired seeds)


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


def _stats(values: np.ndarray) -> tuple[float, float, float]:
    values = values[np.isfinite(values)]
    sd = float(values.std(ddof=1))
    return float(values.mean()), sd / math.sqrt(values.size), sd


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
    winner = {q: scan[q].sel(**here, case="A/1024").values for q in HEADLINES}
    slow, check = load_point(out / SLOW / "point.nc"), load_point(out / CHECK / "point.nc")
    lines = [f"## Convergence in u: u = {NUMBER:g} (scan) against u = {SLOWER:g}", ""]
    lines += ["| quantity | u = 0.005 | u = 0.0025 | Δ | 2σ_Δ | Δ / seed SD | converged |"]
    lines += ["|---|---|---|---|---|---|---|"]
    for q in HEADLINES:
        (a, sa, sd), (b, sb, _) = _stats(winner[q]), _stats(slow[q].values)
        delta, sigma = b - a, math.hypot(sa, sb)
        ok = "yes" if abs(delta) <= 2 * sigma else "**no**"
        lines.append(
            f"| {HEADLINES[q][2]} | {a:.4g} ± {sa:.2g} | {b:.4g} ± {sb:.2g} | {delta:+.3g} | "
            f"{2 * sigma:.3g} | {delta / sd:+.2f} | {ok} |"
        )
    lines += ["", f"## Time step: u = {NUMBER:g} at dt = {CHECK_DT:g} against 2e-4, by seed", ""]
    lines += [
        "| quantity | bias | 95 % interval | bias / seed SD | holds 0 |",
        "|---|---|---|---|---|",
    ]
    for q in HEADLINES:
        diff = check[q].values - winner[q]
        d = diff[np.isfinite(diff)]
        half = T95_9 * d.std(ddof=1) / math.sqrt(d.size)
        sd = float(np.nanstd(winner[q], ddof=1))
        holds = "yes" if d.mean() - half <= 0 <= d.mean() + half else "**no**"
        lines.append(
            f"| {HEADLINES[q][2]} | {d.mean():+.3g} | [{d.mean() - half:+.3g}, "
            f"{d.mean() + half:+.3g}] | {d.mean() / sd:+.2f} | {holds} |"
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
