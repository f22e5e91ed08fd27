"""Fractal dimensions of a study dataset refitted over other fit ranges, without rerunning anything.

The paper (Arévalo, Zuriguel & Maza 2007, section 3.5) does not state the ranges of its log–log
fits. The study dataset keeps every profile the dimensions come from — N_B(l_B) of both box
coverings, <M(R)> of both Euclidean variants, <M(l)> of cluster growing, and the number of centres
at each point — for every packing, so any other range can be fitted afterwards with exactly the
fit of :mod:`granet.network.fractal` (:func:`box_dimension`, :func:`mass_dimension`). With the
ranges stored in the dataset the refit gives back the stored dimensions bit for bit.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import xarray as xr

from granet.network.fractal import box_dimension, mass_dimension
from granet.study.statistics import seed_mean_sem


@dataclass(frozen=True)
class Dimension:
    """Where a dimension comes from in the dataset."""

    profile: str  # the profile variable (dims ..., scale)
    scale: str  # its scale dimension (l_B, R or l)
    centres: str | None  # number of centres per point (mass profiles only)
    option: str  # the analysis option holding the stored fit range


#: dimension variable -> its profile in the study dataset
DIMENSIONS = {
    "box_dimension": Dimension("box_count", "l_B", None, "box_fit_range"),
    "box_dimension_cbb": Dimension("box_count_cbb", "l_B", None, "box_fit_range"),
    "mass_dimension": Dimension("mass_profile", "R", "mass_profile_centres", "mass_fit_range"),
    "mass_dimension_all": Dimension(
        "mass_profile_all", "R", "mass_profile_centres", "mass_fit_range"
    ),
    "mass_dimension_chemical": Dimension(
        "mass_profile_chemical", "l", "mass_profile_chemical_centres", "chemical_fit_range"
    ),
}


def _option(ds: xr.Dataset, name: str, default=None):
    """An analysis option from the attributes: ``metrics_option_*`` in a study dataset,
    ``option_*`` in one ``granet analyze`` output."""
    for prefix in ("metrics_option_", "option_"):
        if prefix + name in ds.attrs:
            return ds.attrs[prefix + name]
    return default


def stored_fit_range(ds: xr.Dataset, name: str) -> tuple[float, float]:
    """The fit range the dataset's ``name`` was computed with (from its attributes)."""
    spec = _spec(name)
    attrs = ds[name].attrs if name in ds else {}
    for source in (attrs.get("fit_range"), _option(ds, spec.option)):
        if source is not None:
            low, high = np.asarray(source, dtype=np.float64)
            return float(low), float(high)
    raise ValueError(f"the dataset does not record the fit range of {name}")


def _spec(name: str) -> Dimension:
    if name not in DIMENSIONS:
        raise ValueError(f"unknown dimension {name!r}; one of {', '.join(DIMENSIONS)}")
    return DIMENSIONS[name]


def refit_dimension(
    ds: xr.Dataset, name: str, fit_range, min_centres: int | None = None
) -> xr.Dataset:
    """Refit one fractal dimension of a study dataset over ``fit_range``.

    Parameters
    ----------
    ds : study dataset (``granet gather``) or one ``granet analyze`` output
    name : one of :data:`DIMENSIONS`
    fit_range : (low, high), inclusive, in the units of the profile's scale (edges or d)
    min_centres : fewest centres for a mass-profile point to enter the fit (default: the
        dataset's ``min_centres`` option, else 10)

    Returns
    -------
    Dataset with ``name`` and ``name_err`` on the dataset's dims without the scale dim and, when
    the dataset has a ``seed`` dim, ``name_mean`` and ``name_sem`` over seeds (NaN ignored, as in
    the study dataset). The fit range is stored in the ``fit_range`` attribute.
    """
    spec = _spec(name)
    bounds = np.asarray(fit_range, dtype=np.float64).ravel()
    if bounds.size != 2 or not np.isfinite(bounds).all() or not 0 < bounds[0] < bounds[1]:
        raise ValueError(f"fit_range must be (low, high) with 0 < low < high, got {fit_range}")
    low, high = float(bounds[0]), float(bounds[1])
    for needed in (spec.profile, spec.centres):
        if needed is not None and needed not in ds:
            raise ValueError(f"the dataset has no {needed} to refit {name} from")
    if spec.scale not in ds.coords or spec.scale not in ds[spec.profile].dims:
        raise ValueError(f"the dataset has no {spec.scale} coordinate for {spec.profile}")
    if min_centres is None:
        min_centres = int(_option(ds, "min_centres", 10))
    profile = ds[spec.profile]
    scale = ds[spec.scale].values
    other = [d for d in profile.dims if d != spec.scale]
    values = profile.transpose(*other, spec.scale).values
    centres = (
        ds[spec.centres].transpose(*other, spec.scale).values if spec.centres is not None else None
    )
    exponent = np.full(values.shape[:-1], np.nan)
    stderr = np.full(values.shape[:-1], np.nan)
    for index in np.ndindex(*values.shape[:-1]):
        if centres is None:
            fit = box_dimension(scale, values[index], (low, high))
        else:
            fit = mass_dimension(scale, values[index], centres[index], (low, high), min_centres)
        exponent[index] = fit.exponent
        stderr[index] = fit.stderr
    coords = {d: ds[d] for d in other if d in ds.coords}
    attrs = dict(ds[name].attrs) if name in ds else {}
    attrs["fit_range"] = np.array([low, high])
    out = xr.Dataset(
        {
            name: (other, exponent, attrs),
            f"{name}_err": (
                other,
                stderr,
                {"long_name": f"standard error of {name}", "units": "1"},
            ),
        },
        coords=coords,
    )
    if "seed" in other:
        out[f"{name}_mean"], out[f"{name}_sem"] = seed_mean_sem(out[name])
    return out


def refit_table(ds: xr.Dataset, name: str, ranges=None, f: float = 0.0) -> str:
    """A Markdown table of ``name`` at threshold ``f`` for each fit range: mean ± sem over seeds.

    Rows are the (sample, N) of the dataset with a value; ``ranges`` defaults to the stored range.
    The stored range is marked with an asterisk. A non-finite or negative ``f``, and ranges over
    which every value is NaN (no row to show), are refused with a ValueError saying so.
    """
    try:
        stored = stored_fit_range(ds, name)
    except ValueError:
        if not ranges:
            raise
        stored = None  # explicit ranges need no stored one (it only earns the asterisk)
    ranges = [stored] if not ranges else [tuple(float(v) for v in r) for r in ranges]
    if not np.isfinite(f) or f < 0:
        # NaN would pass the nearest-threshold test below and pick f = 0
        raise ValueError(f"f/<F> = {f!r}: expected a finite threshold >= 0")
    if "f" not in ds.dims:
        raise ValueError("the dataset has no f dimension")
    f_values = ds["f"].values
    nearest = int(np.argmin(np.abs(f_values - f)))
    if abs(f_values[nearest] - f) > 1e-9:
        raise ValueError(f"f/<F> = {f} is not in the dataset (nearest {f_values[nearest]:g})")
    at_f = ds.isel(f=nearest)
    fits = [refit_dimension(at_f, name, r) for r in ranges]
    heads = [f"{low:g}–{high:g}" + ("*" if (low, high) == stored else "") for low, high in ranges]
    spread = (
        "seed mean ± its standard error"
        if "seed" in at_f.dims
        else "fitted value ± the fit's standard error"
    )
    rows = []
    samples = at_f["sample"].values if "sample" in at_f.dims else [None]
    sizes = at_f["N"].values if "N" in at_f.dims else [None]
    for sample in samples:
        for n in sizes:
            select = {k: v for k, v in (("sample", sample), ("N", n)) if v is not None}
            cells = []
            for fit in fits:
                part = fit.sel(select)
                if f"{name}_mean" in part:
                    mean, sem = float(part[f"{name}_mean"]), float(part[f"{name}_sem"])
                else:
                    mean, sem = float(part[name]), float(part[f"{name}_err"])
                cells.append(f"{mean:.3f} ± {sem:.3f}")
            if all(c.startswith("nan") for c in cells):
                continue  # a (sample, N) the study did not run
            label = "" if sample is None else str(sample)
            size = "" if n is None else str(int(n))
            rows.append(f"| {label} | {size} | " + " | ".join(cells) + " |")
    if not rows:
        scale = DIMENSIONS[name].scale
        values = at_f[scale].values
        shown = ", ".join(f"{low:g}–{high:g}" for low, high in ranges)
        raise ValueError(
            f"{name} at f/<F> = {f_values[nearest]:g}: every refitted value is NaN over the fit "
            f"range(s) {shown} (a fit needs 3 usable points; {scale} runs from "
            f"{values.min():g} to {values.max():g} in the dataset)"
        )
    lines = [
        f"{name} at f/<F> = {f_values[nearest]:g}, fit range over {DIMENSIONS[name].scale}"
        f" (* stored); {spread}",
        "",
        "| sample | N | " + " | ".join(heads) + " |",
        "|---|---|" + "---|" * len(heads),
    ]
    return "\n".join(lines + rows)
