"""The diagram distances of the study: GUDHI's (the reference) against granet's exact ones.

On the persistence diagrams of the committed study dataset (``diagram_birth``, ``diagram_death``,
``diagram_homology`` at each sample's largest N), in one run:

1. speed: ``--pairs`` random pairs of packings (of all 4950 at the default study), every one of
   the four distances (β0/β1 × bottleneck/W1) by :func:`granet.study.topology.reference_distance`
   and :func:`granet.study.topology.diagram_distance`, old and new one after the other per pair;
   CPU seconds of each, their ratio, and both extrapolated to all pairs; the largest relative
   difference of the two on these pairs;
2. with ``--all``: the new distances of every pair (:func:`diagram_distances`, as gather
   computes them), against the dataset's ``diagram_distance`` (max relative difference) and
   ``diagram_distance_p_value`` (every p-value, and the verdicts at 0.05 and at the
   Bonferroni level 0.05 / number of tests).

Numba compiles the kernels once (cached on disk); a warm-up pair is left out of the timing.

    .venv/bin/python benchmarks/network/diagram_distances.py results/dataset.nc --pairs 100 --all
"""

from __future__ import annotations

import argparse
import time
from itertools import combinations
from pathlib import Path

import numpy as np
import xarray as xr

from granet.study.topology import (
    METRICS,
    dataset_diagrams,
    diagram_distance,
    diagram_distances,
    reference_distance,
)


def packings(ds: xr.Dataset) -> dict[int, list[np.ndarray]]:
    """Per homology dimension, the diagrams of every packing compared (samples in order)."""
    diagrams = {0: [], 1: []}
    for sample in ds["sample"].values:
        found = dataset_diagrams(ds, str(sample))
        for k in diagrams:
            diagrams[k].extend(found.diagrams[k])
    return diagrams


def time_pairs(diagrams, pairs) -> tuple[np.ndarray, np.ndarray]:
    """CPU seconds (old, new) per (homology, metric), and the largest relative difference."""
    seconds = np.zeros((2, 2, len(METRICS)))
    difference = np.zeros((2, len(METRICS)))
    for i, j in pairs:
        for k in (0, 1):
            for m, metric in enumerate(METRICS):
                values = []
                for which, distance in enumerate((reference_distance, diagram_distance)):
                    start = time.process_time()
                    values.append(distance(diagrams[k][i], diagrams[k][j], metric))
                    seconds[which, k, m] += time.process_time() - start
                old, new = values
                difference[k, m] = max(difference[k, m], abs(old - new) / max(abs(new), 1e-300))
    return seconds, difference


def compare_with_dataset(ds: xr.Dataset, workers: int) -> None:
    start = time.process_time()
    wall = time.perf_counter()
    new = diagram_distances(ds, workers=workers)
    cpu = time.process_time() - start
    print(
        f"\nall pairs, new: {cpu:.1f} CPU-s in this process ({time.perf_counter() - wall:.1f} s "
        f"wall, {workers} worker(s); with workers the CPU of the worker processes is not counted)"
    )
    old_mean = ds["diagram_distance"].values
    new_mean = new["diagram_distance"].values
    finite = np.isfinite(old_mean)
    relative = np.abs(new_mean[finite] - old_mean[finite]) / np.abs(old_mean[finite])
    print(f"diagram_distance: {finite.sum()} values, max relative difference {relative.max():.3g}")
    for m, metric in enumerate(METRICS):
        for k in (0, 1):
            part = np.isfinite(old_mean[:, :, k, m])
            o, n = old_mean[:, :, k, m][part], new_mean[:, :, k, m][part]
            print(f"  beta_{k} {metric}: max relative {np.max(np.abs(n - o) / np.abs(o)):.3g}")
    old_p = ds["diagram_distance_p_value"].values
    new_p = new["diagram_distance_p_value"].values
    tested = np.isfinite(old_p)
    # each test appears twice (a, b and b, a)
    n_tests = int(tested.sum()) // 2
    changed = int(np.count_nonzero(old_p[tested] != new_p[tested])) // 2
    largest = np.max(np.abs(old_p[tested] - new_p[tested]))
    print(f"p-values: {n_tests} tests, {changed} changed; largest change {largest:.4g}")
    for level in (0.05, 0.05 / n_tests):
        flips = np.count_nonzero((old_p[tested] < level) != (new_p[tested] < level)) // 2
        print(f"  verdicts at p < {level:.4g}: {flips} changed")
    samples = [str(s) for s in ds["sample"].values]
    print("  pair      homology metric          old p    new p")
    for a, b in combinations(range(len(samples)), 2):
        for k in (0, 1):
            for m, metric in enumerate(METRICS):
                if old_p[a, b, k, m] != new_p[a, b, k, m]:
                    print(
                        f"  {samples[a]}-{samples[b]}       {k}      {metric:14s}  "
                        f"{old_p[a, b, k, m]:.4f}   {new_p[a, b, k, m]:.4f}"
                    )


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("dataset", type=Path)
    parser.add_argument("--pairs", type=int, default=100, help="pairs of packings timed")
    parser.add_argument("--seed", type=int, default=0, help="seed of the choice of pairs")
    parser.add_argument("--all", action="store_true", help="every pair, against the dataset")
    parser.add_argument("--workers", type=int, default=1, help="processes for --all")
    args = parser.parse_args(argv)
    ds = xr.open_dataset(args.dataset).load()
    diagrams = packings(ds)
    n = len(diagrams[0])
    everything = list(combinations(range(n), 2))
    rng = np.random.default_rng(args.seed)
    chosen = [everything[q] for q in rng.choice(len(everything), args.pairs, replace=False)]
    sizes = [[len(d) for d in diagrams[k]] for k in (0, 1)]
    print(
        f"{n} packings, {len(everything)} pairs; points per diagram: beta_0 "
        f"{min(sizes[0])}-{max(sizes[0])}, beta_1 {min(sizes[1])}-{max(sizes[1])}"
    )
    warm = time.process_time()
    time_pairs(diagrams, [everything[0]])
    print(f"warm-up pair (numba compile or cache load): {time.process_time() - warm:.1f} CPU-s")
    seconds, difference = time_pairs(diagrams, chosen)
    scale = len(everything) / len(chosen)
    print(f"\n{len(chosen)} pairs, CPU ms per pair (old = GUDHI/hera, new = granet):")
    print("  homology metric          old      new    old/new  max relative difference")
    for k in (0, 1):
        for m, metric in enumerate(METRICS):
            old, new = seconds[0, k, m], seconds[1, k, m]
            print(
                f"  {k}        {metric:14s} {1e3 * old / len(chosen):7.2f}  "
                f"{1e3 * new / len(chosen):7.2f}  {old / new:7.1f}  {difference[k, m]:.3g}"
            )
    old, new = seconds[0].sum(), seconds[1].sum()
    print(
        f"  all four                {1e3 * old / len(chosen):7.2f}  {1e3 * new / len(chosen):7.2f}"
        f"  {old / new:7.1f}"
    )
    print(
        f"all {len(everything)} pairs (extrapolated): old {old * scale / 60:.1f} CPU-min, "
        f"new {new * scale / 60:.2f} CPU-min"
    )
    if args.all:
        compare_with_dataset(ds, args.workers)


if __name__ == "__main__":
    main()
