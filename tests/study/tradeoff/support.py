"""Support for the trade-study tests: a small study config, a small grid and synthetic points."""

from __future__ import annotations

import copy
from pathlib import Path

from granet.study.tradeoff.measure import QUANTITIES, point_dataset

THRESHOLDS = {"ranges": [{"start": 0.0, "stop": 2.0, "step": 0.25}], "values": []}

#: the study config the grids are expanded on: samples A and C (its own friction), presets paper
#: and fast (with a per-sample override for C), the paper's DEM parameters by default
STUDY = {
    "dem": {"friction": 0.5},
    "samples": {"A": {}, "C": {"friction": 0.25}},
    "presets": {
        "paper": {},
        "fast": {
            "overrides": {"time_step": 2.0e-4, "kinetic_energy_tolerance": 1.0e-3},
            "samples": {"C": {"kinetic_energy_tolerance": 1.0e-4}},
        },
    },
}

#: each quantity's value at seed 2 of a synthetic point (the seeds spread around it)
BASE = {
    "mean_degree": 3.0, "node_fraction_f1": 0.55, "largest_cluster_f1": 0.45, "geodesic_f1": 1.3,
    "box_dimension": 1.6, "mass_dimension_f05": 1.8, "triangles_f05": 0.03,
    "packing_fraction": 0.8, "p3": 0.4, "f_half": 1.0, "triangles_per_grain": 0.1,
}  # fmt: skip


def study(**changes):
    """A deep copy of :data:`STUDY`, updated by changes."""
    config = copy.deepcopy(STUDY)
    config.update(changes)
    return config


def grid(**changes):
    """A trade-study config of sample A at N = 64, 128 with three seeds and the reference paper,
    updated by changes."""
    config = {"cases": {"A": [64, 128]}, "seeds": 3, "thresholds": THRESHOLDS}
    config.update(changes)
    return config


def synthetic_point(setting, sample, n, shift=0.0, spread=1.0, cpu=10.0, seeds=(0, 1, 2, 3, 4)):
    """A point whose quantity q at seed s is BASE[q] + shift + 0.01 * spread * (s - 2)."""
    assert set(BASE) == set(QUANTITIES)
    records = []
    for seed in seeds:
        record = {q: v + shift + spread * 0.01 * (seed - 2) for q, v in BASE.items()}
        record.update(wall_seconds=2 * cpu, cpu_seconds=cpu, steps=1000 * cpu, jammed=1.0)
        records.append(record)
    return point_dataset(records, seeds, setting, n, sample)


#: the repository root
ROOT = Path(__file__).resolve().parents[3]
