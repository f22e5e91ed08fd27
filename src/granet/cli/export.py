"""``granet export``: a packing's network as GraphML, or the packing as a LAMMPS data file.

Examples::

    granet export packing.nc --graphml network.graphml --threshold 1
    granet export packing.nc --lammps-data packing.data
    granet export packing.nc --lammps-data packing.data --renumber-atoms
"""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "export",
        help="a packing's network as GraphML, or the packing as a LAMMPS data file",
        description="Export a packing file: the contact network at f/<F> = --threshold as "
        "GraphML, and/or the discs as a LAMMPS atom_style sphere data file.",
    )
    parser.add_argument("packing", help="packing file (granet simulate or granet import)")
    parser.add_argument("--graphml", help="GraphML file of the network to write")
    parser.add_argument(
        "--threshold", type=float, default=0.0, help="f/<F> of the GraphML network (default 0)"
    )
    parser.add_argument("--lammps-data", help="LAMMPS data file (atom_style sphere) to write")
    parser.add_argument(
        "--renumber-atoms",
        action="store_true",
        help="--lammps-data: atom ids 1..N in grain order, not the packing's particle ids",
    )
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    from granet.cli import refuse_overwriting_input, refuse_same_output
    from granet.io import check_output_path, load_packing
    from granet.thresholds import parse_thresholds

    if args.graphml is None and args.lammps_data is None:
        raise ValueError("nothing to export: give --graphml and/or --lammps-data")
    if args.renumber_atoms and args.lammps_data is None:
        raise ValueError("--renumber-atoms is for --lammps-data")
    outputs = [(args.graphml, "--graphml"), (args.lammps_data, "--lammps-data")]
    refuse_same_output(outputs)
    for path, option in outputs:
        if path is not None:
            refuse_overwriting_input(args.packing, path, option)
            check_output_path(path, option)
    # the bounds granet analyze applies to its thresholds (granet.limits.MAX_THRESHOLD among them)
    try:
        parse_thresholds(args.threshold)
    except ValueError as exc:
        raise ValueError(f"--threshold {args.threshold!r}: {exc}") from None
    packing = load_packing(args.packing)
    if args.graphml is not None:
        from granet.interop.graphml import write_graphml

        write_graphml(packing, args.graphml, args.threshold)
    if args.lammps_data is not None:
        from granet.interop.lammps import write_lammps_data

        write_lammps_data(packing, args.lammps_data, renumber=args.renumber_atoms)
    return 0
