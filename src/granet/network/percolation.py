"""Exact percolation sweep: the cluster statistics of the threshold network at every force value.

The threshold networks of one packing are nested: lowering f/<F> only adds edges (the contacts
with ``F > f <F>``, :mod:`granet.network.graph`). Adding the contacts one by one in order of
decreasing normal force and merging clusters with a union–find (disjoint-set) structure therefore
gives the network at *every* threshold in one pass of O(C α(N)) after the O(C log C) sort
(M. E. J. Newman & R. M. Ziff, Phys. Rev. Lett. 85, 4104 (2000) and Phys. Rev. E 64, 016706
(2001)). The contacts of equal force enter together, and the statistics are recorded after each
group of equal force, so that they are exactly those of the thresholded networks of granet.

**Thresholds.** Let ``F_0 > F_1 > ... > F_{m-1}`` be the distinct bulk–bulk normal forces and
``t_k = F_k / <F>``. Entry ``k`` of every array describes the network of the contacts with
``F >= F_k``; by the rule ``F > f <F>`` this is the threshold network for every f > 0 in
``[t_{k+1}, t_k)`` (``t_m = 0``), and the last entry holds at f = 0, where every contact is an
edge (also those with F <= 0, whose entries hold at f = 0 only). For ``f >= t_0`` the network is
empty. As a function of f each quantity is thus a step
function, right-continuous (constant on intervals closed on the left); :meth:`PercolationSweep.at`
evaluates it on any grid with exactly the comparison of :meth:`BulkContacts.edge_mask`.

**Nodes and clusters** are those of :mod:`granet.network.clusters`: a node is a bulk grain with at
least one edge, a cluster a connected component of nodes. With the cluster sizes s_i:

* ``largest_cluster_size`` = max_i s_i (0 for the empty network);
* ``cluster_count`` = number of clusters;
* ``mean_cluster_size`` = sum' s / n' and ``mean_cluster_size_weighted`` = sum' s^2 / sum' s,
  where the primed sums run over the clusters other than (one) largest and n' is their number
  (:func:`granet.network.clusters.mean_cluster_size`); NaN with fewer than two clusters. The sums
  are kept as exact integers, so these values equal granet's bit for bit.

**Wrapping** (periodic boxes only). Positions are wrapped into the box, so the minimum image of a
contact's branch vector ``x_v - x_u`` is ``x_v - x_u + s L`` with an integer image shift
``s = -rint((x_v - x_u) / L)`` per axis (:func:`granet.io.minimum_image`). The union–find keeps,
for every grain, the integer image vector w that places it, unwrapped, in the frame of its
cluster's root (the accumulated minimum-image displacement, in whole box lengths). An edge (u, v)
inside one cluster closes a loop of winding ``w_u + s_uv - w_v``; the cluster wraps the box along
x (y) when some loop has a non-zero x (y) winding (Newman & Ziff 2001, section IV). Five events
are recorded: ``x``, ``y``, ``either`` (x or y, R^(e) of Newman & Ziff), ``both`` (x and y, their
R^(b)) and ``cross``: one cluster with two loops of non-parallel windings, i.e. wrapping the torus
in two independent directions (a cluster whose only winding is diagonal, e.g. (1, 1), counts in
``both`` but not in ``cross``). Integer windings make the test exact. The flags say whether *some*
cluster wraps; they only switch on as f falls.
Without a periodic box wrapping is not defined and the wrap arrays are None.
"""

from __future__ import annotations

import os
from dataclasses import dataclass
from typing import Any

import numpy as np
import xarray as xr
from numba import njit

from granet.network.graph import BulkContacts, bulk_contacts, check_threshold, mean_normal_force

#: wrapping events of :meth:`PercolationSweep.wrapping`
WRAP_KINDS = ("x", "y", "either", "both", "cross")


@njit(cache=True, nogil=True)
def _find(parent, offset_x, offset_y, v):
    """Root of v and the image vector of v in the root's frame; compresses the path."""
    root = v
    total_x = 0
    total_y = 0
    while parent[root] != root:
        total_x += offset_x[root]
        total_y += offset_y[root]
        root = parent[root]
    # every node on the path now points at the root, with its whole offset
    node = v
    rest_x = total_x
    rest_y = total_y
    while node != root:
        up = parent[node]
        step_x = offset_x[node]
        step_y = offset_y[node]
        parent[node] = root
        offset_x[node] = rest_x
        offset_y[node] = rest_y
        rest_x -= step_x
        rest_y -= step_y
        node = up
    return root, total_x, total_y


@njit(cache=True, nogil=True)
def _sweep(n_vertices, first, second, shift_x, shift_y, group_end):
    """Union–find over contacts in sweep order; statistics after each group of equal force."""
    n_groups = group_end.size
    parent = np.arange(n_vertices)
    size = np.ones(n_vertices, dtype=np.int64)
    offset_x = np.zeros(n_vertices, dtype=np.int64)
    offset_y = np.zeros(n_vertices, dtype=np.int64)
    # first non-zero loop winding found in each cluster (kept at its root)
    winding_x = np.zeros(n_vertices, dtype=np.int64)
    winding_y = np.zeros(n_vertices, dtype=np.int64)
    degree = np.zeros(n_vertices, dtype=np.int64)
    node_count = np.empty(n_groups, dtype=np.int64)
    largest_size = np.empty(n_groups, dtype=np.int64)
    cluster_count = np.empty(n_groups, dtype=np.int64)
    square_sum = np.empty(n_groups, dtype=np.int64)
    wraps_x = np.empty(n_groups, dtype=np.bool_)
    wraps_y = np.empty(n_groups, dtype=np.bool_)
    wraps_cross = np.empty(n_groups, dtype=np.bool_)
    nodes = 0
    clusters = 0
    largest = 0
    squares = 0  # sum over clusters of s^2
    any_x = False
    any_y = False
    any_cross = False
    c = 0
    for g in range(n_groups):
        while c < group_end[g]:
            u = first[c]
            v = second[c]
            for w in (u, v):
                if degree[w] == 0:  # a new node: a cluster of one until the merge below
                    nodes += 1
                    clusters += 1
                    squares += 1
                    if largest < 1:
                        largest = 1
                degree[w] += 1
            root_u, wu_x, wu_y = _find(parent, offset_x, offset_y, u)
            root_v, wv_x, wv_y = _find(parent, offset_x, offset_y, v)
            # v, reached from u through this contact, sits at image wu + s in root_u's frame
            d_x = wu_x + shift_x[c] - wv_x
            d_y = wu_y + shift_y[c] - wv_y
            if root_u == root_v:
                if d_x != 0 or d_y != 0:
                    any_x = any_x or d_x != 0
                    any_y = any_y or d_y != 0
                    if winding_x[root_u] == 0 and winding_y[root_u] == 0:
                        winding_x[root_u] = d_x
                        winding_y[root_u] = d_y
                    elif winding_x[root_u] * d_y - winding_y[root_u] * d_x != 0:
                        any_cross = True
            else:
                size_u = size[root_u]
                size_v = size[root_v]
                squares += 2 * size_u * size_v
                clusters -= 1
                # union by size; the frame of the attached root moves by +-d
                if size_u >= size_v:
                    root, other = root_u, root_v
                    parent[root_v] = root_u
                    offset_x[root_v] = d_x
                    offset_y[root_v] = d_y
                else:
                    root, other = root_v, root_u
                    parent[root_u] = root_v
                    offset_x[root_u] = -d_x
                    offset_y[root_u] = -d_y
                size[root] = size_u + size_v
                if size[root] > largest:
                    largest = size[root]
                # windings do not depend on the frame: the merged cluster keeps either
                if winding_x[other] != 0 or winding_y[other] != 0:
                    if winding_x[root] == 0 and winding_y[root] == 0:
                        winding_x[root] = winding_x[other]
                        winding_y[root] = winding_y[other]
                    elif winding_x[root] * winding_y[other] != winding_y[root] * winding_x[other]:
                        any_cross = True
            c += 1
        node_count[g] = nodes
        largest_size[g] = largest
        cluster_count[g] = clusters
        square_sum[g] = squares
        wraps_x[g] = any_x
        wraps_y[g] = any_y
        wraps_cross[g] = any_cross
    return node_count, largest_size, cluster_count, square_sum, wraps_x, wraps_y, wraps_cross


@dataclass(frozen=True)
class PercolationSweep:
    """Cluster statistics of the threshold network at every distinct contact force.

    Entry k of each array is the network of the contacts with ``F >= force[k]``, the threshold
    network for f/<F> in ``[threshold[k+1], threshold[k])`` (module docstring).

    Attributes
    ----------
    force : float64 (m,) distinct bulk–bulk normal forces, descending [force unit of the packing]
    mean_force : <F>, the force scale of the thresholds
    n_bulk : N, number of grains (bulk grains of a packing, vertices of an edge list)
    edge_count : int64 (m,) contacts with F >= force[k]
    node_count : int64 (m,) grains with at least one such contact
    largest_cluster_size : int64 (m,) nodes in the largest cluster
    cluster_count : int64 (m,) number of clusters
    square_sum : int64 (m,) sum over clusters of s^2
    wraps_x, wraps_y : bool (m,) some cluster wraps the box along x (y); None without a box
    wraps_cross : bool (m,) some cluster wraps the box in two independent directions (a cross on
        the torus); None without a box
    box : periodic bounds (xlo, xhi, ylo, yhi), or None
    """

    force: np.ndarray
    mean_force: float
    n_bulk: int
    edge_count: np.ndarray
    node_count: np.ndarray
    largest_cluster_size: np.ndarray
    cluster_count: np.ndarray
    square_sum: np.ndarray
    wraps_x: np.ndarray | None
    wraps_y: np.ndarray | None
    wraps_cross: np.ndarray | None
    box: np.ndarray | None = None

    @property
    def periodic(self) -> bool:
        """True when the network lives in a periodic box (wrapping defined)."""
        return self.box is not None

    @property
    def threshold(self) -> np.ndarray:
        """t_k = force[k] / <F>, descending: the thresholds f/<F> at which the network changes."""
        return self.force / self.mean_force

    @property
    def largest_cluster_fraction(self) -> np.ndarray:
        """P = largest_cluster_size / N (the order parameter of percolation)."""
        return self.largest_cluster_size / self.n_bulk

    @property
    def mean_cluster_size(self) -> np.ndarray:
        """sum' s / n' over the clusters but the largest; NaN with fewer than two clusters."""
        count = self.cluster_count - 1
        total = (self.node_count - self.largest_cluster_size).astype(np.float64)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(count > 0, total / count, np.nan)

    @property
    def mean_cluster_size_weighted(self) -> np.ndarray:
        """sum' s^2 / sum' s over the clusters but the largest (the percolation mean cluster
        size, Stauffer & Aharony eq. 2.9, per node of a finite cluster); NaN with fewer than
        two clusters."""
        total = self.node_count - self.largest_cluster_size
        squares = (self.square_sum - self.largest_cluster_size**2).astype(np.float64)
        with np.errstate(invalid="ignore", divide="ignore"):
            return np.where(self.cluster_count > 1, squares / total, np.nan)

    @property
    def susceptibility(self) -> np.ndarray:
        """chi = sum' s^2 / N over the clusters but the largest: the second moment of the
        finite-cluster sizes per grain, sum' s^2 n_s (Stauffer & Aharony, section 2.3), which
        scales as L^(gamma/nu) at the threshold (0 with a single cluster)."""
        return (self.square_sum - self.largest_cluster_size**2) / self.n_bulk

    def wrapping(self, kind: str = "either") -> np.ndarray:
        """Wrap flags of one event: ``"x"``, ``"y"``, ``"either"`` (x or y: R^(e) of Newman & Ziff
        2001), ``"both"`` (x and y: their R^(b)) or ``"cross"`` (one cluster wrapping in two
        independent directions). Raises ValueError without a box."""
        wraps_x, wraps_y, wraps_cross = self.wraps_x, self.wraps_y, self.wraps_cross
        if not self.periodic or wraps_x is None or wraps_y is None or wraps_cross is None:
            raise ValueError("wrapping is defined for a periodic box only; this network has none")
        if kind == "x":
            return wraps_x
        if kind == "y":
            return wraps_y
        if kind == "either":
            return wraps_x | wraps_y
        if kind == "both":
            return wraps_x & wraps_y
        if kind == "cross":
            return wraps_cross
        raise ValueError(f"unknown wrapping kind {kind!r} (known: {', '.join(WRAP_KINDS)})")

    def wrapping_threshold(self, kind: str = "either") -> float:
        """The threshold f_w/<F> below which the network wraps (event ``kind``, see
        :meth:`wrapping`): it wraps for every f < f_w and for no f >= f_w, f >= 0; 0 when it
        wraps at f = 0 alone (through contacts with F <= 0), NaN if it never wraps."""
        flags = self.wrapping(kind)
        wrapped = np.flatnonzero(flags)
        if wrapped.size == 0:
            return float("nan")
        first = int(wrapped[0])
        if self.force[first] <= 0:
            # contacts with F <= 0 are edges at f = 0 only: the network wraps at f = 0 alone
            return 0.0
        return float(self.threshold[first])

    def index(self, f) -> np.ndarray:
        """Entry of the arrays that holds at each threshold f/<F> (-1: the empty network).

        ``index(f) = #{k : force[k] > f <F>} - 1`` for f > 0, ``m - 1`` at f = 0: the same
        comparison ``F > f <F>`` as :meth:`BulkContacts.edge_mask`, so the result is exact.
        """
        values = np.atleast_1d(np.asarray(f, dtype=np.float64))
        bad = ~(np.isfinite(values) & (values >= 0))
        if np.any(bad):
            check_threshold(values[bad][0])  # raises, naming the first bad value
        above = np.searchsorted(-self.force, -(values * self.mean_force), side="left")
        return np.where(values == 0.0, self.force.size, above) - 1

    def at(self, f) -> xr.Dataset:
        """Every statistic at the thresholds ``f`` (f/<F> >= 0, any order) as a step function.

        Returns
        -------
        xr.Dataset over ``f`` with ``edge_count``, ``node_count``, ``cluster_count``,
        ``largest_cluster_size`` (int64), ``largest_cluster_fraction``, ``mean_cluster_size``,
        ``mean_cluster_size_weighted`` (float64, NaN where undefined), ``susceptibility`` and,
        in a periodic box, ``wraps_x``, ``wraps_y``, ``wraps_either``, ``wraps_both``,
        ``wraps_cross`` (bool); the names and definitions of the cluster statistics are those
        of :func:`granet.network.analyze_packing`. Thresholds at or above the
        largest force give the empty network: counts 0, means NaN, no wrapping.
        """
        values = np.atleast_1d(np.asarray(f, dtype=np.float64))
        if values.ndim != 1:
            raise ValueError("thresholds f must be a scalar or a one-dimensional array")
        where = self.index(values)
        empty = where < 0
        take = np.where(empty, 0, where)

        def pick(array, fill):
            return np.where(empty, fill, array[take])

        data = {
            "edge_count": pick(self.edge_count, 0),
            "node_count": pick(self.node_count, 0),
            "cluster_count": pick(self.cluster_count, 0),
            "largest_cluster_size": pick(self.largest_cluster_size, 0),
            "largest_cluster_fraction": pick(self.largest_cluster_fraction, 0.0),
            "mean_cluster_size": pick(self.mean_cluster_size, np.nan),
            "mean_cluster_size_weighted": pick(self.mean_cluster_size_weighted, np.nan),
            "susceptibility": pick(self.susceptibility, 0.0),
        }
        if self.periodic:
            for kind in WRAP_KINDS:
                data[f"wraps_{kind}"] = pick(self.wrapping(kind), False)
        ds = xr.Dataset(
            {name: ("f", value, {"long_name": _LONG_NAMES[name]}) for name, value in data.items()},
            coords={"f": ("f", values, {"long_name": "force threshold f/<F>", "units": "1"})},
        )
        ds.attrs.update(self._attrs())
        return ds

    def to_dataset(self) -> xr.Dataset:
        """The exact arrays over dim ``threshold`` (t_k, descending) as an xr.Dataset; entry k
        holds for f/<F> in [t_{k+1}, t_k) (module docstring)."""
        data = {
            "force": self.force,
            "edge_count": self.edge_count,
            "node_count": self.node_count,
            "cluster_count": self.cluster_count,
            "largest_cluster_size": self.largest_cluster_size,
            "largest_cluster_fraction": self.largest_cluster_fraction,
            "mean_cluster_size": self.mean_cluster_size,
            "mean_cluster_size_weighted": self.mean_cluster_size_weighted,
            "susceptibility": self.susceptibility,
        }
        if self.periodic:
            for kind in WRAP_KINDS:
                data[f"wraps_{kind}"] = self.wrapping(kind)
        ds = xr.Dataset(
            {
                name: ("threshold", value, {"long_name": _LONG_NAMES[name]})
                for name, value in data.items()
            },
            coords={
                "threshold": (
                    "threshold",
                    self.threshold,
                    {"long_name": "distinct contact force / <F>, descending", "units": "1"},
                )
            },
        )
        ds.attrs.update(self._attrs())
        return ds

    def _attrs(self) -> dict[str, Any]:
        attrs: dict[str, Any] = {
            "mean_force": self.mean_force,
            "n_bulk": self.n_bulk,
            "periodic": int(self.periodic),
        }
        if self.periodic:
            attrs["periodic_box"] = self.box
        return attrs


_LONG_NAMES = {
    "force": "distinct bulk-bulk normal force",
    "edge_count": "number of edges (contacts above the threshold)",
    "node_count": "number of nodes (grains with at least one edge)",
    "cluster_count": "number of clusters",
    "largest_cluster_size": "nodes in the largest cluster",
    "largest_cluster_fraction": "nodes in the largest cluster / N",
    "mean_cluster_size": "sum s n_s / sum n_s, largest cluster removed",
    "mean_cluster_size_weighted": "sum s^2 n_s / sum s n_s, largest cluster removed",
    "susceptibility": "sum s^2 n_s per grain, largest cluster removed",
    "wraps_x": "some cluster wraps the periodic box along x",
    "wraps_y": "some cluster wraps the periodic box along y",
    "wraps_either": "some cluster wraps the periodic box along x or y",
    "wraps_both": "some cluster wraps the periodic box along x and some along y",
    "wraps_cross": "some cluster wraps the periodic box in two independent directions",
}


def image_shifts(position: np.ndarray, first, second, box) -> tuple[np.ndarray, np.ndarray]:
    """Integer image shifts (s_x, s_y) of each contact: ``x_v - x_u + s L`` is the minimum image
    of the branch vector (u = first, v = second), i.e. ``s = -rint((x_v - x_u) / L)`` per axis
    (:func:`granet.io.minimum_image`). Zero without a box."""
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    if box is None:
        zero = np.zeros(first.size, dtype=np.int64)
        return zero, zero.copy()
    length = np.array([box[1] - box[0], box[3] - box[2]], dtype=np.float64)
    delta = position[second] - position[first]
    shift = -np.rint(delta / length).astype(np.int64)
    return np.ascontiguousarray(shift[:, 0]), np.ascontiguousarray(shift[:, 1])


def _run_sweep(n_vertices, first, second, force, mean_force, shift_x, shift_y, box):
    order = np.argsort(-force, kind="stable")
    sorted_force = force[order]
    # groups of equal force; their last entries give the distinct values
    change = np.flatnonzero(sorted_force[1:] != sorted_force[:-1]) + 1
    group_end = np.append(change, sorted_force.size).astype(np.int64)
    result = _sweep(
        int(n_vertices), first[order], second[order], shift_x[order], shift_y[order], group_end
    )
    nodes, largest, clusters, squares, wraps_x, wraps_y, wraps_cross = result
    periodic = box is not None
    return PercolationSweep(
        force=sorted_force[group_end - 1],
        mean_force=float(mean_force),
        n_bulk=int(n_vertices),
        edge_count=group_end,
        node_count=nodes,
        largest_cluster_size=largest,
        cluster_count=clusters,
        square_sum=squares,
        wraps_x=wraps_x if periodic else None,
        wraps_y=wraps_y if periodic else None,
        wraps_cross=wraps_cross if periodic else None,
        box=None if box is None else np.asarray(box, dtype=np.float64).copy(),
    )


def percolation_sweep(packing: xr.Dataset | str | os.PathLike | BulkContacts) -> PercolationSweep:
    """The exact percolation sweep of one packing's bulk contact network.

    Parameters
    ----------
    packing : packing file, packing dataset or :class:`granet.network.graph.BulkContacts`; the
        network is that of :func:`granet.network.graph.bulk_contacts` (bulk grains, bulk–bulk
        contacts, <F> over them, minimum images in a periodic box)

    Returns
    -------
    :class:`PercolationSweep` at every distinct normal force (module docstring); wrapping is
    tracked when the packing has a ``periodic_box`` and is None otherwise.

    Cost: one sort of the C contacts and a union–find pass, O(C log C).
    Reference: Newman & Ziff, Phys. Rev. E 64, 016706 (2001).
    """
    contacts = packing if isinstance(packing, BulkContacts) else bulk_contacts(packing)
    shift_x, shift_y = image_shifts(
        contacts.position, contacts.first, contacts.second, contacts.box
    )
    return _run_sweep(
        contacts.n_bulk,
        contacts.first,
        contacts.second,
        contacts.normal_force,
        contacts.mean_force,
        shift_x,
        shift_y,
        contacts.box,
    )


def percolation_sweep_edges(
    n_vertices: int,
    first,
    second,
    force,
    mean_force: float | None = None,
    position=None,
    box=None,
) -> PercolationSweep:
    """The exact percolation sweep of an edge list with a "force" on each edge.

    For lattices and other inputs that are not packings (e.g. ordinary bond percolation: uniform
    random forces on the bonds of :func:`granet.network.synthetic.square_lattice_bonds`).

    Parameters
    ----------
    n_vertices : number of vertices N (all of them count in ``largest_cluster_fraction``)
    first, second : int (E,) end points of each edge in 0..N-1, each undirected edge once
    force : float (E,) finite edge forces; at threshold f the edges are those with
        ``force > f * mean_force`` (all of them at f = 0)
    mean_force : force scale of the thresholds (> 0); default the mean of ``force``
    position : float (N, 2) vertex positions inside ``box``; needed with a box only
    box : periodic bounds (xlo, xhi, ylo, yhi) to track wrapping, or None

    Returns
    -------
    :class:`PercolationSweep` (see :func:`percolation_sweep`).

    Raises
    ------
    ValueError for mismatched shapes, indices out of range, self loops, repeated edges,
    non-finite forces, a non-positive force scale, or a box without positions.
    """
    first = np.ascontiguousarray(first, dtype=np.int64)
    second = np.ascontiguousarray(second, dtype=np.int64)
    force = np.ascontiguousarray(force, dtype=np.float64)
    n_vertices = int(n_vertices)
    if first.ndim != 1 or first.shape != second.shape or force.shape != first.shape:
        raise ValueError("first, second and force must be one-dimensional arrays of one length")
    if first.size == 0:
        raise ValueError("the edge list is empty")
    if min(first.min(), second.min()) < 0 or max(first.max(), second.max()) >= n_vertices:
        raise ValueError(f"edge end points outside 0..{n_vertices - 1}")
    if np.any(first == second):
        raise ValueError("self loop in edge list")
    key = np.minimum(first, second) * n_vertices + np.maximum(first, second)
    if np.unique(key).size != key.size:
        raise ValueError("repeated edge in edge list")
    if not np.all(np.isfinite(force)):
        raise ValueError("edge forces must be finite")
    mean_force = mean_normal_force(force) if mean_force is None else float(mean_force)
    if not (np.isfinite(mean_force) and mean_force > 0):
        raise ValueError(f"the force scale mean_force must be finite and > 0, got {mean_force}")
    if box is not None:
        box = np.asarray(box, dtype=np.float64)
        if box.shape != (4,) or not (box[0] < box[1] and box[2] < box[3]):
            raise ValueError("box must be (xlo, xhi, ylo, yhi) with xlo < xhi and ylo < yhi")
        if position is None:
            raise ValueError("a periodic box needs the vertex positions")
        position = np.asarray(position, dtype=np.float64)
        if position.shape != (n_vertices, 2):
            raise ValueError(f"position has shape {position.shape}, expected ({n_vertices}, 2)")
    shift_x, shift_y = image_shifts(position, first, second, box)
    return _run_sweep(n_vertices, first, second, force, mean_force, shift_x, shift_y, box)
