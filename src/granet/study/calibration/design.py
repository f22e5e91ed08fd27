"""The design of the protocol scan: final pressure P* × quasi-static number u.

A setting is one (P*, u): the paper's stopping rule (``threshold``), the target P*, the wall speed
v = u P d / √(k_n m) of the final compression (m the mass of a large disc, P the sample's own
target: sample D compresses to 1.5 P* at the same u), the relaxation tolerance scaled with the
elastic energy of a contact, (P*/P_study)² times the study's, and the config's overrides (the
scan's time step). Every setting runs the scan's cases (sample A at N = 1024); two optional
settings are added once the grid has been scored (docs/calibration.md, "The rule"): the
``runner_up`` at further cases, and the ``time_step_check``, one grid point again at another
time step. The sweep machinery is :class:`granet.study.sweep.CaseSweep`.
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

from granet.dem import SimulationError, SimulationParameters
from granet.dem.parameters import relaxation_tolerance_at
from granet.dem.placement import check_protocol_time_step
from granet.study import sweep
from granet.study.config import (
    StudyConfigError,
    parameter_record,
    read_study_file,
    simulation_parameters,
)
from granet.study.design import study_design

__all__ = [
    "CONFIG_KEYS",
    "CalibrationConfigError",
    "CalibrationDesign",
    "CalibrationSetting",
    "calibration_design",
    "point_priority",
    "read_config",
    "require_design",
    "setting_name",
    "wall_speed",
]

CONFIG_KEYS = (
    "cases",
    "seeds",
    "pressures",
    "quasi_static",
    "overrides",
    "runner_up",
    "time_step_check",
)


class CalibrationConfigError(ValueError):
    """The calibration config holds a value of the wrong form; the message names the key."""


@dataclasses.dataclass(frozen=True, kw_only=True)
class CalibrationSetting(sweep.CaseSetting):
    """One setting of the scan: a final pressure P* and a quasi-static number u.

    ``role`` is ``grid`` for the points of the P* × u grid, ``time_step_check`` for the paired
    check at another time step; ``scored_cases`` are the cases whose claims rank the grid (the
    scan's cases: the runner-up's further cases are reported beside, not scored).
    """

    pressure: float
    quasi_static: float
    role: str
    scored_cases: tuple[tuple[str, int], ...]


@dataclasses.dataclass(frozen=True, kw_only=True)
class CalibrationDesign(sweep.CaseSweep[CalibrationSetting]):
    """The expanded scan: the sweep, its axes and the study's threshold grid."""

    pressures: tuple[float, ...]
    quasi_static: tuple[float, ...]
    scan_cases: tuple[tuple[str, int], ...]
    thresholds: tuple[float, ...]

    def grid_setting(self, pressure: float, quasi_static: float) -> CalibrationSetting:
        """The grid's setting at (P*, u)."""
        for setting in self.settings:
            if (
                setting.role == "grid"
                and setting.pressure == pressure
                and setting.quasi_static == quasi_static
            ):
                return setting
        raise KeyError(f"no grid point at P* = {pressure:g}, u = {quasi_static:g}")


def wall_speed(params: SimulationParameters, quasi_static: float) -> float:
    """The wall speed v = u P d / √(k m) [d/τ] of quasi-static number ``quasi_static`` = u: the
    inverse of :attr:`granet.dem.SimulationParameters.quasi_static_number` (P the sample's
    target, P* times its pressure factor; k the contact law's stiffness at that load; m = 1 and
    d the mass and diameter of a large disc)."""
    force_scale = params.pressure * params.diameter_large
    return float(quasi_static * force_scale / math.sqrt(params.contact_stiffness))


def setting_name(pressure: float, quasi_static: float, time_step: float | None = None) -> str:
    """``P300_u0.01``, or ``P300_u0.01_dt0.0001`` for the time-step check."""
    name = f"P{sweep.format_value(float(pressure))}_u{sweep.format_value(float(quasi_static))}"
    return name if time_step is None else f"{name}_dt{sweep.format_value(float(time_step))}"


def _numbers(value: Any, key: str) -> tuple[float, ...]:
    if not isinstance(value, list) or not value:
        raise CalibrationConfigError(f"{key}: expected a non-empty list of numbers")
    out = []
    for item in value:
        if isinstance(item, bool) or not isinstance(item, (int, float)) or not math.isfinite(item):
            raise CalibrationConfigError(f"{key}: {item!r} is not a finite number")
        if item <= 0:
            raise CalibrationConfigError(f"{key}: {item!r} must be positive")
        out.append(float(item))
    if len(set(out)) != len(out):
        raise CalibrationConfigError(f"{key}: values repeat")
    return tuple(sorted(out))


def _cases(value: Any, key: str) -> tuple[tuple[str, int], ...]:
    if not isinstance(value, list) or not value:
        raise CalibrationConfigError(f"{key}: expected a list of [sample, N] pairs")
    out = []
    for item in value:
        if (
            not isinstance(item, list)
            or len(item) != 2
            or not isinstance(item[0], str)
            or isinstance(item[1], bool)
            or not isinstance(item[1], int)
            or item[1] < 2
        ):
            raise CalibrationConfigError(f"{key}: {item!r} is not a [sample, N] pair")
        out.append((item[0], int(item[1])))
    if len(set(out)) != len(out):
        raise CalibrationConfigError(f"{key}: cases repeat")
    return tuple(out)


def _point(value: Any, key: str, extra: Sequence[str]) -> dict[str, Any] | None:
    if value is None:
        return None
    expected = {"pressure", "quasi_static", *extra}
    if not isinstance(value, dict) or set(value) != expected:
        raise CalibrationConfigError(f"{key}: expected the keys {sorted(expected)} (or null)")
    return value


def calibration_design(
    config: Mapping[str, Any], study_config: Mapping[str, Any]
) -> CalibrationDesign:
    """The sweep of a calibration config over the study's parameters and thresholds.

    Parameters
    ----------
    config : cases ([[sample, N], ...]), seeds (a count), pressures (P* [m g/d]), quasi_static
        (u), overrides (DEM parameters of every setting, e.g. the time step), runner_up (null or
        {pressure, quasi_static, cases}: a grid point run at further cases), time_step_check
        (null or {pressure, quasi_static, time_step}: a grid point again at that time step)
    study_config : the study config (config.yaml): its samples, ``dem:`` block and thresholds

    Returns
    -------
    :class:`CalibrationDesign`; every setting's parameters are validated and its time step is
    checked against the stability limit, before any job runs.

    Raises
    ------
    CalibrationConfigError naming the key.
    """
    if not isinstance(config, Mapping):
        raise CalibrationConfigError("the calibration config must be a mapping")
    unknown = sorted(set(config) - set(CONFIG_KEYS))
    if unknown:
        raise CalibrationConfigError(f"unknown keys {unknown} (known: {', '.join(CONFIG_KEYS)})")
    missing = [key for key in CONFIG_KEYS if key not in config]
    if missing:
        raise CalibrationConfigError(f"missing keys {missing}")
    scan_cases = _cases(config["cases"], "cases")
    seeds = config["seeds"]
    if isinstance(seeds, bool) or not isinstance(seeds, int) or seeds < 2:
        raise CalibrationConfigError("seeds: expected an integer of at least 2")
    pressures = _numbers(config["pressures"], "pressures")
    numbers = _numbers(config["quasi_static"], "quasi_static")
    overrides = dict(config["overrides"] or {})
    try:
        thresholds = tuple(float(f) for f in study_design(study_config).thresholds)
    except (StudyConfigError, ValueError) as exc:
        raise CalibrationConfigError(f"the study config: {exc}") from None
    samples = sorted({sample for sample, _ in scan_cases})
    runner_up = _point(config["runner_up"], "runner_up", ["cases"])
    check = _point(config["time_step_check"], "time_step_check", ["time_step"])
    if runner_up is not None:
        samples = sorted({*samples, *(s for s, _ in _cases(runner_up["cases"], "runner_up.cases"))})
    base = {}
    for sample in samples:
        try:
            base[sample] = parameter_record(simulation_parameters(study_config, sample))
        except (StudyConfigError, ValueError) as exc:
            raise CalibrationConfigError(f"cases: sample {sample}: {exc}") from None

    def record(sample: str, pressure: float, number: float, changes: Mapping[str, Any]):
        study = base[sample]
        values = {
            **study,
            **overrides,
            **changes,
            "stopping": "threshold",
            "target_pressure": pressure,
            # the energy left must stay small against a contact's elastic energy (P* d)^2/2k_n:
            # the study's tolerance carried to P* (sample D's too: the rule reads P*, not 1.5 P*)
            "kinetic_energy_tolerance": relaxation_tolerance_at(
                SimulationParameters(**study), pressure
            ),
        }
        params = SimulationParameters(**values)
        params = params.replace(wall_speed=wall_speed(params, number))
        check_protocol_time_step(params)
        return parameter_record(params)

    settings, records = [], {}

    def add(pressure, number, cases, role, changes=None, time_step=None):
        name = setting_name(pressure, number, time_step)
        try:
            records[name] = {
                sample: record(sample, pressure, number, changes or {})
                for sample in sorted({s for s, _ in cases})
            }
        except (TypeError, ValueError, SimulationError) as exc:
            raise CalibrationConfigError(f"setting {name}: {exc}") from None
        settings.append(
            CalibrationSetting(
                name=name,
                overrides={"target_pressure": pressure, "quasi_static": number, **(changes or {})},
                cases=tuple(cases),
                reference=setting_name(pressures[-1], numbers[0]),
                pressure=pressure,
                quasi_static=number,
                role=role,
                scored_cases=scan_cases,
            )
        )

    extra_cases: tuple[tuple[str, int], ...] = ()
    if runner_up is not None:
        point = (float(runner_up["pressure"]), float(runner_up["quasi_static"]))
        if point[0] not in pressures or point[1] not in numbers:
            raise CalibrationConfigError("runner_up: pressure and quasi_static must be on the grid")
        extra_cases = tuple(
            c for c in _cases(runner_up["cases"], "runner_up.cases") if c not in scan_cases
        )
    for pressure in pressures:
        for number in numbers:
            cases = scan_cases
            if runner_up is not None and (pressure, number) == point:
                cases = scan_cases + extra_cases
            add(pressure, number, cases, "grid")
    if check is not None:
        pressure, number = float(check["pressure"]), float(check["quasi_static"])
        if pressure not in pressures or number not in numbers:
            raise CalibrationConfigError(
                "time_step_check: pressure and quasi_static must be on the grid"
            )
        time_step = check["time_step"]
        if isinstance(time_step, bool) or not isinstance(time_step, (int, float)):
            raise CalibrationConfigError("time_step_check.time_step: expected a number")
        add(
            pressure,
            number,
            scan_cases,
            "time_step_check",
            {"time_step": float(time_step)},
            float(time_step),
        )
    every_case = tuple(dict.fromkeys(c for s in settings for c in s.cases))
    return CalibrationDesign(
        cases=every_case,
        seeds=tuple(range(seeds)),
        settings=tuple(settings),
        records=records,
        pressures=pressures,
        quasi_static=numbers,
        scan_cases=scan_cases,
        thresholds=thresholds,
    )


def require_design(
    design: CalibrationDesign | None, path: str | Path, error: str | None = None
) -> CalibrationDesign:
    """``design``, or a clear error: ``error`` (an invalid config) or, without it, that the
    calibration config ``path`` does not exist."""
    if design is None:
        raise CalibrationConfigError(error or f"no calibration config at {path}")
    return design


def point_priority(design: CalibrationDesign, setting: str, sample: str, n: int) -> int:
    """The scheduling priority of a point job: its expected work, so that the longest start
    first (the approach's steps go as 1 / wall speed, a step's cost as N)."""
    params = design.parameters(setting, sample)
    return int(min(1e6, int(n) / 1024 / params.wall_speed))


def read_config(path: str | Path) -> dict[str, Any] | None:
    """The calibration config at ``path`` (None if there is no such file)."""
    return read_study_file(path, CalibrationConfigError)
