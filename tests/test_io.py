"""granet.io: atomic writes, validated reads, clear errors for bad files."""

import os
import re

import numpy as np
import pytest
import xarray as xr

from granet import io


def small_packing(n_grain=4):
    # grains 0-1 and 1-3 touch with the stored overlaps 1e-3 and 2e-3 (radius 0.5); 2 is a rattler
    position = np.array([[0.0, 0.0], [0.999, 0.0], [0.5, 1.5], [1.997, 0.0]])
    ds = xr.Dataset(
        {
            "position": (("grain", "xy"), position),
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
    for required in io.REQUIRED_PACKING_VARIABLES:
        ds = small_packing().drop_vars(required)
        with pytest.raises(io.GranetFileError, match=f"lacks variable.*{required}"):
            io.write_packing(ds, tmp_path / "p.nc")
    assert not (tmp_path / "p.nc").exists()


def test_optional_variables_may_be_missing_but_are_checked_when_present(tmp_path):
    optional = ["velocity", "omega", "mass", "wall", "tangential_force", "overlap"]
    minimal = small_packing().drop_vars(optional)
    back = io.load_packing(io.write_packing(minimal, tmp_path / "p.nc"))
    assert not [name for name in optional if name in back]
    np.testing.assert_allclose(io.contact_overlap(back), [1e-3, 2e-3], rtol=0, atol=1e-12)
    with pytest.raises(io.GranetFileError, match="'wall' holds 7"):
        io.validate_packing(_edit(small_packing().drop_vars("overlap"), "wall", 2, 7), "p.nc")


def _lattice_arrays(n=4):
    # an n x n square lattice of touching unit discs in the periodic box [0, n) x [0, n)
    ix, iy = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    position = np.column_stack([ix.ravel(), iy.ravel()]) + 0.5
    index = (ix * n + iy).ravel()
    right = (((ix + 1) % n) * n + iy).ravel()
    up = (ix * n + (iy + 1) % n).ravel()
    first, second = np.concatenate([index, index]), np.concatenate([right, up])
    return position, np.full(n * n, 0.5), first, second, np.arange(1.0, first.size + 1)


def test_packing_from_arrays_builds_a_valid_minimal_packing(tmp_path):
    position, radius, first, second, force = _lattice_arrays()
    ds = io.packing_from_arrays(position, radius, second, first, force, box=(0, 4, 0, 4))
    assert np.all(ds["contact_i"].values < ds["contact_j"].values)
    assert ds["periodic_box"].values.tolist() == [0.0, 4.0, 0.0, 4.0]
    assert ds["wall"].values.tolist() == [0] * 16
    # across the boundary the discs touch through their minimum image: overlap 0
    np.testing.assert_allclose(io.contact_overlap(ds), 0.0, atol=1e-12)
    back = io.load_packing(io.write_packing(ds, tmp_path / "p.nc"))
    np.testing.assert_array_equal(back["normal_force"].values, force)
    np.testing.assert_array_equal(io.packing_box(back), [0.0, 4.0, 0.0, 4.0])


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda a: {**a, "radius": a["radius"][:-1]}, "radius has shape"),
        (lambda a: {**a, "contact_j": a["contact_j"][:-1]}, "contact_j has shape"),
        (lambda a: {**a, "contact_j": a["contact_j"] + 0.5}, "non-integer"),
        (lambda a: {**a, "normal_force": np.full(a["normal_force"].size, np.nan)}, "NaN"),
        (lambda a: {**a, "wall": np.full(16, 2)}, "wall holds"),
        (lambda a: {**a, "box": (0, 1.5, 0, 4)}, "box side 1.5"),
        (lambda a: {**a, "box": (0, 4, 4, 0)}, "ylo < yhi"),
        (lambda a: {**a, "box": (0, 4, 0, 4), "position": a["position"] + 9}, "outside"),
        (lambda a: {**a, "contact_j": a["contact_i"]}, "to itself"),
    ],
)
def test_packing_from_arrays_refuses_bad_arrays(change, message):
    names = ["position", "radius", "contact_i", "contact_j", "normal_force"]
    arrays = dict(zip(names, _lattice_arrays(), strict=True))
    arrays = change({**arrays, "box": (0, 4, 0, 4)})
    args = [arrays.pop(name) for name in names]
    with pytest.raises(io.GranetFileError, match=message):
        io.packing_from_arrays(*args, **arrays)


def test_minimum_image_of_a_periodic_box():
    box = np.array([0.0, 4.0, -1.0, 1.0])
    delta = np.array([[3.5, 0.0], [-3.5, 1.5], [1.0, -0.5]])
    np.testing.assert_allclose(io.minimum_image(delta, box), [[-0.5, 0], [0.5, -0.5], [1, -0.5]])
    assert io.minimum_image(delta, None) is not None
    np.testing.assert_array_equal(io.minimum_image(delta, None), delta)


def test_written_packing_follows_cf_conventions(tmp_path):
    back = io.load_packing(io.write_packing(small_packing(), tmp_path / "p.nc"))
    assert back.attrs["Conventions"].startswith("CF-")
    for name in io.PACKING_VARIABLES:
        assert back[name].attrs["long_name"]
        assert back[name].attrs.get("units") in (None, "1"), name
    assert back["position"].attrs["units_note"] == "d (large disc diameter)"
    assert back["normal_force"].attrs["units_note"].startswith("m g")
    assert "units" not in back["contact_i"].attrs and "units" not in back["wall"].attrs
    assert back["wall"].attrs["flag_meanings"] == "bulk wall"
    assert back["wall"].attrs["flag_values"].tolist() == [0, 1]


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


# --------------------------------------------------------------------------------------------------
# inconsistent packings: each edit of a good file is refused, naming the file and the variable


def _edit(ds, name, index, value):
    values = ds[name].values.copy()
    values[index] = value
    return ds.assign({name: (ds[name].dims, values)})


def _shuffled(ds):
    # grains 0 and 3 exchange places: grains 0 and 1 are now 0.998 apart, an overlap of 0.002
    return ds.assign(position=(("grain", "xy"), ds["position"].values[[3, 1, 2, 0]]))


def _fractional(ds):
    return ds.assign(contact_j=("contact", np.array([1.5, 3.0])))


@pytest.mark.parametrize(
    "edit, variable, message",
    [
        (lambda ds: _edit(ds, "overlap", 1, -1e-3), "overlap", "negative"),
        (lambda ds: _edit(ds, "wall", 2, 7), "wall", "holds 7 at grain 2"),
        (_shuffled, "position", "has overlap 0.001 d in the file but 0.002 d"),
        (_fractional, "contact_j", "fractional grain index (1.5 at contact 0)"),
        (lambda ds: _edit(ds, "contact_i", 0, -1), "contact_i", "outside 0..3"),
        (lambda ds: _edit(ds, "contact_j", 1, 4), "contact_j", "outside 0..3"),
        (lambda ds: _edit(ds, "contact_j", 0, 0), "contact_j", "joins grain 0 to itself"),
        (lambda ds: _edit(ds, "position", (2, 1), 1e300), "position", "span 1e+300 d"),
    ],
)
def test_edited_packing_file_is_refused(tmp_path, edit, variable, message):
    good = io.write_packing(small_packing(), tmp_path / "good.nc")
    bad = edit(io.load_packing(good))
    path = tmp_path / "edited.nc"
    bad.to_netcdf(path)  # a file edited by hand, not through write_packing
    with pytest.raises(io.GranetFileError) as err:
        io.load_packing(path)
    text = str(err.value)
    assert str(path) in text and repr(variable)[1:-1] in text and message in text
    with pytest.raises(io.GranetFileError, match=re.escape(message)):
        io.write_packing(bad, tmp_path / "new.nc")
    assert not (tmp_path / "new.nc").exists()
    assert io.load_packing(good)["overlap"].values.tolist() == [1e-3, 2e-3]


def test_duplicate_pair_is_refused_in_either_order(tmp_path):
    ds = small_packing()
    doubled = ds.isel(contact=[0, 1, 0])
    swapped = doubled.assign(
        contact_i=("contact", np.array([0, 1, 1])), contact_j=("contact", np.array([1, 3, 0]))
    )
    for bad in (doubled, swapped):
        with pytest.raises(io.GranetFileError, match=r"pair of grains \(0, 1\) is listed as more"):
            io.validate_packing(bad, "p.nc")


def test_overlap_tolerance_admits_rounding_only():
    ds = small_packing()
    exact = 1.0 - np.hypot(0.999, 0.0)  # what the DEM stores for grains 0 and 1
    io.validate_packing(_edit(ds, "overlap", 0, exact), "p.nc")
    with pytest.raises(io.GranetFileError, match="disagree"):
        io.validate_packing(_edit(ds, "overlap", 0, exact + 1e-6), "p.nc")


def test_dem_packing_passes_the_consistency_checks(tmp_path):
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing

    path = io.write_packing(simulate_packing(sample_parameters("A"), 32, seed=1), tmp_path / "p.nc")
    io.load_packing(path)


# --------------------------------------------------------------------------------------------------
# provenance: the commit of granet's own repository, never of a repository around an install


def _git(cwd, *args):
    import subprocess

    command = ["git", "-c", "user.name=t", "-c", "user.email=t@t", "-c", "commit.gpgsign=false"]
    done = subprocess.run([*command, *args], cwd=cwd, capture_output=True, text=True, check=True)
    return done.stdout.strip()


def _commit_seen_by(package_parent):
    import subprocess
    import sys

    env = dict(os.environ, PYTHONPATH=str(package_parent))
    code = "import granet, granet.io; print(granet.__file__); print(granet.io.git_commit())"
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, check=True
    )
    where, commit = done.stdout.strip().splitlines()
    assert where.startswith(str(package_parent))
    return commit


@pytest.mark.parametrize("project_layout", [True, False])
def test_git_commit_is_that_of_granet_itself(tmp_path, project_layout):
    import shutil

    import granet

    repo = tmp_path / "repo"
    parent = repo / "src" if project_layout else repo / "venv" / "site-packages"
    shutil.copytree(
        os.path.dirname(granet.__file__),
        parent / "granet",
        ignore=shutil.ignore_patterns("__pycache__", "*.nbi", "*.nbc"),
    )
    (repo / "README").write_text("a project that is not granet\n")
    _git(repo, "init", "-q")
    _git(repo, "add", "-A")
    _git(repo, "commit", "-q", "-m", "first")
    head = _git(repo, "rev-parse", "HEAD")
    expected = head if project_layout else f"release {granet.__version__}"
    assert _commit_seen_by(parent) == expected
    if project_layout:
        # rewritten study outputs are not source; an edited source file is
        (repo / "results").mkdir()
        (repo / "results" / "dataset.nc").write_text("old\n")
        _git(repo, "add", "-A")
        _git(repo, "commit", "-q", "-m", "results")
        head = _git(repo, "rev-parse", "HEAD")
        (repo / "results" / "dataset.nc").write_text("new\n")
        assert _commit_seen_by(parent) == head
        (repo / "README").write_text("edited\n")
        assert _commit_seen_by(parent) == head + "-dirty"


# --------------------------------------------------------------------------------------------------
# a writer killed with SIGKILL leaves a temporary; the next write of the same target removes it


def test_temporary_of_a_killed_writer_is_removed_on_the_next_write(tmp_path):
    import subprocess
    import sys

    target = tmp_path / "p.txt"
    other = tmp_path / ".q.txt.tmp"  # not a temporary of p.txt: kept
    other.write_bytes(b"")
    code = (
        "import os, signal, sys; from granet.io import atomic_output\n"
        "with atomic_output(sys.argv[1]) as tmp:\n"
        "    tmp.write_bytes(b'half')\n"
        "    os.kill(os.getpid(), signal.SIGKILL)\n"
    )
    done = subprocess.run([sys.executable, "-c", code, str(target)], capture_output=True)
    assert done.returncode == -9
    left = sorted(p.name for p in tmp_path.iterdir())
    assert len(left) == 2 and left[0].startswith(".p.txt.") and left[0].endswith(".tmp")
    io.write_text_atomic("new\n", target)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".q.txt.tmp", "p.txt"]
    assert target.read_text() == "new\n"


def test_temporary_of_a_live_writer_is_kept(tmp_path):
    target = tmp_path / "p.txt"
    with io.atomic_output(target) as tmp:  # this process is alive: its temporary stays
        assert io.remove_stale_temporaries(target) == []
        assert tmp.exists()
        tmp.write_text("done\n")
    old = tmp_path / ".p.txt.abc123.tmp"  # the older naming, untouched for two days
    old.write_bytes(b"")
    os.utime(old, (0, 0))
    assert io.remove_stale_temporaries(target) == [old]
    assert target.read_text() == "done\n"
