"""Whitespace- or comma-separated numeric tables with a header, read with line numbers.

The common reader of :mod:`granet.interop.csv` and :mod:`granet.interop.lammps`: every value
must parse as a finite number, and an error names the file, the line (1-based) and the column.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from granet.io import GranetFileError


@dataclass(frozen=True)
class Table:
    """Columns of a numeric table: name -> float64 array, and the file line of every row."""

    path: str
    columns: dict[str, np.ndarray]
    line: np.ndarray

    def __len__(self) -> int:
        return int(self.line.size)

    def integers(self, name: str) -> np.ndarray:
        """Column ``name`` as int64, refusing a value that is not a whole number."""
        values = self.columns[name]
        bad = np.flatnonzero(values != np.round(values))
        if bad.size:
            k = int(bad[0])
            raise GranetFileError(
                f"{self.path}: line {self.line[k]}, column {name!r}: "
                f"{float(values[k])!r} is not an integer id"
            )
        return values.astype(np.int64)


def parse_rows(
    path: str | Path,
    header: list[str],
    lines: list[tuple[int, str]],
    delimiter: str | None,
    required: tuple[str, ...],
    optional: tuple[str, ...] = (),
) -> Table:
    """Parse ``lines`` ((line number, text) pairs) under ``header`` into a :class:`Table` of the
    ``required`` and present ``optional`` columns.

    Raises GranetFileError for a missing required column, a repeated column name, a row with the
    wrong number of fields, a value that is not a number, or NaN / Inf.
    """
    label = str(path)
    missing = [name for name in required if name not in header]
    if missing:
        raise GranetFileError(
            f"{label}: missing column(s) {', '.join(missing)} (header: {', '.join(header)})"
        )
    repeated = sorted({name for name in header if header.count(name) > 1})
    if repeated:
        raise GranetFileError(f"{label}: column(s) {', '.join(repeated)} appear twice")
    wanted = [name for name in (*required, *optional) if name in header]
    where = [header.index(name) for name in wanted]
    values = np.empty((len(lines), len(wanted)), dtype=np.float64)
    numbers = np.empty(len(lines), dtype=np.int64)
    for row, (number, text) in enumerate(lines):
        fields = [f.strip() for f in text.split(delimiter)]
        if len(fields) != len(header):
            raise GranetFileError(
                f"{label}: line {number}: {len(fields)} fields, the header has {len(header)}"
            )
        numbers[row] = number
        for column, (name, k) in enumerate(zip(wanted, where, strict=True)):
            try:
                value = float(fields[k])
            except ValueError:
                raise GranetFileError(
                    f"{label}: line {number}, column {name!r}: {fields[k]!r} is not a number"
                ) from None
            if not math.isfinite(value):
                raise GranetFileError(
                    f"{label}: line {number}, column {name!r}: {fields[k]!r} (NaN or Inf)"
                )
            values[row, column] = value
    columns = {name: values[:, column].copy() for column, name in enumerate(wanted)}
    return Table(label, columns, numbers)


def read_lines(path: str | Path) -> list[tuple[int, str]]:
    """The non-blank lines of a text file that are not ``#`` comments, with 1-based numbers."""
    path = Path(path)
    if not path.is_file():
        raise GranetFileError(f"{path}: no such file")
    try:
        text = path.read_text()
    except UnicodeDecodeError as exc:
        raise GranetFileError(f"{path}: not a text file ({exc})") from None
    return [
        (number, line)
        for number, line in enumerate(text.splitlines(), start=1)
        if line.strip() and not line.lstrip().startswith("#")
    ]


def index_of_ids(table: Table, name: str, ids: np.ndarray, id_table: Table) -> np.ndarray:
    """Row indices (in ``id_table``) of the ids in column ``name`` of ``table``; an id that is not
    in ``ids`` is refused with the line of ``table`` that names it."""
    wanted = table.integers(name)
    order = np.argsort(ids, kind="stable")
    position = np.searchsorted(ids[order], wanted)
    position = np.minimum(position, ids.size - 1)
    found = ids[order][position] == wanted if ids.size else np.zeros(wanted.size, dtype=bool)
    if not np.all(found):
        k = int(np.flatnonzero(~found)[0])
        raise GranetFileError(
            f"{table.path}: line {table.line[k]}, column {name!r}: particle id {wanted[k]} is "
            f"not in {id_table.path}"
        )
    return order[position]


def unique_ids(table: Table, name: str) -> np.ndarray:
    """Column ``name`` as int64 ids, refusing an id listed twice (both lines named)."""
    ids = table.integers(name)
    order = np.argsort(ids, kind="stable")
    same = np.flatnonzero(np.diff(ids[order]) == 0)
    if same.size:
        a, b = order[same[0]], order[same[0] + 1]
        raise GranetFileError(
            f"{table.path}: lines {table.line[a]} and {table.line[b]}: particle id {ids[a]} "
            "listed twice"
        )
    return ids


def check_pairs(table: Table, first: np.ndarray, second: np.ndarray, ids: np.ndarray) -> None:
    """Refuse a pair that joins a particle to itself or is listed twice (in either order)."""
    self_pair = np.flatnonzero(first == second)
    if self_pair.size:
        k = int(self_pair[0])
        raise GranetFileError(
            f"{table.path}: line {table.line[k]}: contact of particle {ids[first[k]]} with itself"
        )
    n = max(int(ids.size), 1)
    key = np.minimum(first, second) * n + np.maximum(first, second)
    order = np.argsort(key, kind="stable")
    same = np.flatnonzero(np.diff(key[order]) == 0)
    if same.size:
        a, b = order[same[0]], order[same[0] + 1]
        raise GranetFileError(
            f"{table.path}: lines {table.line[a]} and {table.line[b]}: the pair of particles "
            f"({ids[first[a]]}, {ids[second[a]]}) is listed twice"
        )
