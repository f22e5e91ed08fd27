"""Diagram distances between samples from packing files: what separates them, and the cost.

Reads ``<folder>/<sample>/N<n>/seed<k>.nc`` for the given samples and seeds, computes each
packing's force-filtration diagram and Betti curves (the study's 79 thresholds), puts them in a
dataset shaped like the study's (sample, N, seed, pair; f) and calls
:func:`granet.study.topology.diagram_distances` on it, as ``gather`` does; prints the seconds of
each step, the seed-mean Betti numbers at a few thresholds, the mean distances and the p-values.

.venv/bin/python benchmarks/network/topology_samples.py /work/studyrun/results/packings \\
    --samples A B C D E --n 2048 --seeds 20 --out topology-samples.nc
"""

from __future__ import annotations

import argparse
import time
from pathlib import Path

import numpy as np
import xarray as xr

from granet.network.graph import bulk_contacts
from granet.network.topology import betti_curves, force_diagram
from granet.study.topology import diagram_distances

#: the study's grid (config.yaml): 0..3 every 0.05 and 0.7..1.6 every 0.025, 79 values
STUDY_THRESHOLDS = np.union1d(
    np.round(np.arange(61) * 0.05, 3), np.round(0.7 + np.arange(37) * 0.025, 3)
)
SHOWN = (0.0, 0.5, 1.0, 1.5, 2.0)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("folder", type=Path)
    parser.add_argument("--samples", nargs="+", default=list("ABCDE"))
    parser.add_argument("--n", type=int, default=2048)
    parser.add_argument("--seeds", type=int, default=20)
    parser.add_argument("--out", type=Path, help="write the dataset (diagrams, distances) here")
    args = parser.parse_args(argv)
    f = STUDY_THRESHOLDS
    seeds = np.arange(args.seeds)
    start = time.perf_counter()
    diagrams, betti = {}, np.zeros((len(args.samples), seeds.size, 2, f.size))
    for a, sample in enumerate(args.samples):
        for seed in seeds:
            contacts = bulk_contacts(args.folder / sample / f"N{args.n}" / f"seed{seed}.nc")
            diagrams[sample, seed] = force_diagram(contacts)
            betti[a, seed] = betti_curves(contacts, f)
    t_diagrams = time.perf_counter() - start
    longest = max(d.birth.size for d in diagrams.values())
    shape = (len(args.samples), 1, seeds.size, longest)
    arrays = {name: np.full(shape, np.nan) for name in ("birth", "death", "homology")}
    for a, sample in enumerate(args.samples):
        for seed in seeds:
            d = diagrams[sample, seed]
            for name in arrays:
                arrays[name][a, 0, seed, : d.birth.size] = getattr(d, name)
    dims = ("sample", "N", "seed", "pair")
    ds = xr.Dataset(
        {f"diagram_{name}": (dims, values) for name, values in arrays.items()}
        | {
            "betti_0": (("sample", "N", "seed", "f"), betti[:, np.newaxis, :, 0]),
            "betti_1": (("sample", "N", "seed", "f"), betti[:, np.newaxis, :, 1]),
        },
        coords={"sample": args.samples, "N": [args.n], "seed": seeds, "f": f},
    )
    start = time.perf_counter()
    distances = diagram_distances(ds)
    t_distances = time.perf_counter() - start
    n_pairs = len(args.samples) * seeds.size * (len(args.samples) * seeds.size - 1) // 2
    print(f"{len(diagrams)} packings: diagrams + Betti curves {t_diagrams:.1f} s")
    print(
        f"diagram_distances: {t_distances:.1f} s ({n_pairs} packing pairs x 2 homology x "
        f"2 metrics, + permutation tests)"
    )
    print("seed mean (SEM) of beta_0 | beta_1 at f/<F> =", ", ".join(map(str, SHOWN)))
    at = [int(np.flatnonzero(np.isclose(f, value))[0]) for value in SHOWN]
    for a, sample in enumerate(args.samples):
        cells = []
        for k in (0, 1):
            values = betti[a, :, k][:, at]
            sem = values.std(axis=0, ddof=1) / np.sqrt(seeds.size)
            cells.append(
                " ".join(f"{m:.1f}({s:.1f})" for m, s in zip(values.mean(0), sem, strict=True))
            )
        pairs = [np.count_nonzero(diagrams[sample, s].homology == 1) for s in seeds]
        print(f"  {sample}: {cells[0]} | {cells[1]}   beta_1 pairs {np.mean(pairs):.0f}")
    for k in (0, 1):
        for metric in distances["metric"].values:
            sel = {"homology": k, "metric": metric}
            mean = distances["diagram_distance"].sel(sel).values
            p = distances["diagram_distance_p_value"].sel(sel).values
            print(f"beta_{k} {metric}: mean distance (row sample, column sample_other); p-value")
            for a, sample in enumerate(args.samples):
                row = " ".join(f"{v:7.3f}" for v in mean[a])
                prow = " ".join("    -" if np.isnan(v) else f"{v:.4f}"[1:] for v in p[a])
                print(f"  {sample}: {row}   p: {prow}")
    if args.out:
        ds.merge(distances).to_netcdf(args.out)


if __name__ == "__main__":
    main()
