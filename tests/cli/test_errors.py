"""User errors of the granet command: one line naming the problem, an exit status, no traceback,
and nothing already written changed; and the by-hand chain simulate -> analyze -> gather."""

from __future__ import annotations

import os
import signal

import numpy as np
import pytest
import xarray as xr

from granet.cli import EXIT_INTERRUPTED, main
from granet.io import write_packing
from granet.limits import MAX_GRAINS, MAX_THRESHOLDS
from granet.network.synthetic import lattice_packing


def run_cli(capsys, *argv: str) -> tuple[int, str]:
    """(exit status, stderr) of ``granet argv`` run in this process."""
    code = main(list(argv))
    err = capsys.readouterr().err
    return code, err


def snapshot(folder) -> dict[str, bytes | None]:
    """Every entry of ``folder`` (recursively) with its bytes; None for a folder."""
    found = {}
    for root, dirs, files in os.walk(folder):
        for name in dirs:
            found[os.path.relpath(os.path.join(root, name), folder)] = None
        for name in files:
            path = os.path.join(root, name)
            with open(path, "rb") as handle:
                found[os.path.relpath(path, folder)] = handle.read()
    return found


@pytest.fixture
def workdir(tmp_path, monkeypatch):
    """A folder holding an existing output (old.nc) that no refused command may touch."""
    monkeypatch.chdir(tmp_path)
    (tmp_path / "old.nc").write_bytes(b"an earlier result")
    (tmp_path / "folder").mkdir()
    return tmp_path


def assert_refused(capsys, workdir, argv, message, code=2):
    before = snapshot(workdir)
    status, err = run_cli(capsys, *argv)
    assert status == code, err
    assert message in err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert snapshot(workdir) == before


SIMULATE = ["simulate", "--sample", "A", "--n", "16", "--seed", "0", "--quiet"]


@pytest.mark.parametrize(
    "extra, message",
    [
        (
            ["-o", "old.nc", "--set", "friction=[1"],
            "--set 'friction=[1': the value is not valid YAML",
        ),
        (["-o", "folder"], "-o folder: is a directory"),
        (["-o", "old.nc/x.nc"], "-o old.nc/x.nc: old.nc is not a directory"),
        (["-o", "old.nc", "--config", "missing.yaml"], "--config missing.yaml: file not found"),
    ],
)
def test_simulate_bad_input_is_one_line(capsys, workdir, extra, message):
    assert_refused(capsys, workdir, [*SIMULATE, *extra], message)


def test_yaml_error_in_config_names_the_file(capsys, workdir):
    (workdir / "bad.yaml").write_text("dem: {friction: [1\n")
    assert_refused(
        capsys, workdir, [*SIMULATE, "-o", "old.nc", "--config", "bad.yaml"],
        "--config bad.yaml: not valid YAML",
    )  # fmt: skip


@pytest.mark.parametrize("seed", ["-1", str(2**64)])
def test_seed_out_of_range_names_seed(capsys, workdir, seed):
    argv = ["simulate", "--sample", "A", "--n", "16", "--seed", seed, "-o", "old.nc"]
    assert_refused(
        capsys, workdir, argv, f"--seed must be an integer from 0 to 2^64 - 1, got {seed}"
    )


def test_grain_count_above_the_limit_is_refused_before_allocating(capsys, workdir, monkeypatch):
    import granet.dem.protocol

    def never(*args, **kwargs):
        raise AssertionError("simulate_packing called")

    monkeypatch.setattr(granet.dem.protocol, "simulate_packing", never)
    argv = ["simulate", "--sample", "A", "--n", "10000000", "--seed", "0", "-o", "new.nc"]
    assert_refused(capsys, workdir, argv, f"--n = 10000000 is above the limit {MAX_GRAINS}")
    _, err = run_cli(capsys, *argv)
    assert "--max-grains" in err
    # the knob raises the limit: the same count then reaches the simulation
    with pytest.raises(AssertionError, match="simulate_packing called"):
        main([*argv, "--max-grains", "10000000", "--quiet"])


@pytest.fixture
def live_interrupt():
    """Ctrl-C live, as at a terminal: a process started in the background by a non-interactive
    shell inherits SIGINT ignored, and granet simulate then leaves it ignored (on purpose)."""
    previous = signal.signal(signal.SIGINT, signal.default_int_handler)
    yield
    signal.signal(signal.SIGINT, previous)


def test_interrupt_is_one_line_and_status_130(capsys, workdir, monkeypatch, live_interrupt):
    import granet.dem.protocol

    def interrupted(params, n, seed, progress):
        os.kill(os.getpid(), signal.SIGINT)  # what Ctrl-C sends, here during kernel loading
        progress({})  # the next progress report, between two kernel calls, stops the run
        raise AssertionError("SIGINT did not interrupt at the progress report")

    monkeypatch.setattr(granet.dem.protocol, "simulate_packing", interrupted)
    assert_refused(
        capsys, workdir, [*SIMULATE, "-o", "old.nc"], "granet simulate: interrupted",
        code=EXIT_INTERRUPTED,
    )  # fmt: skip
    assert signal.getsignal(signal.SIGINT) is signal.default_int_handler


def test_second_interrupt_stops_at_once(capsys, workdir, monkeypatch, live_interrupt):
    import granet.dem.protocol

    def interrupted_twice(params, n, seed, progress):
        os.kill(os.getpid(), signal.SIGINT)
        os.kill(os.getpid(), signal.SIGINT)
        raise AssertionError("a second SIGINT did not interrupt")

    monkeypatch.setattr(granet.dem.protocol, "simulate_packing", interrupted_twice)
    assert_refused(
        capsys, workdir, [*SIMULATE, "-o", "old.nc"], "granet simulate: interrupted",
        code=EXIT_INTERRUPTED,
    )  # fmt: skip


@pytest.fixture
def packing(workdir):
    path = workdir / "p.nc"
    write_packing(lattice_packing(30, seed=0), path)
    return path


def test_analyze_refuses_to_replace_its_input(capsys, workdir, packing):
    for output in ("p.nc", "./p.nc", str(packing), "folder/../p.nc"):
        assert_refused(
            capsys, workdir, ["analyze", "p.nc", "-o", output],
            f"-o {output} is the input file p.nc: it would be replaced",
        )  # fmt: skip
    os.link(packing, workdir / "hard.nc")
    assert_refused(capsys, workdir, ["analyze", "p.nc", "-o", "hard.nc"], "is the input file")


def test_analyze_seed_out_of_range_names_seed(capsys, workdir, packing):
    argv = ["analyze", "p.nc", "-o", "old.nc", "--seed", str(2**64)]
    assert_refused(capsys, workdir, argv, "--seed must be an integer from 0 to 2^64 - 1")


def test_analyze_option_below_one_is_named(capsys, workdir, packing):
    argv = ["analyze", "p.nc", "-o", "old.nc", "--thresholds", "0,1", "--cbb-trials", "0"]
    assert_refused(capsys, workdir, argv, "cbb_trials must be >= 1, got 0")


def test_absurd_position_in_a_packing_is_refused(capsys, workdir, packing):
    ds = xr.open_dataset(packing).load()
    ds["position"].values[3, 0] = 1e300  # a rattler-free edit would also be caught as mismatch
    ds.to_netcdf(workdir / "far.nc")
    assert_refused(
        capsys, workdir, ["analyze", "far.nc", "-o", "old.nc", "--thresholds", "0,1"],
        "far.nc: variable 'position': the grains span 1e+300 d",
    )  # fmt: skip


def test_gather_yaml_error_and_same_output(capsys, workdir):
    (workdir / "bad.yaml").write_text("samples: [A\n")
    assert_refused(
        capsys, workdir, ["gather", "old.nc", "-o", "new.nc", "--config", "bad.yaml"],
        "--config bad.yaml: not valid YAML",
    )  # fmt: skip
    assert_refused(capsys, workdir, ["gather", "old.nc", "-o", "old.nc"], "is the input file")


@pytest.mark.slow
def test_by_hand_chain_of_the_readme(capsys, workdir):
    """simulate -> analyze -> gather with no workflow: the packing records its sample."""
    assert (
        main(["simulate", "--sample", "A", "--n", "32", "--seed", "3", "-o", "p.nc", "--quiet"])
        == 0
    )
    assert xr.open_dataset("p.nc").attrs["sample"] == "A"
    assert main(["analyze", "p.nc", "-o", "m.nc", "--thresholds", "0,0.5,1"]) == 0
    assert main(["gather", "m.nc", "-o", "g.nc"]) == 0
    capsys.readouterr()
    with xr.open_dataset("g.nc") as ds:
        assert list(ds["sample"].values) == ["A"]
        assert list(ds["N"].values) == [32]
        assert list(ds["seed"].values) == [3]
        metrics = xr.open_dataset("m.nc")
        np.testing.assert_array_equal(
            ds["mean_degree"].sel(sample="A", N=32, seed=3).values, metrics["mean_degree"].values
        )


def test_analyze_threshold_grid_above_the_limit_is_refused_before_reading(
    capsys, workdir, packing, monkeypatch
):
    import granet.network

    def never(*args, **kwargs):
        raise AssertionError("analyze_packing called")

    monkeypatch.setattr(granet.network, "analyze_packing", never)
    # 3·10^9 thresholds: once 23.8 GB before the kernel killed the process
    argv = ["analyze", "p.nc", "-o", "old.nc", "--thresholds", "0:3:1e-9"]
    assert_refused(
        capsys, workdir, argv,
        f"--thresholds '0:3:1e-9': 3000000001 thresholds, above the limit of {MAX_THRESHOLDS} "
        "(raise it with --max-thresholds",
    )  # fmt: skip
    # the knob raises the limit: 61 thresholds pass --max-thresholds 61, not 60
    small = ["analyze", "p.nc", "-o", "new.nc", "--thresholds", "0:3:0.05"]
    assert_refused(capsys, workdir, [*small, "--max-thresholds", "60"], "above the limit of 60")
    with pytest.raises(AssertionError, match="analyze_packing called"):
        main([*small, "--max-thresholds", "61"])
    assert_refused(
        capsys, workdir, [*small, "--max-thresholds", "0"],
        "--max-thresholds must be a positive integer, got 0",
    )  # fmt: skip
