"""granet.io: atomic writes, validated reads, clear errors for bad files."""

import os

import numpy as np
import pytest
import xarray as xr

from granet import io


def small_packing(n_grain=4):
    rng = np.random.default_rng(0)
    ds = xr.Dataset(
        {
            "position": (("grain", "xy"), rng.random((n_grain, 2))),
            "velocity": (("grain", "xy"), np.zeros((n_grain, 2))),
            "omega": ("grain", np.zeros(n_grain)),
            "radius": ("grain", np.full(n_grain, 0.5)),
            "mass": ("grain", np.ones(n_grain)),
            "wall": ("grain", np.array([0, 0, 0, 1], dtype=np.int8)),
            "contact_i": ("contact", np.array([0, 1], dtype=np.int64)),
            "contact_j": ("contact", np.array([1, 3], dtype=np.int64)),
            "normal_force": ("contact", np.array([1.0, 2.0])),
            "tangential_force": ("contact", np.array([0.1, -0.2])),
            "overlap": ("contact", np.array([1e-3, 2e-3])),
        },
        attrs={"seed": 0},
    )
    return ds


def test_roundtrip_is_exact(tmp_path):
    ds = small_packing()
    path = io.write_packing(ds, tmp_path / "p.nc")
    back = io.load_packing(path)
    for name in io.PACKING_VARIABLES:
        np.testing.assert_array_equal(back[name].values, ds[name].values)
    assert back.attrs["granet_kind"] == io.PACKING_KIND
    assert not [p for p in os.listdir(tmp_path) if p.endswith(".tmp")]


def test_nan_is_refused_and_existing_file_kept(tmp_path):
    path = io.write_packing(small_packing(), tmp_path / "p.nc")
    before = path.read_bytes()
    bad = small_packing()
    bad["normal_force"].values[0] = np.nan
    with pytest.raises(io.GranetFileError, match="normal_force"):
        io.write_packing(bad, path)
    assert path.read_bytes() == before
    assert os.listdir(tmp_path) == ["p.nc"]


def test_allow_nan_attribute_admits_nan_but_never_inf(tmp_path):
    ds = xr.Dataset({"box_dimension": ("f", np.array([1.8, np.nan]), {"allow_nan": 1})})
    io.write_metrics(ds, tmp_path / "m.nc")
    assert np.isnan(io.load_metrics(tmp_path / "m.nc")["box_dimension"].values[1])
    ds["box_dimension"].values[1] = np.inf
    with pytest.raises(io.GranetFileError, match="Inf"):
        io.write_metrics(ds, tmp_path / "m2.nc")


@pytest.mark.parametrize(
    "make_file, message",
    [
        (lambda p: None, "no such file"),
        (lambda p: p.write_bytes(b""), "empty"),
        (lambda p: p.write_bytes(b"CDF\x01 truncated garbage"), "not a readable netCDF"),
    ],
)
def test_bad_files_name_the_file(tmp_path, make_file, message):
    path = tmp_path / "bad.nc"
    make_file(path)
    with pytest.raises(io.GranetFileError, match=message) as err:
        io.load_packing(path)
    assert "bad.nc" in str(err.value)


def test_truncated_real_file(tmp_path):
    path = io.write_packing(small_packing(), tmp_path / "p.nc")
    data = path.read_bytes()
    path.write_bytes(data[: len(data) // 2])
    with pytest.raises(io.GranetFileError, match="p.nc"):
        io.load_packing(path)


def test_wrong_kind_is_named(tmp_path):
    io.write_metrics(xr.Dataset({"x": ("f", [1.0])}), tmp_path / "m.nc")
    with pytest.raises(io.GranetFileError, match="expected a granet-packing file"):
        io.load_packing(tmp_path / "m.nc")


def test_inconsistent_packing_is_refused(tmp_path):
    ds = small_packing()
    ds["contact_j"].values[1] = 99
    with pytest.raises(io.GranetFileError, match="contact indices"):
        io.write_packing(ds, tmp_path / "p.nc")
    ds = small_packing().drop_vars("overlap")
    with pytest.raises(io.GranetFileError, match="overlap"):
        io.write_packing(ds, tmp_path / "p.nc")
    assert not (tmp_path / "p.nc").exists()


def test_written_file_has_umask_permissions(tmp_path):
    umask = os.umask(0o022)
    try:
        path = io.write_packing(small_packing(), tmp_path / "p.nc")
    finally:
        os.umask(umask)
    assert path.stat().st_mode & 0o777 == 0o644


def test_atomic_output_keeps_destination_when_writer_fails(tmp_path):
    target = tmp_path / "figure.png"
    target.write_bytes(b"old")
    with pytest.raises(RuntimeError, match="writer died"):
        with io.atomic_output(target) as tmp:
            tmp.write_bytes(b"half")
            raise RuntimeError("writer died")
    assert target.read_bytes() == b"old"
    assert os.listdir(tmp_path) == ["figure.png"]
    with io.atomic_output(target) as tmp:
        tmp.write_bytes(b"new")
    assert target.read_bytes() == b"new"


def test_write_text_atomic_replaces_whole_files(tmp_path):
    from granet.io import write_text_atomic

    path = tmp_path / "sub" / "doc.md"
    assert write_text_atomic("first\n", path) == path
    write_text_atomic("second\n", path)
    assert path.read_text() == "second\n"
    assert [p.name for p in path.parent.iterdir()] == ["doc.md"]  # no temporary file left
