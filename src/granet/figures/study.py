"""Every figure of the study from its dataset: :func:`make_figures` writes the paper's ten
(:mod:`granet.figures.paper`) and those beyond it (:mod:`granet.figures.beyond`);
:func:`load_study_dataset` reads the dataset with the checks a user's file needs."""

from __future__ import annotations

import os
from collections.abc import Sequence
from pathlib import Path

import xarray as xr

from granet.figures.base import save_figure
from granet.figures.beyond import (
    RIGIDITY_FIGURE_VARIABLES,
    TOPOLOGY_FIGURE_VARIABLES,
    figure_rigidity,
    figure_topology,
)
from granet.figures.curves import run_samples
from granet.figures.paper import DATASET_FIGURES, figure01, figure_dimension_estimators
from granet.io import METRICS_KIND, PACKING_KIND, GranetFileError, load_packing, open_checked
from granet.study.dataset import DATASET_KIND

__all__ = ["STUDY_DATASET_DIMS", "STUDY_DATASET_VARIABLES", "load_study_dataset", "make_figures"]

#: dims and variables the figures read from a study dataset
STUDY_DATASET_DIMS = ("sample", "N", "seed", "f")
STUDY_DATASET_VARIABLES = ("run",)

#: what to do instead, for the granet files that are not a study dataset
_INSTEAD = {
    PACKING_KIND: "give a packing as --packing",
    METRICS_KIND: "combine metric files into a dataset with granet gather first",
}


def load_study_dataset(path: str | os.PathLike) -> xr.Dataset:
    """The study dataset in file ``path`` (``granet gather``), fully in memory.

    Read with the checks of :func:`granet.io.open_checked` (missing, a directory, empty, not
    netCDF). A granet file of another kind (a packing, a metrics file) is refused saying what it
    is; a file with no ``granet_kind`` is read if it has the dims and variables the figures
    use (:data:`STUDY_DATASET_DIMS`, :data:`STUDY_DATASET_VARIABLES`). Raises GranetFileError.
    """
    ds = open_checked(path)
    kind = ds.attrs.get("granet_kind")
    if kind == DATASET_KIND:
        return ds
    expected = f"expected a study dataset ({DATASET_KIND}, written by granet gather)"
    if kind is not None:
        instead = f": {_INSTEAD[kind]}" if kind in _INSTEAD else ""
        raise GranetFileError(f"{path}: is a {kind} file, {expected}{instead}")
    lacking = [name for name in STUDY_DATASET_DIMS if name not in ds.dims]
    lacking += [name for name in STUDY_DATASET_VARIABLES if name not in ds]
    if lacking:
        raise GranetFileError(
            f"{path}: is a netCDF file without granet_kind that lacks {', '.join(lacking)}, "
            f"{expected}"
        )
    return ds


def make_figures(
    dataset: xr.Dataset | str | os.PathLike,
    packing: xr.Dataset | str | os.PathLike,
    outdir: str | os.PathLike,
    reference_sample: str = "A",
    formats: Sequence[str] = ("png", "pdf"),
    dpi: int = 150,
) -> list[Path]:
    """Write ``fig01`` … ``fig10`` in each format to ``outdir``, and, beyond the paper,
    ``topology`` (:func:`figure_topology`) and ``rigidity`` (:func:`figure_rigidity`) when the
    dataset holds their variables.

    Parameters
    ----------
    dataset : the study dataset (:func:`granet.study.dataset.gather`) or its file
    packing : the packing drawn in Fig. 1, or its file (``granet.io`` packing format)
    outdir : output folder (created)
    reference_sample : the paper's "sample A" (panels that compare sizes)
    formats : file formats, e.g. ("png", "pdf")
    dpi : resolution of raster formats

    Returns
    -------
    The paths written, in figure order.
    """
    if not isinstance(dataset, xr.Dataset):
        dataset = load_study_dataset(dataset)
    if not isinstance(packing, xr.Dataset):
        packing = load_packing(packing)
    if reference_sample not in run_samples(dataset):
        raise ValueError(
            f"reference sample {reference_sample!r} is not in the dataset "
            f"(samples: {', '.join(run_samples(dataset))})"
        )
    outdir = Path(outdir)
    figures = {1: figure01(packing)}
    figures.update(
        {number: make(dataset, reference_sample) for number, make in DATASET_FIGURES.items()}
    )
    written = []
    for number in sorted(figures):
        for fmt in formats:
            written.append(save_figure(figures[number], outdir / f"fig{number:02d}.{fmt}", dpi))
    if all(name in dataset for name in TOPOLOGY_FIGURE_VARIABLES):
        topology = figure_topology(dataset, reference_sample)
        for fmt in formats:
            written.append(save_figure(topology, outdir / f"topology.{fmt}", dpi))
    estimators = figure_dimension_estimators(dataset, reference_sample)
    for fmt in formats:
        written.append(save_figure(estimators, outdir / f"dimensions.{fmt}", dpi))
    if all(name in dataset for name in RIGIDITY_FIGURE_VARIABLES):
        rigid = figure_rigidity(dataset, reference_sample)
        for fmt in formats:
            written.append(save_figure(rigid, outdir / f"rigidity.{fmt}", dpi))
    return written
