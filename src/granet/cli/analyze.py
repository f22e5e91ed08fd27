"""``granet analyze``: every network metric of one packing over a threshold grid, to a netCDF file.

Example::

    granet analyze packing.nc -o metrics.nc --thresholds 0:3:0.05
"""

from __future__ import annotations

import argparse

import numpy as np


def parse_threshold_list(text: str) -> np.ndarray:
    """Parse ``start:stop:step`` (stop included) or a comma list ``0,0.5,1`` into f/<F> values.

    The range form gives ``start + i * step`` for i = 0, 1, ... while the value is <= stop (to
    within 1e-9 step), rounded to 12 decimals so that 0:3:0.05 gives exactly 0.05, 0.1, ...
    """
    text = text.strip()
    if not text:
        raise ValueError("empty --thresholds")
    if ":" in text:
        parts = text.split(":")
        if len(parts) != 3:
            raise ValueError(f"--thresholds {text!r}: expected start:stop:step")
        try:
            start, stop, step = (float(p) for p in parts)
        except ValueError:
            raise ValueError(
                f"--thresholds {text!r}: start, stop and step must be numbers"
            ) from None
        if not (np.isfinite(start) and np.isfinite(stop) and np.isfinite(step)) or step <= 0:
            raise ValueError(f"--thresholds {text!r}: step must be positive and values finite")
        if stop < start:
            raise ValueError(f"--thresholds {text!r}: stop is below start")
        count = int(np.floor((stop - start) / step + 1e-9)) + 1
        return np.round(start + step * np.arange(count), 12)
    try:
        return np.asarray([float(p) for p in text.split(",")], dtype=np.float64)
    except ValueError:
        raise ValueError(f"--thresholds {text!r}: expected numbers separated by commas") from None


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
        default="0:3:0.05",
        help="f/<F> values: start:stop:step (stop included) or a comma list (default 0:3:0.05)",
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
    refuse_overwriting_input(args.packing, args.output)
    check_output_path(args.output, "-o")
    thresholds = parse_threshold_list(args.thresholds)
    metrics = analyze_packing(
        args.packing, thresholds, seed=args.seed, cbb_trials=args.cbb_trials, threads=args.threads
    )
    write_metrics(metrics, args.output)
    return 0
