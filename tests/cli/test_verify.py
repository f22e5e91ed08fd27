"""granet verify: the parser, refusals of bad input (one line, exit status 2, nothing run), and
real checks on a tiny study and calibration scan built here (reproduced: 0; a changed stored
value: 1, naming it), and the trade study's contracts against the committed dataset."""

from __future__ import annotations

import copy
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from granet.cli import main
from granet.reproducibility import compare_arrays
from granet.study.verify import summarize

ROOT = Path(__file__).resolve().parents[2]

#: the tiny study: sample A at N = 32, two seeds in one block, the test study's DEM settings
TINY_SIZE = 32


def tiny_config() -> dict:
    """config/test.yaml reduced to sample A at N = 32 (two seeds, one seed block)."""
    config = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())
    config["samples"] = {"A": {}}
    config["sizes"] = {"A": [TINY_SIZE]}
    config["workflow"].pop("figure_packing")
    return config


def run_cli(capsys, *argv: str) -> tuple[int, str, str]:
    """(exit status, stdout, stderr) of ``granet argv`` run in this process."""
    code = main(list(argv))
    captured = capsys.readouterr()
    return code, captured.out, captured.err


def assert_refused(capsys, argv, message) -> None:
    code, out, err = run_cli(capsys, *argv)
    assert code == 2, err
    assert message in err, err
    assert "Traceback" not in err
    assert len(err.strip().splitlines()) == 1, err
    assert out == ""


@pytest.fixture(scope="module")
def tiny_study(tmp_path_factory):
    """A tiny study's results folder (packings, metric blocks, dataset.nc) and its config file,
    made as the workflow makes them."""
    from granet.dem.protocol import simulate_packing
    from granet.io import write_packing
    from granet.study.blocks import analyze_block, write_block
    from granet.study.config import simulation_parameters
    from granet.study.dataset import gather, write_dataset
    from granet.study.design import study_design

    folder = tmp_path_factory.mktemp("tiny-study")
    results = folder / "results"
    config = tiny_config()
    config["workflow"]["results"] = "results"
    design = study_design(config)
    paths = []
    for seed in design.seeds:
        packing = simulate_packing(simulation_parameters(config, "A"), TINY_SIZE, seed)
        packing.attrs["sample"] = "A"
        path = results / "packings" / "A" / f"N{TINY_SIZE}" / f"seed{seed}.nc"
        write_packing(packing, path)
        paths.append(path)
    blocks = []
    for batch, millis in design.batches().items():
        block = analyze_block(paths, design.seeds, [m / 1000 for m in millis], "A", TINY_SIZE)
        path = results / "metrics" / "A" / f"N{TINY_SIZE}" / "block0" / f"f{batch}.nc"
        write_block(block, path)
        blocks.append(path)
    write_dataset(gather(blocks, config), results / "dataset.nc")
    config_path = folder / "config.yaml"
    config_path.write_text(yaml.safe_dump(config))
    return config_path, results


def test_help_lists_the_three_studies(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["verify", "--help"])
    assert stop.value.code == 0
    out = capsys.readouterr().out
    for study in ("study", "calibration", "tradeoff"):
        assert f"    {study}" in out, out
    assert "1 something differs" in out
    with pytest.raises(SystemExit):
        main(["--help"])
    assert "verify" in capsys.readouterr().out


def test_each_study_keeps_the_options_of_its_check(capsys):
    for study, options in (
        ("study", ("--config", "--results")),
        ("calibration", ("--sample", "--n", "--config", "--grid", "--results")),
        ("tradeoff", ("--seeds", "--grid", "--config", "--dataset", "--contract")),
    ):
        with pytest.raises(SystemExit):
            main(["verify", study, "--help"])
        out = capsys.readouterr().out
        for option in options:
            assert option in out, (study, option)


def test_an_unknown_study_is_refused_by_name(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["verify", "percolate"])
    assert stop.value.code == 2
    err = capsys.readouterr().err
    assert "invalid choice: 'percolate'" in err and "'study', 'calibration', 'tradeoff'" in err


def test_no_study_is_refused(capsys):
    with pytest.raises(SystemExit) as stop:
        main(["verify"])
    assert stop.value.code == 2
    assert "STUDY" in capsys.readouterr().err


def test_bad_input_is_refused_in_one_line_before_anything_runs(capsys, tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    config = tmp_path / "config.yaml"
    config.write_text(yaml.safe_dump(tiny_config()))
    study = ["verify", "study", "--config", str(config), "--results", str(tmp_path / "none")]
    assert_refused(capsys, [*study, "A:32"], "no such file")
    assert_refused(capsys, [*study, "A:32"], str(tmp_path / "none" / "packings" / "A" / "N32"))
    assert_refused(capsys, [*study, "A512"], "'A512': expected sample:N, e.g. A:512")
    assert_refused(capsys, [*study, "A:x"], "N 'x' is not an integer >= 1")
    assert_refused(capsys, [*study, "B:32"], "the study runs no sample 'B'")
    assert_refused(capsys, [*study, "A:64"], "runs sample A at N = 32, not 64")
    assert_refused(capsys, [*study, "A:32", "A:32:9"], "the study runs seeds 0..1, not 9")
    assert_refused(
        capsys, ["verify", "study", "A:32", "--config", "missing.yaml"], "missing.yaml: file not"
    )
    assert_refused(capsys, ["verify", "tradeoff"], "give points (setting:sample:N) and/or")
    assert_refused(
        capsys,
        ["verify", "tradeoff", "--contract", "--config", str(config), "--dataset", "no.nc"],
        "no.nc: no such file",
    )
    tradeoff = ["verify", "tradeoff", "--dataset", str(ROOT / "results" / "tradeoff.nc")]
    tradeoff += ["--config", str(ROOT / "config.yaml"), "--grid", "none.yaml"]
    assert_refused(capsys, [*tradeoff, "nosuch:A:512"], "the dataset has no setting 'nosuch'")
    assert_refused(capsys, [*tradeoff, "paper:A:512", "--seeds", "999"], "not 999")
    assert_refused(
        capsys,
        ["verify", "calibration", "P1_u1", "--config", str(config), "--grid", "no.yaml"],
        "--grid no.yaml: file not found",
    )


def test_a_calibration_setting_the_grid_lacks_is_refused(capsys, tmp_path):
    config = tmp_path / "config.yaml"
    config.write_text(yaml.safe_dump(tiny_config()))
    grid = tmp_path / "calibration.yaml"
    grid.write_text(yaml.safe_dump(tiny_grid()))
    calibration = ["verify", "calibration", "--config", str(config), "--grid", str(grid)]
    calibration += ["--results", str(tmp_path)]
    assert_refused(capsys, [*calibration, "P1_u1"], "not a setting of the calibration grid")
    assert_refused(capsys, [*calibration, "P3000_u0.05"], "runs A:32, not A:1024")
    assert_refused(capsys, [*calibration, "P3000_u0.05", "--n", "32"], "no such file")


def test_the_study_is_reproduced(capsys, tiny_study):
    config, results = tiny_study
    code, out, err = run_cli(
        capsys,
        "verify",
        "study",
        "A:32",
        "A:32:1",
        "--config",
        str(config),
        "--results",
        str(results),
    )
    assert code == 0, out + err
    lines = out.strip().splitlines()
    packings = [line for line in lines if line.startswith("packing A/N32/seed")]
    assert len(packings) == 3 and all(": identical" in line for line in packings), out
    comparisons = [line for line in lines if line.startswith("A/N32 block 0, f ")]
    # two threshold batches, each against its metric block and against dataset.nc
    assert len(comparisons) == 4, out
    assert all("variables, identical" in line for line in comparisons), out
    assert sum("dataset.nc" in line for line in comparisons) == 2


def test_a_changed_stored_value_is_named(capsys, tiny_study, tmp_path):
    config, results = tiny_study
    changed = tmp_path / "results"
    for path in results.rglob("*.nc"):
        target = changed / path.relative_to(results)
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_bytes(path.read_bytes())
    dataset_path = changed / "dataset.nc"
    with xr.open_dataset(dataset_path) as ds:
        ds = ds.load()
    ds["node_count"] = ds["node_count"] + 1
    ds.to_netcdf(dataset_path)
    code, out, err = run_cli(
        capsys, "verify", "study", "A:32", "--config", str(config), "--results", str(changed)
    )
    assert code == 1, out + err
    differing = [line for line in out.splitlines() if "DIFFERENT" in line]
    assert differing and all("dataset.nc" in line for line in differing), out
    assert all("node_count: DIFFERENT (bit-exact expected" in line for line in differing), out


def tiny_grid() -> dict:
    """A one-setting protocol scan at the tiny study's case."""
    return {
        "cases": [["A", TINY_SIZE]],
        "seeds": 2,
        "pressures": [3000.0],
        "quasi_static": [0.05],
        "overrides": {"time_step": 2.0e-4},
        "runner_up": None,
        "time_step_check": None,
    }


def test_a_calibration_point_is_reproduced(capsys, tmp_path):
    from granet.study.calibration import calibration_design, run_point
    from granet.study.calibration.measure import write_point

    config = tiny_config()
    config["workflow"]["results"] = "results"
    design = calibration_design(tiny_grid(), config)
    (setting,) = design.names
    block, point = run_point(
        design.parameters(setting, "A"), "A", TINY_SIZE, design.seeds, design.thresholds,
        lambda seed: tmp_path / "packings" / f"seed{seed}.nc", setting,
    )  # fmt: skip
    where = Path(setting) / "A" / f"N{TINY_SIZE}.nc"
    results = tmp_path / "results" / "calibration"
    write_point(point, block, results / "points" / where, results / "blocks" / where)
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    (tmp_path / "calibration.yaml").write_text(yaml.safe_dump(tiny_grid()))
    argv = ["verify", "calibration", setting, "--n", str(TINY_SIZE)]
    argv += [
        "--config",
        str(tmp_path / "config.yaml"),
        "--grid",
        str(tmp_path / "calibration.yaml"),
    ]
    argv += ["--results", str(tmp_path / "results")]
    code, out, err = run_cli(capsys, *argv)
    assert code == 0, out + err
    assert out.startswith(f"{setting} A/N{TINY_SIZE}: ") and "variables, identical" in out, out


def test_the_committed_contracts_are_the_trade_datasets(capsys, tmp_path):
    argv = ["verify", "tradeoff", "--contract", "--dataset", str(ROOT / "results" / "tradeoff.nc")]
    argv += ["--grid", str(ROOT / "config" / "tradeoff.yaml")]
    code, out, err = run_cli(capsys, *argv, "--config", str(ROOT / "config.yaml"))
    assert code == 0, out + err
    assert "is the dataset's" in out.splitlines()[-1]
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    changed = copy.deepcopy(config)
    changed["presets"]["fast"]["contract"]["tolerance"] = 0.3
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(changed))
    code, out, err = run_cli(capsys, *argv, "--config", str(path))
    assert code == 1, out + err
    assert "presets.fast.contract" in out


def test_the_summary_names_what_differs():
    same = compare_arrays("node_count", np.arange(3), np.arange(3))
    rounding = compare_arrays("box_dimension", np.array([1.5]), np.array([1.5 + 1e-15]))
    other = compare_arrays("node_count", np.arange(3), np.arange(1, 4))
    assert summarize([same]) == "identical"
    assert summarize([same, rounding]) == "identical; equal to rounding only: box_dimension"
    text = summarize([other, rounding], ["steps: not in the stored point"])
    assert text.startswith("DIFFERENT ['node_count: DIFFERENT (bit-exact expected")
    assert "'steps: not in the stored point'" in text and text.endswith("box_dimension")
