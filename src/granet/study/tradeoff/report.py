"""results/tradeoff.md: the trade study's method, verdicts, biases in users' units, costs, the
Pareto front, the knobs and the presets' contracts, from the trade dataset (so that the text
always matches the data)."""

from __future__ import annotations

import math

import numpy as np
import xarray as xr
import yaml

from granet.study.statistics import student_t_quantile, welch_dof
from granet.study.sweep import format_value
from granet.study.tradeoff.choice import (
    contract_rule,
    family_level,
    knob_candidates,
    overrides_text,
    preset_block,
    preset_contract,
    sample_tradeoff,
)
from granet.study.tradeoff.design import PAPER
from granet.study.tradeoff.gather import reference_seed_count
from granet.study.tradeoff.measure import HEADLINES, QUANTITIES, SECONDARY

__all__ = [
    "bias_cell",
    "cost_table",
    "knob_summary",
    "pareto_summary",
    "preset_summary",
    "quantity_table",
    "reduction_summary",
    "reference_table",
    "render_document",
    "verdict_table",
]


def _columns(ds: xr.Dataset) -> list[str]:
    return [str(c) for c in ds["case"].values]


def _header(first: str, ds: xr.Dataset) -> list[str]:
    cases = _columns(ds)
    return [
        "| " + " | ".join([first, *cases]) + " |",
        "|" + "---|" * (len(cases) + 1),
    ]


def _setting_label(ds: xr.Dataset, i: int) -> str:
    label = f"`{ds['setting'].values[i]}`"
    if ds["kind"].values[i] not in ("reference",) and ds["reference"].values[i] != ds.attrs.get(
        "reference_setting"
    ):
        label += f" (vs `{ds['reference'].values[i]}`)"
    return label


def bias_cell(ds: xr.Dataset, name: str, i: int, j: int) -> str:
    """One cell of a quantity table: ``b [low, high] (b/SD)``; bold where a headline is outside
    the contract; ``–`` where the setting is not run on the case."""
    if not ds["run"].values[i, j]:
        return "–"
    bias = float(ds[f"{name}_bias"].values[i, j])
    if not math.isfinite(bias):
        return "n/a"
    low, high = (float(ds[f"{name}_bias_{end}"].values[i, j]) for end in ("low", "high"))
    ratio = float(ds[f"{name}_bias_sd"].values[i, j])
    interval = f" [{low:+.3g}, {high:+.3g}]" if math.isfinite(low) else ""
    text = f"{bias:+.3g}{interval} ({ratio:+.2f})" if math.isfinite(ratio) else f"{bias:+.3g}"
    outside = name in HEADLINES and not ds[f"{name}_within"].values[i, j]
    return f"**{text}**" if outside else text


def quantity_table(ds: xr.Dataset, name: str) -> str:
    """The table of quantity ``name``: one row per setting (the reference left out), one column
    per case, each cell the bias, its interval and the bias in seed SDs of the reference."""
    rows = _header("setting", ds)
    for i in range(ds.sizes["setting"]):
        if ds["kind"].values[i] == "reference":
            continue
        cells = [bias_cell(ds, name, i, j) for j in range(ds.sizes["case"])]
        rows.append("| " + " | ".join([_setting_label(ds, i), *cells]) + " |")
    return "\n".join(rows)


def reference_table(ds: xr.Dataset) -> str:
    """The reference's seed mean ± seed SD of every quantity at every case: the users' unit of
    the biases."""
    reference = list(ds["setting"].values).index(ds.attrs["reference_setting"])
    rows = _header("quantity", ds)
    for name, (_, _, label) in QUANTITIES.items():
        cells = []
        for j in range(ds.sizes["case"]):
            mean = float(ds[f"{name}_mean"].values[reference, j])
            sd = float(ds[f"{name}_sd"].values[reference, j])
            cells.append(f"{mean:.4g} ± {sd:.2g}")
        rows.append("| " + " | ".join([label, *cells]) + " |")
    return "\n".join(rows)


def verdict_table(ds: xr.Dataset) -> str:
    """One row per setting, one column per case: ✓ where the contract holds, else ✗ and the
    headline furthest out (its bias in seed SDs); ``–`` where not run."""
    rows = _header("setting", ds)
    labels = {name: label for name, (_, _, label) in HEADLINES.items()}
    for i in range(ds.sizes["setting"]):
        cells = []
        for j in range(ds.sizes["case"]):
            if not ds["run"].values[i, j]:
                cells.append("–")
                continue
            worst = str(ds["worst_quantity"].values[i, j])
            ratio = float(ds["worst_bias_sd"].values[i, j])
            jammed = int(np.nansum(ds["jammed"].values[i, j]))
            seeds = int(ds["seed_count"].values[i])
            note = "" if jammed == seeds else f" ({jammed}/{seeds} jammed)"
            if ds["contract_met"].values[i, j]:
                cells.append(f"✓ {labels.get(worst, worst)} {ratio:+.2f}{note}")
            else:
                cells.append(f"**✗ {labels.get(worst, worst)} {ratio:+.2f}**{note}")
        rows.append("| " + " | ".join([_setting_label(ds, i), *cells]) + " |")
    return "\n".join(rows)


def cost_table(ds: xr.Dataset) -> str:
    """One row per setting, one column per case: CPU seconds and steps per packing (seed means)
    and the speed-ups over paper in CPU time and in steps."""
    rows = _header("setting", ds)
    for i in range(ds.sizes["setting"]):
        cells = []
        for j in range(ds.sizes["case"]):
            if not ds["run"].values[i, j]:
                cells.append("–")
                continue
            cpu = float(ds["cpu_seconds_per_packing"].values[i, j])
            steps = float(ds["steps_per_packing"].values[i, j])
            fast_cpu = float(ds["speedup_cpu_seconds"].values[i, j])
            fast_steps = float(ds["speedup_steps"].values[i, j])
            cells.append(f"{cpu:.2f} s, {steps:.0f} (×{fast_cpu:.2f}, ×{fast_steps:.2f})")
        rows.append("| " + " | ".join([_setting_label(ds, i), *cells]) + " |")
    return "\n".join(rows)


def pareto_summary(ds: xr.Dataset) -> str:
    """Per sample, the settings on the Pareto front of CPU time against error, cheapest first."""
    lines = []
    for sample in dict.fromkeys(str(s) for s in ds["sample"].values):
        rows = sorted(
            (r for r in sample_tradeoff(ds, sample) if r["front"]), key=lambda r: r["cpu"]
        )
        parts = [
            f"`{r['setting']}` (CPU ×{r['cpu_relative']:.2f} of paper, error "
            f"{r['error']:.2f} SD, bound {r['error_bound']:.2f}"
            f"{', contract met' if r['met'] else ''})"
            for r in rows
        ]
        lines.append(f"- {sample}: " + "; ".join(parts))
    return "\n".join(lines)


def knob_summary(ds: xr.Dataset) -> str:
    """Markdown list of :func:`knob_candidates`: each single knob kept or not, and why."""
    candidates = knob_candidates(ds)
    if not candidates:
        return "- (no single-knob settings in this grid)"
    lines = []
    for name, c in candidates.items():
        verdict = (
            "**kept**: the contract holds at every case"
            if c["kept"]
            else f"not kept: the contract fails at {', '.join(c['failed'])}"
        )
        lines.append(
            f"- `{name}`: {verdict}; ×{c['speedup_steps']:.2f} fewer steps and CPU time "
            f"×{c['speedup_cpu']:.2f} against paper (summed over its cases)"
        )
    return "\n".join(lines)


def preset_summary(ds: xr.Dataset) -> str:
    """Per preset measured by the grid: where it is verified, fixed or refused, its speed-up,
    and the block to paste under ``presets:`` in config.yaml."""
    presets = [str(p) for p, k in zip(ds["preset"].values, ds["kind"].values, strict=True)
               if k == "preset"]  # fmt: skip
    if not presets:
        return "No preset of config.yaml is measured by this grid (a setting `{preset: name}`)."
    parts = []
    for preset in dict.fromkeys(presets):
        contract = preset_contract(ds, preset)
        verified = "; ".join(
            f"{s} at N = {', '.join(map(str, sizes))}" for s, sizes in contract["verified"].items()
        )
        lines = [
            f"### `{preset}`",
            "",
            f"Speed-up over paper over all its cases: CPU time ×{contract['speedup_cpu']:.2f}, "
            f"steps ×{contract['speedup_steps']:.2f}.",
            "",
            f"- verified: {verified or 'nowhere'}",
        ]
        for sample, fix in contract["samples"].items():
            lines.append(f"- {sample}: verified with the measured fix {overrides_text(fix)}")
        for sample, entry in contract["refused"].items():
            label = QUANTITIES[entry["quantity"]][2]
            lines.append(
                f"- {sample}: **refused** (worst at N = {entry['N']}: {label} bias "
                f"{entry['bias']:+.3g}, interval [{entry['low']:+.3g}, {entry['high']:+.3g}], "
                f"{entry['bias'] / entry['sd']:+.2f} seed SD)"
            )
        lines += [
            "",
            "The block for config.yaml (under `presets:`; `snakemake -n --config "
            f"preset={preset}` then refuses what it does not verify):",
            "",
            "```yaml",
            preset_block(ds, preset).rstrip(),
            "```",
        ]
        parts.append("\n".join(lines))
    return "\n\n".join(parts)


def reduction_summary(ds: xr.Dataset) -> str:
    """Markdown lines on each ``reduction`` setting compared with a setting other than the
    grid's reference: the largest same-seed difference of every quantity (0 = reproduced
    exactly) and the CPU and steps ratios to it."""
    lines = []
    reference = ds.attrs["reference_setting"]
    names = list(ds["setting"].values)
    for i, setting in enumerate(names):
        if ds["kind"].values[i] != "reduction" or ds["reference"].values[i] == reference:
            continue
        base = names.index(str(ds["reference"].values[i]))
        for j, case in enumerate(ds["case"].values):
            if not ds["run"].values[i, j]:
                continue
            diffs = ", ".join(
                f"{label} {float(ds[f'{q}_paired_max'].values[i, j]):.3g}"
                for q, (_, _, label) in QUANTITIES.items()
            )
            cpu = ds["cpu_seconds_per_packing"].values
            steps = ds["steps_per_packing"].values
            lines.append(
                f"- `{setting}` vs `{names[base]}`, {case}: largest same-seed difference {diffs}; "
                f"steps ratio {float(steps[base, j] / steps[i, j]):.3f}; CPU speed-up "
                f"{float(cpu[base, j] / cpu[i, j]):.2f}"
            )
    return "\n".join(lines) or "- (no reduction settings in this grid)"


def _reference_text(ds: xr.Dataset) -> str:
    design = yaml.safe_load(ds.attrs["design"])
    reference = ds.attrs["reference_setting"]
    entry = next(s for s in design["settings"] if s["name"] == reference)
    changes = {}
    for per_sample in entry["changes"].values():
        changes.update(per_sample)
    paper = next(iter(design["paper_parameters"].values()))
    if not changes:
        return f"`{reference}` (the paper's settings)"
    parts = ", ".join(
        f"{key} = {format_value(value)} (paper {format_value(paper[key])})"
        for key, value in changes.items()
    )
    return f"`{reference}`: {parts}"


def _convergence_text(ds: xr.Dataset) -> str:
    """The reference's own error: each convergence setting's worst headline, in seed SDs."""
    lines = []
    for i in range(ds.sizes["setting"]):
        if ds["kind"].values[i] != "convergence":
            continue
        for j, case in enumerate(ds["case"].values):
            if ds["run"].values[i, j]:
                worst = HEADLINES[str(ds["worst_quantity"].values[i, j])][2]
                met = "contract met" if ds["contract_met"].values[i, j] else "**contract not met**"
                lines.append(
                    f"- `{ds['setting'].values[i]}` at {case}: largest headline bias {worst} "
                    f"{float(ds['worst_bias_sd'].values[i, j]):+.2f} seed SD ({met})"
                )
    return "\n".join(lines) or "- (no convergence setting in this grid)"


def _paper_text(ds: xr.Dataset) -> str:
    """Paper's own error against the reference, per case."""
    if ds.attrs["reference_setting"] == PAPER:
        return "- paper is the reference of this grid."
    i = list(ds["setting"].values).index(PAPER)
    parts = []
    for j, case in enumerate(ds["case"].values):
        worst = HEADLINES[str(ds["worst_quantity"].values[i, j])][2]
        mark = "✓" if ds["contract_met"].values[i, j] else "✗"
        parts.append(f"{case} {mark} {worst} {float(ds['worst_bias_sd'].values[i, j]):+.2f}")
    return "- `paper` against the reference (worst headline in seed SDs): " + "; ".join(parts)


def _family_width(ds: xr.Dataset) -> float:
    """The family-wise half-width in seed SDs of the bias of a setting at the grid's n seeds
    against the reference at its m seeds, for equal spreads: t_{(1 + level)/2, ν} √(1/n + 1/m)
    with Welch's ν = (1/n + 1/m)² / (1/(n²(n − 1)) + 1/(m²(m − 1)))."""
    n = int(ds.sizes["seed"])
    m = reference_seed_count(ds)
    dof = float(welch_dof(math.sqrt(1.0 / n), n, math.sqrt(1.0 / m), m))
    quantile = student_t_quantile(0.5 * (1.0 + family_level(ds)), dof)
    return quantile * math.sqrt(1.0 / n + 1.0 / m)


def _seeds_text(ds: xr.Dataset) -> str:
    """The seeds of the points: the grid's, and the settings run at fewer."""
    grid = int(ds.sizes["seed"])
    text = (
        f"{grid} seeds per point (seeds {', '.join(str(int(s)) for s in ds['seed'].values)}; "
        "the same seeds, hence the same initial placements, for every setting)"
    )
    fewer = []
    for name, count in zip(ds["setting"].values, ds["seed_count"].values, strict=True):
        if int(count) < grid:
            used = ds["seed"].values[ds["jammed"].sel(setting=name).notnull().any("case").values]
            fewer.append(f"`{name}` at {int(count)} (seeds {', '.join(map(str, used))})")
    if fewer:
        text += (
            "; run at fewer seeds: " + "; ".join(fewer) + ". The reference is not itself a "
            "candidate: its seed error enters every bias as SEM_ref, so fewer reference seeds "
            "widen every interval (by √(1/n + 1/m) / √(2/n)) for a smaller cost"
        )
    return text


def render_document(ds: xr.Dataset, timing: str | None = None) -> str:
    """results/tradeoff.md from the trade dataset ``ds`` (so the text always matches the data);
    ``timing``, when given, is the output of benchmarks/study/tradeoff_timing.py (a same-moment
    timing of two settings), shown verbatim."""
    seeds = int(ds.sizes["seed"])
    reference_seeds = reference_seed_count(ds)
    cases = ", ".join(_columns(ds))
    headlines = ", ".join(label for _, _, label in HEADLINES.values())
    secondary = ", ".join(label for _, _, label in SECONDARY.values())
    confidence = f"{100 * float(ds.attrs['confidence']):g} %"
    tables = "\n\n".join(
        f"### {label}{'' if name in HEADLINES else ' (not in the contract)'}\n\n"
        f"{QUANTITIES[name][0]}.\n\n{quantity_table(ds, name)}"
        for name, (_, _, label) in QUANTITIES.items()
    )
    return f"""# Speed against accuracy: the trade study and the presets

Made by `snakemake --cores 2 tradeoff` (rules in `workflow/rules/tradeoff.smk`, grid in
`config/tradeoff.yaml`, logic in `granet.study.tradeoff`). Outputs: `results/tradeoff.nc`,
`results/figures/tradeoff.png` / `.pdf` and this file, which is regenerated from the data
(do not edit it by hand). Dataset commit: `{ds.attrs.get("git_commit", "unknown")}`.

## Method

- Cases (sample/N): {cases}; {_seeds_text(ds)}.
- Every setting is applied to config.yaml as a preset is (`dem:` ← the setting ← the sample's
  own overrides), so what is verified is what a preset runs. `paper` is preset paper; a setting
  `{{preset: fast}}` is the preset of config.yaml with its per-sample overrides; a *fix* is a
  preset with extra overrides on some cases (a candidate per-sample fix).
- Reference {_reference_text(ds)}. Every bias is measured from it, paper's included.
- Headline quantities (the contract): {headlines}; also measured: {secondary}
  (`granet.study.tradeoff.measure`).
- Bias b = seed mean − the reference's seed mean; its {confidence} interval b ± t σ_b with
  σ_b = √(SEM² + SEM_ref²) and Welch's degrees of freedom; the bias in seed SDs b / SD_ref, SD_ref
  the reference's seed-to-seed standard deviation of that quantity at that case (the users'
  unit: how the bias compares with the spread from one packing to the next).
- Contract of a (setting, case): {contract_rule(ds)}. A setting without any bias passes a case
  with probability ≥ {confidence} (at {100 * family_level(ds):.3g} % per quantity); with
  {seeds} seeds against the reference's {reference_seeds} and equal spreads the family-wise
  half-width is ≈ {_family_width(ds):.2f} seed
  SD, so the tolerance clause decides only where the interval is narrower than it.
- Cost: CPU time of the protocol (packing attribute `cpu_seconds`) and its steps, per packing
  (seed means); speed-ups ×: paper's cost per packing over the setting's (> 1 is cheaper
  than paper).
  Wall times are in the dataset but not used (the machine is shared).

## Verdicts

✓: the contract holds; ✗: it does not. Each cell names the headline furthest out and its bias
in seed SDs of the reference.

{verdict_table(ds)}

The reference's own error (a finer setting against it) and paper's:

{_convergence_text(ds)}
{_paper_text(ds)}

## Pareto front: CPU time against error, per sample

Error: the largest |b| / SD_ref over the headlines and the sample's cases (bar: up to the
upper end of the family-wise interval); cost: CPU time per packing summed over the sample's
cases, relative to paper. On the front: no other setting is both cheaper and closer.

![trade](figures/tradeoff.png)

{pareto_summary(ds)}

## Presets

{preset_summary(ds)}

## Single knobs

{knob_summary(ds)}

## Cost per packing

CPU seconds and steps per packing, and (×CPU, ×steps) over paper.

{cost_table(ds)}

## Bias of every quantity

Each cell: b [interval] (b / SD_ref); bold: a headline outside the contract.

{tables}

## The reference in users' units

Seed mean ± seed SD of the reference.

{reference_table(ds)}

## Reductions against the setting they reduce

An exact reduction (e.g. μ = 0 without the tangential machinery) reproduces its reference seed
by seed (largest same-seed difference 0); one that changes the protocol is kept only where it
meets the contract against it (its row of the verdicts).

{reduction_summary(ds)}
{_timing_section(timing, ds)}
`snakemake --cores 2` runs preset `paper` unless `preset: <name>` is set in config.yaml (or
`--config preset=<name>`); a preset with a contract runs only the samples and sizes it verifies.
"""


def _timing_section(timing: str | None, ds: xr.Dataset) -> str:
    """The same-moment timing, when its two settings (named in its first line, ``# tradeoff_
    timing.py <a> <b> ...``) are settings of this dataset; else nothing (a stale timing)."""
    if not timing:
        return ""
    words = timing.split()
    names = set(str(s) for s in ds["setting"].values)
    if len(words) < 4 or words[1] != "tradeoff_timing.py" or not {words[2], words[3]} <= names:
        return ""
    return f"""
## Same-moment timing

The grid's jobs ran at different moments of a shared machine, so their times carry different
loads. Interleaved runs of two settings in one process, same seeds
(`benchmarks/study/tradeoff_timing.py`, output kept in `results/tradeoff_timing.txt`):

```
{timing.strip()}
```
"""
