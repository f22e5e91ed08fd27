"""granet info, granet plot, and the progress bars of analyze, gather and simulate."""

from __future__ import annotations

import io
import sys
from pathlib import Path

import matplotlib.image
import numpy as np
import pytest
import xarray as xr
import yaml

from granet import __version__
from granet.cli import main
from granet.dem import sample_parameters
from granet.dem.protocol import simulate_packing
from granet.io import write_metrics, write_netcdf_atomic, write_packing
from granet.network import analyze_packing
from granet.network.synthetic import periodic_square_packing
from granet.testing.study import small_config, write_blocks

THRESHOLDS = [0.0, 0.5, 1.0, 1.5, 2.0]


@pytest.fixture(scope="module")
def files(tmp_path_factory) -> dict[str, Path]:
    """Small files of each kind granet writes: two packings (N = 64), their metrics, the dataset
    gathered from them by the CLI, a periodic packing."""
    folder = tmp_path_factory.mktemp("files")
    paths = {}
    for seed in (1, 2):
        packing = simulate_packing(sample_parameters("A"), 64, seed=seed)
        packing.attrs["sample"] = "A"
        paths[f"packing{seed}"] = write_packing(packing, folder / f"packing{seed}.nc")
        metrics = analyze_packing(paths[f"packing{seed}"], THRESHOLDS)
        paths[f"metrics{seed}"] = write_metrics(metrics, folder / f"metrics{seed}.nc")
    paths["dataset"] = folder / "dataset.nc"
    gathered = ["gather", str(paths["metrics1"]), str(paths["metrics2"])]
    assert main([*gathered, "-o", str(paths["dataset"])]) == 0
    paths["periodic"] = write_packing(periodic_square_packing(8, seed=3), folder / "periodic.nc")
    return paths


def info(capsys, path, *options) -> str:
    status = main(["info", str(path), *options])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert err == ""
    return out


# -- granet info ---------------------------------------------------------------------------------


def test_info_on_a_packing(capsys, files):
    out = info(capsys, files["packing1"])
    assert out.startswith(f"{files['packing1']}: granet packing (granet_kind granet-packing)")
    assert f"granet {__version__}, git commit " in out
    assert "grain = 180, xy = 2" in out
    assert "64 bulk, 116 wall" in out
    assert "bulk–bulk" in out and "walls of grains" in out
    lines = out.splitlines()
    assert "  sample       A" in lines and "  seed         1" in lines
    # the variables with the CF descriptions granet.io.describe_packing gives them
    assert any(line.split()[:3] == ["position", "(grain,", "xy)"] for line in lines)
    assert any("normal_force" in line and "normal force" in line for line in lines)
    assert "parameters (granet.dem.SimulationParameters)" in lines
    assert "  friction = 0.5" in lines and "  target_pressure = 3000.0" in lines
    assert "results" in lines and any(line.startswith("  packing_fraction = ") for line in lines)


def test_info_on_a_periodic_packing(capsys, files):
    out = info(capsys, files["periodic"])
    assert "64 bulk, 0 wall" in out
    assert "periodic box [0, 8) x [0, 8) d" in out
    # a packing that records no DEM run lists what made it as attributes
    assert "parameters (granet.dem.SimulationParameters)" not in out
    assert "generator = granet.network.synthetic.periodic_square_packing" in out


def test_info_on_metrics(capsys, files):
    out = info(capsys, files["metrics1"])
    lines = out.splitlines()
    assert lines[0].endswith("granet metrics of one packing (granet_kind granet-metrics), "
                             "written by granet analyze")  # fmt: skip
    assert "  packing      packing1.nc" in lines  # the file name analyze records
    assert "  N            64 bulk grains" in lines
    assert "  thresholds   f/<F> = 0, 0.5, 1, 1.5, 2" in lines
    assert any(line.startswith("  packing by   granet ") for line in lines)
    assert "packing parameters (granet.dem.SimulationParameters)" in lines
    assert "analysis options" in lines and "  cbb_trials = 1" in lines
    assert "variables: " in out and "--variables" in out
    listed = info(capsys, files["metrics1"], "--variables")
    assert any(line.split()[0] == "mean_degree" for line in listed.splitlines()[1:] if line)


def test_info_on_a_gathered_dataset(capsys, files):
    out = info(capsys, files["dataset"])
    lines = out.splitlines()
    assert "granet study dataset (granet_kind granet-study), written by granet gather" in lines[0]
    assert f"granet {__version__}, git commit " in out
    assert "  samples      A" in lines and "  sizes N      64" in lines
    assert "  seeds        1-2 (2)" in lines
    assert "run (sample: N = size, seeds with values)" in lines
    assert "  A  N = 64 (seeds 1-2)" in lines
    assert "missing combinations: none" in lines
    assert "config: none recorded (gathered without --config)" in lines
    assert "mean_degree_mean" in info(capsys, files["dataset"], "--variables")


def test_info_on_a_dataset_gathered_with_a_config(capsys, tmp_path):
    config = small_config(seeds=2)
    paths = write_blocks(config, tmp_path / "blocks")
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    dataset = tmp_path / "dataset.nc"
    argv = [
        "gather",
        *map(str, paths),
        "-o",
        str(dataset),
        "--config",
        str(tmp_path / "config.yaml"),
    ]
    assert main(argv) == 0
    capsys.readouterr()
    lines = info(capsys, dataset).splitlines()
    # the config runs A at N = 40 and 60, E at 60 only
    assert "  A  N = 40 (seeds 0-1); N = 60 (seeds 0-1)" in lines
    assert "  E  N = 60 (seeds 0-1)" in lines
    assert "missing combinations: E/N=40" in lines
    assert "  preset       paper" in lines
    assert "config (the study config, YAML)" in lines
    assert "    friction: 0.5" in lines  # the dem: block, indented under the title

    block = info(capsys, paths[0]).splitlines()
    assert "granet metric block (the metrics of several seeds)" in block[0]
    assert "  sample       A" in block and any(line.startswith("  seeds ") for line in block)


def test_info_on_point_and_sweep_files(capsys, tmp_path):
    from granet.study import percolation
    from granet.study.tradeoff.design import expand_grid
    from granet.study.tradeoff.gather import gather, write_tradeoff
    from granet.study.tradeoff.measure import QUANTITIES, point_dataset, write_point

    study = {"dem": {}, "samples": {"A": {}}, "presets": {"paper": {}}}
    thresholds = {"ranges": [{"start": 0.0, "stop": 2.0, "step": 0.5}], "values": []}
    grid = {"cases": {"A": [64]}, "seeds": 3, "thresholds": thresholds}
    design = expand_grid(grid, study)
    points = []
    for setting in design.settings:
        records = [
            {**{q: 1.0 + 0.01 * seed for q in QUANTITIES},
             "wall_seconds": 2.0, "cpu_seconds": 1.0, "steps": 1000.0, "jammed": 1.0}
            for seed in range(3)
        ]  # fmt: skip
        points.append(point_dataset(records, [0, 1, 2], setting.name, 64, "A"))
    write_point(points[0], tmp_path / "tradeoff-point.nc")
    write_tradeoff(gather(points, design), tmp_path / "tradeoff.nc")

    packing = periodic_square_packing(8, seed=1)
    grid_f, census = np.linspace(0.0, 2.0, 9), np.array([1.0])
    measured = percolation.measure_packing(packing, grid_f, census)
    record = {**measured.scalars, "wall_seconds": 0.1, "cpu_seconds": 0.1, "steps": 1.0,
              "jammed": 1.0}  # fmt: skip
    point = percolation.point_dataset([record], [measured], [0], "A", 64, grid_f, census)
    percolation.write_point(point, tmp_path / "percolation-point.nc")

    out = info(capsys, tmp_path / "tradeoff-point.nc")
    assert "granet trade-study point (granet_kind granet-tradeoff-point)" in out
    assert "  seed  0, 1, 2" in out and "mean_degree" in out and "  setting = paper" in out
    out = info(capsys, tmp_path / "tradeoff.nc")
    assert "granet trade-study dataset (granet_kind granet-tradeoff)" in out
    assert f"granet {__version__}, git commit " in out and "  case       A/64" in out
    out = info(capsys, tmp_path / "percolation-point.nc")
    assert "granet percolation point (granet_kind granet-percolation-point)" in out
    assert "wrapping_threshold_x" in out and "  f                  0 to 2 (9 values)" in out


@pytest.mark.parametrize(
    ("kind", "what"),
    [
        ("granet-calibration", "granet calibration dataset"),
        ("granet-calibration-point", "granet calibration point"),
        ("granet-calibration-claims", "granet calibration claims of one setting"),
        ("granet-percolation", "granet percolation dataset"),
    ],
)
def test_info_names_every_kind_and_its_parameters(capsys, tmp_path, kind, what):
    parameters = yaml.safe_dump({"A": {"friction": 0.5, "time_step": 1e-4}})
    ds = xr.Dataset(
        {"score": ("setting", np.array([1.0, 2.0]))},
        coords={"setting": ["P3000-u0.005", "P3000-u0.01"]},
        attrs={"granet_kind": kind, "parameters": parameters, "git_commit": "abc123"},
    )
    write_netcdf_atomic(ds, tmp_path / "file.nc")
    lines = info(capsys, tmp_path / "file.nc").splitlines()
    assert f"{what} (granet_kind {kind})" in lines[0]
    assert "  provenance   git commit abc123" in lines
    assert "  setting  P3000-u0.005, P3000-u0.01" in lines
    assert "parameters (YAML)" in lines and "    friction: 0.5" in lines


def test_info_on_a_plain_or_unknown_netcdf_file(capsys, tmp_path):
    xr.Dataset({"x": ("t", np.arange(3.0))}, attrs={"title": "T"}).to_netcdf(tmp_path / "a.nc")
    out = info(capsys, tmp_path / "a.nc")
    assert "a plain netCDF file, not written by granet (no granet_kind)" in out
    assert "  dims         t = 3" in out and "  title = T" in out
    assert "  provenance   not recorded" in out
    ds = xr.Dataset(attrs={"granet_kind": "granet-future"})
    ds.to_netcdf(tmp_path / "b.nc", format="NETCDF3_CLASSIC")
    out = info(capsys, tmp_path / "b.nc")
    assert "granet_kind 'granet-future', a kind this granet does not know" in out
    assert "NETCDF3_CLASSIC" in out


def info_refused(capsys, path) -> str:
    assert main(["info", str(path)]) == 2
    out, err = capsys.readouterr()
    assert out == "" and err.count("\n") == 1, err
    assert err.startswith("granet info: error: ")
    return err


def test_info_refuses_what_is_no_netcdf_file_in_one_line(capsys, tmp_path, files):
    assert "no such file" in info_refused(capsys, tmp_path / "absent.nc")
    assert "is a directory" in info_refused(capsys, tmp_path)
    (tmp_path / "notes.txt").write_text("a few words\n")
    assert "not a netCDF file (a text file)" in info_refused(capsys, tmp_path / "notes.txt")
    (tmp_path / "empty.nc").write_bytes(b"")
    assert "file is empty" in info_refused(capsys, tmp_path / "empty.nc")
    (tmp_path / "picture.png").write_bytes(b"\x89PNG\r\n\x1a\n" + bytes(64))
    assert "(a PNG image)" in info_refused(capsys, tmp_path / "picture.png")
    (tmp_path / "random.bin").write_bytes(bytes(range(256)))
    assert "not a netCDF file (a binary file)" in info_refused(capsys, tmp_path / "random.bin")
    truncated = tmp_path / "truncated.nc"
    truncated.write_bytes(files["packing1"].read_bytes()[:2000])
    assert "cannot be read (truncated or damaged)" in info_refused(capsys, truncated)


# -- granet plot ---------------------------------------------------------------------------------


def plot(capsys, packing, output, threshold) -> np.ndarray:
    status = main(["plot", str(packing), "--threshold", str(threshold), "-o", str(output)])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert out.startswith(f"wrote {output}: ")
    return matplotlib.image.imread(output)


def dark_pixels(image: np.ndarray) -> int:
    """Pixels of the contact lines (black; the discs are light or mid grey)."""
    return int(np.count_nonzero(image[..., :3].max(axis=-1) < 0.2))


def test_plot_draws_the_network_at_a_threshold(capsys, tmp_path, files):
    everything = plot(capsys, files["packing1"], tmp_path / "f0.png", 0)
    strong = plot(capsys, files["packing1"], tmp_path / "f2.png", 2)
    assert everything.ndim == 3 and everything.shape[:2] == strong.shape[:2]
    # not blank: many colours, and lines
    assert np.unique(everything[..., :3].reshape(-1, 3), axis=0).shape[0] > 10
    assert dark_pixels(strong) > 0
    assert dark_pixels(everything) > 2 * dark_pixels(strong)
    assert not list(tmp_path.glob(".*tmp"))  # written under a temporary name, renamed


def test_plot_of_a_periodic_packing_draws_no_line_across_the_box(capsys, tmp_path, files):
    from matplotlib.collections import LineCollection

    from granet.figures import draw_force_network, new_figure
    from granet.io import load_packing

    packing = load_packing(files["periodic"])
    ax = new_figure(4, 4).add_subplot()
    drawn, available = draw_force_network(ax, packing, 0.0)
    assert drawn == available == packing.sizes["contact"]
    (lines,) = [c for c in ax.collections if isinstance(c, LineCollection)]
    segments = np.asarray(lines.get_segments())
    length = np.hypot(*(segments[:, 1] - segments[:, 0]).T)
    assert length.max() < 1.5  # contacts of unit spacing; the box is 8 wide
    # the contacts through the boundary are drawn from both discs
    assert len(segments) > drawn
    plot(capsys, files["periodic"], tmp_path / "periodic.png", 0.5)


@pytest.mark.parametrize(
    ("argv", "message"),
    [
        (["--threshold", "-1"], "--threshold '-1': expected one number f/<F> >= 0"),
        (["--threshold", "nan"], "--threshold 'nan': expected one number f/<F> >= 0"),
        (["--threshold", "many"], "--threshold 'many': expected one number f/<F> >= 0"),
        (["--threshold", "0,1"], "--threshold '0,1': expected one number f/<F> >= 0"),
        (["--threshold", "1e9"], "is above the largest threshold"),
        (["--dpi", "1"], "--dpi '1': expected a number from 10 to 1200"),
        (["--line-width", "0"], "--line-width '0': expected a number of points above 0"),
    ],
)
def test_plot_refuses_a_bad_value_in_one_line(capsys, tmp_path, files, argv, message):
    output = tmp_path / "out.png"
    assert main(["plot", str(files["packing1"]), *argv, "-o", str(output)]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and message in err, err
    assert not output.exists()


def test_plot_refuses_other_files_and_formats(capsys, tmp_path, files):
    for packing, output, message in [
        (files["packing1"], tmp_path / "out.jpg", "the suffix names no figure format"),
        (files["metrics1"], tmp_path / "out.png", "expected a granet-packing file"),
        (tmp_path / "absent.nc", tmp_path / "out.png", "no such file"),
    ]:
        assert main(["plot", str(packing), "-o", str(output)]) == 2
        err = capsys.readouterr().err
        assert err.count("\n") == 1 and message in err, err
        assert not output.exists()


# -- progress ------------------------------------------------------------------------------------


class Terminal(io.StringIO):
    """A stderr that says it is a terminal."""

    def isatty(self) -> bool:
        return True


def test_analyze_and_gather_draw_no_bar_off_a_terminal(capsys, tmp_path, files):
    metrics = tmp_path / "metrics.nc"
    argv = ["analyze", str(files["packing1"]), "-o", str(metrics), "--thresholds", "0:2:0.5"]
    assert main(argv) == 0
    assert capsys.readouterr().err == ""
    assert main(["gather", str(metrics), str(files["metrics2"]), "-o", str(tmp_path / "d.nc")]) == 0
    out, err = capsys.readouterr()
    assert err == "" and out.startswith("wrote ")


def test_analyze_and_gather_draw_a_bar_on_a_terminal(capsys, monkeypatch, tmp_path, files):
    import granet.network.analyze

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    metrics = tmp_path / "metrics.nc"
    argv = ["analyze", str(files["packing1"]), "-o", str(metrics), "--thresholds", "0:2:0.5"]
    assert main(argv) == 0
    bar = terminal.getvalue()
    assert "100%" in bar and "5/5 thresholds" in bar and "done" in bar
    # the library is as it was, and the result that of a run without a bar
    assert granet.network.analyze._threshold_metrics.__name__ == "_threshold_metrics"
    with xr.open_dataset(metrics) as drawn, xr.open_dataset(files["metrics1"]) as plain:
        assert drawn.drop_attrs().identical(plain.drop_attrs())

    terminal.seek(0)
    terminal.truncate()
    dataset = tmp_path / "dataset.nc"
    assert main(["gather", str(metrics), str(files["metrics2"]), "-o", str(dataset)]) == 0
    bar = terminal.getvalue()
    assert "100%" in bar and "2/2 files" in bar and "done" in bar
    assert capsys.readouterr().out.startswith(f"wrote {dataset}")


def test_simulate_progress_is_in_percent(monkeypatch):
    from granet.cli.simulate import _ProgressBar

    terminal = Terminal()
    monkeypatch.setattr(sys, "stderr", terminal)
    bar = _ProgressBar("A N=64 seed=0")
    state = {"phase": "compress", "time": 1.0, "packing_fraction": 0.7, "pressure": 10.0,
             "kinetic_energy": 1e-3}  # fmt: skip
    bar({**state, "progress": 0.4567})
    bar.close()
    text = terminal.getvalue()
    assert " 45.7%|" in text and "‰" not in text and "compress" in text
