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


def run(args: argparse.Namespace) -> int:
    from granet.refit import refit_table
    from granet.study.dataset import open_dataset

    ds = open_dataset(args.dataset)
    print(refit_table(ds, args.dimension, args.ranges, args.f))
    return 0
