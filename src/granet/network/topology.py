"""Persistent homology of the force filtration of a contact network (β0 and β1 diagrams).

The force threshold f/<F> of Arévalo, Zuriguel & Maza (2007) is a filtration: as f falls,
contacts enter the network in decreasing order of normal force. The *interaction complex* at f is
the 2D flag complex of the threshold network: its vertices are the bulk grains with a contact of
force > f <F>, its edges the bulk–bulk contacts with F > f <F>, its triangles the triples of
mutually touching grains whose three contacts all carry F > f <F>. In units of <F>:

* a grain enters at its largest contact force, ``b_v = max_{c ∋ v} F_c / <F>``;
* a contact enters at its normal force, ``F_c / <F>``;
* a triangle enters at the smallest force of its three contacts.

This is a *superlevel* filtration. It is computed as the sublevel filtration of ``-F/<F>`` in a
GUDHI ``SimplexTree`` (vertices and edges by ``insert_batch``, triangles by ``expansion``) and
:func:`force_diagram` returns its persistence pairs in units of <F>: a class is *born* at the
threshold where it appears (the larger value) and *dies* at the threshold where it is filled or
merged (the smaller value), so it is present in the network at every f with
``death <= f < birth``. Components merge by the elder rule (the younger component, the one born
at the smaller force, dies). The filtration ends at f = 0 with the whole contact network:
**essential classes** (the components and loops of the full network) **have death = 0**, so
every point of a diagram is finite. Pairs of zero persistence (birth = death) are dropped, an
essential class born at F = 0 (a cluster or loop of zero-force contacts) among them.

The Betti numbers of the threshold network at f (:func:`betti_numbers`) are counted directly:
``β0(f)`` = number of clusters among the nodes (:mod:`granet.network.clusters`) and, by the
Euler characteristic of the 2D flag complex, ``β1(f) = E − V + β0 − T`` (V nodes, E edges, T
triangles from :mod:`granet.network.loops`). The formula needs a complex without 3-simplices: the
contact graph of discs holds no K4 (four mutually touching discs cannot exist in the plane), and
:func:`force_complex` refuses a network that has one. It also needs β2 = 0, which GUDHI's
persistence checks (:func:`force_diagram` refuses a 2-dimensional class).

References: L. Kondic et al., EPL 97, 54001 (2012); M. Kramár, A. Goullet, L. Kondic &
K. Mischaikow, PRE 87, 042207 (2013) and Physica D 283, 37 (2014); L. Kondic et al., PRE 93,
062903 (2016). Conventions: ``docs/topology.md``.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granet.network.clusters import connected_components
from granet.network.graph import BulkContacts, CSRGraph
from granet.network.loops import triangles_per_vertex

__all__ = [
    "ForceDiagram",
    "betti_curves",
    "betti_numbers",
    "force_diagram",
    "force_simplex_tree",
    "import_gudhi",
]


def import_gudhi():
    """The ``gudhi`` module, or an ImportError that says how to install it."""
    try:
        import gudhi
    except ImportError as error:
        raise ImportError(
            "persistent homology of the force network needs GUDHI: pip install gudhi"
        ) from error
    return gudhi


@dataclass(frozen=True)
class ForceDiagram:
    """The β0 and β1 persistence pairs of one packing's force filtration.

    Attributes
    ----------
    birth, death : float64 (P,) in units of <F>; birth > death >= 0, death = 0 for the essential
        classes (those of the whole contact network)
    homology : int64 (P,) 0 (components) or 1 (loops)
    n_vertices, n_edges, n_triangles : size of the full (f = 0) interaction complex

    Pairs are sorted by homology, then by decreasing birth, then by decreasing death.
    """

    birth: np.ndarray
    death: np.ndarray
    homology: np.ndarray
    n_vertices: int
    n_edges: int
    n_triangles: int

    def pairs(self, dimension: int) -> np.ndarray:
        """The (birth, death) pairs of homology ``dimension`` as a float64 (n, 2) array."""
        keep = self.homology == dimension
        return np.column_stack([self.birth[keep], self.death[keep]])


def _scaled_forces(contacts: BulkContacts) -> np.ndarray:
    return contacts.normal_force / contacts.mean_force


def force_simplex_tree(first: np.ndarray, second: np.ndarray, force: np.ndarray):
    """The force filtration as a GUDHI ``SimplexTree`` on ``-force`` (sublevel form).

    Parameters
    ----------
    first, second : int arrays (E,) of contact end points (vertex ids >= 0, no repeated pair)
    force : float64 (E,) normal force of each contact in units of <F>

    Returns
    -------
    gudhi.SimplexTree with each vertex at ``-max`` of its contact forces, each edge at ``-F``,
    each triangle at ``-min`` of its three edge forces (``expansion(3)``: a 3-simplex, i.e. a
    K4 in the graph, is refused).

    Raises
    ------
    ValueError if the graph holds a K4 (not the contact graph of discs).
    """
    gudhi = import_gudhi()
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    value = -np.asarray(force, dtype=np.float64)
    tree = gudhi.SimplexTree()
    if first.size:
        vertices = np.concatenate([first, second])
        # a vertex enters with its first (largest-force) contact: the smallest -F at it
        vertex_value = np.full(int(vertices.max()) + 1, np.inf)
        np.minimum.at(vertex_value, vertices, np.concatenate([value, value]))
        present = np.flatnonzero(np.isfinite(vertex_value))
        tree.insert_batch(present[np.newaxis, :], vertex_value[present])
        tree.insert_batch(np.vstack([first, second]), value)
    # triangles at the largest -F of their edges (the flag complex); 3-simplices only to refuse
    tree.expansion(3)
    if tree.dimension() > 2:
        n_k4 = sum(1 for simplex, _ in tree.get_skeleton(3) if len(simplex) == 4)
        raise ValueError(
            f"the contact graph holds {n_k4} K4 (four mutually touching grains): not a 2D disc "
            "packing, the interaction complex would not be 2-dimensional"
        )
    return tree


def force_diagram(contacts: BulkContacts) -> ForceDiagram:
    """β0 and β1 persistence pairs of the superlevel force filtration of a packing's bulk network.

    Parameters
    ----------
    contacts : the packing's bulk contacts (:func:`granet.network.graph.bulk_contacts`)

    Returns
    -------
    ForceDiagram (birth, death in units of <F>; essential classes with death = 0; zero-persistence
    pairs dropped), see the module docstring for the filtration.

    Raises
    ------
    ValueError for a graph with a K4, or a complex with a 2-dimensional class (β2 > 0).
    """
    force = _scaled_forces(contacts)
    tree = force_simplex_tree(contacts.first, contacts.second, force)
    tree.compute_persistence(min_persistence=0.0, persistence_dim_max=True)
    if len(tree.persistence_intervals_in_dimension(2)):
        raise ValueError("the interaction complex has a 2-dimensional class: beta_2 > 0")
    births, deaths, homologies = [], [], []
    for dimension in (0, 1):
        intervals = np.asarray(tree.persistence_intervals_in_dimension(dimension))
        intervals = intervals.reshape(-1, 2)
        birth = -intervals[:, 0]
        # the filtration ends at f = 0: an essential class (death +inf in -F) dies at 0
        death = np.where(np.isinf(intervals[:, 1]), 0.0, -intervals[:, 1])
        # an essential class born at F = 0 has zero persistence in this convention
        keep = birth > death
        births.append(birth[keep])
        deaths.append(death[keep])
        homologies.append(np.full(np.count_nonzero(keep), dimension, dtype=np.int64))
    birth = np.concatenate(births)
    death = np.concatenate(deaths)
    homology = np.concatenate(homologies)
    order = np.lexsort((-death, -birth, homology))
    n_vertices = int(np.unique(np.concatenate([contacts.first, contacts.second])).size)
    n_triangles = int(tree.num_simplices() - n_vertices - contacts.first.size)
    return ForceDiagram(
        birth=birth[order] + 0.0,  # + 0.0: no negative zeros from the sign flip
        death=death[order] + 0.0,
        homology=homology[order],
        n_vertices=n_vertices,
        n_edges=int(contacts.first.size),
        n_triangles=n_triangles,
    )


def betti_numbers(graph: CSRGraph) -> tuple[int, int]:
    """(β0, β1) of the 2D flag complex of a threshold network.

    Formulas: ``β0`` = number of clusters among the nodes (vertices of degree >= 1, the clusters
    of :func:`granet.network.clusters.connected_components`); ``β1 = E − V + β0 − T`` with V the
    nodes, E the edges and T the triangles (:func:`granet.network.loops.triangles_per_vertex`),
    the Euler characteristic of a complex without 3-simplices and with β2 = 0 (a disc packing's
    contact network, see the module docstring).
    """
    beta_0 = connected_components(graph).count
    triangles = int(triangles_per_vertex(graph).sum() // 3)
    return beta_0, graph.n_edges - graph.n_nodes + beta_0 - triangles


def betti_curves(contacts: BulkContacts, thresholds) -> tuple[np.ndarray, np.ndarray]:
    """β0(f) and β1(f) of the threshold networks at ``thresholds`` (f/<F>), int64 arrays.

    The network at f has the contacts with F > f <F> (all of them at f = 0), see
    :meth:`granet.network.graph.BulkContacts.network`; β from :func:`betti_numbers`.
    """
    values = [betti_numbers(contacts.network(float(f))) for f in np.atleast_1d(thresholds)]
    array = np.asarray(values, dtype=np.int64).reshape(-1, 2)
    return array[:, 0].copy(), array[:, 1].copy()


def diagram_betti(diagram: ForceDiagram, thresholds, dimension: int) -> np.ndarray:
    """β_dimension(f) read from a diagram: the classes with ``death <= f < birth`` (int64).

    Equal to :func:`betti_curves` at every f > 0, and at f = 0 when no contact has F = 0 (a
    class born at F = 0 has zero persistence and is not in the diagram).
    """
    keep = diagram.homology == dimension
    birth = diagram.birth[keep]
    death = diagram.death[keep]
    f = np.atleast_1d(np.asarray(thresholds, dtype=np.float64))[:, np.newaxis]
    return np.count_nonzero((death <= f) & (f < birth), axis=1).astype(np.int64)
