"""granet's pebble games checked against RigidLibrary, run as a separate program.

RigidLibrary (Henkes et al., the frictional pebble game of Henkes, Quint, Fily & Schwarz, PRL 116,
028301, 2016) is the public reference code of the (3, 3) frictional game. It is GPL-licensed and
is not part of granet: this script never imports it. It

1. exports each packing's threshold network to RigidLibrary's lattice input format (the one its
   ``Configuration_Legacy.readLatticedata`` reads): ``particle_positions_<tag>_open.txt``, rows
   ``id, x, y`` of every bulk grain, and ``Adjacency_list_<tag>_open.txt``, rows
   ``i, j, n_x, n_y, sliding`` of every bulk–bulk contact with F > f <F> (indices from 1;
   ``sliding`` 1 for a fully mobilised contact). Wall grains and their contacts are left out,
   as granet's rigidity analysis leaves them out (docs/rigidity.md);
2. runs RigidLibrary in a subprocess (``--oracle-python``, default this interpreter) through a
   small driver that reads those files with RigidLibrary's reader, plays its ``Pebbles`` game
   ((3, 3) or (2, 3)) and its ``rigid_cluster`` decomposition, and writes the raw results as JSON;
3. compares them with ``granet.network.rigidity.rigid_clusters`` and prints a table: floppy modes
   F = k N - I (RigidLibrary's free pebbles), redundant bonds (its failed bonds), the number of
   rigid clusters, the largest rigid cluster's grains and contacts, and whether the two
   decompositions are the same partition of the contacts.

The export reads the packing file alone (``granet.io``), not granet's network code, so the network
RigidLibrary plays is built apart from the one granet plays; the script checks that they are the
same (contacts, threshold network, sliding contacts) before it compares.

Modes (``--modes``): ``frictional``, the (3, 3) game with the sliding rule of docs/rigidity.md
(|F_t| >= (1 - tol) mu F_n, tol = ``SLIDING_TOLERANCE``; ``--strict`` uses RigidLibrary's own rule
|F_t| / F_n > mu instead, and granet is then given the same sliding contacts); ``all-sliding``,
the (3, 3) game with every contact sliding (the mu -> 0 limit, one bond per contact);
``frictionless``, the (2, 3) bar–joint game.

    mkdir -p /tmp/rigidlibrary     # RigidLibrary's code: three files and numpy are enough
    for f in Pebbles.py Configuration.py Configuration_Legacy.py; do
        git --git-dir=<a clone of RigidLibrary>/.git show HEAD:$f > /tmp/rigidlibrary/$f
    done
    PYTHONPATH=src .venv/bin/python benchmarks/network/rigidity_oracle.py \\
        --rigidlibrary /tmp/rigidlibrary \\
        --packings results/packings/A/N512/seed0.nc results/packings/C/N2048/seed0.nc

The commands and the numbers measured are in docs/rigidity.md ("Checked against RigidLibrary").
Exit status 1 when any compared number differs.
"""

from __future__ import annotations

import argparse
import json
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from granet.io import load_packing, minimum_image, packing_box
from granet.network.rigidity import SLIDING_TOLERANCE, rigid_clusters

MODES = ("frictional", "all-sliding", "frictionless")

# The driver runs in the oracle's process with the RigidLibrary checkout first on sys.path. Its
# search functions recurse once per grain of a pebble path, so it runs in a thread with a large
# stack and a raised recursion limit.
DRIVER = r"""
import json
import sys
import threading


def play(library, manifest_path, out_path):
    sys.path.insert(0, library)
    import Configuration_Legacy
    import Pebbles

    manifest = json.load(open(manifest_path))
    results = []
    for case in manifest["cases"]:
        conf = Configuration_Legacy.Configuration(manifest["folder"], "lattice", bc="open")
        conf.readLatticedata(case["lattice"], "open", False)
        if conf.noConf:
            raise RuntimeError("RigidLibrary read no network for " + case["lattice"])
        game = Pebbles.Pebbles(conf, case["k"], 3, "nothing", False)
        game.play_game()
        _, sizes, bond_sizes, labels, big = game.rigid_cluster()
        results.append({
            "n_grains": int(game.N),
            "contacts": int(conf.ncon),
            "bonds": int(game.ncon2),
            "free_pebbles": int(game.freepeb),
            "failed_bonds": int(game.fail),
            "bond_first": [int(v) for v in game.Ifull],
            "bond_second": [int(v) for v in game.Jfull],
            "bond_cluster": [int(v) for v in game.cluster],
            "bond_overconstrained": [bool(v) for v in game.Overcon],
            "grain_clusters": [[int(v) for v in row] for row in game.pcluster],
            "largest_label": int(game.maxidx),
            "largest_grains": int(big),
            "cluster_sizes": [int(v) for v in sizes],
            "cluster_bond_sizes": [int(v) for v in bond_sizes],
            "cluster_labels": [int(v) for v in labels],
        })
    json.dump({"results": results}, open(out_path, "w"))


def main():
    sys.setrecursionlimit(1000000)
    threading.stack_size(1 << 29)
    failure = []

    def run():
        try:
            play(*sys.argv[1:4])
        except BaseException as error:
            failure.append(error)
            raise

    thread = threading.Thread(target=run)
    thread.start()
    thread.join()
    sys.exit(1 if failure else 0)


main()
"""


def bulk_network(path, threshold, mode, strict=False, tolerance=SLIDING_TOLERANCE):
    """The bulk threshold network of a packing file, read from the file (not from granet's
    network code).

    Parameters
    ----------
    path : packing file (granet format)
    threshold : f/<F>; edges are the bulk–bulk contacts with F > f <F> (all at f = 0), <F> the
        mean normal force over all bulk–bulk contacts
    mode : one of :data:`MODES`
    strict : sliding when |F_t| / F_n > mu (RigidLibrary's rule) instead of the tolerance rule
    tolerance : relative tolerance of the rule |F_t| >= (1 - tol) mu F_n

    Returns
    -------
    dict: ``position`` (N, 2) of the bulk grains, ``first``, ``second`` (C,) bulk indices of the
    bulk–bulk contacts in file order, ``edge`` bool (C,) the edges at the threshold, ``sliding``
    bool (C,), ``normal`` (C, 2) unit vectors from first to second.
    """
    ds = load_packing(path)
    wall = np.asarray(ds["wall"].values) != 0 if "wall" in ds else np.zeros(ds.sizes["grain"], bool)
    bulk = np.flatnonzero(~wall)
    renumber = np.full(wall.size, -1, dtype=np.int64)
    renumber[bulk] = np.arange(bulk.size)
    ci = np.asarray(ds["contact_i"].values, dtype=np.int64)
    cj = np.asarray(ds["contact_j"].values, dtype=np.int64)
    keep = ~wall[ci] & ~wall[cj]
    first, second = renumber[ci[keep]], renumber[cj[keep]]
    swap = first > second
    first, second = np.where(swap, second, first), np.where(swap, first, second)
    normal_force = np.asarray(ds["normal_force"].values, dtype=np.float64)[keep]
    edge = np.ones(first.size, dtype=bool)
    if threshold > 0:
        edge = normal_force > threshold * normal_force.mean()
    if mode == "frictional":
        if "tangential_force" not in ds or "friction" not in ds.attrs:
            raise ValueError(f"{path}: the frictional mode needs tangential forces and 'friction'")
        mu = float(ds.attrs["friction"])
        tangential = np.abs(np.asarray(ds["tangential_force"].values, dtype=np.float64)[keep])
        if strict:
            with np.errstate(divide="ignore", invalid="ignore"):
                sliding = tangential / normal_force > mu
        else:
            sliding = tangential >= (1.0 - tolerance) * mu * normal_force
    else:
        sliding = np.full(first.size, mode == "all-sliding")
    position = np.asarray(ds["position"].values, dtype=np.float64)[bulk]
    delta = minimum_image(position[second] - position[first], packing_box(ds, str(path)))
    normal = delta / np.hypot(delta[:, 0], delta[:, 1])[:, None]
    return {
        "position": position,
        "first": first,
        "second": second,
        "edge": edge,
        "sliding": sliding,
        "normal": normal,
    }


def write_oracle_input(network, folder, tag):
    """Write one network in RigidLibrary's lattice format (``readLatticedata(tag, "open")``).

    Returns
    -------
    int64 (E,): the contact (index into the network's contact arrays) of each adjacency row.
    """
    folder = Path(folder)
    position = network["position"]
    ids = np.arange(1, position.shape[0] + 1)
    np.savetxt(
        folder / f"particle_positions{tag}open.txt",
        np.column_stack([ids, position]),
        fmt=["%d", "%.17g", "%.17g"],
        delimiter=",",
    )
    rows = np.flatnonzero(network["edge"])
    if rows.size < 2:
        raise ValueError(f"{tag}: RigidLibrary's reader needs at least 2 contacts, got {rows.size}")
    table = np.column_stack(
        [
            network["first"][rows] + 1,
            network["second"][rows] + 1,
            network["normal"][rows],
            network["sliding"][rows].astype(int),
        ]
    )
    np.savetxt(
        folder / f"Adjacency_list{tag}open.txt",
        table,
        fmt=["%d", "%d", "%.17g", "%.17g", "%d"],
        delimiter=",",
    )
    return rows


def run_oracle(library, cases, folder, python, timeout):
    """Run RigidLibrary on the written networks in a subprocess; returns its results and log."""
    folder = Path(folder)
    driver = folder / "rigidlibrary_driver.py"
    driver.write_text(DRIVER)
    manifest = folder / "manifest.json"
    manifest.write_text(json.dumps({"folder": str(folder), "cases": cases}))
    out = folder / "oracle.json"
    log = folder / "oracle.log"
    with open(log, "w") as stream:
        process = subprocess.run(
            [python, str(driver), str(library), str(manifest), str(out)],
            stdout=stream,
            stderr=subprocess.STDOUT,
            timeout=timeout,
            cwd=folder,
            check=False,
        )
    if process.returncode != 0:
        tail = log.read_text()[-3000:]
        raise RuntimeError(f"RigidLibrary failed (exit {process.returncode}); log {log}:\n{tail}")
    return json.loads(out.read_text())["results"], log


def _bond_rows(result, rows):
    """The adjacency row (0..E-1) of each of RigidLibrary's bonds, by its pair of grains."""
    first = result["bond_first"]
    second = result["bond_second"]
    heads = zip(first[: rows.size], second[: rows.size], strict=True)
    pair_row = {pair: r for r, pair in enumerate(heads)}
    return np.array([pair_row[pair] for pair in zip(first, second, strict=True)], dtype=np.int64)


def oracle_clusters(result, rows):
    """RigidLibrary's decomposition as contact sets.

    Its bonds are the contacts in file order, then the second bond of every sticking contact in
    the same order; a bond's label is its rigid cluster (-1: none).

    Returns
    -------
    dict label -> frozenset of contacts (indices into the network's contact arrays), and the
    number of contacts whose bonds carry different labels (0 expected).
    """
    label = np.asarray(result["bond_cluster"])
    n_rows = rows.size
    bond_row = _bond_rows(result, rows)
    split = 0
    row_label = np.full(n_rows, -1)
    for r in range(n_rows):
        labels = set(label[bond_row == r].tolist())
        if len(labels) > 1:
            split += 1
        row_label[r] = max(labels)
    clusters = {}
    for lab in sorted(set(row_label.tolist()) - {-1}):
        clusters[lab] = frozenset(rows[row_label == lab].tolist())
    return clusters, split


def compare(path, threshold, mode, library, python, timeout, strict):
    """One (packing, threshold, mode): granet's numbers, RigidLibrary's, and whether they agree."""
    network = bulk_network(path, threshold, mode, strict)
    k = 2 if mode == "frictionless" else 3
    with tempfile.TemporaryDirectory(prefix="rigidity-oracle-") as folder:
        rows = write_oracle_input(network, folder, "_net_")
        start = time.perf_counter()
        (result,), _ = run_oracle(library, [{"lattice": "_net_", "k": k}], folder, python, timeout)
        oracle_seconds = time.perf_counter() - start
    clusters, split = oracle_clusters(result, rows)
    first, second = network["first"], network["second"]
    oracle_grains = {
        lab: {int(v) for c in cs for v in (first[c], second[c])} for lab, cs in clusters.items()
    }
    if clusters:
        largest = max(clusters, key=lambda lab: (len(oracle_grains[lab]), len(clusters[lab]), -lab))
        oracle_largest = (len(oracle_grains[largest]), len(clusters[largest]))
    else:
        oracle_largest = (0, 0)

    game = "frictionless" if mode == "frictionless" else "frictional"
    if mode == "frictional" and not strict:
        sliding = None  # granet's own rule, from the file's forces and friction
    else:
        sliding = network["sliding"]
    ours = rigid_clusters(path, threshold, game=game, sliding=sliding)
    if not (np.array_equal(ours.first, first) and np.array_equal(ours.second, second)):
        raise RuntimeError(f"{path}: granet's bulk contacts are not the exported ones")
    if not np.array_equal(ours.contact_bonds > 0, network["edge"]):
        raise RuntimeError(f"{path}: granet's threshold network is not the exported one")
    if game == "frictional":
        granet_sliding = (ours.contact_bonds == 1) & network["edge"]
        if not np.array_equal(granet_sliding, network["sliding"] & network["edge"]):
            raise RuntimeError(f"{path}: granet's sliding contacts are not the exported ones")
    granet_clusters = {
        frozenset(np.flatnonzero(ours.contact_cluster == c).tolist())
        for c in range(ours.cluster_count)
    }
    oracle_over = _overconstrained(result, rows)
    row = {
        "packing": str(path),
        "mode": mode + (" (strict)" if strict and mode == "frictional" else ""),
        "f": threshold,
        "N": ours.n_grains,
        "contacts": int(rows.size),
        "sliding": int(np.count_nonzero(network["sliding"][rows])) if k == 3 else 0,
        "F": (ours.floppy_modes, result["free_pebbles"]),
        "redundant": (ours.redundant_constraints, result["failed_bonds"]),
        "clusters": (ours.cluster_count, len(clusters)),
        "largest_grains": (ours.largest_grains, oracle_largest[0]),
        "largest_contacts": (ours.largest_contacts, oracle_largest[1]),
        "oracle_reported_largest_grains": result["largest_grains"],
        "overconstrained": (ours.overconstrained_count, len(oracle_over)),
        "oracle_overconstrained_within": oracle_over <= set(np.flatnonzero(ours.overconstrained)),
        "same_partition": granet_clusters == set(clusters.values()) and split == 0,
        "oracle_seconds": oracle_seconds,
    }
    compared = ("F", "redundant", "clusters", "largest_grains", "largest_contacts")
    row["agree"] = (
        all(row[key][0] == row[key][1] for key in compared)
        and row["same_partition"]
        and result["largest_grains"] == oracle_largest[0]
    )
    return row


def _overconstrained(result, rows):
    """Contacts (indices into the network's contact arrays) with a bond that RigidLibrary marks
    overconstrained. Informative only: it marks the bonds between grains on the last path of
    each failed search, not every bond of the circuits, so it is expected to be a part of
    granet's set."""
    marked = np.asarray(result["bond_overconstrained"], dtype=bool)
    return set(rows[_bond_rows(result, rows)[marked]].tolist())


def _pair(row, key):
    return f"{row[key][0]}/{row[key][1]}"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument(
        "--rigidlibrary",
        required=True,
        type=Path,
        help="a RigidLibrary checkout (holds Pebbles.py, Configuration_Legacy.py)",
    )
    parser.add_argument("--packings", nargs="+", required=True, type=Path)
    parser.add_argument("--thresholds", nargs="+", type=float, default=[0.0, 0.5, 1.0])
    parser.add_argument("--modes", nargs="+", choices=MODES, default=list(MODES))
    parser.add_argument(
        "--strict",
        action="store_true",
        help="RigidLibrary's sliding rule |F_t|/F_n > mu (frictional mode)",
    )
    parser.add_argument(
        "--oracle-python",
        default=sys.executable,
        help="interpreter that runs RigidLibrary (needs numpy)",
    )
    parser.add_argument("--timeout", type=float, default=1800.0, help="seconds per oracle run")
    parser.add_argument("--json", type=Path, help="write the rows here as well")
    args = parser.parse_args(argv)
    for name in ("Pebbles.py", "Configuration_Legacy.py"):
        if not (args.rigidlibrary / name).is_file():
            parser.error(f"{args.rigidlibrary} is not a RigidLibrary checkout (no {name})")

    header = (
        "packing",
        "mode",
        "f",
        "N",
        "C",
        "slid",
        "F g/RL",
        "redund g/RL",
        "clusters g/RL",
        "largest grains g/RL",
        "largest contacts g/RL",
        "partition",
        "overcon g/RL",
        "RL s",
    )
    print(" | ".join(header))
    rows = []
    for path in args.packings:
        for mode in args.modes:
            for f in args.thresholds:
                row = compare(
                    path, f, mode, args.rigidlibrary, args.oracle_python, args.timeout, args.strict
                )
                rows.append(row)
                name = "/".join(Path(row["packing"]).parts[-3:])
                print(
                    " | ".join(
                        [
                            name,
                            row["mode"],
                            f"{f:g}",
                            str(row["N"]),
                            str(row["contacts"]),
                            str(row["sliding"]),
                            _pair(row, "F"),
                            _pair(row, "redundant"),
                            _pair(row, "clusters"),
                            _pair(row, "largest_grains"),
                            _pair(row, "largest_contacts"),
                            "same" if row["same_partition"] else "DIFFERENT",
                            _pair(row, "overconstrained")
                            + ("" if row["oracle_overconstrained_within"] else " (not within)"),
                            f"{row['oracle_seconds']:.1f}",
                        ]
                    ),
                    flush=True,
                )
    if args.json:
        args.json.write_text(json.dumps(rows, indent=1))
    bad = [row for row in rows if not row["agree"]]
    print(f"{len(rows) - len(bad)} of {len(rows)} networks agree")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
