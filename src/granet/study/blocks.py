"""Metric blocks: the network metrics of a few seeds of one (sample, N) over a threshold batch.

A metric job (rule ``metrics``) analyses the packings of a seed block with
:func:`granet.network.analyze_packing` and stacks them along ``seed`` (:func:`analyze_block`);
:func:`load_block` reads a block back (or a single packing's metrics file, ``granet analyze``).
"""

from __future__ import annotations

import dataclasses
import os
from collections.abc import Iterable, Sequence
from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from granet.dem.parameters import SimulationParameters
from granet.io import load_metrics, write_metrics
from granet.network import analyze_packing

__all__ = [
    "DEM_PARAMETER_ATTRS",
    "PACKING_QUANTITIES",
    "REQUIRED_PACKING_QUANTITIES",
    "analyze_block",
    "attr_equal",
    "block_from_metrics",
    "dem_parameters",
    "load_block",
    "pad_pairs",
    "write_block",
]

#: per-packing quantities of a block: name -> (metrics attribute, units, long name)
PACKING_QUANTITIES: dict[str, tuple[str, str, str]] = {
    "packing_fraction": ("packing_packing_fraction", "1", "final packing fraction of the bulk"),
    "pressure": ("packing_wall_pressure", "m g / d", "final wall pressure (2D)"),
    "mean_force": ("mean_force", "m g", "mean normal force <F> over bulk-bulk contacts"),
    "mean_overlap": ("packing_mean_overlap", "d", "mean overlap of touching pairs"),
    "kinetic_energy_per_grain": (
        "packing_kinetic_energy_per_grain",
        "m g d",
        "kinetic energy per grain at the end of the relaxation",
    ),
    "steps": ("packing_steps", "1", "time steps of the protocol"),
}


#: per-packing quantities that every block must carry (the rest are copied when present)
REQUIRED_PACKING_QUANTITIES = ("packing_fraction", "pressure", "mean_force")

#: the metrics attributes that record the DEM parameters of the packing (``packing_<field>`` of
#: ``granet.dem.SimulationParameters``); a block keeps them, so that gather can tell packings of
#: other parameters apart
DEM_PARAMETER_ATTRS = tuple(
    f"packing_{field.name}" for field in dataclasses.fields(SimulationParameters)
)


def dem_parameters(attrs: dict[str, Any]) -> dict[str, Any]:
    """The DEM parameters a metrics or block file records: field name -> plain value (str, int
    or float; bools are stored as 0/1). Empty for a packing of unknown origin (imported), and
    for a block of an earlier granet, which did not keep them."""
    found = {}
    for attr in DEM_PARAMETER_ATTRS:
        if attr in attrs:
            value = attrs[attr]
            found[attr.removeprefix("packing_")] = (
                value if isinstance(value, str) else np.asarray(value).item()
            )
    return found


def block_from_metrics(
    metrics: Sequence[xr.Dataset], seeds: Sequence[int], sample: str, n: int
) -> xr.Dataset:
    """Stack per-packing metric datasets (``granet.network.analyze_packing`` output) along ``seed``.

    The per-packing attributes listed in :data:`PACKING_QUANTITIES` (packing fraction, wall
    pressure, <F>, ...) become variables along ``seed``; those in
    :data:`REQUIRED_PACKING_QUANTITIES` must be present, and none may be infinite. Attributes
    equal in every packing (analysis options, fit ranges) are kept, and so are the DEM
    parameters (:data:`DEM_PARAMETER_ATTRS`) that every packing records; packings that record
    different DEM parameters are refused.

    Parameters
    ----------
    metrics : one dataset per packing, all with the same thresholds and distribution grids
    seeds : the seed of each packing
    sample, n : the sample and size they belong to (stored as attributes)

    Returns
    -------
    xr.Dataset with dims (seed, f, k, s, l_B, R) as present in the inputs.
    """
    if len(metrics) != len(seeds) or not metrics:
        raise ValueError("block_from_metrics: expected one metric dataset per seed (at least one)")
    parts = []
    for ds, seed in zip(metrics, seeds, strict=True):
        ds = ds.copy()
        n_bulk = ds.attrs.get("n_bulk")
        if n_bulk is not None and int(n_bulk) != int(n):
            raise ValueError(
                f"metrics of {sample} seed {seed}: n_bulk = {n_bulk}, but the block is N = {n}"
            )
        for name, (attr, units, long_name) in PACKING_QUANTITIES.items():
            if attr not in ds.attrs:
                if name in REQUIRED_PACKING_QUANTITIES:
                    raise ValueError(
                        f"metrics of {sample} N={n} seed {seed}: attribute {attr!r} missing "
                        f"(needed for {name})"
                    )
                continue
            value = np.float64(ds.attrs[attr])
            # NaN marks an undefined quantity; an infinite one is a broken input, otherwise
            # refused only when the dataset is written, as if the dataset were at fault
            if np.isinf(value):
                raise ValueError(
                    f"metrics of {sample} N={n} seed {seed}: attribute {attr!r} is {value} "
                    f"(expected a finite {name} or NaN)"
                )
            ds[name] = xr.DataArray(value, attrs={"units": units, "long_name": long_name})
        parts.append(ds.expand_dims(seed=[int(seed)]))
    _check_same_parameters(parts, seeds, f"metrics of {sample} N={n}")
    common = {
        key: value
        for key, value in parts[0].attrs.items()
        if (not key.startswith("packing_") or key in DEM_PARAMETER_ATTRS)
        and key not in ("mean_force", "n_bulk", "source", "granet_kind")
        and all(attr_equal(p.attrs.get(key), value) for p in parts[1:])
    }
    # "override": variables keep their attributes (units, long_name); dataset attrs set below
    block = xr.concat(pad_pairs(parts), dim="seed", combine_attrs="override", join="exact")
    block.attrs = common
    block.attrs.update(sample=str(sample), N=int(n))
    block = block.assign_coords(seed=block["seed"].astype(np.int32))
    for var in block.data_vars.values():
        if var.dtype.kind == "f":
            var.attrs["allow_nan"] = 1
    return block


def _check_same_parameters(parts: Sequence[xr.Dataset], seeds: Sequence[int], where: str) -> None:
    """Refuse packings of one block that record different values of a DEM parameter."""
    first = dem_parameters(parts[0].attrs)
    for part, seed in zip(parts[1:], seeds[1:], strict=True):
        for name, value in dem_parameters(part.attrs).items():
            if name in first and first[name] != value:
                raise ValueError(
                    f"{where}: seed {seeds[0]} was made with {name} = {first[name]!r}, seed "
                    f"{seed} with {name} = {value!r} (packings of other DEM parameters)"
                )


def pad_pairs(datasets: Sequence[xr.Dataset]) -> list[xr.Dataset]:
    """The datasets with their ``pair`` dim (persistence pairs) padded to the longest one.

    Packings have diagrams of different lengths; before they are stacked along ``seed`` each
    is extended to ``pair = 0 .. P-1`` (P: the most pairs of any of them) with NaN in the
    added entries (the diagram variables are float). Datasets without ``pair`` are unchanged.
    """
    sizes = [ds.sizes["pair"] for ds in datasets if "pair" in ds.dims]
    if not sizes:
        return list(datasets)
    pair = np.arange(max(sizes), dtype=np.int64)
    return [ds.reindex(pair=pair) if "pair" in ds.dims else ds for ds in datasets]


def attr_equal(a: Any, b: Any) -> bool:
    """Whether two attribute values are equal (arrays element-wise, others by ``==``)."""
    try:
        return bool(np.array_equal(np.asarray(a), np.asarray(b)))
    except (TypeError, ValueError):
        return a == b


def analyze_block(
    packing_paths: Sequence[str | os.PathLike],
    seeds: Sequence[int],
    thresholds: Iterable[float],
    sample: str,
    n: int,
) -> xr.Dataset:
    """Network metrics of several packings of one sample and size over a batch of thresholds.

    Calls ``granet.network.analyze_packing(path, thresholds)`` for each packing and stacks the
    results with :func:`block_from_metrics`.

    Parameters
    ----------
    packing_paths : packing files (``granet.io.write_packing`` format), one per seed
    seeds : their seeds
    thresholds : f/<F> values
    sample, n : sample name and number of bulk grains

    Returns
    -------
    xr.Dataset with a ``seed`` dim in front of the metric dims.
    """
    values = np.asarray(list(thresholds), dtype=np.float64)
    metrics = [analyze_packing(path, values) for path in packing_paths]
    return block_from_metrics(metrics, seeds, sample, n)


def write_block(block: xr.Dataset, path: str | os.PathLike) -> Path:
    """Write a metric block atomically (``granet.io.write_metrics``)."""
    return write_metrics(block, path)


def load_block(path: str | os.PathLike) -> xr.Dataset:
    """A metric block file, or a single packing's metrics file as a one-seed block."""
    block = load_metrics(path)
    if "seed" not in block.dims:
        # a single packing's metrics (granet analyze): sample, N and seed from its attributes
        missing = [k for k in ("packing_sample", "packing_seed", "n_bulk") if k not in block.attrs]
        if missing:
            raise ValueError(
                f"{path}: a metrics file without a seed dim needs attribute(s) {', '.join(missing)}"
            )
        try:
            return block_from_metrics(
                [block],
                [int(block.attrs["packing_seed"])],
                str(block.attrs["packing_sample"]),
                int(block.attrs["n_bulk"]),
            )
        except ValueError as exc:
            raise ValueError(f"{path}: {exc}") from exc
    for key in ("sample", "N"):
        if key not in block.attrs:
            raise ValueError(f"{path}: a metric block needs attribute {key!r}")
    if "f" not in block.dims:  # (it has a seed dim: the branch above took the others)
        raise ValueError(f"{path}: a metric block needs dims seed and f, has {dict(block.sizes)}")
    return block
