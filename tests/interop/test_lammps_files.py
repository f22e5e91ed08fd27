"""granet.interop.lammps readers on hand-written dumps (no LAMMPS needed): formats and errors."""

import numpy as np
import pytest

from granet.cli import main
from granet.interop.lammps import lammps_data_text, read_lammps_packing
from granet.io import GranetFileError, load_packing


def atoms_dump(rows, bounds="pp pp pp", step=100, header="id x y radius"):
    lines = [
        "ITEM: TIMESTEP",
        str(step),
        "ITEM: NUMBER OF ATOMS",
        str(len(rows)),
        f"ITEM: BOX BOUNDS {bounds}",
        "0 6",
        "0 6",
        "-0.5 0.5",
        f"ITEM: ATOMS {header}",
    ]
    return "\n".join(lines + rows) + "\n"


def local_dump(rows, step=100, header="c_pa[1] c_pa[2] c_pl[1] c_pl[2]"):
    lines = [
        "ITEM: TIMESTEP",
        str(step),
        "ITEM: NUMBER OF ENTRIES",
        str(len(rows)),
        "ITEM: BOX BOUNDS pp pp pp",
        "0 6",
        "0 6",
        "-0.5 0.5",
        f"ITEM: ENTRIES {header}",
    ]
    return "\n".join(lines + rows) + "\n"


# atoms 7 and 3 touch across x = 0 == 6 (minimum image 0.99 < 1); 5 is a neighbour that does
# not touch 3 (distance 1.2)
ATOMS = ["7 5.5 3 0.5", "3 0.49 3 0.5", "5 1.69 3 0.5"]
PAIRS = ["3 7 2.5 0.1", "3 5 0 0"]


def write(tmp_path, atoms=None, local=None):
    a, c = tmp_path / "atoms.dump", tmp_path / "contacts.dump"
    a.write_text(atoms if atoms is not None else atoms_dump(ATOMS))
    c.write_text(local if local is not None else local_dump(PAIRS))
    return a, c


def test_dump_pairs_that_do_not_touch_are_dropped_and_the_box_is_periodic(tmp_path):
    ds = read_lammps_packing(*write(tmp_path))
    assert ds["particle_id"].values.tolist() == [3, 5, 7]  # atom id order
    assert ds["periodic_box"].values.tolist() == [0, 6, 0, 6]
    assert list(zip(ds["contact_i"].values, ds["contact_j"].values, strict=True)) == [(0, 2)]
    assert ds["normal_force"].values.tolist() == [2.5]
    assert ds["tangential_force"].values.tolist() == [0.1]
    assert ds.attrs["source_pairs_not_touching"] == 1


def test_other_column_order_and_several_snapshots(tmp_path):
    # columns force, patom2, p4, patom1; an older snapshot first (the last one is read)
    old = local_dump(["3 5 9 9"], step=50)
    new = local_dump(["2.5 7 0.1 3", "0 5 0 3"], header="c_pl[1] c_pa[2] c_pl[2] c_pa[1]")
    atoms = atoms_dump(["3 0 0 0.5"], step=50) + atoms_dump(ATOMS)
    a, c = write(tmp_path, atoms, old + new)
    ds = read_lammps_packing(a, c, columns=(4, 2, 1, 3))
    assert ds["normal_force"].values.tolist() == [2.5]
    out = tmp_path / "p.nc"
    argv = [
        "import",
        "--format",
        "lammps",
        "--particles",
        str(a),
        "--contacts",
        str(c),
        "-o",
        str(out),
        "--local-columns",
        "4",
        "2",
        "1",
    ]
    assert main(argv) == 0
    packing = load_packing(out)
    assert packing["normal_force"].values.tolist() == [2.5] and "tangential_force" not in packing


def test_fixed_bounds_give_no_box(tmp_path):
    atoms = atoms_dump(["1 0 0 0.5", "2 0.99 0 0.5"], bounds="ff ff pp")
    a, c = write(tmp_path, atoms, local_dump(["1 2 1.0 0"]))
    assert "periodic_box" not in read_lammps_packing(a, c)


@pytest.mark.parametrize(
    "atoms, local, message",
    [
        (atoms_dump(ATOMS, header="id x y"), None, r"atoms.dump: missing column\(s\) radius"),
        (
            None,
            local_dump(["3 8 2.5 0.1"]),
            r"contacts.dump: line 10, column 'patom2': particle id 8 is not in",
        ),
        (
            None,
            local_dump(PAIRS + ["7 3 1 0"]),
            r"contacts.dump: lines 10 and 12: the pair of particles \(3, 7\) is listed twice",
        ),
        (None, local_dump(["3 7 nan 0.1"]), r"contacts.dump: line 10, column 'force'.*NaN"),
        (atoms_dump(["7 5.5 3 0.5", "3 nan 3 0.5"]), None, r"atoms.dump: line 11, column 'x'"),
        (atoms_dump(ATOMS, bounds="pp ff pp"), None, "periodic in only one of x, y"),
        (atoms_dump(ATOMS, step=99), None, "different timesteps"),
        (atoms_dump(ATOMS).rsplit("\n", 2)[0], None, "announces 3 rows and holds 2"),
        (
            None,
            local_dump(["3 7 -2.5 0.1"]),
            r"contacts.dump: line 10: touching pair with a negative",
        ),
        ("not a dump\n", None, "not a LAMMPS text dump"),
        (
            atoms_dump(["3 0.49 3 0.5", "3 0.5 4 0.5"]),
            None,
            r"atoms.dump: lines 10 and 11: particle id 3 listed twice",
        ),
    ],
)
def test_bad_dumps_are_refused_naming_file_and_line(tmp_path, atoms, local, message):
    with pytest.raises(GranetFileError, match=message):
        read_lammps_packing(*write(tmp_path, atoms, local))


def test_local_columns_out_of_range_are_refused(tmp_path):
    with pytest.raises(GranetFileError, match="column 5 asked for"):
        read_lammps_packing(*write(tmp_path), columns=(1, 2, 5))


def test_data_file_text_keeps_the_periodic_box_and_the_grains(tmp_path):
    ds = read_lammps_packing(*write(tmp_path))
    text = lammps_data_text(ds)
    assert "3 atoms" in text and "0.0 6.0 xlo xhi" in text and "Atoms # sphere" in text
    rows = [line.split() for line in text.splitlines()[-3:]]
    assert [row[0] for row in rows] == ["3", "5", "7"]  # the atom ids of the dump
    np.testing.assert_array_equal([float(row[4]) for row in rows], ds["position"].values[:, 0])
    assert {float(row[2]) for row in rows} == {1.0}  # the diameter
    renumbered = lammps_data_text(ds, renumber=True)
    assert [line.split()[0] for line in renumbered.splitlines()[-3:]] == ["1", "2", "3"]
    assert lammps_data_text(ds.drop_vars("particle_id")) == renumbered
