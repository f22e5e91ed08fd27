"""The whole metric set of one packing against igraph's all-pairs distances alone, in one run.

Per repeat, alternating: ``analyze_packing(packing, thresholds)`` (every variable, one thread)
and igraph's ``path_length_hist`` over the same threshold networks (one per threshold, built
before the clock starts), both in CPU seconds. The machine is shared, so the figures to quote are
the ratio of the bests and the median of the per-repeat ratios.

    .venv/bin/python benchmarks/network/metric_set.py --packing A-2048-0.nc --study-thresholds \\
        --repeats 5
"""

from __future__ import annotations

import argparse
import statistics
import time
from pathlib import Path

import numpy as np
import yaml

from granet.io import load_packing
from granet.network import analyze_packing
from granet.network.graph import bulk_contacts
from granet.network.synthetic import lattice_packing
from granet.thresholds import DEFAULT_THRESHOLDS, threshold_grid

ROOT = Path(__file__).resolve().parents[2]


def study_thresholds() -> np.ndarray:
    """The threshold grid of the study's config.yaml, as f/<F> values."""
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    return threshold_grid(config["thresholds"]) / 1000.0


def _cpu(function, *args, **kwargs) -> float:
    start = time.process_time()
    function(*args, **kwargs)
    return time.process_time() - start


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--packing", help="packing file (default: a synthetic lattice of --n)")
    parser.add_argument("--n", type=int, default=2048)
    parser.add_argument("--study-thresholds", action="store_true", help="config.yaml's grid")
    parser.add_argument("--repeats", type=int, default=5)
    args = parser.parse_args(argv)
    import igraph

    packing = load_packing(args.packing) if args.packing else lattice_packing(args.n, seed=1)
    thresholds = study_thresholds() if args.study_thresholds else DEFAULT_THRESHOLDS
    contacts = bulk_contacts(packing)
    graphs = []
    for f in thresholds:
        keep = contacts.edge_mask(f)
        edges = np.column_stack([contacts.first[keep], contacts.second[keep]])
        graphs.append(igraph.Graph(n=contacts.n_bulk, edges=edges.tolist()))
    analyze_packing(packing, [0.0, 1.0])  # compile or load every kernel

    def igraph_distances():
        for graph in graphs:
            graph.path_length_hist(directed=False)

    ours, theirs = [], []
    for _ in range(args.repeats):
        ours.append(_cpu(analyze_packing, packing, thresholds))
        theirs.append(_cpu(igraph_distances))
        print(f"granet {ours[-1]:.3f}  igraph {theirs[-1]:.3f}  ratio {ours[-1] / theirs[-1]:.3f}")
    ratios = [a / b for a, b in zip(ours, theirs, strict=True)]
    print(
        f"{len(thresholds)} thresholds, N = {contacts.n_bulk}: granet all metrics best "
        f"{min(ours):.3f} median {statistics.median(ours):.3f} CPU-s; igraph distances best "
        f"{min(theirs):.3f} median {statistics.median(theirs):.3f} CPU-s; ratio of bests "
        f"{min(ours) / min(theirs):.3f}, median ratio {statistics.median(ratios):.3f}"
    )


if __name__ == "__main__":
    main()
