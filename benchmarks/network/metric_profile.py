"""Where analyze_packing's CPU goes: every compiled kernel of granet.network, timed in place.

Every numba kernel of the analysis modules is wrapped, for the run, by a CPU timer (a few
microseconds per call); ``rest`` is everything else (Python, numpy, the fits, the persistence
diagram, the dataset). The kernels are found by type, so the script runs on older checkouts too.

    .venv/bin/python benchmarks/network/metric_profile.py --packing A-2048-0.nc --study-thresholds
"""

from __future__ import annotations

import argparse
import importlib
import time
from pathlib import Path

import yaml
from numba.core.registry import CPUDispatcher

from granet.io import load_packing
from granet.network import analyze_packing
from granet.network.synthetic import lattice_packing
from granet.thresholds import threshold_grid

ROOT = Path(__file__).resolve().parents[2]
MODULES = ("fractal", "distance", "loops", "clusters", "degree", "subnetworks", "topology")
#: kernels called only from other kernels (inlined or compiled into them): not timed
INNER = {"popcount"}


def study_thresholds():
    """The threshold grid of the study's config.yaml, as f/<F> values."""
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    return threshold_grid(config["thresholds"]) / 1000.0


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--packing", help="packing file (default: a synthetic lattice of --n)")
    parser.add_argument("--n", type=int, default=2048)
    parser.add_argument("--study-thresholds", action="store_true", help="config.yaml's grid")
    parser.add_argument("--repeats", type=int, default=3)
    args = parser.parse_args(argv)
    packing = load_packing(args.packing) if args.packing else lattice_packing(args.n, seed=1)
    thresholds = study_thresholds() if args.study_thresholds else None
    analyze_packing(packing, [0.0, 1.0])  # compile or load every kernel

    totals: dict[str, float] = {}

    def timed(name, kernel):
        def run(*arguments, **keywords):
            start = time.process_time()
            result = kernel(*arguments, **keywords)
            totals[name] = totals.get(name, 0.0) + time.process_time() - start
            return result

        return run

    for module_name in MODULES:
        module = importlib.import_module(f"granet.network.{module_name}")
        for name, value in list(vars(module).items()):
            if isinstance(value, CPUDispatcher) and name not in INNER:
                setattr(module, name, timed(f"{module_name}.{name}", value))
    options = {} if thresholds is None else {"thresholds": thresholds}
    for _ in range(args.repeats):
        totals.clear()
        start = time.process_time()
        analyze_packing(packing, **options)
        total = time.process_time() - start
        kernels = sum(totals.values())
        parts = sorted(totals.items(), key=lambda item: -item[1])
        rest = total - kernels
        print(f"analyze_packing {total:.3f} CPU-s: kernels {kernels:.3f}, rest {rest:.3f}")
        print("  " + ", ".join(f"{name} {cpu:.3f}" for name, cpu in parts if cpu >= 5e-4))


if __name__ == "__main__":
    main()
