"""results/calibration.md: the protocol scan's tables, the rule's choice and what it shows."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr

from granet.study.calibration import choice
from granet.study.calibration.measure import (
    INTERIOR_DISTANCE,
    NEAR_CORNER,
    NEAR_WALL,
    SLOPE_RANGES,
    VERDICT_CODES,
)
from granet.study.fidelity import CLAIMS

__all__ = ["report"]

_SYMBOL = {2: "✓", 1: "½", 0: "✗", -1: "–"}
_WORD = {code: word for word, code in VERDICT_CODES.items()}


def _mean_sem(values: np.ndarray) -> tuple[float, float]:
    values = np.asarray(values, dtype=np.float64)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return math.nan, math.nan
    if values.size == 1:
        return float(values[0]), math.nan
    return float(values.mean()), float(values.std(ddof=1) / math.sqrt(values.size))


def _cell(values: np.ndarray, digits: int = 2) -> str:
    mean, sem = _mean_sem(values)
    if not math.isfinite(mean):
        return "–"
    if not math.isfinite(sem):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ± {sem:.{digits}f}"


def _grid_table(ds: xr.Dataset, title: str, cell) -> list[str]:
    numbers = [float(u) for u in ds["quasi_static"].values]
    lines = [f"**{title}**", "", "| P* \\ u | " + " | ".join(f"{u:g}" for u in numbers) + " |"]
    lines.append("|---|" + "---|" * len(numbers))
    for pressure in ds["pressure"].values:
        cells = [cell(float(pressure), u) for u in numbers]
        lines.append(f"| {float(pressure):g} | " + " | ".join(cells) + " |")
    return lines + [""]


def _points(ds: xr.Dataset):
    for pressure in ds["pressure"].values:
        for number in ds["quasi_static"].values:
            yield float(pressure), float(number)


def report(ds: xr.Dataset) -> str:
    """The markdown report of a calibration dataset (:func:`~.gather.gather`)."""
    case = str(ds["case"].values[0])
    at = lambda p, u: {"pressure": p, "quasi_static": u, "case": case}  # noqa: E731
    lines = [
        f"Cases: {', '.join(str(c) for c in ds['case'].values)}; "
        f"{ds.sizes['seed']} seeds per point. The rule: docs/calibration.md.",
        "",
        "## Statements reproduced and cost",
        "",
    ]
    lines += _grid_table(
        ds,
        "Score = reproduced + ½ partly (of the claims available)",
        lambda p, u: (
            f"{float(ds['score'].sel(pressure=p, quasi_static=u)):g} / "
            f"{int(ds['claims_available'].sel(pressure=p, quasi_static=u))}"
        ),
    )
    lines += _grid_table(
        ds,
        "CPU per packing [s] (jammed seeds / seeds)",
        lambda p, u: (
            f"{float(ds['cpu_per_packing'].sel(pressure=p, quasi_static=u)):.1f} "
            f"({int(np.nansum(ds['jammed'].sel(at(p, u)).values))}/{ds.sizes['seed']})"
        ),
    )
    lines += _grid_table(
        ds,
        "Steps per packing (seed mean)",
        lambda p, u: f"{np.nanmean(ds['steps'].sel(at(p, u)).values):.3g}",
    )
    lines += [
        "## Every claim at every point",
        "",
        "✓ reproduced, ½ partly, ✗ not reproduced, – not available at this point "
        "(its cases do not allow it).",
        "",
    ]
    labels = [f"{p:g}/{u:g}" for p, u in _points(ds)]
    lines.append("| claim (§) | " + " | ".join(labels) + " |")
    lines.append("|---|" + "---|" * len(labels))
    sections = {claim.key: claim.section for claim in CLAIMS}
    for key in ds["claim"].values:
        row = [
            _SYMBOL[int(ds["claim_overall"].sel(pressure=p, quasi_static=u, claim=key))]
            for p, u in _points(ds)
        ]
        lines.append(f"| {key} (§{sections.get(str(key), '?')}) | " + " | ".join(row) + " |")
    lines += ["", "Values ± σ of the claims (first variant, the paper's method as read):", ""]
    lines.append("| claim | paper | " + " | ".join(labels) + " |")
    lines.append("|---|---|" + "---|" * len(labels))
    ranges = {claim.key: claim.paper_range for claim in CLAIMS}
    for key in ds["claim"].values:
        cells = []
        for p, u in _points(ds):
            value = float(ds["claim_value"].sel(pressure=p, quasi_static=u, claim=key, case=case))
            error = float(ds["claim_error"].sel(pressure=p, quasi_static=u, claim=key, case=case))
            cells.append(
                "–"
                if not math.isfinite(value)
                else f"{value:.3g}" + (f" ± {error:.2g}" if math.isfinite(error) else "")
            )
        low, high = ranges.get(str(key), (math.nan, math.nan))
        lines.append(f"| {key} | {low:g}–{high:g} | " + " | ".join(cells) + " |")
    lines += ["", "## The nodes/N slope, read several ways", ""]
    for key, (low, high) in SLOPE_RANGES.items():
        title = f"over {low:g} ≤ f/<F> ≤ {high:g}" + (
            " (the paper's reading)" if key == "1_2" else ""
        )
        lines += _grid_table(
            ds,
            title,
            lambda p, u, key=key: _cell(ds[f"node_fraction_slope_{key}"].sel(at(p, u)).values),
        )
    centres = [float(c) for c in ds["f_local"].values]
    lines += ["**Local slope** −d ln(nodes/N)/d(f/<F>) over f ± 0.25 (seed mean)", ""]
    lines.append("| P* / u | " + " | ".join(f"{c:g}" for c in centres) + " |")
    lines.append("|---|" + "---|" * len(centres))
    for p, u in _points(ds):
        curve = np.nanmean(ds["local_slope"].sel(at(p, u)).values, axis=0)
        lines.append(f"| {p:g}/{u:g} | " + " | ".join(f"{v:.2f}" for v in curve) + " |")
    lines += ["", "## Where the strong network lives, and the interior-only reading", ""]
    lines += _grid_table(
        ds,
        f"Share of the bulk grains within {NEAR_WALL:g} d of a wall / "
        f"{NEAR_CORNER:g} d of a corner",
        lambda p, u: (
            _cell(ds["grain_near_wall"].sel(at(p, u)).values)
            + " / "
            + _cell(ds["grain_near_corner"].sel(at(p, u)).values)
        ),
    )
    for f in ("1", "2", "3"):
        lines += _grid_table(
            ds,
            f"Share of the nodes at f/<F> = {f} near a wall / a corner",
            lambda p, u, f=f: (
                _cell(ds[f"node_near_wall_f{f}"].sel(at(p, u)).values)
                + " / "
                + _cell(ds[f"node_near_corner_f{f}"].sel(at(p, u)).values)
            ),
        )
    lines += _grid_table(
        ds,
        f"Share of the contacts with F > <F> within {NEAR_WALL:g} d of a wall",
        lambda p, u: _cell(ds["strong_contact_near_wall"].sel(at(p, u)).values),
    )
    lines += _grid_table(
        ds,
        f"nodes/N slope over 1–2, counting only grains farther than {INTERIOR_DISTANCE:g} d "
        "from every wall (against all grains, above)",
        lambda p, u: _cell(ds["interior_node_fraction_slope_1_2"].sel(at(p, u)).values),
    )
    lines += _choice_section(ds)
    return "\n".join(lines) + "\n"


def _choice_section(ds: xr.Dataset) -> list[str]:
    lines = ["## The choice", ""]
    try:
        winner, runner_up = choice.choose(ds)
    except ValueError as exc:
        return lines + [str(exc), ""]
    lines.append("Ranking (eligible first, score, then CPU per packing):")
    lines.append("")
    lines.append("| rank | point | score | claims | CPU per packing [s] | eligible |")
    lines.append("|---|---|---|---|---|---|")
    for rank, point in enumerate(choice.ranking(ds), start=1):
        lines.append(
            f"| {rank} | {point.label} | {point.score:g} | {point.available} | "
            f"{point.cpu:.1f} | {'yes' if point.eligible else 'no'} |"
        )
    pressure, number, how = choice.default_point(ds)
    lines += [
        "",
        f"**Winner**: {winner.label} (score {winner.score:g}). "
        + (f"**Runner-up**: {runner_up.label} (score {runner_up.score:g})." if runner_up else ""),
        "",
        f"Convergence in u: {how}. **Default**: P* = {pressure:g}, u = {number:g}.",
        "",
    ]
    rows = choice.convergence(ds, winner.pressure, winner.quasi_static)
    if rows:
        lines += [
            "| quantity | case | u | slower u | Δ | 2σ_Δ | converged |",
            "|---|---|---|---|---|---|---|",
        ]
        for r in rows:
            lines.append(
                f"| {r['quantity']} | {r['case']} | {r['here']:.4g} | {r['slower']:.4g} | "
                f"{r['delta']:+.3g} | {2 * r['sigma']:.3g} | "
                f"{'yes' if r['converged'] else '**no**'} |"
            )
        lines.append("")
    front = choice.pareto_front(ds)
    cheap = choice.cheapest_within(ds)
    lines += [
        "**The trade** (statements reproduced against CPU per packing): the Pareto front, "
        "cheapest first: "
        + "; ".join(f"{p.label} ({p.score:g}, {p.cpu:.1f} s)" for p in front)
        + f". Cheapest within one statement of the best: {cheap.label} ({cheap.score:g}, "
        f"{cheap.cpu:.1f} s).",
        "",
    ]
    if ds.attrs.get("runner_up"):
        lines += [
            f"**The runner-up at more cases** ({ds.attrs['runner_up']}; every case): score "
            f"{ds.attrs['runner_up_score']:g}.",
            "",
            "| claim | " + " | ".join(str(c) for c in ds["case_all"].values) + " | overall |",
            "|---|" + "---|" * (ds.sizes["case_all"] + 1),
        ]
        for key in ds["claim"].values:
            cells = [_SYMBOL[int(v)] for v in ds["runner_up_claim_verdict"].sel(claim=key).values]
            overall = _WORD[int(ds["runner_up_claim_overall"].sel(claim=key))]
            lines.append(f"| {key} | " + " | ".join(cells) + f" | {overall} |")
        lines.append("")
    rows = choice.time_step_rows(ds)
    if rows:
        lines += [
            f"**Time step** ({ds.attrs['time_step_check']} against its grid point, paired "
            "by seed):",
            "",
            "| quantity | case | grid | check | bias [95 %] | bias / SD |",
            "|---|---|---|---|---|---|",
        ]
        for r in rows:
            lines.append(
                f"| {r['quantity']} | {r['case']} | {r['grid']:.4g} | {r['check']:.4g} | "
                f"{r['bias']:+.3g} [{r['low']:+.3g}, {r['high']:+.3g}] | "
                f"{r['bias_sd']:+.2f} |"
            )
        lines.append("")
    return lines
