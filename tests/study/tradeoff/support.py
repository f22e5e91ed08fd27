"""Support for the trade-study tests: a small grid and synthetic (setting, N) points."""

from __future__ import annotations

from granet.study.tradeoff.measure import point_dataset

THRESHOLDS = {"ranges": [{"start": 0.0, "stop": 2.0, "step": 0.25}], "values": []}


def grid(**changes):
    """A trade-study config of sample A at N = 64, 128 with three seeds, updated by changes."""
    config = {"sample": "A", "sizes": [64, 128], "seeds": 3, "thresholds": THRESHOLDS}
    config.update(changes)
    return config


def synthetic_point(setting, n, shift=0.0, spread=1.0, cpu=10.0, seeds=(0, 1, 2, 3, 4)):
    """A point whose headline q at seed s is base_q + shift + spread * (s - 2)."""
    base = {"mean_degree": 3.0, "p3": 0.3, "f_half": 1.1, "triangles_per_grain": 0.05,
            "box_dimension": 1.8, "packing_fraction": 0.8}  # fmt: skip
    records = []
    for seed in seeds:
        record = {q: v + shift + spread * 0.01 * (seed - 2) for q, v in base.items()}
        record.update(wall_seconds=2 * cpu, cpu_seconds=cpu, steps=1000 * cpu, jammed=1.0)
        records.append(record)
    return point_dataset(records, seeds, setting, n)
