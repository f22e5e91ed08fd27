"""The diagram distances of the study's 15 pair jobs, timed in one process, against GUDHI/hera.

On the metric blocks of a study run (``results/metrics/<sample>/N<largest>/block*/``, the first
threshold batch of each: the files rule ``diagram_distances`` reads), in one run:

1. the fixed cost of one job: a fresh interpreter that imports what the job script imports,
   reads one sample's blocks and makes one call of each distance (numba's cache load), CPU
   seconds of that child process;
2. every pair job's work (:func:`granet.study.topology.pair_distances`, the β0/β1 bottleneck and
   W1 of every pair of packings of the two samples, each sample with itself and with every later
   one), CPU seconds per job and in all, after a warm-up call outside the timing;
3. with ``--reference DIR``: the largest relative difference of those distances against a run's
   pair files ``DIR/<sample>-<other>.nc`` (per homology and metric, and how many are
   bit-identical); with ``--dataset`` too, the permutation test's p-values of both
   (:func:`granet.study.topology.distances_from_pairs`), which must be equal;
4. ``--gudhi-pairs`` random pairs of packings (of all of them): GUDHI's distances
   (:func:`granet.study.topology.reference_distance`: ``gudhi.bottleneck_distance``, hera's W1 at
   relative error 0.01) and granet's, one after the other per pair, CPU ms per pair and the ratio.

    .venv/bin/python benchmarks/network/diagram_distances.py /tmp/study-run/results/metrics \\
        --reference /tmp/study-run/results/topology --dataset /tmp/study-run/results/dataset.nc
"""

from __future__ import annotations

import argparse
import os
import resource
import subprocess
import sys
import time
from pathlib import Path

import numpy as np
import xarray as xr

from granet.study.topology import (
    HOMOLOGY,
    METRICS,
    block_diagrams,
    diagram_distance,
    distances_from_pairs,
    pair_distances,
    reference_distance,
)

DEFAULT_METRICS = Path("/tmp/study-run/results/metrics")

#: what one job does besides its distances: the job script's imports, one sample's blocks, one
#: call of each distance (numba loads the compiled kernels from its cache)
FIXED_COST_CODE = """
import sys
import numpy as np
from granet.joblog import job_log
from granet.study.topology import block_diagrams, pair_distances, write_pair_distances
found = block_diagrams(sys.argv[1:])
point, other = np.array([[2.0, 0.0], [1.0, 0.5]]), np.array([[2.5, 0.0], [1.5, 0.2]])
from granet.study.topology import diagram_distance
for metric in ("bottleneck", "wasserstein_1"):
    diagram_distance(point, other, metric)
"""


def sample_blocks(metrics: Path) -> dict[str, list[Path]]:
    """Per sample (its directory's name), the blocks of its largest N, the first threshold batch
    of each block (the files the workflow's diagram jobs read)."""
    found = {}
    for sample_dir in sorted(p for p in metrics.iterdir() if p.is_dir()):
        sizes = [p for p in sample_dir.iterdir() if p.is_dir() and p.name[1:].isdigit()]
        if not sizes:
            continue
        largest = max(sizes, key=lambda p: int(p.name[1:]))
        blocks = []
        for block in sorted(p for p in largest.iterdir() if p.is_dir()):
            batches = sorted(block.glob("*.nc"))
            if batches:
                blocks.append(batches[0])
        if blocks:
            found[sample_dir.name] = blocks
    if not found:
        raise SystemExit(f"no metric blocks under {metrics} (expected <sample>/N<n>/block*/*.nc)")
    return found


def fixed_cost(blocks: list[Path]) -> float:
    """CPU seconds (user + sys) of a child interpreter doing a job's fixed work."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run(
        [sys.executable, "-c", FIXED_COST_CODE, *map(str, blocks)], check=True, env=os.environ
    )
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    return (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)


def compare(new: xr.Dataset, old: xr.Dataset) -> tuple[np.ndarray, np.ndarray, int]:
    """(max relative difference, identical count) per (homology, metric), and values per cell."""
    a = new["diagram_pair_distance"].transpose("homology", "metric", "seed", "seed_other").values
    b = old["diagram_pair_distance"].transpose("homology", "metric", "seed", "seed_other").values
    if new.attrs["sample"] == new.attrs["sample_other"]:
        upper = np.triu(np.ones(a.shape[2:], dtype=bool), 1)
        a, b = a[:, :, upper], b[:, :, upper]
    else:
        a, b = a.reshape(*a.shape[:2], -1), b.reshape(*b.shape[:2], -1)
    relative = np.abs(a - b) / np.maximum(np.abs(b), 1e-300)
    return relative.max(axis=2), (a == b).sum(axis=2), a.shape[2]


def gudhi_timing(diagrams, pairs) -> tuple[np.ndarray, np.ndarray]:
    """CPU seconds (GUDHI, granet) per (homology, metric) on the pairs, and the largest relative
    difference (hera's W1 is within 1 % of the optimum)."""
    seconds = np.zeros((2, len(HOMOLOGY), len(METRICS)))
    difference = np.zeros((len(HOMOLOGY), len(METRICS)))
    for i, j in pairs:
        for k in HOMOLOGY:
            for m, metric in enumerate(METRICS):
                values = []
                for which, distance in enumerate((reference_distance, diagram_distance)):
                    start = time.process_time()
                    values.append(distance(diagrams[k][i], diagrams[k][j], metric))
                    seconds[which, k, m] += time.process_time() - start
                theirs, ours = values
                difference[k, m] = max(difference[k, m], abs(theirs - ours) / max(ours, 1e-300))
    return seconds, difference


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("metrics", type=Path, nargs="?", default=DEFAULT_METRICS)
    parser.add_argument("--reference", type=Path, help="a run's pair files (results/topology)")
    parser.add_argument("--dataset", type=Path, help="its study dataset, for the p-values")
    parser.add_argument("--gudhi-pairs", type=int, default=20, help="pairs timed against GUDHI")
    parser.add_argument("--seed", type=int, default=0, help="seed of the choice of those pairs")
    args = parser.parse_args(argv)

    blocks = sample_blocks(args.metrics)
    samples = list(blocks)
    found = {s: block_diagrams(blocks[s]) for s in samples}
    n_packings = sum(len(f.seeds) for f in found.values())
    described = ", ".join(f"{s} (N={found[s].n}, {len(found[s].seeds)} packings)" for s in samples)
    print(f"samples {described}; {n_packings * (n_packings - 1) // 2} pairs of packings")
    fixed = fixed_cost(blocks[samples[0]])
    print(
        f"fixed cost of one job (imports, one sample's blocks, numba cache load): {fixed:.2f} CPU-s"
    )

    # warm-up outside the timing: the kernels load (or compile) once
    first = found[samples[0]]
    for k in HOMOLOGY:
        for metric in METRICS:
            diagram_distance(first.diagrams[k][0], first.diagrams[k][-1], metric)

    print(
        "\njob    pairs   CPU-s"
        + ("   max relative difference (b0 w0 b1 w1), identical" if args.reference else "")
    )
    total = 0.0
    worst = np.zeros((len(HOMOLOGY), len(METRICS)))
    identical, count = 0, 0
    results = []
    for a, name in enumerate(samples):
        for other in samples[a:]:
            start = time.process_time()
            block = pair_distances(found[name], None if other == name else found[other])
            seconds = time.process_time() - start
            total += seconds
            results.append(block)
            n = len(found[name].seeds)
            pairs = n * (n - 1) // 2 if other == name else n * len(found[other].seeds)
            line = f"{name}-{other}  {pairs:5d}  {seconds:6.2f}"
            if args.reference:
                old = xr.open_dataset(args.reference / f"{name}-{other}.nc").load()
                relative, same, cells = compare(block, old)
                worst = np.maximum(worst, relative)
                identical += int(same.sum())
                count += cells * relative.size
                line += "   " + " ".join(f"{r:.1e}" for r in relative.ravel())
                line += f"   {int(same.sum())}/{cells * relative.size}"
            print(line)
    jobs = len(results)
    print(
        f"all {jobs} jobs: {total:.1f} CPU-s of distances + {jobs} x {fixed:.2f} CPU-s fixed = "
        f"{(total + jobs * fixed) / 60:.2f} CPU-min"
    )
    if args.reference:
        print(
            "largest relative difference against the reference: "
            + ", ".join(
                f"beta_{k} {metric} {worst[k, m]:.2e}"
                for k in HOMOLOGY
                for m, metric in enumerate(METRICS)
            )
            + f"; bit-identical {identical}/{count}"
        )
        if args.dataset:
            ds = xr.open_dataset(args.dataset).load()
            references = [
                xr.open_dataset(
                    args.reference / f"{b.attrs['sample']}-{b.attrs['sample_other']}.nc"
                )
                for b in results
            ]
            new_p = distances_from_pairs(ds, results)["diagram_distance_p_value"].values
            old_p = distances_from_pairs(ds, references)["diagram_distance_p_value"].values
            tested = np.isfinite(old_p)
            changed = int(np.count_nonzero(new_p[tested] != old_p[tested])) // 2
            print(f"p-values: {int(tested.sum()) // 2} tests, {changed} changed")

    everything = []
    owners = []
    for name in samples:
        owners.extend((name, q) for q in range(len(found[name].seeds)))
    diagrams = {k: [found[s].diagrams[k][q] for s, q in owners] for k in HOMOLOGY}
    everything = [(i, j) for i in range(len(owners)) for j in range(i + 1, len(owners))]
    rng = np.random.default_rng(args.seed)
    chosen = [everything[q] for q in rng.choice(len(everything), args.gudhi_pairs, replace=False)]
    seconds, difference = gudhi_timing(diagrams, chosen)
    print(f"\n{len(chosen)} random pairs, CPU ms per pair: GUDHI/hera against granet")
    print("  homology metric          GUDHI   granet  GUDHI/granet  max relative difference")
    for k in HOMOLOGY:
        for m, metric in enumerate(METRICS):
            theirs, ours = seconds[0, k, m], seconds[1, k, m]
            print(
                f"  {k}        {metric:14s} {1e3 * theirs / len(chosen):7.2f}  "
                f"{1e3 * ours / len(chosen):7.2f}  {theirs / ours:10.1f}    {difference[k, m]:.2e}"
            )
    theirs, ours = seconds[0].sum(), seconds[1].sum()
    print(
        f"  all four                {1e3 * theirs / len(chosen):7.2f}  "
        f"{1e3 * ours / len(chosen):7.2f}  {theirs / ours:10.1f}"
    )


if __name__ == "__main__":
    main()
