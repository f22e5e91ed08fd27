"""CPU seconds of each part of the metric set, summed over a threshold grid.

The parts are called as analyze_packing calls them (distance table built with the all-pairs
searches for networks up to TABLE_MAX_VERTICES, else bounded BFS in the coverings; the Euclidean
mass profiles of all networks in one pass where the code has it). Parts that a code version does
not have (the estimator variants: extra coverings, all-centre mass profile, Euclidean grid boxes,
interior degrees) are skipped, so the script runs on older checkouts too. For the CPU of each
compiled kernel inside analyze_packing itself, see metric_profile.py.

.venv/bin/python benchmarks/network/parts.py --n 2048
.venv/bin/python benchmarks/network/parts.py --packing packing.nc --study-thresholds
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from granet.io import load_packing
from granet.network import analyze_packing, degree, distance, fractal, loops
from granet.network import clusters as cl
from granet.network.analyze import DEFAULT_THRESHOLDS, AnalysisOptions
from granet.network.graph import bulk_contacts
from granet.network.synthetic import lattice_packing

#: the study's grid (config.yaml): 0..3 every 0.05 and 0.7..1.6 every 0.025, 79 values
STUDY_THRESHOLDS = np.union1d(
    np.round(np.arange(61) * 0.05, 3), np.round(0.7 + np.arange(37) * 0.025, 3)
)


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2048)
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--packing", help="a packing file instead of the synthetic lattice")
    parser.add_argument(
        "--study-thresholds", action="store_true", help="the study's 79 thresholds, not the 61"
    )
    args = parser.parse_args(argv)
    thresholds = STUDY_THRESHOLDS if args.study_thresholds else DEFAULT_THRESHOLDS
    if args.packing:
        packing = load_packing(args.packing)
    else:
        packing = lattice_packing(args.n, seed=args.seed)
    analyze_packing(packing, [0.0, 1.0])  # compile or load every kernel
    contacts = bulk_contacts(packing)
    opt = AnalysisOptions()
    cells = fractal.CellList(contacts.position, 2.0)
    boundary = fractal.boundary_distance(contacts.position, contacts.wall_position)
    totals: dict[str, float] = {}

    def timed(name, function, *arguments, **keywords):
        start = time.process_time()
        value = function(*arguments, **keywords)
        totals[name] = totals.get(name, 0.0) + time.process_time() - start
        return value

    variants = hasattr(fractal, "grid_box_counts")
    if variants:
        no_boundary = np.full(contacts.n_bulk, np.inf)
        interior = boundary > opt.interior_distance
    # both Euclidean mass profiles of every network in one pass over the centres, where the
    # code has it (the networks from the densest down, as analyze_packing orders them)
    one_pass = hasattr(fractal, "euclidean_mass_profiles")
    if one_pass:
        networks = sorted((contacts.network(f) for f in thresholds), key=lambda g: -g.n_edges)
        labels = np.stack([cl.connected_components(g).label for g in networks])
        name = "Euclidean mass, both variants, every network in one pass"
        timed(name, fractal.euclidean_mass_profiles, cells, labels, boundary, opt.radii)
    for f in thresholds:
        graph = timed("network build", contacts.network, f)
        clusters = timed("clusters and cluster statistics", cl.connected_components, graph)
        timed("clusters and cluster statistics", cl.cluster_exponent, clusters, args.n)
        marked = clusters.label == clusters.largest if clusters.largest >= 0 else None
        depth = max(opt.box_sizes) - 1 if graph.n_vertices <= distance.TABLE_MAX_VERTICES else 0
        _, _, table = timed(
            "all-pairs distances (+ table)", distance.distances_and_table, graph, marked, depth
        )
        timed("loops and degrees", loops.loop_statistics, graph)
        timed("loops and degrees", degree.degree_distribution, graph, 16)
        radii = np.asarray(opt.radii)
        if not one_pass:
            name = "Euclidean mass"
            timed(name, fractal.euclidean_mass_profile, cells, clusters.label, boundary, radii)
        chemical = np.asarray(opt.chemical_distances)
        timed("chemical mass", fractal.chemical_mass_profile, graph, chemical, boundary, 1.0)
        sizes = np.asarray(opt.box_sizes)
        if not variants:
            timed("greedy box covering", fractal.box_counts_greedy, graph, sizes, table=table)
            timed("compact-box-burning", fractal.box_counts_cbb, graph, sizes, table=table)
            continue
        seeds = range(opt.seed, opt.seed + opt.greedy_orders)
        name = f"greedy box covering ({opt.greedy_orders} order(s), + largest cluster)"
        timed(name, fractal.box_counts_greedy_orders, graph, sizes, seeds, table, marked)
        seeds = range(opt.seed, opt.seed + opt.cbb_min_trials)
        name = f"compact-box-burning ({opt.cbb_min_trials} trial(s), + largest cluster)"
        timed(name, fractal.box_counts_cbb_trials, graph, sizes, seeds, table, marked)
        if not one_pass:
            name = "Euclidean mass, every node a centre"
            timed(name, fractal.euclidean_mass_profile, cells, clusters.label, no_boundary, radii)
        sides = np.asarray(opt.grid_sides)
        points = contacts.position[graph.node_mask]
        timed("Euclidean grid boxes", fractal.grid_box_counts, points, sides, opt.grid_offsets)
        timed("loops and degrees", degree.interior_degree, graph, interior, 16)
    for name, seconds in totals.items():
        print(f"| {name} | {seconds:.3f} |")
    start = time.process_time()
    analyze_packing(packing, thresholds)
    print(f"| analyze_packing, everything | {time.process_time() - start:.3f} |")


if __name__ == "__main__":
    main()
