"""The shared sweep: named settings of DEM parameters, each simulated at sizes N over seeds.

A *sweep* is a base parameter record (the reference's ``SimulationParameters`` as a dict) and a
list of *settings*, each a name, the parameter overrides it applies to the base, the sizes N it
is run at and the setting it is compared with. A *point* is one (setting, N): every seed of it
is simulated with :func:`granet.dem.protocol.simulate_packing` and measured by a function the
study supplies (packing -> a dict of floats), so that the mechanism knows nothing of what a
study measures. The pieces, in the order a workflow uses them:

* :func:`format_value`, :func:`setting_name`, :func:`product_settings`: name settings and expand
  a grid of overrides (one-at-a-time grids are built by the study, e.g. the trade study);
* :class:`Sweep`: the expanded design, its parameters per setting and its points;
* :func:`run_point`: simulate and measure the seeds of one point, a failed protocol recorded
  (``jammed`` = 0) rather than raised; :func:`point_dataset`, :func:`write_point`,
  :func:`load_point`: the per-point file along ``seed``;
* :func:`gather_points`: every point into one (setting, N, seed) dataset;
* :func:`reference_indices` and :func:`granet.study.statistics.compare_with_reference`: each
  setting against its reference (bias Δ of the seed mean and σ_Δ = √(SEM² + SEM_ref²)).

A sweep over *cases* runs each setting on several samples: a case is a (sample, N) pair and a
point a (setting, sample, N). :class:`CaseSweep` holds one parameter record per (setting,
sample), resolved by the study (e.g. with a sample's overrides, as the study config does),
:func:`case_label` names a case, :func:`point_dataset` takes the sample too, and
:func:`gather_case_points` builds the (setting, case, seed) dataset.

The trade study (:mod:`granet.study.tradeoff`) is built on it.
"""

from __future__ import annotations

import dataclasses
import itertools
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any, Generic, TypeVar

import numpy as np
import xarray as xr

from granet.dem import SimulationError, SimulationParameters
from granet.dem.protocol import simulate_packing
from granet.io import load_packing, open_checked, write_netcdf_atomic

__all__ = [
    "COSTS",
    "STATUS",
    "CaseSetting",
    "CaseSweep",
    "Sweep",
    "SweepSetting",
    "case_label",
    "check_packing_parameters",
    "format_value",
    "gather_case_points",
    "gather_points",
    "load_point",
    "point_dataset",
    "product_settings",
    "reference_indices",
    "run_point",
    "setting_name",
    "variable",
    "write_point",
]

#: per-packing cost quantities of a point -> (long name, units)
COSTS: dict[str, tuple[str, str]] = {
    "wall_seconds": ("wall-clock time of the protocol (packing attribute wall_seconds)", "s"),
    "cpu_seconds": ("CPU time of the process during the protocol", "s"),
    "steps": ("time steps of the protocol", "1"),
}

#: per-packing status of a point -> (long name, units)
STATUS: dict[str, tuple[str, str]] = {
    "jammed": (
        "1 if the protocol gave a jammed, analysable packing; 0 if it stopped with an error",
        "1",
    ),
}

#: a measurement: the quantities of one packing (a granet-packing dataset) by name
Measure = Callable[[xr.Dataset], Mapping[str, float]]


def format_value(value: Any) -> str:
    """A parameter value as it appears in a setting name: ``1e+06``, ``0.0002``, ``true``."""
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def setting_name(overrides: Mapping[str, Any]) -> str:
    """The name of the setting that applies ``overrides``: ``<key>-<value>`` joined by ``_``
    in the given order, e.g. ``time_step-0.0002`` or ``wall_speed-7.5_time_step-0.0002``."""
    if not overrides:
        raise ValueError("setting_name: a setting needs at least one override")
    return "_".join(f"{key}-{format_value(value)}" for key, value in overrides.items())


@dataclasses.dataclass(frozen=True, kw_only=True)
class SweepSetting:
    """One setting of a sweep.

    Attributes
    ----------
    name : unique name (letters, digits, ``_ - . +``: it is a file-name wildcard)
    overrides : the DEM parameters that differ from the sweep's base parameters
    sizes : the N it is run at, ascending
    reference : name of the setting it is compared with (its own name for the reference)
    """

    name: str
    overrides: dict[str, Any]
    sizes: tuple[int, ...]
    reference: str


def product_settings(
    axes: Mapping[str, Sequence[Any]], sizes: Sequence[int], reference: str
) -> list[SweepSetting]:
    """Every combination of the values of ``axes`` as a setting (the full factorial grid).

    Parameters
    ----------
    axes : parameter -> values, e.g. ``{"target_pressure": [5.0, 10.0], "kinetic_energy_tolerance":
        [1e-5, 1e-6]}``; the last axis varies fastest
    sizes : the N every setting is run at
    reference : the name of the setting each is compared with

    Returns
    -------
    list of SweepSetting named by :func:`setting_name` of their overrides.
    """
    keys = list(axes)
    settings = []
    for values in itertools.product(*(axes[key] for key in keys)):
        overrides = dict(zip(keys, values, strict=True))
        settings.append(
            SweepSetting(
                name=setting_name(overrides),
                overrides=overrides,
                sizes=tuple(sorted(int(n) for n in sizes)),
                reference=reference,
            )
        )
    return settings


@dataclasses.dataclass(frozen=True, kw_only=True)
class Sweep:
    """An expanded sweep: base parameters, sizes, seeds and settings.

    Attributes
    ----------
    base_parameters : the parameter record (plain dict) every setting's overrides apply to
    sizes : every N of the sweep, ascending
    seeds : the seeds every point is run with, ascending
    settings : the settings (:class:`SweepSetting` or a subclass), the reference first
    """

    base_parameters: dict[str, Any]
    sizes: tuple[int, ...]
    seeds: tuple[int, ...]
    settings: tuple[SweepSetting, ...]

    def setting(self, name: str) -> SweepSetting:
        """The setting called ``name`` (KeyError naming the known ones otherwise)."""
        for setting in self.settings:
            if setting.name == name:
                return setting
        raise KeyError(f"unknown setting {name!r} (known: {', '.join(self.names)})")

    @property
    def names(self) -> tuple[str, ...]:
        """Setting names in design order."""
        return tuple(s.name for s in self.settings)

    def parameter_record(self, name: str) -> dict[str, Any]:
        """The plain parameter dict of setting ``name``: base updated by its overrides (sorted)."""
        record = dict(self.base_parameters)
        record.update(self.setting(name).overrides)
        return {key: record[key] for key in sorted(record)}

    def parameters(self, name: str) -> SimulationParameters:
        """The :class:`granet.dem.SimulationParameters` of setting ``name``."""
        return SimulationParameters(**self.parameter_record(name))

    def points(self) -> list[tuple[str, int]]:
        """Every (setting, N) that is run."""
        return [(s.name, n) for s in self.settings for n in s.sizes]


def case_label(sample: str, n: int) -> str:
    """The name of the case (sample, N) in a dataset: ``"A/2048"``."""
    return f"{sample}/{int(n)}"


@dataclasses.dataclass(frozen=True, kw_only=True)
class CaseSetting:
    """One setting of a sweep over cases.

    Attributes
    ----------
    name : unique name (letters, digits, ``_ - . +``: it is a file-name wildcard)
    overrides : the DEM parameters the setting changes (before the resolution per sample)
    cases : the (sample, N) it is run at, in the sweep's case order
    reference : name of the setting it is compared with (its own name for the reference)
    seeds : the seeds it is run with, a subset of the sweep's (ascending), or None for all of
        the sweep's seeds (e.g. a reference that is not itself a candidate, run at fewer seeds)
    """

    name: str
    overrides: dict[str, Any]
    cases: tuple[tuple[str, int], ...]
    reference: str
    seeds: tuple[int, ...] | None = None


#: the class of a case sweep's settings (covariant: a sweep of a subclass's settings is a sweep of
#: CaseSetting); a study's design names its own, e.g. ``CaseSweep[TradeoffSetting]``
_SettingT_co = TypeVar("_SettingT_co", bound=CaseSetting, covariant=True)


@dataclasses.dataclass(frozen=True, kw_only=True)
class CaseSweep(Generic[_SettingT_co]):
    """An expanded sweep over cases: the cases, seeds, settings and their parameter records.

    Attributes
    ----------
    cases : every (sample, N) of the sweep, in order
    seeds : the sweep's seeds, ascending: those of every setting that does not name its own
        (:meth:`setting_seeds`)
    settings : the settings (:class:`CaseSetting` or a subclass), the reference first
    records : setting name -> sample -> the full parameter record (plain dict) of that setting
        on that sample
    """

    cases: tuple[tuple[str, int], ...]
    seeds: tuple[int, ...]
    settings: tuple[_SettingT_co, ...]
    records: Mapping[str, Mapping[str, dict[str, Any]]]

    def setting(self, name: str) -> _SettingT_co:
        """The setting called ``name`` (KeyError naming the known ones otherwise)."""
        for setting in self.settings:
            if setting.name == name:
                return setting
        raise KeyError(f"unknown setting {name!r} (known: {', '.join(self.names)})")

    @property
    def names(self) -> tuple[str, ...]:
        """Setting names in design order."""
        return tuple(s.name for s in self.settings)

    @property
    def samples(self) -> tuple[str, ...]:
        """The samples of the cases, in case order."""
        return tuple(dict.fromkeys(sample for sample, _ in self.cases))

    def parameter_record(self, name: str, sample: str) -> dict[str, Any]:
        """The plain parameter dict of setting ``name`` on ``sample`` (sorted keys)."""
        self.setting(name)
        if sample not in self.records[name]:
            raise KeyError(f"setting {name!r} is not run on sample {sample!r}")
        record = self.records[name][sample]
        return {key: record[key] for key in sorted(record)}

    def parameters(self, name: str, sample: str) -> SimulationParameters:
        """The :class:`granet.dem.SimulationParameters` of setting ``name`` on ``sample``."""
        return SimulationParameters(**self.parameter_record(name, sample))

    def points(self) -> list[tuple[str, str, int]]:
        """Every (setting, sample, N) that is run."""
        return [(s.name, sample, n) for s in self.settings for sample, n in s.cases]

    def setting_seeds(self, name: str) -> tuple[int, ...]:
        """The seeds setting ``name`` is run with: its own, or the sweep's."""
        seeds = self.setting(name).seeds
        return self.seeds if seeds is None else tuple(seeds)


def reference_indices(sweep: Sweep | CaseSweep[CaseSetting]) -> list[int]:
    """For each setting (design order), the index of its reference setting."""
    names = list(sweep.names)
    return [names.index(s.reference) for s in sweep.settings]


def _failed_record(quantities: Sequence[str], wall: float, cpu: float) -> dict[str, float]:
    """The record of a seed without a valid packing: NaN quantities and steps, jammed = 0."""
    record = dict.fromkeys(quantities, math.nan)
    record.update(wall_seconds=wall, cpu_seconds=cpu, steps=math.nan, jammed=0.0)
    return record


def check_packing_parameters(
    packing: xr.Dataset,
    params: SimulationParameters,
    n: int,
    seed: int,
    path: str | Path = "<packing>",
) -> None:
    """Refuse a packing file that was not made by ``simulate_packing(params, n, seed)``.

    Every DEM parameter (``params.to_attrs()``) must equal the packing's attribute exactly
    (same config, same floats), and so must its bulk grain count and seed. A parameter the
    packing does not record is accepted only where ``params`` has its default value: the file
    was written by a version without that knob, whose behaviour is the default's (e.g. the
    periodic cell's strain rates, which a walled cell never reads). Raises ValueError naming
    the first difference, so that a sweep never measures another setting's packing as its own.
    """
    defaults = SimulationParameters().to_attrs()
    expected = {"n_bulk": int(n), "seed": int(seed), **params.to_attrs()}
    for key, value in expected.items():
        if key not in packing.attrs:
            if key in defaults and defaults[key] == value:
                continue
            raise ValueError(f"{path}: the packing does not record {key!r} (expected {value!r})")
        found = packing.attrs[key]
        found = found if isinstance(found, str) else np.asarray(found).item()
        if found != value:
            raise ValueError(
                f"{path}: the packing was made with {key} = {found!r}, this setting has {value!r}"
            )


def run_point(
    params: SimulationParameters,
    n: int,
    seeds: Sequence[int],
    measure: Measure,
    quantities: Sequence[str],
    setting: str = "",
    log: Callable[[str], None] | None = None,
    packings: Sequence[str | Path] | None = None,
) -> list[dict[str, float]]:
    """Simulate and measure the packings of one (setting, N) for every seed.

    For each seed: ``simulate_packing(params, n, seed)`` (CPU time measured around it with
    ``time.process_time``), then ``measure(packing)``. A protocol that stops with
    ``granet.dem.SimulationError`` (no jammed state within max_steps, a blow-up) or a packing the
    measurement refuses (ValueError) is recorded, not raised: ``jammed`` = 0, NaN quantities and
    steps, its wall and CPU time up to the error; the error goes to ``log``.

    With ``packings`` (one file per seed, e.g. the study's own packings of a setting equal to
    the study's), each seed's packing is read instead of simulated, after
    :func:`check_packing_parameters` (a mismatch raises: it is bad input, not a failed seed);
    its costs are those the packing records (the protocol's CPU time and steps), so the point
    equals the one its simulation would give.

    Parameters
    ----------
    params, n : the DEM parameters and the number of bulk grains
    seeds : the simulation seeds
    measure : packing -> {quantity: value} with every name of ``quantities``
    quantities : the names ``measure`` returns (NaN for a failed seed)
    setting : the setting's name, for the log lines
    log : receives one line per seed
    packings : optional packing files, in the order of ``seeds``

    Returns
    -------
    one record per seed: the measured quantities, then :data:`COSTS` and :data:`STATUS`.
    """
    if packings is not None and len(packings) != len(seeds):
        raise ValueError(f"{setting}: {len(packings)} packing files for {len(seeds)} seeds")
    records = []
    for index, seed in enumerate(seeds):
        stored = None
        if packings is not None:
            stored = load_packing(packings[index])
            check_packing_parameters(stored, params, n, seed, packings[index])
        cpu_start = time.process_time()
        wall_start = time.perf_counter()
        try:
            packing = stored if stored is not None else simulate_packing(params, int(n), int(seed))
            cpu = time.process_time() - cpu_start
            record = dict(measure(packing))
        except (SimulationError, ValueError) as exc:
            # no valid packing for this seed: recorded (jammed = 0) so that the other seeds and
            # settings of an unattended run still count
            records.append(
                _failed_record(
                    quantities, time.perf_counter() - wall_start, time.process_time() - cpu_start
                )
            )
            if log is not None:
                log(f"{setting} N={n} seed={seed}: no valid packing: {type(exc).__name__}: {exc}")
            continue
        record.update(
            wall_seconds=float(packing.attrs["wall_seconds"]),
            # the engine's own CPU time of the protocol where it records one
            cpu_seconds=float(packing.attrs.get("cpu_seconds", cpu)),
            steps=float(packing.attrs["steps"]),
            jammed=1.0,
        )
        records.append(record)
        if log is not None:
            values = ", ".join(f"{key}={value:.6g}" for key, value in record.items())
            log(f"{setting} N={n} seed={seed}: {values}")
    return records


def point_dataset(
    records: Sequence[Mapping[str, float]],
    seeds: Sequence[int],
    setting: str,
    n: int,
    variables: Mapping[str, tuple[str, str]],
    kind: str,
    sample: str | None = None,
) -> xr.Dataset:
    """Per-seed values of one (setting, N) or (setting, sample, N) as a dataset along ``seed``.

    Parameters
    ----------
    records : one per seed, each with every key of ``variables``
    seeds : their seeds
    setting, n : the point (stored as attributes ``setting`` and ``N``)
    variables : name -> (long name, units), in the order of the file
    kind : the file's ``granet_kind``
    sample : the sample of a point of a sweep over cases (attribute ``sample``), or None
    """
    if len(records) != len(seeds) or not records:
        raise ValueError("point_dataset: expected one record per seed (at least one)")
    data = {}
    for name, (long_name, units) in variables.items():
        values = np.array([float(r[name]) for r in records])
        data[name] = ("seed", values, {"long_name": long_name, "units": units, "allow_nan": 1})
    ds = xr.Dataset(data, coords={"seed": np.asarray(seeds, dtype=np.int32)})
    ds.attrs = {"setting": str(setting), "N": int(n), "granet_kind": kind}
    if sample is not None:
        ds.attrs["sample"] = str(sample)
    return ds


def write_point(ds: xr.Dataset, path: str | Path, kind: str) -> Path:
    """Write one (setting, N) point atomically, as a file of kind ``kind``."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = kind
    return write_netcdf_atomic(ds, path)


def load_point(path: str | Path, kind: str) -> xr.Dataset:
    """Read a point file written by :func:`write_point` (granet.io checks: kind, NaN/Inf)."""
    return open_checked(path, kind)


def variable(dims, values, long_name: str, units: str | None, allow_nan: bool = True):
    """A (dims, values, attrs) triple with long_name, units and allow_nan (floats only)."""
    attrs: dict[str, Any] = {"long_name": long_name}
    if units is not None:
        attrs["units"] = units
    if allow_nan and np.asarray(values).dtype.kind == "f":
        attrs["allow_nan"] = 1
    return (dims, values, attrs)


def gather_points(
    points: Sequence[xr.Dataset],
    sweep: Sweep,
    variables: Mapping[str, tuple[str, str]],
    setting_coords: Mapping[str, tuple] | None = None,
    setting_variables: Mapping[str, tuple] | None = None,
    label: str = "sweep",
) -> xr.Dataset:
    """Every (setting, N) point of ``sweep`` in one dataset over (setting, N, seed).

    Parameters
    ----------
    points : one :func:`point_dataset` per (setting, N) of ``sweep.points()``, each with the
        sweep's seeds
    sweep : the design
    variables : the per-seed quantities to gather, name -> (long name, units)
    setting_coords, setting_variables : further coordinates and variables along ``setting``
        (``(dims, values, attrs)`` triples, see :func:`variable`), e.g. a study's kind of setting
    label : the study's name, for error messages

    Returns
    -------
    xr.Dataset with coordinates setting, N, seed (and ``setting_coords``), every variable along
    (setting, N, seed) with NaN where a setting is not run at that N, ``run(setting, N)`` = 1
    where it is, and ``setting_variables``.
    """
    names = list(sweep.names)
    sizes = list(sweep.sizes)
    seeds = list(sweep.seeds)
    expected = set(sweep.points())
    found = {(str(p.attrs["setting"]), int(p.attrs["N"])): p for p in points}
    if set(found) != expected or len(found) != len(points):
        missing = sorted(expected - set(found))
        extra = sorted(set(found) - expected)
        raise ValueError(
            f"{label} gather: points do not match the design (missing {missing}, unexpected "
            f"{extra}, or a point given twice)"
        )
    shape = (len(names), len(sizes), len(seeds))
    data = {name: np.full(shape, np.nan) for name in variables}
    run = np.zeros(shape[:2], dtype=np.int8)
    for (setting, n), point in found.items():
        point_seeds = [int(s) for s in point["seed"].values]
        if point_seeds != seeds:
            raise ValueError(
                f"{label} gather: {setting} N={n} has seeds {point_seeds}, the design {seeds}"
            )
        i, j = names.index(setting), sizes.index(n)
        run[i, j] = 1
        for name, values in data.items():
            values[i, j, :] = point[name].values
    coords = {
        "setting": variable("setting", np.array(names, dtype=str), f"{label} setting", None),
        "N": variable("N", np.array(sizes, dtype=np.int32), "bulk grains", "1"),
        "seed": variable("seed", np.array(seeds, dtype=np.int32), "simulation seed", "1"),
        **(setting_coords or {}),
    }
    cube = ("setting", "N", "seed")
    gathered = {
        name: variable(cube, data[name], long_name, units)
        for name, (long_name, units) in variables.items()
    }
    gathered["run"] = variable(
        ("setting", "N"), run, "1 where the setting is run at this N, else 0", "1"
    )
    gathered.update(setting_variables or {})
    return xr.Dataset(gathered, coords=coords)


def gather_case_points(
    points: Sequence[xr.Dataset],
    sweep: CaseSweep[CaseSetting],
    variables: Mapping[str, tuple[str, str]],
    setting_coords: Mapping[str, tuple] | None = None,
    setting_variables: Mapping[str, tuple] | None = None,
    label: str = "sweep",
) -> xr.Dataset:
    """Every (setting, sample, N) point of a sweep over cases in one dataset over (setting, case,
    seed).

    Parameters
    ----------
    points : one :func:`point_dataset` (with its ``sample``) per point of ``sweep.points()``,
        each with its setting's seeds (:meth:`CaseSweep.setting_seeds`)
    sweep : the design
    variables : the per-seed quantities to gather, name -> (long name, units)
    setting_coords, setting_variables : further coordinates and variables along ``setting``
        (``(dims, values, attrs)`` triples, see :func:`variable`)
    label : the study's name, for error messages

    Returns
    -------
    xr.Dataset with coordinates setting, case (:func:`case_label`), ``sample(case)``,
    ``N(case)``, seed (the sweep's seeds; and ``setting_coords``), every variable along
    (setting, case, seed) with NaN where a setting is not run on that case or with that seed,
    ``run(setting, case)`` = 1 where it is, ``seed_count(setting)`` (the seeds it is run with)
    and ``setting_variables``.
    """
    names = list(sweep.names)
    cases = list(sweep.cases)
    seeds = list(sweep.seeds)
    expected = set(sweep.points())
    found = {}
    for point in points:
        if "sample" not in point.attrs:
            setting = point.attrs.get("setting")
            raise ValueError(f"{label} gather: a point of setting {setting} has no sample")
        key = (str(point.attrs["setting"]), str(point.attrs["sample"]), int(point.attrs["N"]))
        found[key] = point
    if set(found) != expected or len(found) != len(points):
        missing = sorted(expected - set(found))
        extra = sorted(set(found) - expected)
        raise ValueError(
            f"{label} gather: points do not match the design (missing {missing}, unexpected "
            f"{extra}, or a point given twice)"
        )
    shape = (len(names), len(cases), len(seeds))
    data = {name: np.full(shape, np.nan) for name in variables}
    run = np.zeros(shape[:2], dtype=np.int8)
    for (setting, sample, n), point in found.items():
        point_seeds = [int(s) for s in point["seed"].values]
        expected_seeds = list(sweep.setting_seeds(setting))
        if point_seeds != expected_seeds:
            raise ValueError(
                f"{label} gather: {setting} {case_label(sample, n)} has seeds {point_seeds}, "
                f"the design {expected_seeds}"
            )
        unknown_seeds = sorted(set(point_seeds) - set(seeds))
        if unknown_seeds:
            raise ValueError(
                f"{label} gather: setting {setting} has seeds {unknown_seeds} the sweep does not "
                f"({seeds})"
            )
        i, j = names.index(setting), cases.index((sample, n))
        at = [seeds.index(seed) for seed in point_seeds]
        run[i, j] = 1
        for name, values in data.items():
            values[i, j, at] = point[name].values
    coords = {
        "setting": variable("setting", np.array(names, dtype=str), f"{label} setting", None),
        "case": variable(
            "case",
            np.array([case_label(s, n) for s, n in cases], dtype=str),
            "case: sample/N",
            None,
        ),
        "sample": variable("case", np.array([s for s, _ in cases], dtype=str), "sample", None),
        "N": variable("case", np.array([n for _, n in cases], dtype=np.int32), "bulk grains", "1"),
        "seed": variable("seed", np.array(seeds, dtype=np.int32), "simulation seed", "1"),
        **(setting_coords or {}),
    }
    cube = ("setting", "case", "seed")
    gathered = {
        name: variable(cube, data[name], long_name, units)
        for name, (long_name, units) in variables.items()
    }
    gathered["run"] = variable(
        ("setting", "case"), run, "1 where the setting is run on this case, else 0", "1"
    )
    gathered["seed_count"] = variable(
        "setting",
        np.array([len(sweep.setting_seeds(name)) for name in names], dtype=np.int32),
        "number of seeds the setting is run with",
        "1",
    )
    gathered.update(setting_variables or {})
    return xr.Dataset(gathered, coords=coords)
