"""``granet analyze``: every network metric of one packing over a threshold grid, to a netCDF file.

Example::

    granet analyze packing.nc -o metrics.nc --thresholds 0:3:0.05

A ``--thresholds`` text giving more than ``--max-thresholds`` values
(:data:`granet.limits.MAX_THRESHOLDS` by default) is refused from its start, stop and step, before
any value is generated or the packing is read.
"""

from __future__ import annotations

import argparse

from granet.limits import MAX_THRESHOLDS
from granet.thresholds import DEFAULT_THRESHOLD_TEXT, parse_thresholds

#: the CLI's name for the one threshold parser (text form ``start:stop:step`` or ``0,0.5,1``)
parse_threshold_list = parse_thresholds


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "analyze",
        help="network metrics of a packing over force thresholds",
        description="Contact-network metrics of one packing as functions of f/<F>.",
    )
    parser.add_argument("packing", help="packing file written by granet simulate")
    parser.add_argument("-o", "--output", required=True, help="metrics file to write (netCDF)")
    parser.add_argument(
        "--thresholds",
        default=DEFAULT_THRESHOLD_TEXT,
        help="f/<F> values: start:stop:step (stop included) or a comma list "
        f"(default {DEFAULT_THRESHOLD_TEXT})",
    )
    parser.add_argument(
        "--max-thresholds",
        type=int,
        default=MAX_THRESHOLDS,
        help=f"most thresholds --thresholds may give (default granet.limits.MAX_THRESHOLDS = "
        f"{MAX_THRESHOLDS}; raise it on a machine with the memory and time for more)",
    )
    parser.add_argument("--seed", type=int, default=0, help="seed of the box-covering orders")
    parser.add_argument(
        "--cbb-trials", type=int, default=1, help="compact-box-burning realisations (minimum kept)"
    )
    parser.add_argument(
        "--threads", type=int, default=1, help="worker threads (same results; default 1)"
    )
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    from granet.cli import refuse_overwriting_input
    from granet.io import check_output_path, write_metrics
    from granet.limits import check_seed
    from granet.network import analyze_packing

    check_seed(args.seed, "--seed")
    if args.max_thresholds < 1:
        raise ValueError(f"--max-thresholds must be a positive integer, got {args.max_thresholds}")
    # the grid first: a refused --thresholds text costs nothing, not even reading the packing
    thresholds = parse_thresholds(args.thresholds, args.max_thresholds, "--max-thresholds")
    refuse_overwriting_input(args.packing, args.output)
    check_output_path(args.output, "-o")
    metrics = analyze_packing(
        args.packing, thresholds, seed=args.seed, cbb_trials=args.cbb_trials, threads=args.threads
    )
    write_metrics(metrics, args.output)
    return 0
