"""``granet plot``: one packing's force network at a threshold, as a figure file.

Example::

    granet plot packing.nc --threshold 1 -o network.png

The drawing is that of Fig. 1 (:func:`granet.figures.draw_force_network`): the discs faintly, wall
grains darker, and a line between the centres of every bulk–bulk contact with F > f <F>, of
width proportional to the normal force; a periodic cell is drawn as its box, each contact through
the boundary from both discs towards the other's nearest image. The format follows the suffix of
``-o`` (.png, .pdf or .svg); the file is written under a temporary name and renamed into place.
"""

from __future__ import annotations

import argparse
import math
from pathlib import Path

#: figure formats ``-o`` may name, by suffix
FORMATS = ("png", "pdf", "svg")
#: the widest line --line-width may ask for [points]: wider covers the packing
MAX_LINE_WIDTH = 50.0
#: resolutions --dpi accepts: below, a disc is a pixel or two; above, the pixels of one figure
#: take gigabytes
DPI_RANGE = (10, 1200)


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "plot",
        help="draw a packing's force network at a threshold (PNG, PDF or SVG)",
        description="Draw the force network of one packing at f/<F> = --threshold, as Fig. 1: "
        "a line between the centres of each bulk-bulk contact with F > f <F>, width "
        "proportional to the force, wall grains in another colour.",
    )
    parser.add_argument("packing", help="packing file (granet simulate or granet import)")
    parser.add_argument(
        "--threshold",
        default="0",
        help="f/<F>: draw the contacts whose normal force exceeds f <F> (default 0: every "
        "bulk-bulk contact)",
    )
    parser.add_argument(
        "-o", "--output", required=True, help="figure file to write (.png, .pdf or .svg)"
    )
    parser.add_argument("--dpi", default="150", help="resolution of a PNG (default 150)")
    parser.add_argument(
        "--line-width",
        default=None,
        help="width of the line of the largest force, in points (default: 2.5 for 2000 bulk "
        "grains, scaled as 1/sqrt(N), at most 4)",
    )
    parser.set_defaults(func=run)
    return parser


def parse_threshold(text: str) -> float:
    """The one f/<F> of ``--threshold``: a number >= 0 and at most granet.limits.MAX_THRESHOLD
    (the bounds of granet analyze's thresholds). Raises ValueError naming the option."""
    from granet.thresholds import parse_thresholds

    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not (value >= 0 and math.isfinite(value)):
        raise ValueError(f"--threshold {text!r}: expected one number f/<F> >= 0")
    try:
        parse_thresholds(value)
    except ValueError as exc:
        raise ValueError(f"--threshold {text!r}: {exc}") from None
    return value


def _number(text: str, option: str, accepted, expected: str) -> float:
    """``text`` as a number for which ``accepted`` holds; else ValueError naming the option."""
    try:
        value = float(text)
    except ValueError:
        value = float("nan")
    if not accepted(value):
        raise ValueError(f"{option} {text!r}: expected {expected}")
    return value


def run(args) -> int:
    from granet.cli import refuse_overwriting_input
    from granet.io import check_output_path, load_packing

    threshold = parse_threshold(args.threshold)
    low, high = DPI_RANGE
    dpi = _number(args.dpi, "--dpi", lambda v: low <= v <= high, f"a number from {low} to {high}")
    line_width = None
    if args.line_width is not None:
        line_width = _number(
            args.line_width,
            "--line-width",
            lambda v: 0 < v <= MAX_LINE_WIDTH,
            f"a number of points above 0, at most {MAX_LINE_WIDTH:g}",
        )
    output = Path(args.output)
    fmt = output.suffix.lower().lstrip(".")
    if fmt not in FORMATS:
        raise ValueError(
            f"-o {args.output}: the suffix names no figure format, expected "
            + ", ".join(f".{name}" for name in FORMATS)
        )
    refuse_overwriting_input(args.packing, args.output)
    check_output_path(args.output, "-o")
    packing = load_packing(args.packing)

    from granet.figures import draw_force_network, new_figure, save_figure

    figure = new_figure(6.0, 6.0)
    ax = figure.add_subplot()
    drawn, available = draw_force_network(ax, packing, threshold, line_width)
    ax.set_title(
        f"force network at f/<F> = {threshold:g}: {drawn} of {available} bulk–bulk contacts, "
        "line width ∝ normal force",
        fontsize=9,
    )
    save_figure(figure, output, dpi)
    print(
        f"wrote {args.output}: {drawn} of {available} bulk-bulk contacts at f/<F> = {threshold:g}"
    )
    return 0
