"""What the study runs: samples, sizes, seeds, the threshold grid, seed blocks and batches.

:func:`study_design` checks a config (the semantic check that follows the JSON schema) and returns
a :class:`StudyDesign`; the workflow (``workflow/rules/common.smk``) builds its jobs from it: one
packing per (sample, N, seed), one metric job per (sample, N, seed block, threshold batch).
"""

from __future__ import annotations

import dataclasses
from collections.abc import Mapping
from typing import Any

import numpy as np

from granet.study.config import (
    CONFIG_KEYS,
    WORKFLOW_DEFAULTS,
    StudyConfigError,
    check_top_level_keys,
    preset_overrides,
    require_int,
    require_mapping,
    simulation_parameters,
)
from granet.thresholds import (
    THRESHOLD_RESOLUTION,
    ThresholdError,
    parse_thresholds,
    threshold_milli,
    threshold_to_milli,
)

__all__ = ["StudyDesign", "batch_index", "batch_label", "figure_packing", "study_design"]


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
        checked = [require_int(n, f"sizes.{sample}[{i}]", 1) for i, n in enumerate(values)]
        if len(set(checked)) != len(checked):
            raise StudyConfigError(f"sizes.{sample}: repeated N in {values!r}")
        sizes[str(sample)] = tuple(sorted(checked))
    ordered_samples = tuple(str(s) for s in samples if s in sizes)

    seeds_config = config.get("seeds", 20)
    if isinstance(seeds_config, list):
        seeds = [require_int(s, f"seeds[{i}]", 0) for i, s in enumerate(seeds_config)]
        if not seeds or len(set(seeds)) != len(seeds):
            raise StudyConfigError("seeds: expected a non-empty list of distinct integers >= 0")
    else:
        seeds = list(range(require_int(seeds_config, "seeds", 1)))

    try:
        thresholds = threshold_milli(parse_thresholds(require_mapping(config, "thresholds")))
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

    design = StudyDesign(
        samples=ordered_samples,
        sizes={s: sizes[s] for s in ordered_samples},
        seeds=tuple(sorted(seeds)),
        thresholds_milli=tuple(int(t) for t in thresholds),
        seed_block=seed_block,
        batch_width_milli=width,
    )
    figure_packing(config, design)  # checks workflow.figure_packing
    preset_overrides(config)  # the preset is checked even when no parameters are resolved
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
