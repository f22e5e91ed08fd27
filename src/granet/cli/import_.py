"""``granet import``: a packing file from CSV tables or LAMMPS dumps.

Examples::

    granet import --format csv --particles P.csv --contacts C.csv -o packing.nc
    granet import --format csv --particles P.csv --contacts C.csv --box 0 40 0 40 --periodic \\
        -o packing.nc
    granet import --format lammps --particles atoms.dump --contacts contacts.dump -o packing.nc
    granet import --format lammps --particles atoms.dump --contacts contacts.dump \\
        --wall-type 2 -o packing.nc
    granet import --format lammps --particles atoms.dump --contacts contacts.dump \\
        --friction 0.5 -o packing.nc

The formats are described in docs/interop.md (and :mod:`granet.interop`).
"""

from __future__ import annotations

import argparse


def add_parser(subparsers) -> argparse.ArgumentParser:
    parser = subparsers.add_parser(
        "import",
        help="a packing file from CSV tables or LAMMPS dumps",
        description="Write a granet packing file from another code's or an experiment's "
        "particles and contacts (see docs/interop.md).",
    )
    parser.add_argument("--format", required=True, choices=("csv", "lammps"))
    parser.add_argument(
        "--particles",
        required=True,
        help="csv: id,x,y,radius[,wall]; lammps: dump custom with id x y radius (and type "
        "for --wall-type)",
    )
    parser.add_argument(
        "--contacts",
        required=True,
        help="csv: i,j,normal_force[,tangential_force]; lammps: dump local of "
        "property/local patom1 patom2 and pair/local force p4",
    )
    parser.add_argument("-o", "--output", required=True, help="packing file to write (netCDF)")
    parser.add_argument(
        "--box",
        nargs=4,
        type=float,
        metavar=("XLO", "XHI", "YLO", "YHI"),
        help="csv: the cell bounds (with --periodic: a periodic box)",
    )
    parser.add_argument(
        "--periodic", action="store_true", help="csv: the --box is periodic in x and y"
    )
    parser.add_argument(
        "--local-columns",
        nargs="+",
        type=int,
        default=None,
        metavar="N",
        help="lammps: 1-based columns of patom1 patom2 force [p4] in the dump local entries "
        "(default 1 2 3 4)",
    )
    # integers are read by granet.limits.integer_value in run (1e5 is a number; one-line refusals)
    parser.add_argument(
        "--wall-type",
        nargs="+",
        default=None,
        metavar="T",
        help="lammps: atom types of the wall grains (the atoms dump needs a type column); "
        "default: no wall grain",
    )
    parser.add_argument(
        "--friction",
        type=float,
        default=None,
        metavar="MU",
        help="the grains' friction coefficient mu (finite, >= 0), recorded on the packing so "
        "that the frictional rigidity analysis can tell sliding contacts (|F_t| at mu F_n); "
        "without it a packing with tangential forces gets NaN rigidity",
    )
    parser.set_defaults(func=run)
    return parser


def run(args) -> int:
    from granet.cli import check_input_file, refuse_overwriting_input
    from granet.interop.tables import friction_value
    from granet.io import check_output_path, write_packing

    friction = friction_value(args.friction, "--friction")
    for source, option in ((args.particles, "--particles"), (args.contacts, "--contacts")):
        check_input_file(source, option)
        refuse_overwriting_input(source, args.output)
    check_output_path(args.output, "-o")
    if args.format == "csv":
        from granet.interop.csv import read_csv_packing

        if args.local_columns is not None:
            raise ValueError("--local-columns is for --format lammps")
        if args.wall_type is not None:
            raise ValueError(
                "--wall-type is for --format lammps (a CSV table flags wall grains in its wall "
                "column)"
            )
        if args.periodic and args.box is None:
            raise ValueError("--periodic needs --box XLO XHI YLO YHI")
        if args.box is not None and not args.periodic:
            raise ValueError(
                "--box without --periodic: only periodic boxes are stored (a walled cell is "
                "given by wall grains, the wall column)"
            )
        packing = read_csv_packing(args.particles, args.contacts, box=args.box, friction=friction)
    else:
        from granet.interop.lammps import DEFAULT_LOCAL_COLUMNS, read_lammps_packing
        from granet.limits import integer_value

        if args.box is not None or args.periodic:
            raise ValueError("--box/--periodic are for --format csv (a dump has its own bounds)")
        columns = args.local_columns or DEFAULT_LOCAL_COLUMNS
        wall_types = [integer_value(text, "--wall-type") for text in args.wall_type or ()]
        packing = read_lammps_packing(
            args.particles, args.contacts, columns, wall_types, friction=friction
        )
    write_packing(packing, args.output)
    return 0
