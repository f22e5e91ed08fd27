"""granet.study: config checks, threshold grid and batches, metric blocks, gathering."""

from __future__ import annotations

import copy
import dataclasses
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from granet import study
from granet.io import write_packing

ROOT = Path(__file__).resolve().parents[1]
SCHEMA = ROOT / "workflow" / "schemas" / "config.schema.yaml"


def small_config(**changes):
    config = {
        "preset": "paper",
        "presets": {"paper": {}, "fast": {"time_step": 2e-4}},
        "dem": {"friction": 0.5},
        "samples": {"A": {}, "C": {"friction": 0.25}, "E": {"cell": "circle"}},
        "sizes": {"A": [40, 60], "E": [60]},
        "seeds": 3,
        "thresholds": {"ranges": [{"start": 0.0, "stop": 2.0, "step": 0.25}], "values": [1.1]},
        "workflow": {"seed_block": 2, "threshold_batch_width": 1.0},
    }
    config.update(changes)
    return config


def write_blocks(config, folder, width=None, seed_block=None):
    """Block files of synthetic metrics for every metric job of ``config``."""
    config = copy.deepcopy(config)
    if width is not None:
        config["workflow"]["threshold_batch_width"] = width
    if seed_block is not None:
        config["workflow"]["seed_block"] = seed_block
    design = study.study_design(config, check_parameters=False)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for sample, n, block, batch in design.metric_jobs():
        seeds = design.seed_blocks()[block]
        thresholds = np.array(design.batches()[batch]) / 1000
        metrics = [study.synthetic_metrics(n, seed, thresholds) for seed in seeds]
        path = folder / f"{sample}-{n}-{block}-{batch}.nc"
        study.write_block(study.block_from_metrics(metrics, seeds, sample, n), path)
        paths.append(path)
    return paths


# --- thresholds --------------------------------------------------------------------------------


def test_threshold_grid_is_the_exact_union_of_ranges_and_values():
    grid = study.threshold_grid(
        {
            "ranges": [
                {"start": 0, "stop": 1, "step": 0.25},
                {"start": 0.5, "stop": 0.6, "step": 0.05},
            ],
            "values": [0.333, 2.0],
        }
    )
    assert grid.tolist() == [0, 250, 333, 500, 550, 600, 750, 1000, 2000]


def test_default_threshold_grid_covers_0_to_3_with_finer_steps_near_1():
    config = yaml.safe_load((ROOT / "config.yaml").read_text())
    grid = study.threshold_grid(config["thresholds"])
    assert grid[0] == 0 and grid[-1] == 3000
    assert set(range(0, 3001, 50)) <= set(grid.tolist())
    steps = np.diff(grid)
    assert steps.max() == 50 and steps.min() <= 25


@pytest.mark.parametrize(
    "spec, words",
    [
        ({"ranges": [{"start": 2, "stop": 1, "step": 0.1}]}, ["thresholds.ranges[0]", "order"]),
        ({"values": [0.5, 0.2]}, ["thresholds.values[1]", "order"]),
        ({"values": [0.1234]}, ["thresholds.values[0]", "0.001"]),
        ({"ranges": [{"start": 0, "stop": 1, "step": 0}]}, ["step"]),
        ({"values": [-0.5]}, ["thresholds.values[0]", ">= 0"]),
        ({"rangez": []}, ["rangez"]),
        ({}, ["empty"]),
    ],
)
def test_bad_thresholds_name_the_key(spec, words):
    with pytest.raises(study.StudyConfigError) as info:
        study.threshold_grid(spec)
    for word in words:
        assert word in str(info.value)


def test_adding_a_threshold_changes_exactly_one_batch():
    config = small_config()
    before = study.study_design(config, check_parameters=False).batches()
    for value in (0.0, 0.3, 1.0, 1.001, 1.7, 2.0, 5.5):
        changed = copy.deepcopy(config)
        changed["thresholds"]["values"] = sorted({1.1, value})
        after = study.study_design(changed, check_parameters=False).batches()
        differing = {k for k in set(before) | set(after) if before.get(k) != after.get(k)}
        already = round(value * 1000) in {m for ms in before.values() for m in ms}
        assert len(differing) == (0 if already else 1), value


def test_batch_intervals_are_closed_above():
    width = 1000
    assert study.batch_index(0, width) == 0
    assert study.batch_index(1000, width) == 0
    assert study.batch_index(1001, width) == 1
    assert study.batch_index(3000, width) == 2
    assert study.batch_label(1, width) == "1.000-2.000"


# --- config checks -----------------------------------------------------------------------------


def test_design_of_a_small_config():
    design = study.study_design(small_config())
    assert design.samples == ("A", "E")
    assert design.sizes == {"A": (40, 60), "E": (60,)}
    assert design.seeds == (0, 1, 2)
    assert design.seed_blocks() == {0: (0, 1), 1: (2,)}
    assert len(design.packings()) == 3 * 3
    assert len(design.metric_jobs()) == 3 * 2 * 2
    assert design.missing_combinations() == [("E", 40)]


@pytest.mark.parametrize(
    "changes, words",
    [
        ({"sizes": {"Q": [40]}}, ["sizes.Q", "unknown sample"]),
        ({"sizes": {"A": [-40]}}, ["sizes.A[0]", "integer >= 1"]),
        ({"sizes": {"A": [40.0]}}, ["sizes.A[0]", "integer"]),
        ({"sizes": {"A": [40.5]}}, ["sizes.A[0]", "integer"]),
        ({"sizes": {"A": [True]}}, ["sizes.A[0]", "integer"]),
        ({"seeds": 0}, ["seeds", ">= 1"]),
        ({"seeds": [1, 1]}, ["seeds", "distinct"]),
        ({"preset": "turbo"}, ["preset", "turbo", "paper"]),
        ({"sizez": {}}, ["sizez"]),
        ({"workflow": {"seed_blok": 2}}, ["seed_blok"]),
        ({"workflow": {"seed_block": 0}}, ["workflow.seed_block"]),
        ({"samples": {"A": {"frction": 0.3}}, "sizes": {"A": [40]}}, ["samples.A", "frction"]),
        ({"samples": {"A": {"friction": -1.0}}, "sizes": {"A": [40]}}, ["samples.A", "friction"]),
        ({"dem": {"cell": "hexagon"}}, ["cell", "hexagon"]),
        ({"presets": {"paper": {"time_stp": 1e-4}}}, ["time_stp", "presets.paper"]),
    ],
)
def test_bad_config_raises_naming_the_key(changes, words):
    with pytest.raises(study.StudyConfigError) as info:
        study.study_design(small_config(**changes))
    for word in words:
        assert word in str(info.value)


def test_presets_apply_between_dem_and_sample_overrides():
    config = small_config(preset="fast")
    params = study.simulation_parameters(config, "C")
    assert params.time_step == 2e-4  # from the preset
    assert params.friction == 0.25  # the sample wins over dem:
    assert study.simulation_parameters(small_config(), "A").time_step != 2e-4


def test_schema_accepts_the_shipped_configs_and_lists_every_dem_parameter():
    jsonschema = pytest.importorskip("jsonschema")
    from granet.dem import SimulationParameters

    schema = yaml.safe_load(SCHEMA.read_text())
    validator = jsonschema.Draft202012Validator(schema)
    for name in ("config.yaml", "config/test.yaml"):
        config = yaml.safe_load((ROOT / name).read_text())
        assert list(validator.iter_errors(config)) == [], name
        study.study_design(config)
    listed = set(schema["$defs"]["dem_parameters"]["properties"])
    assert listed == {f.name for f in dataclasses.fields(SimulationParameters)}


def test_schema_error_message_names_each_bad_key():
    config = small_config(sizes={"A": [-3]}, samples={"A": {"frction": 1}})
    message = study.schema_error_message(config, SCHEMA, "fallback")
    assert "sizes.A[0]" in message and "minimum" in message
    assert "samples.A.frction: unknown key" in message


# --- blocks and gathering ----------------------------------------------------------------------


def test_gather_builds_the_cube_with_seed_means_and_nan_for_runs_not_made(tmp_path):
    config = small_config()
    paths = write_blocks(config, tmp_path / "blocks")
    ds = study.gather(paths, config)
    assert list(ds["sample"].values) == ["A", "E"]
    assert ds["N"].values.tolist() == [40, 60]
    assert ds["f_milli"].values.tolist() == [0, 250, 500, 750, 1000, 1100, 1250, 1500, 1750, 2000]
    assert ds["mean_degree"].dims == ("sample", "N", "seed", "f")
    assert ds["mean_degree"].attrs["long_name"] == "mean_degree"  # the metric's attributes kept
    assert ds["mean_degree_sem"].attrs["units"] == "1"
    assert ds["pressure"].attrs["units"] == "m g / d"
    assert ds["degree_distribution"].dims == ("sample", "N", "seed", "f", "k")
    assert ds["run"].values.tolist() == [[1, 1], [0, 1]]
    assert "E/N=40" in ds.attrs["missing_combinations"]
    assert np.isnan(ds["mean_degree"].sel(sample="E", N=40)).all()
    assert np.isnan(ds["mean_degree_mean"].sel(sample="E", N=40)).all()

    # seed mean and standard error against the synthetic inputs recomputed here
    f = ds["f"].values
    values = np.array([study.synthetic_metrics(60, s, f)["mean_degree"].values for s in range(3)])
    np.testing.assert_allclose(ds["mean_degree"].sel(sample="E", N=60).values, values)
    np.testing.assert_allclose(ds["mean_degree_mean"].sel(sample="E", N=60), values.mean(axis=0))
    np.testing.assert_allclose(
        ds["mean_degree_sem"].sel(sample="E", N=60), values.std(axis=0, ddof=1) / np.sqrt(3)
    )
    # per-packing quantities
    for name in ("packing_fraction", "pressure", "mean_force"):
        assert ds[name].dims == ("sample", "N", "seed")
        assert np.isfinite(ds[name].sel(sample="A")).all()
        assert f"{name}_sem" in ds
    assert ds["weak_degree_distribution"].dims == ("sample", "N", "seed", "k")
    # the s axis is cut at the largest size with a count; zeros (not NaN) beyond a smaller N
    counts = ds["cluster_size_distribution"].sel(sample="A", N=40)
    assert np.isfinite(counts).all()
    assert ds.sizes["s"] == 40
    assert yaml.safe_load(ds.attrs["config"]) == config


def test_gather_does_not_depend_on_the_job_granularity(tmp_path):
    config = small_config()
    coarse = study.gather(write_blocks(config, tmp_path / "a", width=3.0, seed_block=5), config)
    fine = study.gather(write_blocks(config, tmp_path / "b", width=0.75, seed_block=1), config)
    xr.testing.assert_identical(coarse.drop_attrs(), fine.drop_attrs())


def test_dataset_round_trip_keeps_dtypes_and_fill_values(tmp_path):
    config = small_config()
    ds = study.gather(write_blocks(config, tmp_path / "blocks"), config)
    path = study.write_dataset(ds, tmp_path / "dataset.nc")
    with xr.open_dataset(path) as back:
        back = back.load()
    assert back.attrs["granet_kind"] == "granet-study"
    assert back["N"].dtype == np.int32 and back["seed"].dtype == np.int32
    assert back["f_milli"].dtype == np.int32
    assert back["run"].dtype == np.int8
    assert back["triangles"].dtype == np.float64
    assert np.isnan(back["triangles"].encoding["_FillValue"])
    assert back["triangles"].encoding["zlib"] and back["triangles"].encoding["shuffle"]
    assert "_FillValue" not in back["f"].encoding
    assert "_FillValue" not in back["run"].encoding
    assert back.sel(f=1.1)["f_milli"].item() == 1100
    xr.testing.assert_allclose(back.drop_attrs(), ds.drop_attrs())
    for key in ("granet_version", "git_commit", "package_versions", "config"):
        assert back.attrs[key]


def test_gather_refuses_blocks_that_do_not_match_the_config(tmp_path):
    config = small_config()
    paths = write_blocks(config, tmp_path / "blocks")
    with pytest.raises(ValueError, match="missing"):
        study.gather([p for p in paths if not p.name.startswith("E-")], config)
    more_seeds = small_config(seeds=4)
    with pytest.raises(ValueError, match="seeds"):
        study.gather(paths, more_seeds)
    with pytest.raises(ValueError, match="no metric"):
        study.gather([], config)


def test_block_needs_the_packing_attributes():
    metrics = study.synthetic_metrics(30, 0, [0.0, 1.0])
    del metrics.attrs["packing_packing_fraction"]
    with pytest.raises(ValueError, match="packing_packing_fraction"):
        study.block_from_metrics([metrics], [0], "A", 30)


def test_analyze_block_equals_analyze_packing_per_seed(tmp_path):
    from granet.network import analyze_packing
    from granet.network.synthetic import lattice_packing

    paths = []
    for seed in (3, 4):
        packing = lattice_packing(80, seed=seed)
        packing.attrs.update(packing_fraction=0.8, wall_pressure=5.0 + seed)
        paths.append(write_packing(packing, tmp_path / f"p{seed}.nc"))
    thresholds = [0.0, 0.5, 1.25]
    block = study.analyze_block(paths, [3, 4], thresholds, "A", 80)
    assert block["seed"].values.tolist() == [3, 4]
    assert block["pressure"].values.tolist() == [8.0, 9.0]
    direct = analyze_packing(paths[1], thresholds)
    xr.testing.assert_equal(block["mean_degree"].sel(seed=4, drop=True), direct["mean_degree"])
    xr.testing.assert_equal(
        block["degree_distribution"].sel(seed=4, drop=True), direct["degree_distribution"]
    )


def test_granet_gather_command(tmp_path):
    from granet.cli import main

    config = small_config()
    paths = write_blocks(config, tmp_path / "blocks")
    (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
    output = tmp_path / "dataset.nc"
    args = [
        "gather",
        *map(str, paths),
        "-o",
        str(output),
        "--config",
        str(tmp_path / "config.yaml"),
    ]
    assert main(args) == 0
    with xr.open_dataset(output) as ds:
        assert ds.attrs["granet_kind"] == "granet-study"
        assert ds.sizes["seed"] == 3
    # a block missing from the config's design: an error naming the problem, no output written
    output.unlink()
    assert (
        main(
            ["gather", str(paths[0]), "-o", str(output), "--config", str(tmp_path / "config.yaml")]
        )
        == 2
    )
    assert not output.exists()
