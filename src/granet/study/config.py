"""The study config: its top-level keys, presets, DEM-parameter resolution and readable errors.

A study config (``config.yaml``; form checked first by ``workflow/schemas/config.schema.yaml``)
names the paper's DEM parameters (``dem:``), parameter presets (``presets:``, chosen by
``preset:``), the samples A–E of Arévalo, Zuriguel & Maza (2007) with their overrides
(``samples:``), sizes, seeds, the threshold grid (read by
:func:`granet.thresholds.parse_thresholds`), workflow knobs and the optional size limits
(``limits:``, :mod:`granet.limits`). This module resolves a sample's parameters (base ``dem:``,
then the preset, then the sample's overrides), reads the presets and their contracts, reads the
limits, and turns config errors into messages naming the key.

A preset is either a mapping of DEM parameters (``fast: {time_step: 2.0e-4}``) or, with a
stated contract, ``{overrides: {...}, samples: {C: {...}}, contract: {...}}``: ``overrides`` are
applied on top of ``dem:``, ``samples.<sample>`` on top of them for that sample (a measured
per-sample fix), then the sample's own overrides. The ``contract`` states what the speed/accuracy
trade study measured (:class:`PresetContract`); :func:`contract_problems` lists the (sample, N)
of a study it does not cover, and ``granet.study.design.study_design`` refuses them.
"""

from __future__ import annotations

import dataclasses
import math
import os
import posixpath
import re
from collections.abc import Mapping, MutableMapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import yaml

from granet.dem.parameters import SimulationParameters, coerce_parameters, sample_parameters
from granet.limits import LIMIT_DEFAULTS

try:  # the schema library is an optional extra of snakemake
    import jsonschema
except ImportError:  # pragma: no cover - exercised only without jsonschema
    jsonschema = None

__all__ = [
    "CONFIG_KEYS",
    "STUDY_FILE_DEFAULTS",
    "WORKFLOW_DEFAULTS",
    "StudyConfigError",
    "check_results_location",
    "check_top_level_keys",
    "coerce_config_numbers",
    "coerce_config_parameters",
    "config_record",
    "PRESET_KEYS",
    "Preset",
    "PresetContract",
    "contract_problems",
    "parameter_record",
    "plain_config",
    "preset_overrides",
    "read_preset",
    "require_int",
    "require_mapping",
    "results_folder",
    "schema_error_message",
    "simulation_overrides",
    "simulation_parameters",
    "study_file",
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
    "studies",
)

#: the design file of each sub-study (``studies:``), relative to the working directory; a run
#: picks another with ``--config studies='{percolation: config/percolation-large.yaml}'``
STUDY_FILE_DEFAULTS: dict[str, str] = {
    "calibration": "config/calibration.yaml",
    "percolation": "config/percolation.yaml",
    "tradeoff": "config/tradeoff.yaml",
}


#: keys of the ``workflow:`` block with their defaults
WORKFLOW_DEFAULTS: dict[str, Any] = {
    "seed_block": 20,
    "threshold_batch_width": 1.5,
    "figure_packing": None,
    "results": "results",  # folder of the study's outputs (the test study: results/test)
    # an absolute results folder (outside the project directory) only when asked for by name
    "allow_absolute_results": False,
}


class StudyConfigError(ValueError):
    """A study config key holds a value of the wrong form; the message names the key."""


def read_study_file(path, error: type[Exception] = StudyConfigError) -> dict[str, Any] | None:
    """The YAML mapping of a study's config file (config/calibration.yaml, ...), None when there
    is no such file; an empty file is an empty mapping, anything but a mapping ``error``."""
    from pathlib import Path

    path = Path(path)
    if not path.is_file():
        return None
    with open(path) as handle:
        config = yaml.safe_load(handle)
    if config is None:
        return {}
    if not isinstance(config, dict):
        raise error(f"{path}: expected a mapping at the top level")
    return config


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


def study_file(config: Mapping[str, Any], study: str) -> str:
    """The design file of sub-study ``study`` (``calibration``, ``percolation``, ``tradeoff``):
    ``studies.<study>`` of the study config, else :data:`STUDY_FILE_DEFAULTS`.

    Raises
    ------
    StudyConfigError for a study not in :data:`STUDY_FILE_DEFAULTS`, an unknown key under
    ``studies:``, or a value that is not a non-empty string.
    """
    if study not in STUDY_FILE_DEFAULTS:
        raise StudyConfigError(
            f"studies: no sub-study {study!r} (expected one of {', '.join(STUDY_FILE_DEFAULTS)})"
        )
    given = require_mapping(config, "studies")
    check_top_level_keys(given, tuple(STUDY_FILE_DEFAULTS), "studies")
    value = given.get(study, STUDY_FILE_DEFAULTS[study])
    if not isinstance(value, str) or not value.strip():
        raise StudyConfigError(
            f"studies.{study}: expected the path of its design file, e.g. "
            f"{STUDY_FILE_DEFAULTS[study]}, got {value!r}"
        )
    return value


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
    the parameter is a float), and a numeric string of an exact integer an int where the
    parameter is an integer (``max_steps: 1e5``).

    A preset in the contract form has its ``overrides`` and each ``samples.<sample>`` coerced.
    The workflow calls this before its JSON schema, so that the schema sees the values the
    simulation will use and a config gives the same parameters to ``granet simulate --config`` and
    to the workflow. Blocks of the wrong form are left for the schema to refuse.
    """
    if isinstance(config.get("dem"), Mapping):
        config["dem"] = _coerce_dem(config["dem"])
    # the blocks are coerced in place, so only mutable ones (YAML gives dicts) are taken
    samples = config.get("samples")
    if isinstance(samples, MutableMapping):
        _coerce_table(samples)
    presets = config.get("presets")
    if isinstance(presets, MutableMapping):
        for name, preset in presets.items():
            if not isinstance(preset, MutableMapping):
                continue
            if not _contract_form(preset):
                presets[name] = _coerce_dem(preset)
                continue
            if isinstance(preset.get("overrides"), Mapping):
                preset["overrides"] = _coerce_dem(preset["overrides"])
            if isinstance(preset.get("samples"), MutableMapping):
                _coerce_table(preset["samples"])


def _coerce_table(table: MutableMapping[str, Any]) -> None:
    """Coerce each mapping of a name -> DEM parameters table in place."""
    for name, values in table.items():
        if isinstance(values, Mapping):
            table[name] = _coerce_dem(values)


#: the integer DEM parameters (max_steps, check_interval), which coerce_parameters leaves as
#: written
INTEGER_PARAMETERS = tuple(
    field.name for field in dataclasses.fields(SimulationParameters) if field.type in ("int", int)
)

#: a number as YAML 1.1 leaves it a string: 1e5, 2.5E+3 (no underscores, no inf or nan)
_NUMERIC_TEXT = re.compile(r"[+-]?(\d+\.?\d*|\.\d+)([eE][+-]?\d+)?")


def integer_text(value: Any) -> Any:
    """``value`` as an int where it is a numeric string of an exact integer (``"1e5"``, which
    YAML 1.1 reads as a string, is 100000); anything else as it is, for the checks to refuse by
    name (``"1.5e0"``, ``"many"``, ``"1_0"``)."""
    if not isinstance(value, str) or not _NUMERIC_TEXT.fullmatch(value.strip()):
        return value
    from decimal import Decimal

    number = Decimal(value.strip())
    # the exponent is bounded so that "1e999999999" is not expanded into a huge integer
    if abs(number.adjusted()) > 30 or number != number.to_integral_value():
        return value
    return int(number)


def _coerce_dem(values: Mapping[str, Any]) -> dict[str, Any]:
    """A DEM parameter mapping coerced (``coerce_parameters``, then the integer parameters)."""
    coerced = coerce_parameters(values)
    for name in INTEGER_PARAMETERS:
        if name in coerced:
            coerced[name] = integer_text(coerced[name])
    return coerced


def coerce_config_numbers(config: dict[str, Any]) -> None:
    """Coerce, in place, every number of a study config that YAML 1.1 may leave a string:
    the DEM parameters (:func:`coerce_config_parameters`) and the integers of the design, seeds
    (a count or each listed seed), each N of ``sizes``, ``limits.*``, ``workflow.seed_block`` and
    ``workflow.figure_packing``'s size and seed, where the string is an exact integer (``1e5``).

    The workflow calls this before its JSON schema, and :func:`granet.study.design.study_design`
    on a copy of the config it checks, so that every path reads ``seeds: 1e1`` as 10. Values of
    another form are left for the checks to refuse by name.
    """
    coerce_config_parameters(config)
    if "seeds" in config:
        seeds = config["seeds"]
        config["seeds"] = (
            [integer_text(s) for s in seeds] if isinstance(seeds, list) else integer_text(seeds)
        )
    sizes = config.get("sizes")
    if isinstance(sizes, dict):
        for sample, values in sizes.items():
            if isinstance(values, list):
                sizes[sample] = [integer_text(n) for n in values]
    limits = config.get("limits")
    if isinstance(limits, dict):
        for key, value in limits.items():
            limits[key] = integer_text(value)
    workflow = config.get("workflow")
    if isinstance(workflow, dict):
        if "seed_block" in workflow:
            workflow["seed_block"] = integer_text(workflow["seed_block"])
        choice = workflow.get("figure_packing")
        if isinstance(choice, dict):
            for key in ("size", "seed"):
                if key in choice:
                    choice[key] = integer_text(choice[key])


def results_folder(config: Mapping[str, Any]) -> str:
    """The study's results folder, ``workflow.results`` (default ``results``), normalised.

    Every output of the study is written under it, so it must be a folder inside the project
    directory (the workflow's working directory): a relative path that stays below it once
    normalised (not ``..``, ``../../etc`` or ``results/test/../..``, the project directory
    itself), without control characters (a newline would split the file names of every job).
    An absolute path is refused unless ``workflow.allow_absolute_results`` is true.

    Raises
    ------
    StudyConfigError naming the key.
    """
    workflow = require_mapping(config, "workflow")
    value = workflow.get("results", WORKFLOW_DEFAULTS["results"])
    allow_absolute = workflow.get("allow_absolute_results", False)
    if not isinstance(allow_absolute, bool):
        raise StudyConfigError(
            f"workflow.allow_absolute_results: expected true or false, got {allow_absolute!r}"
        )
    if not isinstance(value, str) or not value.strip():
        raise StudyConfigError(
            f"workflow.results: expected a folder inside the project directory, e.g. results, "
            f"got {value!r}"
        )
    control = [c for c in value if ord(c) < 32 or ord(c) == 127]
    if control:
        raise StudyConfigError(
            f"workflow.results: {value!r} holds the control character {control[0]!r}; expected "
            "a folder name without newlines or other control characters"
        )
    folder = posixpath.normpath(value)
    if posixpath.isabs(folder):
        if not allow_absolute:
            raise StudyConfigError(
                f"workflow.results: {value!r} is an absolute path, outside the project "
                "directory; expected a folder inside it, e.g. results (or set "
                "workflow.allow_absolute_results: true to write there)"
            )
        if folder in ("/", "//"):
            raise StudyConfigError(
                f"workflow.results: {value!r} is the root directory; expected a folder"
            )
        return folder
    if folder == ".":
        raise StudyConfigError(
            f"workflow.results: {value!r} is the project directory itself (it normalises to "
            ".); expected a folder inside it, e.g. results"
        )
    if folder == ".." or folder.startswith("../"):
        raise StudyConfigError(
            f"workflow.results: {value!r} is outside the project directory (it normalises to "
            f"{folder}); expected a folder inside it, e.g. results"
        )
    return folder


def check_results_location(folder: str, root: str | os.PathLike) -> None:
    """Refuse a results folder (:func:`results_folder`) that is, or lies below, an existing
    file that is no directory (relative paths from ``root``, the project directory): every
    output would fail only once its job has run.

    Raises
    ------
    StudyConfigError naming ``workflow.results``.
    """
    path = Path(root) / folder  # an absolute folder replaces root
    for part in (path, *path.parents):
        if part.exists() and not part.is_dir():
            where = "is" if part == path else f"lies below {part}, which is"
            raise StudyConfigError(
                f"workflow.results: {folder} {where} an existing file, not a folder; expected a "
                "folder for the study's outputs (move the file or choose another folder)"
            )


#: the keys of a preset in the contract form (a preset without any of them is a mapping of DEM
#: parameters, the form of granet 0.1)
PRESET_KEYS = ("overrides", "samples", "contract")

#: the keys of a preset's contract
CONTRACT_KEYS = (
    "status",
    "reference",
    "tolerance",
    "confidence",
    "seeds",
    "reference_seeds",
    "source",
    "verified",
    "refused",
)

#: the keys of one refusal of a contract (the worst measured headline bias of a sample)
REFUSAL_KEYS = ("N", "quantity", "bias", "low", "high", "sd")

#: contract status: measured by the trade study, or a placeholder until it has run
CONTRACT_STATUSES = ("measured", "placeholder")


def _contract_form(preset: Mapping[str, Any]) -> bool:
    """True for a preset written as {overrides, samples, contract} (not a plain DEM mapping)."""
    return any(key in preset for key in PRESET_KEYS)


@dataclasses.dataclass(frozen=True)
class PresetContract:
    """What the speed/accuracy trade study measured for a preset (``presets.<name>.contract``).

    The contract holds for a (sample, N) when every headline quantity's bias b (the preset's seed
    mean minus the reference's) meets |b| < ``tolerance`` · SD (SD: the reference's seed-to-seed
    standard deviation of that quantity) or its ``confidence`` interval holds 0
    (:mod:`granet.study.tradeoff`, results/tradeoff.md).

    Attributes
    ----------
    status : ``measured`` or ``placeholder`` (numbers not measured yet; said in every refusal)
    reference : the setting the biases are measured from, e.g. ``accurate``
    tolerance : the bound on |bias| in seed standard deviations of the reference
    confidence : the family-wise confidence of the intervals over the headlines of a case
    seeds : the seeds per point of the preset in the measurement
    reference_seeds : the seeds per point of the reference (fewer where the reference, not a
        candidate itself, was run at fewer; default ``seeds``)
    source : where the numbers come from (e.g. results/tradeoff.md at a commit)
    verified : sample -> the N at which the contract holds
    refused : sample -> its worst measured headline bias where it does not hold: N, quantity,
        bias, low and high (the interval), sd (the reference's seed SD)
    """

    status: str
    reference: str
    tolerance: float
    confidence: float
    seeds: int
    reference_seeds: int
    source: str
    verified: dict[str, tuple[int, ...]]
    refused: dict[str, dict[str, Any]]


@dataclasses.dataclass(frozen=True)
class Preset:
    """A preset of the study config, in either form (:func:`read_preset`).

    Attributes
    ----------
    name : its key under ``presets:``
    overrides : the DEM parameters it sets on top of ``dem:``
    samples : sample -> DEM parameters set on top of ``overrides`` for that sample
    contract : the measured contract, or None (a preset without one is not checked)
    """

    name: str
    overrides: dict[str, Any]
    samples: dict[str, dict[str, Any]]
    contract: PresetContract | None

    def sample_overrides(self, sample: str) -> dict[str, Any]:
        """The DEM parameters the preset sets for ``sample``: overrides, then samples[sample]."""
        return {**self.overrides, **self.samples.get(sample, {})}


def _number(value: Any, key: str) -> float:
    """A number of a contract (a float, an int or a numeric string such as YAML 1.1's 1e-3)."""
    if isinstance(value, bool) or not isinstance(value, int | float | str):
        raise StudyConfigError(f"{key}: expected a number, got {value!r}")
    try:
        return float(value)
    except ValueError:
        raise StudyConfigError(f"{key}: expected a number, got {value!r}") from None


def _read_contract(spec: Any, key: str) -> PresetContract:
    """The contract at ``key``, checked for form (the schema checks it too, with less detail)."""
    if not isinstance(spec, Mapping):
        raise StudyConfigError(f"{key}: expected a mapping {{status, tolerance, verified, ...}}")
    check_top_level_keys(spec, CONTRACT_KEYS, key)
    status = spec.get("status", "measured")
    if status not in CONTRACT_STATUSES:
        raise StudyConfigError(f"{key}.status: expected measured or placeholder, got {status!r}")
    tolerance = _number(spec.get("tolerance"), f"{key}.tolerance")
    confidence = _number(spec.get("confidence", 0.95), f"{key}.confidence")
    if not tolerance > 0 or not 0 < confidence < 1:
        raise StudyConfigError(
            f"{key}: expected tolerance > 0 and 0 < confidence < 1, got {tolerance}, {confidence}"
        )
    verified: dict[str, tuple[int, ...]] = {}
    for sample, sizes in require_mapping(spec, "verified").items():
        where = f"{key}.verified.{sample}"
        if not isinstance(sizes, list) or not sizes:
            raise StudyConfigError(f"{where}: expected a non-empty list of N")
        verified[str(sample)] = tuple(
            sorted(require_int(n, f"{where}[{i}]", 1) for i, n in enumerate(sizes))
        )
    refused: dict[str, dict[str, Any]] = {}
    for sample, entry in require_mapping(spec, "refused").items():
        where = f"{key}.refused.{sample}"
        if not isinstance(entry, Mapping) or set(entry) != set(REFUSAL_KEYS):
            raise StudyConfigError(f"{where}: expected the keys {', '.join(REFUSAL_KEYS)}")
        refused[str(sample)] = {
            "N": require_int(entry["N"], f"{where}.N", 1),
            "quantity": str(entry["quantity"]),
            **{k: _number(entry[k], f"{where}.{k}") for k in ("bias", "low", "high", "sd")},
        }
    seeds = require_int(spec.get("seeds", 2), f"{key}.seeds", 2)
    return PresetContract(
        status=str(status),
        reference=str(spec.get("reference", "accurate")),
        tolerance=tolerance,
        confidence=confidence,
        seeds=seeds,
        reference_seeds=require_int(
            spec.get("reference_seeds", seeds), f"{key}.reference_seeds", 2
        ),
        source=str(spec.get("source", "results/tradeoff.md")),
        verified=verified,
        refused=refused,
    )


def read_preset(config: Mapping[str, Any], name: str | None = None) -> Preset:
    """The preset ``name`` (default: the chosen one, ``preset:``, default paper) of a config.

    Either form is read: a mapping of DEM parameters, or ``{overrides: {...}, samples: {sample:
    {...}}, contract: {...}}`` (any of the three keys marks the second form).

    Raises
    ------
    StudyConfigError naming the key: an unknown preset, a value of the wrong form.
    """
    presets = require_mapping(config, "presets")
    if name is None:
        name = config.get("preset", "paper")
    if name not in presets:
        raise StudyConfigError(
            f"preset: unknown preset {name!r} (expected one of the keys of presets: "
            f"{', '.join(map(str, presets)) or 'none defined'})"
        )
    spec = presets[name] or {}
    key = f"presets.{name}"
    if not isinstance(spec, Mapping):
        raise StudyConfigError(f"{key}: expected a mapping of DEM parameters")
    if not _contract_form(spec):
        return Preset(name=str(name), overrides=dict(spec), samples={}, contract=None)
    check_top_level_keys(spec, PRESET_KEYS, key)
    samples = {}
    for sample, values in require_mapping(spec, "samples").items():
        if not isinstance(values, Mapping):
            raise StudyConfigError(f"{key}.samples.{sample}: expected a mapping of DEM parameters")
        samples[str(sample)] = dict(values)
    contract = spec.get("contract")
    return Preset(
        name=str(name),
        overrides=dict(require_mapping(spec, "overrides")),
        samples=samples,
        contract=None if contract is None else _read_contract(contract, f"{key}.contract"),
    )


def preset_overrides(config: Mapping[str, Any], sample: str | None = None) -> Mapping[str, Any]:
    """The DEM parameters of the chosen preset (``presets[preset]``, default preset paper): its
    overrides, and with ``sample`` also its ``samples[sample]`` on top (:func:`read_preset`)."""
    preset = read_preset(config)
    return preset.overrides if sample is None else preset.sample_overrides(sample)


def _signed(value: float) -> str:
    return f"{value:+.3g}" if math.isfinite(value) else "nan"


def _refusal_text(contract: PresetContract, entry: Mapping[str, Any]) -> str:
    """One refusal in words: the measured bias, its interval, in seed SDs, against the rule."""
    bias, low, high, sd = (float(entry[k]) for k in ("bias", "low", "high", "sd"))
    level = f"{100 * contract.confidence:g} % family-wise"
    if all(math.isfinite(v) for v in (bias, low, high, sd)) and sd > 0:
        measured = (
            f"{entry['quantity']} bias {_signed(bias)} from the {contract.reference} reference "
            f"({level} interval {_signed(low)} to {_signed(high)}; {bias / sd:+.2f} seed SD, "
            f"SD = {sd:.3g})"
        )
    else:
        return (
            f"refused at N = {entry['N']}: {entry['quantity']}; its bias from the "
            f"{contract.reference} reference is not measured yet"
        )
    return (
        f"refused at N = {entry['N']}: {measured}, beyond the contract (|bias| < "
        f"{contract.tolerance:g} seed SD, or the {level} interval holding 0)"
    )


def contract_problems(preset: Preset, cases: Sequence[tuple[str, int]]) -> list[str]:
    """The (sample, N) of ``cases`` that ``preset``'s contract does not cover, in words.

    A preset without a contract covers everything (nothing is checked). Otherwise a case is
    covered when its N is among ``contract.verified[sample]``; each sample with an uncovered N
    gives one line: its measured refusal (``contract.refused[sample]``: the quantity, its bias,
    interval and size in seed SDs) or that it was not verified, and what was.

    Returns
    -------
    list of lines such as ``sample C at N = 2048: refused at N = 2048: mean_degree bias +0.051
    from the accurate reference (95 % interval ...)``; empty when every case is covered.
    """
    contract = preset.contract
    if contract is None:
        return []
    missing: dict[str, list[int]] = {}
    for sample, n in cases:
        if int(n) not in contract.verified.get(sample, ()):
            missing.setdefault(sample, []).append(int(n))
    lines = []
    for sample, sizes in missing.items():
        where = f"sample {sample} at N = {', '.join(map(str, sorted(sizes)))}"
        if sample in contract.refused:
            lines.append(f"{where}: {_refusal_text(contract, contract.refused[sample])}")
        else:
            verified = "; ".join(
                f"{s} at N = {', '.join(map(str, ns))}" for s, ns in contract.verified.items()
            )
            lines.append(f"{where}: not verified (verified: {verified or 'nothing'})")
    return lines


def simulation_overrides(config: Mapping[str, Any], sample: str) -> tuple[dict, dict]:
    """The (base, overrides) pair that defines the DEM parameters of ``sample``.

    base = ``dem:`` updated by the preset's parameters for ``sample`` (its overrides, then its
    ``samples[sample]``: presets override the paper's values before the sample's own overrides);
    overrides = ``samples[sample]``.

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
    base.update(preset_overrides(config, sample))
    overrides = samples[sample] or {}
    if not isinstance(overrides, Mapping):
        raise StudyConfigError(f"samples.{sample}: expected a mapping of DEM parameters")
    # coerced as the workflow coerces its config, for the paths that read the YAML as written
    # (granet simulate --config, granet gather --config): max_steps: 1e5 is 100000 on each
    return _coerce_dem(base), _coerce_dem(overrides)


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
    """A plain, sorted dict of a parameter object (for Snakemake ``params:`` and attributes):
    a dataclass instance, an object with ``to_attrs()`` or a mapping; TypeError for a class."""
    if isinstance(params, type):
        raise TypeError(
            f"parameter_record: expected a parameter object, got the class {params.__name__}"
        )
    # (a class is refused above; the isinstance test narrows the type for dataclasses.asdict)
    if dataclasses.is_dataclass(params) and not isinstance(params, type):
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
