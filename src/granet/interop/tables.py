"""Whitespace- or comma-separated numeric tables with a header, read with line numbers.

The common reader of :mod:`granet.interop.csv` and :mod:`granet.interop.lammps`: every value
must parse as a finite number, and an error names the file, the line (1-based) and the column.
Comma-separated lines are split by the standard :mod:`csv` module (quoted fields, as R and
pandas write headers, ``"id","x"``; :func:`csv_rows`); whitespace-separated ones at runs of
blanks (:func:`whitespace_rows`). Integer columns
(particle ids, flags) are read exactly from their text, never through a float: ids above 2^53
stay distinct, and an id outside the 64-bit range is refused instead of wrapping around.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass
from decimal import Decimal, InvalidOperation
from pathlib import Path

import numpy as np

from granet.io import GranetFileError

#: the range of an integer column (particle ids are stored as int64)
INT64_RANGE = (int(np.iinfo(np.int64).min), int(np.iinfo(np.int64).max))


@dataclass(frozen=True)
class Table:
    """Columns of a numeric table: name -> float64 array (int64 for the integer columns read by
    :func:`parse_rows`), and the file line of every row."""

    path: str
    columns: dict[str, np.ndarray]
    line: np.ndarray

    def __len__(self) -> int:
        return int(self.line.size)

    def integers(self, name: str) -> np.ndarray:
        """Column ``name`` as int64, refusing a value that is not a whole number (an integer
        column of :func:`parse_rows` is already exact and checked)."""
        values = self.columns[name]
        if values.dtype.kind == "i":
            return values
        bad = np.flatnonzero(values != np.round(values))
        if bad.size:
            k = int(bad[0])
            raise GranetFileError(
                f"{self.path}: line {self.line[k]}, column {name!r}: "
                f"{float(values[k])!r} is not an integer id"
            )
        return values.astype(np.int64)


def csv_rows(path: str | Path, lines: list[tuple[int, str]]) -> list[tuple[int, list[str]]]:
    """The fields of comma-separated ``lines`` ((line number, text) pairs), stripped, split by
    the :mod:`csv` module: quotes removed, a comma inside quotes kept in its field.

    Raises GranetFileError naming the line of a quoted field that is not closed on its line
    (the csv module would join it with the lines that follow).
    """
    texts = [text for _, text in lines]
    # an empty line after the last one: a quote left open there also runs past its line
    reader = csv.reader([*texts, ""], skipinitialspace=True, strict=False)
    rows = []
    for index, row in enumerate(reader):
        if reader.line_num != index + 1:
            raise GranetFileError(
                f"{path}: line {lines[index][0]}: a quoted field is not closed on its line"
            )
        if index < len(lines):
            rows.append((lines[index][0], [field.strip() for field in row]))
    return rows


def whitespace_rows(lines: list[tuple[int, str]]) -> list[tuple[int, list[str]]]:
    """The fields of whitespace-separated ``lines`` ((line number, text) pairs)."""
    return [(number, text.split()) for number, text in lines]


def parse_rows(
    path: str | Path,
    header: list[str],
    rows: list[tuple[int, list[str]]],
    required: tuple[str, ...],
    optional: tuple[str, ...] = (),
    integer: tuple[str, ...] = (),
) -> Table:
    """Parse ``rows`` ((line number, fields) pairs: :func:`csv_rows`, :func:`whitespace_rows`)
    under ``header`` into a :class:`Table` of the ``required`` and present ``optional`` columns.

    The columns named in ``integer`` are int64, read exactly from their text (``"7"``, ``"7.0"``
    and ``"7e0"`` are 7); the others float64.

    Raises GranetFileError for a missing required column, a repeated column name, a row with the
    wrong number of fields, a value that is not a number, NaN / Inf, or a value of an integer
    column that is not a whole number or does not fit in 64 bits.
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
    values = {
        name: np.empty(len(rows), dtype=np.int64 if name in integer else np.float64)
        for name in wanted
    }
    numbers = np.empty(len(rows), dtype=np.int64)
    for row, (number, fields) in enumerate(rows):
        if len(fields) != len(header):
            raise GranetFileError(
                f"{label}: line {number}: {len(fields)} fields, the header has {len(header)}"
            )
        numbers[row] = number
        for name, k in zip(wanted, where, strict=True):
            read = _integer_field if name in integer else _float_field
            problem = read(fields[k], values[name], row)
            if problem:
                raise GranetFileError(f"{label}: line {number}, column {name!r}: {problem}")
    return Table(label, values, numbers)


def _float_field(text: str, column: np.ndarray, row: int) -> str | None:
    """Store the number ``text`` at ``column[row]``; else what is wrong with it."""
    try:
        value = float(text)
    except ValueError:
        return f"{text!r} is not a number"
    if not math.isfinite(value):
        return f"{text!r} (NaN or Inf)"
    column[row] = value
    return None


def _integer_field(text: str, column: np.ndarray, row: int) -> str | None:
    """Store the integer written in ``text`` (what ``float`` reads, kept exact: int, else
    Decimal for ``7.0`` or ``7e0``) at ``column[row]``; else what is wrong with it."""
    try:
        value = int(text)
    except ValueError:
        try:
            number = Decimal(text)
        except InvalidOperation:
            return f"{text!r} is not a number"
        if not number.is_finite():
            return f"{text!r} (NaN or Inf)"
        if number != number.to_integral_value():
            return f"{text} is not an integer"
        # the digit count first: an exponent such as 1e999999999 is not expanded
        value = int(number) if number.adjusted() <= 18 else INT64_RANGE[1] + 1
    if not INT64_RANGE[0] <= value <= INT64_RANGE[1]:
        return f"{text} does not fit in a 64-bit integer (-2^63 to 2^63 - 1)"
    column[row] = value
    return None


def read_lines(path: str | Path) -> list[tuple[int, str]]:
    """The non-blank lines of a text file that are not ``#`` comments, with 1-based numbers.

    The text is UTF-8; a byte-order mark (as spreadsheet programs write one) is dropped.
    """
    path = Path(path)
    if path.is_dir():
        raise GranetFileError(f"{path}: is a directory, expected a table file")
    if not path.is_file():
        raise GranetFileError(f"{path}: no such file")
    try:
        text = path.read_text(encoding="utf-8-sig")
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


def friction_value(value, name: str = "friction") -> float | None:
    """The friction coefficient μ to record on an imported packing (its ``friction`` attribute,
    read by the frictional pebble game to tell sliding contacts, docs/rigidity.md).

    Parameters
    ----------
    value : μ as a number, or None (no μ recorded)
    name : the option or argument named in the error

    Returns
    -------
    float μ, or None.

    Raises
    ------
    ValueError for a value that is not a number, NaN, infinite or negative.
    """
    if value is None:
        return None
    try:
        mu = float(value)
    except (TypeError, ValueError):
        raise ValueError(
            f"{name} {value!r}: the friction coefficient μ must be a number >= 0"
        ) from None
    if not (math.isfinite(mu) and mu >= 0):
        raise ValueError(
            f"{name} {value!r}: the friction coefficient μ must be a finite number >= 0"
        )
    return mu
