"""Cluster labelling: granet's breadth-first search against scipy.sparse.csgraph.

On the threshold networks of one DEM packing (sample A, N = 2048, seed 0, time step 2e-4 by
default; every threshold of the study's config.yaml grid), per network:

* granet: :func:`granet.network.clusters.connected_components` on the CSRGraph (compiled BFS);
* scipy, undirected: :func:`scipy.sparse.csgraph.connected_components` with ``directed=False``
  on a prebuilt ``csr_array`` of scipy's own types (float64 data, int32 indices: no conversion
  inside the call);
* scipy, strong: the same with ``directed=True, connection="strong"``: on a symmetric matrix the
  strongly connected components are the connected components, and scipy skips building the
  transpose (its fastest call here);
* scipy as a replacement: the ``csr_array`` built from the CSRGraph's int64 arrays, the strong
  labelling and the relabelling to granet's Clusters (isolated grains -1, clusters numbered by
  their smallest vertex, sizes), checked identical to granet's.

Times are CPU seconds per call (``time.process_time``, best of ``--repeats`` batches of
``--number`` calls, after a first compiling call), summed over the thresholds; the ratios are
taken in the same run. Make the packing once (about 20 CPU-s) or let the script make it:

    PYTHONPATH=src .venv/bin/python benchmarks/network/components_vs_scipy.py \\
        --packing /tmp/A-2048-0-dt2e-4.nc

Measured (two shared cores, scipy 1.17.1, 79 thresholds, two runs): granet 1.1-1.2 ms per
sweep; granet / scipy 0.13 against the undirected call, 0.34-0.36 against the strong call,
0.07 against the replacement. At N = 2048 scipy's fixed cost per call dominates (the strong
call takes 28 us on the 42-node network at f = 2.7, 62 us on the full one, granet 7 and 23 us),
so granet keeps its own labelling.
"""

from __future__ import annotations

import argparse
import json
import platform
import time
import timeit
from pathlib import Path

import numpy as np
import scipy
import yaml
from scipy.sparse import csgraph, csr_array

from granet.network.clusters import connected_components
from granet.network.graph import CSRGraph, bulk_contacts
from granet.thresholds import threshold_grid

ROOT = Path(__file__).resolve().parents[2]


def study_thresholds() -> np.ndarray:
    """The threshold grid of the study's config.yaml, as f/<F> values."""
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    return threshold_grid(config["thresholds"]) / 1000.0


def packing(path: Path | None):
    """The packing at ``path``, made (and written there, if given) when it does not exist."""
    if path is not None and path.exists():
        return path
    from granet.dem import sample_parameters, simulate_packing
    from granet.io import write_packing

    made = simulate_packing(sample_parameters("A").replace(time_step=2e-4), 2048, seed=0)
    if path is None:
        return made
    write_packing(made, path)
    return path


def as_matrix(graph: CSRGraph) -> csr_array:
    """The CSRGraph as a scipy sparse adjacency matrix in scipy's own index and data types."""
    n = graph.n_vertices
    ones = np.ones(graph.indices.size, dtype=np.float64)
    indices, indptr = graph.indices.astype(np.int32), graph.indptr.astype(np.int32)
    return csr_array((ones, indices, indptr), shape=(n, n))


def strong_components(matrix: csr_array) -> tuple[int, np.ndarray]:
    """Connected components of a symmetric adjacency matrix as its strong components."""
    return csgraph.connected_components(matrix, directed=True, connection="strong")


def scipy_clusters(graph: CSRGraph) -> tuple[np.ndarray, np.ndarray]:
    """granet's (label, sizes) computed with scipy: isolated vertices get -1 and the clusters
    are renumbered in the order of their smallest vertex (scipy gives every vertex a label)."""
    count, label = strong_components(as_matrix(graph))
    node = graph.degree > 0
    # scipy's strong labels do not follow the smallest vertex: rank the clusters (components
    # with a node) by their smallest vertex, the isolated vertices' components last
    smallest = np.unique(label, return_index=True)[1]
    has_node = np.zeros(count, dtype=bool)
    has_node[label[node]] = True
    order = np.argsort(np.where(has_node, smallest, graph.n_vertices + smallest), kind="stable")
    rank = np.empty(count, dtype=np.int64)
    rank[order] = np.arange(count)
    label = np.where(node, rank[label], -1)
    return label, np.bincount(label[node], minlength=int(has_node.sum()))


def best_seconds(function, number: int, repeats: int) -> float:
    """Best CPU seconds per call over ``repeats`` batches of ``number`` calls."""
    timer = timeit.Timer(function, timer=time.process_time)
    return min(timer.repeat(repeat=repeats, number=number)) / number


def main(argv=None) -> dict:
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--packing", type=Path, default=None, help="packing file (made if absent)")
    parser.add_argument("--number", type=int, default=200, help="calls per timed batch")
    parser.add_argument("--repeats", type=int, default=5, help="timed batches (best kept)")
    args = parser.parse_args(argv)

    contacts = bulk_contacts(packing(args.packing))
    totals = {"granet": 0.0, "scipy_undirected": 0.0, "scipy_strong": 0.0, "scipy_replacement": 0.0}
    rows = []
    for f in study_thresholds():
        graph = contacts.network(float(f))
        clusters = connected_components(graph)  # the first call compiles (or loads the cache)
        label, sizes = scipy_clusters(graph)
        if not (np.array_equal(label, clusters.label) and np.array_equal(sizes, clusters.sizes)):
            raise AssertionError(f"scipy and granet label the network at f = {f} differently")
        matrix = as_matrix(graph)
        times = {
            "granet": best_seconds(
                lambda g=graph: connected_components(g), args.number, args.repeats
            ),
            "scipy_undirected": best_seconds(
                lambda m=matrix: csgraph.connected_components(m, directed=False),
                args.number,
                args.repeats,
            ),
            "scipy_strong": best_seconds(
                lambda m=matrix: strong_components(m), args.number, args.repeats
            ),
            "scipy_replacement": best_seconds(
                lambda g=graph: scipy_clusters(g), args.number, args.repeats
            ),
        }
        for key, value in times.items():
            totals[key] += value
        rows.append(
            {
                "f": float(f),
                "nodes": graph.n_nodes,
                "edges": graph.n_edges,
                "clusters": clusters.count,
                **times,
            }  # fmt: skip
        )
    result = {
        "packing": str(args.packing) if args.packing else "made in memory (A, 2048, seed 0)",
        "thresholds": len(rows),
        "vertices": contacts.n_bulk,
        "seconds_per_sweep": totals,
        "ratio_granet_over_scipy": {
            name: totals["granet"] / totals[name] for name in totals if name != "granet"
        },
        "scipy": scipy.__version__,
        "python": platform.python_version(),
        "rows": rows,
    }
    print(json.dumps({k: v for k, v in result.items() if k != "rows"}, indent=2))
    for row in rows[:: max(1, len(rows) // 8)]:
        print(
            f"f={row['f']:.3f} nodes={row['nodes']} edges={row['edges']} "
            f"clusters={row['clusters']}: granet {1e6 * row['granet']:.1f} us, scipy "
            f"{1e6 * row['scipy_undirected']:.1f} us (undirected), "
            f"{1e6 * row['scipy_strong']:.1f} us (strong), "
            f"{1e6 * row['scipy_replacement']:.1f} us (as a replacement)"
        )
    return result


if __name__ == "__main__":
    main()
