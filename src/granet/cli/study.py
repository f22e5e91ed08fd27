"""``granet gather`` and ``granet figures``: the study dataset and the paper's ten figures.

Examples::

    granet gather results/metrics/*/*/*/*.nc -o results/dataset.nc --config config.yaml
    granet figures results/dataset.nc --packing results/packings/A/N2048/seed0.nc -o results/figures
"""

from __future__ import annotations

import argparse
import contextlib
import sys
from pathlib import Path

from granet.cli import PROGRESS_BAR_FORMAT, calls_reported, stderr_is_terminal

#: the module whose file reads and diagram distances the progress bar of gather follows
GATHER_MODULE = "granet.study.dataset"


def add_parser(subparsers) -> None:
    """Register both subcommands of this module."""
    gather = subparsers.add_parser(
        "gather",
        help="combine metric files into the study dataset",
        description="Combine metric blocks (or granet analyze outputs) into one dataset indexed "
        "by sample, N, seed and f/<F>, with seed means and standard errors.",
    )
    gather.add_argument("metrics", nargs="+", help="metric files (netCDF)")
    gather.add_argument("-o", "--output", required=True, help="dataset file to write (netCDF)")
    gather.add_argument(
        "--config",
        help="study config (YAML): checked against the metric files and stored in the dataset",
    )
    gather.set_defaults(func=run)

    figures = subparsers.add_parser(
        "figures",
        help="the paper's ten figures from the study dataset",
        description="Draw fig01..fig10 (PNG and PDF) from a study dataset and one packing.",
    )
    figures.add_argument("dataset", help="study dataset written by granet gather")
    figures.add_argument("--packing", required=True, help="packing file drawn in Fig. 1")
    figures.add_argument("-o", "--output", required=True, help="folder for the figures")
    figures.add_argument(
        "--reference-sample", default="A", help="sample of the size comparisons (default A)"
    )
    figures.add_argument(
        "--format",
        action="append",
        dest="formats",
        choices=("png", "pdf", "svg"),
        help="file format, repeatable (default: png and pdf)",
    )
    figures.set_defaults(func=run)


def run(args: argparse.Namespace) -> int:
    """Run ``granet gather`` or ``granet figures``; returns the exit status."""
    if args.command == "gather":
        from granet.cli import read_yaml, refuse_overwriting_input
        from granet.io import check_output_path
        from granet.study.dataset import gather, write_dataset

        for path in args.metrics:
            refuse_overwriting_input(path, args.output)
        check_output_path(args.output, "-o")
        # an empty config file means no config, as before
        config = (read_yaml(args.config, "--config") or None) if args.config else None
        bar = GatherProgress(len(args.metrics)) if stderr_is_terminal() else None
        try:
            with bar.watching() if bar is not None else contextlib.nullcontext():
                dataset = gather(args.metrics, config)
            write_dataset(dataset, args.output)
            if bar is not None:
                bar.done()
        finally:
            if bar is not None:
                bar.close()
        print(f"wrote {args.output}: {dict(dataset.sizes)}")
        return 0
    from granet.figures import load_study_dataset, make_figures
    from granet.io import check_output_folder, load_packing, special_file_kind

    if Path(args.output).exists() and not Path(args.output).is_dir():
        kind = special_file_kind(args.output) or "file"
        raise ValueError(f"-o {args.output}: is a {kind}, expected a folder for the figures")
    check_output_folder(args.output, "-o")
    # both inputs are read before anything is drawn: a wrong file costs no figure
    written = make_figures(
        load_study_dataset(args.dataset),
        load_packing(args.packing),
        args.output,
        reference_sample=args.reference_sample,
        formats=tuple(args.formats or ("png", "pdf")),
    )
    print(f"wrote {len(written)} files to {args.output}")
    return 0


class GatherProgress:
    """A tqdm bar on stderr over the metric files gathered: one step per file read, then the
    combination (seed statistics, the distances between persistence diagrams)."""

    def __init__(self, n_files: int):
        from tqdm import tqdm

        self.bar = tqdm(
            total=n_files,
            desc="gather",
            unit="files",
            file=sys.stderr,
            leave=True,
            bar_format=PROGRESS_BAR_FORMAT,
        )

    def file_read(self, *args) -> None:
        self.bar.update(1)
        if self.bar.n == self.bar.total:
            self.bar.set_postfix_str("combining")

    def distances_started(self, *args, **kwargs) -> None:
        self.bar.set_postfix_str("persistence-diagram distances")

    @contextlib.contextmanager
    def watching(self):
        with (
            calls_reported(GATHER_MODULE, "load_block", after=self.file_read),
            calls_reported(GATHER_MODULE, "diagram_distances", before=self.distances_started),
        ):
            yield
        self.bar.set_postfix_str("writing")

    def done(self) -> None:
        self.bar.set_postfix_str("done")

    def close(self) -> None:
        self.bar.close()
