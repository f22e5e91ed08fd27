"""``granet import --friction MU``: an imported packing with tangential forces gets the rigidity
of the frictional pebble game (which contacts slide needs μ), equal to that of the original."""

import numpy as np
import pytest

from granet.cli import main
from granet.interop.csv import read_csv_packing
from granet.interop.lammps import read_lammps_packing
from granet.io import load_packing, write_packing
from granet.network import analyze_packing
from granet.network.graph import bulk_contacts
from granet.network.rigidity import contact_bonds

RIGIDITY = (
    "rigid_fraction",
    "rigid_cluster_count",
    "floppy_modes_per_grain",
    "rigid_largest_contact_fraction",
)
THRESHOLDS = [0.0, 0.5, 1.0]


@pytest.fixture(scope="module")
def original(tmp_path_factory):
    """A DEM packing with sliding contacts: sample C (μ = 0.25), 64 bulk grains, seed 0."""
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing

    path = tmp_path_factory.mktemp("friction") / "C-64-0.nc"
    write_packing(simulate_packing(sample_parameters("C"), 64, seed=0), path)
    return path


def num(value):
    """A float as the shortest decimal text that reads back to it."""
    return repr(float(value))


def csv_tables(packing, folder):
    """The packing as the CSV tables of ``granet import --format csv`` (exact decimal floats)."""
    ds = load_packing(packing)
    particles, contacts = folder / "P.csv", folder / "C.csv"
    rows = ["id,x,y,radius,wall"]
    for k, ((x, y), r, w) in enumerate(
        zip(ds["position"].values, ds["radius"].values, ds["wall"].values, strict=True)
    ):
        rows.append(f"{k + 1},{num(x)},{num(y)},{num(r)},{int(w)}")
    particles.write_text("\n".join(rows) + "\n")
    rows = ["i,j,normal_force,tangential_force"]
    for i, j, fn, ft in zip(
        ds["contact_i"].values,
        ds["contact_j"].values,
        ds["normal_force"].values,
        ds["tangential_force"].values,
        strict=True,
    ):
        rows.append(f"{i + 1},{j + 1},{num(fn)},{num(ft)}")
    contacts.write_text("\n".join(rows) + "\n")
    return particles, contacts


def lammps_dumps(packing, folder):
    """The packing as a LAMMPS atoms dump (type 2: wall) and a contacts dump (force, p4)."""
    ds = load_packing(packing)
    position = ds["position"].values
    low, high = position.min(axis=0) - 2, position.max(axis=0) + 2
    bounds = [f"{num(low[0])} {num(high[0])}", f"{num(low[1])} {num(high[1])}", "-0.5 0.5"]
    atoms, contacts = folder / "atoms.dump", folder / "contacts.dump"
    head = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ATOMS", str(position.shape[0])]
    rows = [*head, "ITEM: BOX BOUNDS ff ff pp", *bounds, "ITEM: ATOMS id type x y radius"]
    for k, ((x, y), r, w) in enumerate(
        zip(position, ds["radius"].values, ds["wall"].values, strict=True)
    ):
        rows.append(f"{k + 1} {1 + int(w)} {num(x)} {num(y)} {num(r)}")
    atoms.write_text("\n".join(rows) + "\n")
    head = ["ITEM: TIMESTEP", "0", "ITEM: NUMBER OF ENTRIES", str(ds.sizes["contact"])]
    rows = [*head, "ITEM: BOX BOUNDS ff ff pp", *bounds]
    rows.append("ITEM: ENTRIES c_pa[1] c_pa[2] c_pl[1] c_pl[2]")
    for i, j, fn, ft in zip(
        ds["contact_i"].values,
        ds["contact_j"].values,
        ds["normal_force"].values,
        ds["tangential_force"].values,
        strict=True,
    ):
        rows.append(f"{i + 1} {j + 1} {num(fn)} {num(abs(ft))}")
    contacts.write_text("\n".join(rows) + "\n")
    return atoms, contacts


def import_argv(fmt, particles, contacts, output, *extra):
    argv = ["import", "--format", fmt, "--particles", str(particles), "--contacts", str(contacts)]
    return [*argv, "-o", str(output), *extra]


def rigidity(path):
    metrics = analyze_packing(path, THRESHOLDS)
    return {name: metrics[name].values for name in RIGIDITY}


@pytest.mark.parametrize("fmt", ["csv", "lammps"])
def test_import_with_friction_gives_the_rigidity_of_the_original(original, tmp_path, fmt):
    mu = float(load_packing(original).attrs["friction"])
    # the packing must have sliding contacts, else μ would not be exercised
    assert np.count_nonzero(contact_bonds(bulk_contacts(original)) == 1) > 0
    files = csv_tables(original, tmp_path) if fmt == "csv" else lammps_dumps(original, tmp_path)
    extra = () if fmt == "csv" else ("--wall-type", "2")
    without, with_mu = tmp_path / "without.nc", tmp_path / "with.nc"
    assert main(import_argv(fmt, *files, without, *extra)) == 0
    assert main(import_argv(fmt, *files, with_mu, *extra, "--friction", repr(mu))) == 0

    assert "friction" not in load_packing(without).attrs
    assert load_packing(with_mu).attrs["friction"] == mu
    # the same bulk contacts, read as sliding the same way
    assert np.array_equal(
        contact_bonds(bulk_contacts(with_mu)), contact_bonds(bulk_contacts(original))
    )
    expected = rigidity(original)
    assert np.isfinite(expected["rigid_fraction"]).all()
    assert all(np.isnan(values).all() for values in rigidity(without).values())
    got = rigidity(with_mu)
    for name in RIGIDITY:
        np.testing.assert_array_equal(got[name], expected[name], err_msg=name)


def test_a_different_friction_changes_the_sliding_contacts(original, tmp_path):
    """μ is what tells sliding contacts: μ = 0 makes every contact slide (1 bond)."""
    particles, contacts = csv_tables(original, tmp_path)
    ds = read_csv_packing(particles, contacts, friction=0.0)
    assert ds.attrs["friction"] == 0.0
    assert (contact_bonds(bulk_contacts(ds)) == 1).all()


@pytest.mark.parametrize("value", ["-0.5", "nan", "inf", "-inf"])
@pytest.mark.parametrize("fmt", ["csv", "lammps"])
def test_bad_friction_is_refused_in_one_line_and_writes_nothing(
    original, tmp_path, capsys, fmt, value
):
    files = csv_tables(original, tmp_path) if fmt == "csv" else lammps_dumps(original, tmp_path)
    out = tmp_path / "packing.nc"
    assert main(import_argv(fmt, *files, out, f"--friction={value}")) == 2
    err = capsys.readouterr().err
    assert "--friction" in err and "friction coefficient μ must be a finite number >= 0" in err
    assert len(err.strip().splitlines()) == 1 and "Traceback" not in err
    assert not out.exists()


@pytest.mark.parametrize("value", [-1.0, float("nan"), float("inf"), "x"])
def test_readers_refuse_a_bad_friction(original, tmp_path, value):
    with pytest.raises(ValueError, match="friction coefficient μ must be"):
        read_csv_packing(*csv_tables(original, tmp_path), friction=value)
    with pytest.raises(ValueError, match="friction coefficient μ must be"):
        read_lammps_packing(*lammps_dumps(original, tmp_path), wall_types=[2], friction=value)
