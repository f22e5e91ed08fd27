"""The ``granet`` command: thin argument parsing over the library.

Each subcommand lives in its own module with two functions, ``add_parser(subparsers)`` and
``run(args) -> int``; this module only registers them. Imports are lazy so that ``granet --help``
does not pay for numba.
"""

from __future__ import annotations

import argparse
import importlib
import sys

#: subcommand name -> module under granet.cli
SUBCOMMANDS = {
    "simulate": "granet.cli.simulate",
    "analyze": "granet.cli.analyze",
    "gather": "granet.cli.study",
    "figures": "granet.cli.study",
    "refit": "granet.cli.refit",
}


def build_parser() -> argparse.ArgumentParser:
    from granet import __version__

    parser = argparse.ArgumentParser(
        prog="granet", description="Contact networks of 2D granular packings."
    )
    parser.add_argument("--version", action="version", version=f"granet {__version__}")
    subparsers = parser.add_subparsers(dest="command", required=True)
    seen = set()
    for module_name in SUBCOMMANDS.values():
        if module_name in seen:
            continue
        seen.add(module_name)
        try:
            module = importlib.import_module(module_name)
        except ModuleNotFoundError as exc:
            if exc.name != module_name:
                raise
            continue
        module.add_parser(subparsers)
    return parser


def main(argv: list[str] | None = None) -> int:
    parser = build_parser()
    args = parser.parse_args(argv)
    from granet.io import GranetFileError  # after parsing: --help needs no xarray

    try:
        return int(args.func(args) or 0)
    except (GranetFileError, ValueError, FileNotFoundError) as exc:
        print(f"granet {args.command}: error: {exc}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
