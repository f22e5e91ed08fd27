"""Files of the study: packings and metrics as netCDF, written atomically, read with validation.

A *packing file* holds one jammed packing (written by ``granet simulate``):

========================  ==================  =====================================================
variable                  dims                meaning
========================  ==================  =====================================================
``position``              (grain, xy)         disc centres [d]
``velocity``              (grain, xy)         translational velocity [d/tau]
``omega``                 (grain,)            angular velocity [1/tau]
``radius``                (grain,)            disc radius [d]
``mass``                  (grain,)            disc mass [m]
``wall``                  (grain,)            1 for wall grains, 0 for bulk grains
``contact_i``             (contact,)          index of the first grain of a touching pair
``contact_j``             (contact,)          index of the second grain (``contact_i < contact_j``)
``normal_force``          (contact,)          magnitude of the normal force [m g]
``tangential_force``      (contact,)          signed tangential force [m g]
``overlap``               (contact,)          r_i + r_j - |x_i - x_j| [d], > 0 for touching pairs
``particle_id``           (grain,)            id of the grain in its source (imported packings)
========================  ==================  =====================================================

Only ``position``, ``radius``, ``contact_i``, ``contact_j`` and ``normal_force`` are required
(:data:`REQUIRED_PACKING_VARIABLES`): a packing from another code or an experiment
(:func:`packing_from_arrays`, ``granet import``) may lack the others. A missing ``wall`` means no
wall grain; without ``overlap`` the contact list is taken as given, but a listed pair must touch
to within a tolerance (:data:`GAP_TOLERANCE_RADII`; the geometric overlap is
:func:`contact_overlap`); a missing ``tangential_force`` reads as NaN. An optional
``periodic_box`` (bound,) = (xlo, xhi, ylo, yhi) marks a cell periodic in x and y: every distance
is then the minimum-image distance (:func:`minimum_image`), and a contact across the boundary is a
contact like any other. An optional ``particle_id`` (:data:`PARTICLE_ID`, int64, unique) keeps the
ids an imported packing's grains had in their source (LAMMPS atom ids, the ``id`` of a CSV table);
the exports carry them (GraphML node attributes, LAMMPS data file atom ids).

The dims ``grain``, ``contact`` and ``xy`` (and ``bound`` of a periodic box) have coordinate
variables: the indices 0..n-1 that ``contact_i``/``contact_j`` refer to, 0..m-1, the labels
``"x"``, ``"y"`` (and ``"xlo" "xhi" "ylo" "yhi"``); :func:`write_packing` sets them.

Global attributes hold every parameter of the run, the seed, the granet version, the git commit, the
final packing fraction, wall pressure, kinetic energy per grain, step count and wall-clock seconds.

Units: the convention of every granet file
------------------------------------------
Every file follows CF (:data:`CONVENTIONS`, the one ``Conventions`` global attribute) with units
that UDUNITS-2 reads as meant. granet computes in reduced units: lengths in d (the large disc
diameter), masses in m (the large disc mass), times in tau = sqrt(d/g), forces in m g, pressures
(force per unit length in 2D) in m g/d, energies in m g d, and the forces of the contact network
relative to <F> (the mean normal force of the packing's bulk-bulk contacts). These symbols are no
UDUNITS units (UDUNITS reads ``d`` as a day, ``m g d`` as metre gram day, and cannot parse
``<F>``), so a quantity in reduced units is stored as the dimensionless number it is in that
scale: ``units = "1"`` and the scale named in ``units_note`` (``"m g / d (pressure: ...)"``;
``granet info`` prints it). Pure numbers (fractions, exponents, p-values) are ``"1"``; counts
are ``"1"`` too, those in edges or nodes with what they count in ``units_note``. Timings are
seconds, ``"s"``. Indices, labels and flags (``flag_values``/``flag_meanings``) carry no units.
A threshold in thousandths, ``f_milli`` = 1000 f/<F>, is a plain integer with ``units = "1"``
(never a ``scale_factor``, which readers would decode into floats).

Seed statistics: ``x_mean`` has ``cell_methods = "realization: mean"``
(:data:`SEED_MEAN_CELL_METHODS`; ``realization`` is the CF standard name the ``seed`` coordinate
carries) and ``ancillary_variables = "x_sem"``; ``x_sem``, the standard error of the seed mean
SD/sqrt(n), has a long_name that says so and :data:`SEED_SEM_CELL_METHODS`; a seed-to-seed SD
has :data:`SEED_SD_CELL_METHODS`.

:data:`REDUCED_UNITS` lists the reduced units, :func:`reduced_unit_attrs` turns one into these
attributes, and :func:`cf_unit_attrs` does so for every variable of a dataset;
:func:`write_netcdf_atomic` applies it to every file it writes, so a table of the code may name a
quantity's reduced unit (``"m g / d"``, ``"<F>"``) and the file still states it this way.

Every writer here goes through :func:`write_netcdf_atomic`: the file is written under a temporary
name in the destination directory and renamed into place, so a killed run never leaves a file that
looks complete and an existing file is never half-overwritten.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import socket
import stat
import tempfile
import time
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import xarray as xr

# minimum_image and git_commit live in granet.dem.geometry and granet.provenance; granet.io
# offers them to its users as before
from granet.dem.geometry import minimum_image as minimum_image
from granet.dem.geometry import pair_distance
from granet.provenance import git_commit as git_commit

PACKING_KIND = "granet-packing"
METRICS_KIND = "granet-metrics"

#: variable name -> dims of a valid packing file
PACKING_VARIABLES: dict[str, tuple[str, ...]] = {
    "position": ("grain", "xy"),
    "velocity": ("grain", "xy"),
    "omega": ("grain",),
    "radius": ("grain",),
    "mass": ("grain",),
    "wall": ("grain",),
    "contact_i": ("contact",),
    "contact_j": ("contact",),
    "normal_force": ("contact",),
    "tangential_force": ("contact",),
    "overlap": ("contact",),
}


#: the variables every packing needs; the network analysis reads only these (and ``wall``,
#: ``periodic_box`` when present)
REQUIRED_PACKING_VARIABLES = ("position", "radius", "contact_i", "contact_j", "normal_force")

#: dims of the optional periodic box variable: (xlo, xhi, ylo, yhi)
PERIODIC_BOX_DIMS = ("bound",)

#: the optional (grain,) variable of the ids the grains had in their source (int64, unique);
#: not in PACKING_VARIABLES, which lists what a granet simulation writes
PARTICLE_ID = "particle_id"


#: the CF conventions version the files follow (units: the module docstring)
CONVENTIONS = "CF-1.10"

#: granet's reduced units -> the scale a quantity in them names in ``units_note`` (its ``units``
#: are "1"): lengths in d, masses in m, times in tau = sqrt(d / g), forces in m g, pressures in
#: m g / d, energies in m g d, network forces relative to <F>; and the counts in edges and nodes.
#: Spaces around "/" do not matter ("m g/d" is "m g / d").
REDUCED_UNITS = {
    "d": "d (large disc diameter)",
    "tau": "tau = sqrt(d/g) (time)",
    "d/tau": "d/tau (tau = sqrt(d/g))",
    "1/tau": "1/tau (tau = sqrt(d/g))",
    "m": "m (large disc mass)",
    "m g": "m g (weight of a large disc)",
    "m g / d": "m g / d (pressure: force per unit length in 2D)",
    "m g d": "m g d (energy: weight of a large disc times d)",
    "<F>": "<F> (mean normal force of the packing's bulk-bulk contacts)",
    "edges": "edges (geodesic distance, in contacts)",
    "nodes": "nodes (number of grains)",
}

#: ``cell_methods`` of a mean over the seeds (CF standard name of the seed axis: realization)
SEED_MEAN_CELL_METHODS = "realization: mean"
#: ``cell_methods`` of a seed-to-seed standard deviation (ddof 1)
SEED_SD_CELL_METHODS = "realization: standard_deviation"
#: ``cell_methods`` of the standard error of a seed mean, SD/sqrt(n). CF has no standard-error
#: method: the reduction over the seeds is the standard deviation, and the division by sqrt(n)
#: is said in the comment CF allows after it. "mean" would tell a reader the values are means.
SEED_SEM_CELL_METHODS = (
    "realization: standard_deviation (comment: ddof 1, divided by sqrt(n) with n the seeds "
    "with a value: the standard error of the seed mean)"
)
#: attributes of a seed coordinate
SEED_COORDINATE_ATTRS = {"standard_name": "realization"}


def _unit_key(unit: str) -> str:
    return re.sub(r"\s*/\s*", "/", " ".join(unit.split()))


_REDUCED_UNIT_NOTES = {_unit_key(unit): note for unit, note in REDUCED_UNITS.items()}


def is_reduced_unit(unit: object) -> bool:
    """Whether ``unit`` names one of :data:`REDUCED_UNITS` (spaces around "/" aside)."""
    return isinstance(unit, str) and _unit_key(unit) in _REDUCED_UNIT_NOTES


#: variable -> (long_name, reduced unit or None for a pure number / flag) of a packing file
PACKING_DESCRIPTIONS: dict[str, tuple[str, str | None]] = {
    "position": ("disc centre", "d"),
    "velocity": ("disc velocity", "d/tau"),
    "omega": ("angular velocity", "1/tau"),
    "radius": ("disc radius", "d"),
    "mass": ("disc mass", "m"),
    "wall": ("wall grain flag", None),
    "contact_i": ("first grain of a contact", None),
    "contact_j": ("second grain of a contact", None),
    "normal_force": ("normal force", "m g"),
    "tangential_force": ("tangential force", "m g"),
    "overlap": ("disc overlap", "d"),
    "periodic_box": ("periodic box bounds (xlo, xhi, ylo, yhi)", "d"),
    PARTICLE_ID: ("particle id in the source of the packing", None),
}


def reduced_unit_attrs(unit: str | None) -> dict:
    """CF attributes of a quantity in ``unit``: for granet's reduced units (:data:`REDUCED_UNITS`:
    d, m g, <F>, ... which UDUNITS would read as day, metre gram, or not at all) ``units = "1"``
    and the reduced unit in ``units_note``; a UDUNITS unit ("1", "s") as it is; None (an index,
    a label or a flag) no units at all."""
    if unit is None:
        return {}
    if is_reduced_unit(unit):
        return {"units": "1", "units_note": _REDUCED_UNIT_NOTES[_unit_key(unit)]}
    return {"units": unit}


def cf_unit_attrs(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` (a shallow copy: the values are shared) with the units convention of the module
    docstring: every variable and coordinate whose ``units`` name a reduced unit gets ``units =
    "1"`` and the unit in ``units_note`` (a ``units_note`` it has is kept), and the dataset the
    ``Conventions`` attribute :data:`CONVENTIONS` where it has none."""
    ds = ds.copy(deep=False)
    for var in ds.variables.values():
        unit = var.attrs.get("units")
        if is_reduced_unit(unit):
            note = var.attrs.get("units_note")
            var.attrs = {
                **var.attrs,
                **reduced_unit_attrs(unit),
                **({"units_note": note} if note else {}),
            }
    ds.attrs = {**ds.attrs}
    ds.attrs.setdefault("Conventions", CONVENTIONS)
    return ds


def describe_packing(ds: xr.Dataset) -> xr.Dataset:
    """Set (in place) the CF attributes of a packing's variables: ``long_name``, ``units`` "1"
    with the reduced unit in ``units_note``, ``flag_values``/``flag_meanings`` for ``wall``, no
    units on indices, and the global ``Conventions``. Values are left untouched. Returns ``ds``."""
    for name, (long_name, unit) in PACKING_DESCRIPTIONS.items():
        if name not in ds:
            continue
        attrs = {
            key: value
            for key, value in ds[name].attrs.items()
            if key not in ("units", "units_note", "long_name")
        }
        # an imported packing keeps the note on its own force unit
        note = ds[name].attrs.get("units_note") if name.endswith("_force") else None
        attrs.update(long_name=long_name, **reduced_unit_attrs(unit))
        if note:
            attrs["units_note"] = note
        if name == "wall":
            attrs.update(flag_values=np.array([0, 1], dtype=np.int8), flag_meanings="bulk wall")
        ds[name].attrs = attrs
    ds.attrs["Conventions"] = CONVENTIONS
    return ds


class GranetFileError(ValueError):
    """A file is missing, truncated, of the wrong kind, or holds invalid values."""


def _check_finite(ds: xr.Dataset, path: Path | str) -> None:
    for name, var in ds.data_vars.items():
        if (
            np.issubdtype(var.dtype, np.floating)
            and var.size
            and not np.all(np.isfinite(var.values))
        ):
            allow_nan = bool(var.attrs.get("allow_nan", 0))
            values = var.values
            if np.any(np.isinf(values)) or (not allow_nan and np.any(np.isnan(values))):
                raise GranetFileError(f"{path}: variable {name!r} holds NaN or Inf values")


#: a temporary file of another machine (or of a live process) untouched for this long is abandoned
STALE_TEMPORARY_SECONDS = 24 * 3600


def _host_label() -> str:
    # no dots: they separate the fields of a temporary name
    return re.sub(r"[^A-Za-z0-9-]", "-", socket.gethostname()) or "host"


def _process_alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)  # signal 0: only asks whether the process exists
    except ProcessLookupError:
        return False
    except OSError:  # e.g. PermissionError: alive, owned by another user
        return True
    return True


def remove_stale_temporaries(path: str | os.PathLike) -> list[Path]:
    """Remove the temporary files that writers of ``path`` left behind when killed (``kill -9``,
    power loss): :func:`atomic_output` names them ``.<name>.<host>.<pid>.<random>.tmp``.

    A temporary of this machine whose process is gone is removed; one of another machine (a shared
    file system) or of a live process only when untouched for :data:`STALE_TEMPORARY_SECONDS`, and
    so is one of the older form ``.<name>.<random>.tmp``. Returns the removed paths.
    """
    path = Path(path)
    prefix, suffix = f".{path.name}.", ".tmp"
    host, now = _host_label(), time.time()
    removed: list[Path] = []
    try:
        entries = list(os.scandir(path.parent))
    except OSError:
        return removed
    for entry in entries:
        name = entry.name
        if not (name.startswith(prefix) and name.endswith(suffix)) or not entry.is_file():
            continue
        fields = name[len(prefix) : -len(suffix)].split(".")
        if len(fields) == 3 and fields[1].isdigit():
            dead = fields[0] == host and not _process_alive(int(fields[1]))
        elif len(fields) == 1:
            dead = False
        else:  # another target's temporary (a name with more dots)
            continue
        try:
            if dead or now - entry.stat().st_mtime > STALE_TEMPORARY_SECONDS:
                os.unlink(entry.path)
                removed.append(Path(entry.path))
        except OSError:  # removed meanwhile, or not ours to remove
            pass
    return removed


#: what mkstemp puts after the prefix of a temporary name (:func:`atomic_output`): 8 random
#: characters, then the suffix
_TEMPORARY_RANDOM_CHARS = 8
_TEMPORARY_SUFFIX = ".tmp"

#: the longest file name (bytes) when the file system does not say (Linux NAME_MAX)
DEFAULT_NAME_MAX = 255

#: errors of a write that ran out of room or failed on the device: reported as one line naming
#: the output (:class:`OutputWriteError`), not as the library's traceback
_WRITE_ERRNOS = frozenset(
    code
    for code in (
        getattr(errno, name, None) for name in ("ENOSPC", "EDQUOT", "EFBIG", "EIO", "EROFS")
    )
    if code is not None
)


class OutputWriteError(OSError):
    """Writing an output failed (a full disk, a quota, an I/O error); the destination is left as
    it was and the temporary file is removed."""


def _temporary_prefix(path: Path) -> str:
    return f".{path.name}.{_host_label()}.{os.getpid()}."


def special_file_kind(path: str | os.PathLike) -> str | None:
    """What ``path`` is when it exists and is neither a regular file nor a directory ("character
    device", "named pipe (FIFO)", ...), following links; None otherwise. An output is written by
    renaming a new file onto its path, which would replace such a node, not write into it."""
    try:
        mode = os.stat(path).st_mode
    except (OSError, ValueError):  # absent, a dangling link, or not a usable name
        return None
    if stat.S_ISREG(mode) or stat.S_ISDIR(mode):
        return None
    for test, kind in (
        (stat.S_ISCHR, "character device"),
        (stat.S_ISBLK, "block device"),
        (stat.S_ISFIFO, "named pipe (FIFO)"),
        (stat.S_ISSOCK, "socket"),
    ):
        if test(mode):
            return kind
    return "special file"


def _free_space_note(folder: Path) -> str:
    try:
        free = shutil.disk_usage(folder).free
    except OSError:
        return ""
    return f"; {free} bytes free on its file system"


def _write_failure(path: Path, reason: str, folder: Path) -> OutputWriteError:
    return OutputWriteError(
        f"{path}: writing failed: {reason}{_free_space_note(folder)}; "
        "the file at that path is unchanged"
    )


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    The temporary file lies in the destination directory (so the rename is atomic) and gets the
    permissions a plain ``open()`` would give. If the body raises, the temporary file is removed
    and ``path`` is left as it was: a killed or failed writer never leaves a file that looks
    complete. Temporaries of ``path`` left by killed writers are removed first
    (:func:`remove_stale_temporaries`). A ``path`` that is a device, a FIFO or another special
    file is refused (GranetFileError): the rename would replace it. A write that fails for want
    of room or on the device (ENOSPC, EDQUOT, EFBIG, EIO, EROFS) is raised as
    :class:`OutputWriteError`, one line naming ``path``.
    """
    path = Path(path)
    kind = special_file_kind(path)
    if kind is not None:
        raise GranetFileError(f"{path}: is a {kind}, not a regular file: refusing to replace it")
    path.parent.mkdir(parents=True, exist_ok=True)
    remove_stale_temporaries(path)
    try:
        fd, tmp = tempfile.mkstemp(
            prefix=_temporary_prefix(path), suffix=_TEMPORARY_SUFFIX, dir=path.parent
        )
    except OSError as exc:
        raise GranetFileError(
            f"{path}: cannot create a file in {path.parent}: {exc.strerror or exc}"
        ) from None
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp creates owner-only files; give the result the permissions of a plain open()
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except OSError as exc:
        if os.path.exists(tmp):
            os.unlink(tmp)
        if exc.errno in _WRITE_ERRNOS and not isinstance(exc, OutputWriteError):
            raise _write_failure(path, exc.strerror or str(exc), path.parent) from None
        raise
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


def _name_max(folder: Path) -> int:
    try:
        return int(os.pathconf(folder, "PC_NAME_MAX"))
    except (OSError, ValueError):
        return DEFAULT_NAME_MAX


def _existing_folder(folder: Path, option: str, path: Path) -> tuple[Path, list[str]]:
    """The nearest existing one of ``folder`` and its ancestors (a writable directory, else
    GranetFileError naming ``option`` and ``path``) and the names of the folders below it that
    the write will create."""
    parent = folder
    missing = []
    while not parent.exists() and parent != parent.parent:
        missing.append(parent.name)
        parent = parent.parent
    if not parent.is_dir():
        raise GranetFileError(f"{option} {path}: {parent} is not a directory")
    if not os.access(parent, os.W_OK | os.X_OK):
        raise GranetFileError(f"{option} {path}: cannot write in {parent}")
    return parent, missing


@contextlib.contextmanager
def _long_names_refused(path: Path, option: str) -> Iterator[None]:
    """Turn the ENAMETOOLONG of a look-up of ``path`` (a name above NAME_MAX, a path above
    PATH_MAX) into a GranetFileError that says so."""
    try:
        yield
    except OSError as exc:
        if exc.errno != errno.ENAMETOOLONG:
            raise
        long_parts = [part for part in path.parts if len(os.fsencode(part)) > DEFAULT_NAME_MAX]
        what = (
            f"the name {long_parts[0][:24]!r}... of {len(os.fsencode(long_parts[0]))} bytes is"
            if long_parts
            else "the path is"
        )
        raise GranetFileError(
            f"{option} {path}: {what} longer than the file system allows ({exc.strerror})"
        ) from None


def _probe_file(folder: Path, prefix: str, option: str, path: Path) -> None:
    """Create and remove a file in ``folder``: the one test that a file can be created there.
    Permissions, read-only mounts and pseudo-file systems (/proc, /sys) all answer it."""
    try:
        fd, probe = tempfile.mkstemp(prefix=prefix, suffix=_TEMPORARY_SUFFIX, dir=folder)
    except OSError as exc:
        raise GranetFileError(
            f"{option} {path}: cannot create a file in {folder}: {exc.strerror or exc}"
        ) from None
    os.close(fd)
    os.unlink(probe)


#: prefix of the probe file of a folder that the write itself will create
_PROBE_PREFIX = ".granet-output-check."


def check_output_path(path: str | os.PathLike, option: str = "-o") -> Path:
    """Refuse an output path that cannot be written, before any work is done.

    Refused (GranetFileError naming ``option``): a directory; a device, FIFO, socket or other
    special file (writing replaces the file at the path, see :func:`atomic_output`); a path below
    something that is not a directory; a file name whose temporary name (:func:`atomic_output`)
    would be longer than the file system's NAME_MAX; and a place where no file can be created:
    the nearest existing ancestor must be a writable directory in which a probe file can be
    created (and is removed at once), which also refuses read-only mounts and pseudo-file
    systems such as /proc and /sys. Missing folders are created at write time. Returns the path.
    """
    path = Path(path)
    with _long_names_refused(path, option):
        return _check_output_path(path, option)


def _check_output_path(path: Path, option: str) -> Path:
    if path.is_dir():
        raise GranetFileError(f"{option} {path}: is a directory, expected a file name")
    kind = special_file_kind(path)
    if kind is not None:
        raise GranetFileError(
            f"{option} {path}: is a {kind}, not a regular file: writing the output would replace it"
        )
    parent, missing = _existing_folder(path.parent, option, path)
    name_max = _name_max(parent)
    prefix = _temporary_prefix(path)
    overhead = len(os.fsencode(prefix + _TEMPORARY_SUFFIX)) - len(os.fsencode(path.name))
    overhead += _TEMPORARY_RANDOM_CHARS
    temporary_length = len(os.fsencode(path.name)) + overhead
    if temporary_length > name_max:
        raise GranetFileError(
            f"{option} {path}: the file name is too long: it is written under a temporary name "
            f"of {temporary_length} bytes, above the {name_max} bytes the file system allows "
            f"(use a name of at most {name_max - overhead} bytes)"
        )
    # the probe is the very temporary the write makes, or one in the nearest existing folder
    _probe_file(parent, _PROBE_PREFIX if missing else prefix, option, path)
    return path


def check_output_folder(path: str | os.PathLike, option: str = "-o") -> Path:
    """Refuse an output folder that cannot be made or written, before any work is done: a path
    that exists and is not a directory, or a place where no file can be created (as for
    :func:`check_output_path`). Returns the path."""
    path = Path(path)
    with _long_names_refused(path, option):
        return _check_output_folder(path, option)


def _check_output_folder(path: Path, option: str) -> Path:
    if path.is_dir():
        _probe_file(path, _PROBE_PREFIX, option, path)
        return path
    if path.exists():
        kind = special_file_kind(path) or "file"
        raise GranetFileError(f"{option} {path}: is a {kind}, expected a folder")
    parent, _ = _existing_folder(path.parent, option, path)
    _probe_file(parent, _PROBE_PREFIX, option, path)
    return path


def write_text_atomic(text: str, path: str | os.PathLike) -> Path:
    """Write ``text`` to ``path`` through :func:`atomic_output` (never a half-written file)."""
    path = Path(path)
    with atomic_output(path) as tmp:
        tmp.write_text(text)
    return path


def write_netcdf_atomic(ds: xr.Dataset, path: str | os.PathLike, compress: bool = True) -> Path:
    """Write ``ds`` to ``path`` through a temporary file in the same directory and a rename.

    Float variables must be finite unless they carry the attribute ``allow_nan=1`` (metrics that
    are undefined for a given threshold, e.g. a fractal dimension of a network too small to fit).
    Inf is never allowed. The units are written by the convention of the module docstring
    (:func:`cf_unit_attrs`). On any error the destination is left untouched; a write that fails
    (a full disk) raises :class:`OutputWriteError`, one line naming ``path``.
    """
    path = Path(path)
    _check_finite(ds, path)
    ds = cf_unit_attrs(ds)
    encoding = {}
    if compress:
        for name, var in ds.variables.items():
            if var.ndim > 0 and var.dtype.kind in "fiub":
                encoding[name] = {"zlib": True, "complevel": 4, "shuffle": True}
                if name in ds.coords:
                    # coordinates too (a packing's grain and contact indices are as long as its
                    # data), keeping the fill value and dtype a writer set: an explicit encoding
                    # replaces the variable's own
                    kept = {
                        k: var.encoding[k] for k in ("_FillValue", "dtype") if k in var.encoding
                    }
                    encoding[name].update(kept)
    with atomic_output(path) as tmp:
        try:
            ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
        except RuntimeError as exc:
            # netCDF-C reports a failed write or close (a full disk among them) as a
            # RuntimeError "NetCDF: HDF error" without the errno: report it with the free space
            if not str(exc).startswith("NetCDF:"):
                raise
            raise _write_failure(path, str(exc), path.parent) from None
    return path


def open_checked(path: str | os.PathLike, kind: str | None = None) -> xr.Dataset:
    """Open a granet netCDF file fully into memory, with clear errors for bad files.

    Parameters
    ----------
    path : file to read
    kind : expected value of the ``granet_kind`` attribute (``"granet-packing"``,
        ``"granet-metrics"``, ...), or None to accept any netCDF file.
    """
    path = Path(path)
    if not path.exists():
        raise GranetFileError(f"{path}: no such file")
    if path.is_dir():
        raise GranetFileError(f"{path}: is a directory, expected a netCDF file")
    if path.stat().st_size == 0:
        raise GranetFileError(f"{path}: file is empty")
    try:
        with xr.open_dataset(path, engine="netcdf4") as ds:
            ds = ds.load()
    except Exception as exc:  # netCDF4 raises OSError/RuntimeError/ValueError variants
        raise GranetFileError(
            f"{path}: not a readable netCDF file (truncated or wrong format): {exc}"
        ) from exc
    if kind is not None and ds.attrs.get("granet_kind") != kind:
        found = ds.attrs.get("granet_kind", "no granet_kind attribute")
        raise GranetFileError(f"{path}: expected a {kind} file, found {found}")
    _check_finite(ds, path)
    return ds


#: stored overlaps may differ from r_i + r_j - |x_i - x_j| recomputed from the stored positions
#: by this much [d] per unit of the largest coordinate magnitude (at least 1 d). The DEM stores
#: the overlap computed from these very float64 positions, so a faithful file differs by rounding
#: only (about 1e-16 of the coordinates); a contact overlap is P/k_n ~ 1e-4 d or more at the
#: paper's pressures and a grain moved by editing or shuffling is off by ~1 d, so 1e-9 separates
#: the two by many orders of magnitude.
OVERLAP_TOLERANCE = 1e-9

#: a listed contact without a stored overlap may have its centres farther apart than r_i + r_j by
#: at most GAP_TOLERANCE_RADII (r_i + r_j) + GAP_TOLERANCE_ROUNDING max(1 d, largest |coordinate|).
#: The first term puts the bound at 1.5 (r_i + r_j), past the first neighbour shell of a dense
#: disc packing (the first minimum of the pair correlation, about 1.4 diameters): a pair that far
#: apart does not touch whatever the precision of its source, while an edited, shuffled or
#: misnumbered table lists pairs many diameters apart. It is no tighter because sources with
#: jittered positions list pairs apart by their jitter: contact lists found from images, and the
#: jittered-lattice networks of granet.network.synthetic (periodic_square_packing, jitter 0.05 d:
#: bond gaps up to 0.34 d at 10^6 grains). The second term is the rounding of numbers written as
#: text (LAMMPS dumps default to 6 significant digits, 5e-6 of the largest coordinate per value,
#: and a distance adds the rounding of four coordinates).
GAP_TOLERANCE_RADII = 0.5
GAP_TOLERANCE_ROUNDING = 2e-5

#: dtype kinds of the numeric variables of a packing (bool, signed, unsigned, float)
_NUMERIC_KINDS = "biuf"


def _integer_indices(ds: xr.Dataset, name: str, path) -> np.ndarray:
    values = ds[name].values
    if values.dtype.kind in "iu":
        return values.astype(np.int64, copy=False)
    if values.dtype.kind == "f":
        fractional = np.flatnonzero(values != np.floor(values))
        if fractional.size:
            k = int(fractional[0])
            raise GranetFileError(
                f"{path}: variable {name!r} holds a fractional grain index "
                f"({values[k].item()!r} at contact {k}); grain indices are integers"
            )
    raise GranetFileError(
        f"{path}: variable {name!r} has dtype {values.dtype}, expected integer grain indices"
    )


def _check_numeric(var: xr.DataArray, name: str, path) -> None:
    """Refuse a variable that does not hold numbers (strings, objects, complex values): every
    check and metric compares and sums its values."""
    if var.dtype.kind not in _NUMERIC_KINDS:
        example = var.values.flat[0] if var.size else None
        shown = f", e.g. {example!r}" if example is not None else ""
        raise GranetFileError(
            f"{path}: variable {name!r} holds values of dtype {var.dtype}{shown}, expected numbers"
        )


def validate_packing(ds: xr.Dataset, path: str | os.PathLike = "<packing>") -> xr.Dataset:
    """Check that ``ds`` has the variables, dims and consistent values of a packing.

    Refused (GranetFileError naming ``path`` and the variable): a missing variable or wrong dims;
    a variable that does not hold numbers (e.g. forces stored as strings); contact indices that
    are not integers, outside ``0..n_grain-1``, join a grain to itself, or list a pair twice; a
    wall flag other than 0 and 1; a non-positive radius, or radii whose diameters do not sum to a
    finite number (1e308); a negative normal force or overlap; a stored overlap that differs from
    r_i + r_j - |x_i - x_j| recomputed from the positions by more than :data:`OVERLAP_TOLERANCE`
    (positions edited or shuffled after the run); without a stored overlap, a contact whose
    centres are farther apart than r_i + r_j by more than the tolerance of
    :data:`GAP_TOLERANCE_RADII` and :data:`GAP_TOLERANCE_ROUNDING` (the pair does not touch);
    grains spread wider than the sum of all grain diameters (no packing of touching grains in a
    cell walled by touching grains is that wide: a corrupt or absurd position such as 1e300), or a
    disc whose edge x +- r is not a finite number; a ``particle_id`` that is not (grain,)
    integers or gives one id to two grains.
    Only :data:`REQUIRED_PACKING_VARIABLES` must be present; the checks of an optional variable
    run when it is. With a ``periodic_box`` (see :func:`packing_box`): overlaps are recomputed
    with minimum-image distances, grains may not lie more than a box length outside the box, and
    the box sides must exceed two of the largest diameters.
    Cost O(N + C) for N grains and C contacts, plus a sort of the pair keys when the contacts are
    not listed in order and a sort of the particle ids.
    """
    missing = [name for name in REQUIRED_PACKING_VARIABLES if name not in ds]
    if missing:
        raise GranetFileError(f"{path}: packing lacks variable(s) {', '.join(missing)}")
    for name, dims in PACKING_VARIABLES.items():
        if name in ds and ds[name].dims != dims:
            raise GranetFileError(
                f"{path}: variable {name!r} has dims {ds[name].dims}, expected {dims}"
            )
    for name in PACKING_VARIABLES:
        if name in ds and name not in ("contact_i", "contact_j"):  # indices: _integer_indices
            _check_numeric(ds[name], name, path)
    n_grain = ds.sizes["grain"]
    ci = _integer_indices(ds, "contact_i", path)
    cj = _integer_indices(ds, "contact_j", path)
    for name, index in (("contact_i", ci), ("contact_j", cj)):
        if index.size and (index.min() < 0 or index.max() >= n_grain):
            raise GranetFileError(
                f"{path}: variable {name!r}: contact indices outside 0..{n_grain - 1}"
            )
    if np.any(ci == cj):
        k = int(np.flatnonzero(ci == cj)[0])
        raise GranetFileError(
            f"{path}: variables 'contact_i', 'contact_j': contact {k} joins grain {ci[k]} to itself"
        )
    key = np.minimum(ci, cj) * n_grain + np.maximum(ci, cj)
    if key.size > 1 and not np.all(np.diff(key) > 0):
        key = np.sort(key)
        if np.any(np.diff(key) == 0):
            twice = int(key[np.flatnonzero(np.diff(key) == 0)[0]])
            raise GranetFileError(
                f"{path}: variables 'contact_i', 'contact_j': the pair of grains "
                f"({twice // n_grain}, {twice % n_grain}) is listed as more than one contact"
            )
    box = packing_box(ds, path)
    wall = ds["wall"].values if "wall" in ds else np.zeros(n_grain, dtype=np.int8)
    bad_wall = (wall != 0) & (wall != 1)
    if np.any(bad_wall):
        k = int(np.flatnonzero(bad_wall)[0])
        raise GranetFileError(
            f"{path}: variable 'wall' holds {wall[k].item()!r} at grain {k}; "
            "expected 0 (bulk) or 1 (wall)"
        )
    _check_particle_ids(ds, path)
    radius = np.asarray(ds["radius"].values, dtype=np.float64)
    if np.any(radius <= 0):
        raise GranetFileError(f"{path}: variable 'radius': non-positive radius")
    with np.errstate(over="ignore"):
        diameter_sum = 2.0 * float(radius.sum())
    if not np.isfinite(diameter_sum):
        # every bound derived from the radii (the span check, r_i + r_j, a LAMMPS box) overflows
        k = int(np.argmax(radius))
        raise GranetFileError(
            f"{path}: variable 'radius': the sum of the grain diameters is not a finite number "
            f"(largest radius {radius[k]:.6g} d at grain {k})"
        )
    if box is not None and radius.size:
        shortest = float(min(box[1] - box[0], box[3] - box[2]))
        if not shortest > 4.0 * float(radius.max()):
            # a disc could then touch two images of one other disc: minimum image is ambiguous
            raise GranetFileError(
                f"{path}: variable 'periodic_box': the box side {shortest:.6g} is not longer "
                f"than two of the largest diameters ({4.0 * float(radius.max()):.6g})"
            )
    if np.any(ds["normal_force"].values < 0):
        raise GranetFileError(f"{path}: variable 'normal_force': negative normal force")
    if not ci.size:
        _check_span(ds, radius, box, path)
        return ds
    if "overlap" not in ds:
        position = _check_span(ds, radius, box, path)
        _check_contact_gaps(position, radius, ci, cj, box, path)
        return ds
    overlap = np.asarray(ds["overlap"].values, dtype=np.float64)
    if np.any(overlap < 0):
        k = int(np.flatnonzero(overlap < 0)[0])
        raise GranetFileError(
            f"{path}: variable 'overlap' is negative ({overlap[k]:.6g} at contact {k}): "
            "a listed contact must touch"
        )
    position = _check_span(ds, radius, box, path)
    if ci.size:
        recomputed = radius[ci] + radius[cj] - pair_distance(position, ci, cj, box)
        scale = max(1.0, float(np.abs(position).max()))
        off = np.abs(recomputed - overlap) > OVERLAP_TOLERANCE * scale
        if np.any(off):
            k = int(np.flatnonzero(off)[0])
            raise GranetFileError(
                f"{path}: variables 'position', 'radius', 'overlap' disagree: contact {k} "
                f"(grains {ci[k]}, {cj[k]}) has overlap {overlap[k]:.6g} d in the file but "
                f"{recomputed[k]:.6g} d from the positions and radii ({int(off.sum())} such "
                "contact(s)): the positions do not match the contact list"
            )
    return ds


def _check_particle_ids(ds: xr.Dataset, path) -> None:
    """Refuse a ``particle_id`` of other dims, of values that are not integers, or giving one id
    to two grains (the exports name grains by it)."""
    if PARTICLE_ID not in ds:
        return
    var = ds[PARTICLE_ID]
    if var.dims != ("grain",):
        raise GranetFileError(
            f"{path}: variable {PARTICLE_ID!r} has dims {var.dims}, expected ('grain',)"
        )
    if var.dtype.kind not in "iu":
        raise GranetFileError(
            f"{path}: variable {PARTICLE_ID!r} has dtype {var.dtype}, expected integer ids"
        )
    ids = var.values
    order = np.argsort(ids, kind="stable")
    same = np.flatnonzero(ids[order][1:] == ids[order][:-1])
    if same.size:
        a, b = sorted(order[same[0] : same[0] + 2].tolist())
        raise GranetFileError(
            f"{path}: variable {PARTICLE_ID!r}: id {ids[a].item()} is given to grains {a} and "
            f"{b}; particle ids are unique"
        )


def _check_span(ds: xr.Dataset, radius: np.ndarray, box, path) -> np.ndarray:
    """The positions as float64 (N, 2), refusing absurd ones: without a box, grains spread wider
    than the sum of all grain diameters; with a periodic box, a grain farther than one box length
    outside it (a dump may hold grains slightly outside, between two re-wrappings)."""
    position = np.asarray(ds["position"].values, dtype=np.float64)
    if not position.shape[0]:
        return position
    if box is not None:
        low, high = box[[0, 2]], box[[1, 3]]
        length = high - low
        outside = np.any((position < low - length) | (position > high + length), axis=1)
        if np.any(outside):
            k = int(np.flatnonzero(outside)[0])
            raise GranetFileError(
                f"{path}: variable 'position': grain {k} at {position[k].tolist()} lies more "
                f"than a box length outside the periodic box {box.tolist()}"
            )
        return position
    with np.errstate(over="ignore", invalid="ignore"):
        span = float(np.max(position.max(axis=0) - position.min(axis=0)))
        edges = np.concatenate([position - radius[:, None], position + radius[:, None]])
    if not span <= 2.0 * float(radius.sum()):
        raise GranetFileError(
            f"{path}: variable 'position': the grains span {span:.6g} d, more than the sum "
            f"of all grain diameters ({2.0 * float(radius.sum()):.6g} d)"
        )
    if not np.all(np.isfinite(edges)):
        # centres near the largest float: x +- r, the bounds of the cell, overflow
        k = int(np.flatnonzero(~np.all(np.isfinite(edges), axis=1))[0]) % position.shape[0]
        raise GranetFileError(
            f"{path}: variable 'position': the disc of grain {k} at {position[k].tolist()} "
            f"with radius {radius[k]:.6g} d reaches beyond the largest finite number"
        )
    return position


def _check_contact_gaps(position, radius, ci, cj, box, path) -> None:
    """Refuse listed contacts whose centres are farther apart than r_i + r_j by more than the
    tolerance of :data:`GAP_TOLERANCE_RADII` and :data:`GAP_TOLERANCE_ROUNDING`: they do not
    touch, and counting them as contacts would make a different network."""
    reach = radius[ci] + radius[cj]
    gap = pair_distance(position, ci, cj, box) - reach
    scale = max(1.0, float(np.abs(position).max()))
    tolerance = GAP_TOLERANCE_RADII * reach + GAP_TOLERANCE_ROUNDING * scale
    apart = ~(gap <= tolerance)
    if np.any(apart):
        k = int(np.flatnonzero(apart)[0])
        raise GranetFileError(
            f"{path}: variables 'position', 'radius', 'contact_i', 'contact_j': contact {k} "
            f"(grains {ci[k]}, {cj[k]}) does not touch: its centres are {reach[k] + gap[k]:.6g} d "
            f"apart, {gap[k]:.6g} d more than r_i + r_j = {reach[k]:.6g} d (tolerance "
            f"{tolerance[k]:.3g} d; {int(apart.sum())} such contact(s))"
        )


def packing_box(ds: xr.Dataset, path: str | os.PathLike = "<packing>") -> np.ndarray | None:
    """The periodic box (xlo, xhi, ylo, yhi) of a packing as float64 (4,), or None (no box).

    Refused (GranetFileError): a box of other dims or values that are not numbers, non-finite
    bounds or lengths (``hi - lo`` overflowing), or ``lo >= hi``.
    """
    if "periodic_box" not in ds:
        return None
    var = ds["periodic_box"]
    if var.dims != PERIODIC_BOX_DIMS or var.size != 4:
        raise GranetFileError(
            f"{path}: variable 'periodic_box' has dims {var.dims} and size {var.size}, "
            f"expected {PERIODIC_BOX_DIMS} of size 4 (xlo, xhi, ylo, yhi)"
        )
    _check_numeric(var, "periodic_box", path)
    box = np.asarray(var.values, dtype=np.float64)
    if not (np.all(np.isfinite(box)) and box[0] < box[1] and box[2] < box[3]):
        raise GranetFileError(
            f"{path}: variable 'periodic_box' = {box.tolist()}: expected finite bounds "
            "xlo < xhi, ylo < yhi"
        )
    with np.errstate(over="ignore"):
        lengths = np.array([box[1] - box[0], box[3] - box[2]])
    if not np.all(np.isfinite(lengths)):
        raise GranetFileError(
            f"{path}: variable 'periodic_box' = {box.tolist()}: the box lengths "
            f"{lengths.tolist()} are not finite numbers"
        )
    return box


def contact_overlap(ds: xr.Dataset) -> np.ndarray:
    """The overlap ``r_i + r_j - |x_i - x_j|`` [d] of every listed contact, from the positions
    and radii (minimum image in a periodic box): the stored ``overlap`` where the packing has
    one, else derived from the geometry. Positive for discs that overlap."""
    if "overlap" in ds:
        return np.asarray(ds["overlap"].values, dtype=np.float64)
    position = np.asarray(ds["position"].values, dtype=np.float64)
    radius = np.asarray(ds["radius"].values, dtype=np.float64)
    ci = np.asarray(ds["contact_i"].values, dtype=np.int64)
    cj = np.asarray(ds["contact_j"].values, dtype=np.int64)
    return radius[ci] + radius[cj] - pair_distance(position, ci, cj, packing_box(ds))


def packing_from_arrays(
    position,
    radius,
    contact_i,
    contact_j,
    normal_force,
    *,
    wall=None,
    tangential_force=None,
    box=None,
    particle_id=None,
    attrs: dict | None = None,
) -> xr.Dataset:
    """A validated packing dataset from plain arrays (another DEM code, an experiment).

    Parameters
    ----------
    position : (N, 2) disc centres, in units of the large disc diameter d (the radii R and box
        sides of the Euclidean measures are in d)
    radius : (N,) disc radii [d], > 0
    contact_i, contact_j : (C,) integer grain indices 0..N-1 of the touching pairs; each pair
        once, in either order (stored with ``contact_i < contact_j``)
    normal_force : (C,) normal force magnitudes, >= 0 (any unit: the metrics use f/<F>)
    wall : optional (N,) 0/1 flags of the wall grains (default: no wall grain)
    tangential_force : optional (C,) tangential forces (not used by the metrics)
    box : optional periodic bounds (xlo, xhi, ylo, yhi); None for a cell that is not periodic
    particle_id : optional (N,) integer ids of the grains in their source (e.g. LAMMPS atom
        ids), unique; stored as int64 ``particle_id``
    attrs : optional global attributes (e.g. where the data came from)

    Returns
    -------
    xr.Dataset in the packing format of this module, ready for :func:`write_packing` and
    :func:`granet.network.analyze_packing`. No ``overlap`` is stored (the contacts are taken as
    given; :func:`contact_overlap` derives it from the geometry).

    Raises
    ------
    GranetFileError for wrong shapes, NaN or Inf values, or any check of :func:`validate_packing`.
    """
    label = "<packing_from_arrays>"
    position = np.asarray(position, dtype=np.float64)
    radius = np.asarray(radius, dtype=np.float64)
    if position.ndim != 2 or position.shape[1] != 2:
        raise GranetFileError(f"{label}: position has shape {position.shape}, expected (N, 2)")
    n_grain = position.shape[0]
    if radius.shape != (n_grain,):
        raise GranetFileError(f"{label}: radius has shape {radius.shape}, expected ({n_grain},)")
    first = np.asarray(contact_i)
    second = np.asarray(contact_j)
    force = np.asarray(normal_force, dtype=np.float64)
    n_contact = force.size
    for name, values in (("contact_i", first), ("contact_j", second), ("normal_force", force)):
        if values.shape != (n_contact,):
            raise GranetFileError(
                f"{label}: {name} has shape {values.shape}, expected ({n_contact},) like "
                "normal_force"
            )
    for name, values in (("contact_i", first), ("contact_j", second)):
        if values.dtype.kind == "f" and np.any(values != np.floor(values)):
            raise GranetFileError(f"{label}: {name} holds non-integer grain indices")
    first = first.astype(np.int64)
    second = second.astype(np.int64)
    data = {
        "position": (("grain", "xy"), position),
        "radius": (("grain",), radius),
        "wall": (
            ("grain",),
            np.zeros(n_grain, np.int8) if wall is None else np.asarray(wall).astype(np.int8),
        ),
        "contact_i": (("contact",), np.minimum(first, second)),
        "contact_j": (("contact",), np.maximum(first, second)),
        "normal_force": (("contact",), force),
    }
    if wall is not None and np.asarray(wall).shape != (n_grain,):
        raise GranetFileError(
            f"{label}: wall has shape {np.asarray(wall).shape}, expected ({n_grain},)"
        )
    if wall is not None and np.any((np.asarray(wall) != 0) & (np.asarray(wall) != 1)):
        raise GranetFileError(f"{label}: wall holds values other than 0 and 1")
    if tangential_force is not None:
        tangential = np.asarray(tangential_force, dtype=np.float64)
        if tangential.shape != (n_contact,):
            raise GranetFileError(
                f"{label}: tangential_force has shape {tangential.shape}, expected ({n_contact},)"
            )
        data["tangential_force"] = (("contact",), tangential)
    if box is not None:
        data["periodic_box"] = (PERIODIC_BOX_DIMS, np.asarray(box, dtype=np.float64).reshape(-1))
    if particle_id is not None:
        data[PARTICLE_ID] = (("grain",), _int64_ids(particle_id, n_grain, label))
    ds = xr.Dataset(data, attrs=dict(attrs or {}))
    describe_packing(ds)
    for name in ("normal_force", "tangential_force"):
        if name in ds:  # forces keep the source's unit: the metrics read only f/<F>
            ds[name].attrs["units_note"] = "as given by the source (the metrics use f/<F> only)"
    _check_finite(ds, label)
    return validate_packing(ds, label)


def _int64_ids(particle_id, n_grain: int, label: str) -> np.ndarray:
    """``particle_id`` as int64 (N,), refusing other shapes and values that are not integers
    within int64."""
    ids = np.asarray(particle_id)
    if ids.shape != (n_grain,):
        raise GranetFileError(f"{label}: particle_id has shape {ids.shape}, expected ({n_grain},)")
    if ids.dtype.kind == "f":
        whole = np.isfinite(ids) & (ids == np.floor(ids))
        if not np.all(whole):
            k = int(np.flatnonzero(~whole)[0])
            raise GranetFileError(
                f"{label}: particle_id {ids[k].item()!r} at grain {k} is not an integer"
            )
        outside = (ids < -(2.0**63)) | (ids >= 2.0**63)  # 2^63 itself is no int64
    elif ids.dtype.kind == "u":
        outside = ids > np.iinfo(np.int64).max
    elif ids.dtype.kind == "i":
        outside = np.zeros(ids.shape, dtype=bool)
    else:
        raise GranetFileError(f"{label}: particle_id has dtype {ids.dtype}, expected integers")
    if np.any(outside):
        k = int(np.flatnonzero(outside)[0])
        raise GranetFileError(
            f"{label}: particle_id {ids[k].item()!r} at grain {k} does not fit in a 64-bit integer"
        )
    return ids.astype(np.int64)


#: dim -> long_name of the coordinate variable a packing file gives it (:func:`write_packing`)
PACKING_COORDINATES = {
    "grain": "grain index",
    "contact": "contact index",
    "xy": "Cartesian component: 0 x, 1 y",
    "bound": "periodic box bound: 0 xlo, 1 xhi, 2 ylo, 3 yhi",
}


def packing_coordinates(ds: xr.Dataset) -> xr.Dataset:
    """``ds`` with the coordinate variables of a packing file's dims: ``grain`` 0..n-1 (the
    indices of ``contact_i``/``contact_j``), ``contact`` 0..m-1, ``xy`` 0, 1 and ``bound``
    0..3 (int64; the long_name says what each index is; no units). Numbers, not the labels
    "x", "y": CF coordinate variables are numeric, and a variable-length string variable in the
    file crashed netCDF4 (segmentation fault) when the same file was opened again while an
    xarray handle to it was still open. Existing coordinates of these dims are replaced; the
    data variables are untouched."""
    coords = {}
    for dim, long_name in PACKING_COORDINATES.items():
        if dim in ds.dims:
            values = np.arange(ds.sizes[dim], dtype=np.int64)
            coords[dim] = (dim, values, {"long_name": long_name})
    return ds.assign_coords(coords)


def write_packing(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Validate and atomically write a packing dataset, with the coordinates of its dims
    (:func:`packing_coordinates`)."""
    ds = describe_packing(ds.copy())
    ds.attrs["granet_kind"] = PACKING_KIND
    validate_packing(ds, path)
    return write_netcdf_atomic(packing_coordinates(ds), path)


def load_packing(path: str | os.PathLike) -> xr.Dataset:
    """Read a packing file written by :func:`write_packing`, raising GranetFileError if invalid."""
    return validate_packing(open_checked(path, PACKING_KIND), path)


def write_metrics(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Atomically write a metrics dataset (the output of ``granet analyze``)."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = METRICS_KIND
    return write_netcdf_atomic(ds, path)


def load_metrics(path: str | os.PathLike) -> xr.Dataset:
    """Read a metrics file written by :func:`write_metrics`."""
    return open_checked(path, METRICS_KIND)
