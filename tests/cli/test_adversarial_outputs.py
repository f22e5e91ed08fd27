"""Adversarial inputs of the granet command: outputs, input files and values that once got through
or were handled weakly. Each is refused with one line naming the problem, exit status 2, no
traceback, and nothing already written is changed; the valid neighbours of each case still pass.
"""

from __future__ import annotations

import errno
import os
import stat
from pathlib import Path

import numpy as np
import pytest
import xarray as xr

from granet import io
from granet.cli import main
from granet.limits import MAX_THRESHOLD
from granet.network import analyze_packing
from granet.network.graph import bulk_contacts, mean_normal_force
from granet.network.percolation import percolation_sweep, percolation_sweep_edges
from granet.network.synthetic import lattice_packing, periodic_square_packing

DEV_NULL = Path("/dev/null")


def run_cli(capsys, *argv: str) -> tuple[int, str]:
    """(exit status, stderr) of ``granet argv`` run in this process."""
    code = main([str(arg) for arg in argv])
    return code, capsys.readouterr().err


def snapshot(folder) -> dict[str, object]:
    """Every entry below ``folder``: the bytes of a regular file, the kind of anything else (a
    FIFO is never opened: reading it would block)."""
    found = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs + files:
            path = os.path.join(root, name)
            mode = os.lstat(path).st_mode
            if stat.S_ISREG(mode):
                with open(path, "rb") as handle:
                    found[os.path.relpath(path, folder)] = handle.read()
            else:
                found[os.path.relpath(path, folder)] = stat.S_IFMT(mode)
    return found


def assert_refused(capsys, workdir, argv, message, code=2):
    before = snapshot(workdir)
    status, err = run_cli(capsys, *argv)
    assert status == code, err
    assert message in err, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert snapshot(workdir) == before
    return err


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A folder with a packing (p.nc), an earlier result (old.nc), a folder and a FIFO. A guard
    on os.replace keeps any device or FIFO from being replaced, even where a refusal is missing
    (other renames, numba's cache files among them, go through)."""
    monkeypatch.chdir(tmp_path)
    io.write_packing(lattice_packing(30, seed=0), tmp_path / "p.nc")
    (tmp_path / "old.nc").write_bytes(b"an earlier result")
    (tmp_path / "folder").mkdir()
    os.mkfifo(tmp_path / "fifo")
    real_replace = os.replace

    def guarded_replace(source, target, *args, **kwargs):
        try:
            mode = os.stat(target).st_mode
        except FileNotFoundError:
            mode = stat.S_IFREG
        if not (stat.S_ISREG(mode) or stat.S_ISDIR(mode)):
            raise AssertionError(f"os.replace onto {target}, which is not a regular file")
        return real_replace(source, target, *args, **kwargs)

    monkeypatch.setattr(os, "replace", guarded_replace)
    return tmp_path


@pytest.fixture
def no_work(monkeypatch):
    """Every command's work replaced by a failure: a refusal must come before it."""
    import granet.dem.protocol
    import granet.interop.csv
    import granet.network
    import granet.study.dataset

    def never(*args, **kwargs):
        raise AssertionError("the work started before the output was checked")

    monkeypatch.setattr(granet.network, "analyze_packing", never)
    monkeypatch.setattr(granet.io, "load_packing", never)
    monkeypatch.setattr(granet.interop.csv, "read_csv_packing", never)
    monkeypatch.setattr(granet.study.dataset, "gather", never)
    monkeypatch.setattr(granet.dem.protocol, "simulate_packing", never)


@pytest.fixture(scope="module")
def dataset_file(tmp_path_factory):
    """A small study dataset file, as granet gather writes it."""
    from granet.study.dataset import gather, write_dataset
    from granet.testing.study import small_config, write_blocks

    folder = tmp_path_factory.mktemp("study")
    config = small_config()
    path = folder / "dataset.nc"
    write_dataset(gather(write_blocks(config, folder / "blocks"), config), path)
    return path


def write_tables(folder, particles, contacts):
    (folder / "P.csv").write_text(particles)
    (folder / "C.csv").write_text(contacts)
    return ["import", "--format", "csv", "--particles", "P.csv", "--contacts", "C.csv"]


#: one argv per subcommand that writes a file, the output path left to append
WRITERS = {
    "analyze": ["analyze", "p.nc", "--thresholds", "0,1", "-o"],
    "export-graphml": ["export", "p.nc", "--graphml"],
    "export-lammps": ["export", "p.nc", "--lammps-data"],
    "import": ["import", "--format", "csv", "--particles", "p.nc", "--contacts", "p.nc", "-o"],
    "gather": ["gather", "p.nc", "-o"],
    "simulate": ["simulate", "--sample", "A", "--n", "16", "--seed", "0", "--quiet", "-o"],
}
OPTION = {"export-graphml": "--graphml", "export-lammps": "--lammps-data"}


# -- 1. an output that is a device node, a FIFO or another special file ----------------------------


@pytest.mark.parametrize("writer", WRITERS)
def test_an_output_that_is_a_fifo_is_refused_not_replaced(capsys, workdir, no_work, writer):
    option = OPTION.get(writer, "-o")
    assert_refused(
        capsys, workdir, [*WRITERS[writer], "fifo"],
        f"{option} fifo: is a named pipe (FIFO), not a regular file",
    )  # fmt: skip
    assert stat.S_ISFIFO(os.stat(workdir / "fifo").st_mode)


@pytest.mark.skipif(not DEV_NULL.exists(), reason="no /dev/null")
@pytest.mark.parametrize("writer", WRITERS)
def test_an_output_that_is_a_device_is_refused_not_replaced(capsys, workdir, no_work, writer):
    option = OPTION.get(writer, "-o")
    os.symlink(DEV_NULL, workdir / "link-to-null")
    for target in (str(DEV_NULL), "link-to-null"):
        assert_refused(
            capsys, workdir, [*WRITERS[writer], target],
            f"{option} {target}: is a character device, not a regular file",
        )  # fmt: skip
    assert stat.S_ISCHR(os.stat(DEV_NULL).st_mode)


def test_figures_into_a_device_or_a_fifo_is_refused(capsys, workdir):
    argv = ["figures", "old.nc", "--packing", "p.nc", "-o"]
    assert_refused(capsys, workdir, [*argv, "fifo"], "-o fifo: is a named pipe (FIFO)")
    if DEV_NULL.exists():
        assert_refused(capsys, workdir, [*argv, str(DEV_NULL)], "is a character device")


def test_the_library_writer_refuses_a_special_file(workdir):
    with pytest.raises(io.GranetFileError, match="is a named pipe"):
        io.write_text_atomic("text", workdir / "fifo")
    assert stat.S_ISFIFO(os.stat(workdir / "fifo").st_mode)


def test_ordinary_outputs_are_still_written(capsys, workdir):
    """Replacing an earlier result, a link to a regular file, and a path in new folders."""
    os.symlink("old.nc", workdir / "link.nc")
    for output in ("old.nc", "link.nc", "new/sub/m.nc"):
        status, err = run_cli(capsys, "analyze", "p.nc", "--thresholds", "0,1", "-o", output)
        assert status == 0, err
        assert io.load_metrics(output)["f"].values.tolist() == [0.0, 1.0]
    assert not [name for name in os.listdir(workdir) if name.endswith(".tmp")]


# -- 2. one path given twice -----------------------------------------------------------------------


def test_export_to_the_same_path_twice_is_refused(capsys, workdir, no_work):
    os.symlink("x.out", workdir / "link.out")
    (workdir / "x.out").write_text("an earlier export")
    os.link(workdir / "x.out", workdir / "hard.out")
    for second in ("x.out", "./x.out", "folder/../x.out", str(workdir / "x.out"), "link.out",
                   "hard.out"):  # fmt: skip
        assert_refused(
            capsys, workdir, ["export", "p.nc", "--graphml", "x.out", "--lammps-data", second],
            f"--graphml x.out and --lammps-data {second} name the same file",
        )  # fmt: skip


def test_export_to_two_different_paths_writes_both(capsys, workdir):
    argv = ["export", "p.nc", "--graphml", "g.graphml", "--lammps-data", "p.data"]
    status, err = run_cli(capsys, *argv)
    assert status == 0, err
    assert (workdir / "g.graphml").stat().st_size and (workdir / "p.data").stat().st_size


# -- 3. outputs that cannot be created, checked before any work ------------------------------------


@pytest.mark.skipif(not Path("/proc/self").is_dir(), reason="no /proc")
@pytest.mark.parametrize("writer", WRITERS)
def test_an_output_under_proc_is_refused_before_any_work(capsys, workdir, no_work, writer):
    option = OPTION.get(writer, "-o")
    for target in ("/proc/granet-output.nc", "/proc/granet-new/output.nc"):
        assert_refused(
            capsys, workdir, [*WRITERS[writer], target],
            f"{option} {target}: cannot create a file in /proc",
        )  # fmt: skip


@pytest.mark.parametrize("writer", WRITERS)
def test_a_name_whose_temporary_is_too_long_is_refused_before_any_work(
    capsys, workdir, no_work, writer
):
    option = OPTION.get(writer, "-o")
    name_max = os.pathconf(workdir, "PC_NAME_MAX")
    fits = "n" * (name_max - 3) + ".nc"  # a legal name, but its temporary name is longer
    err = assert_refused(
        capsys, workdir, [*WRITERS[writer], fits],
        f"{option} {fits}: the file name is too long: it is written under a temporary name",
    )  # fmt: skip
    assert f"above the {name_max} bytes the file system allows" in err
    too_long = "f" * (name_max + 1)
    assert_refused(
        capsys, workdir, [*WRITERS[writer], f"{too_long}/out.nc"],
        "of 256 bytes is longer than the file system allows" if name_max == 255 else "longer",
    )  # fmt: skip


def test_the_longest_name_the_temporary_allows_is_written(capsys, workdir):
    name_max = os.pathconf(workdir, "PC_NAME_MAX")
    _, err = run_cli(capsys, "analyze", "p.nc", "-o", "n" * name_max)
    allowed = int(err.split("use a name of at most ")[1].split()[0])
    name = "n" * (allowed - 3) + ".nc"
    status, err = run_cli(capsys, "analyze", "p.nc", "--thresholds", "0", "-o", name)
    assert status == 0, err
    assert (workdir / name).is_file()


def test_the_output_check_leaves_nothing_behind(workdir):
    before = snapshot(workdir)
    io.check_output_path(workdir / "new.nc")
    io.check_output_path(workdir / "missing" / "new.nc")
    io.check_output_folder(workdir / "figures")
    io.check_output_folder(workdir / "folder")
    assert snapshot(workdir) == before


# -- 4. a full disk during the write ---------------------------------------------------------------


def test_a_full_disk_while_writing_netcdf_is_one_line_and_keeps_the_old_file(
    capsys, workdir, monkeypatch
):
    def fills_the_disk(self, path, *args, **kwargs):
        Path(path).write_bytes(b"\x89HDF\r\n\x1a\n part of a file")
        # what netCDF-C raises when HDF5 cannot write a chunk (ENOSPC, seen on a full tmpfs)
        raise RuntimeError("NetCDF: HDF error")

    monkeypatch.setattr(xr.Dataset, "to_netcdf", fills_the_disk)
    assert_refused(
        capsys, workdir, ["analyze", "p.nc", "--thresholds", "0,1", "-o", "old.nc"],
        "old.nc: writing failed: NetCDF: HDF error",
    )  # fmt: skip


def test_a_full_disk_while_writing_text_is_one_line_and_keeps_the_old_file(
    capsys, workdir, monkeypatch
):
    def fills_the_disk(self, *args, **kwargs):
        with open(self, "w") as handle:
            handle.write("granet packing (atom")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(Path, "write_text", fills_the_disk)
    err = assert_refused(
        capsys, workdir, ["export", "p.nc", "--lammps-data", "old.nc"],
        f"old.nc: writing failed: {os.strerror(errno.ENOSPC)}",
    )  # fmt: skip
    assert "bytes free on its file system" in err and "unchanged" in err


def test_a_full_disk_while_writing_graphml_is_one_line(capsys, workdir, monkeypatch):
    import networkx as nx

    def fills_the_disk(graph, path, *args, **kwargs):
        Path(path).write_text("<?xml")
        raise OSError(errno.ENOSPC, os.strerror(errno.ENOSPC))

    monkeypatch.setattr(nx, "write_graphml", fills_the_disk)
    assert_refused(
        capsys, workdir, ["export", "p.nc", "--graphml", "old.nc"], "old.nc: writing failed"
    )


# -- 5. a directory given where a file is expected -------------------------------------------------


@pytest.mark.parametrize(
    "argv, message",
    [
        (["analyze", "folder", "-o", "m.nc"], "folder: is a directory"),
        (["export", "folder", "--graphml", "g.graphml"], "folder: is a directory"),
        (
            ["import", "--format", "csv", "--particles", "folder", "--contacts", "p.nc",
             "-o", "x.nc"],
            "--particles folder: is a directory",
        ),
        (
            ["import", "--format", "lammps", "--particles", "p.nc", "--contacts", "folder",
             "-o", "x.nc"],
            "--contacts folder: is a directory",
        ),
        (["gather", "folder", "-o", "d.nc"], "folder: is a directory"),
        (["gather", "p.nc", "-o", "d.nc", "--config", "folder"], "--config folder: is a directory"),
        (["figures", "folder", "--packing", "p.nc", "-o", "figs"], "folder: is a directory"),
        (["figures", "dataset.nc", "--packing", "folder", "-o", "figs"], "folder: is a directory"),
        (
            ["simulate", "--sample", "A", "--n", "16", "--seed", "0", "-o", "x.nc",
             "--config", "folder"],
            "--config folder: is a directory",
        ),
    ],
)  # fmt: skip
def test_a_directory_given_as_an_input_file_says_so(capsys, workdir, dataset_file, argv, message):
    os.symlink(dataset_file, workdir / "dataset.nc")
    assert_refused(capsys, workdir, argv, message)


def test_a_fifo_given_as_an_input_table_is_refused_unread(capsys, workdir):
    argv = ["import", "--format", "csv", "--particles", "fifo", "--contacts", "p.nc"]
    assert_refused(
        capsys, workdir, [*argv, "-o", "x.nc"], "--particles fifo: is a named pipe (FIFO)"
    )


# -- 6. figures given a packing instead of a dataset -----------------------------------------------


def test_figures_given_a_packing_or_metrics_says_what_the_file_is(capsys, workdir):
    argv = ["figures", "p.nc", "--packing", "p.nc", "-o", "figs"]
    assert_refused(
        capsys, workdir, argv,
        "p.nc: is a granet-packing file, expected a study dataset (granet-study",
    )  # fmt: skip
    io.write_metrics(analyze_packing("p.nc", [0.0, 1.0]), workdir / "m.nc")
    argv = ["figures", "m.nc", "--packing", "p.nc", "-o", "figs"]
    assert_refused(capsys, workdir, argv, "m.nc: is a granet-metrics file")
    xr.Dataset({"x": ("a", [1.0])}).to_netcdf(workdir / "other.nc")
    argv = ["figures", "other.nc", "--packing", "p.nc", "-o", "figs"]
    assert_refused(capsys, workdir, argv, "other.nc: is a netCDF file without granet_kind")


def test_figures_of_a_study_dataset_file_are_drawn(capsys, workdir, dataset_file):
    argv = ["figures", dataset_file, "--packing", "p.nc", "-o", "figs", "--format", "png"]
    status, err = run_cli(capsys, *argv)
    assert status == 0, err
    # the paper's ten and the estimators of Fig. 8
    expected = [f"fig{i:02d}.png" for i in range(1, 11)] + ["dimensions.png"]
    assert sorted(os.listdir(workdir / "figs")) == sorted(expected)


# -- 7. numbers stored as strings ------------------------------------------------------------------


@pytest.mark.parametrize("name", ["normal_force", "tangential_force", "radius", "position"])
def test_numbers_stored_as_strings_are_refused_naming_the_variable(capsys, workdir, name):
    ds = xr.open_dataset("p.nc").load()
    ds[name] = (ds[name].dims, ds[name].values.astype(str))
    ds.to_netcdf(workdir / "strings.nc")
    for argv in (["analyze", "strings.nc", "-o", "m.nc"], ["export", "strings.nc", "--lammps-data",
                                                           "x.data"]):  # fmt: skip
        assert_refused(
            capsys, workdir, argv, f"strings.nc: variable {name!r} holds values of dtype"
        )


# -- 8. radii and positions whose derived bounds are not finite ------------------------------------


def test_a_radius_of_1e308_never_reaches_a_lammps_file_as_inf(capsys, workdir):
    ds = xr.open_dataset("p.nc").load().drop_vars("overlap")
    ds["radius"].values[0] = 1e308
    ds.to_netcdf(workdir / "huge.nc")
    assert_refused(
        capsys, workdir, ["export", "huge.nc", "--lammps-data", "x.data"],
        "huge.nc: variable 'radius': the sum of the grain diameters is not a finite number "
        "(largest radius 1e+308 d at grain 0)",
    )  # fmt: skip
    with pytest.raises(io.GranetFileError, match="the sum of the grain diameters"):
        io.packing_from_arrays([[0.0, 0.0], [1.0, 0.0]], [1e308, 0.5], [0], [1], [1.0])


def test_discs_reaching_past_the_largest_float_are_refused():
    with pytest.raises(io.GranetFileError, match="reaches beyond the largest finite number"):
        io.packing_from_arrays([[1.7e308, 0.0], [1.7e308, 1e307]], [1e307, 1e307], [0], [1], [1.0])


def test_a_periodic_box_whose_length_overflows_is_refused():
    with pytest.raises(io.GranetFileError, match="the box lengths .* are not finite numbers"):
        io.packing_from_arrays(
            [[0.0, 0.0], [1.0, 0.0], [5.0, 2.0]], [0.5] * 3, [0], [1], [1.0],
            box=(-1e308, 1e308, -1.0, 4.0),
        )  # fmt: skip


# -- 9. listed contacts that do not touch ----------------------------------------------------------


PARTICLES = "id,x,y,radius\n1,0,0,0.5\n2,1,0,0.5\n3,0.5,0.866,0.5\n4,3,0,0.5\n"


def test_imported_contacts_farther_apart_than_touching_are_refused(capsys, workdir):
    argv = write_tables(workdir, PARTICLES, "i,j,normal_force\n1,2,1\n2,3,1\n1,4,2\n")
    assert_refused(
        capsys, workdir, [*argv, "-o", "x.nc"],
        "contact 2 (grains 0, 3) does not touch: its centres are 3 d apart, 2 d more than "
        "r_i + r_j = 1 d (tolerance 0.5 d; 1 such contact(s))",
    )  # fmt: skip


def test_analyze_refuses_a_packing_whose_contacts_do_not_touch(capsys, workdir):
    ds = xr.open_dataset("p.nc").load().drop_vars("overlap")
    position = ds["position"].values
    position[[0, 7]] = position[[7, 0]]  # two grains swapped: their contacts no longer touch
    ds.to_netcdf(workdir / "swapped.nc")
    err = assert_refused(capsys, workdir, ["analyze", "swapped.nc", "-o", "m.nc"], "does not touch")
    assert "swapped.nc: variables 'position', 'radius', 'contact_i', 'contact_j'" in err


def test_contacts_of_rounded_or_jittered_positions_still_pass(capsys, workdir):
    # positions written with 3 decimals (0.866 for sqrt(3)/2) and a gap of a few percent
    argv = write_tables(
        workdir, PARTICLES.replace("0.866", "0.8661").replace("4,3,0,0.5", "4,2.03,0,0.5"),
        "i,j,normal_force\n1,2,1\n2,3,1\n1,3,2\n2,4,1\n",
    )  # fmt: skip
    status, err = run_cli(capsys, *argv, "-o", "x.nc")
    assert status == 0, err
    # the jittered-lattice networks of granet.network.synthetic list pairs apart by the jitter
    for seed in range(3):
        percolation_sweep(periodic_square_packing(40, seed=seed))


# -- 10. forces whose sum overflows ----------------------------------------------------------------


def packing_with_forces(force):
    ds = lattice_packing(30, seed=0)
    ds["normal_force"].values[:] = force
    return ds


def test_forces_whose_sum_overflows_give_a_finite_mean_force():
    ds = lattice_packing(30, seed=0)
    force = ds["normal_force"].values
    huge = force.copy()
    huge[:2] = 1e308  # their sum alone overflows
    assert np.isfinite(bulk_contacts(packing_with_forces(huge)).mean_force)
    everywhere = bulk_contacts(packing_with_forces(1e307))
    assert everywhere.mean_force == 1e307
    np.testing.assert_array_equal(everywhere.normal_force / everywhere.mean_force, 1.0)
    sweep = percolation_sweep_edges(3, [0, 1], [1, 2], [1e308, 1e308])
    assert sweep.mean_force == 1e308


def test_metrics_do_not_depend_on_the_force_unit():
    thresholds = [0.0, 0.5, 1.0, 2.0]
    ones = analyze_packing(packing_with_forces(1.0), thresholds)
    huge = analyze_packing(packing_with_forces(1e307), thresholds)
    assert huge.attrs["mean_force"] == 1e307
    base = lattice_packing(30, seed=0)
    reference = analyze_packing(base, thresholds)
    # a power of two changes the unit exactly: every f/<F> is the same number
    scaled = analyze_packing(
        packing_with_forces(base["normal_force"].values * 2.0**1000), thresholds
    )
    for name, var in reference.data_vars.items():
        np.testing.assert_array_equal(scaled[name].values, var.values, err_msg=name)
    for name, var in ones.data_vars.items():
        np.testing.assert_array_equal(huge[name].values, var.values, err_msg=name)


def test_ordinary_forces_keep_the_plain_mean_bit_for_bit():
    rng = np.random.default_rng(4)
    for size in (1, 7, 1000, 100_003):
        force = rng.exponential(1.0, size)
        assert mean_normal_force(force) == float(force.mean())


# -- 11. export thresholds bounded like analyze ----------------------------------------------------


def test_export_refuses_a_threshold_above_the_bound_of_analyze(capsys, workdir, no_work):
    for value in ("1e7", "inf", "nan", "-1"):
        err = assert_refused(
            capsys, workdir, ["export", "p.nc", "--graphml", "g.graphml", "--threshold", value],
            "--threshold",
        )  # fmt: skip
        if value == "1e7":
            assert f"{MAX_THRESHOLD:g}" in err
    status, err = run_cli(capsys, "analyze", "p.nc", "-o", "m.nc", "--thresholds", "1e7")
    assert status == 2 and f"{MAX_THRESHOLD:g}" in err


def test_export_at_the_largest_threshold_is_written(capsys, workdir):
    argv = ["export", "p.nc", "--graphml", "g.graphml", "--threshold", repr(MAX_THRESHOLD)]
    status, err = run_cli(capsys, *argv)
    assert status == 0, err
    assert (workdir / "g.graphml").is_file()
