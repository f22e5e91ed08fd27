"""Seconds to the persistence diagrams of one packing's force filtration, against GUDHI alone.

Three timings on the same complex, each the best of ``--repeat`` runs (wall-clock seconds,
``time.perf_counter``):

* ``gudhi``: GUDHI's own work on arrays prepared beforehand: ``SimplexTree`` built by
  ``insert_batch`` (vertices, edges), ``expansion(2)`` (triangles), ``compute_persistence``;
* ``force_diagram``: granet's whole path from the packing's bulk contacts (forces in units of
  <F>, vertex values, the K4 check by ``expansion(3)``, the intervals to sorted arrays);
* ``analyze_packing``: every metric over the thresholds (``--study-thresholds``: the study's 79),
  and the share of it spent in the topology part (``_topology_metrics``: diagram + Betti curves).

.venv/bin/python benchmarks/network/topology.py --packing packing.nc --study-thresholds
.venv/bin/python benchmarks/network/topology.py --n 32768 --no-analyze
"""

from __future__ import annotations

import argparse
import time

import numpy as np

from granet.io import load_packing
from granet.network import analyze
from granet.network.analyze import DEFAULT_THRESHOLDS, analyze_packing
from granet.network.graph import bulk_contacts
from granet.network.synthetic import lattice_packing
from granet.network.topology import force_diagram, import_gudhi

#: the study's grid (config.yaml): 0..3 every 0.05 and 0.7..1.6 every 0.025, 79 values
STUDY_THRESHOLDS = np.union1d(
    np.round(np.arange(61) * 0.05, 3), np.round(0.7 + np.arange(37) * 0.025, 3)
)


def best_of(repeat: int, function, *arguments) -> tuple[float, object]:
    """The smallest wall-clock time of ``repeat`` calls and the last value."""
    times = []
    value = None
    for _ in range(repeat):
        start = time.perf_counter()
        value = function(*arguments)
        times.append(time.perf_counter() - start)
    return min(times), value


def gudhi_alone(vertices: np.ndarray, vertex_value: np.ndarray, edges: np.ndarray, value):
    """GUDHI's part: build the SimplexTree from prepared arrays and compute its persistence."""
    gudhi = import_gudhi()
    tree = gudhi.SimplexTree()
    tree.insert_batch(vertices[np.newaxis, :], vertex_value)
    tree.insert_batch(edges, value)
    tree.expansion(2)
    tree.compute_persistence(min_persistence=0.0, persistence_dim_max=True)
    return tree


def lattice_bulk(n: int, seed: int):
    """A lattice packing without the contacts that touch a wall grain: at large N some of
    lattice_packing's wall contacts fail the overlap check of granet.io, and the force
    filtration only reads the bulk-bulk contacts."""
    packing = lattice_packing(n, seed=seed)
    wall = packing["wall"].values != 0
    bulk_bulk = ~wall[packing["contact_i"].values] & ~wall[packing["contact_j"].values]
    return packing.isel(contact=np.flatnonzero(bulk_bulk))


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--n", type=int, default=2048, help="N of the lattice packing")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--packing", help="a packing file instead of the synthetic lattice")
    parser.add_argument("--repeat", type=int, default=5)
    parser.add_argument("--study-thresholds", action="store_true")
    parser.add_argument("--no-analyze", action="store_true", help="skip analyze_packing")
    args = parser.parse_args(argv)
    packing = load_packing(args.packing) if args.packing else lattice_bulk(args.n, args.seed)
    contacts = bulk_contacts(packing)

    # the same complex, prepared outside the timing for GUDHI alone
    value = -contacts.normal_force / contacts.mean_force
    ends = np.concatenate([contacts.first, contacts.second])
    vertex_value = np.full(contacts.n_bulk, np.inf)
    np.minimum.at(vertex_value, ends, np.concatenate([value, value]))
    vertices = np.flatnonzero(np.isfinite(vertex_value))
    edges = np.vstack([contacts.first, contacts.second])
    force_diagram(contacts)  # first call: imports
    t_gudhi, tree = best_of(
        args.repeat, gudhi_alone, vertices, vertex_value[vertices], edges, value
    )
    t_ours, diagram = best_of(args.repeat, force_diagram, contacts)
    n_gudhi = sum(len(tree.persistence_intervals_in_dimension(k)) for k in (0, 1))
    print(f"packing: {args.packing or f'lattice N={args.n} seed={args.seed}'}")
    print(
        f"N = {contacts.n_bulk}, complex: {diagram.n_vertices} vertices, {diagram.n_edges} edges, "
        f"{diagram.n_triangles} triangles; pairs: {np.count_nonzero(diagram.homology == 0)} "
        f"beta_0, {np.count_nonzero(diagram.homology == 1)} beta_1 (GUDHI intervals {n_gudhi})"
    )
    print(f"gudhi alone (build + persistence): {t_gudhi:.4f} s (best of {args.repeat})")
    print(f"force_diagram (whole path):        {t_ours:.4f} s (best of {args.repeat})")
    if args.no_analyze:
        return
    thresholds = STUDY_THRESHOLDS if args.study_thresholds else DEFAULT_THRESHOLDS
    analyze_packing(packing, [0.0, 1.0])  # compile or load every kernel
    spent = []
    original = analyze._topology_metrics

    def counted(*arguments):
        start = time.perf_counter()
        result = original(*arguments)
        spent.append(time.perf_counter() - start)
        return result

    analyze._topology_metrics = counted
    try:
        t_all, _ = best_of(max(1, args.repeat // 2), analyze_packing, packing, thresholds)
    finally:
        analyze._topology_metrics = original
    t_topology = min(spent)
    print(
        f"analyze_packing over {len(thresholds)} thresholds: {t_all:.3f} s, of which topology "
        f"{t_topology:.4f} s ({100 * t_topology / (t_all - t_topology):.1f} % on top of the rest)"
    )


if __name__ == "__main__":
    main()
