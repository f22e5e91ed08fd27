"""Distances between the persistence diagrams of the samples, and which samples differ.

The per-packing diagrams of the force filtration (:mod:`granet.network.topology`, stored in the
study dataset as ``diagram_birth``, ``diagram_death``, ``diagram_homology`` along ``pair``) are
compared at the largest N of each sample:

* ``D_ij`` = bottleneck distance or Wasserstein-1 distance (ground metric L∞) between the β0
  (or β1) diagrams of packings i and j, both exact (:mod:`granet.study.diagram_matching`);
* ``diagram_distance(a, b)`` = mean of ``D_ij`` over the seed pairs i of sample a, j of sample b
  (for a = b: over the pairs i < j of distinct seeds of a);
* ``diagram_distance_p_value(a, b)``: a permutation test of "a and b are the same ensemble" on
  the precomputed ``D`` (Robinson & Turner 2017): the statistic is the within-group loss
  ``L = mean_{i<j in a} D_ij + mean_{i<j in b} D_ij``; the labels of the pooled packings of a and b
  are permuted (group sizes kept, ``n_permutations`` permutations from a fixed rng seed) and
  ``p = (1 + #{L_perm <= L}) / (1 + n_permutations)``. NaN on the diagonal.

The ``D`` of one pair of samples is a block (:func:`pair_distances`, from the samples' metric
block files in the workflow: :func:`block_diagrams`, one job per pair of samples); the blocks of
all pairs are assembled into the means and p-values (:func:`distances_from_pairs`, in gather).
:func:`diagram_distances` does both in one process.

References: M. Kramár, A. Goullet, L. Kondic & K. Mischaikow, PRE 87, 042207 (2013) (distances
between force-network diagrams); A. Robinson & K. Turner, J. Appl. Comput. Topol. 1, 241 (2017)
(the permutation test). Conventions: ``docs/topology.md``.
"""

from __future__ import annotations

import hashlib
import os
from collections.abc import Iterable, Sequence
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass
from functools import partial
from pathlib import Path

import numpy as np
import xarray as xr

from granet.io import reduced_unit_attrs
from granet.study.diagram_matching import bottleneck_distance, wasserstein_1_distance

__all__ = [
    "METRICS",
    "PAIR_DISTANCES_KIND",
    "SampleDiagrams",
    "block_diagrams",
    "dataset_diagrams",
    "diagram_distance",
    "diagram_distance_matrix",
    "diagram_distances",
    "distances_from_pair_files",
    "distances_from_pairs",
    "pair_distances",
    "permutation_p_value",
    "reference_distance",
    "write_pair_distances",
]

#: the distances between diagrams, in the order of the ``metric`` coordinate
METRICS = ("bottleneck", "wasserstein_1")

#: permutations of the test and the seed of their generator (fixed: the dataset is reproducible)
N_PERMUTATIONS = 9999
PERMUTATION_SEED = 0

#: ``granet_kind`` of a file of the distances between the diagrams of two samples
PAIR_DISTANCES_KIND = "granet-diagram-distances"

HOMOLOGY = (0, 1)


def diagram_distance(first: np.ndarray, second: np.ndarray, metric: str) -> float:
    """One distance between two diagrams given as (n, 2) (birth, death) arrays: exact bottleneck
    (the value of ``gudhi.bottleneck_distance(..., e=0)``) or exact Wasserstein-1, ground metric
    L∞ (:mod:`granet.study.diagram_matching`)."""
    if metric == "bottleneck":
        return bottleneck_distance(first, second)
    if metric == "wasserstein_1":
        return wasserstein_1_distance(first, second)
    raise ValueError(f"unknown diagram distance {metric!r}; known: {', '.join(METRICS)}")


def reference_distance(first: np.ndarray, second: np.ndarray, metric: str) -> float:
    """The same distance by GUDHI: ``gudhi.bottleneck_distance`` (default e: exact up to the last
    bits of the mantissa) or ``gudhi.hera.wasserstein_distance`` (order 1, L∞, relative error
    <= 0.01). The reference :func:`diagram_distance` is tested and benchmarked against."""
    from granet.network.topology import import_gudhi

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


def _distance_row(
    diagrams: list[np.ndarray], others: list[np.ndarray] | None, metric: str, i: int
) -> np.ndarray:
    """Distances from diagram ``i`` to ``others``, or (None) to the diagrams after it."""
    targets = diagrams[i + 1 :] if others is None else others
    return np.array([diagram_distance(diagrams[i], other, metric) for other in targets])


def _distance_rows(
    diagrams: list[np.ndarray], others: list[np.ndarray] | None, metric: str, workers: int
) -> list[np.ndarray]:
    rows = range(len(diagrams) - 1 if others is None else len(diagrams))
    if workers > 1 and len(rows) > 1:
        with ProcessPoolExecutor(max_workers=workers) as pool:
            return list(pool.map(partial(_distance_row, diagrams, others, metric), rows))
    return [_distance_row(diagrams, others, metric, i) for i in rows]


def diagram_distance_matrix(
    diagrams: list[np.ndarray], metric: str, workers: int = 1
) -> np.ndarray:
    """The symmetric matrix ``D_ij`` of ``metric`` between the diagrams (zero diagonal).

    Parameters
    ----------
    diagrams : (n_i, 2) arrays of (birth, death) pairs of one homology dimension
    metric : ``"bottleneck"`` or ``"wasserstein_1"`` (:func:`diagram_distance`)
    workers : processes that share the rows; the matrix is the same for any number
    """
    m = len(diagrams)
    matrix = np.zeros((m, m), dtype=np.float64)
    for i, row in enumerate(_distance_rows(diagrams, None, metric, workers)):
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


@dataclass(frozen=True)
class SampleDiagrams:
    """The persistence diagrams of one sample's packings at one N.

    Attributes
    ----------
    sample, n : the sample and the N compared (0 when no packing has a diagram)
    seeds : the seeds with a diagram, in order
    diagrams : per homology dimension (0, 1), one (n_pairs, 2) (birth, death) array per seed
    """

    sample: str
    n: int
    seeds: tuple[int, ...]
    diagrams: dict[int, list[np.ndarray]]

    @property
    def checksum(self) -> str:
        """SHA-256 of N, the seeds and every diagram: which diagrams a distance file was made of."""
        digest = hashlib.sha256(f"{self.n} {self.seeds}".encode())
        for k in HOMOLOGY:
            for pairs in self.diagrams[k]:
                digest.update(np.ascontiguousarray(pairs, dtype=np.float64).tobytes())
                digest.update(b"|")
        return digest.hexdigest()


def _per_seed(
    birth: np.ndarray, death: np.ndarray, homology: np.ndarray, seeds: Iterable[int]
) -> tuple[tuple[int, ...], dict[int, list[np.ndarray]]]:
    """Seeds with a diagram and their (birth, death) pairs per homology, from (seed, pair) arrays
    (NaN-padded)."""
    kept: list[int] = []
    diagrams: dict[int, list[np.ndarray]] = {k: [] for k in HOMOLOGY}
    for row, seed in enumerate(seeds):
        b, d, h = birth[row], death[row], homology[row]
        if not np.isfinite(b).any():
            continue
        kept.append(int(seed))
        for k in HOMOLOGY:
            diagrams[k].append(np.column_stack([b[h == k], d[h == k]]))
    return tuple(kept), diagrams


def dataset_diagrams(ds: xr.Dataset, sample: str) -> SampleDiagrams:
    """A sample's diagrams in the study dataset (sample, N, seed, pair), at its largest N with
    diagrams."""
    birth = ds["diagram_birth"].sel(sample=sample)
    present = np.isfinite(birth.values).any(axis=tuple(range(1, birth.ndim)))
    if not present.any():
        return SampleDiagrams(str(sample), 0, (), {k: [] for k in HOMOLOGY})
    n = int(ds["N"].values[np.flatnonzero(present)[-1]])
    at = {"sample": sample, "N": n}
    seeds, diagrams = _per_seed(
        ds["diagram_birth"].sel(at).transpose("seed", "pair").values,
        ds["diagram_death"].sel(at).transpose("seed", "pair").values,
        ds["diagram_homology"].sel(at).transpose("seed", "pair").values,
        ds["seed"].values,
    )
    return SampleDiagrams(str(sample), n, seeds, diagrams)


def block_diagrams(paths: Sequence[str | os.PathLike]) -> SampleDiagrams:
    """The diagrams of one sample and N from its metric block files (one threshold batch is
    enough: every block holds its packings' diagrams), seeds in increasing order."""
    from granet.study.blocks import load_block, pad_pairs

    if not paths:
        raise ValueError("block_diagrams: no metric block files given")
    blocks = [load_block(path) for path in paths]
    keys = {(str(block.attrs["sample"]), int(block.attrs["N"])) for block in blocks}
    if len(keys) != 1:
        raise ValueError(f"block_diagrams: the blocks are of several samples or N: {sorted(keys)}")
    ((sample, n),) = keys
    if any("diagram_birth" not in block for block in blocks):
        return SampleDiagrams(sample, 0, (), {k: [] for k in HOMOLOGY})
    names = ["diagram_birth", "diagram_death", "diagram_homology"]
    stacked = xr.concat(pad_pairs([block[names] for block in blocks]), dim="seed").sortby("seed")
    birth, death, homology = (stacked[name].transpose("seed", "pair").values for name in names)
    seeds, diagrams = _per_seed(birth, death, homology, stacked["seed"].values)
    return SampleDiagrams(sample, n if seeds else 0, seeds, diagrams)


def pair_distances(
    first: SampleDiagrams, second: SampleDiagrams | None = None, workers: int = 1
) -> xr.Dataset:
    """``D_ij`` between the packings of two samples (``second`` None: of one sample with itself,
    a symmetric block with zero diagonal), for every homology dimension and metric.

    Returns
    -------
    xr.Dataset with ``diagram_pair_distance(homology, metric, seed, seed_other)`` (units of <F>)
    and attributes sample, sample_other, N, N_other and the diagrams' checksums.
    """
    other = first if second is None else second
    values = np.zeros((len(HOMOLOGY), len(METRICS), len(first.seeds), len(other.seeds)))
    for k in HOMOLOGY:
        for m, metric in enumerate(METRICS):
            if second is None:
                values[k, m] = diagram_distance_matrix(first.diagrams[k], metric, workers)
            elif first.seeds and other.seeds:
                rows = _distance_rows(first.diagrams[k], other.diagrams[k], metric, workers)
                values[k, m] = np.array(rows)
    return xr.Dataset(
        {
            "diagram_pair_distance": (
                ("homology", "metric", "seed", "seed_other"),
                values,
                {
                    "long_name": "distance between the persistence diagrams of two packings",
                    **reduced_unit_attrs("<F>"),
                },
            )
        },
        coords={
            "homology": ("homology", np.array(HOMOLOGY, dtype=np.int32)),
            "metric": ("metric", np.array(METRICS, dtype=str)),
            "seed": ("seed", np.array(first.seeds, dtype=np.int32)),
            "seed_other": ("seed_other", np.array(other.seeds, dtype=np.int32)),
        },
        attrs={
            "granet_kind": PAIR_DISTANCES_KIND,
            "sample": first.sample,
            "sample_other": other.sample,
            "N": first.n,
            "N_other": other.n,
            "diagram_checksum": first.checksum,
            "diagram_checksum_other": other.checksum,
        },
    )


def write_pair_distances(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write a :func:`pair_distances` block atomically."""
    from granet.io import write_netcdf_atomic

    return write_netcdf_atomic(ds, path)


def distances_from_pair_files(ds: xr.Dataset, paths: Sequence[str | os.PathLike]) -> xr.Dataset:
    """:func:`distances_from_pairs` on :func:`pair_distances` files."""
    from granet.io import open_checked

    return distances_from_pairs(ds, [open_checked(path, PAIR_DISTANCES_KIND) for path in paths])


def distances_from_pairs(
    ds: xr.Dataset,
    pairs: Sequence[xr.Dataset],
    n_permutations: int = N_PERMUTATIONS,
    seed: int = PERMUTATION_SEED,
) -> xr.Dataset:
    """The means and p-values of :func:`diagram_distances` from the blocks of every pair of
    samples (:func:`pair_distances`). Each block must have been made of the diagrams that ``ds``
    holds (the same N, seeds and diagrams); a pair of samples with packings on both sides and no
    block is refused."""
    if "diagram_birth" not in ds:
        return xr.Dataset()
    samples = [str(s) for s in ds["sample"].values]
    found = [dataset_diagrams(ds, sample) for sample in samples]
    starts = np.cumsum([0] + [len(d.seeds) for d in found])
    members = [np.arange(starts[a], starts[a + 1]) for a in range(len(samples))]
    blocks = {}
    for block in pairs:
        key = (str(block.attrs["sample"]), str(block.attrs["sample_other"]))
        for name, checksum_attr, n_attr, dim in (
            (key[0], "diagram_checksum", "N", "seed"),
            (key[1], "diagram_checksum_other", "N_other", "seed_other"),
        ):
            if name not in samples:
                raise ValueError(f"diagram distances of sample {name!r}, not in the dataset")
            expected = found[samples.index(name)]
            if block.attrs[checksum_attr] != expected.checksum:
                raise ValueError(
                    f"diagram distances of samples {key[0]} and {key[1]}: made of other diagrams "
                    f"of {name} than the dataset's (N = {int(block.attrs[n_attr])}, seeds "
                    f"{block[dim].values.tolist()}; the dataset: N = {expected.n}, seeds "
                    f"{list(expected.seeds)})"
                )
        blocks[key] = (
            block["diagram_pair_distance"]
            .transpose("homology", "metric", "seed", "seed_other")
            .values
        )
    size = int(starts[-1])
    matrices = np.zeros((len(HOMOLOGY), len(METRICS), size, size))
    for a, first in enumerate(samples):
        for b, second in enumerate(samples[a:], start=a):
            if not (members[a].size and members[b].size):
                continue
            if (first, second) in blocks:
                values = blocks[first, second]
            elif (second, first) in blocks:
                values = np.swapaxes(blocks[second, first], 2, 3)
            else:
                raise ValueError(f"no diagram distances between samples {first} and {second}")
            rows, cols = np.ix_(members[a], members[b])
            matrices[:, :, rows, cols] = values
            matrices[:, :, cols.T, rows.T] = np.swapaxes(values, 2, 3)
    return _summary(samples, [d.n for d in found], members, matrices, n_permutations, seed)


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
    workers : processes for the distances (the same result for any number)

    Returns
    -------
    xr.Dataset with ``diagram_distance(sample, sample_other, homology, metric)`` (mean over seed
    pairs, units of <F>), ``diagram_distance_p_value`` (same dims; NaN on the diagonal and where a
    sample has fewer than two packings), ``diagram_distance_N(sample)`` (the N compared). Empty
    when ``ds`` holds no diagram.
    """
    if "diagram_birth" not in ds:
        return xr.Dataset()
    found = [dataset_diagrams(ds, str(sample)) for sample in ds["sample"].values]
    pairs = [
        pair_distances(first, None if a == b else second, workers)
        for a, first in enumerate(found)
        for b, second in enumerate(found[a:], start=a)
    ]
    return distances_from_pairs(ds, pairs, n_permutations, seed)


def _summary(
    samples: list[str],
    sizes: list[int],
    members: list[np.ndarray],
    matrices: np.ndarray,
    n_permutations: int,
    seed: int,
) -> xr.Dataset:
    """The dataset of :func:`diagram_distances` from the matrices (homology, metric, i, j) over
    every packing and the packings of each sample."""
    shape = (len(samples), len(samples), len(HOMOLOGY), len(METRICS))
    mean = np.full(shape, np.nan)
    p_value = np.full(shape, np.nan)
    for k in HOMOLOGY:
        for m in range(len(METRICS)):
            matrix = matrices[k, m]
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
        "homology": ("homology", np.array(HOMOLOGY, dtype=np.int32), {"long_name": "dimension"}),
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
                    **reduced_unit_attrs("<F>"),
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
