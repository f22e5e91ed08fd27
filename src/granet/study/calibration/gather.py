"""results/calibration.nc: every point and every setting's claims of the protocol scan in one file.

Layout (:func:`gather`):

- the grid, on the scan's cases: every per-seed variable of
  :data:`granet.study.calibration.measure.POINT_VARIABLES` on (pressure, quasi_static, case,
  seed), ``local_slope`` on (pressure, quasi_static, case, seed, f_local);
- the claims of each grid point: ``claim_overall`` (pressure, quasi_static, claim) and
  ``claim_value``, ``claim_error``, ``claim_verdict`` (pressure, quasi_static, claim, case), with
  ``score`` and ``claims_available`` (pressure, quasi_static);
- ``cpu_per_packing`` (pressure, quasi_static): the seed mean of ``cpu_seconds`` over the scan's
  cases (the cost the rule breaks ties with);
- the runner-up's further cases (suffix ``_runner_up``: variables on (case_runner_up, seed)) and
  its claims over all its cases (``runner_up_claim_*``), where the config names one;
- the time-step check (suffix ``_time_step_check``, on (case, seed)), where the config names one.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from pathlib import Path

import numpy as np
import xarray as xr
import yaml

from granet.io import reduced_unit_attrs, write_netcdf_atomic
from granet.study import sweep
from granet.study.calibration.design import CalibrationDesign
from granet.study.calibration.measure import POINT_VARIABLES, VERDICT_CODES

__all__ = ["DATASET_KIND", "gather", "write_dataset"]

DATASET_KIND = "granet-calibration"


def _case_coord(cases, name: str = "case") -> xr.DataArray:
    labels = np.array([sweep.case_label(s, n) for s, n in cases], dtype=str)
    return xr.DataArray(labels, dims=name, attrs={"long_name": "sample/N"})


def gather(
    points: Mapping[tuple[str, str, int], xr.Dataset],
    claims: Mapping[tuple[str, str], xr.Dataset],
    design: CalibrationDesign,
) -> xr.Dataset:
    """The scan's dataset (module docstring).

    Parameters
    ----------
    points : (setting, sample, N) -> point dataset (:func:`~.measure.load_point`), every point
        of the design
    claims : (setting, scope) -> claims (:func:`~.measure.load_claims`); scope ``scan`` for
        every setting, ``all`` for the runner-up
    design : the scan's design
    """
    missing = [p for p in design.points() if p not in points]
    if missing:
        raise ValueError(f"calibration gather: points missing: {missing}")
    pressures, numbers = list(design.pressures), list(design.quasi_static)
    seeds = list(design.seeds)
    cases = list(design.scan_cases)
    grid = (len(pressures), len(numbers), len(cases), len(seeds))
    data = {name: np.full(grid, np.nan) for name in POINT_VARIABLES}
    f_local = None
    local = None
    claim_keys: list[str] | None = None
    runner_up = None
    check = None
    for setting in design.settings:
        if setting.role == "grid":
            i, j = pressures.index(setting.pressure), numbers.index(setting.quasi_static)
            for c, (sample, n) in enumerate(cases):
                point = points[(setting.name, sample, n)].sel(seed=seeds)
                if local is None:
                    f_local = point["f_local"].values
                    local = np.full((*grid, f_local.size), np.nan)
                for name in POINT_VARIABLES:
                    data[name][i, j, c] = point[name].values
                local[i, j, c] = point["local_slope"].values
            if claim_keys is None:
                claim_keys = list(claims[(setting.name, "scan")]["claim"].values)
            if len(setting.cases) > len(cases):
                runner_up = setting
        else:
            check = setting
    if claim_keys is None:
        raise ValueError("calibration gather: the design has no grid setting to take claims from")
    claim_grid = (len(pressures), len(numbers), len(claim_keys))
    overall = np.full(claim_grid, VERDICT_CODES["not available"], dtype=np.int8)
    value = np.full((*claim_grid, len(cases)), np.nan)
    error = np.full_like(value, np.nan)
    verdict = np.full(value.shape, VERDICT_CODES["not available"], dtype=np.int8)
    score = np.full(claim_grid[:2], np.nan)
    available = np.zeros(claim_grid[:2], dtype=np.int32)
    labels = [sweep.case_label(s, n) for s, n in cases]
    for setting in design.settings:
        if setting.role != "grid":
            continue
        i, j = pressures.index(setting.pressure), numbers.index(setting.quasi_static)
        found = claims[(setting.name, "scan")]
        overall[i, j] = found["overall"].sel(claim=claim_keys).values
        for c, label in enumerate(labels):
            if label in found["case"].values:
                row = found.sel(case=label, claim=claim_keys)
                value[i, j, :, c] = row["value"].values
                error[i, j, :, c] = row["error"].values
                verdict[i, j, :, c] = row["verdict"].values
        score[i, j] = found.attrs["score"]
        available[i, j] = found.attrs["available"]
    grid_dims = ("pressure", "quasi_static", "case", "seed")
    variables = {
        name: sweep.variable(grid_dims, data[name], long_name, units)
        for name, (long_name, units) in POINT_VARIABLES.items()
    }
    variables["local_slope"] = sweep.variable(
        (*grid_dims, "f_local"), local, "local nodes/N slope (least squares over ±0.25)", "1"
    )
    codes = "; ".join(f"{code} {word}" for word, code in VERDICT_CODES.items())
    variables.update(
        claim_overall=(
            ("pressure", "quasi_static", "claim"),
            overall,
            {"long_name": "verdict of the claim at the point", "codes": codes},
        ),
        claim_value=(
            ("pressure", "quasi_static", "claim", "case"),
            value,
            {"long_name": "the claim's value (first variant)", "allow_nan": 1},
        ),
        claim_error=(
            ("pressure", "quasi_static", "claim", "case"),
            error,
            {"long_name": "one sigma of claim_value", "allow_nan": 1},
        ),
        claim_verdict=(
            ("pressure", "quasi_static", "claim", "case"),
            verdict,
            {"long_name": "verdict of the claim in the case", "codes": codes},
        ),
        score=sweep.variable(
            ("pressure", "quasi_static"),
            score,
            "claims reproduced + 1/2 partly (docs/calibration.md)",
            "1",
        ),
        claims_available=(
            ("pressure", "quasi_static"),
            available,
            {"long_name": "claims the point's cases allow", "units": "1"},
        ),
        cpu_per_packing=sweep.variable(
            ("pressure", "quasi_static"),
            np.nanmean(data["cpu_seconds"], axis=(2, 3)),
            "CPU time per packing (seed mean over the scan's cases)",
            "s",
        ),
    )
    coords = {
        "pressure": xr.DataArray(
            np.array(pressures),
            dims="pressure",
            attrs={
                "long_name": "final pressure P* (before the sample's pressure factor)",
                **reduced_unit_attrs("m g / d"),
            },
        ),
        "quasi_static": xr.DataArray(
            np.array(numbers),
            dims="quasi_static",
            attrs={"long_name": "quasi-static number u = v sqrt(k_n m) / (P d)", "units": "1"},
        ),
        "case": _case_coord(cases),
        "seed": xr.DataArray(
            np.array(seeds, dtype=np.int32), dims="seed", attrs={"long_name": "simulation seed"}
        ),
        "claim": xr.DataArray(
            np.array(claim_keys, dtype=str),
            dims="claim",
            attrs={"long_name": "granet.study.fidelity claim key"},
        ),
        "f_local": xr.DataArray(
            np.asarray(f_local),
            dims="f_local",
            attrs={"long_name": "centre f/<F> of the local slope", **reduced_unit_attrs("<F>")},
        ),
    }
    ds = xr.Dataset(variables, coords=coords)
    if runner_up is not None:
        ds = ds.merge(_runner_up(runner_up, points, claims, seeds, cases))
    if check is not None:
        ds = ds.merge(_time_step_check(check, points, seeds, cases))
    ds.attrs.update(
        granet_kind=DATASET_KIND,
        thresholds=",".join(f"{f:g}" for f in design.thresholds),
        parameters=yaml.safe_dump(
            {s.name: dict(design.records[s.name]) for s in design.settings}, sort_keys=True
        ),
        runner_up=runner_up.name if runner_up is not None else "",
        runner_up_score=(
            claims[(runner_up.name, "all")].attrs["score"] if runner_up is not None else np.nan
        ),
        time_step_check=check.name if check is not None else "",
    )
    return ds


def _per_seed(setting, points, seeds, cases, suffix: str, dim: str) -> dict:
    shape = (len(cases), len(seeds))
    out = {}
    for name, (long_name, units) in POINT_VARIABLES.items():
        values = np.full(shape, np.nan)
        for c, (sample, n) in enumerate(cases):
            values[c] = points[(setting.name, sample, n)].sel(seed=seeds)[name].values
        out[f"{name}_{suffix}"] = sweep.variable(
            (dim, "seed"), values, f"{long_name} ({setting.name})", units
        )
    return out


def _runner_up(setting, points, claims, seeds, scan_cases) -> xr.Dataset:
    extra = [c for c in setting.cases if c not in scan_cases]
    variables = _per_seed(setting, points, seeds, extra, "runner_up", "case_runner_up")
    found = claims[(setting.name, "all")]
    variables.update(
        runner_up_claim_overall=("claim", found["overall"].values, dict(found["overall"].attrs)),
        runner_up_claim_value=(
            ("claim", "case_all"),
            found["value"].values,
            dict(found["value"].attrs),
        ),
        runner_up_claim_error=(
            ("claim", "case_all"),
            found["error"].values,
            dict(found["error"].attrs),
        ),
        runner_up_claim_verdict=(
            ("claim", "case_all"),
            found["verdict"].values,
            dict(found["verdict"].attrs),
        ),
    )
    ds = xr.Dataset(
        variables,
        coords={
            "case_runner_up": _case_coord(extra, "case_runner_up"),
            "case_all": xr.DataArray(found["case"].values, dims="case_all"),
            "claim": found["claim"].values,
        },
    )
    return ds


def _time_step_check(setting, points, seeds, cases) -> xr.Dataset:
    return xr.Dataset(_per_seed(setting, points, seeds, cases, "time_step_check", "case"))


def write_dataset(ds: xr.Dataset, path: str | Path) -> Path:
    """Write results/calibration.nc atomically."""
    return write_netcdf_atomic(ds, path)


def scan_points(design: CalibrationDesign) -> list[tuple[str, str, int]]:
    """Every (setting, sample, N) point job of the design."""
    return design.points()


def claim_jobs(design: CalibrationDesign) -> list[tuple[str, str]]:
    """Every (setting, scope) claims job: ``scan`` for every setting, ``all`` for a setting run
    at more cases than the scan's (the runner-up)."""
    jobs = [(s.name, "scan") for s in design.settings]
    jobs += [(s.name, "all") for s in design.settings if len(s.cases) > len(design.scan_cases)]
    return jobs


def claim_inputs(design: CalibrationDesign, setting: str, scope: str) -> Sequence[tuple[str, int]]:
    """The cases whose blocks a claims job reads."""
    found = design.setting(setting)
    return design.scan_cases if scope == "scan" else found.cases


def claim_files(
    design: CalibrationDesign, setting: str, scope: str, point: str, block: str
) -> dict[str, list[str]]:
    """The point and block files a claims job reads: ``point`` and ``block`` are the path
    patterns with ``{setting}``, ``{sample}`` and ``{n}``."""
    cases = claim_inputs(design, setting, scope)
    return {
        "points": [point.format(setting=setting, sample=s, n=n) for s, n in cases],
        "blocks": [block.format(setting=setting, sample=s, n=n) for s, n in cases],
    }
