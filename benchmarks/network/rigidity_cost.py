"""CPU cost of the rigidity sweep of one packing: floppy modes at every force, rigid clusters at
the study's thresholds.

Per game (frictional (3, 3), frictionless (2, 3)), best and median of ``--repeats`` runs in CPU
seconds (the machine may be shared; the first, compiling call is not timed):

* curve: :func:`granet.network.rigidity.rigidity_sweep` without decompositions (the counts at
  every distinct force);
* curve + clusters: the same with the rigid-cluster decomposition at every threshold of the
  study's config.yaml grid (or ``--thresholds``);
* the file read (:func:`granet.network.graph.bulk_contacts`), timed apart.

Make the packing first (about a minute):

    PYTHONPATH=src .venv/bin/python -c "from granet.dem import sample_parameters; \\
        from granet.dem.protocol import simulate_packing; from granet.io import write_packing; \\
        write_packing(simulate_packing(sample_parameters('A'), 2048, seed=0), \\
        '/tmp/rigidity-A-2048-0.nc')"
    PYTHONPATH=src .venv/bin/python benchmarks/network/rigidity_cost.py \\
        --packing /tmp/rigidity-A-2048-0.nc
"""

from __future__ import annotations

import argparse
import json
import statistics
import time
from pathlib import Path

import numpy as np
import yaml

from granet.network.graph import bulk_contacts
from granet.network.rigidity import GAMES, rigidity_sweep
from granet.thresholds import threshold_grid

ROOT = Path(__file__).resolve().parents[2]


def study_thresholds() -> np.ndarray:
    """The threshold grid of the study's config.yaml, as f/<F> values."""
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    return threshold_grid(config["thresholds"]) / 1000.0


def cpu_seconds(repeats, function, *args, **kwargs):
    """(result, CPU seconds of each of ``repeats`` calls)."""
    times = []
    for _ in range(repeats):
        start = time.process_time()
        result = function(*args, **kwargs)
        times.append(time.process_time() - start)
    return result, times


def main():
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--packing", required=True)
    parser.add_argument("--repeats", type=int, default=5)
    parser.add_argument("--thresholds", type=float, nargs="*", default=None)
    args = parser.parse_args()
    thresholds = study_thresholds() if args.thresholds is None else np.array(args.thresholds)
    contacts, read = cpu_seconds(args.repeats, bulk_contacts, args.packing)
    report = {
        "packing": args.packing,
        "n_bulk": contacts.n_bulk,
        "contacts": int(contacts.first.size),
        "thresholds": int(thresholds.size),
        "read_cpu_s": round(min(read), 4),
    }
    for game in GAMES:
        rigidity_sweep(contacts, thresholds[:1], game=game)  # compile (or load the cache)
        curve, curve_times = cpu_seconds(args.repeats, rigidity_sweep, contacts, game=game)
        sweep, full_times = cpu_seconds(args.repeats, rigidity_sweep, contacts, thresholds,
                                        game=game)  # fmt: skip
        at_zero = sweep.clusters_at(0.0) if 0.0 in thresholds else sweep.clusters[0]
        report[game] = {
            "distinct_forces": int(curve.force.size),
            "curve_cpu_s": {"best": round(min(curve_times), 4),
                            "median": round(statistics.median(curve_times), 4)},
            "curve_and_clusters_cpu_s": {"best": round(min(full_times), 4),
                                         "median": round(statistics.median(full_times), 4)},
            "floppy_modes_f0": int(curve.floppy_modes[-1]),
            "redundant_f0": int(curve.redundant_constraints[-1]),
            "largest_rigid_grain_fraction_f0": round(at_zero.largest_grain_fraction, 4),
        }  # fmt: skip
    print(json.dumps(report, indent=1))


if __name__ == "__main__":
    main()
