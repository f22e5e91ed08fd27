"""Clusters (connected components) of a contact network and the statistics of the finite ones.

A *cluster* is a maximal set of mutually connected nodes (section 3.3 of Arévalo, Zuriguel & Maza
2007). Following percolation practice (section 3.4 there; D. Stauffer & A. Aharony, *Introduction
to Percolation Theory*, 1994) the largest cluster is removed before the size distribution of the
remaining ("finite") clusters is taken.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from numba import njit

from granet.network.graph import CSRGraph


@njit(cache=True, nogil=True)
def _label_components(indptr, indices):
    n = indptr.size - 1
    label = np.full(n, -1, dtype=np.int64)
    queue = np.empty(n, dtype=np.int64)
    sizes = np.empty(n, dtype=np.int64)
    n_clusters = 0
    for root in range(n):
        if label[root] >= 0 or indptr[root + 1] == indptr[root]:
            continue
        label[root] = n_clusters
        queue[0] = root
        head = 0
        tail = 1
        while head < tail:
            u = queue[head]
            head += 1
            for p in range(indptr[u], indptr[u + 1]):
                v = indices[p]
                if label[v] < 0:
                    label[v] = n_clusters
                    queue[tail] = v
                    tail += 1
        sizes[n_clusters] = tail
        n_clusters += 1
    return label, sizes[:n_clusters].copy()


@dataclass(frozen=True)
class Clusters:
    """Connected components of the nodes of a network.

    Attributes
    ----------
    label : int64 (n,) cluster index of each vertex, -1 for vertices with no edge (not nodes);
        clusters are numbered in the order of their smallest vertex
    sizes : int64 (n_clusters,) number of nodes in each cluster
    largest : index of the largest cluster (the first one among equal sizes), -1 if none
    """

    label: np.ndarray
    sizes: np.ndarray
    largest: int

    @property
    def count(self) -> int:
        """Number of clusters."""
        return int(self.sizes.size)

    @property
    def largest_size(self) -> int:
        """Size of the largest cluster (0 for an empty network)."""
        return int(self.sizes[self.largest]) if self.largest >= 0 else 0

    @property
    def finite_sizes(self) -> np.ndarray:
        """Sizes of all clusters but the largest one."""
        if self.largest < 0:
            return self.sizes
        return np.delete(self.sizes, self.largest)


def connected_components(graph: CSRGraph) -> Clusters:
    """Label the clusters of ``graph`` by breadth-first search (O(n + E)).

    Returns
    -------
    Clusters; isolated vertices (degree 0) are not nodes and belong to no cluster.
    """
    label, sizes = _label_components(graph.indptr, graph.indices)
    largest = int(np.argmax(sizes)) if sizes.size else -1
    return Clusters(label=label, sizes=sizes, largest=largest)


def cluster_size_distribution(clusters: Clusters, n_grains: int) -> np.ndarray:
    """Number of finite clusters of size s per grain, the largest cluster removed.

    Formula: ``n(s) = #{finite clusters with s nodes} / N`` for s = 1..N (N = ``n_grains``).

    Returns
    -------
    float64 array (N,), entry s - 1 holds n(s); n(1) = 0 since every node has an edge.
    """
    finite = clusters.finite_sizes
    if finite.size and finite.max() > n_grains:
        raise ValueError(f"a cluster of {finite.max()} nodes in a network of {n_grains} grains")
    counts = np.bincount(finite, minlength=n_grains + 1)[1:]
    return counts.astype(np.float64) / n_grains


def mean_cluster_size(clusters: Clusters) -> tuple[float, float]:
    """Mean size of the finite clusters (largest removed), number- and mass-weighted.

    Formulas: ``<s> = sum_s s n_s / sum_s n_s`` (mean over clusters) and
    ``<s>_w = sum_s s^2 n_s / sum_s s n_s`` (mean size of the cluster a random node of a finite
    cluster belongs to, the percolation "mean cluster size", Stauffer & Aharony eq. 2.9).

    Returns
    -------
    (mean, weighted mean); NaN, NaN when there is no finite cluster.
    """
    finite = clusters.finite_sizes.astype(np.float64)
    if finite.size == 0:
        return float("nan"), float("nan")
    return float(finite.sum() / finite.size), float((finite**2).sum() / finite.sum())


@dataclass(frozen=True)
class PowerLawFit:
    """Result of a least-squares fit ``log y = a + exponent * log x``.

    Attributes: exponent, stderr (standard error of the slope), x_min, x_max (range of the points
    used), n_points; all float, NaN (and n_points 0) when too few points were available.
    """

    exponent: float
    stderr: float
    x_min: float
    x_max: float
    n_points: int


NO_FIT = PowerLawFit(float("nan"), float("nan"), float("nan"), float("nan"), 0)


def _single_value(x: np.ndarray) -> bool:
    """``np.unique(x).size < 2`` for a non-empty x (NaNs count as one value), without a sort."""
    return bool(x.min() == x.max() or np.isnan(x).all())


def fit_power_law(x: np.ndarray, y: np.ndarray, min_points: int = 3) -> PowerLawFit:
    """Ordinary least squares of ``log y`` against ``log x``: ``y ∝ x^exponent``.

    The standard error of the slope is ``sqrt(sum r^2 / (m - 2) / sum (u - <u>)^2)``
    (r residuals, u = log x, m points); it is NaN for exactly two points. Points with x <= 0 or
    y <= 0 must be removed by the caller. Fewer than ``min_points`` points give :data:`NO_FIT`.
    """
    x = np.asarray(x, dtype=np.float64)
    y = np.asarray(y, dtype=np.float64)
    m = x.size
    if m < max(min_points, 2) or _single_value(x):
        return NO_FIT
    u = np.log(x)
    w = np.log(y)
    u_mean = u.mean()
    su = ((u - u_mean) ** 2).sum()
    slope = float(((u - u_mean) * (w - w.mean())).sum() / su)
    intercept = w.mean() - slope * u_mean
    residual = w - intercept - slope * u
    stderr = float(np.sqrt((residual**2).sum() / (m - 2) / su)) if m > 2 else float("nan")
    return PowerLawFit(slope, stderr, float(x.min()), float(x.max()), int(m))


def cluster_exponent(
    clusters: Clusters, n_grains: int, bin_factor: float = 2.0, min_bins: int = 3
) -> PowerLawFit:
    """Exponent alpha of ``n(s) ∝ s^alpha`` for the finite clusters, from logarithmic bins.

    Bins: ``[b_i, b_{i+1})`` with ``b_0 = 2`` (no cluster has fewer than two nodes) and
    ``b_{i+1} = max(b_i + 1, ceil(b_i * bin_factor))``. In each bin, the density is
    ``n_i = (clusters in bin) / (N * (b_{i+1} - b_i))`` (per grain and per unit size) and the bin
    is placed at the geometric mean of the sizes it holds, ``sqrt(b_i (b_{i+1} - 1))``. The fit
    uses the bins from the first one up to the last one before the first empty bin (the sparse
    tail would otherwise bias alpha) and needs ``min_bins`` of them, else NaN.

    Returns
    -------
    PowerLawFit: exponent alpha (negative for a decaying n(s)), its standard error, and
    x_min / x_max = the smallest and largest cluster size covered by the fitted bins.

    Reference: Arévalo, Zuriguel & Maza (2007) section 3.4 (alpha ≈ -1.9 at f/<F> = 1.2);
    M. E. J. Newman, Contemp. Phys. 46, 323 (2005), section on logarithmic binning.
    """
    finite = clusters.finite_sizes
    if finite.size == 0:
        return NO_FIT
    s_max = int(finite.max())
    bin_edges = [2]
    while bin_edges[-1] <= s_max:
        bin_edges.append(max(bin_edges[-1] + 1, int(np.ceil(bin_edges[-1] * bin_factor))))
    edges = np.asarray(bin_edges, dtype=np.int64)
    counts = np.histogram(finite, bins=edges)[0]
    empty = np.flatnonzero(counts == 0)
    n_bins = int(empty[0]) if empty.size else counts.size
    if n_bins < min_bins:
        return NO_FIT
    lower = edges[:n_bins].astype(np.float64)
    upper = edges[1 : n_bins + 1].astype(np.float64)
    density = counts[:n_bins] / (n_grains * (upper - lower))
    centre = np.sqrt(lower * (upper - 1.0))
    fit = fit_power_law(centre, density, min_points=min_bins)
    return PowerLawFit(fit.exponent, fit.stderr, float(lower[0]), float(upper[-1] - 1), n_bins)
