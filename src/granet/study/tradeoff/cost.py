"""What a trade design will cost to run, estimated from measured costs before it runs.

The estimate of one point (setting s, sample, N) with n seeds is

    n · (c_paper(sample, N) · r_s + a · N) + j,

with c_paper the measured CPU time of the paper's protocol per packing (the study's own
packings: attribute ``cpu_seconds`` of results/packings/<sample>/N<N>/seed<k>.nc, seed mean),
r_s the ratio of s's time steps to paper's (measured by an earlier trade dataset for the same
overrides, else the product of the ratios of its single knobs, a knob value not measured taking
the ratio of the nearest measured value of that knob, a knob never measured 1), a the analysis
CPU time per grain and packing and j the CPU time of a job's start (imports, loading the
compiled kernels, Snakemake's script wrapper). The design's total CPU time T spread over m cores
takes a wall time between T/m and T/m + (1 − 1/m) t_max (list scheduling, Graham 1969; t_max
the longest point), on cores as loaded as when c_paper was measured.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import netCDF4
import numpy as np
import xarray as xr
import yaml

from granet.study.tradeoff.design import PAPER, TradeoffDesign

__all__ = [
    "ANALYSIS_SECONDS_PER_GRAIN",
    "JOB_SECONDS",
    "CostEstimate",
    "estimate_cost",
    "paper_costs",
    "point_priority",
    "step_ratio",
    "step_ratios",
]

#: analysis CPU time per bulk grain and packing [s]: granet.network.analyze_packing on the trade
#: grid's 25 thresholds took 0.34 s at N = 512 and 1.11 s at N = 2048 (sample A seed 0 of the
#: study's packings, process_time, this 2-core machine under load ~3, 15 Dec 2026)
ANALYSIS_SECONDS_PER_GRAIN = 6.0e-4

#: CPU time of a point job's start [s]: 1.5-1.8 s of process CPU for the imports and the first
#: (compiled) simulation and analysis calls, measured the same day, plus Snakemake's wrapper
JOB_SECONDS = 4.0


def paper_costs(folder: str | Path) -> dict[tuple[str, int], dict[str, float]]:
    """The measured cost per packing of the study's packings: (sample, N) -> {"cpu_seconds",
    "steps", "packings"} (seed means; the attributes of ``<folder>/<sample>/N<N>/seed<k>.nc``,
    read without loading the arrays)."""
    folder = Path(folder)
    found: dict[tuple[str, int], list[tuple[float, float]]] = {}
    for path in sorted(folder.glob("*/N*/seed*.nc")):
        sample, size = path.parts[-3], path.parts[-2]
        with netCDF4.Dataset(path) as handle:
            cpu, steps = float(handle.getncattr("cpu_seconds")), float(handle.getncattr("steps"))
        found.setdefault((sample, int(size[1:])), []).append((cpu, steps))
    if not found:
        raise FileNotFoundError(f"no packings <sample>/N<N>/seed<k>.nc under {folder}")
    return {
        case: {
            "cpu_seconds": float(np.mean([c for c, _ in values])),
            "steps": float(np.mean([s for _, s in values])),
            "packings": float(len(values)),
        }
        for case, values in found.items()
    }


def step_ratios(ds: xr.Dataset) -> list[tuple[dict[str, Any], float]]:
    """(changes from paper, steps ratio to paper) of the settings of a trade dataset.

    The ratio is Σ steps_per_packing[s] / Σ steps_per_packing[paper] over the cells it is run
    at (seed means: settings may run at different numbers of seeds). A dataset
    over cases (dims setting, case) gives one entry per distinct set of changes (its design
    records each setting's changes from paper per sample, presets included), summed over the
    samples with those changes; a dataset of granet 0.1 (dims setting, N) one per setting, its
    overrides being the changes. Reductions are left out (they change the scene).
    """
    names = list(ds["setting"].values)
    paper = names.index(PAPER)
    per_packing = ds["steps_per_packing"].values
    run = ds["run"].values.astype(bool)
    kinds = [str(k) for k in ds["kind"].values]
    if "case" not in ds.dims:
        out = []
        for i in range(len(names)):
            if kinds[i] == "reduction" or i == paper or not run[i].any():
                continue
            overrides = yaml.safe_load(str(ds["overrides"].values[i])) or {}
            ratio = float(np.nansum(per_packing[i][run[i]]) / np.nansum(per_packing[paper][run[i]]))
            if overrides and math.isfinite(ratio):
                out.append((dict(overrides), ratio))
        return out
    design = yaml.safe_load(ds.attrs["design"])
    samples = np.asarray(ds["sample"].values).astype(str)
    sums: dict[str, list] = {}
    for entry in design["settings"]:
        i = names.index(entry["name"])
        if kinds[i] == "reduction" or i == paper:
            continue
        for sample, changes in entry["changes"].items():
            cells = run[i] & (samples == sample)
            if not changes or not cells.any():
                continue
            key = yaml.safe_dump(changes, sort_keys=True)
            found = sums.setdefault(key, [dict(changes), 0.0, 0.0])
            found[1] += float(np.nansum(per_packing[i][cells]))
            found[2] += float(np.nansum(per_packing[paper][cells]))
    return [(changes, a / b) for changes, a, b in sums.values() if b > 0 and math.isfinite(a / b)]


def step_ratio(
    changes: Mapping[str, Any], measured, paper: Mapping[str, Any] | None = None
) -> tuple[float, str]:
    """The steps ratio to paper of a setting that changes ``changes`` (its parameters that differ
    from paper's), from :func:`step_ratios`, and how it was obtained.

    The ratio of the measured setting with exactly these changes; else the product over the
    changed knobs of the ratio of the one-knob setting with that value, or of the nearest
    (in log) measured value of that knob; a knob never measured contributes 1, except the time
    step when paper's parameters are given: dt_paper / dt (the calibrated protocol is nearly
    all compression at a fixed wall speed, a fixed simulated time).

    Returns
    -------
    (ratio, note): note is "measured", or names what was combined or assumed.
    """
    changes = dict(changes)
    if not changes:
        return 1.0, "paper"
    for overrides, ratio in measured:
        if overrides == changes:
            return ratio, "measured"
    singles: dict[str, list[tuple[Any, float]]] = {}
    for overrides, ratio in measured:
        # a one-knob setting, or a k_n setting with its scaled damping and time step
        knob = "normal_stiffness" if "normal_stiffness" in overrides else next(iter(overrides))
        if len(overrides) == 1 or knob == "normal_stiffness":
            singles.setdefault(knob, []).append((overrides[knob], ratio))
    factor, notes = 1.0, []
    for knob, value in changes.items():
        if knob in ("normal_damping", "tangential_damping") and "normal_stiffness" in changes:
            continue  # scaled with k_n: part of its ratio
        if knob == "time_step" and "normal_stiffness" in changes:
            continue
        options = singles.get(knob, [])
        exact = [r for v, r in options if v == value]
        if exact:
            factor *= exact[0]
            notes.append(f"{knob} measured")
        elif options and isinstance(value, int | float) and not isinstance(value, bool):
            nearest, ratio = min(options, key=lambda o: abs(math.log(float(o[0]) / float(value))))
            factor *= ratio
            notes.append(f"{knob} {value:g} as {nearest:g}")
        elif knob == "time_step" and paper is not None and "time_step" in paper:
            factor *= float(paper["time_step"]) / float(value)
            notes.append("time_step as 1/dt")
        else:
            notes.append(f"{knob} not measured: 1")
    return factor, "; ".join(notes)


@dataclasses.dataclass(frozen=True)
class CostEstimate:
    """The estimated cost of a trade design (:func:`estimate_cost`).

    Attributes
    ----------
    rows : per setting: {"setting", "kind", "points", "packings", "cpu_seconds", "ratio_note"}
    points : per point (setting, sample, N): estimated CPU seconds
    total_cpu : Σ over points [s]
    cores : the cores the workflow runs on
    wall_low, wall_high : the wall time between total_cpu / cores and that plus
        (1 − 1/cores) times the longest point [s]
    """

    rows: list[dict[str, Any]]
    points: dict[tuple[str, str, int], float]
    total_cpu: float
    cores: int
    wall_low: float
    wall_high: float


def estimate_cost(
    design: TradeoffDesign,
    costs: Mapping[tuple[str, int], Mapping[str, float]],
    measured,
    cores: int = 2,
    analysis_per_grain: float = ANALYSIS_SECONDS_PER_GRAIN,
    job_seconds: float = JOB_SECONDS,
    study_packings: bool = True,
) -> CostEstimate:
    """The estimated CPU and wall time of running ``design`` (see the module docstring).

    Parameters
    ----------
    design : the expanded trade grid
    costs : :func:`paper_costs` of the study's packings (every case of the design needed)
    measured : :func:`step_ratios` of an earlier trade dataset (may be empty: every ratio 1,
        the time step's 1/dt)
    cores : the cores the workflow runs on (``snakemake --cores``)
    analysis_per_grain, job_seconds : a and j of the module docstring
    study_packings : the study's packings are there, so a point without changes from paper
        costs its analysis only (the workflow reads them, workflow/rules/tradeoff.smk)

    Raises
    ------
    KeyError naming a case of the design without measured packings.
    """
    if cores < 1:
        raise ValueError("estimate_cost: cores must be >= 1")
    points: dict[tuple[str, str, int], float] = {}
    rows = []
    for setting in design.settings:
        cpu, notes = 0.0, []
        seeds = len(design.setting_seeds(setting.name))
        for sample, n in setting.cases:
            if (sample, n) not in costs:
                raise KeyError(f"no measured packings of {sample} at N = {n} (paper's cost)")
            changes = design.changes(setting.name, sample)
            if study_packings and not changes:
                ratio, note = 0.0, "the study's packings"
            else:
                ratio, note = step_ratio(changes, measured, design.paper_record(sample))
            notes.append(note)
            seconds = seeds * (costs[(sample, n)]["cpu_seconds"] * ratio + analysis_per_grain * n)
            seconds += job_seconds
            points[(setting.name, sample, n)] = seconds
            cpu += seconds
        rows.append(
            {
                "setting": setting.name,
                "kind": setting.kind,
                "points": len(setting.cases),
                "packings": len(setting.cases) * seeds,
                "cpu_seconds": cpu,
                "ratio_note": "; ".join(dict.fromkeys(notes)),
            }
        )
    total = float(sum(points.values()))
    longest = max(points.values())
    return CostEstimate(
        rows=rows,
        points=points,
        total_cpu=total,
        cores=cores,
        wall_low=total / cores,
        wall_high=total / cores + (1.0 - 1.0 / cores) * longest,
    )


def point_priority(
    design: TradeoffDesign, setting: str, sample: str, n: int, simulated: bool
) -> int:
    """The scheduling priority of a point job: its expected work, so that the longest points start
    first (list scheduling longest first ends within (4/3 − 1/(3m)) of the best order on m cores,
    Graham 1969; in design order the longest reference points may start last and leave a core
    idle for one of them).

    The work of a simulated point is its seeds × (N/512)^1.5 × dt_paper/dt: the protocol's steps
    are its simulated time (walls crossing a cell of side ∝ √N at a fixed speed) over the time
    step, each costing ∝ N. A point that reads the study's packings (``simulated`` False) only
    analyses them: priority 0.

    Returns
    -------
    an integer ≥ 0 (Snakemake's ``priority``; higher starts first among ready jobs).
    """
    if not simulated:
        return 0
    seeds = len(design.setting_seeds(setting))
    ratio = (
        design.paper_record(sample)["time_step"]
        / design.parameter_record(setting, sample)["time_step"]
    )
    return int(round(10.0 * seeds * (int(n) / 512.0) ** 1.5 * ratio))
