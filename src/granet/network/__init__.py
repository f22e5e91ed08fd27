"""Contact-network metrics of 2D granular packings as functions of the force threshold f/<F>.

One topic per module (networkx style):

=================  ==============================================================================
``graph``          bulk contacts of a packing, the threshold network (CSR arrays), networkx export
``degree``         degree distribution P(k), mean degree (all nodes, interior nodes)
``distance``       all-pairs geodesic distances (bit-parallel BFS): mean distance, diameter
``clusters``       connected components, finite-cluster size distribution, exponent alpha
``powerlaw``       discrete power-law MLE of alpha (Hurwitz zeta, KS s_min, bootstrap over seeds)
``loops``          triangles (trace(A^3)/6), clustering, transitivity
``fractal``        mass dimensions (Euclidean, chemical), box counting (greedy, CBB, grid boxes)
``subnetworks``    weak (F <= <F>) and strong (F > <F>) subnetworks
``analyze``        :func:`analyze_packing`: everything over a threshold grid, as an xarray Dataset
``topology``       persistent homology of the force filtration: β0/β1 diagrams, Betti curves
``percolation``    exact sweep over every force: cluster statistics and box wrapping (union–find)
``synthetic``      packing-like lattice inputs for tests and benchmarks
=================  ==============================================================================

Reference: R. Arévalo, I. Zuriguel & D. Maza, "Topological properties of the contact network of
granular packings" (2007). Definitions and choices: ``docs/network.md``.
"""

from granet.network.analyze import DEFAULT_THRESHOLDS, K_MAX, analyze_packing
from granet.network.graph import CSRGraph, bulk_contacts, threshold_graph
from granet.network.topology import ForceDiagram, betti_curves, force_diagram

__all__ = [
    "DEFAULT_THRESHOLDS",
    "K_MAX",
    "CSRGraph",
    "ForceDiagram",
    "analyze_packing",
    "betti_curves",
    "bulk_contacts",
    "force_diagram",
    "threshold_graph",
]
