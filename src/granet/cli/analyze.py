"""``granet analyze``: every network metric of one packing over a threshold grid, to a netCDF file.

Example::

    granet analyze packing.nc -o metrics.nc --thresholds 0:3:0.05

A ``--thresholds`` text giving more than ``--max-thresholds`` values
(:data:`granet.limits.MAX_THRESHOLDS` by default) is refused from its start, stop and step, before
any value is generated or the packing is read; so is a ``--cbb-trials`` above ``--max-cbb-trials``
(:data:`granet.limits.MAX_CBB_TRIALS`), and a ``--seed`` whose box coverings would draw seeds past
2^64 - 1 or across 2^63 (:func:`granet.limits.check_seed_span`). Integers may be written ``1e5``.
"""

from __future__ import annotations

import argparse
import contextlib
import sys

from granet.cli import PROGRESS_BAR_FORMAT, calls_reported, stderr_is_terminal
from granet.limits import MAX_CBB_TRIALS, MAX_THRESHOLDS
from granet.thresholds import DEFAULT_THRESHOLD_TEXT, parse_thresholds

#: the module whose per-threshold and topology steps the progress bar follows
ANALYSIS_MODULE = "granet.network.analyze"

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
    # integers are read by granet.limits.integer_value in run (1e5 is a number; one-line refusals)
    parser.add_argument(
        "--max-thresholds",
        default=MAX_THRESHOLDS,
        help=f"most thresholds --thresholds may give (default granet.limits.MAX_THRESHOLDS = "
        f"{MAX_THRESHOLDS}; raise it on a machine with the memory and time for more)",
    )
    parser.add_argument(
        "--seed",
        default=0,
        help="seed of the box-covering orders (the coverings draw it and the next ones, which "
        "must end by 2^64 - 1 and not cross 2^63)",
    )
    parser.add_argument(
        "--cbb-trials", default=1, help="compact-box-burning realisations (minimum kept)"
    )
    parser.add_argument(
        "--max-cbb-trials",
        default=MAX_CBB_TRIALS,
        help=f"most --cbb-trials accepted (default granet.limits.MAX_CBB_TRIALS = "
        f"{MAX_CBB_TRIALS}; raise it on a machine with the time for more)",
    )
    parser.add_argument("--threads", default=1, help="worker threads (same results; default 1)")
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    from granet.cli import refuse_overwriting_input
    from granet.io import check_output_path, write_metrics
    from granet.limits import check_count, check_seed_span, integer_value
    from granet.network import analyze_packing
    from granet.network.analyze import AnalysisOptions

    seed = integer_value(args.seed, "--seed")
    max_thresholds = integer_value(args.max_thresholds, "--max-thresholds")
    if max_thresholds < 1:
        raise ValueError(f"--max-thresholds must be a positive integer, got {max_thresholds}")
    max_cbb_trials = integer_value(args.max_cbb_trials, "--max-cbb-trials")
    if max_cbb_trials < 1:
        raise ValueError(f"--max-cbb-trials must be a positive integer, got {max_cbb_trials}")
    cbb_trials = integer_value(args.cbb_trials, "--cbb-trials")
    if cbb_trials >= 1:  # below 1: refused by analyze_packing's own check, naming cbb_trials
        check_count(cbb_trials, max_cbb_trials, "--cbb-trials", "--max-cbb-trials")
    threads = integer_value(args.threads, "--threads")
    defaults = AnalysisOptions()
    # the coverings draw seed, seed + 1, ... (greedy orders and CBB realisations)
    draws = max(cbb_trials, defaults.cbb_min_trials, defaults.greedy_orders, 1)
    check_seed_span(seed, draws, "--seed", "the box coverings")
    # the grid first: a refused --thresholds text costs nothing, not even reading the packing
    thresholds = parse_thresholds(args.thresholds, max_thresholds, "--max-thresholds")
    refuse_overwriting_input(args.packing, args.output)
    check_output_path(args.output, "-o")
    bar = AnalysisProgress(args.packing, thresholds) if stderr_is_terminal() else None
    try:
        with bar.watching() if bar is not None else contextlib.nullcontext():
            metrics = analyze_packing(
                args.packing, thresholds, seed=seed, cbb_trials=cbb_trials, threads=threads
            )
        write_metrics(metrics, args.output)
        if bar is not None:
            bar.done()
    finally:
        if bar is not None:
            bar.close()
    return 0


class AnalysisProgress:
    """A tqdm bar on stderr over the thresholds of one analysis, then the persistence diagrams.

    Thresholds with the same edge count have one network, computed once: the bar advances by
    all of them when it is done."""

    def __init__(self, packing: str, thresholds):
        from collections import Counter

        import numpy as np
        from tqdm import tqdm

        from granet.network.graph import bulk_contacts

        # the networks granet.network.analyze_packing computes, one per distinct edge count
        contacts = bulk_contacts(packing)
        self.thresholds_of = Counter(
            int(np.count_nonzero(contacts.edge_mask(value))) for value in thresholds
        )
        self.bar = tqdm(
            total=len(thresholds),
            desc=f"analyze {packing}",
            unit="thresholds",
            file=sys.stderr,
            leave=True,
            bar_format=PROGRESS_BAR_FORMAT,
        )

    def network_done(self, result, contacts, network, *args) -> None:
        self.bar.update(self.thresholds_of.get(network.n_edges, 0))

    def topology_started(self, *args) -> None:
        self.bar.set_postfix_str("persistence diagrams")

    @contextlib.contextmanager
    def watching(self):
        with (
            calls_reported(ANALYSIS_MODULE, "_threshold_metrics", after=self.network_done),
            calls_reported(ANALYSIS_MODULE, "_topology_metrics", before=self.topology_started),
        ):
            yield
        self.bar.set_postfix_str("writing")

    def done(self) -> None:
        self.bar.set_postfix_str("done")

    def close(self) -> None:
        self.bar.close()
