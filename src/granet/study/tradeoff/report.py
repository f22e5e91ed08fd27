"""results/tradeoff.md: the trade study's method, table, reductions, knobs and presets, from
the trade dataset (so that the text always matches the data)."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np
import xarray as xr
import yaml

from granet.dem import SimulationParameters
from granet.study.sweep import format_value
from granet.study.tradeoff.choice import choose_fast, knob_candidates, speedup
from granet.study.tradeoff.dataset import SIGNIFICANCE
from granet.study.tradeoff.grid import REFERENCE, time_step_limit
from granet.study.tradeoff.measure import HEADLINES

__all__ = [
    "fast_summary",
    "knob_summary",
    "markdown_table",
    "per_packing",
    "reduction_summary",
    "render_document",
]


def per_packing(ds: xr.Dataset, cost: str) -> np.ndarray:
    """Seed mean of a cost per packing, (setting, N): c_total / (seeds with a value)."""
    return ds[f"{cost}_total"].values / ds[cost].notnull().sum("seed").values.clip(min=1)


def _cell(ds: xr.Dataset, name: str, i: int, j: int) -> str:
    deviation = float(ds[f"{name}_deviation"].values[i, j])
    sigma = float(ds[f"{name}_deviation_sigma"].values[i, j])
    if not np.isfinite(deviation):
        return "n/a"
    text = f"{deviation:+.3g} ± {sigma:.2g}" if np.isfinite(sigma) else f"{deviation:+.3g}"
    return f"**{text}**" if ds[f"{name}_significant"].values[i, j] else text


def markdown_table(ds: xr.Dataset) -> str:
    """The trade table: one row per (setting, N) that is run.

    Columns: setting, N, seeds that gave a jammed packing (the others stopped with an error,
    see the point's log), wall time, CPU time and steps per packing (seed means), the speed-ups
    in steps and in CPU time (reference / setting, summed over seeds), and per headline
    Δ ± σ_Δ from the setting's reference (bold: |Δ| > 2 σ_Δ).
    """
    labels = [label for _, _, label in HEADLINES.values()]
    head = [
        "setting",
        "N",
        "wall s",
        "CPU s",
        "steps",
        "×steps",
        "×CPU",
        *[f"Δ{x}" for x in labels],
    ]
    rows = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    wall = per_packing(ds, "wall_seconds")
    cpu = per_packing(ds, "cpu_seconds")
    steps = per_packing(ds, "steps")
    for i, setting in enumerate(ds["setting"].values):
        for j, n in enumerate(ds["N"].values):
            if not ds["run"].values[i, j]:
                continue
            name = str(setting)
            if ds["reference"].values[i] != REFERENCE:
                name += f" (vs {ds['reference'].values[i]})"
            jammed = f"{int(np.nansum(ds['jammed'].values[i, j]))}/{ds.sizes['seed']}"
            cells = [
                f"`{name}`", str(int(n)), jammed, f"{wall[i, j]:.1f}", f"{cpu[i, j]:.1f}",
                f"{steps[i, j]:.0f}", f"{float(ds['speedup_steps'].values[i, j]):.2f}",
                f"{float(ds['speedup_cpu_seconds'].values[i, j]):.2f}",
                *[_cell(ds, q, i, j) for q in HEADLINES],
            ]  # fmt: skip
            rows.append("| " + " | ".join(cells) + " |")
    return "\n".join(rows)


def reduction_summary(ds: xr.Dataset) -> str:
    """Markdown lines on each ``reduction`` setting: the largest same-seed difference of every
    headline result from its reference (0 = reproduced exactly) and the measured CPU speed-up."""
    lines = []
    for i, setting in enumerate(ds["setting"].values):
        # a reduction's base scene (reference paper) is a change of physics, not a reduction
        if ds["kind"].values[i] != "reduction" or ds["reference"].values[i] == REFERENCE:
            continue
        for j, n in enumerate(ds["N"].values):
            if not ds["run"].values[i, j]:
                continue
            diffs = ", ".join(
                f"{label} {float(ds[f'{q}_paired_max'].values[i, j]):.3g}"
                for q, (_, _, label) in HEADLINES.items()
            )
            lines.append(
                f"- `{setting}` vs `{ds['reference'].values[i]}`, N = {int(n)}: largest same-seed "
                f"difference {diffs}; steps ratio "
                f"{float(ds['speedup_steps'].values[i, j]):.3f}; CPU speed-up "
                f"{float(ds['speedup_cpu_seconds'].values[i, j]):.2f}, wall speed-up "
                f"{float(ds['speedup_wall_seconds'].values[i, j]):.2f}"
            )
    return "\n".join(lines) or "- (no reduction settings in this grid)"


def fast_summary(ds: xr.Dataset) -> str:
    """Markdown of the chosen ``fast`` preset: its overrides (YAML), speed-ups and errors."""
    fast = choose_fast(ds)
    if fast is None:
        return "No combination in this grid stays within seed error of `paper` at every size."
    i = list(ds["setting"].values).index(fast["setting"])
    overrides = yaml.safe_dump({"fast": fast["overrides"]}, sort_keys=True).strip()
    lines = [
        f"Chosen combination: `{fast['setting']}`. Preset (add under `presets:` in config.yaml):",
        "",
        "```yaml",
        overrides,
        "```",
        "",
        f"Measured speed-up over `paper` (summed over both sizes and all seeds): steps "
        f"×{fast['speedup_steps']:.2f}, CPU time ×{fast['speedup_cpu']:.2f}, wall time "
        f"×{fast['speedup_wall']:.2f} (the times carry the load of the shared machine at the "
        "moment each job ran; the steps do not).",
        "",
        "Its deviations from `paper` (Δ ± σ_Δ; none exceeds 2 σ_Δ):",
        "",
    ]
    for j, n in enumerate(ds["N"].values):
        parts = [f"{label} {_cell(ds, q, i, j)}" for q, (_, _, label) in HEADLINES.items()]
        lines.append(f"- N = {int(n)}: " + "; ".join(parts))
    return "\n".join(lines)


def knob_summary(ds: xr.Dataset) -> str:
    """Markdown list of :func:`knob_candidates`."""
    candidates = knob_candidates(ds)
    if not candidates:
        return "- no single knob value is both faster and within seed error"
    return "\n".join(
        f"- `{knob}`: fastest value within seed error {c['value']:g} (setting `{c['setting']}`, "
        f"×{c['speedup']:.2f} fewer steps, CPU time ×{speedup(ds, c['setting']):.2f})"
        for knob, c in candidates.items()
    )


def _reference_time_step_limit(reference: Mapping[str, Any]) -> float:
    """The engine's largest accepted time step for the reference parameters [τ]."""
    return time_step_limit(SimulationParameters(**reference))


def render_document(ds: xr.Dataset, timing: str | None = None) -> str:
    """results/tradeoff.md: method, the trade table, the reductions, the knob candidates and the
    ``fast`` preset, all from the trade dataset ``ds`` (so the text always matches the data);
    ``timing``, when given, is the output of workflow/scripts/tradeoff_timing.py (a same-moment
    timing of paper against fast), shown verbatim."""
    seeds = int(ds.sizes["seed"])
    sizes = ", ".join(str(int(n)) for n in ds["N"].values)
    reference = yaml.safe_load(ds.attrs["design"])["reference_parameters"]
    paper = ", ".join(
        f"{k} = {format_value(reference[k])}"
        for k in (
            "time_step",
            "wall_speed",
            "kinetic_energy_tolerance",
            "normal_stiffness",
            "normal_damping",
            "tangential_damping",
            "neighbour_skin",
        )  # fmt: skip
    )
    limit = _reference_time_step_limit(reference)
    return f"""# Speed against accuracy: the trade study and the presets

Made by `snakemake --cores 2 tradeoff` (rules in `workflow/rules/tradeoff.smk`, grid in
`config/tradeoff.yaml`, logic in `granet.study.tradeoff`). Outputs: `results/tradeoff.nc`,
`results/figures/tradeoff.png` / `.pdf` and this file, which is regenerated from the data
(do not edit it by hand). Dataset commit: `{ds.attrs.get("git_commit", "unknown")}`.

## Method

- Sample {ds.attrs.get("sample", "A")}, N = {sizes}, {seeds} seeds per point (seeds
  {", ".join(str(int(s)) for s in ds["seed"].values)}; the same seeds, hence the same initial
  placements, for every setting).
- Reference `paper`: the paper's settings of config.yaml (preset `paper`): {paper}.
- Time steps go up to the largest the engine accepts for these grains and this damping,
  {limit:.4g} τ (`granet.dem.stability_limit`: a fraction of min(2/ω_max, 2/c_max), ω_max the
  contact frequency and c_max the fastest dashpot rate); larger ones are refused before the run
  (with the paper's damping, 3e-4 τ heats up and never relaxes: the tangential dashpot, integrated
  explicitly, is then unstable).
- One knob at a time around the reference (`<knob>-<value>`), then named settings: combinations
  of knobs (candidates for the `fast` preset, verified as a whole) and the engine's reductions
  (compared with the same scene without the reduction).
- Varying k_n scales both damping coefficients by s = √(k_n / k_n,ref): the damping ratio
  ζ = γ / (2 √(k_n m_eff)) and so the restitution coefficient e = exp(−π ζ / √(1 − ζ²)) stay the
  reference's, as does k_s/k_n (a parameter of its own). It also divides the time step by s, so
  that each contact is resolved by the same number of steps (ω dt and γ dt / m as in the
  reference); only the contact duration (∝ 1/√k_n) and the overlaps at the target pressure
  (∝ 1/k_n) change.
- Every packing is analysed with `granet.network.analyze_packing`; the headline results are
  <k>, P(3), triangles per grain and d_B (greedy box covering) at f/<F> = 0, the f/<F> at
  which the largest cluster falls below N/2 (f½, linear interpolation on the threshold grid)
  and the final packing fraction φ.
- Deviation Δ = seed mean − the reference's seed mean, σ_Δ = √(SEM² + SEM_ref²) (SEM = sample
  standard deviation / √n over the seeds); a deviation is significant (**bold**) when
  |Δ| > {SIGNIFICANCE:g} σ_Δ. With {seeds} seeds a single test of this kind flags a pure-noise
  deviation about 5 % of the time, so across 6 quantities and several settings an isolated
  bold cell near 2 σ is to be expected by chance; a real effect shows as a trend along a knob.
- Cost: the protocol's wall-clock time (packing attribute `wall_seconds`), its CPU time
  (attribute `cpu_seconds`) and the number of steps, per packing (seed mean). The machine is
  shared by other work whose load changed during the run, so both times carry the load of the
  moment a job ran (CPU time too: shared caches and cores); speed-ups are ratios to the
  reference summed over seeds, ranked by steps, which cost the same for every setting that keeps
  the contact law and the neighbour skin.

## Table

jammed: seeds that gave a jammed packing (the others stopped with an error, named in
`results/logs/tradeoff/<setting>/N<N>.log`; their headline results are left out). Wall / CPU
time and steps per packing (seed means); ×steps and ×CPU: the reference's steps or
CPU time over the setting's (summed over seeds; > 1 is faster); Δ ± σ_Δ for each headline
result (bold: significant).

{markdown_table(ds)}

![trade](figures/tradeoff.png)

## Reductions (must reproduce their reference to round-off)

{reduction_summary(ds)}

## Single knobs: the fastest value within seed error

{knob_summary(ds)}

## The `fast` preset

{fast_summary(ds)}

{_timing_section(timing)}
`snakemake --cores 2` runs preset `paper` unless `preset: fast` is set in config.yaml (or
`--config preset=fast`).
"""


def _timing_section(timing: str | None) -> str:
    if not timing:
        return ""
    return f"""
### Same-moment timing

The grid's jobs ran at different moments of a shared machine, so their times carry different
loads. Interleaved runs of the two settings in one process, same seeds
(`workflow/scripts/tradeoff_timing.py`, output kept in `results/tradeoff_timing.txt`):

```
{timing.strip()}
```
"""
