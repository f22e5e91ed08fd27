"""Weak and strong subnetworks of the contact network (Radjai et al.'s two force networks).

Following the discussion (Fig. 10) of Arévalo, Zuriguel & Maza (2007) and F. Radjai, D. E. Wolf,
M. Jean & J.-J. Moreau, Phys. Rev. Lett. 80, 61 (1998): the *weak* subnetwork holds the bulk–bulk
contacts with ``F <= <F>``, the *strong* one those with ``F > <F>`` (the threshold network at
f/<F> = 1). Each is a network in its own right: its nodes are the grains with at least one of its
contacts, so a grain can be a node of both.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from granet.network.degree import degree_distribution
from granet.network.graph import BulkContacts, csr_from_edges


@dataclass(frozen=True)
class Subnetwork:
    """One subnetwork: P(k) over its nodes (k = 0..k_max) and its nodes per bulk grain.

    ``fraction = #{grains with >= 1 contact of the subnetwork} / N``.
    """

    degree_distribution: np.ndarray
    fraction: float
    n_contacts: int


def weak_strong_subnetworks(
    contacts: BulkContacts, k_max: int | None = None
) -> tuple[Subnetwork, Subnetwork]:
    """The weak (F <= <F>) and strong (F > <F>) subnetworks of a packing.

    Returns
    -------
    (weak, strong) :class:`Subnetwork`; P(k) is NaN for an empty subnetwork.
    """
    strong_mask = contacts.edge_mask(1.0)  # F > <F>: the threshold network at f/<F> = 1
    result = []
    for mask in (~strong_mask, strong_mask):
        graph = csr_from_edges(contacts.n_bulk, contacts.first[mask], contacts.second[mask])
        result.append(
            Subnetwork(
                degree_distribution=degree_distribution(graph, k_max),
                fraction=graph.n_nodes / contacts.n_bulk,
                n_contacts=int(np.count_nonzero(mask)),
            )
        )
    return result[0], result[1]
