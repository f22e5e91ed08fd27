"""The small packings whose analyze_packing outputs are stored in data/previous_metrics.json.gz.

Run as a script to write that file with the granet found on the path (the stored one was written
by the network code of commit 120348e)::

    PYTHONPATH=<checkout>/src .venv/bin/python tests/network/identity_cases.py OUT.json.gz
"""

from __future__ import annotations

import gzip
import json
import sys
from functools import partial

from granet.network.synthetic import lattice_packing, periodic_square_packing

#: thresholds with repeated networks, an unsorted order and an empty network (f above every force)
WALLED_THRESHOLDS = [0.0, 0.3, 0.6, 0.9, 0.95, 1.0, 1.2, 1.5, 2.0, 3.0, 50.0, 0.05]
PERIODIC_THRESHOLDS = [0.0, 0.1, 0.5, 0.8, 1.0, 1.1, 1.4, 2.2]
OTHER_OPTIONS = {
    "seed": 5,
    "cbb_trials": 3,
    "box_sizes": (1, 2, 3, 5, 8, 13),
    "greedy_orders": 2,
    "cbb_min_trials": 4,
    "radii": (1.0, 1.5, 2.0, 3.0, 4.5, 7.0),
    "chemical_distances": (1, 2, 3, 4, 6, 8, 11),
}

#: name -> (packing maker, thresholds, analysis options)
CASES = {
    "lattice": (partial(lattice_packing, 200, seed=5), WALLED_THRESHOLDS, {}),
    "periodic": (partial(periodic_square_packing, 14, 12, seed=3, bond_fraction=0.9),
                 PERIODIC_THRESHOLDS, {}),
    "options": (partial(lattice_packing, 150, seed=8), WALLED_THRESHOLDS, OTHER_OPTIONS),
}  # fmt: skip


def write_outputs(path: str) -> None:
    """Every variable of every case (dtype, shape, values; floats as their exact repr)."""
    from granet.network import analyze_packing

    out = {}
    for name, (make, thresholds, options) in CASES.items():
        metrics = analyze_packing(make(), thresholds, **options)
        out[name] = {
            variable: {
                "dtype": str(metrics[variable].dtype),
                "shape": list(metrics[variable].shape),
                "values": metrics[variable].values.ravel().tolist(),
            }
            for variable in metrics.data_vars
        }
    with gzip.open(path, "wt", encoding="ascii", compresslevel=9) as stream:
        json.dump(out, stream, separators=(",", ":"))


if __name__ == "__main__":
    write_outputs(sys.argv[1])
