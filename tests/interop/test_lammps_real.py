"""Round trips through the real LAMMPS (the ``bench`` extra): dumps in, data files out."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from granet.interop.lammps import read_lammps_packing, write_lammps_data
from granet.io import load_packing, write_packing
from granet.network import analyze_packing
from granet.testing import lammps

LMP = lammps.find_lmp()

pytestmark = [
    pytest.mark.lammps,
    pytest.mark.skipif(LMP is None, reason="LAMMPS (lmp) not installed: pip install '.[bench]'"),
]

#: the dump lines of docs/interop.md: contacts of every neighbour pair, atoms with their radii
DUMP_LINES = [
    "compute pa all property/local patom1 patom2",
    "compute pl all pair/local force p4",
    "dump c all local 1 contacts.dump c_pa[1] c_pa[2] c_pl[1] c_pl[2]",
    "dump_modify c format float %.17g",
    "dump a all custom 1 atoms.dump id x y radius",
    "dump_modify a format float %.17g",
]


def run_lmp(where: Path, script: list[str]) -> None:
    lammps.run_input(LMP, where, "\n".join(script), timeout=300)


def test_periodic_lammps_packing_is_imported_and_analysed(tmp_path):
    # a bidisperse periodic packing compressed by LAMMPS to a packing fraction 0.84 (half the box
    # side, 8.4 d, exceeds the largest R of the d_M fit), brought to rest, its contacts dumped
    law = lammps.GranularLaw()
    script = lammps._periodic_packing_script(
        n=450, side_initial=50.0, side_final=16.75, n_large=70, seed=7, law=law,
        compress_steps=20000, relax_steps=10000, time_step=1e-4,
    ).splitlines()  # fmt: skip
    script = [line for line in script if not line.startswith("write_dump")]
    # at rest the dumped force is k_n delta (no dashpot term): a static packing
    script += ["velocity all set 0 0 0", "set group all omega 0 0 0", *DUMP_LINES, "run 0"]
    run_lmp(tmp_path, script)
    packing = read_lammps_packing(tmp_path / "atoms.dump", tmp_path / "contacts.dump")
    assert packing["periodic_box"].values.tolist() == [-8.375, 8.375, -8.375, 8.375]
    path = write_packing(packing, tmp_path / "packing.nc")

    # LAMMPS' own contacts: the pair/local rows with a nonzero force (single() returns 0 for a
    # pair that does not touch)
    rows = np.loadtxt(tmp_path / "contacts.dump", skiprows=9, ndmin=2)
    touching = rows[rows[:, 2] != 0]
    assert packing.sizes["contact"] == touching.shape[0] > 0
    ids = np.unique(touching[:, :2])
    metrics = analyze_packing(path, [0.0]).isel(f=0)
    assert float(metrics["mean_degree"]) == pytest.approx(2.0 * touching.shape[0] / ids.size)
    assert int(metrics["node_count"]) == ids.size
    # a dense packing fills the plane: d_M(0) close to 2 with minimum-image distances
    assert int(metrics["mass_profile_centres"].values[0]) == ids.size  # no boundary
    assert abs(float(metrics["mass_dimension"]) - 2.0) < 0.15


def test_granet_packing_exported_to_lammps_gives_back_k_n_delta(tmp_path):
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing

    params = sample_parameters("A")
    packing = load_packing(write_packing(simulate_packing(params, 32, seed=1), tmp_path / "g.nc"))
    write_lammps_data(packing, tmp_path / "packing.data")
    k_n = params.normal_stiffness
    script = [
        "units lj",
        "dimension 2",
        "boundary f f p",
        "atom_style sphere",
        "atom_modify map array",
        "comm_modify vel yes",
        "read_data packing.data",
        f"pair_style gran/hooke/history {k_n!r} 0.0 0.0 0.0 0.5 1",
        "pair_coeff * *",
        "neighbor 0.2 bin",
        *DUMP_LINES,
        "run 0",
    ]
    run_lmp(tmp_path, script)
    back = read_lammps_packing(tmp_path / "atoms.dump", tmp_path / "contacts.dump")
    # atom i + 1 is grain i: the same grains, the same touching pairs
    assert back["particle_id"].values.tolist() == list(range(1, packing.sizes["grain"] + 1))
    np.testing.assert_array_equal(back["position"].values, packing["position"].values)

    def by_pair(ds):
        key = ds["contact_i"].values * ds.sizes["grain"] + ds["contact_j"].values
        return key, np.argsort(key)

    # granet's walls are rows of overlapping wall grains whose mutual overlaps are no contacts;
    # LAMMPS sees them touch: every other touching pair is one of granet's contacts
    wall = packing["wall"].values.astype(bool)
    wall_wall = wall[back["contact_i"].values] & wall[back["contact_j"].values]
    assert not np.any(wall[packing["contact_i"].values] & wall[packing["contact_j"].values])
    back = back.isel(contact=np.flatnonzero(~wall_wall))
    key_granet, order_granet = by_pair(packing)
    key_lammps, order_lammps = by_pair(back)
    np.testing.assert_array_equal(key_lammps[order_lammps], key_granet[order_granet])
    expected = k_n * packing["overlap"].values[order_granet]
    # delta = r_i + r_j - |x_ij| ~ 1e-3 loses ~1e-13 relative to cancellation; both codes
    # compute it from the same doubles
    np.testing.assert_allclose(
        back["normal_force"].values[order_lammps], expected, rtol=1e-9, atol=0
    )


def test_ids_and_wall_types_round_trip_through_lammps(tmp_path):
    # a granet packing (walls of type 2 in the data file) with sparse atom ids: LAMMPS reads the
    # data file and dumps its atoms with their types; imported with the wall type, the packing
    # has the same ids and walls and writes the same data file, byte for byte
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing
    from granet.interop.lammps import lammps_data_text

    params = sample_parameters("A")
    packing = simulate_packing(params, 32, seed=1)
    ids = 5 + 3 * np.arange(packing.sizes["grain"])
    packing = packing.assign(particle_id=("grain", ids))
    data = write_lammps_data(packing, tmp_path / "packing.data")
    script = [
        "units lj",
        "dimension 2",
        "boundary f f p",
        "atom_style sphere",
        "atom_modify map array",
        "comm_modify vel yes",
        "read_data packing.data",
        f"pair_style gran/hooke/history {params.normal_stiffness!r} 0.0 0.0 0.0 0.5 1",
        "pair_coeff * *",
        "neighbor 0.2 bin",
        *[line.replace("id x y radius", "id type x y radius") for line in DUMP_LINES],
        "run 0",
    ]
    run_lmp(tmp_path, script)
    back = read_lammps_packing(tmp_path / "atoms.dump", tmp_path / "contacts.dump", wall_types=[2])
    assert back["particle_id"].values.tolist() == ids.tolist()
    np.testing.assert_array_equal(back["wall"].values, packing["wall"].values)
    assert back["wall"].values.any() and not back["wall"].values.all()
    assert lammps_data_text(back) == data.read_text()
