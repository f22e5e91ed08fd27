"""The study config: its top-level keys, presets, DEM-parameter resolution and readable errors.

A study config (``config.yaml``; form checked first by ``workflow/schemas/config.schema.yaml``)
names the paper's DEM parameters (``dem:``), parameter presets (``presets:``, chosen by
``preset:``), the samples A–E of Arévalo, Zuriguel & Maza (2007) with their overrides
(``samples:``), sizes, seeds, the threshold grid (read by
:func:`granet.thresholds.parse_thresholds`), workflow knobs and the optional size limits
(``limits:``, :mod:`granet.limits`). This module resolves a sample's parameters (base ``dem:``,
then the preset, then the sample's overrides), reads the limits, and turns config errors into
messages naming the key.
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np
import yaml

from granet.dem.parameters import coerce_parameters, sample_parameters
from granet.limits import LIMIT_DEFAULTS

try:  # the schema library is an optional extra of snakemake
    import jsonschema
except ImportError:  # pragma: no cover - exercised only without jsonschema
    jsonschema = None

__all__ = [
    "CONFIG_KEYS",
    "WORKFLOW_DEFAULTS",
    "StudyConfigError",
    "check_top_level_keys",
    "coerce_config_parameters",
    "config_record",
    "parameter_record",
    "plain_config",
    "preset_overrides",
    "require_int",
    "require_mapping",
    "schema_error_message",
    "simulation_overrides",
    "simulation_parameters",
    "study_limits",
]

#: top-level config keys the study understands
CONFIG_KEYS = (
    "preset",
    "presets",
    "dem",
    "samples",
    "sizes",
    "seeds",
    "thresholds",
    "workflow",
    "limits",
)


#: keys of the ``workflow:`` block with their defaults
WORKFLOW_DEFAULTS: dict[str, Any] = {
    "seed_block": 20,
    "threshold_batch_width": 1.5,
    "figure_packing": None,
    "results": "results",  # folder of the study's outputs (the test study: results/test)
}


class StudyConfigError(ValueError):
    """A study config key holds a value of the wrong form; the message names the key."""


def require_int(value: Any, key: str, minimum: int) -> int:
    """``value`` if it is an integer >= ``minimum`` (bools refused), else StudyConfigError."""
    if isinstance(value, bool) or not isinstance(value, int):
        raise StudyConfigError(f"{key}: expected an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise StudyConfigError(f"{key}: expected an integer >= {minimum}, got {value!r}")
    return value


def require_mapping(config: Mapping[str, Any], key: str) -> Mapping[str, Any]:
    """``config[key]`` as a mapping (absent or null: empty), else StudyConfigError."""
    value = config.get(key)
    if value is None:
        value = {}
    if not isinstance(value, Mapping):
        raise StudyConfigError(f"{key}: expected a mapping, got {type(value).__name__}")
    return value


def check_top_level_keys(
    config: Any, known: Sequence[str], where: str, error: type[ValueError] = StudyConfigError
) -> None:
    """Raise ``error`` unless ``config`` is a mapping whose keys are all among ``known``."""
    if not isinstance(config, Mapping):
        raise error(f"{where}: expected a mapping at the top level")
    unknown = sorted(set(config) - set(known))
    if unknown:
        raise error(
            f"{where}: unknown key(s) {', '.join(map(repr, unknown))} (expected some of "
            f"{', '.join(known)})"
        )


def study_limits(config: Mapping[str, Any]) -> dict[str, int]:
    """The size limits of a study: ``granet.limits.LIMIT_DEFAULTS`` updated by ``limits:``.

    Returns
    -------
    dict max_grains, max_seeds, max_thresholds -> integer >= 1

    Raises
    ------
    StudyConfigError for an unknown key or a value that is not an integer >= 1.
    """
    given = require_mapping(config, "limits")
    check_top_level_keys(given, tuple(LIMIT_DEFAULTS), "limits")
    limits = dict(LIMIT_DEFAULTS)
    for key, value in given.items():
        limits[key] = require_int(value, f"limits.{key}", 1)
    return limits


def coerce_config_parameters(config: dict[str, Any]) -> None:
    """Coerce, in place, the DEM parameters of ``dem:``, ``presets.*`` and ``samples.*`` as
    ``granet.dem.sample_parameters`` does (``granet.dem.parameters.coerce_parameters``: an int
    or a numeric string such as "1e5", which YAML 1.1 reads as a string, becomes a float where
    the parameter is a float).

    The workflow calls this before its JSON schema, so that the schema sees the values the
    simulation will use and a config gives the same parameters to ``granet simulate --config`` and
    to the workflow. Blocks of the wrong form are left for the schema to refuse.
    """
    if isinstance(config.get("dem"), Mapping):
        config["dem"] = coerce_parameters(config["dem"])
    for block in ("presets", "samples"):
        table = config.get(block)
        if isinstance(table, Mapping):
            for name, values in table.items():
                if isinstance(values, Mapping):
                    table[name] = coerce_parameters(values)


def preset_overrides(config: Mapping[str, Any]) -> Mapping[str, Any]:
    """The DEM parameters of the chosen preset (``presets[preset]``, default preset paper)."""
    presets = require_mapping(config, "presets")
    preset = config.get("preset", "paper")
    if preset not in presets:
        raise StudyConfigError(
            f"preset: unknown preset {preset!r} (expected one of the keys of presets: "
            f"{', '.join(map(str, presets)) or 'none defined'})"
        )
    overrides = presets[preset] or {}
    if not isinstance(overrides, Mapping):
        raise StudyConfigError(f"presets.{preset}: expected a mapping of DEM parameters")
    return overrides


def simulation_overrides(config: Mapping[str, Any], sample: str) -> tuple[dict, dict]:
    """The (base, overrides) pair that defines the DEM parameters of ``sample``.

    base = ``dem:`` updated by ``presets[preset]`` (presets override the paper's values before the
    sample's own overrides); overrides = ``samples[sample]``.

    Returns
    -------
    (base, overrides) : plain dicts; ``granet.dem.sample_parameters`` takes base and the sample
        table ``{sample: overrides}``
    """
    samples = require_mapping(config, "samples")
    if sample not in samples:
        raise StudyConfigError(
            f"samples: unknown sample {sample!r} (defined samples: {', '.join(map(str, samples))})"
        )
    base = dict(require_mapping(config, "dem"))
    base.update(preset_overrides(config))
    overrides = samples[sample] or {}
    if not isinstance(overrides, Mapping):
        raise StudyConfigError(f"samples.{sample}: expected a mapping of DEM parameters")
    return base, dict(overrides)


def simulation_parameters(config: Mapping[str, Any], sample: str):
    """The ``granet.dem.SimulationParameters`` of ``sample`` under ``config``.

    Errors of ``granet.dem.sample_parameters`` (unknown key, wrong type, out-of-range value) are
    re-raised as :class:`StudyConfigError` naming the config block they came from.
    """
    base, overrides = simulation_overrides(config, sample)
    try:
        # the config's sample table replaces the built-in one, so samples beyond A-E work too
        return sample_parameters(sample, None, base, samples={sample: overrides})
    except (ValueError, TypeError) as exc:
        raise StudyConfigError(
            f"samples.{sample} (with dem: and presets.{config.get('preset', 'paper')}): {exc}"
        ) from exc


def parameter_record(params: Any) -> dict[str, Any]:
    """A plain, sorted dict of a parameter object (for Snakemake ``params:`` and attributes)."""
    if dataclasses.is_dataclass(params):
        record = dataclasses.asdict(params)
    elif hasattr(params, "to_attrs"):
        record = dict(params.to_attrs())
    else:
        record = dict(params)
    return {key: record[key] for key in sorted(record)}


def config_record(config: Mapping[str, Any]) -> str:
    """The config as a YAML string (plain types, key order kept): the dataset's ``config`` attribute
    and the ``gather`` rule's param."""
    return yaml.safe_dump(plain_config(config), sort_keys=False)


def plain_config(value: Any) -> Any:
    """Config values as plain YAML-serialisable Python objects (mappings, lists, scalars)."""
    if isinstance(value, Mapping):
        return {str(k): plain_config(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [plain_config(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def schema_error_message(
    config: Mapping[str, Any], schema_path: str | os.PathLike, error: Any
) -> str:
    """A readable message for a config that fails the JSON schema: each failing key as a dotted
    path, what was wrong, and the expected form (the schema's description where it has one).

    Parameters
    ----------
    config : the config that failed
    schema_path : the schema file (YAML, JSON Schema draft 2020-12)
    error : the exception raised by ``snakemake.utils.validate`` (used when the schema cannot be
        evaluated here)
    """
    if jsonschema is None:
        return f"invalid config: {error}"
    try:
        with open(schema_path) as handle:
            schema = yaml.safe_load(handle)
        validator = jsonschema.Draft202012Validator(schema)
        errors = sorted(validator.iter_errors(plain_config(config)), key=lambda e: list(e.path))
    except Exception:  # a schema that cannot be evaluated here: snakemake's own message
        return f"invalid config: {error}"
    if not errors:
        return f"invalid config: {error}"
    lines = ["invalid config:"]
    for err in errors:
        key = "".join(
            f"[{part}]" if isinstance(part, int) else (f".{part}" if i else str(part))
            for i, part in enumerate(err.path)
        )
        expected = err.schema.get("description") if isinstance(err.schema, Mapping) else None
        if err.validator == "additionalProperties" and isinstance(err.instance, Mapping):
            allowed = sorted((err.schema.get("properties") or {}).keys())
            extra = sorted(set(err.instance) - set(allowed))
            for name in extra:
                where = f"{key}.{name}" if key else str(name)
                lines.append(
                    f"  {where}: unknown key (expected one of: {', '.join(allowed) or 'none'})"
                )
            continue
        message = f"  {key or 'config'}: {err.message}"
        if expected:
            message += f" (expected: {expected})"
        lines.append(message)
    return "\n".join(lines)
