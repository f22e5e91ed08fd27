"""The speed/accuracy trade study: which DEM settings are cheaper, and what they cost in accuracy.

The reference is the paper's setting of one sample (A by default). Each *setting* changes some
DEM parameters of it; every setting is simulated at the same sizes N and seeds, the packings are
analysed with :func:`granet.network.analyze_packing`, and a few *headline* results are compared
with the reference:

=======================  =====================================================================
``mean_degree``          <k> at f/<F> = 0
``p3``                   P(3), the fraction of nodes with degree 3, at f/<F> = 0
``f_half``               the f/<F> at which the largest cluster first falls below N/2
                         (linear interpolation between the two grid thresholds around it)
``triangles_per_grain``  third-order loops at f/<F> = 0 divided by N
``box_dimension``        d_B (greedy box covering) at f/<F> = 0
``packing_fraction``     final packing fraction of the bulk
=======================  =====================================================================

Significance (per headline quantity q, setting s, size N): with x̄ the seed mean and
SEM = std(ddof = 1)/√n over the n seeds,

    Δ = x̄_s − x̄_ref,   σ_Δ = √(SEM_s² + SEM_ref²),   significant  ⇔  |Δ| > 2 σ_Δ.

The cost of a setting is the wall-clock time of its protocol (the packings' ``wall_seconds``),
the CPU time of the simulating process (robust on a shared machine) and the number of time steps.

Settings (config/tradeoff.yaml, :func:`expand_grid`):

* ``vary``: one-at-a-time variation; each value of each knob is one setting ``<knob>-<value>``.
  Varying ``normal_stiffness`` also scales both damping coefficients by s = √(k_n / k_n,ref)
  (``scale_damping_with_stiffness``, default true): the damping ratio ζ = γ / (2 √(k_n m_eff))
  and hence the restitution coefficient e = exp(−π ζ / √(1 − ζ²)) stay the reference's, and
  k_s/k_n is a parameter of its own, so it is kept too; and it divides the time step by s
  (``scale_time_step_with_stiffness``, default true), so that ω dt and γ dt / m, which set the
  accuracy and the stability of the explicit integration, stay the reference's (at the paper's
  damping, k_n = 1e6 with dt = 1e-4 never relaxes: the tangential dashpot is then at its
  explicit stability limit).
* ``settings``: named settings (combinations of knobs, the engine's reductions), each with its
  own reference (``paper`` unless told otherwise: a reduction is compared with the same scene
  without the reduction, and must agree to round-off).

The ``fast`` preset is the fastest *combination* setting whose headline results all stay within
seed error of the reference at every size (:func:`choose_fast`); :func:`knob_candidates` gives,
per knob, the fastest single value within seed error (the material from which combinations are
built, see docs/tradeoff.md).
"""

from __future__ import annotations

import dataclasses
import math
import time
from collections.abc import Callable, Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
import yaml

from granet import __version__
from granet.io import git_commit, write_netcdf_atomic

REFERENCE = "paper"
TRADEOFF_KIND = "granet-tradeoff"
POINT_KIND = "granet-tradeoff-point"

#: the level of the largest-cluster fraction whose crossing defines f_half
CLUSTER_LEVEL = 0.5
#: a deviation is significant when |Δ| > SIGNIFICANCE · √(SEM² + SEM_ref²)
SIGNIFICANCE = 2.0

#: headline quantity -> (long name, units, short label for tables and figures)
HEADLINES: dict[str, tuple[str, str, str]] = {
    "mean_degree": ("mean degree <k> at f/<F> = 0", "1", "<k>"),
    "p3": ("fraction P(3) of nodes with degree 3 at f/<F> = 0", "1", "P(3)"),
    "f_half": (
        "f/<F> at which the largest cluster falls below N/2 (interpolated)",
        "1",
        "f½",
    ),
    "triangles_per_grain": (
        "triangles (third-order loops) per bulk grain at f/<F> = 0",
        "1",
        "T/N",
    ),
    "box_dimension": ("box-counting dimension d_B at f/<F> = 0 (greedy covering)", "1", "d_B"),
    "packing_fraction": ("final packing fraction of the bulk", "1", "φ"),
}

#: per-packing cost quantities -> (long name, units)
COSTS: dict[str, tuple[str, str]] = {
    "wall_seconds": ("wall-clock time of the protocol (packing attribute wall_seconds)", "s"),
    "cpu_seconds": ("CPU time of the process during the protocol", "s"),
    "steps": ("time steps of the protocol", "1"),
}

#: per-packing status -> (long name, units)
STATUS: dict[str, tuple[str, str]] = {
    "jammed": (
        "1 if the protocol gave a jammed, analysable packing; 0 if it stopped with an error",
        "1",
    ),
}

CONFIG_KEYS = (
    "sample",
    "sizes",
    "seeds",
    "thresholds",
    "scale_damping_with_stiffness",
    "scale_time_step_with_stiffness",
    "vary",
    "settings",
)


class TradeoffConfigError(ValueError):
    """The trade-study config holds a value of the wrong form; the message names the key."""


# --------------------------------------------------------------------------------------------------
# the grid


@dataclasses.dataclass(frozen=True)
class TradeoffSetting:
    """One point of the trade study.

    Attributes
    ----------
    name : unique name (``paper``, ``<knob>-<value>`` or the name given in ``settings``)
    kind : ``reference``, ``single`` (one knob varied), ``combination`` or ``reduction``
    knob : the varied parameter for ``single``, else the kind
    value : the varied value for ``single`` (NaN otherwise)
    overrides : the DEM parameters that differ from the reference (scaled damping included)
    reference : name of the setting it is compared with
    sizes : the N it is run at
    """

    name: str
    kind: str
    knob: str
    value: float
    overrides: dict[str, Any]
    reference: str
    sizes: tuple[int, ...]


@dataclasses.dataclass(frozen=True)
class TradeoffDesign:
    """The expanded trade study: sample, sizes, seeds, thresholds and every setting.

    ``reference_parameters`` is the parameter record (plain dict) of the reference; each
    setting's parameters are it updated by the setting's overrides (:meth:`parameters`).
    """

    sample: str
    sizes: tuple[int, ...]
    seeds: tuple[int, ...]
    thresholds: tuple[float, ...]
    reference_parameters: dict[str, Any]
    settings: tuple[TradeoffSetting, ...]

    def setting(self, name: str) -> TradeoffSetting:
        """The setting called ``name`` (KeyError naming the known ones otherwise)."""
        for setting in self.settings:
            if setting.name == name:
                return setting
        raise KeyError(f"unknown trade-study setting {name!r} (known: {', '.join(self.names)})")

    @property
    def names(self) -> tuple[str, ...]:
        """Setting names in config order (the reference first)."""
        return tuple(s.name for s in self.settings)

    def parameters(self, name: str):
        """The :class:`granet.dem.SimulationParameters` of setting ``name``."""
        from granet.dem import SimulationParameters

        return SimulationParameters(**self.parameter_record(name))

    def parameter_record(self, name: str) -> dict[str, Any]:
        """The plain parameter dict of setting ``name`` (sorted keys)."""
        record = dict(self.reference_parameters)
        record.update(self.setting(name).overrides)
        return {key: record[key] for key in sorted(record)}

    def points(self) -> list[tuple[str, int]]:
        """Every (setting, N) that is run."""
        return [(s.name, n) for s in self.settings for n in s.sizes]


def _format_value(value: Any) -> str:
    if isinstance(value, bool):
        return str(value).lower()
    if isinstance(value, float):
        return f"{value:g}"
    return str(value)


def stiffness_overrides(
    normal_stiffness: float,
    reference: Mapping[str, Any],
    scale_damping: bool = True,
    scale_time_step: bool = True,
) -> dict[str, Any]:
    """Overrides that set k_n and keep the restitution and the integration accuracy per contact.

    With s = √(k_n / k_n,ref): γ_n → s γ_n,ref and γ_s → s γ_s,ref, so the damping ratio
    ζ = γ / (2 √(k_n m_eff)) of every pair, hence e = exp(−π ζ / √(1 − ζ²)), is unchanged (k_s
    follows k_n: k_s/k_n is its own parameter); dt → dt_ref / s, so ω dt (ω = √(k_n/m_eff)) and
    γ dt / m, which decide the accuracy and the stability of the explicit integration, are
    the reference's: the contact duration ∝ 1/√k_n is resolved by the same number of steps.

    Parameters
    ----------
    normal_stiffness : the new k_n [m g / d]
    reference : the reference parameter record (normal_stiffness, normal_damping,
        tangential_damping, time_step)
    scale_damping : False leaves the damping coefficients as they are
    scale_time_step : False leaves the time step as it is

    Returns
    -------
    dict with normal_stiffness (and the damping coefficients and the time step when scaled)
    """
    factor = math.sqrt(float(normal_stiffness) / float(reference["normal_stiffness"]))
    out: dict[str, Any] = {"normal_stiffness": float(normal_stiffness)}
    if scale_damping:
        out["normal_damping"] = float(reference["normal_damping"]) * factor
        out["tangential_damping"] = float(reference["tangential_damping"]) * factor
    if scale_time_step:
        out["time_step"] = float(reference["time_step"]) / factor
    return out


def _resolve(
    overrides: Mapping[str, Any], reference: Mapping[str, Any], scale: bool, scale_dt: bool
) -> dict:
    """Overrides with the k_n scaling rules applied (explicit values in ``overrides`` win)."""
    resolved = dict(overrides)
    if "normal_stiffness" in overrides:
        scaled = stiffness_overrides(overrides["normal_stiffness"], reference, scale, scale_dt)
        for key, value in scaled.items():
            resolved.setdefault(key, value)
    return resolved


def _sizes(value: Any, key: str, allowed: tuple[int, ...] | None) -> tuple[int, ...]:
    if not isinstance(value, list) or not value:
        raise TradeoffConfigError(f"{key}: expected a non-empty list of integers N >= 1")
    sizes = []
    for index, n in enumerate(value):
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise TradeoffConfigError(f"{key}[{index}]: expected an integer N >= 1, got {n!r}")
        if allowed is not None and n not in allowed:
            raise TradeoffConfigError(
                f"{key}[{index}]: N = {n} is not one of the study's sizes {list(allowed)}"
            )
        sizes.append(n)
    if len(set(sizes)) != len(sizes):
        raise TradeoffConfigError(f"{key}: repeated N in {value!r}")
    return tuple(sorted(sizes))


def _seeds(value: Any) -> tuple[int, ...]:
    if isinstance(value, list):
        seeds = []
        for index, seed in enumerate(value):
            if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
                raise TradeoffConfigError(f"seeds[{index}]: expected an integer >= 0, got {seed!r}")
            seeds.append(seed)
        if len(set(seeds)) < 2 or len(set(seeds)) != len(seeds):
            raise TradeoffConfigError("seeds: expected at least two distinct integers >= 0")
        return tuple(sorted(seeds))
    if isinstance(value, bool) or not isinstance(value, int) or value < 2:
        raise TradeoffConfigError(
            f"seeds: expected a count >= 2 (a standard error needs two seeds) or a list, "
            f"got {value!r}"
        )
    return tuple(range(value))


def _time_step_limit(params) -> float:
    """The engine's largest accepted time step for ``params`` (its smallest, lightest disc) [τ]."""
    from granet.dem import ContactLaw, stability_limit
    from granet.dem.state import disc_mass

    smallest = disc_mass(np.array([0.5 * params.diameter_small]), params.diameter_large)
    return stability_limit(ContactLaw.from_parameters(params), smallest, params.stability_fraction)


def _check_parameters(name: str, record: dict[str, Any], key: str):
    """Build the setting's parameters and refuse an unstable time step before any job runs."""
    from granet.dem import SimulationParameters

    try:
        params = SimulationParameters(**record)
    except (TypeError, ValueError) as exc:
        raise TradeoffConfigError(f"{key} (setting {name!r}): {exc}") from exc
    limit = _time_step_limit(params)
    if params.time_step > limit:
        raise TradeoffConfigError(
            f"{key} (setting {name!r}): time_step {params.time_step:g} is above the stability "
            f"limit {limit:.4g} of k_n = {params.normal_stiffness:g} (stability_fraction "
            f"{params.stability_fraction:g} x 2/omega_max); use time_step <= {limit:.4g}"
        )
    return params


def _single_setting(knob, value, key, reference, scale, scale_dt, sizes) -> TradeoffSetting:
    """The one-knob setting ``<knob>-<value>`` (checked; the k_n scaling rules applied)."""
    if isinstance(value, str):
        try:
            value = float(value)  # YAML 1.1 reads 1e5 (no dot) as a string
        except ValueError:
            pass
    if (
        isinstance(value, int)
        and not isinstance(value, bool)
        and isinstance(reference[knob], float)
    ):
        value = float(value)
    if value == reference[knob]:
        raise TradeoffConfigError(
            f"{key}: {value!r} is the reference's value (the reference is run anyway)"
        )
    overrides = _resolve({knob: value}, reference, scale, scale_dt)
    name = f"{knob}-{_format_value(value)}"
    _check_parameters(name, dict(reference, **overrides), key)
    numeric = (
        float(value) if isinstance(value, int | float) and not isinstance(value, bool) else math.nan
    )
    return TradeoffSetting(name, "single", knob, numeric, overrides, REFERENCE, sizes)


def expand_grid(config: Mapping[str, Any], reference_parameters: Any) -> TradeoffDesign:
    """Check a trade-study config and expand it into its settings.

    Parameters
    ----------
    config : the parsed config/tradeoff.yaml: ``sample``, ``sizes`` (list of N), ``seeds`` (count
        >= 2 or list), ``thresholds`` (the study's ranges/values form; must contain 0),
        ``scale_damping_with_stiffness`` and ``scale_time_step_with_stiffness`` (bools, default
        true; see :func:`stiffness_overrides`), ``vary`` (knob -> list of values, or
        knob -> {values: [...], sizes: [...]}, or a list of such groups), ``settings`` (name ->
        {overrides: {...}, kind: combination | reduction, reference: name, sizes: [...]}).
    reference_parameters : the reference's ``granet.dem.SimulationParameters`` (or its record),
        e.g. ``granet.study.simulation_parameters(config.yaml with preset paper, sample)``

    Returns
    -------
    TradeoffDesign whose first setting is the reference ``paper`` (run at every size), then the
    one-at-a-time settings in config order, then the named settings.

    Raises
    ------
    TradeoffConfigError naming the key: unknown keys or knobs, wrong types, a value equal to the
    reference's, repeated names, an unknown reference, a reference not run at a setting's sizes,
    parameters the engine refuses, or a time step above the engine's stability limit.
    """
    from granet.dem import SimulationParameters
    from granet.study.config import check_top_level_keys, parameter_record
    from granet.thresholds import ThresholdError, threshold_grid

    check_top_level_keys(config, CONFIG_KEYS, "tradeoff config", TradeoffConfigError)
    sample = config.get("sample", "A")
    if not isinstance(sample, str) or not sample:
        raise TradeoffConfigError(f"sample: expected a sample name such as A, got {sample!r}")
    sizes = _sizes(config.get("sizes"), "sizes", None)
    seeds = _seeds(config.get("seeds", 5))
    try:
        milli = threshold_grid(config.get("thresholds", {}))
    except ThresholdError as exc:
        raise TradeoffConfigError(str(exc)) from exc
    if milli[0] != 0:
        raise TradeoffConfigError(
            "thresholds: must contain f/<F> = 0 (the headline results are taken there)"
        )
    scale = config.get("scale_damping_with_stiffness", True)
    scale_dt = config.get("scale_time_step_with_stiffness", True)
    for key, value in (
        ("scale_damping_with_stiffness", scale),
        ("scale_time_step_with_stiffness", scale_dt),
    ):
        if not isinstance(value, bool):
            raise TradeoffConfigError(f"{key}: expected true or false, got {value!r}")
    reference = parameter_record(reference_parameters)
    known = {f.name for f in dataclasses.fields(SimulationParameters)}

    settings = [
        TradeoffSetting(REFERENCE, "reference", "reference", math.nan, {}, REFERENCE, sizes)
    ]
    _check_parameters(REFERENCE, reference, "reference")

    vary = config.get("vary") or {}
    if not isinstance(vary, Mapping):
        raise TradeoffConfigError("vary: expected a mapping knob -> list of values")
    for knob, spec in vary.items():
        key = f"vary.{knob}"
        if knob not in known:
            raise TradeoffConfigError(
                f"{key}: unknown DEM parameter {knob!r} (known: {', '.join(sorted(known))})"
            )
        # a list of values, {values, sizes}, or a list of such groups (values at other sizes):
        # (key of the group, the group, key prefix of its values)
        if isinstance(spec, Mapping):
            groups = [(key, spec, f"{key}.values")]
        elif isinstance(spec, list) and spec and all(isinstance(g, Mapping) for g in spec):
            groups = [(f"{key}[{i}]", g, f"{key}[{i}].values") for i, g in enumerate(spec)]
        else:
            groups = [(key, {"values": spec}, key)]
        for group_key, group, values_key in groups:
            extra = sorted(set(group) - {"values", "sizes"})
            if extra or "values" not in group:
                raise TradeoffConfigError(
                    f"{group_key}: expected a list of values, {{values: [...], sizes: [...]}} or "
                    "a list of those"
                )
            knob_sizes = sizes
            if "sizes" in group:
                knob_sizes = _sizes(group["sizes"], f"{group_key}.sizes", sizes)
            values = group["values"]
            if not isinstance(values, list) or not values:
                raise TradeoffConfigError(f"{values_key}: expected a non-empty list of values")
            for index, value in enumerate(values):
                settings.append(
                    _single_setting(
                        knob,
                        value,
                        f"{values_key}[{index}]",
                        reference,
                        scale,
                        scale_dt,
                        knob_sizes,
                    )  # fmt: skip
                )

    named = config.get("settings") or {}
    if not isinstance(named, Mapping):
        raise TradeoffConfigError("settings: expected a mapping name -> {overrides: {...}}")
    for name, spec in named.items():
        key = f"settings.{name}"
        if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
            raise TradeoffConfigError(f"{key}: a name of letters, digits, '_' and '-' expected")
        if not isinstance(spec, Mapping):
            raise TradeoffConfigError(f"{key}: expected a mapping {{overrides: {{...}}, ...}}")
        extra = sorted(set(spec) - {"overrides", "kind", "reference", "sizes"})
        if extra:
            raise TradeoffConfigError(
                f"{key}: unknown key(s) {', '.join(extra)} (expected overrides, kind, reference, "
                "sizes)"
            )
        overrides = spec.get("overrides") or {}
        if not isinstance(overrides, Mapping) or not overrides:
            raise TradeoffConfigError(f"{key}.overrides: expected a non-empty mapping")
        for knob in overrides:
            if knob not in known:
                raise TradeoffConfigError(
                    f"{key}.overrides: unknown DEM parameter {knob!r} "
                    f"(known: {', '.join(sorted(known))})"
                )
        kind = spec.get("kind", "combination")
        if kind not in ("combination", "reduction"):
            raise TradeoffConfigError(
                f"{key}.kind: expected combination or reduction, got {kind!r}"
            )
        ref = spec.get("reference", REFERENCE)
        setting_sizes = _sizes(spec["sizes"], f"{key}.sizes", sizes) if "sizes" in spec else sizes
        resolved = _resolve(
            {k: float(v) if isinstance(v, str) else v for k, v in overrides.items()},
            reference,
            scale,
            scale_dt,
        )
        _check_parameters(name, dict(reference, **resolved), key)
        settings.append(
            TradeoffSetting(name, kind, kind, math.nan, resolved, str(ref), setting_sizes)
        )

    names = [s.name for s in settings]
    for name in names:
        if names.count(name) > 1:
            raise TradeoffConfigError(f"settings: the name {name!r} is used twice")
    by_name = {s.name: s for s in settings}
    for setting in settings:
        if setting.reference not in by_name:
            raise TradeoffConfigError(
                f"settings.{setting.name}.reference: unknown setting {setting.reference!r}"
            )
        missing = set(setting.sizes) - set(by_name[setting.reference].sizes)
        if missing:
            raise TradeoffConfigError(
                f"settings.{setting.name}: its reference {setting.reference!r} is not run at "
                f"N = {sorted(missing)}"
            )
    return TradeoffDesign(
        sample=sample,
        sizes=sizes,
        seeds=seeds,
        thresholds=tuple(float(v) for v in milli / 1000.0),
        reference_parameters=reference,
        settings=tuple(settings),
    )


def design_record(design: TradeoffDesign) -> str:
    """The design as YAML (stored in the dataset's attributes)."""
    return yaml.safe_dump(
        {
            "sample": design.sample,
            "sizes": list(design.sizes),
            "seeds": list(design.seeds),
            "thresholds": list(design.thresholds),
            "reference_parameters": design.reference_parameters,
            "settings": [
                {
                    "name": s.name,
                    "kind": s.kind,
                    "knob": s.knob,
                    "value": None if math.isnan(s.value) else s.value,
                    "overrides": dict(s.overrides),
                    "reference": s.reference,
                    "sizes": list(s.sizes),
                }
                for s in design.settings
            ],
        },
        sort_keys=False,
    )


# --------------------------------------------------------------------------------------------------
# headline results of one packing


def crossing_threshold(f: Sequence[float], fraction: Sequence[float], level: float = CLUSTER_LEVEL):
    """The threshold at which ``fraction`` first falls below ``level``, interpolated linearly.

    With f sorted ascending and j the first index with fraction[j] < level (j ≥ 1):
    f* = f[j−1] + (fraction[j−1] − level) (f[j] − f[j−1]) / (fraction[j−1] − fraction[j]).

    Returns NaN when the fraction never falls below ``level`` on the grid, or is already below
    it at the first threshold (no bracket), or a bracketing value is NaN.
    """
    f = np.asarray(f, dtype=np.float64)
    fraction = np.asarray(fraction, dtype=np.float64)
    if f.shape != fraction.shape or f.ndim != 1:
        raise ValueError("crossing_threshold: f and fraction must be 1-D arrays of one length")
    if np.any(np.diff(f) <= 0):
        raise ValueError("crossing_threshold: f must be strictly increasing")
    below = np.flatnonzero(fraction < level)
    if below.size == 0 or below[0] == 0:
        return math.nan
    j = int(below[0])
    high, low = fraction[j - 1], fraction[j]
    if not (np.isfinite(high) and np.isfinite(low)):
        return math.nan
    return float(f[j - 1] + (high - level) * (f[j] - f[j - 1]) / (high - low))


def headline_values(metrics: xr.Dataset) -> dict[str, float]:
    """The headline results of one packing from its metrics (``analyze_packing`` output).

    Parameters
    ----------
    metrics : dataset with dims f (must contain 0) and k (must contain 3), variables
        mean_degree, degree_distribution, largest_cluster_fraction, triangles, box_dimension,
        and attributes n_bulk and packing_packing_fraction

    Returns
    -------
    dict over :data:`HEADLINES`: <k>(0), P(3)(0), f_half (see :func:`crossing_threshold`),
    triangles(0)/N, d_B(0), final packing fraction.
    """
    for name in ("mean_degree", "degree_distribution", "largest_cluster_fraction", "triangles",
                 "box_dimension"):  # fmt: skip
        if name not in metrics:
            raise ValueError(f"metrics lack the variable {name!r} needed for the headline results")
    for name in ("n_bulk", "packing_packing_fraction"):
        if name not in metrics.attrs:
            raise ValueError(f"metrics lack the attribute {name!r} needed for the headline results")
    f = np.asarray(metrics["f"].values, dtype=np.float64)
    if not np.any(f == 0.0):
        raise ValueError("metrics have no threshold f/<F> = 0")
    if 3 not in set(np.asarray(metrics["k"].values).tolist()):
        raise ValueError("metrics have no degree k = 3")
    at_zero = metrics.sel(f=0.0)
    order = np.argsort(f)
    n_bulk = int(metrics.attrs["n_bulk"])
    return {
        "mean_degree": float(at_zero["mean_degree"]),
        "p3": float(at_zero["degree_distribution"].sel(k=3)),
        "f_half": crossing_threshold(
            f[order], np.asarray(metrics["largest_cluster_fraction"].values)[order]
        ),
        "triangles_per_grain": float(at_zero["triangles"]) / n_bulk,
        "box_dimension": float(at_zero["box_dimension"]),
        "packing_fraction": float(metrics.attrs["packing_packing_fraction"]),
    }


def point_dataset(records: Sequence[Mapping[str, float]], seeds: Sequence[int], setting: str,
                  n: int) -> xr.Dataset:  # fmt: skip
    """Per-seed headline and cost values of one (setting, N) as a dataset along ``seed``.

    ``records`` holds, per seed, every key of :data:`HEADLINES`, :data:`COSTS` and :data:`STATUS`.
    """
    if len(records) != len(seeds) or not records:
        raise ValueError("point_dataset: expected one record per seed (at least one)")
    data = {}
    for name, (long_name, units, _) in HEADLINES.items():
        values = np.array([float(r[name]) for r in records])
        data[name] = ("seed", values, {"long_name": long_name, "units": units, "allow_nan": 1})
    for name, (long_name, units) in {**COSTS, **STATUS}.items():
        values = np.array([float(r[name]) for r in records])
        data[name] = ("seed", values, {"long_name": long_name, "units": units, "allow_nan": 1})
    ds = xr.Dataset(data, coords={"seed": np.asarray(seeds, dtype=np.int32)})
    ds.attrs = {"setting": str(setting), "N": int(n), "granet_kind": POINT_KIND}
    return ds


def run_point(
    params: Any,
    n: int,
    seeds: Sequence[int],
    thresholds: Sequence[float],
    setting: str = "",
    log: Callable[[str], None] | None = None,
) -> xr.Dataset:
    """Simulate and analyse the packings of one (setting, N) for every seed.

    For each seed: ``granet.dem.simulate_packing(params, n, seed)`` (CPU time measured around
    it with ``time.process_time``), ``granet.network.analyze_packing(packing, thresholds)``, then
    :func:`headline_values`. A protocol that stops with ``granet.dem.SimulationError`` (no jammed
    state within max_steps, a blow-up) or a packing the analysis refuses (ValueError) is
    recorded, not raised: ``jammed`` = 0, NaN headline results and steps, its wall and CPU time
    up to the error; the error goes to ``log``.

    Returns
    -------
    :func:`point_dataset` of the seeds.
    """
    from granet.dem import SimulationError
    from granet.dem.protocol import simulate_packing
    from granet.network import analyze_packing

    records = []
    for seed in seeds:
        cpu_start = time.process_time()
        wall_start = time.perf_counter()
        try:
            packing = simulate_packing(params, int(n), int(seed))
            cpu = time.process_time() - cpu_start
            metrics = analyze_packing(packing, np.asarray(thresholds, dtype=np.float64))
        except (SimulationError, ValueError) as exc:
            # no valid packing for this seed: recorded (jammed = 0) so the other seeds and
            # settings of an unattended run still count; the setting can then not be "within
            # error", and the table shows n/a
            record = dict.fromkeys(HEADLINES, math.nan)
            record.update(
                wall_seconds=time.perf_counter() - wall_start,
                cpu_seconds=time.process_time() - cpu_start,
                steps=math.nan,
                jammed=0.0,
            )
            if log is not None:
                log(f"{setting} N={n} seed={seed}: no valid packing: {type(exc).__name__}: {exc}")
            records.append(record)
            continue
        record = headline_values(metrics)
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
    return point_dataset(records, seeds, setting, n)


def write_point(ds: xr.Dataset, path: str | Path) -> Path:
    """Write one (setting, N) point atomically."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = POINT_KIND
    return write_netcdf_atomic(ds, path)


def load_point(path: str | Path) -> xr.Dataset:
    """Read a point file written by :func:`write_point` (granet.io checks: kind, NaN/Inf)."""
    from granet.io import open_checked

    return open_checked(path, POINT_KIND)


# --------------------------------------------------------------------------------------------------
# the trade dataset


def _variable(dims, values, long_name: str, units: str | None, allow_nan: bool = True):
    """An (dims, values, attrs) triple with long_name, units and allow_nan (floats only)."""
    attrs: dict[str, Any] = {"long_name": long_name}
    if units is not None:
        attrs["units"] = units
    if allow_nan and np.asarray(values).dtype.kind == "f":
        attrs["allow_nan"] = 1
    return (dims, values, attrs)


def gather(points: Sequence[xr.Dataset], design: TradeoffDesign) -> xr.Dataset:
    """Combine the (setting, N) points into the trade dataset and add its statistics.

    Parameters
    ----------
    points : one :func:`point_dataset` per (setting, N) of ``design.points()``, each with the
        design's seeds
    design : the expanded grid

    Returns
    -------
    xr.Dataset with dims (setting, N, seed): per-seed headline and cost variables (NaN where a
    setting is not run at that N), ``run(setting, N)``, ``overrides(setting)`` and the statistics
    of :func:`add_statistics`; coordinates kind, knob, value, reference along setting.
    """
    names = list(design.names)
    sizes = list(design.sizes)
    seeds = list(design.seeds)
    expected = set(design.points())
    found = {(str(p.attrs["setting"]), int(p.attrs["N"])): p for p in points}
    if set(found) != expected or len(found) != len(points):
        missing = sorted(expected - set(found))
        extra = sorted(set(found) - expected)
        raise ValueError(
            f"tradeoff gather: points do not match the design (missing {missing}, unexpected "
            f"{extra}, or a point given twice)"
        )
    shape = (len(names), len(sizes), len(seeds))
    data = {name: np.full(shape, np.nan) for name in [*HEADLINES, *COSTS, *STATUS]}
    run = np.zeros(shape[:2], dtype=np.int8)
    for (setting, n), point in found.items():
        point_seeds = [int(s) for s in point["seed"].values]
        if point_seeds != seeds:
            raise ValueError(
                f"tradeoff gather: {setting} N={n} has seeds {point_seeds}, the design {seeds}"
            )
        i, j = names.index(setting), sizes.index(n)
        run[i, j] = 1
        for name, values in data.items():
            values[i, j, :] = point[name].values
    settings = design.settings
    coords = {
        "setting": _variable("setting", np.array(names, dtype=str), "trade-study setting", None),
        "N": _variable("N", np.array(sizes, dtype=np.int32), "bulk grains", "1"),
        "seed": _variable("seed", np.array(seeds, dtype=np.int32), "simulation seed", "1"),
        "kind": _variable(
            "setting",
            np.array([s.kind for s in settings], dtype=str),
            "reference | single | combination | reduction",
            None,
        ),
        "knob": _variable(
            "setting",
            np.array([s.knob for s in settings], dtype=str),
            "the parameter varied (single settings), else the kind",
            None,
        ),
        "value": _variable(
            "setting",
            np.array([s.value for s in settings], dtype=np.float64),
            "value of the varied parameter (NaN unless single)",
            None,
            allow_nan=False,
        ),
        "reference": _variable(
            "setting",
            np.array([s.reference for s in settings], dtype=str),
            "setting the deviations are measured from",
            None,
        ),
    }
    variables = {}
    cube = ("setting", "N", "seed")
    for name, (long_name, units, _) in HEADLINES.items():
        variables[name] = _variable(cube, data[name], long_name, units)
    for name, (long_name, units) in {**COSTS, **STATUS}.items():
        variables[name] = _variable(cube, data[name], long_name, units)
    variables["run"] = _variable(
        ("setting", "N"), run, "1 where the setting is run at this N, else 0", "1"
    )
    variables["overrides"] = _variable(
        "setting",
        np.array(
            [yaml.safe_dump(dict(s.overrides), default_flow_style=True).strip() for s in settings],
            dtype=str,
        ),
        "DEM parameters that differ from the reference (YAML)",
        None,
    )
    ds = add_statistics(xr.Dataset(variables, coords=coords))
    ds.attrs = {
        "title": "Speed against accuracy of the DEM settings (trade study)",
        "sample": design.sample,
        "reference_setting": REFERENCE,
        "significance": f"|deviation| > {SIGNIFICANCE:g} sqrt(sem^2 + sem_ref^2)",
        "cluster_level": CLUSTER_LEVEL,
        "design": design_record(design),
        "granet_version": __version__,
        "git_commit": git_commit(),
    }
    return ds


def add_statistics(ds: xr.Dataset) -> xr.Dataset:
    """Seed means, SEMs, deviations from each setting's reference and their significance.

    For each headline q, over (setting, N): ``q_mean`` and ``q_sem``
    (:func:`granet.study.seed_mean_sem`), ``q_deviation`` Δ = q_mean − q_mean[reference],
    ``q_deviation_sigma`` σ_Δ = √(q_sem² + q_sem[reference]²), ``q_significant`` = 1 where
    |Δ| > 2 σ_Δ, ``q_paired_max`` = max over seeds |q − q[reference]| at the same seed (0: the
    setting reproduces its reference exactly; then Δ = 0 and nothing is significant).
    ``within_error`` = 1 where every seed jammed, no headline deviation is significant and each
    is finite or exactly reproduced. Costs c: ``c_total`` summed over seeds and ``speedup_c`` =
    c_total[reference] / c_total. Entries of (setting, N) not run are NaN (0 for the flags).
    """
    from granet.study.statistics import seed_mean_sem

    ds = ds.copy()
    names = list(ds["setting"].values)
    reference = [names.index(str(r)) for r in ds["reference"].values]
    run = ds["run"].values.astype(bool)
    # a setting with a seed that did not jam cannot be within error
    within = run & (ds["jammed"].fillna(0).min("seed").values == 1)
    dims = ("setting", "N")
    for name, (long_name, units, _) in HEADLINES.items():
        values = ds[name].values
        mean, sem = (v.values for v in seed_mean_sem(ds[name]))
        deviation = mean - mean[reference]
        sigma = np.sqrt(sem**2 + sem[reference] ** 2)
        # same seed, same value (NaN == NaN counts as equal: both undefined the same way)
        same = (values == values[reference]) | (np.isnan(values) & np.isnan(values[reference]))
        exact = np.all(same, axis=-1)
        with np.errstate(invalid="ignore"):
            significant = (np.abs(deviation) > SIGNIFICANCE * sigma) & ~exact
            difference = np.abs(values - values[reference])
        finite = np.isfinite(difference)
        paired = np.where(
            finite.any(axis=-1), np.max(np.where(finite, difference, -np.inf), axis=-1), np.nan
        )
        paired = np.where(exact, 0.0, paired)
        deviation = np.where(exact, 0.0, deviation)
        defined = exact | (np.isfinite(deviation) & np.isfinite(sigma))
        within &= ~significant & defined
        ds[f"{name}_mean"] = _variable(dims, mean, f"{long_name}, seed mean", units)
        ds[f"{name}_sem"] = _variable(
            dims, sem, f"{long_name}, standard error of the seed mean", units
        )
        ds[f"{name}_deviation"] = _variable(
            dims,
            np.where(run, deviation, np.nan),
            f"{long_name}: mean minus the reference's",
            units,
        )
        ds[f"{name}_deviation_sigma"] = _variable(
            dims, np.where(run, sigma, np.nan), f"{long_name}: sqrt(sem^2 + sem_ref^2)", units
        )
        ds[f"{name}_significant"] = _variable(
            dims,
            (significant & run).astype(np.int8),
            f"{long_name}: 1 if |deviation| > {SIGNIFICANCE:g} deviation_sigma",
            "1",
        )
        ds[f"{name}_paired_max"] = _variable(
            dims,
            np.where(run, paired, np.nan),
            f"{long_name}: largest difference from the reference at the same seed",
            units,
        )
    ds["within_error"] = _variable(
        dims, within.astype(np.int8), "1 if no headline deviation is significant", "1"
    )
    for name, (long_name, units) in COSTS.items():
        total = ds[name].sum("seed", min_count=1).values
        ds[f"{name}_total"] = _variable(dims, total, f"{long_name}, summed over seeds", units)
        ds[f"speedup_{name}"] = _variable(
            dims,
            total[reference] / total,
            f"speed-up: {name} of the reference / of the setting (summed over seeds)",
            "1",
        )
    return ds


def write_tradeoff(ds: xr.Dataset, path: str | Path) -> Path:
    """Write the trade dataset atomically (no Inf; NaN only where allowed)."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = TRADEOFF_KIND
    for name in ds.coords:
        if ds[name].dtype.kind in "iuf" and name != "value":
            ds[name].encoding["_FillValue"] = None
    return write_netcdf_atomic(ds, path)


def load_tradeoff(path: str | Path) -> xr.Dataset:
    """Read results/tradeoff.nc (granet.io checks: kind, no Inf, NaN only where allowed)."""
    from granet.io import open_checked

    return open_checked(path, TRADEOFF_KIND)


# --------------------------------------------------------------------------------------------------
# choosing the presets


def _speedup(ds: xr.Dataset, name: str, cost: str = "cpu_seconds") -> float:
    """Σ_N total[reference] / Σ_N total over the sizes the setting is run at."""
    i = list(ds["setting"].values).index(name)
    ref = list(ds["setting"].values).index(str(ds["reference"].values[i]))
    run = ds["run"].values[i].astype(bool)
    total = ds[f"{cost}_total"].values
    return float(np.sum(total[ref][run]) / np.sum(total[i][run]))


def knob_candidates(ds: xr.Dataset, cost: str = "steps") -> dict[str, dict[str, Any]]:
    """Per varied knob, the fastest single setting within seed error at every N it is run at.

    Returns
    -------
    knob -> {"setting", "value", "speedup"} (only knobs with a candidate faster than the
    reference, i.e. speed-up > 1).
    """
    out: dict[str, dict[str, Any]] = {}
    for i, name in enumerate(ds["setting"].values):
        if ds["kind"].values[i] != "single":
            continue
        run = ds["run"].values[i].astype(bool)
        if not np.all(ds["within_error"].values[i][run] == 1):
            continue
        speedup = _speedup(ds, str(name), cost)
        knob = str(ds["knob"].values[i])
        if speedup > 1.0 and speedup > out.get(knob, {}).get("speedup", 1.0):
            out[knob] = {"setting": str(name), "value": float(ds["value"].values[i]),
                         "speedup": speedup}  # fmt: skip
    return out


def choose_fast(ds: xr.Dataset, cost: str = "steps") -> dict[str, Any] | None:
    """The ``fast`` preset: the cheapest setting within seed error of ``paper`` at every size.

    Candidates are the settings of kind ``combination`` or ``single`` whose reference is
    ``paper`` and that are run at every size of the dataset, each verified as a whole (a
    combination is run, not inferred from its single-knob parts). The cost ranks them by
    Σ_N cost[paper] / Σ_N cost[setting]; steps by default, because on a shared machine the
    CPU and wall times of jobs run at different moments carry the load of the moment, while the
    cost of a step is the same for every setting that keeps the contact law and the skin.

    Returns
    -------
    {"setting", "overrides" (dict), "speedup" (by ``cost``), "speedup_steps", "speedup_cpu",
    "speedup_wall"} or None when no setting qualifies.
    """
    best = None
    for i, name in enumerate(ds["setting"].values):
        if ds["kind"].values[i] not in ("single", "combination"):
            continue
        if ds["reference"].values[i] != REFERENCE:
            continue
        if not np.all(ds["run"].values[i] == 1) or not np.all(ds["within_error"].values[i] == 1):
            continue
        speedup = _speedup(ds, str(name), cost)
        if speedup > 1.0 and (best is None or speedup > best["speedup"]):
            best = {
                "setting": str(name),
                "overrides": yaml.safe_load(str(ds["overrides"].values[i])),
                "speedup": speedup,
                "speedup_steps": _speedup(ds, str(name), "steps"),
                "speedup_cpu": _speedup(ds, str(name), "cpu_seconds"),
                "speedup_wall": _speedup(ds, str(name), "wall_seconds"),
            }
    return best


# --------------------------------------------------------------------------------------------------
# figure and table


def _per_packing(ds: xr.Dataset, cost: str) -> np.ndarray:
    """Seed mean of a cost per packing, (setting, N)."""
    return ds[f"{cost}_total"].values / ds[cost].notnull().sum("seed").values.clip(min=1)


def plot_tradeoff(
    ds: xr.Dataset, paths: Sequence[str | Path], cost: str = "wall_seconds", dpi: int = 150
):
    """Wall time per packing against the deviation of each headline result (one panel each).

    One point per (setting, N) except the ``reduction`` settings (a change of scene or a check
    against its own reference, reported by :func:`reduction_summary`); x error bars ±σ_Δ =
    √(SEM² + SEM_ref²), the grey band the ±2 SEM of the reference (deviations inside it are
    noise-sized); filled markers are significant deviations (|Δ| > 2 σ_Δ). Colours: the varied
    knob; markers: N.

    Parameters
    ----------
    ds : the trade dataset (:func:`gather`)
    paths : files to write (the format from the suffix, e.g. .png and .pdf)
    cost : the cost on the y axis (wall_seconds, cpu_seconds or steps)
    dpi : resolution of raster formats
    """
    from matplotlib import colormaps
    from matplotlib.lines import Line2D

    from granet.figures import new_figure, save_figure

    ds = ds.isel(setting=np.flatnonzero(ds["kind"].values != "reduction"))
    knobs = list(dict.fromkeys(str(k) for k in ds["knob"].values))
    colours = {knob: colormaps["tab10"](i % 10) for i, knob in enumerate(knobs)}
    markers = ["o", "s", "^", "D"]
    y = _per_packing(ds, cost)
    ref_index = list(ds["setting"].values).index(REFERENCE)
    fig = new_figure(13, 7.5)
    axes = fig.subplots(2, 3)
    for ax, (name, (_, units, label)) in zip(axes.flat, HEADLINES.items(), strict=True):
        deviation = ds[f"{name}_deviation"].values
        sigma = ds[f"{name}_deviation_sigma"].values
        significant = ds[f"{name}_significant"].values.astype(bool)
        for j in range(ds.sizes["N"]):
            band = 2.0 * float(ds[f"{name}_sem"].values[ref_index, j])
            if np.isfinite(band) and j == 0:
                ax.axvspan(-band, band, color="0.9", zorder=0)
            for i, setting in enumerate(ds["setting"].values):
                if not ds["run"].values[i, j]:
                    continue
                colour = colours[str(ds["knob"].values[i])]
                ax.errorbar(
                    deviation[i, j], y[i, j],
                    xerr=sigma[i, j] if np.isfinite(sigma[i, j]) else None,
                    fmt=markers[j % len(markers)], color=colour, ms=5, capsize=2, lw=0.8,
                    mfc=colour if significant[i, j] else "white",
                )  # fmt: skip
                if j == 0 or ds["kind"].values[i] != "single":
                    ax.annotate(
                        str(setting).replace(f"{ds['knob'].values[i]}-", ""),
                        (deviation[i, j], y[i, j]), fontsize=5.5, xytext=(3, 2),
                        textcoords="offset points", color=colour,
                    )  # fmt: skip
        ax.axvline(0.0, color="0.5", lw=0.6)
        ax.set_yscale("log")
        ax.set_xlabel(f"Δ {label} from the reference" + ("" if units == "1" else f" [{units}]"))
        ax.set_ylabel({"wall_seconds": "wall time per packing [s]",
                       "cpu_seconds": "CPU time per packing [s]",
                       "steps": "steps per packing"}.get(cost, cost))  # fmt: skip
    handles = [Line2D([], [], color=colours[k], marker="o", ls="", label=k) for k in knobs]
    handles += [
        Line2D([], [], color="k", marker=markers[j % len(markers)], ls="", mfc="white",
                   label=f"N = {n}")
        for j, n in enumerate(ds["N"].values)
    ]  # fmt: skip
    fig.legend(handles=handles, loc="outside right center", fontsize=8, frameon=False)
    fig.suptitle(
        f"Sample {ds.attrs.get('sample', '')}: cost against accuracy of the DEM settings "
        "(filled: |Δ| > 2σ; grey: ±2 SEM of the reference, smallest N)",
        fontsize=10,
    )
    for path in paths:
        save_figure(fig, Path(path), dpi)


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
    wall = _per_packing(ds, "wall_seconds")
    cpu = _per_packing(ds, "cpu_seconds")
    steps = _per_packing(ds, "steps")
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
        f"×{c['speedup']:.2f} fewer steps, CPU time ×{_speedup(ds, c['setting']):.2f})"
        for knob, c in candidates.items()
    )


def _reference_time_step_limit(reference: Mapping[str, Any]) -> float:
    """The engine's largest accepted time step for the reference parameters [τ]."""
    from granet.dem import SimulationParameters

    return _time_step_limit(SimulationParameters(**reference))


def render_document(ds: xr.Dataset, timing: str | None = None) -> str:
    """docs/tradeoff.md: method, the trade table, the reductions, the knob candidates and the
    ``fast`` preset, all from the trade dataset ``ds`` (so the text always matches the data);
    ``timing``, when given, is the output of workflow/scripts/tradeoff_timing.py (a same-moment
    timing of paper against fast), shown verbatim."""
    seeds = int(ds.sizes["seed"])
    sizes = ", ".join(str(int(n)) for n in ds["N"].values)
    reference = yaml.safe_load(ds.attrs["design"])["reference_parameters"]
    paper = ", ".join(
        f"{k} = {_format_value(reference[k])}"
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
`config/tradeoff.yaml`, logic in `granet.tradeoff`). Outputs: `results/tradeoff.nc`,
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

![trade](../results/figures/tradeoff.png)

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


# --------------------------------------------------------------------------------------------------
# workflow helpers (workflow/rules/tradeoff.smk)


def read_grid(path: str | Path) -> dict[str, Any] | None:
    """The parsed grid file (config/tradeoff.yaml), or None when there is no such file."""
    path = Path(path)
    if not path.is_file():
        return None
    with open(path) as handle:
        grid = yaml.safe_load(handle)
    return {} if grid is None else grid


def workflow_design(grid: Mapping[str, Any], study_config: Mapping[str, Any]) -> TradeoffDesign:
    """The design of a grid whose reference is the paper's settings of the study config.

    The reference is ``granet.study.simulation_parameters`` of the grid's sample under the study
    config with ``preset: paper``, whatever preset the study itself uses. Study-config errors are
    re-raised as :class:`TradeoffConfigError`.
    """
    from granet.study.config import StudyConfigError, parameter_record, simulation_parameters

    try:
        paper = simulation_parameters(dict(study_config, preset=REFERENCE), grid.get("sample", "A"))
    except StudyConfigError as exc:
        raise TradeoffConfigError(f"reference (preset paper of the study config): {exc}") from exc
    return expand_grid(grid, parameter_record(paper))


def require_design(design: TradeoffDesign | None, path: str | Path) -> TradeoffDesign:
    """``design``, or FileNotFoundError naming the missing grid file (when a trade-study target
    is asked for without one)."""
    if design is None:
        raise FileNotFoundError(
            f"the trade study needs its grid file {path} (not found; see docs/tradeoff.md)"
        )
    return design
