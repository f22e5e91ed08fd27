"""What the study runs: samples, sizes, seeds, the threshold grid, seed blocks and batches.

:func:`study_design` checks a config (the semantic check that follows the JSON schema) and returns
a :class:`StudyDesign`; the workflow (``workflow/rules/common.smk``) builds its jobs from it: one
packing per (sample, N, seed), one metric job per (sample, N, seed block, threshold batch).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping, Sequence
from typing import Any

import numpy as np

from granet.dem.integrate import SimulationError
from granet.dem.placement import check_protocol_time_step
from granet.limits import check_count, check_seed
from granet.study.config import (
    CONFIG_KEYS,
    WORKFLOW_DEFAULTS,
    StudyConfigError,
    check_top_level_keys,
    coerce_config_numbers,
    contract_problems,
    plain_config,
    read_preset,
    require_int,
    require_mapping,
    results_folder,
    simulation_overrides,
    simulation_parameters,
    study_limits,
)
from granet.thresholds import (
    THRESHOLD_RESOLUTION,
    ThresholdError,
    parse_thresholds,
    threshold_milli,
    threshold_to_milli,
)

__all__ = [
    "StudyDesign",
    "batch_index",
    "batch_label",
    "check_preset_contract",
    "check_stable_time_step",
    "figure_packing",
    "study_design",
]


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
    results : the folder of the study's outputs, ``workflow.results`` normalised
        (:func:`granet.study.config.results_folder`)
    """

    samples: tuple[str, ...]
    sizes: dict[str, tuple[int, ...]]
    seeds: tuple[int, ...]
    thresholds_milli: tuple[int, ...]
    seed_block: int
    batch_width_milli: int
    results: str = WORKFLOW_DEFAULTS["results"]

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


def study_design(config: Mapping[str, Any], check_parameters: bool = True) -> StudyDesign:
    """Check a study config and return its design.

    The semantic check that complements the JSON schema: every sample in ``sizes`` is defined in
    ``samples``; sizes are positive integers; seeds are non-negative integers (or a count);
    thresholds are exact thousandths in order; the preset exists and, where it states a
    contract, covers every (sample, N) that is run (:func:`check_preset_contract`); the workflow
    knobs are valid, the results folder inside the project directory
    (:func:`granet.study.config.results_folder`);
    sizes, seeds, thresholds and the number of jobs are within the limits (``limits:``,
    :mod:`granet.limits`; counted before anything is generated); and, with ``check_parameters``,
    ``granet.dem.sample_parameters`` accepts every sample that is run and its time step is within
    the stability limit the simulation enforces (:func:`check_stable_time_step`), so that a
    misspelled, out-of-range or unstable DEM parameter stops the workflow before any job runs.

    Integers written as numeric strings (``seeds: 1e1``, a string in YAML 1.1) are read as
    numbers (:func:`granet.study.config.coerce_config_numbers`, on a copy: ``config`` is left as
    it is).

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
    config = plain_config(config)  # a copy, coerced: the caller's config is not changed
    coerce_config_numbers(config)
    limits = study_limits(config)
    samples = require_mapping(config, "samples")
    if not samples:
        raise StudyConfigError("samples: expected at least one sample, e.g. {A: {}}")
    sizes_config = require_mapping(config, "sizes")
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
        checked = []
        for i, n in enumerate(values):
            key = f"sizes.{sample}[{i}]"
            checked.append(_within(require_int(n, key, 1), limits, "max_grains", key))
        if len(set(checked)) != len(checked):
            raise StudyConfigError(f"sizes.{sample}: repeated N in {values!r}")
        sizes[str(sample)] = tuple(sorted(checked))
    ordered_samples = tuple(str(s) for s in samples if s in sizes)

    seeds_config = config.get("seeds", 20)
    if isinstance(seeds_config, list):
        _within(len(seeds_config), limits, "max_seeds", "seeds (the length of the list)")
        seeds = [_seed(s, f"seeds[{i}]") for i, s in enumerate(seeds_config)]
        if not seeds or len(set(seeds)) != len(seeds):
            raise StudyConfigError("seeds: expected a non-empty list of distinct integers >= 0")
    else:
        # counted before the seeds are generated: 10^9 seeds would take the job graph down
        count = _within(require_int(seeds_config, "seeds", 1), limits, "max_seeds", "seeds")
        seeds = list(range(count))

    try:
        grid = parse_thresholds(
            require_mapping(config, "thresholds"), limits["max_thresholds"], "limits.max_thresholds"
        )
        thresholds = threshold_milli(grid)
    except ThresholdError as exc:
        raise StudyConfigError(str(exc)) from exc

    workflow = dict(WORKFLOW_DEFAULTS)
    workflow_config = require_mapping(config, "workflow")
    unknown = sorted(set(workflow_config) - set(WORKFLOW_DEFAULTS))
    if unknown:
        raise StudyConfigError(
            f"workflow: unknown key(s) {', '.join(map(repr, unknown))} (expected some of "
            f"{', '.join(WORKFLOW_DEFAULTS)})"
        )
    workflow.update(workflow_config)
    seed_block = require_int(workflow["seed_block"], "workflow.seed_block", 1)
    try:
        width = threshold_to_milli(
            workflow["threshold_batch_width"], "workflow.threshold_batch_width"
        )
    except ThresholdError as exc:
        raise StudyConfigError(str(exc)) from exc
    if width <= 0:
        raise StudyConfigError("workflow.threshold_batch_width: expected a width > 0")
    results = results_folder(config)

    design = StudyDesign(
        samples=ordered_samples,
        sizes={s: sizes[s] for s in ordered_samples},
        seeds=tuple(sorted(seeds)),
        thresholds_milli=tuple(int(t) for t in thresholds),
        seed_block=seed_block,
        batch_width_milli=width,
        results=results,
    )
    # counted, not listed: seed_block 1 and a batch width of 0.001 could ask for 10^8 metric jobs
    runs = sum(len(design.sizes[s]) for s in design.samples)
    jobs = runs * (len(design.seeds) + len(design.seed_blocks()) * len(design.batches()))
    _within(jobs, limits, "max_jobs", "the number of jobs (simulations and metric jobs)")
    figure_packing(config, design)  # checks workflow.figure_packing
    # the preset is checked even when no parameters are resolved
    check_preset_contract(config, design)
    if check_parameters:
        for sample in design.samples:
            check_stable_time_step(config, sample, design.sizes[sample])
    return design


def check_preset_contract(config: Mapping[str, Any], design: StudyDesign) -> None:
    """Refuse a study whose preset's contract does not cover a (sample, N) it runs.

    A preset with a ``contract`` (``presets.<name>.contract``, granet.study.config.PresetContract)
    was verified by the speed/accuracy trade study at the samples and sizes it lists; run
    elsewhere it would give results whose error nobody measured, or measured too large. A preset
    without a contract (``paper``, or a plain mapping of DEM parameters) is not checked.

    Raises
    ------
    StudyConfigError listing, per sample, the sizes not covered and why: the measured bias of
    the refusal (quantity, bias, its interval, in seed SDs of the reference) or "not verified",
    and what to do instead.
    """
    preset = read_preset(config)
    cases = [(sample, n) for sample in design.samples for n in design.sizes[sample]]
    problems = contract_problems(preset, cases)
    contract = preset.contract
    if contract is None or not problems:  # a preset without a contract has no problems
        return
    placeholder = ""
    if contract.status == "placeholder":
        placeholder = (
            " Its numbers are PLACEHOLDERS, not measurements, until the trade study has run "
            "(snakemake --cores 2 tradeoff; results/tradeoff.md prints the contract to paste)."
        )
    lines = "\n".join(f"  - {line}" for line in problems)
    raise StudyConfigError(
        f"preset {preset.name} is not verified for every sample and size this config runs "
        f"(presets.{preset.name}.contract, from {contract.source}, {contract.seeds} seeds):\n"
        f"{lines}\nRun these samples with preset paper, or remove them from sizes.{placeholder}"
    )


def check_stable_time_step(config: Mapping[str, Any], sample: str, sizes: Sequence[int]) -> None:
    """Refuse a sample whose time step the simulation would refuse at one of its sizes.

    The test is the simulation's own (``granet.dem.integrate.check_time_step``, called by
    ``granet.dem.protocol.start_protocol``): dt <= stability_fraction · min(2/ω_max, 2/c_max)
    for the lightest bulk grain of the packing. Which discs a packing holds depends on N
    (exactly round(fraction_large · N) large ones, :func:`granet.dem.placement.bulk_radii`), so
    each N is tested (:func:`granet.dem.placement.check_protocol_time_step`).

    Parameters
    ----------
    config : the study config
    sample : a sample that is run
    sizes : its N

    Raises
    ------
    StudyConfigError naming the sample, N, the key that sets ``time_step`` (the sample's
    overrides, the preset or ``dem:``), the value and the limit; or one of
    :func:`granet.study.config.simulation_parameters` for parameters it refuses.
    """
    params = simulation_parameters(config, sample)
    for n in sorted(sizes):
        try:
            check_protocol_time_step(params, n)
        except SimulationError as exc:
            raise StudyConfigError(
                f"{_time_step_key(config, sample)} = {params.time_step!r} for sample {sample} at "
                f"N = {n}: {exc}"
            ) from exc


def _time_step_key(config: Mapping[str, Any], sample: str) -> str:
    """The config key that sets the time step of ``sample`` (the last of dem:, the preset, the
    preset's per-sample overrides, the sample's overrides that has one), e.g.
    ``presets.quick.time_step`` or ``presets.fast.overrides.time_step``."""
    base, overrides = simulation_overrides(config, sample)
    if "time_step" in overrides:
        return f"samples.{sample}.time_step"
    preset = read_preset(config)
    spec = require_mapping(config, "presets").get(preset.name) or {}
    if "time_step" in preset.samples.get(sample, {}):
        return f"presets.{preset.name}.samples.{sample}.time_step"
    if "time_step" in preset.overrides:
        inner = ".overrides" if "overrides" in spec else ""
        return f"presets.{preset.name}{inner}.time_step"
    if "time_step" in base:
        return "dem.time_step"
    return "time_step (the default of granet.dem.SimulationParameters)"


def _within(value: int, limits: Mapping[str, int], name: str, key: str) -> int:
    """``value`` checked against ``limits[name]`` (``granet.limits.check_count``, the knob
    ``limits.<name>``), its refusal as a StudyConfigError naming ``key``."""
    try:
        return check_count(value, limits[name], key, f"limits.{name}")
    except ValueError as exc:
        raise StudyConfigError(str(exc)) from exc


def _seed(value: Any, key: str) -> int:
    """A listed seed: an integer from 0 to 2^64 - 1 (``granet.limits.check_seed``)."""
    require_int(value, key, 0)
    try:
        return check_seed(value, key)
    except ValueError as exc:
        raise StudyConfigError(str(exc)) from exc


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
