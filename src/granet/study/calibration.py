"""The protocol calibration: what the unstated final pressure and the stopping rule do to the
quantities the paper places (``snakemake --cores 2 calibration``, config/calibration.yaml).

Arévalo, Zuriguel & Maza (2007) compress "until a certain predefined threshold of force is
attained" and state neither the threshold nor the wall speed. The ratio of pressure to stiffness
sets the mean overlap δ/d ≈ P/k_n, and the trade study showed that it moves the transitions in
f/<F>. This study measures them over the target pressure P* (at least three decades of mean
overlap), for both stopping rules of :mod:`granet.dem.protocol` (``servo``: the pressure is held
through relaxation; ``threshold``: the walls stop when the pressure first reaches P*), at the
sizes and seeds of the config, plus a wall-speed line at one pressure.

Design (:func:`calibration_design`): one sweep setting per (rule, P*) and per extra wall speed of
the line, on the shared sweep of :mod:`granet.study.sweep`. Every setting applies, on top of the
sample's parameters: the rule, its wall speed, P* and a kinetic-energy tolerance scaled as
(P*/P_ref)²: the tolerance compares the kinetic energy left with the elastic energy of a contact,
(P* d)²/(2 k_n), so a fixed tolerance would call a low-pressure packing relaxed while its grains
still move with more energy than their contacts store.

Measured per packing (:data:`QUANTITIES`, :func:`measure_packing`): the nodes/N semilog slope over
1 ≤ f/<F> ≤ 2 (paper 1.9), the f/<F> where the largest cluster falls below N/2, the f/<F> of the
peaks of l* and of <s>, |α| at f/<F> = 1.2 (the paper's least-squares line through that
packing's log-binned n(s), largest cluster removed: one packing has too few clusters for the
pooled MLE of the study), the fraction of seeds with a triangle at 1.5, φ, <k>(0), the mean overlap,
the wall and virial pressures.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
import yaml

from granet.dem import ContactLaw, SimulationError, SimulationParameters
from granet.dem.integrate import check_time_step
from granet.dem.state import disc_mass
from granet.io import write_netcdf_atomic
from granet.network import analyze_packing
from granet.study import sweep
from granet.study.config import (
    StudyConfigError,
    parameter_record,
    read_study_file,
    simulation_parameters,
)
from granet.study.fidelity import semilog_slope
from granet.study.statistics import crossing_threshold
from granet.thresholds import ThresholdError, parse_thresholds

__all__ = [
    "CONFIG_KEYS",
    "DATASET_KIND",
    "PAPER",
    "POINT_KIND",
    "QUANTITIES",
    "RULES",
    "CalibrationConfigError",
    "CalibrationDesign",
    "CalibrationSetting",
    "calibration_design",
    "choose",
    "gather",
    "measure_packing",
    "read_config",
    "report",
    "require_design",
]

POINT_KIND = "granet-calibration-point"
DATASET_KIND = "granet-calibration"
RULES = ("servo", "threshold")

CONFIG_KEYS = (
    "sample",
    "sizes",
    "seeds",
    "pressures",
    "reference_pressure",
    "rules",
    "overrides",
    "wall_speed_line",
    "thresholds",
)

#: quantity -> (long name, units)
QUANTITIES: dict[str, tuple[str, str]] = {
    "node_fraction_slope": (
        "-d ln(nodes/N) / d(f/<F>) over 1 <= f/<F> <= 2 (least squares)",
        "1",
    ),
    "largest_cluster_half": ("f/<F> where the largest cluster falls below N/2", "1"),
    "geodesic_peak": ("f/<F> of the largest l* (mean geodesic distance / N)", "1"),
    "cluster_size_peak": ("f/<F> of the largest <s> (largest cluster removed)", "1"),
    "cluster_exponent_1_2": (
        "|alpha| of n(s) at f/<F> = 1.2 (least squares, log bins, one packing)",
        "1",
    ),
    "triangles_1_5": ("1 if the network at f/<F> = 1.5 has a triangle, else 0", "1"),
    "mean_degree": ("mean degree <k> at f/<F> = 0", "1"),
    "packing_fraction": ("packing fraction of the bulk", "1"),
    "mean_overlap": ("mean overlap of the contacts", "d"),
    "wall_pressure": ("final mean wall pressure", "m g / d"),
    "virial_pressure": ("final virial pressure of the contacts", "m g / d"),
}

#: the paper's values of the placed quantities (section; range read as in results/fidelity.md)
PAPER: dict[str, tuple[str, tuple[float, float]]] = {
    "node_fraction_slope": ("3.3", (1.85, 1.95)),
    "largest_cluster_half": ("3.3", (0.9, 1.1)),
    "geodesic_peak": ("3.2", (0.9, 1.1)),
    "cluster_size_peak": ("3.4", (1.1, 1.3)),
    "cluster_exponent_1_2": ("3.4", (1.85, 1.95)),
    "triangles_1_5": ("3.6", (0.0, 0.0)),
}

POINT_VARIABLES = {**QUANTITIES, **sweep.COSTS, **sweep.STATUS}


class CalibrationConfigError(ValueError):
    """The calibration config holds a value of the wrong form; the message names the key."""


@dataclasses.dataclass(frozen=True, kw_only=True)
class CalibrationSetting(sweep.SweepSetting):
    """One setting: a stopping rule at a target pressure and a wall speed."""

    rule: str
    pressure: float
    wall_speed: float


@dataclasses.dataclass(frozen=True, kw_only=True)
class CalibrationDesign(sweep.Sweep):
    """The expanded calibration: the sweep plus the scan's axes and the thresholds."""

    pressures: tuple[float, ...]
    rules: tuple[str, ...]
    thresholds: tuple[float, ...]
    line_pressure: float
    line_size: int
    sample: str


def _number_list(value: Any, key: str, positive: bool = True) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise CalibrationConfigError(f"{key}: expected a non-empty list of numbers")
    out = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
            raise CalibrationConfigError(f"{key}: {item!r} is not a finite number")
        if positive and item <= 0:
            raise CalibrationConfigError(f"{key}: {item!r} must be positive")
        out.append(float(item))
    if len(set(out)) != len(out):
        raise CalibrationConfigError(f"{key}: values repeat")
    return tuple(out)


def _setting_name(rule: str, pressure: float, wall_speed: float) -> str:
    return f"{rule}_P{sweep.format_value(pressure)}_v{sweep.format_value(wall_speed)}"


def calibration_design(
    config: Mapping[str, Any], study_config: Mapping[str, Any]
) -> CalibrationDesign:
    """The sweep of a calibration config (config/calibration.yaml) over the study's parameters.

    Parameters
    ----------
    config : the calibration config: sample, sizes, seeds, pressures, reference_pressure,
        rules (rule -> {wall_speed}), overrides (DEM parameters of every setting),
        wall_speed_line ({pressure, N, speeds: {rule: [extra speeds]}}), thresholds
    study_config : the study config (config.yaml): its ``dem:`` block and sample table

    Returns
    -------
    :class:`CalibrationDesign`; every setting's parameters are validated.

    Raises
    ------
    CalibrationConfigError naming the key.
    """
    unknown = sorted(set(config) - set(CONFIG_KEYS))
    if unknown:
        raise CalibrationConfigError(f"unknown keys {unknown} (known: {', '.join(CONFIG_KEYS)})")
    missing = [key for key in CONFIG_KEYS if key not in config]
    if missing:
        raise CalibrationConfigError(f"missing keys {missing}")
    sample = config["sample"]
    try:
        base = parameter_record(simulation_parameters(study_config, sample))
    except (StudyConfigError, ValueError) as exc:
        raise CalibrationConfigError(f"sample: {exc}") from None
    sizes = tuple(sorted(int(n) for n in _number_list(config["sizes"], "sizes")))
    seeds_value = config["seeds"]
    if isinstance(seeds_value, bool) or not isinstance(seeds_value, int) or seeds_value < 2:
        raise CalibrationConfigError("seeds: expected an integer of at least 2")
    seeds = tuple(range(seeds_value))
    pressures = tuple(sorted(_number_list(config["pressures"], "pressures")))
    reference_pressure = config["reference_pressure"]
    if reference_pressure not in pressures:
        raise CalibrationConfigError("reference_pressure: must be one of pressures")
    rules = config["rules"]
    if not isinstance(rules, dict) or not rules or set(rules) - set(RULES):
        raise CalibrationConfigError(f"rules: expected a mapping with keys among {RULES}")
    overrides = dict(config["overrides"] or {})
    try:
        thresholds = tuple(float(f) for f in parse_thresholds(config["thresholds"]))
    except ThresholdError as exc:
        raise CalibrationConfigError(f"thresholds: {exc}") from None
    for needed in (0.0, 1.2, 1.5):
        if needed not in thresholds:
            raise CalibrationConfigError(f"thresholds: must contain {needed}")
    line = config["wall_speed_line"]
    if not isinstance(line, dict) or set(line) != {"pressure", "N", "speeds"}:
        raise CalibrationConfigError("wall_speed_line: expected keys pressure, N, speeds")
    if line["pressure"] not in pressures or line["N"] not in sizes:
        raise CalibrationConfigError("wall_speed_line: pressure and N must be in the scan")

    def setting(rule: str, pressure: float, wall_speed: float, n_sizes) -> CalibrationSetting:
        values = {
            **overrides,
            "stopping": rule,
            "wall_speed": float(wall_speed),
            "target_pressure": float(pressure),
            "kinetic_energy_tolerance": base["kinetic_energy_tolerance"]
            * (pressure / reference_pressure) ** 2,
        }
        name = _setting_name(rule, pressure, wall_speed)
        try:
            params = SimulationParameters(**{**base, **values})
            # the smallest disc sets the stability limit (refused before any job runs)
            smallest = disc_mass(np.array([0.5 * params.diameter_small]), params.diameter_large)
            check_time_step(
                ContactLaw.from_parameters(params),
                smallest,
                params.time_step,
                params.stability_fraction,
            )
        except (TypeError, ValueError, SimulationError) as exc:
            raise CalibrationConfigError(f"setting {name}: {exc}") from None
        return CalibrationSetting(
            name=name,
            overrides=values,
            sizes=tuple(n_sizes),
            reference=_setting_name(rules_order[0], reference_pressure, speeds[rules_order[0]]),
            rule=rule,
            pressure=float(pressure),
            wall_speed=float(wall_speed),
        )

    rules_order = [rule for rule in RULES if rule in rules]
    speeds = {}
    for rule in rules_order:
        spec = rules[rule]
        if not isinstance(spec, dict) or set(spec) != {"wall_speed"}:
            raise CalibrationConfigError(f"rules.{rule}: expected {{wall_speed: <d/tau>}}")
        speeds[rule] = _number_list([spec["wall_speed"]], f"rules.{rule}.wall_speed")[0]
    settings = [
        setting(rule, pressure, speeds[rule], sizes)
        for rule in rules_order
        for pressure in pressures
    ]
    line_speeds = line["speeds"]
    if not isinstance(line_speeds, dict) or set(line_speeds) - set(rules_order):
        raise CalibrationConfigError("wall_speed_line.speeds: expected rule -> list of speeds")
    for rule, values in line_speeds.items():
        for speed in _number_list(values, f"wall_speed_line.speeds.{rule}"):
            if speed == speeds[rule]:
                raise CalibrationConfigError(
                    f"wall_speed_line.speeds.{rule}: {speed} is the scan's own speed"
                )
            settings.append(setting(rule, line["pressure"], speed, (int(line["N"]),)))
    return CalibrationDesign(
        base_parameters=base,
        sizes=sizes,
        seeds=seeds,
        settings=tuple(settings),
        pressures=pressures,
        rules=tuple(rules_order),
        thresholds=thresholds,
        line_pressure=float(line["pressure"]),
        line_size=int(line["N"]),
        sample=str(sample),
    )


def require_design(design: CalibrationDesign | None, path: str | Path) -> CalibrationDesign:
    """``design``, or a clear error when the calibration config ``path`` does not exist."""
    if design is None:
        raise CalibrationConfigError(f"no calibration config at {path}")
    return design


def read_config(path: str | Path) -> dict[str, Any] | None:
    """The calibration config at ``path`` (None if there is no such file)."""
    return read_study_file(path, CalibrationConfigError)


# ---------------------------------------------------------------------------------------------
# what is measured


def _argmax(f: np.ndarray, y: np.ndarray) -> float:
    finite = np.isfinite(y)
    if not finite.any():
        return math.nan
    return float(f[finite][np.argmax(y[finite])])


def measure_packing(packing: xr.Dataset, thresholds: Sequence[float]) -> dict[str, float]:
    """The quantities of :data:`QUANTITIES` of one packing (module docstring).

    ``analyze_packing(packing, thresholds)`` with the network metrics the paper places; the
    thresholds must hold 0, 1.2 and 1.5 and cover 1 ≤ f/<F> ≤ 2 for the slope.
    """
    metrics = analyze_packing(packing, np.asarray(thresholds, dtype=np.float64))
    f = np.asarray(metrics["f"].values, dtype=np.float64)
    order = np.argsort(f)
    f = f[order]

    def curve(name: str) -> np.ndarray:
        return np.asarray(metrics[name].values, dtype=np.float64)[order]

    attrs = packing.attrs
    return {
        "node_fraction_slope": semilog_slope(f, curve("node_fraction"), 1.0, 2.0),
        "largest_cluster_half": crossing_threshold(f, curve("largest_cluster_fraction")),
        "geodesic_peak": _argmax(f, curve("geodesic_distance_norm")),
        "cluster_size_peak": _argmax(f, curve("mean_cluster_size")),
        # one packing has too few clusters for the pooled MLE of the study (a tail of 50): the
        # paper's own least-squares line through the log-binned n(s)
        "cluster_exponent_1_2": float(abs(metrics["cluster_exponent"].sel(f=1.2))),
        "triangles_1_5": float(float(metrics["triangles"].sel(f=1.5)) > 0),
        "mean_degree": float(metrics["mean_degree"].sel(f=0.0)),
        "packing_fraction": float(attrs["packing_fraction"]),
        "mean_overlap": float(attrs["mean_overlap"]),
        "wall_pressure": float(attrs["wall_pressure"]),
        # (packings of granet 0.1 do not record it)
        "virial_pressure": float(attrs.get("virial_pressure", math.nan)),
    }


def run_point(params, n, seeds, thresholds, setting="", log=None) -> xr.Dataset:
    """Simulate and measure one (setting, N) for every seed (:func:`granet.study.sweep.run_point`;
    a failed protocol is recorded with ``jammed`` = 0)."""
    records = sweep.run_point(
        params, n, seeds, lambda p: measure_packing(p, thresholds), list(QUANTITIES), setting, log
    )
    return sweep.point_dataset(records, seeds, setting, n, POINT_VARIABLES, POINT_KIND)


def write_point(ds: xr.Dataset, path: str | Path) -> Path:
    """Write one (setting, N) point atomically."""
    return sweep.write_point(ds, path, POINT_KIND)


def load_point(path: str | Path) -> xr.Dataset:
    """Read a point file written by :func:`write_point`."""
    return sweep.load_point(path, POINT_KIND)


# ---------------------------------------------------------------------------------------------
# the dataset


def gather(points: Sequence[xr.Dataset], design: CalibrationDesign) -> xr.Dataset:
    """Every point into one dataset: the scan over (rule, pressure, N, seed) and the wall-speed
    line over (rule, wall_speed, seed) at the line's pressure and N.

    Variables: each of :data:`QUANTITIES` and of the costs and status of
    :mod:`granet.study.sweep` on the scan, and the same with the suffix ``_line`` on the line
    (whose wall speeds include the scan's own at that pressure and N).
    """
    cube = sweep.gather_points(points, design, POINT_VARIABLES, label="calibration")
    settings = {s.name: s for s in design.settings}
    sizes, seeds = list(design.sizes), list(design.seeds)
    scan_shape = (len(design.rules), len(design.pressures), len(sizes), len(seeds))
    speeds = sorted({s.wall_speed for s in design.settings})
    line_shape = (len(design.rules), len(speeds), len(seeds))
    data, line = {}, {}
    for name in POINT_VARIABLES:
        data[name] = np.full(scan_shape, np.nan)
        line[name] = np.full(line_shape, np.nan)
    line_column = sizes.index(design.line_size)
    for i, name in enumerate(cube["setting"].values):
        setting = settings[str(name)]
        r = design.rules.index(setting.rule)
        in_scan = setting.sizes == tuple(sizes) and setting.name == _setting_name(
            setting.rule, setting.pressure, _scan_speed(design, setting.rule)
        )
        for variable in POINT_VARIABLES:
            values = cube[variable].values[i]  # (N, seed)
            if in_scan:
                data[variable][r, design.pressures.index(setting.pressure)] = values
            if setting.pressure == design.line_pressure:
                line[variable][r, speeds.index(setting.wall_speed)] = values[line_column]
    scan_dims = ("rule", "pressure", "N", "seed")
    line_dims = ("rule", "wall_speed", "seed")
    variables = {}
    for name, (long_name, units) in POINT_VARIABLES.items():
        variables[name] = sweep.variable(scan_dims, data[name], long_name, units)
        variables[f"{name}_line"] = sweep.variable(
            line_dims,
            line[name],
            f"{long_name} (wall-speed line: P* = {design.line_pressure:g}, N = {design.line_size})",
            units,
        )
    coords = {
        "rule": sweep.variable("rule", np.array(design.rules, dtype=str), "stopping rule", None),
        "pressure": sweep.variable(
            "pressure", np.array(design.pressures), "target wall pressure P*", "m g / d"
        ),
        "N": sweep.variable("N", np.array(sizes, dtype=np.int32), "bulk grains", "1"),
        "seed": sweep.variable("seed", np.array(seeds, dtype=np.int32), "simulation seed", "1"),
        "wall_speed": sweep.variable(
            "wall_speed", np.array(speeds), "wall speed of the compression", "d / tau"
        ),
    }
    ds = xr.Dataset(variables, coords=coords)
    for coordinate in ("rule", "pressure", "N", "seed", "wall_speed"):
        ds[coordinate].attrs.pop("allow_nan", None)
    ds["scan_wall_speed"] = sweep.variable(
        "rule",
        np.array([_scan_speed(design, rule) for rule in design.rules]),
        "wall speed of the pressure scan",
        "d / tau",
    )
    ds.attrs.update(
        granet_kind=DATASET_KIND,
        sample=design.sample,
        line_pressure=design.line_pressure,
        line_size=design.line_size,
        thresholds=",".join(f"{f:g}" for f in design.thresholds),
        base_parameters=yaml.safe_dump(design.base_parameters, sort_keys=True),
    )
    return ds


def _scan_speed(design: CalibrationDesign, rule: str) -> float:
    # the speed shared by the rule's settings at every pressure (the line adds others)
    counts: dict[float, int] = {}
    for s in design.settings:
        if s.rule == rule:
            counts[s.wall_speed] = counts.get(s.wall_speed, 0) + 1
    return max(counts, key=lambda v: (counts[v], -v))


def write_dataset(ds: xr.Dataset, path: str | Path) -> Path:
    """Write results/calibration.nc atomically."""
    return write_netcdf_atomic(ds, path)


# ---------------------------------------------------------------------------------------------
# the choice


def _mean_sem(values: np.ndarray) -> tuple[float, float]:
    values = values[np.isfinite(values)]
    if values.size < 2:
        return (float(values[0]) if values.size else math.nan), math.nan
    return float(values.mean()), float(values.std(ddof=1) / math.sqrt(values.size))


def _verdict(mean: float, sem: float, paper: tuple[float, float]) -> str:
    if not math.isfinite(mean):
        return "not available"
    error = sem if math.isfinite(sem) else 0.0
    low, high = mean - 2 * error, mean + 2 * error
    if high >= paper[0] and low <= paper[1]:
        return "reproduced"
    gap = paper[0] - high if high < paper[0] else low - paper[1]
    return "partly" if gap <= max(paper[1] - paper[0], 0.05) else "not reproduced"


def summary(ds: xr.Dataset, rule: str, pressure: float, n: int) -> dict[str, tuple]:
    """quantity -> (seed mean, SEM, verdict against :data:`PAPER` or '') at one scan point."""
    out = {}
    for name in QUANTITIES:
        values = ds[name].sel(rule=rule, pressure=pressure, N=n).values
        mean, sem = _mean_sem(values)
        verdict = _verdict(mean, sem, PAPER[name][1]) if name in PAPER else ""
        out[name] = (mean, sem, verdict)
    return out


def choose(ds: xr.Dataset, target: float = 1.9) -> tuple[str, float]:
    """The (rule, pressure) whose seed-mean nodes/N slope at the largest N is nearest ``target``
    (the one protocol-sensitive number the paper quotes: 1.9, section 3.3)."""
    n = int(ds["N"].values.max())
    best, best_gap = None, math.inf
    for rule in ds["rule"].values:
        for pressure in ds["pressure"].values:
            mean, _ = _mean_sem(
                ds["node_fraction_slope"].sel(rule=rule, pressure=pressure, N=n).values
            )
            if math.isfinite(mean) and abs(mean - target) < best_gap:
                best, best_gap = (str(rule), float(pressure)), abs(mean - target)
    if best is None:
        raise ValueError("calibration: no scan point has a finite nodes/N slope")
    return best


# ---------------------------------------------------------------------------------------------
# the report


def _cell(mean: float, sem: float, digits: int = 2) -> str:
    if not math.isfinite(mean):
        return "–"
    if not math.isfinite(sem):
        return f"{mean:.{digits}f}"
    return f"{mean:.{digits}f} ± {sem:.{digits}f}"


def report(ds: xr.Dataset, default: tuple[str, float]) -> str:
    """The calibration's markdown: the scan table, the wall-speed line, the choice by the
    nodes/N slope and the out-of-sample check of every other placed quantity against the
    default protocol ``default`` = (rule, pressure)."""
    columns = [
        ("mean_overlap", "δ/d", 6),
        ("virial_pressure", "P_virial", 3),
        ("packing_fraction", "φ", 4),
        ("mean_degree", "<k>(0)", 2),
        ("node_fraction_slope", "slope", 2),
        ("largest_cluster_half", "f½", 2),
        ("geodesic_peak", "l* peak", 2),
        ("cluster_size_peak", "<s> peak", 2),
        ("cluster_exponent_1_2", "α(1.2)", 2),
        ("triangles_1_5", "T(1.5)>0", 2),
        ("jammed", "jammed", 2),
    ]
    lines = ["## The scan (seed mean ± SEM)", ""]
    lines.append("| rule | P* | N | " + " | ".join(label for _, label, _ in columns) + " |")
    lines.append("|" + "---|" * (3 + len(columns)))
    for rule in ds["rule"].values:
        for pressure in ds["pressure"].values:
            for n in ds["N"].values:
                cells = []
                for name, _, digits in columns:
                    values = ds[name].sel(rule=rule, pressure=pressure, N=n).values
                    mean, sem = _mean_sem(values)
                    if name == "mean_overlap" and math.isfinite(mean):
                        cells.append(f"{mean:.2e}")
                    elif name == "jammed":
                        cells.append(f"{np.nansum(values):.0f}/{values.size}")
                    else:
                        cells.append(_cell(mean, sem, digits if digits < 4 else 3))
                lines.append(f"| {rule} | {pressure:g} | {int(n)} | " + " | ".join(cells) + " |")
    lines += ["", f"## The wall-speed line (P* = {ds.attrs['line_pressure']:g}, "
              f"N = {ds.attrs['line_size']})", ""]  # fmt: skip
    lines.append("| rule | wall speed | " + " | ".join(label for _, label, _ in columns) + " |")
    lines.append("|" + "---|" * (2 + len(columns)))
    for rule in ds["rule"].values:
        for speed in ds["wall_speed"].values:
            values0 = ds["jammed_line"].sel(rule=rule, wall_speed=speed).values
            if not np.isfinite(values0).any():
                continue
            cells = []
            for name, _, digits in columns:
                values = ds[f"{name}_line"].sel(rule=rule, wall_speed=speed).values
                mean, sem = _mean_sem(values)
                if name == "mean_overlap" and math.isfinite(mean):
                    cells.append(f"{mean:.2e}")
                elif name == "jammed":
                    cells.append(f"{np.nansum(values):.0f}/{values.size}")
                else:
                    cells.append(_cell(mean, sem, digits if digits < 4 else 3))
            lines.append(f"| {rule} | {speed:g} | " + " | ".join(cells) + " |")
    chosen = choose(ds)
    n = int(ds["N"].values.max())
    lines += ["", "## The choice and the out-of-sample check", ""]
    lines.append(
        f"Chosen by the nodes/N slope alone (paper 1.9, N = {n}): rule **{chosen[0]}**, "
        f"P* = **{chosen[1]:g}** m g/d. Every other placed quantity at that setting and at the "
        f"default ({default[0]}, P* = {default[1]:g}), against the paper (2σ rule of "
        "results/fidelity.md):"
    )
    lines += [
        "",
        "| quantity | paper | chosen | verdict | default | verdict |",
        "|---|---|---|---|---|---|",
    ]
    at_choice = summary(ds, chosen[0], chosen[1], n)
    at_default = summary(ds, default[0], default[1], n)
    counts = {"chosen": 0, "default": 0}
    for name, (section, paper) in PAPER.items():
        c, d = at_choice[name], at_default[name]
        counts["chosen"] += c[2] == "reproduced"
        counts["default"] += d[2] == "reproduced"
        lines.append(
            f"| {name} (§{section}) | {paper[0]:g}–{paper[1]:g} | {_cell(c[0], c[1])} | {c[2]} "
            f"| {_cell(d[0], d[1])} | {d[2]} |"
        )
    lines += [
        "",
        f"Reproduced: {counts['chosen']} of {len(PAPER)} at the chosen setting, "
        f"{counts['default']} of {len(PAPER)} at the default.",
    ]
    return "\n".join(lines) + "\n"


def plot(ds: xr.Dataset, path: str | Path) -> Path:
    """results/figures/calibration.png: the placed quantities against the mean overlap, one
    line per (rule, N), the paper's ranges shaded."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    names = list(PAPER) + ["mean_degree"]
    fig, axes = plt.subplots(2, 4, figsize=(14, 6.5), constrained_layout=True)
    for ax, name in zip(axes.flat, names, strict=False):
        for rule, marker in zip(ds["rule"].values, "os", strict=False):
            for n, style in zip(ds["N"].values, ("--", "-"), strict=False):
                overlap = ds["mean_overlap"].sel(rule=rule, N=n).mean("seed").values
                values = ds[name].sel(rule=rule, N=n)
                mean = values.mean("seed").values
                sem = (values.std("seed", ddof=1) / np.sqrt(values.count("seed"))).values
                ax.errorbar(overlap, mean, yerr=sem, marker=marker, linestyle=style,
                            label=f"{rule}, N={int(n)}", capsize=2)  # fmt: skip
        if name in PAPER:
            low, high = PAPER[name][1]
            ax.axhspan(low - 0.005, high + 0.005, color="0.85", zorder=0)
        ax.set_xscale("log")
        ax.set_xlabel("mean overlap δ/d")
        ax.set_title(QUANTITIES[name][0].split(" (")[0], fontsize=8)
    axes.flat[0].legend(fontsize=7)
    ax = axes.flat[-1]
    for rule in ds["rule"].values:
        values = ds["node_fraction_slope_line"].sel(rule=rule)
        mean = values.mean("seed").values
        keep = np.isfinite(mean)
        ax.plot(ds["wall_speed"].values[keep], mean[keep], marker="o", label=str(rule))
    ax.axhspan(1.85, 1.95, color="0.85", zorder=0)
    ax.set_xscale("log")
    ax.set_xlabel("wall speed [d/τ]")
    ax.set_title(f"nodes/N slope, P* = {ds.attrs['line_pressure']:g}", fontsize=8)
    ax.legend(fontsize=7)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)
    return path


# ---------------------------------------------------------------------------------------------
# the calibration's time step against the study's (the ``fast`` preset)

#: quantities of :data:`QUANTITIES` the study dataset gives per seed, with its variable names
STUDY_CURVES = {
    "node_fraction_slope": "node_fraction",
    "largest_cluster_half": "largest_cluster_fraction",
    "geodesic_peak": "geodesic_distance_norm",
    "cluster_size_peak": "mean_cluster_size",
}


def study_quantities(dataset: xr.Dataset, sample: str, n: int, seeds, thresholds) -> dict:
    """The calibration's quantities of the study's packings (sample, N, seeds) from the study
    dataset, on the calibration's thresholds (all on the study's grid), by the estimators of
    :func:`measure_packing`. Returns quantity -> per-seed array."""
    f_all = np.asarray(dataset["f"].values, dtype=np.float64)
    picked = [int(np.flatnonzero(np.isclose(f_all, f, atol=1e-9))[0]) for f in thresholds]
    f = f_all[picked]
    order = np.argsort(f)
    f = f[order]
    case = dataset.sel(sample=sample, N=n, seed=list(seeds))
    out: dict[str, np.ndarray] = {}

    def curves(name: str) -> np.ndarray:
        return np.asarray(case[name].values, dtype=np.float64)[:, picked][:, order]

    reducers = {
        "node_fraction_slope": lambda y: semilog_slope(f, y, 1.0, 2.0),
        "largest_cluster_half": lambda y: crossing_threshold(f, y),
        "geodesic_peak": lambda y: _argmax(f, y),
        "cluster_size_peak": lambda y: _argmax(f, y),
    }
    for quantity, variable in STUDY_CURVES.items():
        out[quantity] = np.array([reducers[quantity](row) for row in curves(variable)])
    at = {float(x): i for i, x in enumerate(f_all)}
    out["cluster_exponent_1_2"] = np.abs(case["cluster_exponent"].values[:, at[1.2]])
    out["triangles_1_5"] = (case["triangles"].values[:, at[1.5]] > 0).astype(float)
    out["mean_degree"] = case["mean_degree"].values[:, at[0.0]]
    out["packing_fraction"] = case["packing_fraction"].values
    out["mean_overlap"] = case["mean_overlap"].values
    return out


def compare_time_step(calibration: xr.Dataset, dataset: xr.Dataset, rule: str, pressure: float,
                      sample: str = "A") -> str:  # fmt: skip
    """Markdown table: the calibration's point (rule, pressure), run at its own time step,
    against the study's packings of the same seeds (paired: the same initial placements),
    for every N of the calibration: the bias (seed mean of the paired differences) with a 95 %
    interval (± 2.26 SD/√n for n = 10 pairs: Student's t) and in units of the study's seed SD."""
    seeds = [int(s) for s in calibration["seed"].values]
    thresholds = [float(x) for x in calibration.attrs["thresholds"].split(",")]
    t95 = {5: 2.571, 8: 2.306, 9: 2.262, 10: 2.228, 19: 2.093, 20: 2.086}
    lines = ["| N | quantity | study (dt of config.yaml) | calibration | bias [95 %] | bias / SD |",
             "|---|---|---|---|---|---|"]  # fmt: skip
    worst = 0.0
    for n in calibration["N"].values:
        study = study_quantities(dataset, sample, int(n), seeds, thresholds)
        for name, values in study.items():
            ours = calibration[name].sel(rule=rule, pressure=pressure, N=n).values
            diff = ours - values
            keep = np.isfinite(diff)
            if keep.sum() < 3:
                continue
            d = diff[keep]
            half = t95.get(d.size - 1, 2.0) * d.std(ddof=1) / math.sqrt(d.size)
            spread = float(np.nanstd(values, ddof=1))
            ratio = float(d.mean()) / spread if spread > 0 else math.nan
            if math.isfinite(ratio):
                worst = max(worst, abs(ratio))
            lines.append(
                f"| {int(n)} | {name} | {np.nanmean(values):.4g} | {np.nanmean(ours):.4g} | "
                f"{d.mean():+.3g} [{d.mean() - half:+.3g}, {d.mean() + half:+.3g}] | "
                f"{ratio:+.2f} |"
            )
    lines.append("")
    lines.append(f"Largest |bias| / SD: {worst:.2f}.")
    return "\n".join(lines) + "\n"
