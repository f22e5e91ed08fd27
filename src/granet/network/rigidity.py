"""Rigidity of the contact network: pebble-game constraint counts, floppy modes, rigid clusters.

Each bulk grain is a body with ``k`` degrees of freedom and each contact one or two constraints
(*bonds*). Two games are offered, both (k, l) pebble games with l = 3 (the trivial motions of a
free body in the plane):

* ``"frictional"``, the (3, 3) game of a body–bar framework (Henkes, Quint, Fily & Schwarz 2016):
  a disc has k = 3 degrees of freedom (x, y, θ); a contact is 2 bonds (normal and tangential) when
  it is not fully mobilised and 1 bond (normal) when it slides, ``|F_t| = μ F_n``
  (:func:`sliding_contacts`, tolerance :data:`SLIDING_TOLERANCE`).
* ``"frictionless"``, the (2, 3) game of a bar–joint framework (Jacobs & Thorpe 1995): a grain is
  a point with k = 2 degrees of freedom and every contact 1 bar, whatever its tangential force.

**Counts.** A set of bonds on n grains is *independent* when every subset spanning n' grains has
at most ``k n' - l`` bonds; the pebble game finds a largest independent set (Jacobs & Hendrickson
1997). With ``I`` independent bonds among the contacts of the network,

* floppy modes ``F = k N - I``, N = every bulk grain (grains without an edge at the threshold
  count with their k modes), **trivial modes included**: l = 3 per rigid piece (2 translations and
  a rotation; in a periodic box only the translations are motions of the whole, and the count is
  still ``k N - I``);
* redundant (overconstrained) bonds ``B - I`` for B bonds.

**Rigid clusters** (bond-rigid decomposition): a rigid cluster is a maximal set of grains spanned
by ``k n - l`` independent bonds among them; each contact is labelled with the rigid cluster that
holds it. In the (3, 3) game clusters share no grain (two bodies sharing a body are rigid
together), so each grain has at most one cluster; a contact between two grains that are not
rigid together (e.g. a lone contact, 1 or 2 bonds < 3) is in no cluster (label -1), so a cluster
has at least 3 grains. In the (2, 3) game clusters share at most one grain (a hinge) and every bar
is in exactly one cluster (a lone bar is a cluster of 2 grains). A cluster of n grains and b bonds
has ``b - (k n - l)`` redundant bonds. A contact is *overconstrained* when one of its bonds lies in
a circuit (a minimal dependent set): the union of the circuits is the overconstrained (stressed)
part of the network, independent of the order the bonds were added in.

**Over the force threshold.** The threshold networks are nested (``F > f <F>``,
:mod:`granet.network.graph`), and an independent set stays independent when bonds are added. The
contacts enter one by one by decreasing normal force, as in :mod:`granet.network.percolation`,
and the game's counts after each group of equal force are those of the threshold network, for
every distinct force in one pass; entry k holds for f/<F> in ``[t_{k+1}, t_k)``, the last entry
at f = 0 (the convention of :class:`granet.network.percolation.PercolationSweep`). The rigid
cluster decomposition is computed from the game's state at the requested thresholds only;
:func:`rigidity_statistics` keeps only each decomposition's statistics (the rigidity variables
of :func:`granet.network.analyze_packing`).

**The counts are combinatorial.** The (3, 3) count is the generic rank of a body–bar framework
(Tay's theorem). Disc contacts are not generic: every normal bar passes through both centres, so
the true rank of the linearised rigidity matrix (:func:`rigidity_matrix`) can be lower and the
true number of floppy modes higher (e.g. counter-rotating gears). This module reports the pebble
game's numbers, as the frictional rigidity literature does; :func:`rank_floppy_modes` gives the
exact ``k N - rank(R)`` of small networks. The measured differences are in ``docs/rigidity.md``
(on the DEM packings measured there, none at any threshold).

References: D. J. Jacobs & M. F. Thorpe, PRL 75, 4051 (1995); D. J. Jacobs & B. Hendrickson,
J. Comput. Phys. 137, 346 (1997); S. Henkes, D. A. Quint, Y. Fily & J. M. Schwarz, PRL 116,
028301 (2016); W. G. Ellenbroek, V. F. Hagh, A. Kumar, M. F. Thorpe & M. van Hecke, PRL 114,
135501 (2015); A. Lee & I. Streinu, Discrete Math. 308, 1425 (2008) (the (k, l) game).
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, replace

import numpy as np
import xarray as xr
from numba import njit

from granet.limits import MAX_GRAINS, MAX_THRESHOLDS, check_count
from granet.network.graph import BulkContacts, bulk_contacts, check_threshold, mean_normal_force

#: the games: name -> (k degrees of freedom per grain, l trivial motions)
GAMES = {"frictional": (3, 3), "frictionless": (2, 3)}

#: a contact slides when ``|F_t| >= (1 - SLIDING_TOLERANCE) μ F_n``. The DEM caps a sliding
#: contact's tangential force at μ F_n exactly (to rounding): in the A/2048 packing of
#: docs/rigidity.md 71 of 4077 contacts are within 4.5e-16 of the cap and the next one is 4.2e-6
#: below it. Data written with few digits (text dumps) may need a larger tolerance.
SLIDING_TOLERANCE = 1e-6

#: ways to read a contact without a tangential force (NaN): ``"stick"`` (2 bonds, the default)
#: or ``"slide"`` (1 bond)
WITHOUT_TANGENTIAL = ("stick", "slide")

#: the most grains :func:`rigidity_matrix` and :func:`rank_floppy_modes` accept: the matrix is
#: dense, (bonds x 3 N) float64, 6144 columns and some 8000 rows (390 MB) at N = 2048, and its SVD
#: takes O(bonds (3 N)^2), about a minute there
RANK_MAX_GRAINS = 2048


# ---------------------------------------------------------------------------------------------
# the pebble game


@njit(cache=True, nogil=True)
def _free_slot(v, target):
    """A free pebble of v (a slot covering no bond), -1 if none."""
    for s in range(target.shape[1]):
        if target[v, s] < 0:
            return s
    return -1


@njit(cache=True, nogil=True)
def _reverse(root, found, target, owner, free, parent, parent_slot):
    """Move a free pebble of ``found`` to ``root`` along the search path, flipping its bonds."""
    slot = _free_slot(found, target)
    free[found] -= 1
    here = found
    while True:
        up = parent[here]
        up_slot = parent_slot[here]
        # the bond up -> here is now covered by a pebble of here and points back
        target[here, slot] = up
        owner[here, slot] = owner[up, up_slot]
        if up == root:
            target[up, up_slot] = -1
            owner[up, up_slot] = -1
            free[up] += 1
            return
        here = up
        slot = up_slot


@njit(cache=True, nogil=True)
def _search(root, tag, target, owner, free, stamp, parent, parent_slot, stack, visited, n_visited):
    """Look for a free pebble reachable from ``root`` along covered bonds, among the grains not
    stamped ``tag``; move it to root if found. Returns (found, visited count)."""
    stack[0] = root
    size = 1
    while size > 0:
        size -= 1
        here = stack[size]
        for s in range(target.shape[1]):
            there = target[here, s]
            if there < 0 or stamp[there] == tag:
                continue
            stamp[there] = tag
            parent[there] = here
            parent_slot[there] = s
            visited[n_visited] = there
            n_visited += 1
            if free[there] > 0:
                _reverse(root, there, target, owner, free, parent, parent_slot)
                return True, n_visited
            stack[size] = there
            size += 1
    return False, n_visited


@njit(cache=True, nogil=True)
def _gather(
    u, v, need, capacity, target, owner, free, stamp, parent, parent_slot, stack, visited, counter
):
    """Bring ``need`` free pebbles onto grains u and v together. Returns (done, visited count);
    on failure ``visited[:count]`` (stamped ``counter[0]``) is every grain reachable from u and
    v, a set that spans more bonds than it may hold independently: the circuit of a new bond."""
    while free[u] + free[v] < need:
        counter[0] += 1
        tag = counter[0]
        stamp[u] = tag
        stamp[v] = tag
        visited[0] = u
        visited[1] = v
        n_visited = 2
        if free[u] < capacity[u]:
            found, n_visited = _search(
                u, tag, target, owner, free, stamp, parent, parent_slot, stack, visited, n_visited
            )
            if found:
                continue
        if free[v] < capacity[v]:
            found, n_visited = _search(
                v, tag, target, owner, free, stamp, parent, parent_slot, stack, visited, n_visited
            )
            if found:
                continue
        return False, n_visited
    return True, 0


@njit(cache=True, nogil=True)
def _advance(
    group_start,
    group_stop,
    total,
    l_trivial,
    group_end,
    first,
    second,
    bonds,
    capacity,
    target,
    owner,
    free,
    stamp,
    parent,
    parent_slot,
    stack,
    visited,
    counter,
    independent,
    overconstrained_from,
):
    """Play the bonds of the contact groups ``group_start..group_stop - 1`` (contacts in sweep
    order); ``independent[g]`` gets the running count of independent bonds, ``total`` on entry.
    A rejected bond marks its circuit's contacts overconstrained from group g on."""
    k = target.shape[1]
    c = group_end[group_start - 1] if group_start > 0 else 0
    for g in range(group_start, group_stop):
        while c < group_end[g]:
            u = first[c]
            v = second[c]
            for _ in range(bonds[c]):
                done, n_visited = _gather(
                    u, v, l_trivial + 1, capacity, target, owner, free, stamp, parent,
                    parent_slot, stack, visited, counter,
                )  # fmt: skip
                if done:
                    s = _free_slot(u, target)
                    target[u, s] = v
                    owner[u, s] = c
                    free[u] -= 1
                    total += 1
                else:
                    tag = counter[0]
                    for i in range(n_visited):
                        here = visited[i]
                        for s in range(k):
                            there = target[here, s]
                            if there >= 0 and stamp[there] == tag:
                                if overconstrained_from[owner[here, s]] < 0:
                                    overconstrained_from[owner[here, s]] = g
                    if overconstrained_from[c] < 0:
                        overconstrained_from[c] = g
            c += 1
        independent[g] = total
    return total


@njit(cache=True, nogil=True)
def _probe(
    root, mark, target, owner, free, stamp, parent, parent_slot, stack, visited, counter,
    rigid_mark, floppy_mark,
):  # fmt: skip
    """Can ``root`` get a free pebble while the pinned pair's pebbles stay (grains marked rigid
    are never entered)? On success every grain on the path is marked floppy and the pebble is
    moved to root; on failure ``visited[:count]`` are all rigid with the pinned pair."""
    if free[root] > 0:
        floppy_mark[root] = mark
        return True, 0
    counter[0] += 1
    tag = counter[0]
    stamp[root] = tag
    visited[0] = root
    n_visited = 1
    stack[0] = root
    size = 1
    while size > 0:
        size -= 1
        here = stack[size]
        for s in range(target.shape[1]):
            there = target[here, s]
            if there < 0 or stamp[there] == tag or rigid_mark[there] == mark:
                continue
            stamp[there] = tag
            parent[there] = here
            parent_slot[there] = s
            has_free = free[there] > 0
            if has_free or floppy_mark[there] == mark:
                node = there
                while True:
                    floppy_mark[node] = mark
                    if node == root:
                        break
                    node = parent[node]
                if has_free:
                    _reverse(root, there, target, owner, free, parent, parent_slot)
                return True, n_visited
            visited[n_visited] = there
            n_visited += 1
            stack[size] = there
            size += 1
    return False, n_visited


@njit(cache=True, nogil=True)
def _decompose(
    end,
    l_trivial,
    vertex_disjoint,
    first,
    second,
    bonds,
    indptr,
    adj_vertex,
    adj_contact,
    capacity,
    target,
    owner,
    free,
    stamp,
    parent,
    parent_slot,
    stack,
    visited,
    counter,
    rigid_mark,
    floppy_mark,
    mark_counter,
    members,
):
    """Rigid clusters of the network of contacts ``0..end-1`` (sweep order) in the game's state.

    For each contact not yet labelled: pin l pebbles on its grains (if l + 1 can be gathered the
    pair is not rigid and the contact is in no cluster), then grow the cluster over contacts from
    the pair, a neighbour joining when it cannot get a free pebble (Jacobs & Hendrickson 1997).
    """
    n = free.size
    label = np.full(end, -1, dtype=np.int64)
    done = np.zeros(end, dtype=np.bool_)
    grain_label = np.full(n, -1, dtype=np.int64)
    cluster_grains = np.empty(end, dtype=np.int64)
    cluster_contacts = np.empty(end, dtype=np.int64)
    cluster_bonds = np.empty(end, dtype=np.int64)
    n_clusters = 0
    for c in range(end):
        if done[c]:
            continue
        u = first[c]
        v = second[c]
        if vertex_disjoint and (grain_label[u] >= 0 or grain_label[v] >= 0):
            # one end is in a cluster without the other: rigid with neither together
            done[c] = True
            continue
        free_pair, _ = _gather(
            u, v, l_trivial + 1, capacity, target, owner, free, stamp, parent, parent_slot, stack,
            visited, counter,
        )  # fmt: skip
        if free_pair:
            done[c] = True
            continue
        mark_counter[0] += 1
        mark = mark_counter[0]
        rigid_mark[u] = mark
        rigid_mark[v] = mark
        members[0] = u
        members[1] = v
        count = 2
        head = 0
        while head < count:
            here = members[head]
            head += 1
            for p in range(indptr[here], indptr[here + 1]):
                if adj_contact[p] >= end:
                    break  # rows are sorted by sweep position
                there = adj_vertex[p]
                if rigid_mark[there] == mark or floppy_mark[there] == mark:
                    continue
                found, n_visited = _probe(
                    there, mark, target, owner, free, stamp, parent, parent_slot, stack, visited,
                    counter, rigid_mark, floppy_mark,
                )  # fmt: skip
                if not found:
                    for i in range(n_visited):
                        rigid_mark[visited[i]] = mark
                        members[count] = visited[i]
                        count += 1
        contacts = 0
        bond_total = 0
        for i in range(count):
            here = members[i]
            if vertex_disjoint:
                grain_label[here] = n_clusters
            for p in range(indptr[here], indptr[here + 1]):
                cc = adj_contact[p]
                if cc >= end:
                    break
                if rigid_mark[adj_vertex[p]] == mark and not done[cc]:
                    done[cc] = True
                    label[cc] = n_clusters
                    contacts += 1
                    bond_total += bonds[cc]
        cluster_grains[n_clusters] = count
        cluster_contacts[n_clusters] = contacts
        cluster_bonds[n_clusters] = bond_total
        n_clusters += 1
    return (
        label,
        grain_label,
        cluster_grains[:n_clusters].copy(),
        cluster_contacts[:n_clusters].copy(),
        cluster_bonds[:n_clusters].copy(),
    )


class _Game:
    """The state of one pebble game over contacts in sweep order (arrays for the kernels)."""

    def __init__(self, n_vertices, k, first, second, bonds):
        self.first = first
        self.second = second
        self.bonds = bonds
        # pebbles of each grain: slot s of v covers the bond v -> target[v, s] (-1: free)
        self.capacity = np.full(n_vertices, k, dtype=np.int64)
        self.target = np.full((n_vertices, k), -1, dtype=np.int64)
        self.owner = np.full((n_vertices, k), -1, dtype=np.int64)
        self.free = self.capacity.copy()
        self.stamp = np.zeros(n_vertices, dtype=np.int64)
        self.parent = np.zeros(n_vertices, dtype=np.int64)
        self.parent_slot = np.zeros(n_vertices, dtype=np.int64)
        self.stack = np.zeros(n_vertices, dtype=np.int64)
        self.visited = np.zeros(n_vertices, dtype=np.int64)
        self.counter = np.zeros(1, dtype=np.int64)
        self.rigid_mark = np.zeros(n_vertices, dtype=np.int64)
        self.floppy_mark = np.zeros(n_vertices, dtype=np.int64)
        self.mark_counter = np.zeros(1, dtype=np.int64)
        self.members = np.zeros(n_vertices, dtype=np.int64)
        # adjacency with the sweep position of each contact, rows sorted by it
        rows = np.concatenate([first, second])
        cols = np.concatenate([second, first])
        position = np.concatenate([np.arange(first.size), np.arange(first.size)])
        order = np.lexsort((position, rows))
        self.adj_vertex = np.ascontiguousarray(cols[order])
        self.adj_contact = np.ascontiguousarray(position[order])
        self.indptr = np.zeros(n_vertices + 1, dtype=np.int64)
        np.cumsum(np.bincount(rows, minlength=n_vertices), out=self.indptr[1:])

    def advance(self, group_start, group_stop, total, l_trivial, group_end, independent, over):
        return _advance(
            group_start, group_stop, total, l_trivial, group_end, self.first, self.second,
            self.bonds, self.capacity, self.target, self.owner, self.free, self.stamp, self.parent,
            self.parent_slot, self.stack, self.visited, self.counter, independent, over,
        )  # fmt: skip

    def decompose(self, end, l_trivial, vertex_disjoint):
        return _decompose(
            end, l_trivial, vertex_disjoint, self.first, self.second, self.bonds, self.indptr,
            self.adj_vertex, self.adj_contact, self.capacity, self.target, self.owner, self.free,
            self.stamp, self.parent, self.parent_slot, self.stack, self.visited, self.counter,
            self.rigid_mark, self.floppy_mark, self.mark_counter, self.members,
        )  # fmt: skip


# ---------------------------------------------------------------------------------------------
# results


@dataclass(frozen=True)
class RigidClusters:
    """Rigid-cluster decomposition of one network (module docstring for the definitions).

    Arrays over contacts follow the contact list the network was built from (the bulk–bulk
    contacts of :func:`granet.network.graph.bulk_contacts`, or the given edge list).

    Attributes
    ----------
    game : ``"frictional"`` (3, 3) or ``"frictionless"`` (2, 3)
    threshold : f/<F> of the network (NaN for a network given as an edge list without forces)
    n_grains : N, every grain (bulk grains of a packing, vertices of an edge list)
    first, second : int64 (C,) end points of every contact
    contact_bonds : int64 (C,) bonds of each contact in this network (0: not an edge here)
    contact_cluster : int64 (C,) rigid cluster of each contact, -1 when it is not an edge here or
        in no rigid cluster (the (3, 3) game only); clusters are numbered 0.. in the order their
        strongest contact enters the sweep
    overconstrained : bool (C,) contacts with a bond in a circuit (the stressed part)
    grain_cluster : int64 (N,) rigid cluster of each grain, -1 if none, in the (3, 3) game; None
        in the (2, 3) game, where a grain (a hinge) can belong to several clusters
    cluster_grains, cluster_contacts, cluster_bonds : int64 (K,) grains, contacts and bonds of
        each rigid cluster
    independent_constraints : I, independent bonds of the network
    """

    game: str
    threshold: float
    n_grains: int
    first: np.ndarray
    second: np.ndarray
    contact_bonds: np.ndarray
    contact_cluster: np.ndarray
    overconstrained: np.ndarray
    grain_cluster: np.ndarray | None
    cluster_grains: np.ndarray
    cluster_contacts: np.ndarray
    cluster_bonds: np.ndarray
    independent_constraints: int

    @property
    def degrees_of_freedom(self) -> int:
        """k, degrees of freedom per grain (3 frictional, 2 frictionless)."""
        return GAMES[self.game][0]

    @property
    def contact_count(self) -> int:
        """Contacts in the network (edges at the threshold)."""
        return int(np.count_nonzero(self.contact_bonds))

    @property
    def bond_count(self) -> int:
        """B, bonds (constraints) of the network's contacts."""
        return int(self.contact_bonds.sum())

    @property
    def floppy_modes(self) -> int:
        """F = k N - I, trivial modes included (N every grain)."""
        return self.degrees_of_freedom * self.n_grains - self.independent_constraints

    @property
    def floppy_modes_per_grain(self) -> float:
        """F / N."""
        return self.floppy_modes / self.n_grains

    @property
    def redundant_constraints(self) -> int:
        """B - I, bonds beyond an independent set (overconstraints)."""
        return self.bond_count - self.independent_constraints

    @property
    def overconstrained_count(self) -> int:
        """Contacts with a bond in a circuit."""
        return int(np.count_nonzero(self.overconstrained))

    @property
    def cluster_count(self) -> int:
        """K, number of rigid clusters."""
        return int(self.cluster_grains.size)

    @property
    def cluster_redundant(self) -> np.ndarray:
        """Redundant bonds of each cluster, ``b - (k n - l)`` (they sum to B - I)."""
        k, l_trivial = GAMES[self.game]
        return self.cluster_bonds - (k * self.cluster_grains - l_trivial)

    @property
    def largest(self) -> int:
        """Index of the largest rigid cluster: most grains, then most contacts, then first; -1
        when there is none."""
        if self.cluster_count == 0:
            return -1
        order = np.lexsort((np.arange(self.cluster_count), -self.cluster_contacts,
                            -self.cluster_grains))  # fmt: skip
        return int(order[0])

    @property
    def largest_grains(self) -> int:
        """Grains in the largest rigid cluster (0 without a cluster)."""
        return int(self.cluster_grains[self.largest]) if self.largest >= 0 else 0

    @property
    def largest_contacts(self) -> int:
        """Contacts in the largest rigid cluster (0 without a cluster)."""
        return int(self.cluster_contacts[self.largest]) if self.largest >= 0 else 0

    @property
    def largest_grain_fraction(self) -> float:
        """Grains of the largest rigid cluster / N (the rigid fraction)."""
        return self.largest_grains / self.n_grains

    @property
    def largest_contact_fraction(self) -> float:
        """Contacts of the largest rigid cluster / contacts of the network (NaN if none)."""
        count = self.contact_count
        return self.largest_contacts / count if count else float("nan")

    def grains(self, cluster: int) -> np.ndarray:
        """Sorted grain indices of rigid cluster ``cluster`` (from its contacts)."""
        if not 0 <= cluster < self.cluster_count:
            raise ValueError(f"no rigid cluster {cluster} (there are {self.cluster_count})")
        keep = self.contact_cluster == cluster
        return np.unique(np.concatenate([self.first[keep], self.second[keep]]))


@dataclass(frozen=True)
class RigiditySweep:
    """Pebble-game counts of the threshold network at every distinct contact force, and rigid
    cluster decompositions at requested thresholds.

    Entry k of each array is the network of the contacts with ``F >= force[k]``, the threshold
    network for f/<F> in ``[threshold[k+1], threshold[k])`` (module docstring).

    Attributes
    ----------
    game : ``"frictional"`` or ``"frictionless"``
    force : float64 (m,) distinct contact forces, descending
    mean_force : <F>, the force scale of the thresholds
    n_bulk : N, every grain
    edge_count : int64 (m,) contacts with F >= force[k]
    node_count : int64 (m,) grains with at least one of them
    bond_count : int64 (m,) their bonds B
    independent_constraints : int64 (m,) independent bonds I
    overconstrained_count : int64 (m,) contacts with a bond in a circuit
    thresholds : float64 (t,) the thresholds f/<F> of the decompositions, as requested
    clusters : tuple of t :class:`RigidClusters`, one per requested threshold
    """

    game: str
    force: np.ndarray
    mean_force: float
    n_bulk: int
    edge_count: np.ndarray
    node_count: np.ndarray
    bond_count: np.ndarray
    independent_constraints: np.ndarray
    overconstrained_count: np.ndarray
    thresholds: np.ndarray
    clusters: tuple

    @property
    def degrees_of_freedom(self) -> int:
        """k, degrees of freedom per grain."""
        return GAMES[self.game][0]

    @property
    def threshold(self) -> np.ndarray:
        """t_k = force[k] / <F>, descending."""
        return self.force / self.mean_force

    @property
    def floppy_modes(self) -> np.ndarray:
        """F = k N - I at every distinct force, trivial modes and grains without an edge (k
        each) included."""
        return self.degrees_of_freedom * self.n_bulk - self.independent_constraints

    @property
    def floppy_modes_per_grain(self) -> np.ndarray:
        """F / N."""
        return self.floppy_modes / self.n_bulk

    @property
    def node_floppy_modes(self) -> np.ndarray:
        """k n - I over the n grains with an edge: F without the k modes of each grain that has
        no edge at the threshold."""
        return self.degrees_of_freedom * self.node_count - self.independent_constraints

    @property
    def redundant_constraints(self) -> np.ndarray:
        """B - I at every distinct force."""
        return self.bond_count - self.independent_constraints

    def index(self, f) -> np.ndarray:
        """Entry that holds at each threshold f/<F> (-1: the empty network), by the comparison
        ``F > f <F>`` of :meth:`granet.network.graph.BulkContacts.edge_mask`."""
        return _entry(self.force, self.mean_force, f)

    def clusters_at(self, f: float) -> RigidClusters:
        """The decomposition computed for threshold ``f`` (one of :attr:`thresholds`)."""
        hit = np.flatnonzero(self.thresholds == float(f))
        if hit.size == 0:
            raise ValueError(f"no decomposition at f/<F> = {f}; computed at {self.thresholds}")
        return self.clusters[int(hit[0])]

    def at(self, f) -> xr.Dataset:
        """The counts at thresholds ``f`` (f/<F> >= 0) as step functions.

        Returns
        -------
        xr.Dataset over ``f``: ``edge_count``, ``node_count``, ``bond_count``,
        ``independent_constraints``, ``floppy_modes``, ``redundant_constraints``,
        ``overconstrained_count`` (int64), ``floppy_modes_per_grain`` (float64). Thresholds at or
        above the largest force give the empty network (F = k N, the rest 0).
        """
        values = np.atleast_1d(np.asarray(f, dtype=np.float64))
        if values.ndim != 1:
            raise ValueError("thresholds f must be a scalar or a one-dimensional array")
        where = self.index(values)
        empty = where < 0
        take = np.where(empty, 0, where)
        full = self.degrees_of_freedom * self.n_bulk

        def pick(array, fill):
            return np.where(empty, fill, array[take])

        data = {
            "edge_count": pick(self.edge_count, 0),
            "node_count": pick(self.node_count, 0),
            "bond_count": pick(self.bond_count, 0),
            "independent_constraints": pick(self.independent_constraints, 0),
            "floppy_modes": pick(self.floppy_modes, full),
            "floppy_modes_per_grain": pick(self.floppy_modes_per_grain, float(full / self.n_bulk)),
            "redundant_constraints": pick(self.redundant_constraints, 0),
            "overconstrained_count": pick(self.overconstrained_count, 0),
        }
        ds = xr.Dataset(
            {name: ("f", value, {"long_name": _LONG_NAMES[name]}) for name, value in data.items()},
            coords={"f": ("f", values, {"long_name": "force threshold f/<F>", "units": "1"})},
        )
        ds.attrs.update(self._attrs())
        return ds

    def cluster_dataset(self) -> xr.Dataset:
        """The rigid-cluster statistics at the decomposition thresholds.

        Returns
        -------
        xr.Dataset over ``f`` (:attr:`thresholds`): ``rigid_fraction`` (grains of the largest
        rigid cluster / N), ``rigid_cluster_count``, ``largest_rigid_grains``,
        ``largest_rigid_contacts``, ``largest_rigid_contact_fraction`` (/ contacts of the
        network, NaN without one), ``floppy_modes``, ``floppy_modes_per_grain``,
        ``redundant_constraints``, ``overconstrained_count``.
        """
        return _statistics_dataset(
            [cluster_statistics(c) for c in self.clusters], self.thresholds, self._attrs()
        )

    def _attrs(self) -> dict:
        return {
            "game": self.game,
            "mean_force": self.mean_force,
            "n_bulk": self.n_bulk,
            "degrees_of_freedom": self.degrees_of_freedom,
        }


#: the rigid-cluster statistics of one decomposition, in the order of
#: :meth:`RigiditySweep.cluster_dataset`
CLUSTER_STATISTICS = {
    "rigid_fraction": lambda c: c.largest_grain_fraction,
    "rigid_cluster_count": lambda c: c.cluster_count,
    "largest_rigid_grains": lambda c: c.largest_grains,
    "largest_rigid_contacts": lambda c: c.largest_contacts,
    "largest_rigid_contact_fraction": lambda c: c.largest_contact_fraction,
    "floppy_modes": lambda c: c.floppy_modes,
    "floppy_modes_per_grain": lambda c: c.floppy_modes_per_grain,
    "redundant_constraints": lambda c: c.redundant_constraints,
    "overconstrained_count": lambda c: c.overconstrained_count,
}


def cluster_statistics(clusters: RigidClusters) -> dict:
    """The values of :data:`CLUSTER_STATISTICS` for one decomposition (Python ints and
    floats)."""
    return {name: statistic(clusters) for name, statistic in CLUSTER_STATISTICS.items()}


def _statistics_dataset(rows, thresholds, attrs) -> xr.Dataset:
    ds = xr.Dataset(
        {
            name: ("f", np.asarray([row[name] for row in rows]), {"long_name": _LONG_NAMES[name]})
            for name in CLUSTER_STATISTICS
        },
        coords={"f": ("f", thresholds, {"long_name": "force threshold f/<F>"})},
    )
    ds.attrs.update(attrs)
    return ds


_LONG_NAMES = {
    "rigid_fraction": "grains in the largest rigid cluster / N",
    "rigid_cluster_count": "number of rigid clusters",
    "largest_rigid_grains": "grains in the largest rigid cluster",
    "largest_rigid_contacts": "contacts in the largest rigid cluster",
    "largest_rigid_contact_fraction": "contacts in the largest rigid cluster / contacts",
    "edge_count": "number of edges (contacts above the threshold)",
    "node_count": "number of nodes (grains with at least one edge)",
    "bond_count": "constraints of the contacts (2 per non-sliding, 1 per sliding contact)",
    "independent_constraints": "independent constraints (pebble game)",
    "floppy_modes": "k N - independent constraints, trivial modes included",
    "floppy_modes_per_grain": "floppy modes / N",
    "redundant_constraints": "constraints - independent constraints",
    "overconstrained_count": "contacts with a constraint in a circuit",
}


def _entry(force, mean_force, f) -> np.ndarray:
    values = np.atleast_1d(np.asarray(f, dtype=np.float64))
    bad = ~(np.isfinite(values) & (values >= 0))
    if np.any(bad):
        check_threshold(values[bad][0])  # raises, naming the first bad value
    above = np.searchsorted(-force, -(values * mean_force), side="left")
    return np.where(values == 0.0, force.size, above) - 1


# ---------------------------------------------------------------------------------------------
# contacts -> bonds


def sliding_contacts(
    normal_force, tangential_force, friction: float, tolerance: float = SLIDING_TOLERANCE
) -> np.ndarray:
    """Which contacts are fully mobilised (sliding) by Coulomb's law.

    Formula: a contact slides when ``|F_t| >= (1 - tolerance) μ F_n``; a contact with F_n = 0
    (and F_t = 0) slides (it can hold no tangential force), and a NaN F_t (none stored) does not.

    Parameters
    ----------
    normal_force, tangential_force : float (C,)
    friction : μ >= 0
    tolerance : relative tolerance on |F_t| / (μ F_n), in [0, 1)

    Returns
    -------
    bool (C,).
    """
    friction = float(friction)
    tolerance = float(tolerance)
    if not (math.isfinite(friction) and friction >= 0):
        raise ValueError(f"friction μ must be finite and >= 0, got {friction}")
    if not 0 <= tolerance < 1:
        raise ValueError(f"sliding tolerance must be in [0, 1), got {tolerance}")
    normal_force = np.asarray(normal_force, dtype=np.float64)
    tangential_force = np.asarray(tangential_force, dtype=np.float64)
    with np.errstate(invalid="ignore"):
        return np.abs(tangential_force) >= (1.0 - tolerance) * friction * normal_force


def contact_bonds(
    contacts: BulkContacts,
    game: str = "frictional",
    friction: float | None = None,
    sliding_tolerance: float = SLIDING_TOLERANCE,
    without_tangential: str = "stick",
    sliding=None,
) -> np.ndarray:
    """Bonds (constraints) of each bulk–bulk contact: 1 for a sliding contact, 2 otherwise in the
    frictional game; 1 for every contact in the frictionless game.

    Parameters
    ----------
    contacts : :class:`granet.network.graph.BulkContacts`
    game : ``"frictional"`` or ``"frictionless"``
    friction : μ; default the packing's ``friction`` attribute (needed only when some contact
        has a tangential force and ``sliding`` is not given)
    sliding_tolerance : tolerance of :func:`sliding_contacts`
    without_tangential : how a contact with no stored tangential force (NaN, e.g. an imported
        LAMMPS or CSV packing without one) counts: ``"stick"`` (2 bonds, the default) or
        ``"slide"`` (1 bond)
    sliding : optional bool (C,) that says which contacts slide, instead of the forces

    Returns
    -------
    int64 (C,) of 1 and 2.
    """
    _game(game)
    count = contacts.normal_force.size
    if game == "frictionless":
        return np.ones(count, dtype=np.int64)
    if without_tangential not in WITHOUT_TANGENTIAL:
        raise ValueError(
            f"without_tangential must be one of {WITHOUT_TANGENTIAL}, got {without_tangential!r}"
        )
    if sliding is None:
        missing = np.isnan(contacts.tangential_force)
        slides = np.zeros(count, dtype=bool)
        if not missing.all():
            if friction is None:
                if "friction" not in contacts.attrs:
                    raise ValueError(
                        f"{contacts.source or '<packing dataset>'}: the packing has tangential "
                        "forces but no 'friction' attribute; give the friction coefficient"
                    )
                friction = float(contacts.attrs["friction"])
            slides = sliding_contacts(
                contacts.normal_force, contacts.tangential_force, friction, sliding_tolerance
            )
        slides = np.where(missing, without_tangential == "slide", slides)
    else:
        slides = np.asarray(sliding)
        if slides.shape != (count,) or slides.dtype != bool:
            raise ValueError(f"sliding must be a bool array of shape ({count},)")
    return np.where(slides, 1, 2).astype(np.int64)


def _game(game: str) -> tuple[int, int]:
    if game not in GAMES:
        raise ValueError(f"unknown game {game!r} (known: {', '.join(GAMES)})")
    return GAMES[game]


# ---------------------------------------------------------------------------------------------
# the sweep


def _run(
    n_vertices, game, first, second, force, mean_force, bonds, thresholds, whole_curve, reduce=None
):
    """The game over the contacts by decreasing force, decomposed at ``thresholds``.

    ``reduce`` None keeps a :class:`RigidClusters` per threshold in ``clusters``; a function of a
    :class:`RigidClusters` is applied to each decomposition as soon as it is made, its result
    kept in its place and the decomposition dropped (memory O(N + C) whatever the thresholds).
    """
    k, l_trivial = _game(game)
    order = np.argsort(-force, kind="stable")
    sorted_force = force[order]
    change = np.flatnonzero(sorted_force[1:] != sorted_force[:-1]) + 1
    group_end = np.append(change, sorted_force.size).astype(np.int64)
    distinct = sorted_force[group_end - 1]
    first_sorted = np.ascontiguousarray(first[order])
    second_sorted = np.ascontiguousarray(second[order])
    bonds_sorted = np.ascontiguousarray(bonds[order])
    game_state = _Game(n_vertices, k, first_sorted, second_sorted, bonds_sorted)

    m = group_end.size
    group_of_contact = np.repeat(np.arange(m), np.diff(np.concatenate([[0], group_end])))
    independent = np.zeros(m, dtype=np.int64)
    over_from = np.full(first.size, -1, dtype=np.int64)
    thresholds = np.asarray(thresholds, dtype=np.float64).reshape(-1)
    entries = _entry(distinct, mean_force, thresholds) if thresholds.size else np.zeros(0, int)

    def decomposition(f, g, snapshot):
        end = int(group_end[g]) if g >= 0 else 0
        contact_bonds_here = np.zeros(first.size, dtype=np.int64)
        contact_bonds_here[order[:end]] = bonds_sorted[:end]
        label = np.full(first.size, -1, dtype=np.int64)
        overconstrained = np.zeros(first.size, dtype=bool)
        if g >= 0:
            label_sorted, grain_label, grains, contacts, bond_total = snapshot
            label[order[:end]] = label_sorted
            # marks set after group g (by later rejected bonds) are not yet in this network
            overconstrained[order[:end]] = (over_from[:end] >= 0) & (over_from[:end] <= g)
            indep = int(independent[g])
        else:
            grain_label = np.full(n_vertices, -1, dtype=np.int64)
            grains = contacts = bond_total = np.zeros(0, dtype=np.int64)
            indep = 0
        return RigidClusters(
            game=game,
            threshold=float(f),
            n_grains=int(n_vertices),
            first=first,
            second=second,
            contact_bonds=contact_bonds_here,
            contact_cluster=label,
            overconstrained=overconstrained,
            grain_cluster=grain_label if k == l_trivial else None,
            cluster_grains=grains,
            cluster_contacts=contacts,
            cluster_bonds=bond_total,
            independent_constraints=indep,
        )

    snapshots = {}
    reduced = {}
    done_groups = 0
    total = 0
    for g in np.unique(entries[entries >= 0]).tolist():
        total = game_state.advance(
            done_groups, g + 1, total, l_trivial, group_end, independent, over_from
        )
        done_groups = g + 1
        snapshot = game_state.decompose(int(group_end[g]), l_trivial, k == l_trivial)
        if reduce is None:
            snapshots[g] = snapshot
        else:
            reduced[g] = reduce(decomposition(float("nan"), g, snapshot))
    if whole_curve and done_groups < m:
        game_state.advance(done_groups, m, total, l_trivial, group_end, independent, over_from)

    clusters = []
    for f, g in zip(thresholds.tolist(), entries.tolist(), strict=True):
        if reduce is None:
            clusters.append(decomposition(f, g, snapshots.get(g)))
        else:
            if g not in reduced:  # the empty network (f at or above the largest force)
                reduced[g] = reduce(decomposition(float("nan"), g, None))
            clusters.append(reduced[g])

    # a grain is a node from the group of its strongest contact on
    grain_group = np.full(n_vertices, m, dtype=np.int64)
    np.minimum.at(grain_group, first_sorted, group_of_contact)
    np.minimum.at(grain_group, second_sorted, group_of_contact)
    node_count = np.cumsum(np.bincount(grain_group, minlength=m + 1)[:m])
    over_group = over_from[over_from >= 0]
    return RigiditySweep(
        game=game,
        force=distinct,
        mean_force=float(mean_force),
        n_bulk=int(n_vertices),
        edge_count=group_end,
        node_count=node_count.astype(np.int64),
        bond_count=np.cumsum(bonds_sorted)[group_end - 1].astype(np.int64),
        independent_constraints=independent,
        overconstrained_count=np.cumsum(np.bincount(over_group, minlength=m)[:m]).astype(np.int64),
        thresholds=thresholds,
        clusters=tuple(clusters),
    )


def _check_thresholds(thresholds) -> np.ndarray:
    values = np.atleast_1d(np.asarray(thresholds, dtype=np.float64))
    if values.ndim != 1:
        raise ValueError("thresholds must be a scalar or a one-dimensional array")
    if values.size:
        check_count(values.size, MAX_THRESHOLDS, "thresholds of the decomposition",
                    "granet.limits.MAX_THRESHOLDS")  # fmt: skip
        for value in values[~(np.isfinite(values) & (values >= 0))][:1]:
            check_threshold(value)
    return values


def _run_contacts(contacts: BulkContacts, game, bonds, thresholds, whole_curve, reduce=None):
    """:func:`_run` on a packing's bulk contact network."""
    return _run(
        contacts.n_bulk,
        game,
        contacts.first,
        contacts.second,
        contacts.normal_force,
        contacts.mean_force,
        bonds,
        thresholds,
        whole_curve=whole_curve,
        reduce=reduce,
    )


def rigidity_sweep(
    packing: xr.Dataset | str | os.PathLike | BulkContacts,
    thresholds=(),
    game: str = "frictional",
    friction: float | None = None,
    sliding_tolerance: float = SLIDING_TOLERANCE,
    without_tangential: str = "stick",
    sliding=None,
) -> RigiditySweep:
    """The pebble game of a packing's bulk contact network over the force threshold.

    Contacts enter by decreasing normal force; the counts (independent constraints, floppy
    modes ``F = k N - I`` with trivial modes, redundant bonds, overconstrained contacts) are kept
    after every group of equal force, and the rigid clusters are decomposed at ``thresholds``.

    Parameters
    ----------
    packing : packing file, packing dataset or :class:`granet.network.graph.BulkContacts` (bulk
        grains and bulk–bulk contacts, <F> over them)
    thresholds : f/<F> values (>= 0) at which to decompose into rigid clusters; none by default
    game : ``"frictional"``, the (3, 3) game (2 bonds per contact, 1 when it slides), or
        ``"frictionless"``, the (2, 3) bar–joint game (1 bar per contact)
    friction, sliding_tolerance, without_tangential, sliding : how contacts are read as sliding,
        see :func:`contact_bonds`. A packing without tangential forces (an imported LAMMPS or
        CSV packing without them) has every contact non-sliding unless
        ``without_tangential="slide"``.

    Returns
    -------
    :class:`RigiditySweep`.

    Cost: the pebble game, O(B N) in the worst case and near O(B) on packings (measured in
    docs/rigidity.md: well under a CPU-second for N = 2048 with the study's thresholds), plus
    O(N + C) memory per decomposition.
    References: Jacobs & Thorpe, PRL 75, 4051 (1995); Jacobs & Hendrickson, J. Comput. Phys.
    137, 346 (1997); Henkes, Quint, Fily & Schwarz, PRL 116, 028301 (2016).
    """
    contacts = packing if isinstance(packing, BulkContacts) else bulk_contacts(packing)
    check_count(contacts.n_bulk, MAX_GRAINS, "bulk grains of the packing",
                "granet.limits.MAX_GRAINS")  # fmt: skip
    bonds = contact_bonds(contacts, game, friction, sliding_tolerance, without_tangential, sliding)
    return _run_contacts(contacts, game, bonds, _check_thresholds(thresholds), whole_curve=True)


def rigid_clusters(
    packing: xr.Dataset | str | os.PathLike | BulkContacts,
    threshold: float = 0.0,
    game: str = "frictional",
    friction: float | None = None,
    sliding_tolerance: float = SLIDING_TOLERANCE,
    without_tangential: str = "stick",
    sliding=None,
) -> RigidClusters:
    """Rigid clusters, floppy modes and overconstrained contacts of one threshold network.

    The same game as :func:`rigidity_sweep` (same parameters), stopped at f/<F> = ``threshold``
    (edges ``F > f <F>``, all contacts at f = 0).

    Returns
    -------
    :class:`RigidClusters`.
    """
    contacts = packing if isinstance(packing, BulkContacts) else bulk_contacts(packing)
    check_count(contacts.n_bulk, MAX_GRAINS, "bulk grains of the packing",
                "granet.limits.MAX_GRAINS")  # fmt: skip
    bonds = contact_bonds(contacts, game, friction, sliding_tolerance, without_tangential, sliding)
    thresholds = np.array([check_threshold(threshold)])
    sweep = _run_contacts(contacts, game, bonds, thresholds, whole_curve=False)
    return sweep.clusters[0]


def rigidity_statistics(
    packing: xr.Dataset | str | os.PathLike | BulkContacts,
    thresholds,
    game: str = "frictional",
    friction: float | None = None,
    sliding_tolerance: float = SLIDING_TOLERANCE,
    without_tangential: str = "stick",
    sliding=None,
) -> xr.Dataset:
    """The rigid-cluster statistics of a packing at many thresholds, without the clusters.

    Equal to ``rigidity_sweep(packing, thresholds, ...).cluster_dataset()`` (same parameters,
    variables, attributes), but each decomposition is reduced to its statistics
    (:data:`CLUSTER_STATISTICS`) as soon as it is made and the game stops at the smallest
    threshold's network. Memory is O(N + C) whatever the number of thresholds, so, like the other
    per-threshold metrics of :func:`granet.network.analyze_packing`, the thresholds are not
    counted here: the caller's grid was bounded when it was read
    (:func:`granet.thresholds.parse_thresholds`, ``limits.max_thresholds``,
    ``granet analyze --max-thresholds``), and N when the packing was made (``--max-grains``,
    ``limits.max_grains``).

    Returns
    -------
    xr.Dataset over ``f`` (the thresholds as given): the variables of
    :meth:`RigiditySweep.cluster_dataset`.
    """
    contacts = packing if isinstance(packing, BulkContacts) else bulk_contacts(packing)
    bonds = contact_bonds(contacts, game, friction, sliding_tolerance, without_tangential, sliding)
    values = np.atleast_1d(np.asarray(thresholds, dtype=np.float64))
    if values.ndim != 1:
        raise ValueError("thresholds must be a scalar or a one-dimensional array")
    for value in values[~(np.isfinite(values) & (values >= 0))][:1]:
        check_threshold(value)
    sweep = _run_contacts(contacts, game, bonds, values, False, reduce=cluster_statistics)
    return _statistics_dataset(list(sweep.clusters), sweep.thresholds, sweep._attrs())


def _edge_list(n_vertices, first, second, bonds, game):
    _game(game)
    n_vertices = check_count(n_vertices, MAX_GRAINS, "vertices of the edge list",
                             "granet.limits.MAX_GRAINS")  # fmt: skip
    first = np.ascontiguousarray(first, dtype=np.int64)
    second = np.ascontiguousarray(second, dtype=np.int64)
    if first.ndim != 1 or first.shape != second.shape:
        raise ValueError("first and second must be one-dimensional arrays of one length")
    if first.size and (min(first.min(), second.min()) < 0
                       or max(first.max(), second.max()) >= n_vertices):  # fmt: skip
        raise ValueError(f"edge end points outside 0..{n_vertices - 1}")
    if np.any(first == second):
        raise ValueError("self loop in edge list")
    key = np.minimum(first, second) * n_vertices + np.maximum(first, second)
    if np.unique(key).size != key.size:
        raise ValueError("repeated edge in edge list")
    if game == "frictionless" or bonds is None:
        value = 1 if game == "frictionless" else 2
        bonds = np.full(first.size, value, dtype=np.int64)
    else:
        bonds = np.ascontiguousarray(bonds, dtype=np.int64)
        if bonds.shape != first.shape or not np.all((bonds == 1) | (bonds == 2)):
            raise ValueError("bonds must hold 1 (sliding) or 2 (non-sliding) for every edge")
    return n_vertices, first, second, bonds


def rigidity_sweep_edges(
    n_vertices: int,
    first,
    second,
    force,
    bonds=None,
    thresholds=(),
    game: str = "frictional",
    mean_force: float | None = None,
) -> RigiditySweep:
    """The pebble-game sweep of an edge list with a "force" on each edge (lattices, tests).

    Parameters
    ----------
    n_vertices : N, every vertex counts with k degrees of freedom
    first, second : int (E,) end points in 0..N-1, each undirected edge once
    force : float (E,) finite; at threshold f the edges are those with ``force > f mean_force``
        (all at f = 0)
    bonds : int (E,) 1 (sliding) or 2 (non-sliding) per edge in the frictional game (default
        2); ignored in the frictionless game (1 bar each)
    thresholds, game : as in :func:`rigidity_sweep`
    mean_force : force scale (> 0); default the mean of ``force``

    Returns
    -------
    :class:`RigiditySweep`.
    """
    n_vertices, first, second, bonds = _edge_list(n_vertices, first, second, bonds, game)
    force = np.ascontiguousarray(force, dtype=np.float64)
    if force.shape != first.shape:
        raise ValueError("force must have one value per edge")
    if first.size == 0:
        raise ValueError("the edge list is empty")
    if not np.all(np.isfinite(force)):
        raise ValueError("edge forces must be finite")
    mean_force = mean_normal_force(force) if mean_force is None else float(mean_force)
    if not (np.isfinite(mean_force) and mean_force > 0):
        raise ValueError(f"the force scale mean_force must be finite and > 0, got {mean_force}")
    return _run(n_vertices, game, first, second, force, mean_force, bonds,
                _check_thresholds(thresholds), whole_curve=True)  # fmt: skip


def rigid_clusters_edges(
    n_vertices: int, first, second, bonds=None, game: str = "frictional"
) -> RigidClusters:
    """Rigid clusters, floppy modes and overconstrained edges of an edge list (every edge
    present); ``bonds`` and ``game`` as in :func:`rigidity_sweep_edges`. The threshold of the
    result is NaN."""
    n_vertices, first, second, bonds = _edge_list(n_vertices, first, second, bonds, game)
    force = np.ones(first.size, dtype=np.float64)
    sweep = _run(n_vertices, game, first, second, force, 1.0, bonds, np.array([0.0]),
                 whole_curve=False)  # fmt: skip
    return replace(sweep.clusters[0], threshold=float("nan"))


# ---------------------------------------------------------------------------------------------
# the linearised rigidity matrix (exact check of small networks)


def rigidity_matrix(
    position, radius, first, second, bonds=None, game: str = "frictional", box=None
) -> np.ndarray:
    """The linearised rigidity (compatibility) matrix R of a disc contact network.

    One row per bond, acting on the displacements of the grains. With n̂ the unit vector from
    the centre of i = ``first`` to that of j = ``second`` (minimum image in a periodic box) and
    t̂ = n̂ rotated by +90°:

    * normal row: ``(u_j - u_i) · n̂``;
    * tangential row (a non-sliding contact of the frictional game):
      ``(u_j - u_i) · t̂ - r_i θ_i - r_j θ_j``, the relative slip at the contact point.

    Columns: (x_0, y_0, θ_0, x_1, ...) in the frictional game (3 N), (x_0, y_0, x_1, ...) in the
    frictionless one (2 N, normal rows only).

    Parameters
    ----------
    position : float (N, 2) centres; radius : float (N,) radii (contact arms)
    first, second : int (C,) contacts; bonds : int (C,) 1 or 2 (default 2; frictional game)
    game : ``"frictional"`` or ``"frictionless"``
    box : periodic bounds (xlo, xhi, ylo, yhi) or None

    Returns
    -------
    float64 (B, k N) dense; N is at most :data:`RANK_MAX_GRAINS`.
    """
    k, _ = _game(game)
    position = np.asarray(position, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    n = position.shape[0]
    check_count(n, RANK_MAX_GRAINS, "grains of the rigidity matrix",
                "granet.network.rigidity.RANK_MAX_GRAINS")  # fmt: skip
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    if game == "frictionless" or bonds is None:
        bonds = np.full(first.size, 1 if game == "frictionless" else 2, dtype=np.int64)
    bonds = np.asarray(bonds, dtype=np.int64)
    delta = position[second] - position[first]
    if box is not None:
        length = np.array([box[1] - box[0], box[3] - box[2]], dtype=np.float64)
        delta = delta - length * np.rint(delta / length)
    distance = np.hypot(delta[:, 0], delta[:, 1])
    normal = delta / distance[:, None]
    tangent = np.column_stack([-normal[:, 1], normal[:, 0]])
    # the contact point is the middle of the overlap: both arms end at one point
    overlap = radius[first] + radius[second] - distance
    arm_first = radius[first] - 0.5 * overlap
    arm_second = radius[second] - 0.5 * overlap
    rows = int(bonds.sum())
    matrix = np.zeros((rows, k * n), dtype=np.float64)
    row = 0
    for c in range(first.size):
        i = first[c]
        j = second[c]
        matrix[row, k * i : k * i + 2] = -normal[c]
        matrix[row, k * j : k * j + 2] = normal[c]
        row += 1
        if bonds[c] == 2:
            matrix[row, k * i : k * i + 2] = -tangent[c]
            matrix[row, k * j : k * j + 2] = tangent[c]
            matrix[row, k * i + 2] = -arm_first[c]
            matrix[row, k * j + 2] = -arm_second[c]
            row += 1
    return matrix


def rank_floppy_modes(
    position,
    radius,
    first,
    second,
    bonds=None,
    game: str = "frictional",
    box=None,
    tolerance: float | None = None,
) -> int:
    """Exact floppy modes ``k N - rank(R)`` of a disc contact network (trivial modes included).

    R is :func:`rigidity_matrix` (same parameters); its rank is that of numpy's SVD
    (``numpy.linalg.matrix_rank``: singular values above ``tolerance``, default
    ``σ_max · max(R.shape) · ε``). The pebble game's F can only be lower (module docstring).
    """
    matrix = rigidity_matrix(position, radius, first, second, bonds, game, box)
    columns = matrix.shape[1]
    if matrix.shape[0] == 0:
        return columns
    return columns - int(np.linalg.matrix_rank(matrix, tol=tolerance))


def packing_rank_floppy_modes(
    packing: xr.Dataset | str | os.PathLike | BulkContacts,
    threshold: float = 0.0,
    game: str = "frictional",
    friction: float | None = None,
    sliding_tolerance: float = SLIDING_TOLERANCE,
    without_tangential: str = "stick",
    sliding=None,
    tolerance: float | None = None,
) -> int:
    """:func:`rank_floppy_modes` of a packing's threshold network (bulk grains, bonds read as in
    :func:`rigid_clusters`); N <= :data:`RANK_MAX_GRAINS`."""
    contacts = packing if isinstance(packing, BulkContacts) else bulk_contacts(packing)
    bonds = contact_bonds(contacts, game, friction, sliding_tolerance, without_tangential, sliding)
    keep = contacts.edge_mask(threshold)
    return rank_floppy_modes(
        contacts.position,
        contacts.radius,
        contacts.first[keep],
        contacts.second[keep],
        bonds[keep],
        game,
        contacts.box,
        tolerance,
    )
