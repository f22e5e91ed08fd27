"""Weak (F <= <F>) and strong (F > <F>) subnetworks."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest

from granet.network.graph import bulk_contacts
from granet.network.subnetworks import weak_strong_subnetworks


def test_against_networkx(packing_files):
    for path in packing_files:
        contacts = bulk_contacts(path)
        weak, strong = weak_strong_subnetworks(contacts, 16)
        for sub, mask in (
            (weak, contacts.normal_force <= contacts.mean_force),
            (strong, contacts.normal_force > contacts.mean_force),
        ):
            graph = nx.Graph(
                zip(contacts.first[mask].tolist(), contacts.second[mask].tolist(), strict=True)
            )
            histogram = np.zeros(17)
            counts = nx.degree_histogram(graph)
            histogram[: len(counts)] = counts
            np.testing.assert_allclose(
                sub.degree_distribution, histogram / graph.number_of_nodes(), rtol=1e-13
            )
            assert sub.fraction == pytest.approx(graph.number_of_nodes() / contacts.n_bulk)
            assert sub.n_contacts == np.count_nonzero(mask)
        assert weak.n_contacts + strong.n_contacts == contacts.normal_force.size
        # a grain can belong to both, and every grain with a contact to one of them
        union = np.unique(np.concatenate([contacts.first, contacts.second])).size / contacts.n_bulk
        assert max(weak.fraction, strong.fraction) <= union <= weak.fraction + strong.fraction
