"""Packings from CSV tables (experiments, other codes): particles and contacts by particle id.

Particles: a header and rows ``id,x,y,radius[,wall]`` (columns by name, in any order; other
columns ignored); ``x, y, radius`` in units of the large disc diameter d (the radii of the
Euclidean measures are in d); ``wall`` 0/1. Contacts: ``i,j,normal_force[,tangential_force]``,
``i, j`` particle ids, each touching pair once. Forces in any unit (the metrics use f/<F>). Blank
lines and ``#`` comments are skipped. Files are UTF-8, with or without a byte-order mark; lines
are split by the :mod:`csv` module, so quoted fields (``"id","x",...`` as R and pandas write
them) are read. Ids are 64-bit integers, read exactly. The contacts are taken as given (no
geometric check: the centres of measured grains may leave small gaps between touching grains).
"""

from __future__ import annotations

from pathlib import Path
from typing import Any

import numpy as np
import xarray as xr

from granet.interop.tables import (
    check_pairs,
    csv_rows,
    friction_value,
    index_of_ids,
    parse_rows,
    read_lines,
    unique_ids,
)
from granet.io import GranetFileError, packing_from_arrays

PARTICLE_COLUMNS = ("id", "x", "y", "radius")
CONTACT_COLUMNS = ("i", "j", "normal_force")
#: columns read as exact integers (ids and the wall flag), never through a float
INTEGER_COLUMNS = ("id", "wall", "i", "j")


def read_csv_table(path: str | Path, required: tuple[str, ...], optional: tuple[str, ...] = ()):
    """A comma-separated table with a header line (see :func:`granet.interop.tables.parse_rows`);
    the columns of :data:`INTEGER_COLUMNS` are int64."""
    lines = read_lines(path)
    if not lines:
        raise GranetFileError(f"{path}: empty file, expected a header line")
    (_, header), *rows = csv_rows(path, lines)
    return parse_rows(path, header, rows, required, optional, INTEGER_COLUMNS)


def read_csv_packing(
    particles: str | Path, contacts: str | Path, box=None, friction: float | None = None
) -> xr.Dataset:
    """A validated packing dataset from a particle table and a contact table.

    Parameters
    ----------
    particles : CSV file ``id,x,y,radius[,wall]``
    contacts : CSV file ``i,j,normal_force[,tangential_force]`` (particle ids)
    box : periodic bounds (xlo, xhi, ylo, yhi) or None
    friction : the grains' friction coefficient μ (finite, >= 0), recorded as the packing's
        ``friction`` attribute so that the frictional pebble game can tell sliding contacts
        (|F_t| at μ F_n); None records none

    Returns
    -------
    xr.Dataset (see :func:`granet.io.packing_from_arrays`); grains in the order of the particle
    file, the particle ids in the variable ``particle_id``.

    Raises
    ------
    GranetFileError naming the file and the line or column: missing columns, values that are not
    numbers, NaN, repeated particle ids, unknown ids in a contact, repeated pairs, a particle in
    contact with itself, a negative normal force; then any check of the packing itself.
    ValueError for a negative or non-finite ``friction``.
    """
    mu = friction_value(friction)
    grains = read_csv_table(particles, PARTICLE_COLUMNS, ("wall",))
    pairs = read_csv_table(contacts, CONTACT_COLUMNS, ("tangential_force",))
    if not len(grains):
        raise GranetFileError(f"{particles}: no particle")
    ids = unique_ids(grains, "id")
    first = index_of_ids(pairs, "i", ids, grains)
    second = index_of_ids(pairs, "j", ids, grains)
    check_pairs(pairs, first, second, ids)
    force = pairs.columns["normal_force"]
    negative = np.flatnonzero(force < 0)
    if negative.size:
        k = int(negative[0])
        raise GranetFileError(
            f"{contacts}: line {pairs.line[k]}, column 'normal_force': negative normal force "
            f"{float(force[k])!r} (a magnitude is expected)"
        )
    wall = grains.integers("wall") if "wall" in grains.columns else None
    if wall is not None and np.any((wall != 0) & (wall != 1)):
        k = int(np.flatnonzero((wall != 0) & (wall != 1))[0])
        raise GranetFileError(
            f"{particles}: line {grains.line[k]}, column 'wall': {wall[k]} (expected 0 or 1)"
        )
    radius = grains.columns["radius"]
    if np.any(radius <= 0):
        k = int(np.flatnonzero(radius <= 0)[0])
        raise GranetFileError(
            f"{particles}: line {grains.line[k]}, column 'radius': non-positive radius"
        )
    attrs: dict[str, Any] = {
        "source_format": "csv",
        "source_particles": Path(particles).name,
        "source_contacts": Path(contacts).name,
    }
    if mu is not None:
        attrs["friction"] = mu
    return packing_from_arrays(
        np.column_stack([grains.columns["x"], grains.columns["y"]]),
        radius,
        first,
        second,
        force,
        wall=wall,
        tangential_force=pairs.columns.get("tangential_force"),
        box=box,
        particle_id=ids,
        attrs=attrs,
    )
