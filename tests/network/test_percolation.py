"""The exact percolation sweep against granet's thresholded networks, networkx and closed forms."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from granet.interop.lammps import read_lammps_packing
from granet.io import packing_from_arrays
from granet.network import analyze_packing
from granet.network.clusters import connected_components, mean_cluster_size
from granet.network.graph import bulk_contacts
from granet.network.percolation import (
    WRAP_KINDS,
    percolation_sweep,
    percolation_sweep_edges,
)
from granet.network.synthetic import periodic_square_packing, square_lattice_bonds
from granet.testing import lammps

from .graphs import random_graphs

LMP = lammps.find_lmp()


def probe_thresholds(sweep, extra=()):
    """f = 0, every distinct threshold, just below and above each, and a uniform grid."""
    t = sweep.threshold
    grid = np.linspace(0.0, 1.2 * t[0], 97)
    return np.unique(np.concatenate([[0.0], t, t * (1 - 1e-9), t * (1 + 1e-9), grid, extra]))


def thresholded(contacts, f):
    """The statistics of granet's threshold network at f, computed the granet way."""
    graph = contacts.network(f)
    clusters = connected_components(graph)
    mean, weighted = mean_cluster_size(clusters)
    finite = clusters.finite_sizes.astype(np.int64)
    return {
        "edge_count": graph.n_edges,
        "node_count": graph.n_nodes,
        "cluster_count": clusters.count,
        "largest_cluster_size": clusters.largest_size,
        "largest_cluster_fraction": clusters.largest_size / contacts.n_bulk,
        "mean_cluster_size": mean,
        "mean_cluster_size_weighted": weighted,
        "susceptibility": float((finite**2).sum()) / contacts.n_bulk,
    }


def tied_packing():
    """A periodic packing whose forces take five values only (many ties, one of them zero)."""
    ds = periodic_square_packing(9, 7, seed=5, bond_fraction=0.8)
    rng = np.random.default_rng(8)
    ds["normal_force"].values[:] = rng.integers(0, 5, ds.sizes["contact"]) * 0.25
    return ds


def packings(packing_files, dem_packing_file):
    return {
        "lattice": packing_files[1],
        "dem": dem_packing_file,
        "periodic-full": periodic_square_packing(10, 12, seed=1),
        "periodic-diluted": periodic_square_packing(14, seed=2, bond_fraction=0.7),
        "ties": tied_packing(),
    }


def test_sweep_equals_thresholded_networks_at_every_threshold(packing_files, dem_packing_file):
    for name, packing in packings(packing_files, dem_packing_file).items():
        contacts = bulk_contacts(packing)
        sweep = percolation_sweep(contacts)
        f = probe_thresholds(sweep)
        at = sweep.at(f)
        for i, value in enumerate(f):
            expected = thresholded(contacts, value)
            got = {key: at[key].values[i].item() for key in expected}
            # exact: integer sums, the same floating-point divisions as granet
            np.testing.assert_array_equal(
                list(got.values()), list(expected.values()), err_msg=f"{name} at f = {value!r}"
            )
        assert sweep.periodic == (contacts.box is not None), name


def test_sweep_thresholds_are_the_distinct_forces(packing_files, dem_packing_file):
    for name, packing in packings(packing_files, dem_packing_file).items():
        contacts = bulk_contacts(packing)
        sweep = percolation_sweep(contacts)
        distinct = np.unique(contacts.normal_force)[::-1]
        np.testing.assert_array_equal(sweep.force, distinct, err_msg=name)
        np.testing.assert_array_equal(
            sweep.edge_count, [(contacts.normal_force >= F).sum() for F in distinct]
        )
        # the network changes at each threshold: entry k holds just below t_k, not at it
        # (thresholds t_k > 0; a zero force enters at f = 0 only)
        positive = np.flatnonzero(sweep.threshold[1:] > 0)
        below = sweep.at(sweep.threshold[1:][positive] * (1 + 1e-12))
        np.testing.assert_array_equal(below["edge_count"].values, sweep.edge_count[positive])


def test_sweep_variables_are_those_of_analyze_packing(packing_file):
    f = [0.0, 0.4, 1.0, 1.7]
    metrics = analyze_packing(packing_file, f)
    at = percolation_sweep(packing_file).at(f)
    for name in (
        "node_count",
        "edge_count",
        "cluster_count",
        "largest_cluster_fraction",
        "mean_cluster_size",
        "mean_cluster_size_weighted",
    ):
        np.testing.assert_array_equal(at[name].values, metrics[name].values, err_msg=name)


def test_sweep_components_match_networkx():
    rng = np.random.default_rng(4)
    for graph in random_graphs(8):
        edges = np.array(graph.edges, dtype=np.int64).reshape(-1, 2)
        force = rng.exponential(1.0, edges.shape[0])
        sweep = percolation_sweep_edges(graph.number_of_nodes(), edges[:, 0], edges[:, 1], force)
        for f in (0.0, 0.3, 0.8, 1.5):
            keep = force > f * sweep.mean_force if f > 0 else np.ones(force.size, bool)
            sub = nx.Graph(edges[keep].tolist())
            sizes = sorted(len(c) for c in nx.connected_components(sub))
            at = sweep.at([f])
            assert int(at["cluster_count"][0]) == len(sizes)
            assert int(at["largest_cluster_size"][0]) == (sizes[-1] if sizes else 0)
            assert int(at["node_count"][0]) == sub.number_of_nodes()
            assert float(at["susceptibility"][0]) == pytest.approx(
                sum(s * s for s in sizes[:-1]) / graph.number_of_nodes(), rel=1e-12
            )


def unwrapping_search(n, first, second, position, box):
    """Wrap events of a periodic graph by breadth-first unwrapping (independent of the sweep).

    Every node gets the image vector that places it next to the node it was reached from
    (minimum-image branch vectors); an edge whose two ends disagree closes a winding loop.
    """
    length = np.array([box[1] - box[0], box[3] - box[2]])
    branch = position[second] - position[first]
    # the image of `second` that touches `first`: x_second + k L with |x_second + k L - x_first|
    # smallest
    image = -np.round(branch / length).astype(int)
    neighbours = [[] for _ in range(n)]
    for u, v, k in zip(first.tolist(), second.tolist(), image.tolist(), strict=True):
        neighbours[u].append((v, (k[0], k[1])))
        neighbours[v].append((u, (-k[0], -k[1])))
    placed = [None] * n
    wraps = dict.fromkeys(("x", "y", "cross"), False)
    for start in range(n):
        if placed[start] is not None or not neighbours[start]:
            continue
        placed[start] = (0, 0)
        queue = [start]
        windings = []
        while queue:
            u = queue.pop()
            for v, k in neighbours[u]:
                here = (placed[u][0] + k[0], placed[u][1] + k[1])
                if placed[v] is None:
                    placed[v] = here
                    queue.append(v)
                elif here != placed[v]:
                    windings.append((here[0] - placed[v][0], here[1] - placed[v][1]))
        wraps["x"] |= any(w[0] != 0 for w in windings)
        wraps["y"] |= any(w[1] != 0 for w in windings)
        if windings:
            a = windings[0]
            wraps["cross"] |= any(a[0] * b[1] != a[1] * b[0] for b in windings)
    wraps["either"] = wraps["x"] or wraps["y"]
    wraps["both"] = wraps["x"] and wraps["y"]
    return wraps


def test_wrapping_matches_an_unwrapping_search():
    cases = [
        periodic_square_packing(8, 11, seed=seed, bond_fraction=fraction)
        for seed, fraction in ((3, 1.0), (4, 0.75), (5, 0.6))
    ]
    cases.append(tied_packing())
    seen = dict.fromkeys(WRAP_KINDS, 0)
    probes = 0
    for packing in cases:
        contacts = bulk_contacts(packing)
        sweep = percolation_sweep(contacts)
        f = probe_thresholds(sweep)
        at = sweep.at(f)
        probes += f.size
        for i, value in enumerate(f):
            keep = contacts.edge_mask(value)
            expected = unwrapping_search(
                contacts.n_bulk,
                contacts.first[keep],
                contacts.second[keep],
                contacts.position,
                contacts.box,
            )
            for kind in WRAP_KINDS:
                assert bool(at[f"wraps_{kind}"].values[i]) == expected[kind], (kind, value)
                seen[kind] += expected[kind]
    # the cases exercise every event, present and absent
    assert all(0 < count < probes for count in seen.values()), seen


def ring_packing(n=12, forces=None):
    """n touching discs along y = 1/2 in the periodic box [0, n) x [0, n): a ring around x."""
    position = np.column_stack([np.arange(n) + 0.5, np.full(n, 0.5)])
    first = np.arange(n)
    second = (first + 1) % n
    forces = np.linspace(1.0, 2.0, n) if forces is None else forces
    return packing_from_arrays(position, np.full(n, 0.5), first, second, forces, box=(0, n, 0, n))


def test_a_ring_around_the_box_wraps_in_x_only_once_closed():
    forces = np.random.default_rng(2).permutation(np.linspace(1.0, 2.0, 12))
    sweep = percolation_sweep(ring_packing(forces=forces))
    weakest = forces.min() / forces.mean()
    assert sweep.wrapping_threshold("x") == weakest
    assert np.isnan(sweep.wrapping_threshold("y"))
    assert np.isnan(sweep.wrapping_threshold("cross"))
    at = sweep.at([0.0, weakest * (1 - 1e-12), weakest * (1 + 1e-12), 1.5])
    assert at["wraps_x"].values.tolist() == [True, True, False, False]
    assert not at["wraps_y"].values.any() and not at["wraps_both"].values.any()
    # the ring is one cluster of 12 from the weakest contact down, a path of 12 just above it
    assert at["largest_cluster_size"].values[:3].tolist() == [12, 12, 12]
    assert at["edge_count"].values[:3].tolist() == [12, 12, 11]


def test_torus_lattice_wraps_in_both_directions():
    # the full 3 x 3 square lattice on the torus: rows and columns are loops around x and y
    position, first, second, box = square_lattice_bonds(3)
    sweep = percolation_sweep_edges(9, first, second, np.ones(18), position=position, box=box)
    full = sweep.at([0.0])
    for kind in WRAP_KINDS:
        assert bool(full[f"wraps_{kind}"][0]), kind
    assert int(full["largest_cluster_size"][0]) == 9
    # one row and one column of a 4 x 4 torus: a cross of 7 nodes
    position, first, second, box = square_lattice_bonds(4)
    row = position[first[:16], 1] == 0.5  # the x bonds come first
    column = position[first[16:], 0] == 0.5
    keep = np.concatenate([row, column])
    sweep = percolation_sweep_edges(16, first[keep], second[keep], np.ones(8), 1.0, position, box)
    at = sweep.at([0.0])
    assert [bool(at[f"wraps_{kind}"][0]) for kind in WRAP_KINDS] == [True] * 5
    assert int(at["largest_cluster_size"][0]) == 7


def test_a_diagonal_loop_wraps_along_both_axes_but_is_no_cross():
    # a staircase (0,0) -> (1,0) -> (1,1) -> (2,1) -> (2,2) -> (0,2) -> (0,0) on a 3 x 3 torus:
    # winding (1, 1)
    n = 3
    path = [(0, 0), (1, 0), (1, 1), (2, 1), (2, 2), (0, 2)]
    index = [i * n + j for i, j in path]
    first = np.array(index)
    second = np.roll(first, -1)
    position = np.array([[i + 0.5, j + 0.5] for i in range(n) for j in range(n)])
    sweep = percolation_sweep_edges(9, first, second, np.arange(1.0, 7.0), position=position,
                                    box=(0, n, 0, n))  # fmt: skip
    at = sweep.at([0.0])
    wraps = {kind: bool(at[f"wraps_{kind}"][0]) for kind in WRAP_KINDS}
    assert wraps == {"x": True, "y": True, "either": True, "both": True, "cross": False}
    # the loop closes with its weakest bond: force 1 of mean 3.5
    assert sweep.wrapping_threshold("both") == 1.0 / 3.5


def test_wrapping_does_not_depend_on_where_the_box_is_cut():
    ds = periodic_square_packing(9, 10, seed=7, bond_fraction=0.7)
    shifted = ds.copy(deep=True)
    shifted["position"].values[:] = shifted["position"].values + [3.3, 7.7]
    a = percolation_sweep(ds)
    b = percolation_sweep(shifted)
    for kind in WRAP_KINDS:
        np.testing.assert_array_equal(a.wrapping(kind), b.wrapping(kind))
    np.testing.assert_array_equal(a.largest_cluster_size, b.largest_cluster_size)


def test_all_forces_tied_give_one_threshold():
    position, first, second, box = square_lattice_bonds(5)
    sweep = percolation_sweep_edges(25, first, second, np.full(50, 2.0), position=position,
                                    box=box)  # fmt: skip
    assert sweep.threshold.tolist() == [1.0]
    at = sweep.at([0.0, 0.999, 1.0, 2.0])
    assert at["edge_count"].values.tolist() == [50, 50, 0, 0]
    assert at["cluster_count"].values.tolist() == [1, 1, 0, 0]
    assert np.isnan(at["mean_cluster_size"].values).all()
    assert at["wraps_cross"].values.tolist() == [True, True, False, False]
    assert sweep.wrapping_threshold("cross") == 1.0


def test_zero_force_contacts_are_edges_at_f_zero_only():
    forces = np.linspace(0.0, 1.1, 12)  # the weakest contact carries no force
    sweep = percolation_sweep(ring_packing(forces=forces))
    assert sweep.force[-1] == 0.0
    assert sweep.wrapping_threshold("x") == 0.0
    at = sweep.at([0.0, 1e-300])
    assert at["edge_count"].values.tolist() == [12, 11]
    assert at["wraps_x"].values.tolist() == [True, False]


def test_sweep_is_deterministic_and_independent_of_the_contact_order():
    ds = periodic_square_packing(12, seed=9, bond_fraction=0.8)
    a = percolation_sweep(ds)
    order = np.random.default_rng(1).permutation(ds.sizes["contact"])
    contacts = bulk_contacts(ds)
    # the ends of every contact swapped, and the contacts in another order
    swapped = percolation_sweep_edges(
        contacts.n_bulk,
        contacts.second[order],
        contacts.first[order],
        contacts.normal_force[order],
        position=contacts.position,
        box=contacts.box,
    )
    names = ("force", "edge_count", "node_count", "largest_cluster_size", "cluster_count",
             "square_sum", "wraps_x", "wraps_y", "wraps_cross")  # fmt: skip
    for other in (percolation_sweep(ds), percolation_sweep(ds.isel(contact=order)), swapped):
        for name in names:
            np.testing.assert_array_equal(getattr(a, name), getattr(other, name), err_msg=name)


def test_square_lattice_wrapping_probabilities_at_the_bond_threshold():
    # bond percolation at p = 1/2 on L x L tori: the wrapping probabilities are universal,
    # R^(h) = 0.521058 per axis, R^(e) = 0.690473 (H. T. Pinson, J. Stat. Phys. 75, 1167
    # (1994); Newman & Ziff, PRE 64, 016706 (2001)). 800 seeds: standard errors at most
    # sqrt(1/4 / 800) = 0.018 for the mean of the two axes, 0.016 for R^(e); bound 4 of them
    position, first, second, box = square_lattice_bonds(32)
    rng = np.random.default_rng(32)
    axis, either = [], []
    for _ in range(800):
        force = rng.random(first.size)
        sweep = percolation_sweep_edges(1024, first, second, force, 0.5, position, box)
        at = sweep.at([1.0])  # edges: force > 1/2, i.e. p = 1/2
        axis.append(0.5 * (int(at["wraps_x"][0]) + int(at["wraps_y"][0])))
        either.append(bool(at["wraps_either"][0]))
    assert abs(np.mean(axis) - 0.521058) < 4 * np.sqrt(0.25 / 800)
    assert abs(np.mean(either) - 0.690473) < 4 * np.sqrt(0.69 * 0.31 / 800)


def test_non_periodic_sweep_has_no_wrapping(packing_file):
    sweep = percolation_sweep(packing_file)
    assert not sweep.periodic and sweep.wraps_x is None
    assert "wraps_x" not in sweep.at([0.0])
    with pytest.raises(ValueError, match="periodic box"):
        sweep.wrapping("x")


def test_bad_input_is_refused(packing_file):
    sweep = percolation_sweep(packing_file)
    for bad in (-0.1, np.nan, np.inf):
        with pytest.raises(ValueError, match="threshold"):
            sweep.at([0.0, bad])
    position, first, second, box = square_lattice_bonds(3)
    with pytest.raises(ValueError, match="unknown wrapping kind"):
        percolation_sweep_edges(9, first, second, np.ones(18), position=position,
                                box=box).wrapping("z")  # fmt: skip
    cases = [
        ((9, [0, 1], [1, 1], [1.0, 1.0]), "self loop"),
        ((9, [0, 1], [1, 0], [1.0, 1.0]), "repeated edge"),
        ((2, [0, 1], [1, 2], [1.0, 1.0]), "outside"),
        ((9, [0, 1], [1, 2], [1.0, np.nan]), "finite"),
        ((9, [0, 1], [1, 2], [1.0]), "one length"),
    ]
    for arguments, message in cases:
        with pytest.raises(ValueError, match=message):
            percolation_sweep_edges(*arguments)
    with pytest.raises(ValueError, match="mean_force"):
        percolation_sweep_edges(3, [0], [1], [0.0])
    with pytest.raises(ValueError, match="positions"):
        percolation_sweep_edges(9, first, second, np.ones(18), box=box)


def test_synthetic_periodic_lattice_is_a_valid_packing():
    ds = periodic_square_packing(6, 5, seed=0, bond_fraction=0.5)
    contacts = bulk_contacts(ds)
    assert contacts.n_bulk == 30 and contacts.normal_force.size == 30
    assert contacts.box.tolist() == [0.0, 6.0, 0.0, 5.0]
    branch = contacts.position[contacts.second] - contacts.position[contacts.first]
    branch -= np.array([6.0, 5.0]) * np.round(branch / [6.0, 5.0])
    # unit bonds through the minimum image, up to the jitter
    assert np.all(np.abs(np.hypot(*branch.T) - 1.0) < 0.5)
    with pytest.raises(ValueError, match=">= 3 sites"):
        square_lattice_bonds(2, 5)


@pytest.mark.lammps
@pytest.mark.skipif(LMP is None, reason="LAMMPS (lmp) not installed: pip install '.[bench]'")
def test_real_periodic_packing_from_lammps(tmp_path):
    # a bidisperse periodic packing compressed by LAMMPS (that of tests/interop), brought to rest
    # and its contacts dumped: the sweep against the thresholded networks and the unwrapping
    script = lammps._periodic_packing_script(
        n=450, side_initial=50.0, side_final=16.75, n_large=70, seed=7,
        law=lammps.GranularLaw(), compress_steps=20000, relax_steps=10000, time_step=1e-4,
    ).splitlines()  # fmt: skip
    script = [line for line in script if not line.startswith("write_dump")]
    script += [
        "velocity all set 0 0 0",
        "set group all omega 0 0 0",
        "compute pa all property/local patom1 patom2",
        "compute pl all pair/local force p4",
        "dump c all local 1 contacts.dump c_pa[1] c_pa[2] c_pl[1] c_pl[2]",
        "dump_modify c format float %.17g",
        "dump a all custom 1 atoms.dump id x y radius",
        "dump_modify a format float %.17g",
        "run 0",
    ]
    lammps.run_input(LMP, tmp_path, "\n".join(script), timeout=300)
    contacts = bulk_contacts(
        read_lammps_packing(tmp_path / "atoms.dump", tmp_path / "contacts.dump")
    )
    assert contacts.box is not None
    sweep = percolation_sweep(contacts)
    f = probe_thresholds(sweep)
    at = sweep.at(f)
    for i, value in enumerate(f):
        expected = thresholded(contacts, value)
        got = {key: at[key].values[i].item() for key in expected}
        np.testing.assert_array_equal(list(got.values()), list(expected.values()))
        keep = contacts.edge_mask(value)
        wraps = unwrapping_search(contacts.n_bulk, contacts.first[keep], contacts.second[keep],
                                  contacts.position, contacts.box)  # fmt: skip
        for kind in WRAP_KINDS:
            assert bool(at[f"wraps_{kind}"].values[i]) == wraps[kind], (kind, value)
    # a dense packing wraps at f = 0 through its contact network, in both directions
    assert bool(at["wraps_cross"].values[0]) and 0 < sweep.wrapping_threshold("cross") < 3
