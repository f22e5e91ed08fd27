"""The trade study's grid: config/tradeoff.yaml expanded into settings around the paper's.

Settings (:func:`expand_grid`):

* ``vary``: one-at-a-time variation; each value of each knob is one setting ``<knob>-<value>``.
  Varying ``normal_stiffness`` also scales both damping coefficients by s = √(k_n / k_n,ref)
  (``scale_damping_with_stiffness``, default true) and divides the time step by s
  (``scale_time_step_with_stiffness``, default true): see :func:`stiffness_overrides`.
* ``settings``: named settings (combinations of knobs, the engine's reductions), each with its
  own reference (``paper`` unless told otherwise: a reduction is compared with the same scene
  without the reduction, and must agree to round-off).
"""

from __future__ import annotations

import dataclasses
import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from granet.dem import ContactLaw, SimulationParameters, stability_limit
from granet.dem.state import disc_mass
from granet.study.config import (
    StudyConfigError,
    check_top_level_keys,
    parameter_record,
    simulation_parameters,
)
from granet.study.sweep import Sweep, SweepSetting, setting_name
from granet.thresholds import ThresholdError, parse_thresholds

__all__ = [
    "CONFIG_KEYS",
    "REFERENCE",
    "TradeoffConfigError",
    "TradeoffDesign",
    "TradeoffSetting",
    "design_record",
    "expand_grid",
    "read_grid",
    "require_design",
    "stiffness_overrides",
    "time_step_limit",
    "workflow_design",
]

#: the reference setting: the paper's parameters (preset paper of config.yaml)
REFERENCE = "paper"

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

#: the keys of a named setting
SETTING_KEYS = ("overrides", "kind", "reference", "sizes")


class TradeoffConfigError(ValueError):
    """The trade-study config holds a value of the wrong form; the message names the key."""


@dataclasses.dataclass(frozen=True, kw_only=True)
class TradeoffSetting(SweepSetting):
    """One setting of the trade study (a :class:`granet.study.sweep.SweepSetting`).

    Attributes (besides name, overrides, sizes, reference)
    ----------
    kind : ``reference``, ``single`` (one knob varied), ``combination`` or ``reduction``
    knob : the varied parameter for ``single``, else the kind
    value : the varied value for ``single`` (NaN otherwise)
    """

    kind: str
    knob: str
    value: float


@dataclasses.dataclass(frozen=True, kw_only=True)
class TradeoffDesign(Sweep):
    """The expanded trade study: a :class:`granet.study.sweep.Sweep` whose base is the reference,
    with the sample and the threshold grid every packing is analysed on."""

    sample: str
    thresholds: tuple[float, ...]

    @property
    def reference_parameters(self) -> dict[str, Any]:
        """The parameter record (plain dict) of the reference ``paper``."""
        return self.base_parameters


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


def time_step_limit(params: SimulationParameters) -> float:
    """The engine's largest accepted time step for ``params`` (its smallest, lightest disc) [τ]:
    ``granet.dem.stability_limit`` of the contact law for a disc of diameter d_small / 2."""
    smallest = disc_mass(np.array([0.5 * params.diameter_small]), params.diameter_large)
    return stability_limit(ContactLaw.from_parameters(params), smallest, params.stability_fraction)


@dataclasses.dataclass(frozen=True)
class _Rules:
    """What every setting of one grid shares: the reference record, the DEM parameter names,
    the k_n scaling switches and the grid's sizes."""

    reference: dict[str, Any]
    known: frozenset[str]
    scale_damping: bool
    scale_time_step: bool
    sizes: tuple[int, ...]

    def resolve(self, overrides: Mapping[str, Any]) -> dict[str, Any]:
        """Overrides with the k_n scaling rules applied (explicit values in ``overrides`` win)."""
        resolved = dict(overrides)
        if "normal_stiffness" in overrides:
            scaled = stiffness_overrides(
                overrides["normal_stiffness"],
                self.reference,
                self.scale_damping,
                self.scale_time_step,
            )
            for key, value in scaled.items():
                resolved.setdefault(key, value)
        return resolved

    def require_known(self, knob: Any, key: str) -> None:
        """Refuse a knob that is not a DEM parameter."""
        if knob not in self.known:
            raise TradeoffConfigError(
                f"{key}: unknown DEM parameter {knob!r} (known: {', '.join(sorted(self.known))})"
            )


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


def _thresholds(spec: Any) -> tuple[float, ...]:
    """The grid's thresholds (the study's ranges/values form), which must contain f/<F> = 0."""
    if not isinstance(spec, Mapping):
        raise TradeoffConfigError(
            "thresholds: expected a mapping {ranges: [{start, stop, step}, ...], values: [...]}"
        )
    try:
        values = parse_thresholds(spec)
    except ThresholdError as exc:
        raise TradeoffConfigError(str(exc)) from exc
    if values[0] != 0:
        raise TradeoffConfigError(
            "thresholds: must contain f/<F> = 0 (the headline results are taken there)"
        )
    return tuple(float(v) for v in values)


def _check_parameters(name: str, record: dict[str, Any], key: str) -> SimulationParameters:
    """Build the setting's parameters and refuse an unstable time step before any job runs."""
    try:
        params = SimulationParameters(**record)
    except (TypeError, ValueError) as exc:
        raise TradeoffConfigError(f"{key} (setting {name!r}): {exc}") from exc
    limit = time_step_limit(params)
    if params.time_step > limit:
        raise TradeoffConfigError(
            f"{key} (setting {name!r}): time_step {params.time_step:g} is above the stability "
            f"limit {limit:.4g} of k_n = {params.normal_stiffness:g} (stability_fraction "
            f"{params.stability_fraction:g} x 2/omega_max); use time_step <= {limit:.4g}"
        )
    return params


def _single_setting(knob: str, value: Any, key: str, rules: _Rules, sizes) -> TradeoffSetting:
    """The one-knob setting ``<knob>-<value>`` (checked; the k_n scaling rules applied)."""
    reference = rules.reference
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
    overrides = rules.resolve({knob: value})
    name = setting_name({knob: value})
    _check_parameters(name, dict(reference, **overrides), key)
    numeric = (
        float(value) if isinstance(value, int | float) and not isinstance(value, bool) else math.nan
    )
    return TradeoffSetting(
        name=name,
        kind="single",
        knob=knob,
        value=numeric,
        overrides=overrides,
        reference=REFERENCE,
        sizes=sizes,
    )


def _vary_groups(knob: str, spec: Any) -> list[tuple[str, Mapping[str, Any], str]]:
    """The value groups of ``vary.<knob>``: a list of values, {values, sizes}, or a list of such
    groups (values at other sizes), as (key of the group, the group, key prefix of its values)."""
    key = f"vary.{knob}"
    if isinstance(spec, Mapping):
        groups = [(key, spec, f"{key}.values")]
    elif isinstance(spec, list) and spec and all(isinstance(g, Mapping) for g in spec):
        groups = [(f"{key}[{i}]", g, f"{key}[{i}].values") for i, g in enumerate(spec)]
    else:
        groups = [(key, {"values": spec}, key)]
    for group_key, group, _ in groups:
        if sorted(set(group) - {"values", "sizes"}) or "values" not in group:
            raise TradeoffConfigError(
                f"{group_key}: expected a list of values, {{values: [...], sizes: [...]}} or "
                "a list of those"
            )
    return groups


def _vary_settings(vary: Any, rules: _Rules) -> list[TradeoffSetting]:
    """The one-at-a-time settings of ``vary`` (knob -> values), in config order."""
    vary = vary or {}
    if not isinstance(vary, Mapping):
        raise TradeoffConfigError("vary: expected a mapping knob -> list of values")
    settings = []
    for knob, spec in vary.items():
        rules.require_known(knob, f"vary.{knob}")
        for group_key, group, values_key in _vary_groups(knob, spec):
            knob_sizes = rules.sizes
            if "sizes" in group:
                knob_sizes = _sizes(group["sizes"], f"{group_key}.sizes", rules.sizes)
            values = group["values"]
            if not isinstance(values, list) or not values:
                raise TradeoffConfigError(f"{values_key}: expected a non-empty list of values")
            for index, value in enumerate(values):
                settings.append(
                    _single_setting(knob, value, f"{values_key}[{index}]", rules, knob_sizes)
                )
    return settings


def _named_setting(name: Any, spec: Any, rules: _Rules) -> TradeoffSetting:
    """The setting ``settings.<name>`` (a combination of knobs or a reduction)."""
    key = f"settings.{name}"
    if not isinstance(name, str) or not name.replace("_", "").replace("-", "").isalnum():
        raise TradeoffConfigError(f"{key}: a name of letters, digits, '_' and '-' expected")
    if not isinstance(spec, Mapping):
        raise TradeoffConfigError(f"{key}: expected a mapping {{overrides: {{...}}, ...}}")
    extra = sorted(set(spec) - set(SETTING_KEYS))
    if extra:
        raise TradeoffConfigError(
            f"{key}: unknown key(s) {', '.join(extra)} (expected overrides, kind, reference, sizes)"
        )
    overrides = spec.get("overrides") or {}
    if not isinstance(overrides, Mapping) or not overrides:
        raise TradeoffConfigError(f"{key}.overrides: expected a non-empty mapping")
    for knob in overrides:
        rules.require_known(knob, f"{key}.overrides")
    kind = spec.get("kind", "combination")
    if kind not in ("combination", "reduction"):
        raise TradeoffConfigError(f"{key}.kind: expected combination or reduction, got {kind!r}")
    sizes = _sizes(spec["sizes"], f"{key}.sizes", rules.sizes) if "sizes" in spec else rules.sizes
    resolved = rules.resolve(
        {k: float(v) if isinstance(v, str) else v for k, v in overrides.items()}
    )
    _check_parameters(name, dict(rules.reference, **resolved), key)
    return TradeoffSetting(
        name=name,
        kind=kind,
        knob=kind,
        value=math.nan,
        overrides=resolved,
        reference=str(spec.get("reference", REFERENCE)),
        sizes=sizes,
    )


def _named_settings(named: Any, rules: _Rules) -> list[TradeoffSetting]:
    """The settings of ``settings`` (name -> {overrides, kind, reference, sizes})."""
    named = named or {}
    if not isinstance(named, Mapping):
        raise TradeoffConfigError("settings: expected a mapping name -> {overrides: {...}}")
    return [_named_setting(name, spec, rules) for name, spec in named.items()]


def _check_references(settings: list[TradeoffSetting]) -> None:
    """Names are unique; each reference exists and is run at every size of its setting."""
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


def _rules(config: Mapping[str, Any], reference: dict[str, Any], sizes) -> _Rules:
    """The shared rules of a grid, after checking its two scaling switches."""
    switches = {}
    for key in ("scale_damping_with_stiffness", "scale_time_step_with_stiffness"):
        value = config.get(key, True)
        if not isinstance(value, bool):
            raise TradeoffConfigError(f"{key}: expected true or false, got {value!r}")
        switches[key] = value
    return _Rules(
        reference=reference,
        known=frozenset(f.name for f in dataclasses.fields(SimulationParameters)),
        scale_damping=switches["scale_damping_with_stiffness"],
        scale_time_step=switches["scale_time_step_with_stiffness"],
        sizes=sizes,
    )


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
        e.g. ``granet.study.config.simulation_parameters(config.yaml with preset paper, sample)``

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
    check_top_level_keys(config, CONFIG_KEYS, "tradeoff config", TradeoffConfigError)
    sample = config.get("sample", "A")
    if not isinstance(sample, str) or not sample:
        raise TradeoffConfigError(f"sample: expected a sample name such as A, got {sample!r}")
    sizes = _sizes(config.get("sizes"), "sizes", None)
    seeds = _seeds(config.get("seeds", 5))
    thresholds = _thresholds(config.get("thresholds", {}))
    reference = parameter_record(reference_parameters)
    rules = _rules(config, reference, sizes)
    settings = [
        TradeoffSetting(
            name=REFERENCE,
            kind="reference",
            knob="reference",
            value=math.nan,
            overrides={},
            reference=REFERENCE,
            sizes=sizes,
        )
    ]
    _check_parameters(REFERENCE, reference, "reference")
    settings += _vary_settings(config.get("vary"), rules)
    settings += _named_settings(config.get("settings"), rules)
    _check_references(settings)
    return TradeoffDesign(
        sample=sample,
        sizes=sizes,
        seeds=seeds,
        thresholds=thresholds,
        base_parameters=reference,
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

    The reference is ``granet.study.config.simulation_parameters`` of the grid's sample under the
    study config with ``preset: paper``, whatever preset the study itself uses. Study-config
    errors are re-raised as :class:`TradeoffConfigError`.
    """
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
            f"the trade study needs its grid file {path} (not found; see results/tradeoff.md)"
        )
    return design
