"""The study dataset: metric blocks gathered over (sample, N, seed, f), seed means, the file.

:func:`gather` combines block files into the dataset indexed by ``sample``, ``N``, ``seed``,
``f`` (and ``k``, ``s``, ``l_B``, ``R``), with ``<name>_mean`` and ``<name>_sem`` over seeds
beside each per-seed variable; :func:`write_dataset` writes it atomically with an explicit
encoding. Every variable and unit of the dataset is listed in ``docs/study.md``.
"""

from __future__ import annotations

import os
import platform
import warnings
from collections.abc import Iterable, Mapping, Sequence
from importlib import metadata
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from granet import __version__
from granet.dem.parameters import SimulationParameters
from granet.io import (
    SEED_COORDINATE_ATTRS,
    SEED_MEAN_CELL_METHODS,
    SEED_SEM_CELL_METHODS,
    is_reduced_unit,
    reduced_unit_attrs,
    write_netcdf_atomic,
)
from granet.provenance import git_commit
from granet.study.blocks import attr_equal, dem_parameters, load_block, pad_pairs
from granet.study.config import config_record, simulation_parameters
from granet.study.design import study_design
from granet.study.statistics import pooled_cluster_exponent, seed_mean_sem
from granet.study.topology import diagram_distances, distances_from_pair_files
from granet.thresholds import THRESHOLD_RESOLUTION

__all__ = [
    "DATASET_KIND",
    "DISTRIBUTION_DIMS",
    "dataset_encoding",
    "gather",
    "open_dataset",
    "package_versions",
    "write_dataset",
]

DATASET_KIND = "granet-study"


#: metric dims that are distributions (besides the threshold f)
DISTRIBUTION_DIMS = ("k", "s", "l", "l_B", "R", "eps", "pair")


#: |1000 f - round(1000 f)| above this is a threshold off the grid of thousandths (the tolerance
#: of granet.thresholds.threshold_to_milli, far below the 1e-3 between neighbours)
OFF_GRID_TOLERANCE = 1e-6

#: thresholds listed in full in a message; longer lists are cut with a count
LISTED_THRESHOLDS = 8


def _thresholds_text(milli: Iterable[int]) -> str:
    """Thresholds in thousandths as f/<F> values for a message: ``0.25, 0.5`` (cut when long)."""
    values = sorted(int(m) for m in milli)
    shown = ", ".join(f"{m / THRESHOLD_RESOLUTION:g}" for m in values[:LISTED_THRESHOLDS])
    if len(values) > LISTED_THRESHOLDS:
        shown += f", ... ({len(values)} in all)"
    return shown


def _refuse_repeated_files(block_paths: Sequence[str | os.PathLike]) -> None:
    """Refuse a file given twice (by the same or another name, or through a link): its seeds and
    thresholds would otherwise be reported as overlapping batches."""
    seen: dict[Any, str] = {}
    for path in block_paths:
        try:
            stat = os.stat(path)
            identity: Any = (stat.st_dev, stat.st_ino)
        except OSError:  # a missing file is reported by load_block, naming it
            identity = Path(path).resolve()
        if identity in seen:
            also = "" if seen[identity] == str(path) else f" (also as {path})"
            raise ValueError(f"gather: the metric file {seen[identity]} is given twice{also}")
        seen[identity] = str(path)


def _check_block_axes(path: str, block: xr.Dataset) -> xr.Dataset:
    """Refuse a metric file whose coordinates cannot be placed in the study: a non-finite
    coordinate, a threshold off the grid of thousandths, an f axis out of order or with a
    repeated value, a repeated seed. Returns the block sorted by seed."""
    for name, coord in block.coords.items():
        values = coord.values
        if values.dtype.kind == "f" and not np.all(np.isfinite(values)):
            bad = values[~np.isfinite(values)][0]
            raise ValueError(f"{path}: coordinate {name!r} holds {bad} (expected finite values)")
    f_values = block["f"].values.astype(np.float64)
    scaled = f_values * THRESHOLD_RESOLUTION
    off_grid = (np.abs(scaled - np.round(scaled)) > OFF_GRID_TOLERANCE) | (f_values < 0)
    if np.any(off_grid):
        listed = ", ".join(f"{v!r}" for v in f_values[off_grid][:LISTED_THRESHOLDS].tolist())
        raise ValueError(
            f"{path}: thresholds f/<F> = {listed} are off the study's grid (exact multiples of "
            "0.001 from 0); analyse the packing at thresholds on that grid"
        )
    milli = np.round(scaled).astype(np.int64)
    distinct, counts = np.unique(milli, return_counts=True)
    repeated = distinct[counts > 1]
    if repeated.size:
        raise ValueError(
            f"{path}: threshold f/<F> = {_thresholds_text(repeated)} appears more than once on "
            "its f axis"
        )
    if np.any(np.diff(milli) < 0):
        raise ValueError(
            f"{path}: its f axis is not in ascending order (f/<F> = "
            f"{', '.join(f'{v:g}' for v in f_values[:LISTED_THRESHOLDS])}"
            f"{', ...' if f_values.size > LISTED_THRESHOLDS else ''}); metric files hold their "
            "thresholds in ascending order"
        )
    seeds = [int(s) for s in block["seed"].values]
    repeated_seeds = sorted({s for s in seeds if seeds.count(s) > 1})
    if repeated_seeds:
        raise ValueError(f"{path}: seed {repeated_seeds[0]} appears more than once")
    return block.sortby("seed")


def _check_same_variables(blocks: Sequence[tuple[str, xr.Dataset]]) -> None:
    """Refuse metric files that do not all hold the same variables: a variable one file lacks
    would become NaN for its seeds, as if undefined."""
    # variable names read from netCDF are strings
    held = [(path, set(map(str, block.data_vars))) for path, block in blocks]
    every = set().union(*(names for _, names in held))
    for name in sorted(every):
        holders = [path for path, names in held if name in names]
        lacking = [path for path, names in held if name not in names]
        if not lacking:
            continue
        if len(holders) < len(lacking):
            raise ValueError(
                f"gather: {holders[0]} has variable {name!r}, which the other metric files lack "
                "(files of another granet version or analysis)"
            )
        more = f" (so do {len(lacking) - 1} more files)" if len(lacking) > 1 else ""
        raise ValueError(
            f"gather: {lacking[0]} lacks variable {name!r}, which the other metric files have{more}"
        )


def _check_dem_parameters(
    blocks: Sequence[tuple[str, xr.Dataset]], config: Mapping[str, Any] | None
) -> None:
    """Refuse metric files of packings made with other DEM parameters than the config's for
    their sample, or than another file of the same sample (a friction-0.3 packing in a study of
    friction 0.5). Files that record no DEM parameter (imported packings, older blocks) cannot be
    checked and are accepted; a parameter a file does not record is accepted where the expected
    value is the default (the file predates that knob)."""
    defaults = SimulationParameters().to_attrs()
    samples = config.get("samples") if config is not None else None
    expected_by_sample: dict[str, dict[str, Any]] = {}
    first_by_sample: dict[str, dict[str, tuple[str, Any]]] = {}
    for path, block in blocks:
        recorded = dem_parameters(block.attrs)
        if not recorded:
            continue
        sample = str(block.attrs["sample"])
        if config is not None and isinstance(samples, Mapping) and sample in samples:
            if sample not in expected_by_sample:
                expected_by_sample[sample] = simulation_parameters(config, sample).to_attrs()
            for name, value in expected_by_sample[sample].items():
                if name not in recorded:
                    if defaults.get(name) == value:
                        continue
                    raise ValueError(
                        f"gather: {path} does not record the DEM parameter {name} (the config's "
                        f"sample {sample} has {name} = {value!r})"
                    )
                if recorded[name] != value:
                    raise ValueError(
                        f"gather: {path} was made with {name} = {recorded[name]!r}, the config's "
                        f"sample {sample} has {name} = {value!r} (a packing of other DEM "
                        "parameters)"
                    )
        first = first_by_sample.setdefault(sample, {})
        for name, value in recorded.items():
            if name in first and first[name][1] != value:
                raise ValueError(
                    f"gather: sample {sample}: {first[name][0]} was made with {name} = "
                    f"{first[name][1]!r}, {path} with {name} = {value!r} (packings of other DEM "
                    "parameters)"
                )
            first.setdefault(name, (path, value))


def _check_same_axes(parts: Sequence[tuple[str, xr.Dataset]], label: str) -> None:
    """Refuse files of one (sample, N) whose distribution axes (k, s, R, ...; not seed, f or the
    padded pair) differ: they were analysed with other options."""
    first_path, first = parts[0]
    for path, block in parts[1:]:
        for dim in block.dims:
            if dim in ("pair", "seed", "f") or dim not in first.dims:
                continue
            if not np.array_equal(block[dim].values, first[dim].values):
                raise ValueError(
                    f"gather: {label}: {first_path} and {path} have different {dim} axes "
                    "(analysed with other options)"
                )


def _check_same_packings(members: Sequence[tuple[str, xr.Dataset]], label: str, seeds) -> None:
    """Refuse threshold batches of the same seeds whose per-packing values (those without an f
    dim: packing fraction, <F>, ...) differ: they are not the same packings."""
    first_path, first = members[0]
    for path, block in members[1:]:
        for name, var in block.data_vars.items():
            if "f" in var.dims or name not in first.data_vars:
                continue
            if not var.equals(first[name]):
                raise ValueError(
                    f"gather: {label}: {first_path} and {path} hold seeds {list(seeds)} with "
                    f"different {name} (not the same packings)"
                )


def _combine_group(parts: list[tuple[str, xr.Dataset]], label: str) -> xr.Dataset:
    """Blocks of one (sample, N): concatenate threshold batches along f, then seed blocks."""
    _check_same_axes(parts, label)
    by_seeds: dict[tuple[int, ...], list[tuple[str, xr.Dataset]]] = {}
    for path, block in parts:
        by_seeds.setdefault(tuple(int(s) for s in block["seed"].values), []).append((path, block))
    holder: dict[int, tuple[tuple[int, ...], str]] = {}
    for seeds, members in by_seeds.items():
        for seed in seeds:
            if seed in holder and holder[seed][0] != seeds:
                raise ValueError(
                    f"gather: {label}: seed {seed} is in two seed blocks, {holder[seed][1]} "
                    f"(seeds {list(holder[seed][0])}) and {members[0][0]} (seeds {list(seeds)})"
                )
            holder.setdefault(seed, (seeds, members[0][0]))
    seed_parts = []
    f_grids: dict[tuple[int, ...], tuple[tuple[int, ...], str]] = {}
    for seeds, members in sorted(by_seeds.items()):
        _check_same_packings(members, label, seeds)
        held: dict[int, str] = {}
        for path, block in members:
            for milli in np.round(block["f"].values * THRESHOLD_RESOLUTION).astype(np.int64):
                if int(milli) in held:
                    raise ValueError(
                        f"gather: {label}: {held[int(milli)]} and {path} both hold seeds "
                        f"{list(seeds)} at f/<F> = {int(milli) / THRESHOLD_RESOLUTION:g} (the "
                        "same thresholds in two files)"
                    )
                held[int(milli)] = path
        joined = xr.concat(
            [block for _, block in members],
            dim="f",
            data_vars="minimal",
            coords="minimal",
            compat="equals",
            join="exact",
            combine_attrs="drop_conflicts",
        ).sortby("f")  # batches may interleave (analyse outputs at any thresholds)
        grid = tuple(sorted(held))
        if f_grids and grid not in f_grids:
            other, (other_seeds, other_path) = next(iter(f_grids.items()))
            only = sorted(set(grid) ^ set(other))
            raise ValueError(
                f"gather: {label}: seeds {list(other_seeds)} ({other_path}) and seeds "
                f"{list(seeds)} ({members[0][0]}) were analysed at different thresholds (f/<F> = "
                f"{_thresholds_text(only)} in one only)"
            )
        f_grids.setdefault(grid, (seeds, members[0][0]))
        seed_parts.append(joined)
    group = xr.concat(
        pad_pairs(seed_parts),
        dim="seed",
        join="exact",
        combine_attrs="drop_conflicts",
        data_vars="all",
    )
    if np.any(np.diff(group["seed"].values) <= 0):
        group = group.sortby("seed")
    return group


def _largest_nonzero_size(groups: Iterable[xr.Dataset]) -> int:
    largest = 1
    for group in groups:
        if "cluster_size_distribution" in group and "s" in group.dims:
            counts = group["cluster_size_distribution"].fillna(0).values
            axis = group["cluster_size_distribution"].dims.index("s")
            other = tuple(a for a in range(counts.ndim) if a != axis)
            nonzero = np.flatnonzero(np.any(counts != 0, axis=other))
            if nonzero.size:
                largest = max(largest, int(group["s"].values[nonzero[-1]]))
    return largest


def gather(
    block_paths: Sequence[str | os.PathLike],
    config: Mapping[str, Any] | None = None,
    workers: int = 1,
    distance_paths: Sequence[str | os.PathLike] | None = None,
) -> xr.Dataset:
    """Combine metric block files into the study dataset.

    Parameters
    ----------
    block_paths : files written by :func:`write_block` (one sample and N, some seeds, some
        thresholds)
    config : the study config; stored as a YAML attribute, and its design (samples, sizes, seeds,
        thresholds) must match the blocks exactly. Without it the design is taken from the blocks.
    workers : processes for the persistence-diagram distances (the same result for any number)
    distance_paths : the diagram distances of every pair of samples, made from these blocks
        (:func:`granet.study.topology.pair_distances` files, the workflow's own jobs); without
        them they are computed here

    Returns
    -------
    xr.Dataset with coordinates sample, N, seed, f (f/<F>), f_milli (f in exact thousandths)
    and the distribution coordinates k, s, l, l_B, R, eps; every per-seed variable
    ``x(sample, N, seed, ...)`` with ``x_mean`` and ``x_sem`` over seeds beside it;
    ``run(sample, N)`` = 1 where the study runs that combination (NaN elsewhere, listed in the
    attribute ``missing_combinations``); the pooled MLE of the cluster exponent over
    (sample, N, f) (:func:`granet.study.statistics.pooled_cluster_exponent`); the distances
    between the samples' persistence diagrams and their permutation-test p-values
    (:func:`granet.study.topology.diagram_distances`). ``s`` is cut at
    the largest cluster size with a nonzero count anywhere (n(s) = 0 beyond).
    """
    if not block_paths:
        raise ValueError("gather: no metric block files given")
    groups = _load_groups(block_paths, config)
    samples, sizes, seeds, f_milli = _study_axes(groups, config)
    s_max = _largest_nonzero_size(groups.values())
    f_values = f_milli / THRESHOLD_RESOLUTION
    cube_parts = _cube_parts(groups, samples, f_values, s_max)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore", FutureWarning)
        cube = xr.merge(cube_parts, join="outer", compat="no_conflicts", combine_attrs="override")
    cube = cube.reindex(sample=samples, N=sizes)
    # keep the metric variables' attributes (units, long_name) from the first block
    ordered = _with_seed_statistics(cube, cube_parts[0])
    run = np.zeros((len(samples), len(sizes)), dtype=np.int8)
    for sample, n in groups:
        run[samples.index(sample), sizes.index(n)] = 1
    ordered["run"] = xr.DataArray(
        run,
        dims=("sample", "N"),
        attrs={"long_name": "1 where the study runs this sample at this N, else 0", "units": "1"},
    )
    ordered = ordered.assign_coords(
        sample=np.array(samples, dtype=str),
        N=np.array(sizes, dtype=np.int32),
        seed=np.array(seeds, dtype=np.int32),
        f=f_values.astype(np.float64),
        f_milli=("f", f_milli.astype(np.int32)),
    )
    for dim in DISTRIBUTION_DIMS:
        if dim in cube.coords:
            values = cube[dim].values
            dtype = np.int32 if dim in ("k", "s") else values.dtype
            ordered = ordered.assign_coords({dim: values.astype(dtype)})
    if "cluster_size_distribution" in ordered:
        # the pooled estimate needs every seed at once: it is made here, not per block
        ordered = ordered.merge(pooled_cluster_exponent(ordered))
    # empty without persistence diagrams
    if distance_paths is None:
        ordered = ordered.merge(diagram_distances(ordered, workers=workers))
    else:
        ordered = ordered.merge(distances_from_pair_files(ordered, distance_paths))
    _coordinate_attrs(ordered)
    missing = [(s, n) for s in samples for n in sizes if (s, n) not in groups]
    ordered.attrs = _dataset_attrs(missing, s_max)
    common = _common_attrs(cube_parts)
    ordered.attrs.update({f"metrics_{k}": v for k, v in common.items()})
    if config is not None:
        ordered.attrs["config"] = config_record(config)
        ordered.attrs["preset"] = str(config.get("preset", "paper"))
    _refuse_overflow(ordered)
    return ordered


def _refuse_overflow(ds: xr.Dataset) -> None:
    """Refuse a dataset with an infinite value: the inputs are finite (checked on reading), so it
    is a seed mean or error that overflows float64. Named here, after the inputs, rather than by
    the writer as if the output were at fault."""
    for name, var in ds.data_vars.items():
        if var.dtype.kind == "f" and np.isinf(var.values).any():
            base = next((str(b) for b in ds.data_vars if name in (f"{b}_mean", f"{b}_sem")), name)
            magnitude = np.abs(ds[base].values)
            at = np.unravel_index(int(np.nanargmax(magnitude)), magnitude.shape)
            where = " ".join(
                f"{'' if dim == 'sample' else f'{dim}='}{ds[dim].values[i]}"
                for dim, i in zip(ds[base].dims, at, strict=True)
                if dim in ("sample", "N", "seed")
            )
            raise ValueError(
                f"gather: {name} overflows float64: the metric files hold {base} values up to "
                f"{float(magnitude[at]):.3g} (at {where})"
            )


def _load_groups(
    block_paths: Sequence[str | os.PathLike], config: Mapping[str, Any] | None
) -> dict[tuple[str, int], xr.Dataset]:
    """The block files, each checked (:func:`_check_block_axes`, the same variables in all, the
    DEM parameters of their packings), combined per (sample, N)."""
    _refuse_repeated_files(block_paths)
    blocks = [(str(path), _check_block_axes(str(path), load_block(path))) for path in block_paths]
    _check_same_variables(blocks)
    _check_dem_parameters(blocks, config)
    groups_in: dict[tuple[str, int], list[tuple[str, xr.Dataset]]] = {}
    for path, block in blocks:
        key = (str(block.attrs["sample"]), int(block.attrs["N"]))
        groups_in.setdefault(key, []).append((path, block))
    return {key: _combine_group(parts, f"{key[0]} N={key[1]}") for key, parts in groups_in.items()}


def _study_axes(
    groups: Mapping[tuple[str, int], xr.Dataset], config: Mapping[str, Any] | None
) -> tuple[list[str], list[int], list[int], np.ndarray]:
    """(samples, sizes, seeds, thresholds in thousandths) of the dataset: the config's design,
    checked against the blocks, or (without a config) what the blocks hold."""
    design = study_design(config, check_parameters=False) if config is not None else None
    if design is not None:
        expected = {(s, n) for s in design.samples for n in design.sizes[s]}
        if set(groups) != expected:
            missing = sorted(expected - set(groups))
            extra = sorted(set(groups) - expected)
            raise ValueError(
                f"gather: blocks do not match the config (missing {missing}, unexpected {extra})"
            )
        samples = list(design.samples)
        sizes = list(design.all_sizes)
        seeds = list(design.seeds)
        f_milli = np.array(design.thresholds_milli, dtype=np.int64)
    else:
        samples = list(dict.fromkeys(s for s, _ in sorted(groups)))
        sizes = sorted({n for _, n in groups})
        seeds = sorted({int(s) for g in groups.values() for s in g["seed"].values})
        f_milli = np.array(
            sorted(
                {
                    int(v)
                    for g in groups.values()
                    for v in np.round(g["f"].values * THRESHOLD_RESOLUTION)
                }
            ),
            dtype=np.int64,
        )
    for (sample, n), group in groups.items():
        group_seeds = [int(s) for s in group["seed"].values]
        group_f = np.round(group["f"].values * THRESHOLD_RESOLUTION).astype(np.int64)
        if group_seeds != seeds:
            raise ValueError(
                f"gather: {sample} N={n} has seeds {group_seeds}, the study has {seeds}"
            )
        if not np.array_equal(group_f, f_milli):
            grid = "the config's threshold grid" if design is not None else "the other files' grid"
            extra_f = sorted(set(group_f.tolist()) - set(f_milli.tolist()))
            missing_f = sorted(set(f_milli.tolist()) - set(group_f.tolist()))
            found = [f"f/<F> = {_thresholds_text(extra_f)} not in it"] if extra_f else []
            found += [f"f/<F> = {_thresholds_text(missing_f)} of it missing"] if missing_f else []
            raise ValueError(
                f"gather: {sample} N={n} was analysed at other thresholds than {grid} "
                f"({'; '.join(found)})"
            )
    return samples, sizes, seeds, f_milli


def _cube_parts(
    groups: Mapping[tuple[str, int], xr.Dataset],
    samples: list[str],
    f_values: np.ndarray,
    s_max: int,
) -> list[xr.Dataset]:
    """Each group on the common f grid and s axis, as float64, with sample and N dims."""
    cube_parts = []
    for (sample, n), group in sorted(
        groups.items(), key=lambda kv: (samples.index(kv[0][0]), kv[0][1])
    ):
        group = group.assign_coords(f=f_values)
        if "s" in group.dims:
            group = group.reindex(s=np.arange(1, s_max + 1), fill_value=0.0)
        # float64 everywhere so that absent combinations can be NaN (counts included)
        group = group.map(
            lambda v: v.astype(np.float64) if v.dtype.kind in "iufb" else v, keep_attrs=True
        )
        cube_parts.append(group.expand_dims(sample=[sample], N=[n]))
    return cube_parts


def _with_seed_statistics(cube: xr.Dataset, reference: xr.Dataset) -> xr.Dataset:
    """Every variable per seed, with ``<name>_mean`` and ``<name>_sem`` over seeds beside it
    (:func:`granet.study.statistics.seed_mean_sem`; the persistence pairs, dim ``pair``, per seed
    only); attributes from ``reference``."""
    ordered = xr.Dataset()
    for name in reference.data_vars:
        per_seed = cube[name].transpose("sample", "N", "seed", ...).astype(np.float64)
        per_seed.attrs = {k: v for k, v in reference[name].attrs.items() if k != "allow_nan"}
        per_seed.attrs["allow_nan"] = 1
        mean, sem = seed_mean_sem(per_seed)
        long_name = per_seed.attrs.get("long_name", name)
        ordered[name] = per_seed
        if "pair" in per_seed.dims:
            continue  # a persistence pair index matches nothing across seeds: no seed mean
        ordered[f"{name}_mean"] = mean.assign_attrs(
            {
                **per_seed.attrs,
                "long_name": f"{long_name}, seed mean",
                "cell_methods": SEED_MEAN_CELL_METHODS,
                "ancillary_variables": f"{name}_sem",
            }
        )
        ordered[f"{name}_sem"] = sem.assign_attrs(
            {
                **per_seed.attrs,
                "long_name": f"{long_name}, standard error of the seed mean (SD/sqrt(n))",
                "cell_methods": SEED_SEM_CELL_METHODS,
            }
        )
    return ordered


def _dataset_attrs(missing: list[tuple[str, int]], s_max: int) -> dict[str, Any]:
    """The dataset's global attributes: title, reference, Conventions, layout, provenance."""
    from granet.io import CONVENTIONS

    return {
        "Conventions": CONVENTIONS,
        "title": "Contact networks of 2D granular packings: study dataset",
        "reference": "R. Arévalo, I. Zuriguel, D. Maza, Topological properties of the contact "
        "network of granular packings (2007)",
        # the layout; "Conventions" alone names the CF version (attribute names are
        # case-sensitive, and two spellings read as one to a person)
        "comment": "x(sample, N, seed, ...) per seed; x_mean and x_sem over seeds; NaN where "
        "undefined or not run",
        "missing_combinations": ", ".join(f"{s}/N={n}" for s, n in missing) or "none",
        "granet_version": __version__,
        "git_commit": git_commit(),
        "package_versions": package_versions(),
        "max_cluster_size_stored": int(s_max),
    }


def _common_attrs(parts: Sequence[xr.Dataset]) -> dict[str, Any]:
    first = parts[0].attrs
    return {
        k: v
        for k, v in first.items()
        if k not in ("sample", "N", "granet_kind")
        # the DEM parameters differ between samples; the config attribute records them
        and not k.startswith("packing_")
        and all(attr_equal(p.attrs.get(k), v) for p in parts[1:])
    }


def _coordinate_attrs(ds: xr.Dataset) -> None:
    """CF attributes, set in place: short ``long_name`` (a plot's axis label) and a longer
    ``description`` of every coordinate, no units on the index coordinates (sample, seed; the
    seed with CF standard name ``realization``, the axis of the seed means' cell_methods);
    granet's reduced units (d, <F>, m g d, edges, ...; not UDUNITS units) as ``units = "1"``
    with the reduced unit in ``units_note``, on coordinates and variables alike
    (:func:`granet.io.reduced_unit_attrs`); ``flag_values`` and ``flag_meanings`` on ``run``.
    Values are untouched."""
    coordinates = {
        "sample": ("sample", "sample name (see config samples)", None),
        "N": ("bulk grains N", "number of bulk grains", "1"),
        "seed": ("seed", "simulation seed", None),
        "f": ("f/<F>", "force threshold: contacts with normal force > f <F> are edges", "<F>"),
        # a plain integer 1000 f/<F>: no scale_factor (xarray would decode it into floats)
        "f_milli": ("1000 f/<F>", "force threshold 1000 f/<F>: f in exact thousandths of <F>", "1"),
        "k": ("degree k", "degree (contacts per node)", "1"),
        "s": ("cluster size s", "cluster size (nodes)", "1"),
        "l": (
            "chemical distance l",
            "geodesic distance of the cluster-growing mass profile",
            "edges",
        ),  # fmt: skip
        "l_B": ("box size l_B", "box size of the box covering (chemical distance)", "edges"),
        "R": ("radius R", "radius of the mass-dimension circles", "d"),
        "eps": ("grid box side", "side of the Euclidean grid boxes", "d"),
        "pair": ("pair", "persistence pair index (NaN-padded to the longest diagram)", None),
    }
    for name, (long_name, description, unit) in coordinates.items():
        if name in ds.coords:
            attrs = {
                k: v
                for k, v in ds[name].attrs.items()
                if k not in ("units", "units_note", "description")
            }
            attrs.update(long_name=long_name, description=description)
            attrs.update(reduced_unit_attrs(unit))
            if name == "seed":
                attrs.update(SEED_COORDINATE_ATTRS)
            ds[name].attrs = attrs
            # coordinates are never missing: no _FillValue
            ds[name].encoding["_FillValue"] = None
    for var in ds.data_vars.values():
        if is_reduced_unit(var.attrs.get("units")):
            var.attrs.update(reduced_unit_attrs(var.attrs["units"]))
    if "run" in ds:
        ds["run"].attrs = {
            "long_name": "combination run",
            "description": "1 where the study runs this sample at this N, else 0",
            "flag_values": np.array([0, 1], dtype=np.int8),
            "flag_meanings": "not_run run",
        }


def package_versions() -> str:
    """Versions of the packages that shape the results, as ``name=version`` joined by ``; ``."""
    names = ("numpy", "numba", "networkx", "xarray", "netCDF4", "matplotlib", "snakemake", "scipy",
             "gudhi")  # fmt: skip
    found = []
    for name in names:
        try:
            found.append(f"{name}={metadata.version(name)}")
        except metadata.PackageNotFoundError:
            continue
    found.append(f"python={platform.python_version()}")
    return "; ".join(found)


def dataset_encoding(ds: xr.Dataset) -> dict[str, dict[str, Any]]:
    """The explicit netCDF encoding of every variable and coordinate of the study dataset.

    Floats: float64 with NaN as _FillValue; integers: their own dtype (int32, int8) and no fill
    value (they are never missing); coordinates: no fill value. Data variables are compressed with
    zlib level 4 and shuffle.
    """
    encoding: dict[str, dict[str, Any]] = {}
    for name, var in ds.variables.items():
        kind = var.dtype.kind
        if kind not in "iuf":
            continue
        entry: dict[str, Any] = {"dtype": var.dtype.name}
        entry["_FillValue"] = np.nan if kind == "f" and name in ds.data_vars else None
        if name in ds.data_vars and var.ndim > 0:
            entry.update(zlib=True, complevel=4, shuffle=True)
        encoding[str(name)] = entry
    return encoding


def write_dataset(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write the study dataset atomically (``granet.io.write_netcdf_atomic``), kind
    ``granet-study``, with the explicit encoding of :func:`dataset_encoding`."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = DATASET_KIND
    for name, entry in dataset_encoding(ds).items():
        ds[name].encoding = dict(entry)
    # compress=False: the encoding set on the variables (compression included) is used as is
    return write_netcdf_atomic(ds, path, compress=False)


def open_dataset(path: str | os.PathLike) -> xr.Dataset:
    """Read a study dataset fully into memory (the file is closed on return)."""
    with xr.open_dataset(path) as ds:
        return ds.load()
