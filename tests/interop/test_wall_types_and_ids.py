"""LAMMPS wall atoms by type, particle ids kept from the source into the exports, the periodic box
in GraphML (no LAMMPS needed)."""

from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
import xarray as xr

from granet.cli import main
from granet.interop.csv import read_csv_packing
from granet.interop.graphml import export_graph
from granet.interop.lammps import lammps_data_text, read_lammps_packing
from granet.io import (
    GranetFileError,
    load_packing,
    packing_from_arrays,
    validate_packing,
    write_packing,
)
from granet.network import analyze_packing, threshold_graph
from granet.network.analyze import RIGIDITY_VARIABLES

# a 6 x 5 lattice of touching discs (spacing 0.98 d); the bottom row is type 2, the others type 1;
# ids sparse (100 + 7 k), the dump lists the atoms in a shuffled order as LAMMPS may
COLUMNS, ROWS, SPACING = 6, 5, 0.98
IDS = [100 + 7 * k for k in range(COLUMNS * ROWS)]
XY = [(SPACING * (k % COLUMNS), SPACING * (k // COLUMNS)) for k in range(COLUMNS * ROWS)]
TYPES = [2 if k < COLUMNS else 1 for k in range(COLUMNS * ROWS)]
PAIRS = [
    (a, b)
    for a in range(COLUMNS * ROWS)
    for b in (a + 1, a + COLUMNS)
    if b < COLUMNS * ROWS and (b == a + COLUMNS or b % COLUMNS)
]
FORCES = [1.0 + 0.5 * (k % 5) for k in range(len(PAIRS))]


def atoms_dump(header="id type x y radius", bounds="ff ff pp", types=TYPES):
    order = np.random.default_rng(3).permutation(len(IDS))
    rows = []
    for k in order.tolist():
        values = {"id": IDS[k], "type": types[k], "x": XY[k][0], "y": XY[k][1], "radius": 0.5}
        rows.append(" ".join(str(values[name]) for name in header.split()))
    head = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(len(rows))]
    head += [f"ITEM: BOX BOUNDS {bounds}", "-1 7", "-1 6", "-0.5 0.5", f"ITEM: ATOMS {header}"]
    return "\n".join(head + rows) + "\n"


def local_dump():
    rows = [f"{IDS[a]} {IDS[b]} {f!r} 0" for (a, b), f in zip(PAIRS, FORCES, strict=True)]
    head = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ENTRIES", str(len(rows))]
    head += ["ITEM: BOX BOUNDS ff ff pp", "-1 7", "-1 6", "-0.5 0.5"]
    head += ["ITEM: ENTRIES c_pa[1] c_pa[2] c_pl[1] c_pl[2]"]
    return "\n".join(head + rows) + "\n"


def write_dumps(tmp_path, atoms=None):
    a, c = tmp_path / "atoms.dump", tmp_path / "contacts.dump"
    a.write_text(atoms_dump() if atoms is None else atoms)
    c.write_text(local_dump())
    return a, c


def import_argv(a, c, *extra, output="packing.nc"):
    argv = ["import", "--format", "lammps", "--particles", str(a), "--contacts", str(c)]
    return [*argv, "-o", str(a.parent / output), *extra]


def assert_refused(capsys, argv, message):
    """``granet argv`` exits 2 with one line on stderr holding ``message`` and writes nothing."""
    status = main(list(argv))
    err = capsys.readouterr().err
    assert status == 2, err
    assert message in err, err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err, err


# --- --wall-type ---------------------------------------------------------------------------------


def test_wall_types_flag_wall_grains_and_the_metrics_treat_them_as_walls(tmp_path, capsys):
    a, c = write_dumps(tmp_path)
    assert main(import_argv(a, c, "--wall-type", "2")) == 0, capsys.readouterr().err
    packing = load_packing(tmp_path / "packing.nc")
    assert packing["particle_id"].values.tolist() == IDS  # ascending atom id
    assert packing["wall"].values.tolist() == [int(t == 2) for t in TYPES]
    assert packing.attrs["source_wall_types"] == "2"

    # the same grains, walls and contacts given as CSV tables with a wall column: the same metrics
    p, k = tmp_path / "P.csv", tmp_path / "C.csv"
    p.write_text(
        "id,x,y,radius,wall\n"
        + "".join(
            f"{i},{x},{y},0.5,{int(t == 2)}\n" for i, (x, y), t in zip(IDS, XY, TYPES, strict=True)
        )
    )
    k.write_text(
        "i,j,normal_force\n"
        + "".join(f"{IDS[i]},{IDS[j]},{f!r}\n" for (i, j), f in zip(PAIRS, FORCES, strict=True))
    )
    walled = read_csv_packing(p, k)
    thresholds = [0.0, 1.0]
    metrics = analyze_packing(packing, thresholds)
    expected = analyze_packing(walled, thresholds)
    assert set(metrics.data_vars) == set(expected.data_vars)
    for name in expected.data_vars:
        if name in RIGIDITY_VARIABLES:
            # the dump has tangential forces but no friction coefficient: which contacts slide
            # is unknown, so rigidity is undefined there (the CSV, without tangential forces,
            # counts every contact as sticking)
            assert np.isnan(metrics[name].values).all(), name
            continue
        np.testing.assert_array_equal(metrics[name].values, expected[name].values, err_msg=name)
    n_bulk = COLUMNS * (ROWS - 1)
    assert int(metrics["node_count"].sel(f=0.0)) == n_bulk
    assert threshold_graph(packing, 0.0).graph["n_bulk"] == n_bulk
    # without --wall-type the bottom row is bulk: another network
    plain = read_lammps_packing(a, c)
    assert "source_wall_types" not in plain.attrs and not plain["wall"].values.any()
    assert int(analyze_packing(plain, [0.0])["node_count"].isel(f=0)) == COLUMNS * ROWS


def test_several_wall_types_and_a_type_column_without_wall_type(tmp_path):
    types = [3 if k % COLUMNS == 0 else t for k, t in enumerate(TYPES)]  # left column type 3
    a, c = write_dumps(tmp_path, atoms_dump(types=types))
    both = read_lammps_packing(a, c, wall_types=(3, 2, 2))
    assert both["wall"].values.tolist() == [int(t in (2, 3)) for t in types]
    assert both.attrs["source_wall_types"] == "2 3"
    # the type column alone flags nothing
    assert not read_lammps_packing(a, c)["wall"].values.any()


def test_a_type_column_of_labels_is_ignored_without_wall_type(tmp_path):
    # dump_modify types labels writes type labels, no numbers: read only when asked for
    a, c = write_dumps(tmp_path, atoms_dump(types=["wall" if t == 2 else "bulk" for t in TYPES]))
    assert read_lammps_packing(a, c).sizes["grain"] == len(IDS)
    with pytest.raises(GranetFileError, match="column 'type': 'bulk' is not a number"):
        read_lammps_packing(a, c, wall_types=[2])


@pytest.mark.parametrize(
    "atoms, types, message",
    [
        (
            atoms_dump(header="id x y radius"),
            ["2"],
            "atoms.dump: wall type 2 asked for, but the atoms dump has no 'type' column (dump "
            "the atoms with 'id type x y radius')",
        ),
        (
            atoms_dump(),
            ["2", "5"],
            "atoms.dump: wall type 5: no atom has this type (types in the dump: 1, 2)",
        ),
        (
            atoms_dump(),
            ["0", "7"],
            "atoms.dump: wall types 0 7: no atom has these types (types in the dump: 1, 2)",
        ),
        (
            atoms_dump(),
            ["1", "2"],
            "atoms.dump: wall types 1 2: every atom is a wall atom, no bulk grain is left "
            "(types in the dump: 1, 2)",
        ),
        (atoms_dump(), ["two"], "--wall-type"),
    ],
)
def test_wall_types_the_dump_cannot_give_are_refused(tmp_path, capsys, atoms, types, message):
    a, c = write_dumps(tmp_path, atoms)
    assert_refused(capsys, import_argv(a, c, "--wall-type", *types), message)
    assert not (tmp_path / "packing.nc").exists()


def test_wall_type_is_refused_for_csv(tmp_path, capsys):
    p, k = tmp_path / "P.csv", tmp_path / "C.csv"
    p.write_text("id,x,y,radius\n1,0,0,0.5\n2,1,0,0.5\n")
    k.write_text("i,j,normal_force\n1,2,1\n")
    argv = ["import", "--format", "csv", "--particles", str(p), "--contacts", str(k)]
    argv += ["-o", str(tmp_path / "p.nc"), "--wall-type", "2"]
    assert_refused(capsys, argv, "--wall-type is for --format lammps")


# --- particle ids: CSV -> packing -> GraphML -> LAMMPS data -------------------------------------

# ids in no order, one above 2^53 (no double); grain 3 is a wall grain
CSV_PARTICLES = """id,x,y,radius,wall
40,0.0,0.0,0.5,0
9007199254740993,1.0,0.0,0.5,0
7,0.5,0.866,0.5,0
25,2.0,0.0,0.5,1
"""
CSV_CONTACTS = """i,j,normal_force,tangential_force
40,9007199254740993,1.0,0.1
7,40,2.0,-0.1
9007199254740993,7,3.0,0.0
9007199254740993,25,4.0,0.0
"""
CSV_IDS = [40, 2**53 + 1, 7, 25]


def csv_tables(tmp_path, particles=CSV_PARTICLES, contacts=CSV_CONTACTS):
    p, k = tmp_path / "P.csv", tmp_path / "C.csv"
    p.write_text(particles)
    k.write_text(contacts)
    return p, k


def csv_import(tmp_path, *extra, particles=CSV_PARTICLES, contacts=CSV_CONTACTS):
    p, k = csv_tables(tmp_path, particles, contacts)
    out = tmp_path / "packing.nc"
    argv = ["import", "--format", "csv", "--particles", str(p), "--contacts", str(k)]
    assert main([*argv, "-o", str(out), *extra]) == 0
    return out


def data_rows(text: str) -> list[list[str]]:
    lines = text.splitlines()
    return [line.split() for line in lines[lines.index("Atoms # sphere") + 2 :]]


def test_ids_go_from_csv_through_the_packing_into_graphml_and_the_lammps_data(tmp_path):
    packing_path = csv_import(tmp_path)
    packing = load_packing(packing_path)
    assert packing["particle_id"].dtype == np.int64
    assert packing["particle_id"].values.tolist() == CSV_IDS
    graphml, data = tmp_path / "network.graphml", tmp_path / "packing.data"
    argv = ["export", str(packing_path), "--graphml", str(graphml), "--lammps-data", str(data)]
    assert main(argv) == 0

    graph = nx.read_graphml(graphml, node_type=int)
    assert sorted(graph.nodes) == [0, 1, 2]  # node ids stay grain indices; the wall grain is out
    assert {v: graph.nodes[v]["particle_id"] for v in graph} == {0: 40, 1: 2**53 + 1, 2: 7}
    assert 'attr.name="particle_id" attr.type="long"' in graphml.read_text()
    assert "periodic" not in graph.graph and "xlo" not in graph.graph  # no box, no box attributes

    rows = data_rows(data.read_text())
    assert [int(row[0]) for row in rows] == CSV_IDS  # grain order, original ids
    assert [row[1] for row in rows] == ["1", "1", "1", "2"]  # the wall grain is type 2


def test_ids_survive_a_lammps_data_file_read_back_as_a_dump(tmp_path):
    # what LAMMPS dumps of a data file written with ids: atoms by id, the ids the packing had
    ds = read_csv_packing(*csv_tables(tmp_path))
    rows = data_rows(lammps_data_text(ds))
    header = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(len(rows))]
    header += ["ITEM: BOX BOUNDS ff ff pp", "-3 5", "-3 5", "-0.5 0.5"]
    header += ["ITEM: ATOMS id type x y radius"]
    atoms = [f"{r[0]} {r[1]} {r[4]} {r[5]} {float(r[2]) / 2!r}" for r in rows]
    (tmp_path / "atoms.dump").write_text("\n".join(header + atoms) + "\n")
    ids = ds["particle_id"].values
    entries = [
        f"{ids[a]} {ids[b]} {f!r} 0"
        for a, b, f in zip(
            ds["contact_i"].values.tolist(),
            ds["contact_j"].values.tolist(),
            ds["normal_force"].values.tolist(),
            strict=True,
        )
    ]
    local = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ENTRIES", str(len(entries))]
    local += ["ITEM: BOX BOUNDS ff ff pp", "-3 5", "-3 5", "-0.5 0.5"]
    local += ["ITEM: ENTRIES c_pa[1] c_pa[2] c_pl[1] c_pl[2]"]
    (tmp_path / "contacts.dump").write_text("\n".join(local + entries) + "\n")
    back = read_lammps_packing(tmp_path / "atoms.dump", tmp_path / "contacts.dump", wall_types=[2])
    assert back["particle_id"].values.tolist() == sorted(CSV_IDS)
    order = np.argsort(ds["particle_id"].values)
    for name in ("position", "radius", "wall"):
        np.testing.assert_array_equal(back[name].values, ds[name].values[order])


def test_a_periodic_packing_carries_its_box_into_graphml(tmp_path):
    packing_path = csv_import(tmp_path, "--box", "-1", "5", "-2", "4.5", "--periodic")
    graphml = tmp_path / "network.graphml"
    assert main(["export", str(packing_path), "--graphml", str(graphml)]) == 0
    graph = nx.read_graphml(graphml, node_type=int)
    box = {name: graph.graph[name] for name in ("periodic", "xlo", "xhi", "ylo", "yhi")}
    assert box == {"periodic": True, "xlo": -1.0, "xhi": 5.0, "ylo": -2.0, "yhi": 4.5}
    assert graph.graph["n_bulk"] == 3 and graph.graph["threshold"] == 0.0


def test_a_packing_without_ids_exports_as_before(tmp_path):
    ds = read_csv_packing(*csv_tables(tmp_path)).drop_vars("particle_id")
    path = write_packing(ds, tmp_path / "plain.nc")
    graphml, data = tmp_path / "network.graphml", tmp_path / "packing.data"
    argv = ["export", str(path), "--graphml", str(graphml), "--lammps-data", str(data)]
    assert main([*argv, "--threshold", "0.5"]) == 0
    # the file nx.write_graphml writes of threshold_graph, byte for byte
    nx.write_graphml(threshold_graph(load_packing(path), 0.5), tmp_path / "reference.graphml")
    assert graphml.read_bytes() == (tmp_path / "reference.graphml").read_bytes()
    assert [row[0] for row in data_rows(data.read_text())] == ["1", "2", "3", "4"]
    # ids 1..N give the same data file as no ids
    numbered = ds.assign(particle_id=("grain", np.arange(1, 5)))
    assert lammps_data_text(numbered) == data.read_text()


def test_export_graph_is_the_graph_written(tmp_path):
    ds = read_csv_packing(*csv_tables(tmp_path), box=(-1, 5, -2, 4.5))
    graph = export_graph(ds, 1.0)
    nx.write_graphml(graph, tmp_path / "python.graphml")
    argv = ["export", str(write_packing(ds, tmp_path / "p.nc")), "--threshold", "1"]
    assert main([*argv, "--graphml", str(tmp_path / "cli.graphml")]) == 0
    assert (tmp_path / "cli.graphml").read_bytes() == (tmp_path / "python.graphml").read_bytes()
    back = nx.read_graphml(tmp_path / "cli.graphml", node_type=int)
    assert dict(back.nodes(data=True)) == dict(graph.nodes(data=True))
    assert {k: back.graph[k] for k in graph.graph} == graph.graph


# --- refusals of ids ----------------------------------------------------------------------------


def test_an_id_below_1_is_no_lammps_atom_id_unless_renumbered(tmp_path, capsys):
    packing_path = csv_import(
        tmp_path,
        particles=CSV_PARTICLES.replace("\n7,", "\n0,"),
        contacts=CSV_CONTACTS.replace("\n7,", "\n0,").replace(",7,", ",0,"),
    )
    data = tmp_path / "packing.data"
    argv = ["export", str(packing_path), "--lammps-data", str(data)]
    assert_refused(
        capsys,
        argv,
        "particle id 0 of grain 2 is no LAMMPS atom id (those are 1 or more; 1 such grain(s)): "
        "write the atoms as 1..N instead (granet export --renumber-atoms",
    )
    assert not data.exists()
    assert main([*argv, "--renumber-atoms"]) == 0
    assert [row[0] for row in data_rows(data.read_text())] == ["1", "2", "3", "4"]


def test_renumber_atoms_needs_lammps_data(tmp_path, capsys):
    packing_path = csv_import(tmp_path)
    argv = ["export", str(packing_path), "--graphml", str(tmp_path / "g.graphml")]
    assert_refused(capsys, [*argv, "--renumber-atoms"], "--renumber-atoms is for --lammps-data")


def small_arrays():
    position = [[0.0, 0.0], [1.0, 0.0], [2.0, 0.0]]
    return position, [0.5, 0.5, 0.5], [0, 1], [1, 2], [1.0, 2.0]


@pytest.mark.parametrize(
    "ids, message",
    [
        ([5, 9, 5], "variable 'particle_id': id 5 is given to grains 0 and 2; particle ids are"),
        ([1.0, 2.5, 3.0], "particle_id 2.5 at grain 1 is not an integer"),
        ([1, 2], r"particle_id has shape \(2,\), expected \(3,\)"),
        (np.array([1, 2, 2**63], dtype=np.uint64), "does not fit in a 64-bit integer"),
        (["a", "b", "c"], "particle_id has dtype <U1, expected integers"),
    ],
)
def test_packing_from_arrays_refuses_bad_ids(ids, message):
    with pytest.raises(GranetFileError, match=message):
        packing_from_arrays(*small_arrays(), particle_id=ids)


def test_packing_from_arrays_keeps_whole_ids_as_int64():
    ds = packing_from_arrays(*small_arrays(), particle_id=[3.0, 1.0, 2.0])
    assert ds["particle_id"].dtype == np.int64 and ds["particle_id"].values.tolist() == [3, 1, 2]
    assert "particle_id" not in packing_from_arrays(*small_arrays())


@pytest.mark.parametrize(
    "values, message",
    [
        (np.array([1.0, 2.0, 3.0]), "variable 'particle_id' has dtype float64, expected integer"),
        (np.array([4, 4, 1]), "id 4 is given to grains 0 and 1"),
    ],
)
def test_a_stored_particle_id_is_validated(tmp_path, values, message):
    ds = packing_from_arrays(*small_arrays())
    ds["particle_id"] = ("grain", values)
    with pytest.raises(GranetFileError, match=message):
        validate_packing(ds)
    bad = tmp_path / "bad.nc"
    ds.to_netcdf(bad)
    with xr.open_dataset(bad) as raw, pytest.raises(GranetFileError, match=message):
        validate_packing(raw.load())
