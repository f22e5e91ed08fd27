"""Packings from LAMMPS dump files, and LAMMPS data files from granet packings.

Reading (LAMMPS 22 Jul 2025 formats, GRANULAR package, ``pair_style gran/hooke/history``):

* the atoms: ``dump custom`` with the columns ``id x y radius`` (others ignored; wrapped ``x y``
  or unwrapped ``xu yu``), e.g. ``dump a all custom 1 atoms.dump id x y radius``, and ``type``
  where wall atoms are flagged by their type (``wall_types``);
* the contacts: ``dump local`` of ``compute property/local patom1 patom2`` and ``compute
  pair/local force p4``, e.g. ``dump c all local 1 contacts.dump c_pa[1] c_pa[2] c_pl[1]
  c_pl[2]``. ``force`` is the signed normal force ``F_n`` of ``single()`` (k_n delta minus the
  normal dashpot), ``p4`` the magnitude of the tangential force. pair/local lists every neighbour
  pair within the pair cutoff, touching or not: pairs whose centres are not closer than
  ``r_i + r_j`` (minimum image in a periodic box) are dropped.

Atom ids (``id``, ``patom1``, ``patom2``) and, when wall types are asked for, atom types are read
as exact 64-bit integers, never through a float; the packing keeps the ids (``particle_id``).
Both files hold one or more snapshots (``ITEM: TIMESTEP``); the last one of each is read and
both must be of the same timestep. ``ITEM: BOX BOUNDS pp pp ...`` (x and y periodic) gives a
periodic packing; fixed or shrink-wrapped bounds (``ff``, ``ss``, ``fm`` ...) a packing without
box; a box periodic in only one of x, y and triclinic boxes are refused. Lengths are taken in the
LAMMPS unit, which should be the large disc diameter (``units lj`` with diameter 1).

Writing: :func:`write_lammps_data` writes a packing as an ``atom_style sphere`` data file for
``read_data``, with the packing's particle ids as atom ids when it has them. The exact input lines
are in docs/interop.md.
"""

from __future__ import annotations

import operator
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import xarray as xr

from granet.interop.tables import (
    Table,
    check_pairs,
    friction_value,
    index_of_ids,
    parse_rows,
    unique_ids,
    whitespace_rows,
)
from granet.io import (
    PARTICLE_ID,
    GranetFileError,
    packing_box,
    packing_from_arrays,
    write_text_atomic,
)
from granet.network.graph import wrap_into_box

#: default 1-based column numbers in the ``dump local`` entries of patom1, patom2, force, p4
DEFAULT_LOCAL_COLUMNS = (1, 2, 3, 4)
#: names given to the local columns read
LOCAL_NAMES = ("patom1", "patom2", "force", "p4")


@dataclass(frozen=True)
class Snapshot:
    """The last snapshot of a LAMMPS dump: its timestep, box bounds and flags, table rows."""

    timestep: int
    bounds: np.ndarray  # (3, 2) or (2, 2): lo, hi per dimension
    flags: list[str]  # e.g. ["pp", "pp", "pp"]
    header: list[str]
    rows: list[tuple[int, str]]


def read_snapshot(path: str | Path, item: str) -> Snapshot:
    """The last snapshot of a LAMMPS text dump whose table section is ``ITEM: <item> ...``
    (``ATOMS`` for ``dump custom``, ``ENTRIES`` for ``dump local``)."""
    path = Path(path)
    if path.is_dir():
        raise GranetFileError(f"{path}: is a directory, expected a LAMMPS text dump")
    if not path.is_file():
        raise GranetFileError(f"{path}: no such file")
    lines = path.read_text(errors="replace").splitlines()
    starts = [k for k, line in enumerate(lines) if line.startswith("ITEM: TIMESTEP")]
    if not starts:
        raise GranetFileError(f"{path}: no 'ITEM: TIMESTEP' line: not a LAMMPS text dump")
    start = starts[-1]
    end = len(lines)
    block = lines[start:end]

    def find(prefix: str) -> int:
        for k, line in enumerate(block):
            if line.startswith(prefix):
                return k
        raise GranetFileError(f"{path}: line {start + 1}: snapshot without '{prefix}'")

    try:
        timestep = int(block[1].split()[0])
        k_count = find("ITEM: NUMBER OF")
        count = int(block[k_count + 1].split()[0])
    except (IndexError, ValueError):
        raise GranetFileError(
            f"{path}: line {start + 2}: unreadable TIMESTEP or NUMBER OF header"
        ) from None
    k_box = find("ITEM: BOX BOUNDS")
    words = block[k_box].split()[3:]
    if any(word in ("xy", "xz", "yz") for word in words) or "abc" in words:
        raise GranetFileError(f"{path}: line {start + k_box + 1}: triclinic boxes are not read")
    flags = words
    bounds = []
    for k in range(k_box + 1, k_box + 1 + max(len(flags), 2)):
        try:
            lo, hi = (float(v) for v in block[k].split()[:2])
        except (IndexError, ValueError):
            raise GranetFileError(f"{path}: line {start + k + 1}: unreadable box bounds") from None
        bounds.append((lo, hi))
    k_table = find(f"ITEM: {item}")
    header = block[k_table].split()[2:]
    rows = [
        (start + k + 1, block[k]) for k in range(k_table + 1, k_table + 1 + count) if k < len(block)
    ]
    if len(rows) != count:
        raise GranetFileError(
            f"{path}: the last snapshot announces {count} rows and holds {len(rows)} "
            "(a truncated dump?)"
        )
    return Snapshot(timestep, np.array(bounds, dtype=np.float64), flags, header, rows)


def _box_of(snapshot: Snapshot, path) -> np.ndarray | None:
    flags = snapshot.flags[:2] if snapshot.flags else ["ff", "ff"]
    periodic = [flag == "pp" for flag in flags]
    if all(periodic):
        return np.array(
            [
                snapshot.bounds[0, 0],
                snapshot.bounds[0, 1],
                snapshot.bounds[1, 0],
                snapshot.bounds[1, 1],
            ]
        )
    if any(periodic):
        raise GranetFileError(
            f"{path}: box bounds {' '.join(snapshot.flags)}: a box periodic in only one of x, y "
            "is not supported"
        )
    return None


def read_lammps_atoms(
    path: str | Path, with_type: bool = False
) -> tuple[Table, np.ndarray | None, int]:
    """The atoms of the last snapshot of a ``dump custom`` with ``id x y radius`` (or ``xu yu``):
    (table with columns id, x, y, radius, and with ``with_type`` type when dumped; periodic box
    or None; timestep). Without ``with_type`` a type column is not read (it may hold type
    labels)."""
    snapshot = read_snapshot(path, "ATOMS")
    header = list(snapshot.header)
    if "x" not in header and "xu" in header and "yu" in header:
        header = [{"xu": "x", "yu": "y"}.get(name, name) for name in header]
    rows = whitespace_rows(snapshot.rows)
    optional = ("type",) if with_type else ()
    table = parse_rows(path, header, rows, ("id", "x", "y", "radius"), optional, ("id", "type"))
    return table, _box_of(snapshot, path), snapshot.timestep


def wall_of_types(grains: Table, wall_types, path) -> np.ndarray:
    """0/1 flags (int8) of the atoms of ``grains`` (:func:`read_lammps_atoms`) whose ``type`` is
    one of ``wall_types``.

    Raises GranetFileError when the atoms have no ``type`` column, when no atom has one of the
    types (named), or when every atom is a wall atom (no bulk grain is left).
    """
    wanted = sorted({operator.index(t) for t in wall_types})
    named = " ".join(map(str, wanted))
    plural = "s" if len(wanted) > 1 else ""
    if "type" not in grains.columns:
        raise GranetFileError(
            f"{path}: wall type{plural} {named} asked for, but the atoms dump has no 'type' "
            "column (dump the atoms with 'id type x y radius')"
        )
    types = grains.columns["type"]
    present = np.unique(types)
    listed = ", ".join(map(str, present.tolist()))
    absent = [t for t in wanted if t not in present]
    if absent:
        which = "types" if len(absent) > 1 else "type"
        these = "these types" if len(absent) > 1 else "this type"
        raise GranetFileError(
            f"{path}: wall {which} {' '.join(map(str, absent))}: no atom has {these} "
            f"(types in the dump: {listed})"
        )
    wall = np.isin(types, wanted)
    if np.all(wall):
        raise GranetFileError(
            f"{path}: wall type{plural} {named}: every atom is a wall atom, no bulk grain is left "
            f"(types in the dump: {listed})"
        )
    return wall.astype(np.int8)


def read_lammps_contacts(path: str | Path, columns=DEFAULT_LOCAL_COLUMNS) -> tuple[Table, int]:
    """The pairs of the last snapshot of a ``dump local``: columns ``columns`` (1-based: patom1,
    patom2, force and optionally p4) named ``patom1, patom2, force, p4``; (table, timestep)."""
    columns = tuple(int(c) for c in columns)
    if len(columns) not in (3, 4) or len(set(columns)) != len(columns):
        raise GranetFileError(
            f"local columns {' '.join(map(str, columns))}: expected 3 or 4 distinct column "
            "numbers (patom1 patom2 force [p4])"
        )
    snapshot = read_snapshot(path, "ENTRIES")
    width = len(snapshot.header)
    for name, column in zip(LOCAL_NAMES, columns, strict=False):
        if not 1 <= column <= width:
            raise GranetFileError(
                f"{path}: column {column} asked for {name}, the entries have {width} columns, "
                f"numbered 1 to {width} ({' '.join(snapshot.header)})"
            )
    header = [f"unused_{k}" for k in range(width)]
    for name, column in zip(LOCAL_NAMES, columns, strict=False):
        header[column - 1] = name
    required = LOCAL_NAMES[: len(columns)]
    rows = whitespace_rows(snapshot.rows)
    table = parse_rows(path, header, rows, required, (), ("patom1", "patom2"))
    return table, snapshot.timestep


def read_lammps_packing(
    atoms: str | Path,
    contacts: str | Path,
    columns=DEFAULT_LOCAL_COLUMNS,
    wall_types=(),
    friction: float | None = None,
) -> xr.Dataset:
    """A validated packing from a LAMMPS ``dump custom`` (atoms) and ``dump local`` (contacts).

    Grains in ascending atom id (ids in ``particle_id``); contacts the pairs whose
    centre distance (minimum image in a periodic box) is below r_i + r_j, with
    normal_force = ``force`` and tangential_force = ``p4`` (when read). The atoms whose ``type``
    is one of ``wall_types`` are wall grains (:func:`wall_of_types`); without ``wall_types``
    there is no wall grain. Refused with the file and line named: missing columns, unknown atom
    ids, pairs listed twice, NaN, a negative normal force of a touching pair, dumps of different
    timesteps; wall types the dump cannot give (:func:`wall_of_types`).

    ``friction`` (μ, finite and >= 0; the pair style's ``xmu``) is recorded as the packing's
    ``friction`` attribute, so that the frictional pebble game can tell sliding contacts (p4 at
    μ F_n); None records none, and a negative or non-finite value is refused (ValueError).
    """
    mu = friction_value(friction)
    wall_types = () if wall_types is None else tuple(wall_types)
    grains, box, step_atoms = read_lammps_atoms(atoms, with_type=bool(wall_types))
    pairs, step_pairs = read_lammps_contacts(contacts, columns)
    if step_atoms != step_pairs:
        raise GranetFileError(
            f"{atoms} (timestep {step_atoms}) and {contacts} (timestep {step_pairs}): the last "
            "snapshots are of different timesteps"
        )
    if not len(grains):
        raise GranetFileError(f"{atoms}: no atom")
    ids = unique_ids(grains, "id")
    wall = wall_of_types(grains, wall_types, atoms) if wall_types else None
    first = index_of_ids(pairs, "patom1", ids, grains)
    second = index_of_ids(pairs, "patom2", ids, grains)
    check_pairs(pairs, first, second, ids)
    # grains in atom id order whatever order the dump wrote them in (it follows processors and
    # spatial sorting): the packing does not depend on how LAMMPS was run
    order = np.argsort(ids, kind="stable")
    rank = np.empty_like(order)
    rank[order] = np.arange(order.size)
    ids, first, second = ids[order], rank[first], rank[second]
    position = np.column_stack([grains.columns["x"], grains.columns["y"]])[order]
    radius = grains.columns["radius"][order]
    if wall is not None:
        wall = wall[order]
    delta = position[first] - position[second]
    if box is not None:
        length = np.array([box[1] - box[0], box[3] - box[2]])
        delta = delta - length * np.round(delta / length)
    touching = np.hypot(delta[:, 0], delta[:, 1]) < radius[first] + radius[second]
    force = pairs.columns["force"]
    negative = np.flatnonzero(touching & (force < 0))
    if negative.size:
        k = int(negative[0])
        raise GranetFileError(
            f"{contacts}: line {pairs.line[k]}: touching pair with a negative (attractive) "
            f"normal force {float(force[k])!r}: not a static packing"
        )
    tangential = pairs.columns.get("p4")
    ds = packing_from_arrays(
        position,
        radius,
        first[touching],
        second[touching],
        force[touching],
        wall=wall,
        tangential_force=None if tangential is None else tangential[touching],
        box=box,
        particle_id=ids,
        attrs={
            "source_format": "lammps",
            "source_particles": Path(atoms).name,
            "source_contacts": Path(contacts).name,
            "source_timestep": step_atoms,
            "source_pairs_not_touching": int(np.count_nonzero(~touching)),
        },
    )
    if mu is not None:
        ds.attrs["friction"] = mu
    if wall is not None:
        ds.attrs["source_wall_types"] = " ".join(map(str, sorted(set(map(int, wall_types)))))
    return ds


def _num(value: float) -> str:
    return repr(float(value))


def lammps_atom_ids(packing: xr.Dataset, renumber: bool = False) -> np.ndarray:
    """The atom ids of the grains in a LAMMPS data file: the packing's ``particle_id`` when it
    has one (an imported packing keeps its ids), else (or with ``renumber``) ``i + 1`` for grain
    ``i``.

    Raises GranetFileError for a particle id below 1: LAMMPS refuses it in ``read_data``.
    """
    n_grain = packing.sizes["grain"]
    if renumber or PARTICLE_ID not in packing:
        return np.arange(1, n_grain + 1, dtype=np.int64)
    ids = np.asarray(packing[PARTICLE_ID].values, dtype=np.int64)
    below = np.flatnonzero(ids < 1)
    if below.size:
        k = int(below[0])
        raise GranetFileError(
            f"particle id {ids[k]} of grain {k} is no LAMMPS atom id (those are 1 or more; "
            f"{below.size} such grain(s)): write the atoms as 1..N instead (granet export "
            "--renumber-atoms, renumber=True)"
        )
    return ids


def lammps_data_text(
    packing: xr.Dataset, density: float = 1.0, margin: float = 2.0, renumber: bool = False
) -> str:
    """The text of an ``atom_style sphere`` LAMMPS data file of ``packing``.

    One atom per grain, in grain order, with the ids of :func:`lammps_atom_ids` (the packing's
    particle ids, else ``i + 1`` for grain ``i``), atom type 1 for bulk grains and 2 for wall
    grains, diameter 2 r, the given ``density`` (LAMMPS: mass = density 4/3 pi r^3, even in 2D;
    set masses with ``set type`` if they matter), z = 0. A periodic packing keeps its box
    (``boundary p p p``); otherwise the box encloses every disc with ``margin`` to spare
    (``boundary f f p``). z spans [-0.5, 0.5].
    """
    atom_id = lammps_atom_ids(packing, renumber)
    position = np.asarray(packing["position"].values, dtype=np.float64)
    radius = np.asarray(packing["radius"].values, dtype=np.float64)
    wall = (
        np.asarray(packing["wall"].values) != 0
        if "wall" in packing
        else np.zeros(radius.size, dtype=bool)
    )
    box = packing_box(packing)
    if box is None:
        low = (position - radius[:, None]).min(axis=0) - margin
        high = (position + radius[:, None]).max(axis=0) + margin
        box = np.array([low[0], high[0], low[1], high[1]])
    else:
        position = wrap_into_box(position, box)
    lines = [
        "granet packing (atom_style sphere)",
        "",
        f"{radius.size} atoms",
        "2 atom types",
        "",
        f"{_num(box[0])} {_num(box[1])} xlo xhi",
        f"{_num(box[2])} {_num(box[3])} ylo yhi",
        "-0.5 0.5 zlo zhi",
        "",
        "Atoms # sphere",
        "",
    ]
    for i in range(radius.size):
        lines.append(
            f"{atom_id[i]} {2 if wall[i] else 1} {_num(2.0 * radius[i])} {_num(density)} "
            f"{_num(position[i, 0])} {_num(position[i, 1])} 0.0"
        )
    return "\n".join(lines) + "\n"


def write_lammps_data(
    packing: xr.Dataset, path: str | Path, density: float = 1.0, renumber: bool = False
) -> Path:
    """Write :func:`lammps_data_text` of ``packing`` to ``path`` atomically."""
    return write_text_atomic(lammps_data_text(packing, density, renumber=renumber), path)
