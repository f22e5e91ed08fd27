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
========================  ==================  =====================================================

Global attributes hold every parameter of the run, the seed, the granet version, the git commit, the
final packing fraction, wall pressure, kinetic energy per grain, step count and wall-clock seconds.

Every writer here goes through :func:`write_netcdf_atomic`: the file is written under a temporary
name in the destination directory and renamed into place, so a killed run never leaves a file that
looks complete and an existing file is never half-overwritten.
"""

from __future__ import annotations

import contextlib
import os
import subprocess
import tempfile
from collections.abc import Iterator
from pathlib import Path

import numpy as np
import xarray as xr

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


class GranetFileError(ValueError):
    """A file is missing, truncated, of the wrong kind, or holds invalid values."""


def git_commit(default: str = "unknown") -> str:
    """The git commit of the granet source tree, with ``-dirty`` when it has local changes."""
    here = Path(__file__).resolve().parent
    try:
        commit = subprocess.run(
            ["git", "rev-parse", "HEAD"], cwd=here, capture_output=True, text=True, timeout=5
        )
        if commit.returncode != 0:
            return default
        status = subprocess.run(
            ["git", "status", "--porcelain", "--untracked-files=no"],
            cwd=here,
            capture_output=True,
            text=True,
            timeout=5,
        )
        dirty = "-dirty" if status.stdout.strip() else ""
        return commit.stdout.strip() + dirty
    except (OSError, subprocess.SubprocessError):
        return default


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


@contextlib.contextmanager
def atomic_output(path: str | os.PathLike) -> Iterator[Path]:
    """Yield a temporary path beside ``path``; on success rename it onto ``path``.

    The temporary file lies in the destination directory (so the rename is atomic) and gets the
    permissions a plain ``open()`` would give. If the body raises, the temporary file is removed
    and ``path`` is left as it was: a killed or failed writer never leaves a file that looks
    complete.
    """
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".tmp", dir=path.parent)
    os.close(fd)
    try:
        yield Path(tmp)
        # mkstemp creates owner-only files; give the result the permissions of a plain open()
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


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
    Inf is never allowed. On any error the destination is left untouched.
    """
    path = Path(path)
    _check_finite(ds, path)
    encoding = {}
    if compress:
        for name, var in ds.data_vars.items():
            if var.ndim > 0 and var.dtype.kind in "fiub":
                encoding[name] = {"zlib": True, "complevel": 4, "shuffle": True}
    with atomic_output(path) as tmp:
        ds.to_netcdf(tmp, engine="netcdf4", encoding=encoding)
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


def validate_packing(ds: xr.Dataset, path: str | os.PathLike = "<packing>") -> xr.Dataset:
    """Check that ``ds`` has the variables, dims and consistent values of a packing."""
    missing = [name for name in PACKING_VARIABLES if name not in ds]
    if missing:
        raise GranetFileError(f"{path}: packing lacks variable(s) {', '.join(missing)}")
    for name, dims in PACKING_VARIABLES.items():
        if ds[name].dims != dims:
            raise GranetFileError(
                f"{path}: variable {name!r} has dims {ds[name].dims}, expected {dims}"
            )
    n_grain = ds.sizes["grain"]
    ci = ds["contact_i"].values
    cj = ds["contact_j"].values
    if ci.size and (ci.min() < 0 or cj.min() < 0 or ci.max() >= n_grain or cj.max() >= n_grain):
        raise GranetFileError(f"{path}: contact indices outside 0..{n_grain - 1}")
    if np.any(ci == cj):
        raise GranetFileError(f"{path}: a contact joins a grain to itself")
    if np.any(ds["normal_force"].values < 0):
        raise GranetFileError(f"{path}: negative normal force")
    if np.any(ds["radius"].values <= 0):
        raise GranetFileError(f"{path}: non-positive radius")
    return ds


def write_packing(ds: xr.Dataset, path: str | os.PathLike) -> Path:
    """Validate and atomically write a packing dataset."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = PACKING_KIND
    validate_packing(ds, path)
    return write_netcdf_atomic(ds, path)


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
