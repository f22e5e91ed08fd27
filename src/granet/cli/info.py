"""``granet info``: what a file is, from the shell.

Example::

    granet info results/dataset.nc

For any netCDF file it prints the kind (the ``granet_kind`` attribute: packing, metrics, study
dataset, calibration, percolation, trade study, their point files; a file without one is said to
be a plain netCDF file), the file's format and size, granet version and git commit, dims and
coordinates, the variables (all of them with ``--variables``; by default only when there are
few), and the parameters, config and attributes it records. A packing also gets its grains,
contacts and cell; a metrics file its packing and thresholds; a study dataset the samples, sizes
and seeds it holds (the ``run`` variable and ``missing_combinations``). Nothing is loaded but the
values shown. A missing file, a directory or a file that is not netCDF is refused in one line
(exit status 2).
"""

from __future__ import annotations

import argparse
import os
from collections.abc import Iterable, Mapping
from pathlib import Path
from typing import Any

import numpy as np

#: variables listed without --variables when a file has at most this many
MAX_LISTED_VARIABLES = 30
#: values of a coordinate or an array attribute shown before the list is cut
MAX_LISTED_VALUES = 8
#: width of the labels of the summary lines
LABEL_WIDTH = 13

#: attributes of the code that wrote a file (shown as provenance, not among the attributes)
PROVENANCE_ATTRS = ("granet_version", "git_commit", "package_versions")


def _kinds() -> dict[str, tuple[str, str]]:
    """granet_kind -> (what the file is, what writes it)."""
    from granet.io import METRICS_KIND, PACKING_KIND
    from granet.study.calibration.gather import DATASET_KIND as CALIBRATION_KIND
    from granet.study.calibration.measure import CLAIMS_KIND as CALIBRATION_CLAIMS_KIND
    from granet.study.calibration.measure import POINT_KIND as CALIBRATION_POINT_KIND
    from granet.study.dataset import DATASET_KIND
    from granet.study.percolation import DATASET_KIND as PERCOLATION_KIND
    from granet.study.percolation import POINT_KIND as PERCOLATION_POINT_KIND
    from granet.study.tradeoff.gather import TRADEOFF_KIND
    from granet.study.tradeoff.measure import POINT_KIND as TRADEOFF_POINT_KIND

    return {
        PACKING_KIND: ("packing", "granet simulate or granet import"),
        METRICS_KIND: ("metrics of one packing", "granet analyze"),
        DATASET_KIND: ("study dataset", "granet gather"),
        CALIBRATION_POINT_KIND: ("calibration point", "the calibration_point rule"),
        CALIBRATION_CLAIMS_KIND: (
            "calibration claims of one setting",
            "the calibration_claims rule",
        ),
        CALIBRATION_KIND: ("calibration dataset", "the calibration_gather rule"),
        PERCOLATION_POINT_KIND: ("percolation point", "the percolation_point rule"),
        PERCOLATION_KIND: ("percolation dataset", "the percolation_gather rule"),
        TRADEOFF_POINT_KIND: ("trade-study point", "the tradeoff_point rule"),
        TRADEOFF_KIND: ("trade-study dataset", "the tradeoff_gather rule"),
    }


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "info",
        help="what a granet file is: kind, sizes, provenance, parameters",
        description="Describe a file granet wrote (packing, metrics, study dataset, calibration, "
        "percolation, trade study, point files) or any netCDF file: kind, dims, provenance, "
        "parameters or config, and for a study dataset the samples, sizes and seeds run.",
    )
    parser.add_argument("file", help="netCDF file to describe")
    parser.add_argument(
        "--variables",
        action="store_true",
        help=f"list every variable (by default only files with at most {MAX_LISTED_VARIABLES})",
    )
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    print(describe_file(args.file, all_variables=args.variables), end="")
    return 0


# --------------------------------------------------------------------------------------------------
# opening


def _refuse_unreadable(path: Path) -> None:
    """Raise GranetFileError, one line, for what cannot be a netCDF file."""
    from granet.io import GranetFileError, special_file_kind

    if path.is_dir():
        raise GranetFileError(f"{path}: is a directory, expected a file")
    if not path.exists():
        raise GranetFileError(f"{path}: no such file")
    kind = special_file_kind(path)
    if kind is not None:  # reading a FIFO or a device may block
        raise GranetFileError(f"{path}: is a {kind}, not a regular file")
    if path.stat().st_size == 0:
        raise GranetFileError(f"{path}: file is empty, not a netCDF file")


#: the first bytes of a netCDF file: classic (CDF 1, 2, 5) or netCDF-4 (HDF5)
NETCDF_SIGNATURES = (b"CDF\x01", b"CDF\x02", b"CDF\x05", b"\x89HDF\r\n\x1a\n")


def _what_else(head: bytes) -> str:
    """What a file that is not netCDF looks like, from its first bytes (as a noun phrase)."""
    text = head.lstrip().lower()
    if head.startswith(b"\x89PNG"):
        return "a PNG image"
    if head.startswith(b"%PDF"):
        return "a PDF document"
    if b"<graphml" in text:
        return "a GraphML file"
    if b"<svg" in text:
        return "an SVG image"
    if b"item: timestep" in text:
        return "a LAMMPS dump file"
    if b" atoms\n" in text and b" atom types\n" in text:
        return "a LAMMPS data file"
    try:
        head.decode("utf-8")
    except UnicodeDecodeError as exc:
        # a character cut by the end of the bytes read is still text
        if exc.start < len(head) - 3:
            return "a binary file"
    return "a text file"


def open_file(path: str | os.PathLike):
    """The dataset in ``path``, opened lazily (values are read only where shown), and its netCDF
    data model ("NETCDF4", "NETCDF3_CLASSIC", ...). Raises GranetFileError for a missing file, a
    directory, a special file, an empty file or one that is not netCDF."""
    import netCDF4
    import xarray as xr

    from granet.io import GranetFileError

    path = Path(path)
    _refuse_unreadable(path)
    with open(path, "rb") as handle:
        head = handle.read(1024)
    if not head.startswith(NETCDF_SIGNATURES):
        raise GranetFileError(
            f"{path}: not a netCDF file ({_what_else(head)}): granet info describes the netCDF "
            "files granet writes"
        )
    try:
        with netCDF4.Dataset(path) as nc:
            data_model = nc.data_model
        ds = xr.open_dataset(path, engine="netcdf4", decode_times=False)
    except Exception as exc:  # netCDF4 raises OSError/RuntimeError/ValueError variants
        problem = " ".join(str(exc).split())
        raise GranetFileError(
            f"{path}: a netCDF file that cannot be read (truncated or damaged): {problem}"
        ) from None
    return ds, data_model


# --------------------------------------------------------------------------------------------------
# formatting


def _plain(value: Any) -> Any:
    if isinstance(value, np.generic):
        return value.item()
    return value


def _element(value: Any) -> str:
    """One value of an array or a coordinate: floats to 6 significant digits."""
    value = _plain(value)
    if isinstance(value, float):
        return f"{value:.6g}"
    return format_value(value)


def format_value(value: Any) -> str:
    """An attribute value on one line: a number exactly (Python's shortest repr), an array's
    values to 6 digits, cut after :data:`MAX_LISTED_VALUES` values."""
    value = _plain(value)
    if isinstance(value, np.ndarray):
        flat = value.ravel()
        if flat.size > MAX_LISTED_VALUES:
            shown = ", ".join(_element(v) for v in flat[: MAX_LISTED_VALUES - 1])
            return f"[{shown}, …, {_element(flat[-1])}] ({flat.size} values)"
        return f"[{', '.join(_element(v) for v in flat)}]"
    if isinstance(value, bytes):
        value = value.decode("utf-8", "replace")
    if isinstance(value, str):
        return value
    return repr(value)


def format_ranges(values: Iterable[int]) -> str:
    """Integers as runs: ``0-9, 12, 14-15``."""
    values = sorted({int(v) for v in values})
    runs: list[list[int]] = []
    for v in values:
        if runs and v == runs[-1][1] + 1:
            runs[-1][1] = v
        else:
            runs.append([v, v])
    return ", ".join(f"{a}" if a == b else f"{a}-{b}" for a, b in runs) or "none"


def format_coordinate(values: np.ndarray) -> str:
    """A 1-D coordinate: every value when few, else the first and last with the count."""
    values = np.asarray(values)
    if values.size == 0:
        return "(empty)"
    if values.size <= MAX_LISTED_VALUES:
        return ", ".join(_element(v) for v in values)
    if values.dtype.kind in "OSU":
        shown = ", ".join(_element(v) for v in values[: MAX_LISTED_VALUES - 1])
        return f"{shown}, …, {_element(values[-1])} ({values.size} values)"
    return f"{_element(values[0])} to {_element(values[-1])} ({values.size} values)"


def format_size(n_bytes: int) -> str:
    for unit, scale in (("GB", 1e9), ("MB", 1e6), ("kB", 1e3)):
        if n_bytes >= scale:
            return f"{n_bytes / scale:.1f} {unit}"
    return f"{n_bytes} B"


class _Text:
    """The lines of the description."""

    def __init__(self):
        self.lines: list[str] = []

    def line(self, text: str = "") -> None:
        self.lines.append(text)

    def field(self, label: str, value: Any) -> None:
        self.lines.append(f"  {label:<{LABEL_WIDTH}}{value}")

    def section(self, title: str, attrs: Mapping[str, Any]) -> None:
        """A titled block of ``name = value`` lines; multi-line text (YAML) indented below."""
        if not attrs:
            return
        self.line(title)
        for name, value in attrs.items():
            text = format_value(value)
            if "\n" in text.strip():
                self.line(f"  {name}:")
                self.lines.extend(f"    {row}" for row in text.rstrip().splitlines())
            else:
                self.line(f"  {name} = {text}")

    def yaml_block(self, title: str, text: str) -> None:
        self.line(title)
        self.lines.extend(f"  {row}" for row in str(text).rstrip().splitlines())

    def __str__(self) -> str:
        return "\n".join(self.lines) + "\n"


def _units(attrs: Mapping[str, Any]) -> str:
    """The units of a variable as its attributes state them, the reduced unit where named."""
    note = attrs.get("reduced_units") or attrs.get("units_note")
    units = attrs.get("units")
    if note and units in (None, "1"):
        return f" [{note}]"
    if units is not None:
        return f" [{units}]" + (f" ({note})" if note else "")
    return ""


def _variable_lines(out: _Text, ds, all_variables: bool) -> None:
    names = list(ds.data_vars)
    if not names:
        out.line("variables: none")
        return
    if len(names) > MAX_LISTED_VARIABLES and not all_variables:
        out.line(f"variables: {len(names)} (granet info --variables lists them)")
        return
    out.line(f"variables ({len(names)})")
    width = max(len(name) for name in names)
    dims_text = {name: f"({', '.join(map(str, ds[name].dims))})" for name in names}
    dims_width = max(len(text) for text in dims_text.values())
    for name in names:
        attrs = ds[name].attrs
        long_name = attrs.get("long_name", "")
        text = f"  {name:<{width}}  {dims_text[name]:<{dims_width}}  {long_name}{_units(attrs)}"
        out.line(text.rstrip())


def _coordinate_lines(out: _Text, ds, skip: Iterable[str] = ()) -> None:
    coords = [name for name in ds.coords if ds[name].ndim == 1 and name not in skip]
    if not coords:
        return
    out.line("coordinates")
    width = max(len(str(name)) for name in coords)
    for name in coords:
        out.line(f"  {str(name):<{width}}  {format_coordinate(ds[name].values)}")


def _provenance(attrs: Mapping[str, Any], prefix: str = "") -> str | None:
    version = attrs.get(f"{prefix}granet_version")
    commit = attrs.get(f"{prefix}git_commit")
    if version is None and commit is None:
        return None
    parts = []
    if version is not None:
        parts.append(f"granet {format_value(version)}")
    if commit is not None:
        parts.append(f"git commit {format_value(commit)}")
    return ", ".join(parts)


# --------------------------------------------------------------------------------------------------
# the kinds


def _packing_lines(out: _Text, ds, attrs: dict) -> None:
    n_grain = ds.sizes.get("grain", 0)
    wall = np.asarray(ds["wall"].values) != 0 if "wall" in ds else np.zeros(n_grain, dtype=bool)
    out.field("grains", f"{n_grain - int(wall.sum())} bulk, {int(wall.sum())} wall")
    if "contact_i" in ds and "contact_j" in ds:
        ci = np.asarray(ds["contact_i"].values, dtype=np.int64)
        cj = np.asarray(ds["contact_j"].values, dtype=np.int64)
        inside = (ci >= 0) & (ci < n_grain) & (cj >= 0) & (cj < n_grain)
        both_bulk = inside.copy()
        both_bulk[inside] = ~wall[ci[inside]] & ~wall[cj[inside]]
        out.field("contacts", f"{ci.size}, of which {int(both_bulk.sum())} bulk–bulk")
    if "periodic_box" in ds:
        box = np.asarray(ds["periodic_box"].values, dtype=float).ravel()
        out.field("cell", f"periodic box [{box[0]:g}, {box[1]:g}) x [{box[2]:g}, {box[3]:g}) d")
    elif wall.any():
        size = ""
        if "cell_width" in attrs and "cell_height" in attrs:
            size = f", {float(attrs['cell_width']):.4g} x {float(attrs['cell_height']):.4g} d"
        out.field("cell", f"walls of grains{size}")
    else:
        out.field("cell", "no walls, no periodic box")
    for name in ("sample", "seed"):
        if name in attrs:
            out.field(name, format_value(attrs.pop(name)))


def _packing_sections(out: _Text, attrs: dict, of: str = "") -> None:
    """The DEM parameters among a packing's attributes, then the rest (the run's results); all
    of ``attrs`` is taken."""
    import dataclasses

    from granet.dem.parameters import SimulationParameters

    fields = [f.name for f in dataclasses.fields(SimulationParameters)]
    parameters = {name: attrs.pop(name) for name in fields if name in attrs}
    out.section(f"{of}parameters (granet.dem.SimulationParameters)", parameters)
    # an imported or synthetic packing records no DEM run, only what made it
    out.section(f"{of}results" if parameters else f"{of}attributes", attrs)
    attrs.clear()


def _metrics_lines(out: _Text, ds, attrs: dict) -> None:
    if "seed" in ds.dims:
        for name in ("sample", "N"):
            if name in attrs:
                out.field(name, format_value(attrs.pop(name)))
        out.field("seeds", format_ranges(ds["seed"].values))
    else:
        out.field("packing", format_value(attrs.pop("source", "not recorded")))
        for name in ("sample", "seed"):
            if f"packing_{name}" in attrs:
                out.field(name, format_value(attrs[f"packing_{name}"]))
    if "n_bulk" in attrs:
        out.field("N", f"{format_value(attrs.pop('n_bulk'))} bulk grains")
    if "n_contacts" in attrs:
        out.field("contacts", f"{format_value(attrs.pop('n_contacts'))} bulk–bulk")
    if "mean_force" in attrs:
        out.field("<F>", format_value(attrs.pop("mean_force")))
    if "f" in ds.coords:
        out.field("thresholds", f"f/<F> = {format_coordinate(ds['f'].values)}")
    packing_provenance = _provenance(attrs, "packing_")
    if packing_provenance:
        out.field("packing by", packing_provenance)
    for name in ("packing_granet_version", "packing_git_commit"):
        attrs.pop(name, None)


def _metrics_sections(out: _Text, attrs: dict) -> None:
    packing = _take_prefixed(attrs, "packing_")
    for name in ("sample", "seed"):  # shown in the summary
        packing.pop(name, None)
    _packing_sections(out, packing, of="packing ")
    out.section("analysis options", _take_prefixed(attrs, "option_"))


def _take_prefixed(attrs: dict, prefix: str) -> dict:
    """Remove from ``attrs`` and return the attributes named ``prefix...``, prefix cut."""
    taken = {
        name[len(prefix) :]: attrs.pop(name) for name in list(attrs) if name.startswith(prefix)
    }
    return taken


def _seeds_with_data(ds) -> dict[tuple[str, int], list[int]] | None:
    """(sample, N) -> the seeds with a value of a per-seed variable (mean_degree, else the first
    variable over sample, N, seed), or None when there is none."""
    candidates = [
        name for name in ds.data_vars if tuple(ds[name].dims[:3]) == ("sample", "N", "seed")
    ]
    if not candidates:
        return None
    name = "mean_degree" if "mean_degree" in candidates else candidates[0]
    var = ds[name]
    present = var.notnull()
    if var.ndim > 3:
        present = present.any(dim=list(var.dims[3:]))
    present = np.asarray(present.values)
    seeds = [int(s) for s in ds["seed"].values]
    found = {}
    for i, sample in enumerate(ds["sample"].values):
        for j, n in enumerate(ds["N"].values):
            found[(str(sample), int(n))] = [
                s for s, k in zip(seeds, present[i, j], strict=True) if k
            ]
    return found


def _study_lines(out: _Text, ds, attrs: dict) -> None:
    samples = [str(s) for s in ds["sample"].values] if "sample" in ds.coords else []
    sizes = [int(n) for n in ds["N"].values] if "N" in ds.coords else []
    out.field("samples", ", ".join(samples) or "none")
    out.field("sizes N", ", ".join(map(str, sizes)) or "none")
    if "seed" in ds.coords:
        out.field("seeds", f"{format_ranges(ds['seed'].values)} ({ds.sizes['seed']})")
    if "f" in ds.coords:
        out.field("thresholds", f"f/<F> = {format_coordinate(ds['f'].values)}")
    if "preset" in attrs:
        out.field("preset", format_value(attrs.pop("preset")))
    if "run" in ds and samples and sizes:
        run = np.asarray(ds["run"].values)
        seeds = _seeds_with_data(ds)
        out.line("run (sample: N = size, seeds with values)")
        width = max(len(s) for s in samples)
        for i, sample in enumerate(samples):
            parts = []
            for j, n in enumerate(sizes):
                if not run[i, j]:
                    continue
                text = f"N = {n}"
                if seeds is not None:
                    text += f" (seeds {format_ranges(seeds[(sample, n)])})"
                parts.append(text)
            out.line(f"  {sample:<{width}}  {'; '.join(parts) or 'not run'}")
    if "missing_combinations" in attrs:
        out.line(f"missing combinations: {format_value(attrs.pop('missing_combinations'))}")


def _study_sections(out: _Text, attrs: dict) -> None:
    out.section("analysis options", _take_prefixed(attrs, "metrics_option_"))
    if "config" in attrs:
        out.yaml_block("config (the study config, YAML)", attrs.pop("config"))
    else:
        out.line("config: none recorded (gathered without --config)")


def describe_file(path: str | os.PathLike, all_variables: bool = False) -> str:
    """The text ``granet info`` prints for the file ``path``."""
    from granet.io import METRICS_KIND, PACKING_KIND, describe_packing
    from granet.study.dataset import DATASET_KIND

    ds, data_model = open_file(path)
    with ds:
        attrs = {name: _plain(value) for name, value in ds.attrs.items()}
        kind = attrs.pop("granet_kind", None)
        kinds = _kinds()
        out = _Text()
        if kind == METRICS_KIND and "seed" in ds.dims:
            what, writer = "metric block (the metrics of several seeds)", "the metrics rule"
            out.line(f"{path}: granet {what} (granet_kind {kind}), written by {writer}")
        elif kind in kinds:
            what, writer = kinds[kind]
            out.line(f"{path}: granet {what} (granet_kind {kind}), written by {writer}")
        elif kind is not None:
            out.line(
                f"{path}: a netCDF file of granet_kind {format_value(kind)!r}, a kind this "
                "granet does not know (written by another granet version?)"
            )
        elif "no_jammed_seed" in attrs:
            out.line(
                f"{path}: the empty metric block of a calibration point at which no seed jammed"
            )
        else:
            out.line(f"{path}: a plain netCDF file, not written by granet (no granet_kind)")
        conventions = attrs.pop("Conventions", None)
        file_text = f"{data_model}, {format_size(Path(path).stat().st_size)}"
        if conventions is not None:
            file_text += f", {format_value(conventions)}"
        out.field("file", file_text)
        out.field("provenance", _provenance(attrs) or "not recorded")
        if "package_versions" in attrs:
            out.field("packages", format_value(attrs["package_versions"]))
        for name in PROVENANCE_ATTRS:
            attrs.pop(name, None)
        dims = ", ".join(f"{name} = {size}" for name, size in ds.sizes.items())
        out.field("dims", dims or "none")

        if kind == PACKING_KIND:
            # the CF descriptions granet gives a packing's variables, also where a file lacks them
            described = describe_packing(ds.copy())
            _packing_lines(out, ds, attrs)
            _variable_lines(out, described, all_variables)
            _packing_sections(out, attrs)
        elif kind == METRICS_KIND:
            _metrics_lines(out, ds, attrs)
            _coordinate_lines(out, ds, skip=("f",))
            _variable_lines(out, ds, all_variables)
            _metrics_sections(out, attrs)
        elif kind == DATASET_KIND:
            _study_lines(out, ds, attrs)
            _coordinate_lines(out, ds, skip=("sample", "N", "seed", "f", "f_milli"))
            _variable_lines(out, ds, all_variables)
            _study_sections(out, attrs)
        else:
            _coordinate_lines(out, ds)
            _variable_lines(out, ds, all_variables)
            for name in ("parameters", "config"):
                if name in attrs and "\n" in format_value(attrs[name]):
                    out.yaml_block(f"{name} (YAML)", attrs.pop(name))
        out.section("attributes", attrs)
    return str(out)
