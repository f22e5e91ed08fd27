"""Speed of the exact percolation sweep against granet's thresholded computation, in one run.

For each size N, on two inputs (a periodic jittered square lattice, ``periodic_square_packing``,
2 contacts per grain, wrapping tracked; and the walled triangular ``lattice_packing``, 1.9
contacts per grain, no wrapping):

* sweep: :func:`granet.network.percolation.percolation_sweep` on the packing's
  :class:`BulkContacts` (sort, image shifts, union–find), every distinct force at once;
  best of ``--repeat`` runs, wall and CPU seconds;
* granet thresholded: ``contacts.network(f)`` + ``connected_components`` +
  ``mean_cluster_size`` at each of the 61 default thresholds (the analysis grid), and that cost
  per threshold times the number of distinct forces (what the thresholded route would take to
  give the sweep's exact curves);
* networkx: the threshold graph and ``nx.connected_components`` at the same 61 thresholds (up to
  ``--networkx-max`` grains);
* agreement: the sweep evaluated on the 61 thresholds equals the thresholded statistics exactly.

The machine may be shared: compare the ratios of one run.

    PYTHONPATH=src .venv/bin/python benchmarks/network/percolation_sweep.py \\
        --sizes 2048 8192 32768
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from granet.network.clusters import connected_components, mean_cluster_size
from granet.network.graph import bulk_contacts
from granet.network.percolation import percolation_sweep
from granet.network.synthetic import lattice_packing, periodic_square_packing
from granet.thresholds import DEFAULT_THRESHOLDS


def best_of(repeat, function, *args):
    """(result, best wall seconds, best CPU seconds) of ``repeat`` calls."""
    walls, cpus = [], []
    for _ in range(repeat):
        wall = time.perf_counter()
        cpu = time.process_time()
        result = function(*args)
        walls.append(time.perf_counter() - wall)
        cpus.append(time.process_time() - cpu)
    return result, min(walls), min(cpus)


def thresholded(contacts, thresholds):
    rows = []
    for f in thresholds:
        graph = contacts.network(f)
        clusters = connected_components(graph)
        rows.append((graph.n_nodes, clusters.count, clusters.largest_size,
                     *mean_cluster_size(clusters)))  # fmt: skip
    return np.array(rows, dtype=np.float64)


def networkx_components(contacts, thresholds):
    import networkx as nx

    rows = []
    for f in thresholds:
        keep = contacts.edge_mask(f)
        graph = nx.Graph()
        graph.add_edges_from(zip(contacts.first[keep].tolist(), contacts.second[keep].tolist(),
                                 strict=True))  # fmt: skip
        sizes = [len(c) for c in nx.connected_components(graph)]
        rows.append((len(sizes), max(sizes, default=0)))
    return np.array(rows, dtype=np.float64)


def square_sides(n):
    """Lattice sides n_x <= n_y with n_x n_y = n, as square as possible."""
    side = int(np.floor(np.sqrt(n)))
    while n % side:
        side -= 1
    return side, n // side


def measure(name, packing, repeat, networkx_max):
    contacts = bulk_contacts(packing)
    percolation_sweep(contacts)  # compile or load the kernel
    sweep, wall, cpu = best_of(repeat, percolation_sweep, contacts)
    grid = np.asarray(DEFAULT_THRESHOLDS, dtype=np.float64)
    reference, wall_t, cpu_t = best_of(1, thresholded, contacts, grid)
    at = sweep.at(grid)
    from_sweep = np.column_stack([at[k].values for k in ("node_count", "cluster_count",
                                  "largest_cluster_size", "mean_cluster_size",
                                  "mean_cluster_size_weighted")])  # fmt: skip
    agrees = bool(np.array_equal(from_sweep, reference, equal_nan=True))
    row = {
        "input": name,
        "N": contacts.n_bulk,
        "contacts": int(contacts.normal_force.size),
        "distinct_forces": int(sweep.force.size),
        "periodic": sweep.periodic,
        "sweep_wall_s": wall,
        "sweep_cpu_s": cpu,
        "thresholded_61_wall_s": wall_t,
        "thresholded_61_cpu_s": cpu_t,
        "thresholded_all_est_cpu_s": cpu_t / grid.size * sweep.force.size,
        "agrees": agrees,
    }
    if contacts.n_bulk <= networkx_max:
        components, wall_nx, cpu_nx = best_of(1, networkx_components, contacts, grid)
        row["networkx_61_cpu_s"] = cpu_nx
        row["networkx_agrees"] = bool(
            np.array_equal(components, np.column_stack([reference[:, 1], reference[:, 2]]))
        )
    return row


def main(argv=None) -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="+", default=[2048, 8192, 32768])
    parser.add_argument("--repeat", type=int, default=5, help="sweep runs (the best is kept)")
    parser.add_argument("--networkx-max", type=int, default=32768)
    parser.add_argument("--out", help="write the rows as JSON here")
    args = parser.parse_args(argv)
    rows = []
    for n in args.sizes:
        inputs = {
            "periodic square": periodic_square_packing(*square_sides(n), seed=1),
            # the generator stores overlap 0 for a few bulk-wall pairs that do not touch, which
            # the packing validation refuses; without the variable the overlaps come from the
            # geometry, and the bulk-bulk network is the same
            "walled triangular": lattice_packing(n, seed=1).drop_vars("overlap"),
        }
        for name, packing in inputs.items():
            row = measure(name, packing, args.repeat, args.networkx_max)
            rows.append(row)
            print(
                f"{row['input']:>17} N={row['N']:6d} C={row['contacts']:6d} "
                f"sweep {1e3 * row['sweep_wall_s']:7.2f} ms wall {1e3 * row['sweep_cpu_s']:7.2f}"
                f" ms CPU | thresholded 61: {row['thresholded_61_cpu_s']:7.3f} s, all "
                f"{row['distinct_forces']}: ~{row['thresholded_all_est_cpu_s']:8.1f} s | "
                f"networkx 61: {row.get('networkx_61_cpu_s', float('nan')):7.3f} s | "
                f"agrees {row['agrees']} {row.get('networkx_agrees', '')}",
                flush=True,
            )
    if args.out:
        with open(args.out, "w") as stream:
            json.dump(rows, stream, indent=1)


if __name__ == "__main__":
    main()
