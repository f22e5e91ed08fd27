"""Every network metric of one packing over a grid of force thresholds, as one xarray Dataset.

:func:`analyze_packing` is the entry point of ``granet analyze`` and of the study workflow. The
definitions are those of the modules it calls (graph, degree, distance, clusters, loops, fractal,
subnetworks) and are collected in ``docs/network.md``; those of the rigidity variables
(:data:`RIGIDITY_VARIABLES`, :mod:`granet.network.rigidity`) in ``docs/rigidity.md``.
"""

from __future__ import annotations

import os
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from granet.dem.geometry import minimum_image
from granet.io import CONVENTIONS, reduced_unit_attrs
from granet.network import distance
from granet.network.clusters import (
    cluster_exponent,
    cluster_size_distribution,
    connected_components,
    mean_cluster_size,
)
from granet.network.degree import degree_distribution, interior_degree, mean_degree
from granet.network.distance import FAR, distances_and_table
from granet.network.fractal import (
    DEFAULT_BOX_SIZES,
    DEFAULT_CHEMICAL_DISTANCES,
    DEFAULT_GRID_OFFSETS,
    DEFAULT_GRID_SIDES,
    DEFAULT_MIN_BOXES,
    DEFAULT_RADII,
    DEFAULT_SLOPE_BAND,
    CellList,
    boundary_distance,
    box_counts_cbb_trials,
    box_counts_greedy_orders,
    box_dimension,
    box_dimension_plateau,
    chemical_mass_profile,
    euclidean_mass_profiles,
    grid_box_counts,
    grid_box_dimension,
    mass_dimension,
)
from granet.network.graph import BulkContacts, bulk_contacts
from granet.network.loops import loop_statistics
from granet.network.rigidity import rigidity_statistics
from granet.network.subnetworks import weak_strong_subnetworks
from granet.network.topology import force_diagram
from granet.thresholds import DEFAULT_THRESHOLDS, parse_thresholds

#: fixed length of the degree axis, so that datasets of different packings concatenate
K_MAX = 16


@dataclass(frozen=True)
class AnalysisOptions:
    """Knobs of :func:`analyze_packing` (all stored in the output attributes).

    box_sizes : l_B grid [edges]; box_fit_range : inclusive l_B range of the d_B fits
    radii : R grid [d]; mass_fit_range : inclusive R range of the Euclidean d_M fit
    chemical_distances : l grid [edges]; chemical_fit_range : inclusive l range of the chemical fit
    min_centres : fewest centres for a point of a mass profile to enter a fit
    cluster_bin_factor : ratio of consecutive logarithmic bin edges for alpha
    seed : seed of the greedy colouring order and of the CBB random choices
    cbb_trials : CBB realisations per l_B (the minimum N_B is kept)
    k_max : length of the degree axis minus one
    threads : worker threads (the per-threshold kernels run concurrently; same results)
    greedy_orders : greedy colouring orders (seeds seed, seed + 1, ...) entering the minimal
        coverings ``box_count_min`` and ``box_count_largest`` (the first: that of ``box_count``)
    cbb_min_trials : CBB coverings (seeds seed, seed + 1, ...) entering the same minimum (the
        first: that of ``box_count_cbb`` when cbb_trials = 1); the minimum runs over
        greedy_orders + cbb_min_trials coverings (default 1 + 9 = 10)
    slope_band : largest spread of the local slope over the plateau fit range of d_B
    min_boxes : fewest boxes N_B for a point to enter the plateau fit range
    grid_sides : box sides eps [d] of the Euclidean box counting
    grid_offsets : grid offsets per axis (the minimum count over offsets^2 grids is kept)
    interior_distance : the interior grains lie farther than this [d] from every wall grain
    """

    box_sizes: tuple = tuple(int(v) for v in DEFAULT_BOX_SIZES)
    box_fit_range: tuple = (2, 10)
    radii: tuple = tuple(float(v) for v in DEFAULT_RADII)
    mass_fit_range: tuple = (2.0, 8.0)
    chemical_distances: tuple = tuple(int(v) for v in DEFAULT_CHEMICAL_DISTANCES)
    chemical_fit_range: tuple = (2, 8)
    min_centres: int = 10
    cluster_bin_factor: float = 2.0
    seed: int = 0
    cbb_trials: int = 1
    k_max: int = K_MAX
    threads: int = 1
    greedy_orders: int = 1
    cbb_min_trials: int = 9
    slope_band: float = DEFAULT_SLOPE_BAND
    min_boxes: int = DEFAULT_MIN_BOXES
    grid_sides: tuple = tuple(float(v) for v in DEFAULT_GRID_SIDES)
    grid_offsets: int = DEFAULT_GRID_OFFSETS
    interior_distance: float = 2.0


# name -> (dims, long_name, units); every float variable may hold NaN where undefined
VARIABLES: dict[str, tuple[tuple[str, ...], str, str]] = {
    "degree_distribution": (("f", "k"), "degree distribution P(k) over the nodes", "1"),
    "mean_degree": (("f",), "mean degree <k> over the nodes", "1"),
    "node_count": (("f",), "number of nodes (bulk grains with at least one edge)", "1"),
    "edge_count": (("f",), "number of edges (bulk-bulk contacts above the threshold)", "1"),
    "geodesic_distance": (
        ("f",),
        "mean geodesic distance over connected node pairs of all clusters",
        "edges",
    ),
    "geodesic_distance_largest": (
        ("f",),
        "mean geodesic distance over node pairs of the largest cluster",
        "edges",
    ),
    "geodesic_distance_norm": (("f",), "geodesic distance l / (sqrt(N) / 2)", "1"),
    "geodesic_distance_largest_norm": (
        ("f",),
        "geodesic distance of the largest cluster / (sqrt(N) / 2)",
        "1",
    ),
    "diameter": (("f",), "diameter: longest geodesic distance over all clusters", "edges"),
    "diameter_largest": (("f",), "diameter of the largest cluster", "edges"),
    "diameter_norm": (("f",), "diameter D / sqrt(2 N)", "1"),
    "diameter_largest_norm": (("f",), "diameter of the largest cluster / sqrt(2 N)", "1"),
    "node_fraction": (("f",), "number of nodes / N", "1"),
    "largest_cluster_fraction": (("f",), "nodes in the largest cluster / N", "1"),
    "cluster_count": (("f",), "number of clusters", "1"),
    "cluster_size_distribution": (
        ("f", "s"),
        "clusters of size s per bulk grain, largest cluster removed",
        "1",
    ),
    "mean_cluster_size": (("f",), "sum s n_s / sum n_s, largest cluster removed", "nodes"),
    "mean_cluster_size_weighted": (
        ("f",),
        "sum s^2 n_s / sum s n_s, largest cluster removed",
        "nodes",
    ),
    "cluster_exponent": (("f",), "exponent alpha of n(s) ~ s^alpha (log bins)", "1"),
    "cluster_exponent_err": (("f",), "standard error of alpha", "1"),
    "cluster_exponent_smin": (("f",), "smallest cluster size in the alpha fit", "nodes"),
    "cluster_exponent_smax": (("f",), "largest cluster size in the alpha fit", "nodes"),
    "triangles": (("f",), "third-order loops trace(A^3) / 6", "1"),
    "clustering": (("f",), "average local clustering coefficient over the nodes", "1"),
    "transitivity": (("f",), "transitivity 3 T / connected triples", "1"),
    "mass_profile": (
        ("f", "R"),
        "mean number of same-cluster nodes within Euclidean distance R of a node",
        "nodes",
    ),
    "mass_profile_all": (
        ("f", "R"),
        "mean number of nodes (any cluster) within Euclidean distance R of a node",
        "nodes",
    ),
    "mass_profile_centres": (("f", "R"), "number of centres in the mass profile at R", "1"),
    "mass_dimension": (("f",), "Euclidean mass dimension d_M (same-cluster nodes)", "1"),
    "mass_dimension_err": (("f",), "standard error of d_M", "1"),
    "mass_dimension_all": (("f",), "Euclidean mass dimension counting all nodes", "1"),
    "mass_dimension_all_err": (("f",), "standard error of mass_dimension_all", "1"),
    "mass_profile_chemical": (
        ("f", "l"),
        "mean number of nodes within geodesic distance l of a node (cluster growing)",
        "nodes",
    ),
    "mass_profile_chemical_centres": (
        ("f", "l"),
        "number of centres in the chemical mass profile at l",
        "1",
    ),
    "mass_dimension_chemical": (("f",), "chemical (cluster-growing) mass dimension", "1"),
    "mass_dimension_chemical_err": (("f",), "standard error of the chemical mass dimension", "1"),
    "box_count": (("f", "l_B"), "boxes N_B of diameter < l_B covering the network, greedy", "1"),
    "box_dimension": (("f",), "box-counting dimension d_B, greedy colouring", "1"),
    "box_dimension_err": (("f",), "standard error of d_B, greedy colouring", "1"),
    "box_count_cbb": (("f", "l_B"), "boxes N_B of diameter < l_B, compact-box-burning", "1"),
    "box_dimension_cbb": (("f",), "box-counting dimension d_B, compact-box-burning", "1"),
    "box_dimension_cbb_err": (("f",), "standard error of d_B, compact-box-burning", "1"),
    "weak_degree_distribution": (("k",), "P(k) of the weak subnetwork (F <= <F>)", "1"),
    "strong_degree_distribution": (("k",), "P(k) of the strong subnetwork (F > <F>)", "1"),
    "weak_fraction": ((), "grains with at least one weak contact / N", "1"),
    "strong_fraction": ((), "grains with at least one strong contact / N", "1"),
    "weak_contact_fraction": ((), "bulk-bulk contacts with F <= <F> / all bulk-bulk contacts", "1"),
    "degree_distribution_interior": (
        ("f", "k"),
        "P(k) over the nodes farther than interior_distance from every wall grain",
        "1",
    ),
    "mean_degree_interior": (("f",), "<k> over the interior nodes", "1"),
    "node_count_interior": (("f",), "number of interior nodes", "1"),
    "mass_profile_all_centres": (
        ("f", "R"),
        "mean number of same-cluster nodes within R of a node, every node a centre (walls cut)",
        "nodes",
    ),
    "mass_dimension_all_centres": (("f",), "d_M with every node a centre (walls cut)", "1"),
    "mass_dimension_all_centres_err": (("f",), "standard error of mass_dimension_all_centres", "1"),
    "box_count_min": (
        ("f", "l_B"),
        "fewest boxes N_B over the greedy orders and the compact-box-burning covering",
        "1",
    ),
    "box_dimension_min": (("f",), "d_B of box_count_min over the local-slope plateau", "1"),
    "box_dimension_min_err": (("f",), "standard error of box_dimension_min", "1"),
    "box_dimension_min_fit_low": (("f",), "smallest l_B of the box_dimension_min fit", "edges"),
    "box_dimension_min_fit_high": (("f",), "largest l_B of the box_dimension_min fit", "edges"),
    "box_count_largest": (
        ("f", "l_B"),
        "fewest boxes covering the largest cluster over the greedy orders",
        "1",
    ),
    "box_dimension_largest": (("f",), "d_B of the largest cluster (local-slope plateau)", "1"),
    "box_dimension_largest_err": (("f",), "standard error of box_dimension_largest", "1"),
    "box_dimension_largest_fit_low": (("f",), "smallest l_B of the largest-cluster fit", "edges"),
    "box_dimension_largest_fit_high": (("f",), "largest l_B of the largest-cluster fit", "edges"),
    "box_count_euclidean": (
        ("f", "eps"),
        "fewest grid boxes of side eps holding all node centres (minimum over grid offsets)",
        "1",
    ),
    "box_dimension_euclidean": (("f",), "Euclidean box dimension of the node centres", "1"),
    "box_dimension_euclidean_err": (("f",), "standard error of box_dimension_euclidean", "1"),
}


INTEGER_VARIABLES = {
    "node_count",
    "edge_count",
    "cluster_count",
    "triangles",
    "box_count",
    "box_count_cbb",
    "mass_profile_centres",
    "mass_profile_chemical_centres",
    "node_count_interior",
    "box_count_min",
    "box_count_largest",
    "box_count_euclidean",
}

# persistent homology of the force filtration (granet.network.topology, docs/topology.md)
TOPOLOGY_VARIABLES: dict[str, tuple[tuple[str, ...], str, str]] = {
    "betti_0": (("f",), "Betti number beta_0: clusters of the flag complex", "1"),
    "betti_1": (("f",), "Betti number beta_1 = E - V + beta_0 - T of the flag complex", "1"),
    "diagram_birth": (("pair",), "persistence pair: birth threshold (NaN: padding)", "<F>"),
    "diagram_death": (("pair",), "persistence pair: death threshold, 0 if essential", "<F>"),
    "diagram_homology": (("pair",), "persistence pair: homology dimension 0 or 1", "1"),
}
VARIABLES.update(TOPOLOGY_VARIABLES)
INTEGER_VARIABLES |= {"betti_0", "betti_1"}

# rigidity of the threshold networks: the frictional (3, 3) pebble game on the bulk grains, a
# contact sliding (1 constraint) when |F_t| >= (1 - 1e-6) mu F_n, else 2 (granet.network.rigidity,
# docs/rigidity.md). NaN, the count included, where the packing has tangential forces but no
# friction coefficient mu (an imported packing), so that it cannot tell sliding contacts.
RIGIDITY_VARIABLES: dict[str, tuple[tuple[str, ...], str, str]] = {
    "rigid_fraction": (("f",), "grains in the largest rigid cluster / N (pebble game)", "1"),
    "rigid_cluster_count": (("f",), "number of rigid clusters (pebble game)", "1"),
    "floppy_modes_per_grain": (
        ("f",),
        "floppy modes (3 N - independent constraints, trivial modes included) / N",
        "1",
    ),
    "rigid_largest_contact_fraction": (
        ("f",),
        "contacts in the largest rigid cluster / contacts of the network",
        "1",
    ),
}
VARIABLES.update(RIGIDITY_VARIABLES)

#: the statistic of :func:`granet.network.rigidity.rigidity_statistics` behind each variable
RIGIDITY_STATISTICS = {
    "rigid_fraction": "rigid_fraction",
    "rigid_cluster_count": "rigid_cluster_count",
    "floppy_modes_per_grain": "floppy_modes_per_grain",
    "rigid_largest_contact_fraction": "largest_rigid_contact_fraction",
}


def _options(options: dict) -> AnalysisOptions:
    known = AnalysisOptions.__dataclass_fields__
    unknown = sorted(set(options) - set(known))
    if unknown:
        raise TypeError(f"unknown analysis option(s): {', '.join(unknown)}")
    converted = {}
    for name, value in options.items():
        if isinstance(value, list | tuple | np.ndarray):
            value = tuple(np.asarray(value).tolist())
        converted[name] = value
    result = AnalysisOptions(**converted)
    positive = ("cbb_trials", "min_centres", "k_max", "threads", "greedy_orders", "cbb_min_trials",
                "min_boxes", "grid_offsets")  # fmt: skip
    below = [name for name in positive if getattr(result, name) < 1]
    if below:
        raise ValueError(
            ", ".join(f"{name} must be >= 1, got {getattr(result, name)}" for name in below)
        )
    if not result.slope_band > 0:
        raise ValueError(f"slope_band must be > 0, got {result.slope_band}")
    if not result.interior_distance >= 0:
        raise ValueError(f"interior_distance must be >= 0, got {result.interior_distance}")
    if result.cluster_bin_factor <= 1:
        raise ValueError("cluster_bin_factor must be > 1")
    for name in ("box_fit_range", "mass_fit_range", "chemical_fit_range"):
        low, high = getattr(result, name)
        if not low < high:
            raise ValueError(f"{name} must be (low, high) with low < high")
    return result


def _euclidean_metrics(profiles, opt) -> dict:
    """The Euclidean mass profiles of one network (from :func:`euclidean_mass_profiles`) and
    their fits."""
    radii = np.asarray(opt.radii, dtype=np.float64)
    same, every_node, centres, every_centre, centres_all = profiles
    out = {"mass_profile": same, "mass_profile_all": every_node, "mass_profile_centres": centres}
    for name, profile in (("mass_dimension", same), ("mass_dimension_all", every_node)):
        fit = mass_dimension(radii, profile, centres, opt.mass_fit_range, opt.min_centres)
        out[name] = fit.exponent
        out[name + "_err"] = fit.stderr
    # every node a centre: the discs are cut by the walls (no boundary exclusion)
    out["mass_profile_all_centres"] = every_centre
    fit = mass_dimension(radii, every_centre, centres_all, opt.mass_fit_range, opt.min_centres)
    out["mass_dimension_all_centres"] = fit.exponent
    out["mass_dimension_all_centres_err"] = fit.stderr
    return out


def _base_metrics(
    contacts: BulkContacts, graph, context: dict, opt, clusters=None, profiles=None
) -> tuple[dict, object]:
    """Per-threshold metrics other than box covering (a dict of scalars and 1-D arrays).

    ``clusters`` and the Euclidean mass ``profiles`` (one entry of
    :func:`euclidean_mass_profiles`) are computed here unless given. Also returns the distance
    table of the network for the box coverings (None when the network is too large for one, see
    :data:`granet.network.distance.TABLE_MAX_VERTICES`).
    """
    n_bulk = contacts.n_bulk
    out: dict = {}
    out["degree_distribution"] = degree_distribution(graph, opt.k_max)
    out["mean_degree"] = mean_degree(graph)
    interior = interior_degree(graph, context["interior"], opt.k_max)
    out["degree_distribution_interior"] = interior.degree_distribution
    out["mean_degree_interior"] = interior.mean_degree
    out["node_count_interior"] = interior.n_nodes
    out["node_count"] = graph.n_nodes
    out["edge_count"] = graph.n_edges
    out["node_fraction"] = graph.n_nodes / n_bulk

    if clusters is None:
        clusters = connected_components(graph)
    out["cluster_count"] = clusters.count
    out["largest_cluster_fraction"] = clusters.largest_size / n_bulk
    out["cluster_size_distribution"] = cluster_size_distribution(clusters, n_bulk)
    out["mean_cluster_size"], out["mean_cluster_size_weighted"] = mean_cluster_size(clusters)
    alpha = cluster_exponent(clusters, n_bulk, bin_factor=opt.cluster_bin_factor)
    out["cluster_exponent"] = alpha.exponent
    out["cluster_exponent_err"] = alpha.stderr
    out["cluster_exponent_smin"] = alpha.x_min
    out["cluster_exponent_smax"] = alpha.x_max

    in_largest = clusters.label == clusters.largest if clusters.largest >= 0 else None
    table_depth = max(opt.box_sizes) - 1
    if graph.n_vertices > distance.TABLE_MAX_VERTICES or not 0 < table_depth < FAR:
        table_depth = 0
    every, largest, table = distances_and_table(graph, in_largest, table_depth)
    half_side = np.sqrt(n_bulk) / 2.0
    diagonal = np.sqrt(2.0 * n_bulk)
    out["geodesic_distance"] = every.mean
    out["geodesic_distance_largest"] = largest.mean
    out["geodesic_distance_norm"] = every.mean / half_side
    out["geodesic_distance_largest_norm"] = largest.mean / half_side
    out["diameter"] = every.diameter
    out["diameter_largest"] = largest.diameter
    out["diameter_norm"] = every.diameter / diagonal
    out["diameter_largest_norm"] = largest.diameter / diagonal

    loops = loop_statistics(graph)
    out["triangles"] = loops.triangles
    out["clustering"] = loops.clustering
    out["transitivity"] = loops.transitivity

    if profiles is None:
        profiles = euclidean_mass_profiles(
            context["cells"], clusters.label[np.newaxis, :], context["boundary"], opt.radii
        )[0]
    out.update(_euclidean_metrics(profiles, opt))

    sides = np.asarray(opt.grid_sides, dtype=np.float64)
    grid_counts = grid_box_counts(
        contacts.position[graph.node_mask], sides, opt.grid_offsets, contacts.box
    )
    out["box_count_euclidean"] = grid_counts
    fit = grid_box_dimension(sides, grid_counts)
    out["box_dimension_euclidean"] = fit.exponent
    out["box_dimension_euclidean_err"] = fit.stderr
    out["in_largest"] = in_largest

    chemical = np.asarray(opt.chemical_distances, dtype=np.int64)
    mass_l, centres_l = chemical_mass_profile(graph, chemical, context["boundary"], context["step"])
    out["mass_profile_chemical"] = mass_l
    out["mass_profile_chemical_centres"] = centres_l
    fit = mass_dimension(chemical, mass_l, centres_l, opt.chemical_fit_range, opt.min_centres)
    out["mass_dimension_chemical"] = fit.exponent
    out["mass_dimension_chemical_err"] = fit.stderr
    return out, table


def _box_metrics(graph, opt, in_largest, table=None) -> dict:
    """N_B(l_B) and d_B: one greedy order and CBB at the fixed range (``box_count``,
    ``box_count_cbb``); the fewest boxes over the greedy orders and CBB trials for the network
    (``box_count_min``) and for the largest cluster (``box_count_largest``), each fitted over
    the plateau of the local slope."""
    box_sizes = np.asarray(opt.box_sizes, dtype=np.int64)
    seeds = range(opt.seed, opt.seed + opt.greedy_orders)
    greedy, largest = box_counts_greedy_orders(graph, box_sizes, seeds, table, in_largest)
    seeds = range(opt.seed, opt.seed + max(opt.cbb_trials, opt.cbb_min_trials))
    cbb_all, cbb_largest = box_counts_cbb_trials(graph, box_sizes, seeds, table, in_largest)
    cbb = cbb_all[: opt.cbb_trials].min(axis=0)
    out = {"box_count": greedy[0], "box_count_cbb": cbb}
    for count_name, dimension_name in (
        ("box_count", "box_dimension"),
        ("box_count_cbb", "box_dimension_cbb"),
    ):
        fit = box_dimension(box_sizes, out[count_name], opt.box_fit_range)
        out[dimension_name] = fit.exponent
        out[dimension_name + "_err"] = fit.stderr
    covering = slice(0, opt.cbb_min_trials)
    out["box_count_min"] = np.minimum(greedy.min(axis=0), cbb_all[covering].min(axis=0))
    out["box_count_largest"] = np.minimum(largest.min(axis=0), cbb_largest[covering].min(axis=0))
    for count_name, dimension_name in (
        ("box_count_min", "box_dimension_min"),
        ("box_count_largest", "box_dimension_largest"),
    ):
        fit = box_dimension_plateau(box_sizes, out[count_name], opt.slope_band, opt.min_boxes)
        out[dimension_name] = fit.exponent
        out[dimension_name + "_err"] = fit.stderr
        out[dimension_name + "_fit_low"] = fit.x_min
        out[dimension_name + "_fit_high"] = fit.x_max
    return out


def _threshold_metrics(
    contacts: BulkContacts, graph, context: dict, opt, clusters=None, profiles=None
) -> dict:
    """All per-threshold metrics of one network (clusters and Euclidean mass profiles computed
    here unless given, see :func:`_base_metrics`)."""
    out, table = _base_metrics(contacts, graph, context, opt, clusters, profiles)
    out.update(_box_metrics(graph, opt, out.pop("in_largest"), table))
    return out


def _topology_metrics(contacts: BulkContacts, per_threshold: list[dict]) -> dict:
    """The force filtration's diagram (per packing) and beta_0(f), beta_1(f) (into each row).

    The Betti numbers come from the counts the other metrics already made (clusters, nodes,
    edges, triangles): beta_0 = clusters, beta_1 = E - V + beta_0 - T
    (:func:`granet.network.topology.betti_numbers`); :func:`force_diagram` refuses a contact graph
    with a K4, for which that formula would not hold.
    """
    diagram = force_diagram(contacts)
    for row in per_threshold:
        row["betti_0"] = row["cluster_count"]
        row["betti_1"] = (
            row["edge_count"] - row["node_count"] + row["cluster_count"] - row["triangles"]
        )
    return {
        "diagram_birth": diagram.birth,
        "diagram_death": diagram.death,
        "diagram_homology": diagram.homology.astype(np.float64),
    }


def _rigidity_metrics(contacts: BulkContacts, values: np.ndarray) -> dict:
    """The :data:`RIGIDITY_VARIABLES` over the thresholds ``values`` (float64 arrays), all NaN
    when the packing has tangential forces and no ``friction`` attribute."""
    with_tangential = not np.all(np.isnan(contacts.tangential_force))
    if with_tangential and "friction" not in contacts.attrs:
        return {name: np.full(values.size, np.nan) for name in RIGIDITY_VARIABLES}
    statistics = rigidity_statistics(contacts, values)
    return {
        name: np.asarray(statistics[statistic].values, dtype=np.float64)
        for name, statistic in RIGIDITY_STATISTICS.items()
    }


def _attr_value(value):
    """A netCDF-storable version of an attribute value."""
    if isinstance(value, bool | np.bool_):
        return int(value)
    if isinstance(value, str | int | float | np.integer | np.floating):
        return value
    if isinstance(value, list | tuple | np.ndarray):
        array = np.asarray(value)
        if array.dtype.kind in "biuf":
            return array.astype(np.float64 if array.dtype.kind == "f" else np.int64)
    return str(value)


def analyze_packing(
    packing: xr.Dataset | str | os.PathLike, thresholds=DEFAULT_THRESHOLDS, **options
) -> xr.Dataset:
    """All contact-network metrics of one packing as functions of the force threshold f/<F>.

    Parameters
    ----------
    packing : packing file (see :mod:`granet.io`) or packing dataset
    thresholds : f/<F> values (finite, >= 0, distinct); the ``f`` coordinate holds exactly them
    **options : fields of :class:`AnalysisOptions` (box_sizes, box_fit_range, radii,
        mass_fit_range, chemical_distances, chemical_fit_range, min_centres,
        cluster_bin_factor, seed, cbb_trials, k_max, threads, greedy_orders, cbb_min_trials,
        slope_band, min_boxes, grid_sides, grid_offsets, interior_distance)

    Returns
    -------
    xr.Dataset with dims ``f``, ``k`` (0..k_max), ``s`` (1..N), ``R``, ``l``, ``l_B``, ``eps``,
    ``pair`` (the persistence pairs of the force filtration, see :mod:`granet.network.topology`)
    and the variables of :data:`VARIABLES`, each with ``long_name`` and ``units``; float
    variables carry ``allow_nan = 1`` and hold NaN where a quantity is undefined (no node, no
    pair, too few points to fit; the :data:`RIGIDITY_VARIABLES` of a packing with tangential
    forces but no ``friction`` attribute). Attributes: ``mean_force`` (<F>), ``n_bulk`` (N),
    ``n_contacts`` (bulk–bulk), ``source``, the packing's attributes prefixed ``packing_``, and
    every option.

    Raises
    ------
    granet.io.GranetFileError for a missing, truncated or wrong-kind file; ValueError for bad
    thresholds or options, a packing without bulk–bulk contacts, or a degree above k_max.
    """
    opt = _options(options)
    values = parse_thresholds(thresholds)
    contacts = bulk_contacts(packing)
    subnet_weak, subnet_strong = weak_strong_subnetworks(contacts, opt.k_max)

    # a periodic packing (contacts.box): minimum-image distances throughout
    branch = minimum_image(
        contacts.position[contacts.first] - contacts.position[contacts.second], contacts.box
    )
    boundary = boundary_distance(contacts.position, contacts.wall_position, contacts.box)
    cells = CellList(contacts.position, cell_size=2.0, box=contacts.box)
    context = {
        "cells": cells,
        "boundary": boundary,
        "interior": boundary > opt.interior_distance,
        # the longest contact bounds the Euclidean reach of one edge (chemical mass profile);
        # bulk_contacts refuses a packing without bulk-bulk contacts, so there is one
        "step": float(np.hypot(branch[:, 0], branch[:, 1]).max()),
    }

    # nested edge sets: equal edge counts mean equal networks, computed once
    edge_counts = [int(np.count_nonzero(contacts.edge_mask(value))) for value in values]
    first_of: dict[int, float] = {}
    for value, n_edges in zip(values, edge_counts, strict=True):
        first_of.setdefault(n_edges, float(value))
    # the distinct networks from the densest down: each one's nodes are nodes of the one before,
    # so the Euclidean mass profiles of all of them come from one pass over the centres
    order = sorted(first_of, reverse=True)
    networks = {n_edges: contacts.network(first_of[n_edges]) for n_edges in order}
    clusters = {n_edges: connected_components(networks[n_edges]) for n_edges in order}
    labels = np.stack([clusters[n_edges].label for n_edges in order])
    if opt.threads == 1:
        profiles = euclidean_mass_profiles(cells, labels, boundary, opt.radii)
        results = {}
        for n_edges, profile in zip(order, profiles, strict=True):
            graph = networks.pop(n_edges)
            results[n_edges] = _threshold_metrics(
                contacts, graph, context, opt, clusters.pop(n_edges), profile
            )
    else:
        # the compiled kernels release the GIL and the results do not depend on the execution
        # order (integer sums over runs of centres, one network per task)
        with ThreadPoolExecutor(max_workers=opt.threads) as pool:
            profiles = euclidean_mass_profiles(
                cells, labels, boundary, opt.radii, opt.threads, pool.map
            )
            futures = {}
            for n_edges, profile in zip(order, profiles, strict=True):
                arguments = (contacts, networks[n_edges], context, opt, clusters[n_edges], profile)
                futures[n_edges] = pool.submit(_threshold_metrics, *arguments)
            results = {n_edges: future.result() for n_edges, future in futures.items()}
    per_threshold = [results[n_edges] for n_edges in edge_counts]
    topology = _topology_metrics(contacts, per_threshold)
    rigidity = _rigidity_metrics(contacts, values)

    n_bulk = contacts.n_bulk
    coords = {
        "f": ("f", values, {"long_name": "force threshold f/<F>", "units": "1"}),
        "k": ("k", np.arange(opt.k_max + 1), {"long_name": "degree", "units": "1"}),
        "s": ("s", np.arange(1, n_bulk + 1), {"long_name": "cluster size", "units": "nodes"}),
        "R": ("R", np.asarray(opt.radii, dtype=np.float64), {"long_name": "radius", "units": "d"}),
        "l": (
            "l",
            np.asarray(opt.chemical_distances, dtype=np.int64),
            {"long_name": "chemical distance", "units": "edges"},
        ),
        "l_B": (
            "l_B",
            np.asarray(opt.box_sizes, dtype=np.int64),
            {"long_name": "box size l_B", "units": "edges", "description": "box diameter < l_B"},
        ),
        "eps": (
            "eps",
            np.asarray(opt.grid_sides, dtype=np.float64),
            {"long_name": "grid box side", "units": "d"},
        ),
        "pair": (
            "pair",
            np.arange(topology["diagram_birth"].size, dtype=np.int64),
            {"long_name": "persistence pair index", "units": "1"},
        ),
    }
    # CF units: granet's reduced units (d, edges, nodes) as "1" with a units_note
    for _, _, coord_attrs in coords.values():
        coord_attrs.update(reduced_unit_attrs(coord_attrs.pop("units")))
    scalars = {
        "weak_degree_distribution": subnet_weak.degree_distribution,
        "strong_degree_distribution": subnet_strong.degree_distribution,
        "weak_fraction": subnet_weak.fraction,
        "strong_fraction": subnet_strong.fraction,
        "weak_contact_fraction": subnet_weak.n_contacts / contacts.normal_force.size,
        **topology,
    }
    data_vars = {}
    for name, (dims, long_name, units) in VARIABLES.items():
        if name in scalars:
            data = np.asarray(scalars[name], dtype=np.float64)
        elif name in rigidity:
            data = rigidity[name]
        else:
            data = np.stack([np.asarray(row[name]) for row in per_threshold])
        var_attrs: dict[str, Any] = {"long_name": long_name, **reduced_unit_attrs(units)}
        if name in INTEGER_VARIABLES:
            data = data.astype(np.int64)
        else:
            data = data.astype(np.float64)
            var_attrs["allow_nan"] = 1
        data_vars[name] = (dims, data, var_attrs)
    ds = xr.Dataset(data_vars, coords=coords)

    ds["box_dimension"].attrs["fit_range"] = np.asarray(opt.box_fit_range, dtype=np.float64)
    ds["box_dimension_cbb"].attrs["fit_range"] = np.asarray(opt.box_fit_range, dtype=np.float64)
    for name in ("mass_dimension", "mass_dimension_all"):
        ds[name].attrs["fit_range"] = np.asarray(opt.mass_fit_range, dtype=np.float64)
    ds["mass_dimension_all_centres"].attrs["fit_range"] = np.asarray(
        opt.mass_fit_range, dtype=np.float64
    )
    for name in ("box_dimension_min", "box_dimension_largest"):
        ds[name].attrs["fit"] = (
            f"widest run of l_B >= 2 with N_B >= {opt.min_boxes} whose local slopes spread "
            f"<= {opt.slope_band} (fit range in {name}_fit_low/_high)"
        )
    ds["mass_dimension_chemical"].attrs["fit_range"] = np.asarray(
        opt.chemical_fit_range, dtype=np.float64
    )
    ds["cluster_exponent"].attrs["fit"] = (
        f"log bins, edge ratio {opt.cluster_bin_factor}, from s = 2 to the first empty bin"
    )

    attrs: dict[str, Any] = {
        "Conventions": CONVENTIONS,
        "mean_force": contacts.mean_force,
        "n_bulk": n_bulk,
        "n_contacts": int(contacts.normal_force.size),
        "source": Path(contacts.source).name if contacts.source else "",
    }
    if contacts.box is not None:
        attrs["periodic_box"] = contacts.box
    for name, value in contacts.attrs.items():
        if name in ("granet_kind", "Conventions"):
            continue
        attrs[f"packing_{name}"] = _attr_value(value)
    for name in AnalysisOptions.__dataclass_fields__:
        attrs[f"option_{name}"] = _attr_value(getattr(opt, name))
    ds.attrs.update(attrs)
    return ds
