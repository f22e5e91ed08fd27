"""Speed of granet.network against networkx and igraph, in the same run, on one packing per size.

For each N (one subprocess each, so that peak memory is per size):

* granet: the whole metric set (``analyze_packing``, default grid of 61 thresholds) with 1 and
  with 2 threads, and the all-pairs distance histograms alone over the same 61 networks;
* igraph and networkx: the metrics they offer too (degree histogram, components, all-pairs
  distances, triangles, average clustering, transitivity) over the same 61 networks, and the
  all-pairs distances alone; networkx only up to ``--networkx-max`` and igraph over all
  thresholds only up to ``--igraph-max`` (above: f = 0 alone, the totals estimated by N^2
  scaling from the largest size measured, and marked as estimates; granet then runs with one
  thread only and without the common-set timing, to keep the run short);
* agreement: distance histograms, triangles and component sizes compared exactly with igraph;
* peak resident memory of the subprocess, against the N^2 bytes of a one-byte distance matrix.

Wall and CPU seconds are both reported: the machine is shared, so compare the ratios of one run.

    .venv/bin/python benchmarks/network/bench.py --sizes 512 2048 8192 32768 \\
        --out results/benchmarks/network.json
"""

from __future__ import annotations

import argparse
import json
import os
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

HERE = Path(__file__).resolve().parent


def _timed(function, *args, **kwargs):
    wall = time.perf_counter()
    cpu = time.process_time()
    result = function(*args, **kwargs)
    return result, time.perf_counter() - wall, time.process_time() - cpu


def _igraph_graph(contacts, f):
    import igraph

    keep = contacts.edge_mask(f)
    edges = np.column_stack([contacts.first[keep], contacts.second[keep]])
    return igraph.Graph(n=contacts.n_bulk, edges=edges.tolist())


def _igraph_common(graph):
    """The metrics igraph offers that granet computes too, for one threshold network."""
    degree = np.bincount(graph.degree(), minlength=1)
    sizes = [len(c) for c in graph.connected_components() if len(c) > 1]
    histogram = graph.path_length_hist(directed=False)
    triangles = len(graph.list_triangles())
    with_edges = graph.subgraph([v for v in range(graph.vcount()) if graph.degree(v) > 0])
    clustering = (
        float(np.mean(with_edges.transitivity_local_undirected(mode="zero")))
        if with_edges.vcount()
        else float("nan")
    )
    transitivity = graph.transitivity_undirected(mode="zero")
    return degree, sizes, histogram, triangles, clustering, transitivity


def _networkx_common(graph):
    import networkx as nx

    degree = nx.degree_histogram(graph)
    sizes = [len(c) for c in nx.connected_components(graph)]
    counts = {}
    for _, lengths in nx.all_pairs_shortest_path_length(graph):
        for length in lengths.values():
            counts[length] = counts.get(length, 0) + 1
    triangles = sum(nx.triangles(graph).values()) // 3
    clustering = nx.average_clustering(graph) if graph.number_of_nodes() else float("nan")
    transitivity = nx.transitivity(graph)
    return degree, sizes, counts, triangles, clustering, transitivity


def measure_one(n_bulk: int, folder: Path, networkx_max: int, igraph_max: int) -> dict:
    """Every timing for one size (run in its own process)."""
    from granet.network import DEFAULT_THRESHOLDS, analyze_packing, threshold_graph
    from granet.network.clusters import connected_components
    from granet.network.distance import distance_histograms
    from granet.network.graph import bulk_contacts
    from granet.network.loops import loop_statistics

    sys.path.insert(0, str(HERE))
    from packings import packing_file

    # compile (or load from the cache) every kernel before timing
    analyze_packing(packing_file(200, folder, seed=1), [0.0, 1.0], threads=2)
    path = packing_file(n_bulk, folder)
    thresholds = DEFAULT_THRESHOLDS
    result = {"n_bulk": n_bulk, "thresholds": len(thresholds)}

    for threads in (1, 2) if n_bulk <= igraph_max else (1,):
        metrics, wall, cpu = _timed(analyze_packing, path, thresholds, threads=threads)
        result[f"granet_all_threads{threads}"] = {"wall": wall, "cpu": cpu}
    result["n_nodes_f0"] = int(metrics["node_count"].sel(f=0.0))
    result["n_edges_f0"] = int(metrics["edge_count"].sel(f=0.0))

    contacts = bulk_contacts(path)
    networks = [contacts.network(f) for f in thresholds]

    def granet_distances():
        return [distance_histograms(g) for g in networks]

    def granet_common():
        out = []
        for g in networks:
            clusters = connected_components(g)
            marked = clusters.label == clusters.largest if clusters.largest >= 0 else None
            out.append((np.bincount(g.degree), clusters.sizes, distance_histograms(g, marked)))
            out[-1] += (loop_statistics(g),)
        return out

    histograms, wall, cpu = _timed(granet_distances)
    result["granet_distances"] = {"wall": wall, "cpu": cpu}
    if n_bulk <= igraph_max:
        _, wall, cpu = _timed(granet_common)
        result["granet_common"] = {"wall": wall, "cpu": cpu}
    _, wall, cpu = _timed(distance_histograms, networks[0])
    result["granet_distances_f0"] = {"wall": wall, "cpu": cpu}

    # igraph, same networks
    graphs = [_igraph_graph(contacts, f) for f in thresholds]
    _, wall, cpu = _timed(graphs[0].path_length_hist, directed=False)
    result["igraph_distances_f0"] = {"wall": wall, "cpu": cpu}
    agree = True
    if n_bulk <= igraph_max:
        ig_hist, wall, cpu = _timed(lambda: [g.path_length_hist(directed=False) for g in graphs])
        result["igraph_distances"] = {"wall": wall, "cpu": cpu}
        ig_common, wall, cpu = _timed(lambda: [_igraph_common(g) for g in graphs])
        result["igraph_common"] = {"wall": wall, "cpu": cpu}
        for ours, theirs, common, g in zip(histograms, ig_hist, ig_common, networks, strict=True):
            counts = np.zeros(ours[0].counts.size, dtype=np.int64)
            for start, _, count in theirs.bins():
                start = int(start)
                if start >= counts.size:
                    agree = False
                    break
                counts[start] = 2 * count  # igraph counts unordered pairs
            agree &= np.array_equal(counts, ours[0].counts)
            agree &= loop_statistics(g).triangles == common[3]
            agree &= sorted(connected_components(g).sizes.tolist()) == sorted(common[1])
        result["igraph_agrees"] = bool(agree)

    if n_bulk <= networkx_max:
        nx_graphs = [threshold_graph(contacts, f) for f in thresholds]
        _, wall, cpu = _timed(lambda: [_networkx_common(g) for g in nx_graphs])
        result["networkx_common"] = {"wall": wall, "cpu": cpu}

    result["peak_rss_mb"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    result["distance_matrix_uint8_mb"] = n_bulk * n_bulk / 2**20
    return result


def _ratio(slow, fast):
    return slow / fast if fast > 0 else float("nan")


def report(results: list[dict]) -> str:
    """Markdown tables of the measured seconds and ratios (CPU seconds; wall in brackets)."""
    lines = [
        "| N | granet all metrics, 1 thread | 2 threads | granet distances (61) | "
        "igraph distances (61) | igraph / granet | f = 0: granet | igraph | ratio |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    largest_measured = {}
    for r in results:
        one = r["granet_all_threads1"]
        two = r.get("granet_all_threads2", {"cpu": float("nan"), "wall": float("nan")})
        ours = r["granet_distances"]
        f0_ours = r["granet_distances_f0"]["cpu"]
        f0_ig = r["igraph_distances_f0"]["cpu"]
        if "igraph_distances" in r:
            ig = r["igraph_distances"]["cpu"]
            largest_measured["igraph"] = (r["n_bulk"], ig)
            ig_text = f"{ig:.3g}"
        else:
            n0, t0 = largest_measured["igraph"]
            ig = t0 * (r["n_bulk"] / n0) ** 2
            ig_text = f"~{ig:.3g} (est.)"
        lines.append(
            f"| {r['n_bulk']} | {one['cpu']:.3g} ({one['wall']:.3g}) | "
            f"{two['cpu']:.3g} ({two['wall']:.3g}) | {ours['cpu']:.3g} | {ig_text} | "
            f"{_ratio(ig, ours['cpu']):.1f}x | {f0_ours:.3g} | {f0_ig:.3g} | "
            f"{_ratio(f0_ig, f0_ours):.1f}x |"
        )
    lines += [
        "",
        "| N | granet common set | igraph common set | networkx common set | "
        "igraph / granet | networkx / granet | igraph agrees | peak RSS MB | N^2 bytes MB |",
        "|---|---|---|---|---|---|---|---|---|",
    ]
    for r in results:
        if "granet_common" not in r:
            continue
        ours = r["granet_common"]["cpu"]
        ig = r.get("igraph_common", {}).get("cpu")
        nx_time = r.get("networkx_common", {}).get("cpu")
        if nx_time is not None:
            largest_measured["networkx"] = (r["n_bulk"], nx_time)
            nx_text = f"{nx_time:.3g}"
        else:
            n0, t0 = largest_measured["networkx"]
            nx_time = t0 * (r["n_bulk"] / n0) ** 2
            nx_text = f"~{nx_time:.3g} (est.)"
        ig_text = f"{ig:.3g}" if ig is not None else "-"
        lines.append(
            f"| {r['n_bulk']} | {ours:.3g} | {ig_text} | {nx_text} | "
            f"{_ratio(ig, ours) if ig else float('nan'):.1f}x | {_ratio(nx_time, ours):.1f}x | "
            f"{r.get('igraph_agrees', '-')} | {r['peak_rss_mb']:.0f} | "
            f"{r['distance_matrix_uint8_mb']:.0f} |"
        )
    return "\n".join(lines)


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=int, nargs="*", default=[512, 2048, 8192, 32768])
    parser.add_argument("--networkx-max", type=int, default=2048)
    parser.add_argument("--igraph-max", type=int, default=8192)
    parser.add_argument("--folder", default=None, help="where the packing files go (temp dir)")
    parser.add_argument("--out", default=None, help="JSON file for the raw numbers")
    parser.add_argument(
        "--previous", default=None, help="JSON lines of sizes measured earlier, for the tables"
    )
    parser.add_argument("--one", type=int, default=None, help=argparse.SUPPRESS)
    args = parser.parse_args(argv)
    folder = Path(args.folder or tempfile.mkdtemp(prefix="granet-bench-"))
    folder.mkdir(parents=True, exist_ok=True)
    if args.one is not None:
        print(json.dumps(measure_one(args.one, folder, args.networkx_max, args.igraph_max)))
        return 0
    results = []
    if args.previous:
        results = [json.loads(line) for line in Path(args.previous).read_text().splitlines()]
    for n_bulk in args.sizes:
        command = [sys.executable, __file__, "--one", str(n_bulk), "--folder", str(folder)]
        command += ["--networkx-max", str(args.networkx_max), "--igraph-max", str(args.igraph_max)]
        done = subprocess.run(command, capture_output=True, text=True, check=True, env=os.environ)
        results.append(json.loads(done.stdout.strip().splitlines()[-1]))
        print(json.dumps(results[-1]), file=sys.stderr, flush=True)
    if args.out:
        Path(args.out).parent.mkdir(parents=True, exist_ok=True)
        Path(args.out).write_text(json.dumps(results, indent=1))
    print(report(results))
    return 0


if __name__ == "__main__":
    sys.exit(main())
