"""``granet verify``: whether the current code reproduces a study's stored results.

Examples::

    granet verify study A:512 D:2048:7 C:2048:3
    granet verify calibration P3000_u0.05 P1000_u0.05
    granet verify tradeoff paper:A:512 fast:C:2048 --seeds 0
    granet verify tradeoff --contract

Each reruns part of a study in a temporary folder and compares the stored files by the rule of
granet.reproducibility (granet.study.verify holds the checks). Exit status 0: everything
reproduced; 1: something differs (the lines say what); 2: bad input (an unknown study, setting
or case, a missing results file), one line.
"""

from __future__ import annotations

import argparse
from typing import Any

#: exit status when a check ran and found a difference
EXIT_DIFFERENT = 1

STUDY_HELP = """\
The first argument is a (sample, N) whose first seed block is regenerated whole: every packing
of it simulated again with the config's parameters and compared, array by array and attribute
by attribute (timings and the commit left out), with RESULTS/packings/<sample>/N<N>/seed<k>.nc;
then its metric blocks (every threshold batch) computed from the regenerated packings and
compared with RESULTS/metrics/<sample>/N<N>/block0/f<batch>.nc and with the same cells of
RESULTS/dataset.nc: bit for bit, except the values granet.reproducibility names exact only to
rounding across machines (fits, diagram distances), which must agree to its relative tolerance.
Further sample:N:seed arguments regenerate single packings. An attribute a stored packing does
not record (written by a version without that knob) is listed, not counted as a difference."""

CALIBRATION_HELP = """\
Each named grid setting's point (sample A at N = 1024 by default, every seed) is simulated and
analysed again with the calibration grid and the study config, and compared with
RESULTS/calibration/points/<setting>/<sample>/N<N>.nc and RESULTS/calibration/blocks/... of a
run of `snakemake --cores 2 calibration` (kept on the machine that ran it, not committed):
every point variable but the timings, and every variable of the metric block, by the rule of
granet.reproducibility."""

TRADEOFF_HELP = """\
Recomputes the given setting:sample:N points for the given seeds and compares every quantity,
the step count and the jammed flag with RESULTS/tradeoff/points/<setting>/<sample>/N<N>.nc
(with the point's slice of the trade dataset where the point file is not kept): bit for bit,
except the fitted dimensions, which granet.reproducibility names exact only to rounding across
machines and which must agree to its relative tolerance. The parameters and thresholds are those
the dataset records (its design attribute: paper's parameters per sample and each setting's
changes), so the check is of the code, whatever the grid or config.yaml say now; where the
current grid resolves a point to other parameters, that is printed too. --contract compares
every preset contract of the config with the one the dataset measures. When an engine change
only refactors (all identical), the points can be marked up to date with `snakemake --touch`
instead of a full rerun."""

EXIT_HELP = "exit status: 0 reproduced, 1 something differs, 2 bad input"


def add_parser(subparsers) -> None:
    """Register ``granet verify`` and its three studies."""
    parser = subparsers.add_parser(
        "verify",
        help="check that the current code reproduces a study's stored results",
        description="Rerun part of a study in a temporary folder and compare with its stored "
        "results: study (packings, metric blocks, dataset.nc), calibration (protocol-scan "
        "points) or tradeoff (trade-study points, preset contracts).",
        epilog=EXIT_HELP,
    )
    studies = parser.add_subparsers(dest="study", required=True, metavar="STUDY")

    def add_study(name: str, help: str, description: str) -> argparse.ArgumentParser:
        """One study's parser with the options every study takes (--config, --results)."""
        study = studies.add_parser(
            name,
            help=help,
            description=description,
            epilog=EXIT_HELP,
            formatter_class=argparse.RawDescriptionHelpFormatter,
        )
        study.add_argument(
            "--config", default="config.yaml", help="study config (default config.yaml)"
        )
        study.add_argument(
            "--results", help="results folder (default: the config's workflow.results, results)"
        )
        return study

    study = add_study(
        "study", "the main study: packings, metric blocks and dataset.nc of one seed block",
        STUDY_HELP,
    )  # fmt: skip
    study.add_argument("block", help="sample:N whose first seed block is regenerated, e.g. A:512")
    study.add_argument("packings", nargs="*", help="further sample:N:seed packings")

    calibration = add_study("calibration", "points of the protocol scan", CALIBRATION_HELP)
    calibration.add_argument("settings", nargs="+", help="grid settings, e.g. P3000_u0.05")
    calibration.add_argument("--sample", default="A", help="sample of the points (default A)")
    calibration.add_argument("--n", type=int, default=1024, help="N of the points (default 1024)")
    calibration.add_argument(
        "--grid",
        help="calibration grid (default: the config's studies.calibration, "
        "config/calibration.yaml)",
    )

    tradeoff = add_study(
        "tradeoff", "trade-study points and the preset contracts of config.yaml", TRADEOFF_HELP
    )
    tradeoff.add_argument("points", nargs="*", help="setting:sample:N, e.g. paper:A:512")
    tradeoff.add_argument(
        "--seeds", type=int, nargs="+", default=[0], help="seeds recomputed (default 0)"
    )
    tradeoff.add_argument(
        "--grid", help="current grid (default: the config's studies.tradeoff, config/tradeoff.yaml)"
    )
    tradeoff.add_argument(
        "--dataset", help="trade dataset (default RESULTS/tradeoff.nc: results/tradeoff.nc)"
    )
    tradeoff.add_argument("--contract", action="store_true", help="check config.yaml's contracts")
    parser.set_defaults(func=run)


def parse_spec(text: str, fields: tuple[str, ...], example: str) -> tuple[Any, ...]:
    """``text`` split at ``:`` into ``fields`` (a field named ``N`` or ``seed`` an integer >= 0
    for seeds, >= 1 for N); ValueError naming the argument otherwise.

    The returned tuple holds an int for each ``N`` or ``seed`` field and a str for the others
    (typed ``Any`` per item, because which is which depends on ``fields``)."""
    parts = text.split(":")
    form = ":".join(fields)
    if len(parts) != len(fields) or not all(part.strip() for part in parts):
        raise ValueError(f"{text!r}: expected {form}, e.g. {example}")
    values: list[int | str] = []
    for field, part in zip(fields, parts, strict=True):
        if field in ("N", "seed"):
            smallest = 1 if field == "N" else 0
            try:
                number = int(part)
            except ValueError:
                number = None
            if number is None or number < smallest:
                raise ValueError(
                    f"{text!r}: {field} {part!r} is not an integer >= {smallest} "
                    f"(expected {form}, e.g. {example})"
                )
            values.append(number)
        else:
            values.append(part)
    return tuple(values)


def _mapping(path: str, option: str) -> dict:
    """The YAML mapping of ``path`` (ValueError naming ``option`` for anything else)."""
    from granet.cli import read_yaml

    content = read_yaml(path, option)
    if not isinstance(content, dict):
        raise ValueError(f"{option} {path}: expected a mapping at the top level")
    return content


def run(args: argparse.Namespace) -> int:
    """Run ``granet verify <study>``; returns the exit status."""
    from granet.study import verify

    config = _mapping(args.config, "--config")
    if args.study == "study":
        block = parse_spec(args.block, ("sample", "N"), "A:512")
        packings = [parse_spec(p, ("sample", "N", "seed"), "D:2048:7") for p in args.packings]
        reproduced = verify.verify_study(config, block, packings, args.results)
    elif args.study == "calibration":
        from granet.study.config import study_file

        if args.n < 1:
            raise ValueError(f"--n {args.n}: expected a number of grains >= 1")
        grid_path = args.grid if args.grid is not None else study_file(config, "calibration")
        grid = _mapping(grid_path, "--grid")
        reproduced = verify.verify_calibration(
            grid, config, args.settings, args.sample, args.n, args.results
        )
    else:
        points = [parse_spec(p, ("setting", "sample", "N"), "paper:A:512") for p in args.points]
        if any(seed < 0 for seed in args.seeds):
            raise ValueError(f"--seeds {args.seeds}: expected seeds >= 0")
        reproduced = verify.verify_tradeoff(
            config,
            points,
            args.seeds,
            args.contract,
            args.dataset,
            args.grid,
            args.results,
            args.config,
        )
    return 0 if reproduced else EXIT_DIFFERENT
