"""``granet refit``: a fractal dimension of the study dataset refitted over other fit ranges.

Example::

    granet refit results/dataset.nc --dimension box_dimension --range 2 10 --range 3 16 --f 0
"""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> None:
    parser = subparsers.add_parser(
        "refit",
        help="refit a fractal dimension of the study dataset over other ranges",
        description="Refit d_B or d_M from the profiles stored in the study dataset, over one or "
        "more fit ranges, and print the seed mean and standard error per sample and N.",
    )
    parser.add_argument("dataset", help="study dataset (granet gather) or a granet analyze output")
    parser.add_argument(
        "--dimension",
        default="box_dimension",
        help="box_dimension, box_dimension_cbb, mass_dimension, mass_dimension_all or "
        "mass_dimension_chemical (default box_dimension)",
    )
    parser.add_argument(
        "--range",
        dest="ranges",
        nargs=2,
        type=float,
        action="append",
        metavar=("LOW", "HIGH"),
        help="inclusive fit range; repeat for several (default: the stored one)",
    )
    parser.add_argument("--f", type=float, default=0.0, help="threshold f/<F> (default 0)")
    parser.set_defaults(func=run)


#: what a granet file of another kind is, for the refusal (granet_kind -> description)
OTHER_KINDS = {
    "granet-packing": "a packing, written by granet simulate or granet import",
    "granet-calibration": "a calibration dataset",
    "granet-calibration-point": "a calibration point",
    "granet-percolation": "a percolation dataset",
    "granet-percolation-point": "a percolation point",
    "granet-tradeoff": "a trade-study dataset",
    "granet-tradeoff-point": "a trade-study point",
}

#: what granet refit reads, named in every refusal of its input
READS = "granet refit reads the study dataset (granet gather) or a granet analyze output"


def open_refit_input(path: str):
    """The dataset of ``path`` in memory, refusing (ValueError, one line) what granet refit cannot
    read with what the file is: missing, a directory, a device or FIFO, empty, a text file or
    another binary format, a granet file of another kind (a packing, ...). A netCDF file without a
    ``granet_kind`` attribute is read (the checks of granet.refit name what it lacks)."""
    from pathlib import Path

    import xarray as xr

    from granet.cli import check_input_file
    from granet.io import METRICS_KIND
    from granet.study.dataset import DATASET_KIND

    source = Path(path)
    if not source.exists():
        raise FileNotFoundError(f"{path}: no such file")
    if source.is_dir():
        raise ValueError(f"{path}: is a directory, not a netCDF file; {READS}")
    check_input_file(source, "dataset")  # a device or FIFO: opening it may block
    try:
        with xr.open_dataset(source, engine="netcdf4") as ds:
            ds = ds.load()
    except Exception:  # netCDF4 and xarray raise OSError, ValueError, RuntimeError variants
        raise ValueError(f"{path}: {_describe(source)}; {READS}") from None
    kind = ds.attrs.get("granet_kind")
    if kind is not None and kind not in (DATASET_KIND, METRICS_KIND):
        what = OTHER_KINDS.get(str(kind), f"a {kind} file")
        raise ValueError(f"{path}: {what} (granet_kind {kind!r}), not a study dataset; {READS}")
    return ds


def _describe(path) -> str:
    """What a file that netCDF cannot open looks like: empty, text (with its first line) or some
    other binary content."""
    with open(path, "rb") as handle:
        head = handle.read(4096)
    if not head:
        return "an empty file, not netCDF"
    if head.startswith(b"\x89HDF") or head[:3] == b"CDF":
        return "a truncated or damaged netCDF file"
    try:
        text = head.decode("utf-8-sig")
    except UnicodeDecodeError:
        return "a binary file of another format, not netCDF"
    first = text.strip().splitlines()[0].strip() if text.strip() else ""
    shown = first if len(first) <= 40 else first[:40] + "..."
    return f"a text file (first line {shown!r}), not netCDF"


def run(args: argparse.Namespace) -> int:
    import math

    from granet.refit import refit_table

    if not math.isfinite(args.f) or args.f < 0:
        raise ValueError(f"--f {args.f!r}: expected a threshold f/<F>, a finite number >= 0")
    ds = open_refit_input(args.dataset)
    print(refit_table(ds, args.dimension, args.ranges, args.f))
    return 0
