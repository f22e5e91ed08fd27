"""The study: its design from the config, per-packing metric blocks, and the gathered dataset.

The study of Arévalo, Zuriguel & Maza (2007) runs samples A–E at several sizes N with independent
seeds, computes the contact-network metrics of each packing over a grid of force thresholds
f/<F>, and averages over seeds. This module holds the pieces that the Snakemake workflow (and the
``granet gather`` command) call:

* :func:`study_design` reads and checks a config (the semantic check that follows the JSON
  schema ``workflow/schemas/config.schema.yaml``) and returns a :class:`StudyDesign`: samples,
  sizes, seeds, the threshold grid in exact thousandths, seed blocks and threshold batches.
* :func:`simulation_overrides` and :func:`simulation_parameters` resolve the DEM parameters of a
  sample (``dem:`` base, then the selected preset, then the sample's overrides).
* :func:`analyze_block` computes the metrics of a block of packings (one sample and N, several
  seeds) over a batch of thresholds and stacks them along ``seed``.
* :func:`gather` combines block files into the study dataset indexed by ``sample``, ``N``,
  ``seed``, ``f`` (and ``k``, ``s``, ``l_B``, ``R``), with ``<name>_mean`` and ``<name>_sem`` over
  seeds beside each per-seed variable; :func:`write_dataset` writes it atomically.

Every variable and unit of the dataset is listed in ``docs/study.md``.
"""

from __future__ import annotations

import dataclasses
import math
import os
import warnings
from collections.abc import Iterable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr
import yaml

from granet import __version__
from granet.io import git_commit, load_metrics, write_metrics, write_netcdf_atomic

DATASET_KIND = "granet-study"

#: thresholds are held as integer multiples of this (f/<F> in thousandths), so grids are exact
THRESHOLD_RESOLUTION = 1000

#: top-level config keys the study understands
CONFIG_KEYS = ("preset", "presets", "dem", "samples", "sizes", "seeds", "thresholds", "workflow")

#: keys of the ``workflow:`` block with their defaults
WORKFLOW_DEFAULTS: dict[str, Any] = {
    "seed_block": 20,
    "threshold_batch_width": 1.5,
    "figure_packing": None,
}

#: per-packing quantities of a block: name -> (metrics attribute, units, long name)
PACKING_QUANTITIES: dict[str, tuple[str, str, str]] = {
    "packing_fraction": ("packing_packing_fraction", "1", "final packing fraction of the bulk"),
    "pressure": ("packing_wall_pressure", "m g / d", "final wall pressure (2D)"),
    "mean_force": ("mean_force", "m g", "mean normal force <F> over bulk-bulk contacts"),
    "mean_overlap": ("packing_mean_overlap", "d", "mean overlap of touching pairs"),
    "kinetic_energy_per_grain": (
        "packing_kinetic_energy_per_grain",
        "m g d",
        "kinetic energy per grain at the end of the relaxation",
    ),
    "steps": ("packing_steps", "1", "time steps of the protocol"),
}

#: per-packing quantities that every block must carry (the rest are copied when present)
REQUIRED_PACKING_QUANTITIES = ("packing_fraction", "pressure", "mean_force")

#: metric dims that are distributions (besides the threshold f)
DISTRIBUTION_DIMS = ("k", "s", "l", "l_B", "R")


class StudyConfigError(ValueError):
    """A study config key holds a value of the wrong form; the message names the key."""


# --------------------------------------------------------------------------------------------------
# thresholds


def threshold_to_milli(value: Any, key: str) -> int:
    """f/<F> as an integer number of thousandths, refusing values that are not on that grid.

    Parameters
    ----------
    value : a threshold (int or float, >= 0)
    key : the config key it came from, for the error message

    Returns
    -------
    int : round(1000 * value), after checking |1000 * value - round(1000 * value)| < 1e-6
    """
    if isinstance(value, bool) or not isinstance(value, int | float):
        raise StudyConfigError(f"{key}: expected a number f/<F> >= 0, got {value!r}")
    if not math.isfinite(value) or value < 0:
        raise StudyConfigError(f"{key}: expected a finite number f/<F> >= 0, got {value!r}")
    scaled = value * THRESHOLD_RESOLUTION
    milli = round(scaled)
    if abs(scaled - milli) > 1e-6:
        raise StudyConfigError(
            f"{key}: {value!r} is not a multiple of 0.001 (thresholds are exact thousandths)"
        )
    return int(milli)


def threshold_grid(spec: Mapping[str, Any]) -> np.ndarray:
    """The sorted union of threshold ranges and single values, in thousandths of f/<F>.

    Parameters
    ----------
    spec : ``{"ranges": [{"start": a, "stop": b, "step": h}, ...], "values": [v1, v2, ...]}``;
        each range holds a, a + h, ..., up to and including b (when b - a is a multiple of h);
        ``values`` must be strictly increasing. All numbers are multiples of 0.001.

    Returns
    -------
    numpy int64 array of distinct thresholds in thousandths, ascending.
    """
    if not isinstance(spec, Mapping):
        raise StudyConfigError(
            "thresholds: expected a mapping {ranges: [{start, stop, step}, ...], values: [...]}"
        )
    unknown = sorted(set(spec) - {"ranges", "values"})
    if unknown:
        raise StudyConfigError(
            f"thresholds: unknown key(s) {', '.join(unknown)} (expected 'ranges' and 'values')"
        )
    grid: set[int] = set()
    ranges = spec.get("ranges", []) or []
    if not isinstance(ranges, list):
        raise StudyConfigError("thresholds.ranges: expected a list of {start, stop, step}")
    for index, item in enumerate(ranges):
        key = f"thresholds.ranges[{index}]"
        if not isinstance(item, Mapping) or set(item) != {"start", "stop", "step"}:
            raise StudyConfigError(f"{key}: expected a mapping with exactly start, stop, step")
        start = threshold_to_milli(item["start"], f"{key}.start")
        stop = threshold_to_milli(item["stop"], f"{key}.stop")
        step = threshold_to_milli(item["step"], f"{key}.step")
        if step <= 0:
            raise StudyConfigError(f"{key}.step: expected a step > 0, got {item['step']!r}")
        if stop < start:
            raise StudyConfigError(
                f"{key}: thresholds out of order, start {item['start']!r} > stop {item['stop']!r}"
                " (expected start <= stop)"
            )
        grid.update(range(start, stop + 1, step))
    values = spec.get("values", []) or []
    if not isinstance(values, list):
        raise StudyConfigError("thresholds.values: expected a list of increasing numbers")
    previous = -1
    for index, value in enumerate(values):
        milli = threshold_to_milli(value, f"thresholds.values[{index}]")
        if milli <= previous:
            raise StudyConfigError(
                f"thresholds.values[{index}]: thresholds out of order ({value!r} after "
                f"{values[index - 1]!r}; expected strictly increasing values)"
            )
        previous = milli
        grid.add(milli)
    if not grid:
        raise StudyConfigError("thresholds: the grid is empty (give at least one range or value)")
    return np.array(sorted(grid), dtype=np.int64)


def batch_index(f_milli: int, width_milli: int) -> int:
    """Index of the threshold batch holding f: batch 0 is [0, w], batch b > 0 is (b w, (b+1) w].

    Membership depends on f alone, so adding a threshold changes exactly one batch.
    """
    return max(0, -(-int(f_milli) // int(width_milli)) - 1)


def batch_label(index: int, width_milli: int) -> str:
    """The wildcard of batch ``index``: its f interval as ``"1.000-2.000"``."""
    low = index * width_milli / THRESHOLD_RESOLUTION
    high = (index + 1) * width_milli / THRESHOLD_RESOLUTION
    return f"{low:.3f}-{high:.3f}"


# --------------------------------------------------------------------------------------------------
# the design


@dataclasses.dataclass(frozen=True)
class StudyDesign:
    """What the study runs, derived from a checked config.

    Attributes
    ----------
    samples : names of the samples that are run (those in ``sizes``), in config order
    sizes : sample -> sorted tuple of N (bulk grains)
    seeds : sorted tuple of seeds (the simulation seed is the seed itself)
    thresholds_milli : sorted threshold grid in thousandths of f/<F>
    seed_block : seeds per metric job (block b holds the seeds s with s // seed_block == b)
    batch_width_milli : width of a threshold batch in thousandths
    """

    samples: tuple[str, ...]
    sizes: dict[str, tuple[int, ...]]
    seeds: tuple[int, ...]
    thresholds_milli: tuple[int, ...]
    seed_block: int
    batch_width_milli: int

    @property
    def thresholds(self) -> np.ndarray:
        """The threshold grid f/<F> as float64 (each the nearest double to a thousandth)."""
        return np.array(self.thresholds_milli, dtype=np.int64) / THRESHOLD_RESOLUTION

    @property
    def all_sizes(self) -> tuple[int, ...]:
        """Every N used by some sample, ascending."""
        return tuple(sorted({n for sizes in self.sizes.values() for n in sizes}))

    def packings(self) -> list[tuple[str, int, int]]:
        """Every (sample, N, seed) that is simulated."""
        return [(s, n, seed) for s in self.samples for n in self.sizes[s] for seed in self.seeds]

    def seed_blocks(self) -> dict[int, tuple[int, ...]]:
        """Seed block index -> seeds in it."""
        blocks: dict[int, list[int]] = {}
        for seed in self.seeds:
            blocks.setdefault(seed // self.seed_block, []).append(seed)
        return {b: tuple(s) for b, s in sorted(blocks.items())}

    def batches(self) -> dict[str, tuple[int, ...]]:
        """Threshold batch label -> thresholds (thousandths) in it."""
        batches: dict[int, list[int]] = {}
        for milli in self.thresholds_milli:
            batches.setdefault(batch_index(milli, self.batch_width_milli), []).append(milli)
        return {
            batch_label(b, self.batch_width_milli): tuple(m) for b, m in sorted(batches.items())
        }

    def metric_jobs(self) -> list[tuple[str, int, int, str]]:
        """Every (sample, N, seed block, threshold batch) metric job."""
        return [
            (s, n, block, batch)
            for s in self.samples
            for n in self.sizes[s]
            for block in self.seed_blocks()
            for batch in self.batches()
        ]

    def missing_combinations(self) -> list[tuple[str, int]]:
        """(sample, N) pairs of the dataset's cube that the study does not run."""
        return [(s, n) for s in self.samples for n in self.all_sizes if n not in self.sizes[s]]


def _require_int(value: Any, key: str, minimum: int) -> int:
    if isinstance(value, bool) or not isinstance(value, int):
        raise StudyConfigError(f"{key}: expected an integer >= {minimum}, got {value!r}")
    if value < minimum:
        raise StudyConfigError(f"{key}: expected an integer >= {minimum}, got {value!r}")
    return value


def _require_mapping(config: Mapping[str, Any], key: str) -> Mapping[str, Any]:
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


def _preset_overrides(config: Mapping[str, Any]) -> Mapping[str, Any]:
    """The DEM parameters of the chosen preset (``presets[preset]``, default preset paper)."""
    presets = _require_mapping(config, "presets")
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
    samples = _require_mapping(config, "samples")
    if sample not in samples:
        raise StudyConfigError(
            f"samples: unknown sample {sample!r} (defined samples: {', '.join(map(str, samples))})"
        )
    base = dict(_require_mapping(config, "dem"))
    base.update(_preset_overrides(config))
    overrides = samples[sample] or {}
    if not isinstance(overrides, Mapping):
        raise StudyConfigError(f"samples.{sample}: expected a mapping of DEM parameters")
    return base, dict(overrides)


def simulation_parameters(config: Mapping[str, Any], sample: str):
    """The ``granet.dem.SimulationParameters`` of ``sample`` under ``config``.

    Errors of ``granet.dem.sample_parameters`` (unknown key, wrong type, out-of-range value) are
    re-raised as :class:`StudyConfigError` naming the config block they came from.
    """
    from granet.dem import sample_parameters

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


def study_design(config: Mapping[str, Any], check_parameters: bool = True) -> StudyDesign:
    """Check a study config and return its design.

    The semantic check that complements the JSON schema: every sample in ``sizes`` is defined in
    ``samples``; sizes are positive integers; seeds are non-negative integers (or a count);
    thresholds are exact thousandths in order; the preset exists; the workflow knobs are valid; and,
    with ``check_parameters``, ``granet.dem.sample_parameters`` accepts every sample that is run
    (so a misspelled or out-of-range DEM parameter stops the workflow before any job runs).

    Parameters
    ----------
    config : the parsed config (``config.yaml`` plus overrides)
    check_parameters : also resolve each sample's DEM parameters (needs ``granet.dem``)

    Returns
    -------
    StudyDesign

    Raises
    ------
    StudyConfigError naming the offending key and the expected form.
    """
    check_top_level_keys(config, CONFIG_KEYS, "config")
    samples = _require_mapping(config, "samples")
    if not samples:
        raise StudyConfigError("samples: expected at least one sample, e.g. {A: {}}")
    sizes_config = _require_mapping(config, "sizes")
    if not sizes_config:
        raise StudyConfigError("sizes: expected a mapping sample -> list of N, e.g. {A: [512]}")
    sizes: dict[str, tuple[int, ...]] = {}
    for sample, values in sizes_config.items():
        if sample not in samples:
            raise StudyConfigError(
                f"sizes.{sample}: unknown sample {sample!r} (expected one of the samples "
                f"defined under samples: {', '.join(map(str, samples))})"
            )
        if not isinstance(values, list) or not values:
            raise StudyConfigError(f"sizes.{sample}: expected a non-empty list of integers N >= 1")
        checked = [_require_int(n, f"sizes.{sample}[{i}]", 1) for i, n in enumerate(values)]
        if len(set(checked)) != len(checked):
            raise StudyConfigError(f"sizes.{sample}: repeated N in {values!r}")
        sizes[str(sample)] = tuple(sorted(checked))
    ordered_samples = tuple(str(s) for s in samples if s in sizes)

    seeds_config = config.get("seeds", 20)
    if isinstance(seeds_config, list):
        seeds = [_require_int(s, f"seeds[{i}]", 0) for i, s in enumerate(seeds_config)]
        if not seeds or len(set(seeds)) != len(seeds):
            raise StudyConfigError("seeds: expected a non-empty list of distinct integers >= 0")
    else:
        seeds = list(range(_require_int(seeds_config, "seeds", 1)))

    thresholds = threshold_grid(config.get("thresholds", {}))

    workflow = dict(WORKFLOW_DEFAULTS)
    workflow_config = _require_mapping(config, "workflow")
    unknown = sorted(set(workflow_config) - set(WORKFLOW_DEFAULTS))
    if unknown:
        raise StudyConfigError(
            f"workflow: unknown key(s) {', '.join(map(repr, unknown))} (expected some of "
            f"{', '.join(WORKFLOW_DEFAULTS)})"
        )
    workflow.update(workflow_config)
    seed_block = _require_int(workflow["seed_block"], "workflow.seed_block", 1)
    width = threshold_to_milli(workflow["threshold_batch_width"], "workflow.threshold_batch_width")
    if width <= 0:
        raise StudyConfigError("workflow.threshold_batch_width: expected a width > 0")

    design = StudyDesign(
        samples=ordered_samples,
        sizes={s: sizes[s] for s in ordered_samples},
        seeds=tuple(sorted(seeds)),
        thresholds_milli=tuple(int(t) for t in thresholds),
        seed_block=seed_block,
        batch_width_milli=width,
    )
    figure_packing(config, design)  # checks workflow.figure_packing
    _preset_overrides(config)  # the preset is checked even when no parameters are resolved
    if check_parameters:
        for sample in design.samples:
            simulation_parameters(config, sample)
    return design


def figure_packing(config: Mapping[str, Any], design: StudyDesign) -> tuple[str, int, int]:
    """The (sample, N, seed) drawn in Fig. 1: ``workflow.figure_packing`` or, by default, the
    first sample at its largest N with the first seed."""
    choice = (config.get("workflow") or {}).get("figure_packing")
    if choice is None:
        sample = design.samples[0]
        return sample, design.sizes[sample][-1], design.seeds[0]
    if not isinstance(choice, Mapping) or set(choice) != {"sample", "size", "seed"}:
        raise StudyConfigError(
            "workflow.figure_packing: expected {sample: A, size: 2048, seed: 0} or null"
        )
    sample, size, seed = choice["sample"], choice["size"], choice["seed"]
    if sample not in design.sizes:
        raise StudyConfigError(f"workflow.figure_packing.sample: {sample!r} is not run")
    if size not in design.sizes[sample]:
        raise StudyConfigError(
            f"workflow.figure_packing.size: sample {sample} is not run at N = {size!r}"
        )
    if seed not in design.seeds:
        raise StudyConfigError(f"workflow.figure_packing.seed: seed {seed!r} is not run")
    return str(sample), int(size), int(seed)


def config_record(config: Mapping[str, Any]) -> str:
    """The config as a YAML string (plain types, key order kept): the dataset's ``config`` attribute
    and the ``gather`` rule's param."""
    return yaml.safe_dump(_plain(config), sort_keys=False)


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
    try:
        import jsonschema

        with open(schema_path) as handle:
            schema = yaml.safe_load(handle)
        validator = jsonschema.Draft202012Validator(schema)
        errors = sorted(validator.iter_errors(_plain(config)), key=lambda e: list(e.path))
    except Exception:  # the schema library is an optional extra of snakemake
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


# --------------------------------------------------------------------------------------------------
# metric blocks


def block_from_metrics(
    metrics: Sequence[xr.Dataset], seeds: Sequence[int], sample: str, n: int
) -> xr.Dataset:
    """Stack per-packing metric datasets (``granet.network.analyze_packing`` output) along ``seed``.

    The per-packing attributes listed in :data:`PACKING_QUANTITIES` (packing fraction, wall
    pressure, <F>, ...) become variables along ``seed``; those in
    :data:`REQUIRED_PACKING_QUANTITIES` must be present. Attributes equal in every packing
    (analysis options, fit ranges) are kept.

    Parameters
    ----------
    metrics : one dataset per packing, all with the same thresholds and distribution grids
    seeds : the seed of each packing
    sample, n : the sample and size they belong to (stored as attributes)

    Returns
    -------
    xr.Dataset with dims (seed, f, k, s, l_B, R) as present in the inputs.
    """
    if len(metrics) != len(seeds) or not metrics:
        raise ValueError("block_from_metrics: expected one metric dataset per seed (at least one)")
    parts = []
    for ds, seed in zip(metrics, seeds, strict=True):
        ds = ds.copy()
        n_bulk = ds.attrs.get("n_bulk")
        if n_bulk is not None and int(n_bulk) != int(n):
            raise ValueError(
                f"metrics of {sample} seed {seed}: n_bulk = {n_bulk}, but the block is N = {n}"
            )
        for name, (attr, units, long_name) in PACKING_QUANTITIES.items():
            if attr not in ds.attrs:
                if name in REQUIRED_PACKING_QUANTITIES:
                    raise ValueError(
                        f"metrics of {sample} N={n} seed {seed}: attribute {attr!r} missing "
                        f"(needed for {name})"
                    )
                continue
            ds[name] = xr.DataArray(
                np.float64(ds.attrs[attr]),
                attrs={"units": units, "long_name": long_name},
            )
        parts.append(ds.expand_dims(seed=[int(seed)]))
    common = {
        key: value
        for key, value in parts[0].attrs.items()
        if not key.startswith("packing_")
        and key not in ("mean_force", "n_bulk", "source", "granet_kind")
        and all(_attr_equal(p.attrs.get(key), value) for p in parts[1:])
    }
    # "override": variables keep their attributes (units, long_name); dataset attrs set below
    block = xr.concat(parts, dim="seed", combine_attrs="override", join="exact")
    block.attrs = common
    block.attrs.update(sample=str(sample), N=int(n))
    block = block.assign_coords(seed=block["seed"].astype(np.int32))
    for var in block.data_vars.values():
        if var.dtype.kind == "f":
            var.attrs["allow_nan"] = 1
    return block


def _attr_equal(a: Any, b: Any) -> bool:
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):
        return a == b


def analyze_block(
    packing_paths: Sequence[str | os.PathLike],
    seeds: Sequence[int],
    thresholds: Iterable[float],
    sample: str,
    n: int,
) -> xr.Dataset:
    """Network metrics of several packings of one sample and size over a batch of thresholds.

    Calls ``granet.network.analyze_packing(path, thresholds)`` for each packing and stacks the
    results with :func:`block_from_metrics`.

    Parameters
    ----------
    packing_paths : packing files (``granet.io.write_packing`` format), one per seed
    seeds : their seeds
    thresholds : f/<F> values
    sample, n : sample name and number of bulk grains

    Returns
    -------
    xr.Dataset with a ``seed`` dim in front of the metric dims.
    """
    from granet.network import analyze_packing

    values = np.asarray(list(thresholds), dtype=np.float64)
    metrics = [analyze_packing(path, values) for path in packing_paths]
    return block_from_metrics(metrics, seeds, sample, n)


def write_block(block: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write a metric block atomically (``granet.io.write_metrics``)."""
    return write_metrics(block, path)


# --------------------------------------------------------------------------------------------------
# gathering


def _load_block(path: str | os.PathLike) -> xr.Dataset:
    block = load_metrics(path)
    if "seed" not in block.dims:
        # a single packing's metrics (granet analyze): sample, N and seed from its attributes
        missing = [k for k in ("packing_sample", "packing_seed", "n_bulk") if k not in block.attrs]
        if missing:
            raise ValueError(
                f"{path}: a metrics file without a seed dim needs attribute(s) {', '.join(missing)}"
            )
        return block_from_metrics(
            [block],
            [int(block.attrs["packing_seed"])],
            str(block.attrs["packing_sample"]),
            int(block.attrs["n_bulk"]),
        )
    for key in ("sample", "N"):
        if key not in block.attrs:
            raise ValueError(f"{path}: a metric block needs attribute {key!r}")
    if "f" not in block.dims:  # (it has a seed dim: the branch above took the others)
        raise ValueError(f"{path}: a metric block needs dims seed and f, has {dict(block.sizes)}")
    return block


def _combine_group(blocks: list[xr.Dataset], label: str) -> xr.Dataset:
    """Blocks of one (sample, N): concatenate threshold batches along f, then seed blocks."""
    by_seeds: dict[tuple[int, ...], list[xr.Dataset]] = {}
    for block in blocks:
        by_seeds.setdefault(tuple(int(s) for s in block["seed"].values), []).append(block)
    seed_parts = []
    f_grids = set()
    for seeds, parts in sorted(by_seeds.items()):
        parts = sorted(parts, key=lambda b: float(b["f"].min()))
        joined = xr.concat(
            parts,
            dim="f",
            data_vars="minimal",
            coords="minimal",
            compat="equals",
            join="exact",
            combine_attrs="drop_conflicts",
        )
        f_values = joined["f"].values
        if np.any(np.diff(f_values) <= 0):
            raise ValueError(f"{label} seeds {seeds}: overlapping threshold batches")
        f_grids.add(tuple(np.round(f_values * THRESHOLD_RESOLUTION).astype(np.int64)))
        seed_parts.append(joined)
    if len(f_grids) != 1:
        raise ValueError(f"{label}: seed blocks were analysed on different threshold grids")
    group = xr.concat(
        seed_parts, dim="seed", join="exact", combine_attrs="drop_conflicts", data_vars="all"
    )
    if np.any(np.diff(group["seed"].values) <= 0):
        group = group.sortby("seed")
        if np.any(np.diff(group["seed"].values) == 0):
            raise ValueError(f"{label}: a seed appears in two blocks")
    return group


def _largest_nonzero_size(groups: Iterable[xr.Dataset]) -> int:
    largest = 1
    for group in groups:
        if "cluster_size_distribution" in group and "s" in group.dims:
            counts = group["cluster_size_distribution"].fillna(0).values
            axis = group["cluster_size_distribution"].dims.index("s")
            other = tuple(a for a in range(counts.ndim) if a != axis)
            nonzero = np.flatnonzero(np.any(counts != 0, axis=other))
            if nonzero.size:
                largest = max(largest, int(group["s"].values[nonzero[-1]]))
    return largest


def seed_mean_sem(values: xr.DataArray) -> tuple[xr.DataArray, xr.DataArray]:
    """Mean over ``seed`` and its standard error, ignoring NaN seeds.

    mean = (1/n) Σ x_i ; sem = sqrt(Σ (x_i - mean)² / (n - 1)) / sqrt(n), with n the number of
    finite seeds (sem is NaN where n < 2, mean is NaN where n = 0).
    """
    count = values.notnull().sum("seed")
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", RuntimeWarning)
        mean = values.mean("seed", skipna=True)
        std = values.std("seed", ddof=1, skipna=True)
    sem = (std / np.sqrt(count)).where(count >= 2)
    return mean.where(count >= 1), sem


def gather(
    block_paths: Sequence[str | os.PathLike],
    config: Mapping[str, Any] | None = None,
) -> xr.Dataset:
    """Combine metric block files into the study dataset.

    Parameters
    ----------
    block_paths : files written by :func:`write_block` (one sample and N, some seeds, some
        thresholds)
    config : the study config; stored as a YAML attribute, and its design (samples, sizes, seeds,
        thresholds) must match the blocks exactly. Without it the design is taken from the blocks.

    Returns
    -------
    xr.Dataset with coordinates sample, N, seed, f (f/<F>), f_milli (f in exact thousandths) and the
    distribution coordinates k, s, l_B, R; every per-seed variable ``x(sample, N, seed, ...)`` with
    ``x_mean`` and ``x_sem`` over seeds beside it; ``run(sample, N)`` = 1 where the study runs that
    combination (NaN elsewhere, listed in the attribute ``missing_combinations``). ``s`` is cut at
    the largest cluster size with a nonzero count anywhere (n(s) = 0 beyond).
    """
    if not block_paths:
        raise ValueError("gather: no metric block files given")
    groups_in: dict[tuple[str, int], list[xr.Dataset]] = {}
    for path in block_paths:
        block = _load_block(path)
        groups_in.setdefault((str(block.attrs["sample"]), int(block.attrs["N"])), []).append(block)
    groups = {
        key: _combine_group(parts, f"{key[0]} N={key[1]}") for key, parts in groups_in.items()
    }

    design = study_design(config, check_parameters=False) if config is not None else None
    if design is not None:
        expected = {(s, n) for s in design.samples for n in design.sizes[s]}
        if set(groups) != expected:
            missing = sorted(expected - set(groups))
            extra = sorted(set(groups) - expected)
            raise ValueError(
                f"gather: blocks do not match the config (missing {missing}, unexpected {extra})"
            )
        samples = list(design.samples)
        sizes = list(design.all_sizes)
        seeds = list(design.seeds)
        f_milli = np.array(design.thresholds_milli, dtype=np.int64)
    else:
        samples = list(dict.fromkeys(s for s, _ in sorted(groups)))
        sizes = sorted({n for _, n in groups})
        seeds = sorted({int(s) for g in groups.values() for s in g["seed"].values})
        f_milli = np.array(
            sorted(
                {
                    int(v)
                    for g in groups.values()
                    for v in np.round(g["f"].values * THRESHOLD_RESOLUTION)
                }
            ),
            dtype=np.int64,
        )
    for (sample, n), group in groups.items():
        group_seeds = [int(s) for s in group["seed"].values]
        group_f = np.round(group["f"].values * THRESHOLD_RESOLUTION).astype(np.int64)
        if group_seeds != seeds:
            raise ValueError(
                f"gather: {sample} N={n} has seeds {group_seeds}, the study has {seeds}"
            )
        if not np.array_equal(group_f, f_milli):
            raise ValueError(
                f"gather: {sample} N={n} was analysed at other thresholds than the study's grid"
            )

    s_max = _largest_nonzero_size(groups.values())
    f_values = f_milli / THRESHOLD_RESOLUTION
    cube_parts = []
    for (sample, n), group in sorted(
        groups.items(), key=lambda kv: (samples.index(kv[0][0]), kv[0][1])
    ):
        group = group.assign_coords(f=f_values)
        if "s" in group.dims:
            group = group.reindex(s=np.arange(1, s_max + 1), fill_value=0.0)
        # float64 everywhere so that absent combinations can be NaN (counts included)
        group = group.map(
            lambda v: v.astype(np.float64) if v.dtype.kind in "iufb" else v, keep_attrs=True
        )
        cube_parts.append(group.expand_dims(sample=[sample], N=[n]))
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        cube = xr.merge(cube_parts, join="outer", compat="no_conflicts", combine_attrs="override")
    cube = cube.reindex(sample=samples, N=sizes)
    # keep the metric variables' attributes (units, long_name) from the first block
    reference = cube_parts[0]
    ordered = xr.Dataset()
    for name in reference.data_vars:
        per_seed = cube[name].transpose("sample", "N", "seed", ...).astype(np.float64)
        per_seed.attrs = {k: v for k, v in reference[name].attrs.items() if k != "allow_nan"}
        per_seed.attrs["allow_nan"] = 1
        mean, sem = seed_mean_sem(per_seed)
        ordered[name] = per_seed
        ordered[f"{name}_mean"] = mean.assign_attrs(
            {**per_seed.attrs, "long_name": f"{per_seed.attrs.get('long_name', name)}, seed mean"}
        )
        ordered[f"{name}_sem"] = sem.assign_attrs(
            {
                **per_seed.attrs,
                "long_name": f"{per_seed.attrs.get('long_name', name)}, standard error of the "
                "seed mean",
            }
        )
    run = np.zeros((len(samples), len(sizes)), dtype=np.int8)
    for sample, n in groups:
        run[samples.index(sample), sizes.index(n)] = 1
    ordered["run"] = xr.DataArray(
        run,
        dims=("sample", "N"),
        attrs={"long_name": "1 where the study runs this sample at this N, else 0", "units": "1"},
    )
    ordered = ordered.assign_coords(
        sample=np.array(samples, dtype=str),
        N=np.array(sizes, dtype=np.int32),
        seed=np.array(seeds, dtype=np.int32),
        f=f_values.astype(np.float64),
        f_milli=("f", f_milli.astype(np.int32)),
    )
    for dim in DISTRIBUTION_DIMS:
        if dim in cube.coords:
            values = cube[dim].values
            dtype = np.int32 if dim in ("k", "s") else values.dtype
            ordered = ordered.assign_coords({dim: values.astype(dtype)})
    _coordinate_attrs(ordered)
    missing = [(s, n) for s in samples for n in sizes if (s, n) not in groups]
    ordered.attrs = {
        "title": "Contact networks of 2D granular packings: study dataset",
        "reference": "R. Arévalo, I. Zuriguel, D. Maza, Topological properties of the contact "
        "network of granular packings (2007)",
        "conventions": "x(sample, N, seed, ...) per seed; x_mean and x_sem over seeds; NaN where "
        "undefined or not run",
        "missing_combinations": ", ".join(f"{s}/N={n}" for s, n in missing) or "none",
        "granet_version": __version__,
        "git_commit": git_commit(),
        "package_versions": package_versions(),
        "max_cluster_size_stored": int(s_max),
    }
    common = _common_attrs(cube_parts)
    ordered.attrs.update({f"metrics_{k}": v for k, v in common.items()})
    if config is not None:
        ordered.attrs["config"] = config_record(config)
        ordered.attrs["preset"] = str(config.get("preset", "paper"))
    return ordered


def _common_attrs(parts: Sequence[xr.Dataset]) -> dict[str, Any]:
    first = parts[0].attrs
    return {
        k: v
        for k, v in first.items()
        if k not in ("sample", "N", "granet_kind")
        and all(_attr_equal(p.attrs.get(k), v) for p in parts[1:])
    }


def _coordinate_attrs(ds: xr.Dataset) -> None:
    units = {
        "sample": ("sample name (see config samples)", None),
        "N": ("number of bulk grains", "1"),
        "seed": ("simulation seed", "1"),
        "f": ("force threshold f/<F>: contacts with normal force > f <F> are edges", "1"),
        "f_milli": ("force threshold f/<F> in exact thousandths", "1e-3"),
        "k": ("degree (contacts per node)", "1"),
        "s": ("cluster size (nodes)", "1"),
        "l": ("geodesic (chemical) distance of the cluster-growing mass profile", "edges"),
        "l_B": ("box size of the box covering (chemical distance)", "edges"),
        "R": ("radius of the mass-dimension circles", "d"),
    }
    for name, (long_name, unit) in units.items():
        if name in ds.coords:
            ds[name].attrs["long_name"] = long_name
            if unit is not None:
                ds[name].attrs["units"] = unit
            # coordinates are never missing: no _FillValue
            ds[name].encoding["_FillValue"] = None


def _plain(value: Any) -> Any:
    """Config values as plain YAML-serialisable Python objects."""
    if isinstance(value, Mapping):
        return {str(k): _plain(v) for k, v in value.items()}
    if isinstance(value, list | tuple):
        return [_plain(v) for v in value]
    if isinstance(value, np.generic):
        return value.item()
    return value


def package_versions() -> str:
    """Versions of the packages that shape the results, as ``name=version`` joined by ``; ``."""
    names = ("numpy", "numba", "networkx", "xarray", "netCDF4", "matplotlib", "snakemake", "scipy")
    found = []
    for name in names:
        try:
            found.append(f"{name}={metadata.version(name)}")
        except metadata.PackageNotFoundError:
            continue
    import platform

    found.append(f"python={platform.python_version()}")
    return "; ".join(found)


def dataset_encoding(ds: xr.Dataset) -> dict[str, dict[str, Any]]:
    """The explicit netCDF encoding of every variable and coordinate of the study dataset.

    Floats: float64 with NaN as _FillValue; integers: their own dtype (int32, int8) and no fill
    value (they are never missing); coordinates: no fill value. Data variables are compressed with
    zlib level 4 and shuffle.
    """
    encoding: dict[str, dict[str, Any]] = {}
    for name, var in ds.variables.items():
        kind = var.dtype.kind
        if kind not in "iuf":
            continue
        entry: dict[str, Any] = {"dtype": var.dtype.name}
        entry["_FillValue"] = np.nan if kind == "f" and name in ds.data_vars else None
        if name in ds.data_vars and var.ndim > 0:
            entry.update(zlib=True, complevel=4, shuffle=True)
        encoding[str(name)] = entry
    return encoding


def write_dataset(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write the study dataset atomically (``granet.io.write_netcdf_atomic``), kind
    ``granet-study``, with the explicit encoding of :func:`dataset_encoding`."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = DATASET_KIND
    for name, entry in dataset_encoding(ds).items():
        ds[name].encoding = dict(entry)
    # compress=False: the encoding set on the variables (compression included) is used as is
    return write_netcdf_atomic(ds, path, compress=False)


def open_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Read a study dataset fully into memory (the file is closed on return)."""
    with xr.open_dataset(path) as ds:
        return ds.load()


# --------------------------------------------------------------------------------------------------
# synthetic metrics (tests and figure previews)


def synthetic_metrics(
    n: int,
    seed: int,
    thresholds: Iterable[float],
    packing_fraction: float = 0.84,
) -> xr.Dataset:
    """A metric dataset with the layout of ``granet.network.analyze_packing`` and plausible curves.

    Model curves (not physics, only shapes resembling the paper's figures, with seed noise): mean
    degree 3.6 e^{-1.2 f}; node fraction 0.95 for f <= 1, then 0.95 e^{-1.9 (f-1)}; largest
    cluster fraction a logistic step at f = 1; cluster sizes n(s) ∝ s^{-α(f)}; triangles
    ∝ e^{-4 f}. Used by tests of gathering and figures, which must not depend on the DEM engine.

    Parameters
    ----------
    n : number of bulk grains
    seed : seed of the noise
    thresholds : f/<F> values
    packing_fraction : the packing attribute to report

    Returns
    -------
    xr.Dataset with dims f, k (0..16), s (1..n), l_B (1..25), R (20 radii) and the attributes
    mean_force, n_bulk, packing_packing_fraction, packing_wall_pressure, packing_seed.
    """
    # packing-level values from the seed alone; noise along f a fixed function of (f, seed), so that
    # any split of the thresholds into batches gives the same values
    rng = np.random.default_rng([int(n), int(seed)])
    f = np.asarray(list(thresholds), dtype=np.float64)
    k = np.arange(17)
    s = np.arange(1, n + 1)
    l_b = np.arange(1, 26)
    radius = np.geomspace(1.0, math.sqrt(n), 20)
    noise = 1.0 + 0.02 * np.sin(37.0 * f + 1.3 * seed + 0.01 * n)
    mean_degree = 3.6 * np.exp(-1.2 * f) * noise
    degree = np.exp(-((k[None, :] - mean_degree[:, None]) ** 2) / 1.5)
    degree /= degree.sum(axis=1, keepdims=True)
    node_fraction = np.where(f <= 1, 0.95 - 0.1 * f, 0.85 * np.exp(-1.9 * (f - 1))) * noise
    largest = node_fraction / (1 + np.exp((f - 1.0) / 0.08))
    alpha = 1.9 + 0.6 * (f - 1.5) ** 2
    sizes = s[None, :].astype(np.float64) ** (-alpha[:, None]) * node_fraction[:, None] * 0.1
    sizes[:, 40:] = 0.0  # finite clusters stay small
    sizes[f < 0.2, 10:] = 0.0
    mean_cluster = 1 + 3 * np.exp(-((f - 1.2) ** 2) / 0.1) * noise
    geodesic = (1 + 0.5 * np.exp(-((f - 1.0) ** 2) / 0.05)) * np.exp(-0.3 * f) * noise
    triangles = np.round(0.05 * n * np.exp(-4 * f) * noise)
    triangles[f >= 1.5] = 0
    dimension = np.where(f <= 1.1, 1.8 + 0.05 * f, np.nan) * noise
    dims_f = ("f",)
    variables = {
        "mean_degree": (dims_f, mean_degree, "1"),
        "degree_distribution": (("f", "k"), degree, "1"),
        "geodesic_distance": (dims_f, geodesic * math.sqrt(n) / 2, "1"),
        "geodesic_distance_largest": (dims_f, geodesic * math.sqrt(n) / 2, "1"),
        "geodesic_distance_norm": (dims_f, geodesic, "1"),
        "diameter": (dims_f, 1.2 * geodesic * math.sqrt(2 * n), "1"),
        "diameter_largest": (dims_f, 1.2 * geodesic * math.sqrt(2 * n), "1"),
        "diameter_norm": (dims_f, 1.2 * geodesic, "1"),
        "node_fraction": (dims_f, node_fraction, "1"),
        "largest_cluster_fraction": (dims_f, largest, "1"),
        "cluster_count": (dims_f, np.round(1 + n * 0.1 * np.exp(-((f - 1.3) ** 2))), "1"),
        "cluster_size_distribution": (("f", "s"), sizes, "1"),
        "mean_cluster_size": (dims_f, mean_cluster, "1"),
        "mean_cluster_size_weighted": (dims_f, 1.5 * mean_cluster, "1"),
        "cluster_exponent": (dims_f, np.where(f >= 1, alpha, np.nan), "1"),
        "cluster_exponent_err": (dims_f, np.where(f >= 1, 0.05, np.nan), "1"),
        "triangles": (dims_f, triangles, "1"),
        "clustering": (dims_f, 0.1 * np.exp(-4 * f), "1"),
        "transitivity": (dims_f, 0.1 * np.exp(-4 * f), "1"),
        "mass_dimension": (dims_f, dimension, "1"),
        "mass_dimension_err": (dims_f, np.where(np.isfinite(dimension), 0.02, np.nan), "1"),
        "box_dimension": (dims_f, dimension * 0.98, "1"),
        "box_dimension_err": (dims_f, np.where(np.isfinite(dimension), 0.02, np.nan), "1"),
        "box_count": (
            ("f", "l_B"),
            n * node_fraction[:, None] * l_b[None, :].astype(float) ** -1.8,
            "1",
        ),
        "mass_profile": (("f", "R"), radius[None, :] ** 1.8 * node_fraction[:, None], "1"),
        "weak_degree_distribution": (("k",), np.exp(-((k - 2.6) ** 2) / 1.2), "1"),
        "strong_degree_distribution": (("k",), np.exp(-((k - 2.0) ** 2) / 1.0), "1"),
        "weak_fraction": ((), 0.6 + 0.01 * rng.standard_normal(), "1"),
        "strong_fraction": ((), 0.4 + 0.01 * rng.standard_normal(), "1"),
    }
    data = {}
    for name, (dims, values, units) in variables.items():
        values = np.asarray(values, dtype=np.float64)
        if name.endswith("_degree_distribution"):
            values = values / values.sum()
        data[name] = xr.DataArray(
            values, dims=dims, attrs={"units": units, "long_name": name, "allow_nan": 1}
        )
    ds = xr.Dataset(data, coords={"f": f, "k": k, "s": s, "l_B": l_b, "R": radius})
    ds.attrs = {
        "mean_force": 1.0 + 0.01 * rng.standard_normal(),
        "n_bulk": int(n),
        "source": f"synthetic-{n}-{seed}",
        "packing_packing_fraction": packing_fraction + 0.002 * rng.standard_normal(),
        "packing_wall_pressure": 10.0 + 0.1 * rng.standard_normal(),
        "packing_seed": int(seed),
        "fit_range_cluster_exponent": "1 <= s <= 40",
    }
    return ds
