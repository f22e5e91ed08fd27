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
