"""Distances between the persistence diagrams of the samples, and which samples differ.

The per-packing diagrams of the force filtration (:mod:`granet.network.topology`, stored in the
study dataset as ``diagram_birth``, ``diagram_death``, ``diagram_homology`` along ``pair``) are
compared at the largest N of each sample:

* ``D_ij`` = bottleneck distance or Wasserstein-1 distance (ground metric L∞, GUDHI/Hera) between
  the β0 (or β1) diagrams of packings i and j;
* ``diagram_distance(a, b)`` = mean of ``D_ij`` over the seed pairs i of sample a, j of sample b
  (for a = b: over the pairs i < j of distinct seeds of a);
* ``diagram_distance_p_value(a, b)``: a permutation test of "a and b are the same ensemble" on
  the precomputed ``D`` (Robinson & Turner 2017): the statistic is the within-group loss
  ``L = mean_{i<j in a} D_ij + mean_{i<j in b} D_ij``; the labels of the pooled packings of a and b
  are permuted (group sizes kept, ``n_permutations`` permutations from a fixed rng seed) and
  ``p = (1 + #{L_perm <= L}) / (1 + n_permutations)``. NaN on the diagonal.

References: M. Kramár, A. Goullet, L. Kondic & K. Mischaikow, PRE 87, 042207 (2013) (distances
between force-network diagrams); A. Robinson & K. Turner, J. Appl. Comput. Topol. 1, 241 (2017)
(the permutation test). Conventions: ``docs/topology.md``.
"""

from __future__ import annotations

from concurrent.futures import ProcessPoolExecutor
from functools import partial

import numpy as np
import xarray as xr

from granet.network.topology import import_gudhi

__all__ = ["METRICS", "diagram_distance_matrix", "diagram_distances", "permutation_p_value"]

#: the distances between diagrams, in the order of the ``metric`` coordinate
METRICS = ("bottleneck", "wasserstein_1")

#: permutations of the test and the seed of their generator (fixed: the dataset is reproducible)
N_PERMUTATIONS = 9999
PERMUTATION_SEED = 0


def _distance(first: np.ndarray, second: np.ndarray, metric: str) -> float:
    """One distance between two diagrams given as (n, 2) (birth, death) arrays."""
    gudhi = import_gudhi()
    # the superlevel pairs (birth > death) as sublevel ones (-birth < -death): the same distances
    a = -np.ascontiguousarray(first, dtype=np.float64).reshape(-1, 2)
    b = -np.ascontiguousarray(second, dtype=np.float64).reshape(-1, 2)
    if metric == "bottleneck":
        return float(gudhi.bottleneck_distance(a, b))
    if metric == "wasserstein_1":
        from gudhi.hera import wasserstein_distance

        return float(wasserstein_distance(a, b, order=1.0, internal_p=np.inf))
    raise ValueError(f"unknown diagram distance {metric!r}; known: {', '.join(METRICS)}")


def _distance_row(diagrams: list[np.ndarray], metric: str, i: int) -> np.ndarray:
    """Distances from diagram ``i`` to the diagrams after it."""
    return np.array([_distance(diagrams[i], other, metric) for other in diagrams[i + 1 :]])


def diagram_distance_matrix(
    diagrams: list[np.ndarray], metric: str, workers: int = 1
) -> np.ndarray:
    """The symmetric matrix ``D_ij`` of ``metric`` between the diagrams (zero diagonal).

    Parameters
    ----------
    diagrams : (n_i, 2) arrays of (birth, death) pairs of one homology dimension
    metric : ``"bottleneck"`` (gudhi.bottleneck_distance, exact up to an additive error of the
        smallest positive double) or ``"wasserstein_1"``
        (gudhi.hera.wasserstein_distance, order 1, ground metric L∞, relative error <= 0.01)
    workers : processes that share the rows (the distances hold the GIL, so threads do not
        help); the matrix is the same for any number
    """
    m = len(diagrams)
    matrix = np.zeros((m, m), dtype=np.float64)
    if workers > 1 and m > 2:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            rows = list(pool.map(partial(_distance_row, diagrams, metric), range(m - 1)))
    else:
        rows = [_distance_row(diagrams, metric, i) for i in range(m - 1)]
    for i, row in enumerate(rows):
        matrix[i, i + 1 :] = row
        matrix[i + 1 :, i] = row
    return matrix


def _within_loss(matrix: np.ndarray, groups: np.ndarray, size_a: int) -> np.ndarray:
    """Mean within-group distance of group a (the first size_a of each row of ``groups``) plus
    that of group b (the rest), for each row of ``groups`` (index arrays into ``matrix``)."""
    loss = np.zeros(groups.shape[0])
    for part in (groups[:, :size_a], groups[:, size_a:]):
        n = part.shape[1]
        if n < 2:
            continue
        block = matrix[part[:, :, np.newaxis], part[:, np.newaxis, :]]
        loss += block.sum(axis=(1, 2)) / (n * (n - 1))
    return loss


def permutation_p_value(
    matrix: np.ndarray,
    first: np.ndarray,
    second: np.ndarray,
    n_permutations: int = N_PERMUTATIONS,
    seed: int = PERMUTATION_SEED,
) -> float:
    """p-value of "the packings ``first`` and ``second`` come from the same ensemble".

    Parameters
    ----------
    matrix : precomputed distances between all packings (symmetric, zero diagonal)
    first, second : indices into ``matrix`` of the two groups (disjoint)
    n_permutations : random relabellings of the pooled packings (group sizes kept)
    seed : seed of ``numpy.random.default_rng``

    Returns
    -------
    ``(1 + #{L_perm <= L_observed}) / (1 + n_permutations)`` with L the sum of the two groups'
    mean within-group distances (Robinson & Turner 2017): small when the groups differ.
    """
    first = np.asarray(first, dtype=np.int64)
    second = np.asarray(second, dtype=np.int64)
    if first.size < 2 or second.size < 2:
        raise ValueError("permutation test: each group needs at least two packings")
    pooled = np.concatenate([first, second])
    observed = _within_loss(matrix, pooled[np.newaxis, :], first.size)[0]
    rng = np.random.default_rng(seed)
    permuted = rng.permuted(np.tile(pooled, (n_permutations, 1)), axis=1)
    losses = np.concatenate(
        [
            _within_loss(matrix, chunk, first.size)
            for chunk in np.array_split(permuted, max(1, n_permutations // 1000))
        ]
    )
    # a tolerance: equal losses of relabellings that only swap equal distances count as <=
    hits = np.count_nonzero(losses <= observed * (1 + 1e-12))
    return float((1 + hits) / (1 + n_permutations))


def _sample_diagrams(ds: xr.Dataset, sample: str) -> tuple[int, list[dict[int, np.ndarray]]]:
    """(N, per seed {homology: (n, 2) pairs}) of a sample at its largest N with diagrams."""
    birth = ds["diagram_birth"].sel(sample=sample)
    present = np.isfinite(birth.values).any(axis=tuple(range(1, birth.ndim)))
    if not present.any():
        return 0, []
    n = int(ds["N"].values[np.flatnonzero(present)[-1]])
    per_seed = []
    for seed in ds["seed"].values:
        at = {"sample": sample, "N": n, "seed": seed}
        b = ds["diagram_birth"].sel(at).values
        d = ds["diagram_death"].sel(at).values
        h = ds["diagram_homology"].sel(at).values
        if not np.isfinite(b).any():
            continue
        per_seed.append({k: np.column_stack([b[h == k], d[h == k]]) for k in (0, 1)})
    return n, per_seed


def diagram_distances(
    ds: xr.Dataset,
    n_permutations: int = N_PERMUTATIONS,
    seed: int = PERMUTATION_SEED,
    workers: int = 1,
) -> xr.Dataset:
    """Mean diagram distances between and within samples, and the permutation-test p-values.

    Parameters
    ----------
    ds : the study dataset with ``diagram_birth``, ``diagram_death``, ``diagram_homology``
        (sample, N, seed, pair), NaN-padded
    n_permutations, seed : of :func:`permutation_p_value`
    workers : processes for the distance matrices (:func:`diagram_distance_matrix`)

    Returns
    -------
    xr.Dataset with ``diagram_distance(sample, sample_other, homology, metric)`` (mean over seed
    pairs, units of <F>), ``diagram_distance_p_value`` (same dims; NaN on the diagonal and where a
    sample has fewer than two packings), ``diagram_distance_N(sample)`` (the N compared). Empty
    when ``ds`` holds no diagram.
    """
    if "diagram_birth" not in ds:
        return xr.Dataset()
    samples = [str(s) for s in ds["sample"].values]
    sizes, members, diagrams = [], [], {0: [], 1: []}
    for sample in samples:
        n, per_seed = _sample_diagrams(ds, sample)
        sizes.append(n)
        start = len(diagrams[0])
        members.append(np.arange(start, start + len(per_seed)))
        for entry in per_seed:
            for k in (0, 1):
                diagrams[k].append(entry[k])
    shape = (len(samples), len(samples), 2, len(METRICS))
    mean = np.full(shape, np.nan)
    p_value = np.full(shape, np.nan)
    for k in (0, 1):
        for m, metric in enumerate(METRICS):
            matrix = diagram_distance_matrix(diagrams[k], metric, workers)
            for a, first in enumerate(members):
                for b, second in enumerate(members):
                    if a == b:
                        if first.size >= 2:
                            within = matrix[np.ix_(first, first)]
                            mean[a, b, k, m] = within.sum() / (first.size * (first.size - 1))
                        continue
                    if first.size and second.size:
                        mean[a, b, k, m] = matrix[np.ix_(first, second)].mean()
                    if first.size >= 2 and second.size >= 2 and a < b:
                        p = permutation_p_value(matrix, first, second, n_permutations, seed)
                        p_value[a, b, k, m] = p_value[b, a, k, m] = p
    dims = ("sample", "sample_other", "homology", "metric")
    coords = {
        "sample_other": ("sample_other", np.array(samples, dtype=str), {"long_name": "sample"}),
        "homology": ("homology", np.array([0, 1], dtype=np.int32), {"long_name": "dimension"}),
        "metric": ("metric", np.array(METRICS, dtype=str), {"long_name": "diagram distance"}),
    }
    method = (
        f"permutation test on the within-group loss (Robinson & Turner 2017), "
        f"{n_permutations} permutations, numpy default_rng({seed})"
    )
    return xr.Dataset(
        {
            "diagram_distance": (
                dims,
                mean,
                {
                    "long_name": "mean distance between the persistence diagrams of two samples "
                    "(seed pairs; within a sample: distinct seeds)",
                    "units": "<F>",
                    "allow_nan": 1,
                },
            ),
            "diagram_distance_p_value": (
                dims,
                p_value,
                {
                    "long_name": "p-value of: the two samples' diagrams come from one ensemble",
                    "units": "1",
                    "method": method,
                    "allow_nan": 1,
                },
            ),
            "diagram_distance_N": (
                ("sample",),
                np.array(sizes, dtype=np.int32),
                {"long_name": "N at which the diagrams are compared (0: none)", "units": "1"},
            ),
        },
        coords=coords,
    )
