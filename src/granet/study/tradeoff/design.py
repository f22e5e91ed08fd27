"""The trade study's design: its grid, config/tradeoff.yaml, expanded into settings over the
study's cases.

A *case* is a (sample, N) of the study; a *setting* a set of DEM parameters applied to the study
config the way a preset is (``dem:`` ← the setting ← the sample's own overrides, as
:func:`granet.study.config.simulation_parameters` resolves a preset), so that what the study
verifies is exactly what a preset would run. Settings (:func:`expand_grid`):

* ``paper``: the paper's settings (preset ``paper`` of the study config), always run;
* ``settings``: named settings, each ``{overrides, preset, kind, reference, cases, sizes,
  seeds}``: an
  *accurate* reference (e.g. a smaller time step and a tighter relaxation tolerance than the
  paper's), a preset of the study config (``preset: fast``: its overrides and its per-sample
  overrides, read from config.yaml), a preset with extra overrides on some cases (a candidate
  per-sample fix), combinations of knobs, a finer setting than the reference that measures the
  reference's own error (``kind: convergence``) and the engine's reductions; ``seeds`` (a count
  n: the grid's first n, or a list of the grid's seeds) runs a setting at fewer seeds than the
  grid, e.g. a reference that is not itself a candidate (its seed error enters every bias as
  SEM_ref, so halving its seeds widens the intervals by √(1/20 + 1/10) / √(2/20) ≈ 1.22 at 20
  candidate seeds, for half its cost);
* ``vary``: one-at-a-time variation around ``paper``; each value of each knob is one setting
  ``<knob>-<value>``. Varying ``normal_stiffness`` also scales both damping coefficients by
  s = √(k_n / k_n,ref) (``scale_damping_with_stiffness``, default true) and divides the time step
  by s (``scale_time_step_with_stiffness``, default true): see :func:`stiffness_overrides`.

Every setting is compared with the grid's ``reference`` (a named setting, default ``paper``)
unless it names its own. The grid of granet 0.1 (``sample: A``, ``sizes: [...]``, compared with
``paper``) is read as the cases of that one sample.
"""

from __future__ import annotations

import copy
import dataclasses
import math
import re
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from granet.dem import SimulationParameters
from granet.dem.placement import protocol_time_step_limit
from granet.study.config import (
    StudyConfigError,
    check_top_level_keys,
    coerce_config_parameters,
    parameter_record,
    plain_config,
    read_preset,
    read_study_file,
    require_mapping,
    simulation_parameters,
)
from granet.study.sweep import CaseSetting, CaseSweep, case_label, setting_name
from granet.thresholds import ThresholdError, parse_thresholds

__all__ = [
    "CONFIG_KEYS",
    "CONTRACT_DEFAULTS",
    "PAPER",
    "REQUIRED_THRESHOLDS",
    "STUDY_KEYS",
    "TradeoffConfigError",
    "TradeoffDesign",
    "TradeoffSetting",
    "design_record",
    "expand_grid",
    "read_grid",
    "require_design",
    "stiffness_overrides",
    "study_parts",
    "time_step_limit",
    "workflow_design",
]

#: the paper's settings (preset paper of the study config), run in every grid
PAPER = "paper"

CONFIG_KEYS = (
    "cases",
    "sample",
    "sizes",
    "seeds",
    "thresholds",
    "reference",
    "contract",
    "scale_damping_with_stiffness",
    "scale_time_step_with_stiffness",
    "vary",
    "settings",
)

#: the keys of a named setting
SETTING_KEYS = ("overrides", "preset", "kind", "reference", "cases", "sizes", "seeds")

#: the kinds a named setting may state (the others are derived: reference, paper, preset, fix)
NAMED_KINDS = ("combination", "convergence", "reduction")

#: the contract every setting is judged by (granet.study.tradeoff.gather), unless the grid says
CONTRACT_DEFAULTS = {"tolerance": 0.25, "confidence": 0.95}

#: thresholds f/<F> the headline results are taken at (granet.study.tradeoff.measure)
REQUIRED_THRESHOLDS = (0.0, 0.5, 1.0)

#: the blocks of the study config a trade design depends on
STUDY_KEYS = ("dem", "samples", "presets")

#: the name under which a setting's overrides are resolved as a preset of the study config
_AS_PRESET = "tradeoff-setting"


class TradeoffConfigError(ValueError):
    """The trade-study config holds a value of the wrong form; the message names the key."""


@dataclasses.dataclass(frozen=True, kw_only=True)
class TradeoffSetting(CaseSetting):
    """One setting of the trade study (a :class:`granet.study.sweep.CaseSetting`).

    Attributes (besides name, overrides, cases, reference)
    ----------
    kind : ``reference`` (the grid's reference), ``paper``, ``preset`` (a preset of the study
        config as it stands), ``fix`` (a preset with extra overrides), ``single`` (one knob
        varied around paper), ``combination``, ``convergence`` (finer than the reference: its own
        error) or ``reduction``
    knob : the varied parameter for ``single``, else the kind
    value : the varied value for ``single`` (NaN otherwise)
    preset : the preset of the study config the setting starts from (``paper`` unless told)
    """

    kind: str
    knob: str
    value: float
    preset: str


@dataclasses.dataclass(frozen=True, kw_only=True)
class TradeoffDesign(CaseSweep[TradeoffSetting]):
    """The expanded trade study: a :class:`granet.study.sweep.CaseSweep` whose first setting is
    the reference, with the threshold grid every packing is analysed on and the contract.

    Attributes (besides cases, seeds, settings, records)
    ----------
    thresholds : the f/<F> grid (contains 0, 0.5 and 1)
    reference : the name of the grid's reference setting
    contract : {"tolerance": bound on |bias| in seed SDs, "confidence": family-wise level}
    presets : preset name -> {"overrides", "samples"}: the study config's presets the settings
        start from, as they were read
    """

    thresholds: tuple[float, ...]
    reference: str
    contract: dict[str, float]
    presets: dict[str, dict[str, Any]]

    def paper_record(self, sample: str) -> dict[str, Any]:
        """The parameter record of ``paper`` on ``sample``."""
        return self.parameter_record(PAPER, sample)

    def changes(self, name: str, sample: str) -> dict[str, Any]:
        """The parameters in which setting ``name`` differs from ``paper`` on ``sample``."""
        record, paper = self.parameter_record(name, sample), self.paper_record(sample)
        return {key: value for key, value in record.items() if paper.get(key) != value}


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
    """The engine's largest accepted time step for ``params`` at every N [τ]
    (:func:`granet.dem.placement.protocol_time_step_limit`)."""
    return protocol_time_step_limit(params)


def study_parts(study_config: Mapping[str, Any]) -> dict[str, Any]:
    """The blocks of the study config a trade design depends on (:data:`STUDY_KEYS`), each
    preset's contract left out (the trade study measures it; pasting it into config.yaml must
    not make the design look changed)."""
    parts = {key: study_config[key] for key in STUDY_KEYS if key in study_config}
    if isinstance(parts.get("presets"), Mapping):
        parts["presets"] = {
            name: (
                {k: v for k, v in preset.items() if k != "contract"}
                if isinstance(preset, Mapping) and "contract" in preset
                else preset
            )
            for name, preset in parts["presets"].items()
        }
    return parts


@dataclasses.dataclass(frozen=True)
class _Rules:
    """What every setting of one grid shares: the study config, the cases, the seeds, the DEM
    parameter names, the k_n scaling switches and the paper's record (of the first sample)."""

    study: Mapping[str, Any]
    cases: tuple[tuple[str, int], ...]
    seeds: tuple[int, ...]
    known: frozenset[str]
    scale_damping: bool
    scale_time_step: bool
    paper: dict[str, Any]

    def resolve(self, overrides: Mapping[str, Any]) -> dict[str, Any]:
        """Overrides with the k_n scaling rules applied (explicit values in ``overrides`` win)."""
        resolved = dict(overrides)
        if "normal_stiffness" in overrides:
            scaled = stiffness_overrides(
                overrides["normal_stiffness"], self.paper, self.scale_damping, self.scale_time_step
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

    def records(
        self, name: str, preset: str, overrides: Mapping[str, Any], cases, key: str
    ) -> dict[str, dict[str, Any]]:
        """sample -> the parameter record of a setting that applies ``overrides`` on top of the
        study's preset ``preset``, resolved as the study resolves a preset; checked (a knob the
        sample sets itself, parameters the engine refuses, an unstable time step)."""
        try:
            chosen = read_preset(self.study, preset)
        except StudyConfigError as exc:
            raise TradeoffConfigError(f"{key}.preset: {exc}") from exc
        samples = require_mapping(self.study, "samples")
        records = {}
        for sample in dict.fromkeys(s for s, _ in cases):
            own = set(samples.get(sample) or {})
            shadowed = sorted(own & set(overrides))
            if shadowed:
                raise TradeoffConfigError(
                    f"{key} (setting {name!r}): sample {sample} sets {', '.join(shadowed)} itself "
                    f"(samples.{sample} of the study config), so the setting would not apply "
                    "there; leave that sample out of its cases"
                )
            as_preset = {**chosen.sample_overrides(sample), **overrides}
            study = dict(self.study, preset=_AS_PRESET)
            study["presets"] = {**require_mapping(self.study, "presets"), _AS_PRESET: as_preset}
            try:
                params = simulation_parameters(study, sample)
            except StudyConfigError as exc:
                raise TradeoffConfigError(f"{key} (setting {name!r}): {exc}") from exc
            _check_stable(name, params, key)
            records[sample] = parameter_record(params)
        return records


def _check_stable(name: str, params: SimulationParameters, key: str) -> None:
    """Refuse an unstable time step before any job runs."""
    limit = time_step_limit(params)
    if params.time_step > limit:
        raise TradeoffConfigError(
            f"{key} (setting {name!r}): time_step {params.time_step:g} is above the stability "
            f"limit {limit:.4g} of k_n = {params.normal_stiffness:g} (stability_fraction "
            f"{params.stability_fraction:g} x 2/omega_max); use time_step <= {limit:.4g}"
        )


def _size_list(value: Any, key: str) -> list[int]:
    if not isinstance(value, list) or not value:
        raise TradeoffConfigError(f"{key}: expected a non-empty list of integers N >= 1")
    sizes = []
    for index, n in enumerate(value):
        if isinstance(n, bool) or not isinstance(n, int) or n < 1:
            raise TradeoffConfigError(f"{key}[{index}]: expected an integer N >= 1, got {n!r}")
        sizes.append(n)
    if len(set(sizes)) != len(sizes):
        raise TradeoffConfigError(f"{key}: repeated N in {value!r}")
    return sorted(sizes)


def _grid_cases(config: Mapping[str, Any], study: Mapping[str, Any]) -> tuple:
    """The grid's cases: ``cases`` (sample -> sizes) or, in the form of granet 0.1, ``sample``
    and ``sizes``; each sample must be defined in the study config."""
    if "cases" in config and ("sample" in config or "sizes" in config):
        raise TradeoffConfigError("cases: give either cases or sample and sizes, not both")
    if "cases" in config:
        spec = config["cases"]
        if not isinstance(spec, Mapping) or not spec:
            raise TradeoffConfigError(
                "cases: expected a mapping sample -> list of N, e.g. {A: [512]}"
            )
    else:
        sample = config.get("sample", "A")
        if not isinstance(sample, str) or not sample:
            raise TradeoffConfigError(f"sample: expected a sample name such as A, got {sample!r}")
        if "sizes" not in config:
            raise TradeoffConfigError("cases: expected a mapping sample -> list of N")
        spec = {sample: config["sizes"]}
    samples = require_mapping(study, "samples")
    cases = []
    for sample, sizes in spec.items():
        key = f"cases.{sample}" if "cases" in config else "sizes"
        if sample not in samples:
            raise TradeoffConfigError(
                f"{key}: unknown sample {sample!r} (the study config defines "
                f"{', '.join(map(str, samples))})"
            )
        cases += [(str(sample), n) for n in _size_list(sizes, key)]
    return tuple(cases)


def _setting_cases(spec: Mapping[str, Any], key: str, rules: _Rules) -> tuple:
    """The cases of a setting: all the grid's, or those of ``cases`` (sample -> sizes) and/or
    those with N in ``sizes``, in the grid's case order."""
    cases = rules.cases
    if "cases" in spec:
        chosen = spec["cases"]
        if not isinstance(chosen, Mapping) or not chosen:
            raise TradeoffConfigError(f"{key}.cases: expected a mapping sample -> list of N")
        wanted = set()
        for sample, sizes in chosen.items():
            for n in _size_list(sizes, f"{key}.cases.{sample}"):
                if (sample, n) not in cases:
                    raise TradeoffConfigError(
                        f"{key}.cases.{sample}: {case_label(sample, n)} is not one of the grid's "
                        f"cases ({', '.join(case_label(*c) for c in cases)})"
                    )
                wanted.add((sample, n))
        cases = tuple(c for c in cases if c in wanted)
    if "sizes" in spec:
        sizes = _size_list(spec["sizes"], f"{key}.sizes")
        grid_sizes = sorted({n for _, n in rules.cases})
        for index, n in enumerate(sizes):
            if n not in grid_sizes:
                raise TradeoffConfigError(
                    f"{key}.sizes[{index}]: N = {n} is not one of the grid's sizes {grid_sizes}"
                )
        cases = tuple(c for c in cases if c[1] in sizes)
        if not cases:
            raise TradeoffConfigError(f"{key}: no case of the grid has N in {sizes}")
    return cases


def _setting_seeds(value: Any, key: str, grid_seeds: tuple[int, ...]) -> tuple[int, ...]:
    """The seeds of a named setting (``settings.<name>.seeds``): a count n (the grid's first n
    seeds) or a list of the grid's seeds, at least two (a standard error needs two)."""
    if isinstance(value, list):
        seeds = _seeds(value, key)
        outside = [seed for seed in seeds if seed not in grid_seeds]
        if outside:
            raise TradeoffConfigError(
                f"{key}: seeds {outside} are not among the grid's seeds (a setting runs a subset "
                "of them, so that every setting's seed i is the same packing's initial placement)"
            )
        return seeds
    if isinstance(value, bool) or not isinstance(value, int) or not 2 <= value <= len(grid_seeds):
        raise TradeoffConfigError(
            f"{key}: expected a count from 2 to the grid's {len(grid_seeds)} seeds or a list of "
            f"them, got {value!r}"
        )
    return grid_seeds[:value]


def _seeds(value: Any, key: str = "seeds") -> tuple[int, ...]:
    if isinstance(value, list):
        seeds = []
        for index, seed in enumerate(value):
            if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
                raise TradeoffConfigError(f"{key}[{index}]: expected an integer >= 0, got {seed!r}")
            seeds.append(seed)
        if len(set(seeds)) < 2 or len(set(seeds)) != len(seeds):
            raise TradeoffConfigError(f"{key}: expected at least two distinct integers >= 0")
        return tuple(sorted(seeds))
    if isinstance(value, bool) or not isinstance(value, int) or value < 2:
        raise TradeoffConfigError(
            f"seeds: expected a count >= 2 (a standard error needs two seeds) or a list, "
            f"got {value!r}"
        )
    return tuple(range(value))


def _thresholds(spec: Any) -> tuple[float, ...]:
    """The grid's thresholds (the study's ranges/values form), which must contain f/<F> = 0, 0.5
    and 1 (the headline results are taken there)."""
    if not isinstance(spec, Mapping):
        raise TradeoffConfigError(
            "thresholds: expected a mapping {ranges: [{start, stop, step}, ...], values: [...]}"
        )
    try:
        values = parse_thresholds(spec)
    except ThresholdError as exc:
        raise TradeoffConfigError(str(exc)) from exc
    missing = [f for f in REQUIRED_THRESHOLDS if not np.any(np.asarray(values) == f)]
    if missing:
        raise TradeoffConfigError(
            f"thresholds: must contain f/<F> = {', '.join(f'{f:g}' for f in missing)} (the "
            "headline results are taken at f/<F> = 0, 0.5 and 1)"
        )
    return tuple(float(v) for v in values)


def _contract(spec: Any) -> dict[str, float]:
    """The grid's contract: tolerance (seed SDs, > 0) and confidence (in (0, 1))."""
    spec = {} if spec is None else spec
    if not isinstance(spec, Mapping):
        raise TradeoffConfigError("contract: expected {tolerance: 0.25, confidence: 0.95}")
    check_top_level_keys(spec, tuple(CONTRACT_DEFAULTS), "contract", TradeoffConfigError)
    contract = dict(CONTRACT_DEFAULTS)
    for key, value in spec.items():
        if isinstance(value, bool) or not isinstance(value, int | float):
            raise TradeoffConfigError(f"contract.{key}: expected a number, got {value!r}")
        contract[key] = float(value)
    if not contract["tolerance"] > 0:
        raise TradeoffConfigError("contract.tolerance: expected a number of seed SDs > 0")
    if not 0 < contract["confidence"] < 1:
        raise TradeoffConfigError("contract.confidence: expected a level in (0, 1), e.g. 0.95")
    return contract


def _number_or_value(value: Any, paper_value: Any) -> Any:
    """A knob's value as the parameter expects it (YAML 1.1 reads 1e5 without a dot as a
    string; an int where the parameter is a float)."""
    if isinstance(value, str):
        try:
            value = float(value)
        except ValueError:
            pass
    if isinstance(value, int) and not isinstance(value, bool) and isinstance(paper_value, float):
        value = float(value)
    return value


def _single_setting(knob: str, value: Any, key: str, rules: _Rules, cases, reference: str):
    """The one-knob setting ``<knob>-<value>`` around paper (checked; k_n scaling applied)."""
    value = _number_or_value(value, rules.paper[knob])
    if value == rules.paper[knob]:
        raise TradeoffConfigError(f"{key}: {value!r} is the paper's value (paper is run anyway)")
    overrides = rules.resolve({knob: value})
    name = setting_name({knob: value})
    numeric = (
        float(value) if isinstance(value, int | float) and not isinstance(value, bool) else math.nan
    )
    setting = TradeoffSetting(
        name=name,
        kind="single",
        knob=knob,
        value=numeric,
        preset=PAPER,
        overrides=overrides,
        reference=reference,
        cases=cases,
    )
    return setting, rules.records(name, PAPER, overrides, cases, key)


def _vary_groups(knob: str, spec: Any) -> list[tuple[str, Mapping[str, Any], str]]:
    """The value groups of ``vary.<knob>``: a list of values, {values, cases, sizes}, or a list of
    such groups, as (key of the group, the group, key prefix of its values)."""
    key = f"vary.{knob}"
    if isinstance(spec, Mapping):
        groups = [(key, spec, f"{key}.values")]
    elif isinstance(spec, list) and spec and all(isinstance(g, Mapping) for g in spec):
        groups = [(f"{key}[{i}]", g, f"{key}[{i}].values") for i, g in enumerate(spec)]
    else:
        groups = [(key, {"values": spec}, key)]
    for group_key, group, _ in groups:
        if sorted(set(group) - {"values", "cases", "sizes"}) or "values" not in group:
            raise TradeoffConfigError(
                f"{group_key}: expected a list of values, {{values: [...], cases: {{...}}, "
                "sizes: [...]}} or a list of those"
            )
    return groups


def _vary_settings(vary: Any, rules: _Rules, reference: str) -> list:
    """The one-at-a-time settings of ``vary`` (knob -> values), in config order."""
    vary = vary or {}
    if not isinstance(vary, Mapping):
        raise TradeoffConfigError("vary: expected a mapping knob -> list of values")
    settings = []
    for knob, spec in vary.items():
        rules.require_known(knob, f"vary.{knob}")
        for group_key, group, values_key in _vary_groups(knob, spec):
            cases = _setting_cases(group, group_key, rules)
            values = group["values"]
            if not isinstance(values, list) or not values:
                raise TradeoffConfigError(f"{values_key}: expected a non-empty list of values")
            for index, value in enumerate(values):
                settings.append(
                    _single_setting(knob, value, f"{values_key}[{index}]", rules, cases, reference)
                )
    return settings


def _named_setting(name: Any, spec: Any, rules: _Rules, reference: str):
    """The setting ``settings.<name>`` and its records per sample."""
    key = f"settings.{name}"
    if not isinstance(name, str) or not re.fullmatch(r"[A-Za-z0-9][A-Za-z0-9_.+\-]*", name):
        raise TradeoffConfigError(
            f"{key}: a name of letters, digits, '_', '-', '.' and '+' expected (a file name)"
        )
    if name == PAPER:
        raise TradeoffConfigError(f"{key}: paper is run in every grid (as the preset paper)")
    if not isinstance(spec, Mapping):
        raise TradeoffConfigError(f"{key}: expected a mapping {{overrides: {{...}}, ...}}")
    extra = sorted(set(spec) - set(SETTING_KEYS))
    if extra:
        raise TradeoffConfigError(
            f"{key}: unknown key(s) {', '.join(extra)} (expected {', '.join(SETTING_KEYS)})"
        )
    overrides = spec.get("overrides") or {}
    if not isinstance(overrides, Mapping):
        raise TradeoffConfigError(f"{key}.overrides: expected a mapping of DEM parameters")
    preset = spec.get("preset")
    if preset is not None and not isinstance(preset, str):
        raise TradeoffConfigError(f"{key}.preset: expected the name of a preset of config.yaml")
    if not overrides and preset is None:
        raise TradeoffConfigError(f"{key}.overrides: expected a non-empty mapping (or a preset)")
    for knob in overrides:
        rules.require_known(knob, f"{key}.overrides")
    if "kind" in spec:
        kind = spec["kind"]
        if kind not in NAMED_KINDS:
            raise TradeoffConfigError(
                f"{key}.kind: expected one of {', '.join(NAMED_KINDS)}, got {kind!r}"
            )
        if preset is not None:
            raise TradeoffConfigError(f"{key}: a preset's setting takes no kind (preset or fix)")
    elif preset is not None:
        kind = "fix" if overrides else "preset"
    else:
        kind = "combination"
    cases = _setting_cases(spec, key, rules)
    seeds = _setting_seeds(spec["seeds"], f"{key}.seeds", rules.seeds) if "seeds" in spec else None
    resolved = rules.resolve(
        {k: _number_or_value(v, rules.paper.get(k)) for k, v in overrides.items()}
    )
    setting = TradeoffSetting(
        name=name,
        kind=kind,
        knob=kind,
        value=math.nan,
        preset=PAPER if preset is None else preset,
        overrides=resolved,
        reference=str(spec.get("reference", reference)),
        cases=cases,
        seeds=None if seeds is None or seeds == rules.seeds else seeds,
    )
    return setting, rules.records(name, setting.preset, resolved, cases, key)


def _check_references(settings: list[TradeoffSetting]) -> None:
    """Names are unique; each reference exists and is run at every case of its setting."""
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
        missing = [c for c in setting.cases if c not in by_name[setting.reference].cases]
        if missing:
            raise TradeoffConfigError(
                f"settings.{setting.name}: its reference {setting.reference!r} is not run at "
                f"{', '.join(case_label(*c) for c in missing)}"
            )


def _rules(config: Mapping[str, Any], study: Mapping[str, Any], cases, seeds) -> _Rules:
    """The shared rules of a grid, after checking its two scaling switches."""
    switches = {}
    for key in ("scale_damping_with_stiffness", "scale_time_step_with_stiffness"):
        value = config.get(key, True)
        if not isinstance(value, bool):
            raise TradeoffConfigError(f"{key}: expected true or false, got {value!r}")
        switches[key] = value
    try:
        paper = parameter_record(simulation_parameters(dict(study, preset=PAPER), cases[0][0]))
    except StudyConfigError as exc:
        raise TradeoffConfigError(f"paper (preset paper of the study config): {exc}") from exc
    return _Rules(
        study=study,
        cases=cases,
        seeds=seeds,
        known=frozenset(f.name for f in dataclasses.fields(SimulationParameters)),
        scale_damping=switches["scale_damping_with_stiffness"],
        scale_time_step=switches["scale_time_step_with_stiffness"],
        paper=paper,
    )


def expand_grid(config: Mapping[str, Any], study_config: Mapping[str, Any]) -> TradeoffDesign:
    """Check a trade-study config and expand it into its settings over the study's cases.

    Parameters
    ----------
    config : the parsed config/tradeoff.yaml: ``cases`` (sample -> list of N; or the form of
        granet 0.1, ``sample`` and ``sizes``), ``seeds`` (count >= 2 or list), ``thresholds``
        (the study's ranges/values form; must contain 0, 0.5 and 1), ``reference`` (the name of
        the setting every other is compared with, default paper), ``contract`` ({tolerance,
        confidence}, :data:`CONTRACT_DEFAULTS`), ``scale_damping_with_stiffness`` and
        ``scale_time_step_with_stiffness`` (bools, default true; :func:`stiffness_overrides`),
        ``settings`` (name -> {overrides, preset, kind: combination | convergence | reduction,
        reference, cases: {sample: [N]}, sizes: [N], seeds: count or list of the grid's
        seeds}), ``vary`` (knob -> list of values, or
        knob -> {values, cases, sizes}, or a list of such groups)
    study_config : the study config (config.yaml): its ``dem:``, ``samples:`` and ``presets:``
        define every setting's parameters on every sample

    Returns
    -------
    TradeoffDesign whose first setting is the reference, then ``paper`` (unless it is the
    reference), then the named settings and the one-at-a-time settings in config order.

    Raises
    ------
    TradeoffConfigError naming the key: unknown keys, samples or knobs, wrong types, a value
    equal to the paper's, repeated names, an unknown reference or preset, a reference not run at
    a setting's cases, a knob a sample sets itself, parameters the engine refuses, or a time step
    above the engine's stability limit.
    """
    check_top_level_keys(config, CONFIG_KEYS, "tradeoff config", TradeoffConfigError)
    # preset paper is the study's base; a study config without one runs dem: as it stands
    study_config = dict(study_config)
    study_config["presets"] = {PAPER: {}, **require_mapping(study_config, "presets")}
    cases = _grid_cases(config, study_config)
    seeds = _seeds(config.get("seeds", 5))
    thresholds = _thresholds(config.get("thresholds", {}))
    contract = _contract(config.get("contract"))
    reference = config.get("reference", PAPER)
    if not isinstance(reference, str):
        raise TradeoffConfigError(f"reference: expected a setting name, got {reference!r}")
    rules = _rules(config, study_config, cases, seeds)
    paper = TradeoffSetting(
        name=PAPER,
        kind="reference" if reference == PAPER else "paper",
        knob="reference" if reference == PAPER else "paper",
        value=math.nan,
        preset=PAPER,
        overrides={},
        reference=reference,
        cases=cases,
    )
    built = [(paper, rules.records(PAPER, PAPER, {}, cases, "paper"))]
    named = config.get("settings") or {}
    if not isinstance(named, Mapping):
        raise TradeoffConfigError("settings: expected a mapping name -> {overrides: {...}}")
    built += [_named_setting(name, spec, rules, reference) for name, spec in named.items()]
    built += _vary_settings(config.get("vary"), rules, reference)
    settings = [setting for setting, _ in built]
    if reference not in [s.name for s in settings]:
        raise TradeoffConfigError(f"reference: unknown setting {reference!r}")
    # the reference first (the sweep's convention), compared with itself
    index = [s.name for s in settings].index(reference)
    first = dataclasses.replace(settings[index], kind="reference", knob="reference",
                                reference=reference)  # fmt: skip
    if first.cases != cases:
        raise TradeoffConfigError(f"settings.{reference}: the reference must run at every case")
    settings = [first] + settings[:index] + settings[index + 1 :]
    records = {setting.name: record for setting, record in built}
    _check_references(settings)
    presets = {}
    for name in dict.fromkeys(s.preset for s in settings):
        preset = read_preset(study_config, name)
        presets[name] = {"overrides": dict(preset.overrides), "samples": dict(preset.samples)}
    return TradeoffDesign(
        cases=cases,
        seeds=seeds,
        settings=tuple(settings),
        records=records,
        thresholds=thresholds,
        reference=reference,
        contract=contract,
        presets=presets,
    )


def design_record(design: TradeoffDesign) -> str:
    """The design as YAML (stored in the dataset's attributes): cases, seeds, thresholds,
    reference, contract, paper's parameters per sample and every setting with its changes from
    paper per sample."""
    return yaml.safe_dump(
        {
            "cases": [case_label(*c) for c in design.cases],
            "seeds": list(design.seeds),
            "thresholds": list(design.thresholds),
            "reference": design.reference,
            "contract": dict(design.contract),
            "presets": design.presets,
            "paper_parameters": {s: design.paper_record(s) for s in design.samples},
            "settings": [
                {
                    "name": s.name,
                    "kind": s.kind,
                    "knob": s.knob,
                    "value": None if math.isnan(s.value) else s.value,
                    "preset": s.preset,
                    "overrides": dict(s.overrides),
                    "reference": s.reference,
                    "cases": [case_label(*c) for c in s.cases],
                    "seeds": list(design.setting_seeds(s.name)),
                    "changes": {
                        sample: design.changes(s.name, sample)
                        for sample in dict.fromkeys(c[0] for c in s.cases)
                    },
                }
                for s in design.settings
            ],
        },
        sort_keys=False,
    )


def read_grid(path: str | Path) -> dict[str, Any] | None:
    """The parsed grid file (config/tradeoff.yaml), or None when there is no such file."""
    return read_study_file(path, TradeoffConfigError)


def workflow_design(grid: Mapping[str, Any], study_config: Mapping[str, Any]) -> TradeoffDesign:
    """The design of a grid on a study config, whatever preset the study itself uses (every
    setting names its own; ``paper`` is preset paper). The study config's DEM parameters are
    coerced as the workflow coerces them (``granet.study.config.coerce_config_parameters``)."""
    study = copy.deepcopy(plain_config(study_parts(study_config)))
    coerce_config_parameters(study)
    return expand_grid(grid, study)


def require_design(
    design: TradeoffDesign | None, path: str | Path, error: str | None = None
) -> TradeoffDesign:
    """``design``, or the error that stops a trade-study target: TradeoffConfigError(``error``)
    for a grid the study config refused, FileNotFoundError naming the missing grid file."""
    if error is not None:
        raise TradeoffConfigError(error)
    if design is None:
        raise FileNotFoundError(
            f"the trade study needs its grid file {path} (not found; see results/tradeoff.md)"
        )
    return design
