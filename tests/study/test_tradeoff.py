"""The speed/accuracy trade study: grid expansion, headline extraction, significance, the preset
choice, the files, and the Snakemake target (a dry run and a tiny real run)."""

from __future__ import annotations

import math
import os
import re
import shutil
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from granet.dem import sample_parameters
from granet.io import GranetFileError
from granet.study.tradeoff.choice import choose_fast, knob_candidates
from granet.study.tradeoff.dataset import gather, load_tradeoff, write_tradeoff
from granet.study.tradeoff.grid import TradeoffConfigError, expand_grid
from granet.study.tradeoff.measure import (
    HEADLINES,
    crossing_threshold,
    headline_values,
    point_dataset,
    run_point,
    write_point,
)
from granet.study.tradeoff.plot import plot_tradeoff
from granet.study.tradeoff.report import markdown_table, render_document
from granet.testing.study import synthetic_metrics

ROOT = Path(__file__).resolve().parents[2]

THRESHOLDS = {"ranges": [{"start": 0.0, "stop": 2.0, "step": 0.25}], "values": []}


def grid(**changes):
    config = {"sample": "A", "sizes": [64, 128], "seeds": 3, "thresholds": THRESHOLDS}
    config.update(changes)
    return config


@pytest.fixture(scope="module")
def paper():
    return sample_parameters("A")


# --------------------------------------------------------------------------------------------------
# grid expansion


def test_one_at_a_time_settings_change_one_knob_each(paper):
    config = grid(
        vary={"time_step": [5.0e-5, 2.0e-4], "wall_speed": {"values": [7.5], "sizes": [64]}},
        settings={"combo": {"overrides": {"time_step": 2.0e-4, "wall_speed": 7.5}}},
    )
    design = expand_grid(config, paper)
    assert design.names == (
        "paper",
        "time_step-5e-05",
        "time_step-0.0002",
        "wall_speed-7.5",
        "combo",
    )
    assert design.seeds == (0, 1, 2)
    assert design.thresholds[0] == 0.0 and design.thresholds[-1] == 2.0
    reference = design.parameter_record("paper")
    for name in design.names[1:4]:
        record = design.parameter_record(name)
        changed = {k for k in record if record[k] != reference[k]}
        assert changed == {design.setting(name).knob}
    assert design.setting("wall_speed-7.5").sizes == (64,)
    assert design.setting("combo").sizes == (64, 128)
    assert design.setting("combo").kind == "combination"
    assert design.parameters("combo").time_step == 2.0e-4
    assert len(design.points()) == 2 + 2 * 2 + 1 + 2
    groups = expand_grid(
        grid(vary={"time_step": [{"values": [5.0e-5], "sizes": [64]}, {"values": [2.0e-4]}]}), paper
    )
    assert [(s.name, s.sizes) for s in groups.settings[1:]] == [
        ("time_step-5e-05", (64,)),
        ("time_step-0.0002", (64, 128)),
    ]


def test_varying_stiffness_keeps_the_damping_ratio(paper):
    design = expand_grid(grid(vary={"normal_stiffness": [1.0e4, 1.0e6]}), paper)
    m_eff = 0.5 * (7.0 / 9.0) ** 2  # two small discs
    for name in ("normal_stiffness-10000", "normal_stiffness-1e+06"):
        params = design.parameters(name)
        zeta_n = params.normal_damping / (2 * math.sqrt(params.normal_stiffness * m_eff))
        zeta_n_ref = paper.normal_damping / (2 * math.sqrt(paper.normal_stiffness * m_eff))
        zeta_t = params.tangential_damping / (2 * math.sqrt(params.normal_stiffness * m_eff))
        zeta_t_ref = paper.tangential_damping / (2 * math.sqrt(paper.normal_stiffness * m_eff))
        assert zeta_n == pytest.approx(zeta_n_ref, rel=1e-12)
        assert zeta_t == pytest.approx(zeta_t_ref, rel=1e-12)
        assert params.tangential_stiffness_ratio == paper.tangential_stiffness_ratio
        assert params.normal_stiffness != paper.normal_stiffness
        # the same number of steps per contact: omega dt is the reference's
        omega_dt = math.sqrt(params.normal_stiffness / m_eff) * params.time_step
        assert omega_dt == pytest.approx(
            math.sqrt(paper.normal_stiffness / m_eff) * paper.time_step
        )
    unscaled = expand_grid(
        grid(
            vary={"normal_stiffness": [1.0e5 * 1.1]},
            scale_damping_with_stiffness=False,
            scale_time_step_with_stiffness=False,
        ),
        paper,
    )
    params = unscaled.parameters(unscaled.names[1])
    assert params.normal_damping == paper.normal_damping and params.time_step == paper.time_step


@pytest.mark.parametrize(
    "changes, key",
    [
        ({"vary": {"stiffness": [1.0]}}, "vary.stiffness"),
        ({"vary": {"time_step": [1.0e-4]}}, "vary.time_step[0]"),  # the reference's own value
        ({"vary": {"time_step": [1.0e-3]}}, "stability limit"),
        ({"vary": {"time_step": [{"values": [2e-4], "sizes": [7]}]}}, "vary.time_step[0].sizes"),
        ({"vary": {"wall_speed": [-1.0]}}, "wall_speed"),
        ({"vary": {"cell": ["hexagon"]}}, "cell"),
        ({"settings": {"x": {"overrides": {"time_step": 2e-4}, "reference": "nope"}}}, "nope"),
        ({"settings": {"x": {"overrides": {}}}}, "settings.x.overrides"),
        (
            {"settings": {"x": {"overrides": {"time_step": 2e-4}, "sizes": [99]}}},
            "settings.x.sizes",
        ),
        ({"thresholds": {"ranges": [{"start": 0.5, "stop": 1.0, "step": 0.25}]}}, "f/<F> = 0"),
        ({"seeds": 1}, "seeds"),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_grids_are_refused_naming_the_key(paper, changes, key):
    with pytest.raises(TradeoffConfigError, match=re.escape(key)):
        expand_grid(grid(**changes), paper)


def test_a_reference_must_be_run_at_the_settings_sizes(paper):
    config = grid(
        settings={
            "base": {"overrides": {"friction": 0.0}, "kind": "reduction", "sizes": [64]},
            "reduced": {"overrides": {"friction": 0.0}, "kind": "reduction", "reference": "base"},
        }
    )
    with pytest.raises(TradeoffConfigError, match="not run at N = \\[128\\]"):
        expand_grid(config, paper)


# --------------------------------------------------------------------------------------------------
# headline results


def test_crossing_threshold_interpolates_the_first_fall_below_half():
    f = np.array([0.0, 0.5, 1.0, 1.5, 2.0])
    assert crossing_threshold(f, 1.0 - f / 2.5) == pytest.approx(1.25)
    # the first crossing counts, not a later one after a rise
    fraction = np.array([0.9, 0.4, 0.6, 0.3, 0.1])
    assert crossing_threshold(f, fraction) == pytest.approx(0.5 * 0.4 / 0.5)
    assert math.isnan(crossing_threshold(f, np.full(5, 0.8)))  # never below
    assert math.isnan(crossing_threshold(f, np.full(5, 0.2)))  # no bracket
    with pytest.raises(ValueError, match="increasing"):
        crossing_threshold(f[::-1], fraction)


def test_headline_values_are_taken_at_f0_and_at_the_crossing():
    f = [0.0, 0.5, 1.0, 1.5]
    metrics = synthetic_metrics(200, 3, f)
    metrics["largest_cluster_fraction"][:] = [0.9, 0.7, 0.45, 0.1]
    metrics["triangles"][0] = 50.0
    metrics["degree_distribution"].loc[{"f": 0.0, "k": 3}] = 0.25
    metrics["box_dimension"][0] = 1.7
    values = headline_values(metrics)
    assert values["mean_degree"] == pytest.approx(float(metrics["mean_degree"][0]))
    assert values["p3"] == pytest.approx(0.25)
    assert values["f_half"] == pytest.approx(0.5 + 0.5 * 0.2 / 0.25)
    assert values["triangles_per_grain"] == pytest.approx(50.0 / 200)
    assert values["box_dimension"] == pytest.approx(1.7)
    assert values["packing_fraction"] == metrics.attrs["packing_packing_fraction"]


def test_headline_values_need_the_zero_threshold():
    with pytest.raises(ValueError, match="f/<F> = 0"):
        headline_values(synthetic_metrics(50, 0, [0.5, 1.0]))
    metrics = synthetic_metrics(50, 0, [0.0, 1.0]).drop_vars("box_dimension")
    with pytest.raises(ValueError, match="box_dimension"):
        headline_values(metrics)


# --------------------------------------------------------------------------------------------------
# significance and the preset, on synthetic points


def synthetic_point(setting, n, shift=0.0, spread=1.0, cpu=10.0, seeds=(0, 1, 2, 3, 4)):
    """A point whose headline q at seed s is base_q + shift + spread * (s - 2)."""
    base = {"mean_degree": 3.0, "p3": 0.3, "f_half": 1.1, "triangles_per_grain": 0.05,
            "box_dimension": 1.8, "packing_fraction": 0.8}  # fmt: skip
    records = []
    for seed in seeds:
        record = {q: v + shift + spread * 0.01 * (seed - 2) for q, v in base.items()}
        record.update(wall_seconds=2 * cpu, cpu_seconds=cpu, steps=1000 * cpu, jammed=1.0)
        records.append(record)
    return point_dataset(records, seeds, setting, n)


@pytest.fixture
def synthetic_trade(paper):
    config = grid(
        sizes=[64],
        seeds=5,
        vary={"time_step": [2.0e-4, 5.0e-5]},
        settings={
            "near": {"overrides": {"time_step": 2.0e-4, "wall_speed": 1.0}},
            "far": {"overrides": {"time_step": 2.0e-4, "wall_speed": 3.0}},
            "copy": {"overrides": {"friction": 0.0}, "kind": "reduction"},
        },
    )
    design = expand_grid(config, paper)
    sem = 0.01 * math.sqrt(2.5) / math.sqrt(5)  # of spread 1: std of (s - 2) * 0.01, ddof 1
    points = [
        synthetic_point("paper", 64, cpu=10.0),
        # Δ = 1.5 sem (1.06 σ_Δ): noise-sized, and 1.67x cheaper
        synthetic_point("time_step-0.0002", 64, shift=1.5 * sem, cpu=6.0),
        synthetic_point("time_step-5e-05", 64, shift=0.0, cpu=20.0),
        synthetic_point("near", 64, shift=-2.5 * sem, cpu=5.0),  # 1.77 σ_Δ: within error
        synthetic_point("far", 64, shift=3.0 * sem, cpu=2.0),  # 2.12 σ_Δ: significant, fastest
        synthetic_point("copy", 64, cpu=9.0),  # same values as paper at every seed
    ]
    return gather(points, design), sem


def test_deviation_significance_and_paired_difference(synthetic_trade):
    ds, sem = synthetic_trade
    sigma = math.sqrt(2) * sem
    row = {name: i for i, name in enumerate(ds["setting"].values)}
    deviation = ds["mean_degree_deviation"].values[:, 0]
    assert deviation[row["time_step-0.0002"]] == pytest.approx(1.5 * sem)
    assert ds["mean_degree_deviation_sigma"].values[row["near"], 0] == pytest.approx(sigma)
    significant = ds["packing_fraction_significant"].values[:, 0]
    assert significant[row["far"]] == 1
    assert significant[row["near"]] == 0 and significant[row["time_step-0.0002"]] == 0
    assert ds["within_error"].values[row["far"], 0] == 0
    assert ds["within_error"].values[row["near"], 0] == 1
    assert ds["p3_paired_max"].values[row["copy"], 0] == 0.0
    assert ds["p3_paired_max"].values[row["far"], 0] == pytest.approx(3.0 * sem)
    assert ds["speedup_cpu_seconds"].values[row["far"], 0] == pytest.approx(5.0)
    assert ds["cpu_seconds_total"].values[row["paper"], 0] == pytest.approx(50.0)


def test_fast_is_the_fastest_combination_within_error(synthetic_trade):
    ds, _ = synthetic_trade
    fast = choose_fast(ds)
    assert fast["setting"] == "near"  # "far" is faster but outside seed error
    assert fast["overrides"] == {"time_step": 2.0e-4, "wall_speed": 1.0}
    assert fast["speedup"] == pytest.approx(2.0) and fast["speedup_cpu"] == pytest.approx(2.0)
    candidates = knob_candidates(ds)
    assert candidates == {
        "time_step": {"setting": "time_step-0.0002", "value": 2.0e-4, "speedup": 10 / 6}
    }


def test_a_seed_that_did_not_jam_keeps_a_setting_out_of_error(paper):
    design = expand_grid(grid(sizes=[64], seeds=5, vary={"time_step": [2e-4]}), paper)
    failing = synthetic_point("time_step-0.0002", 64, cpu=1.0)
    failing["jammed"][2] = 0.0
    for name in HEADLINES:
        failing[name][2] = np.nan
    ds = gather([synthetic_point("paper", 64), failing], design)
    assert ds["within_error"].values[1, 0] == 0
    assert ds["mean_degree_significant"].values[1, 0] == 0  # 4 seeds agree, yet not cleared


def test_gather_refuses_points_that_do_not_match_the_design(paper):
    design = expand_grid(grid(sizes=[64], seeds=5, vary={"time_step": [2e-4]}), paper)
    with pytest.raises(ValueError, match="missing"):
        gather([synthetic_point("paper", 64)], design)
    with pytest.raises(ValueError, match="seeds"):
        gather(
            [synthetic_point("paper", 64), synthetic_point("time_step-0.0002", 64, seeds=(0, 1))],
            design,
        )


def test_files_table_and_figure(synthetic_trade, tmp_path):
    ds, _ = synthetic_trade
    path = write_tradeoff(ds, tmp_path / "tradeoff.nc")
    back = load_tradeoff(path)
    xr.testing.assert_identical(back["mean_degree_deviation"], ds["mean_degree_deviation"])
    assert back["mean_degree"].attrs["units"] == "1" and "long_name" in back["steps"].attrs
    assert list(back["kind"].values) == list(ds["kind"].values)
    with pytest.raises(GranetFileError, match="expected a granet-tradeoff"):
        load_tradeoff(write_point(synthetic_point("paper", 64), tmp_path / "p.nc"))
    bad = ds.copy()
    bad["cpu_seconds_total"] = bad["cpu_seconds_total"] * np.inf
    with pytest.raises(GranetFileError, match="NaN or Inf"):
        write_tradeoff(bad, tmp_path / "bad.nc")
    assert not (tmp_path / "bad.nc").exists()

    document = render_document(back)
    table = markdown_table(back)
    assert len(table.splitlines()) == 2 + len(back["setting"])
    assert "`copy` (vs paper)" not in table  # copy's reference is paper
    far_row = next(line for line in table.splitlines() if line.startswith("| `far`"))
    assert far_row.count("**") == 2 * 6  # all six deviations are significant
    assert "fast:" in document and "wall_speed: 1.0" in document
    plot_tradeoff(back, [tmp_path / "t.png"], dpi=60)
    assert (tmp_path / "t.png").stat().st_size > 5_000


# --------------------------------------------------------------------------------------------------
# the Snakemake target


def copy_workflow(target: Path, grid_config: dict | None = None) -> Path:
    """The Snakefile, workflow/ and config.yaml in ``target`` (the granet sources come from the
    installed package), with config/tradeoff.yaml or the given grid."""
    target.mkdir(parents=True, exist_ok=True)
    shutil.copy(ROOT / "Snakefile", target / "Snakefile")
    shutil.copy(ROOT / "config.yaml", target / "config.yaml")
    ignore = shutil.ignore_patterns("__pycache__", "*.pyc")
    shutil.copytree(ROOT / "workflow", target / "workflow", ignore=ignore)
    (target / "config").mkdir()
    if grid_config is None:
        shutil.copy(ROOT / "config" / "tradeoff.yaml", target / "config" / "tradeoff.yaml")
    else:
        (target / "config" / "tradeoff.yaml").write_text(yaml.safe_dump(grid_config))
    return target


def snakemake(workdir: Path, *args: str, timeout: int = 240):
    env = {k: v for k, v in os.environ.items() if k != "GRANET_TRADEOFF_CONFIG"}
    env["PYTHONWARNINGS"] = "ignore"
    done = subprocess.run(
        [sys.executable, "-m", "snakemake", "--directory", str(workdir), *args],
        capture_output=True,
        text=True,
        timeout=timeout,
        env=env,
        cwd=workdir,
    )
    return done.returncode, done.stdout + done.stderr


def job_counts(output: str) -> dict[str, int]:
    counts = {}
    for line in output.splitlines():
        match = re.match(r"^(tradeoff\w*)\s+(\d+)$", line.strip())
        if match:
            counts[match.group(1)] = int(match.group(2))
    return counts


def test_dry_run_plans_one_job_per_setting_and_size(tmp_path, paper):
    workdir = copy_workflow(tmp_path / "w")
    code, output = snakemake(workdir, "-n", "tradeoff")
    assert code == 0, output[-3000:]
    design = expand_grid(yaml.safe_load((ROOT / "config" / "tradeoff.yaml").read_text()), paper)
    counts = job_counts(output)
    assert counts["tradeoff_point"] == len(design.points())
    assert counts["tradeoff_gather"] == 1 and counts["tradeoff_report"] == 1


def test_an_unstable_grid_stops_before_any_job(tmp_path):
    bad = grid(vary={"time_step": [5.0e-3]})
    code, output = snakemake(copy_workflow(tmp_path / "w", bad), "-n", "tradeoff")
    assert code != 0
    assert "stability limit" in output and "vary.time_step[0]" in output
    assert "rule tradeoff_point" not in output


def test_tiny_real_run(tmp_path):
    tiny = grid(sizes=[64], seeds=2, vary={"neighbour_skin": [0.3]})
    workdir = copy_workflow(tmp_path / "w", tiny)
    code, output = snakemake(workdir, "--cores", "2", "tradeoff")
    assert code == 0, output[-3000:]
    ds = load_tradeoff(workdir / "results" / "tradeoff.nc")
    assert ds.sizes == {"setting": 2, "N": 1, "seed": 2}
    assert np.all(ds["jammed"].values == 1)
    k = ds["mean_degree"].values
    assert np.all((k > 2.5) & (k < 4.5)), k  # jammed frictional discs: 3 < <k> < 4
    phi = ds["packing_fraction"].values
    assert np.all((phi > 0.7) & (phi < 0.9)), phi
    assert np.all(ds["wall_seconds"].values > 0) and np.all(ds["steps"].values > 0)
    doc = (workdir / "results" / "tradeoff.md").read_text()
    assert "`neighbour_skin-0.3`" in doc
    assert (workdir / "results" / "figures" / "tradeoff.pdf").stat().st_size > 0


def test_a_protocol_error_is_recorded_not_raised(paper):
    lines = []
    point = run_point(paper.replace(max_steps=20), 16, [0, 1], [0.0, 1.0], "x", lines.append)
    assert list(point["jammed"].values) == [0.0, 0.0]
    assert np.all(np.isnan(point["mean_degree"].values)) and np.all(point["cpu_seconds"] > 0)
    assert len(lines) == 2 and "max_steps" in lines[0]
