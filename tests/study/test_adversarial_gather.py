"""gather given metric files that must not make a dataset: each refused with one line naming the
file and what is wrong (library and ``granet gather``), nothing written, an existing output left
as it was."""

from __future__ import annotations

import os
import shutil

import numpy as np
import pytest
import xarray as xr
import yaml

from granet.cli import main
from granet.study.blocks import block_from_metrics, load_block, write_block
from granet.study.config import simulation_parameters
from granet.study.dataset import gather
from granet.study.design import study_design
from granet.testing.study import small_config, synthetic_metrics, write_blocks


def recorded_parameters(config, sample, **changes):
    """The ``packing_<parameter>`` attributes a DEM packing of ``sample`` gives its metrics."""
    params = simulation_parameters(config, sample).replace(**changes)
    return {f"packing_{name}": value for name, value in params.to_attrs().items()}


def write_recorded_blocks(config, folder):
    """Block files of every metric job of ``config`` whose packings record their DEM parameters,
    as the workflow's metric jobs write them; returns {(sample, N, block, batch): path}."""
    design = study_design(config, check_parameters=False)
    folder.mkdir(parents=True, exist_ok=True)
    paths = {}
    for sample, n, block, batch in design.metric_jobs():
        seeds = design.seed_blocks()[block]
        thresholds = np.array(design.batches()[batch]) / 1000
        metrics = []
        for seed in seeds:
            ds = synthetic_metrics(n, seed, thresholds)
            ds.attrs.update(recorded_parameters(config, sample))
            metrics.append(ds)
        path = folder / f"{sample}-{n}-{block}-{batch}.nc"
        write_block(block_from_metrics(metrics, seeds, sample, n), path)
        paths[sample, n, block, batch] = path
    return paths


def analyze_output(config, sample, n, seed, thresholds, **changes):
    """A granet analyze metrics file's content: one packing, its sample, seed and parameters."""
    ds = synthetic_metrics(n, seed, thresholds)
    ds.attrs.update(recorded_parameters(config, sample, **changes), packing_sample=sample)
    return ds


def raw_metrics(ds, path):
    """Write a metrics file as another program might, without granet's checks on writing."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = "granet-metrics"
    ds.to_netcdf(path)
    return path


def opened(path):
    with xr.open_dataset(path) as ds:
        return ds.load()


@pytest.fixture
def study(tmp_path):
    config = small_config()
    return config, write_blocks(config, tmp_path / "blocks")


def refused_by_command(tmp_path, capsys, paths, config=None):
    """``granet gather`` over ``paths`` onto an existing file: exit 2, one line, the file kept;
    returns the line."""
    output = tmp_path / "dataset.nc"
    output.write_bytes(b"an earlier dataset")
    args = ["gather", *map(str, paths), "-o", str(output)]
    if config is not None:
        (tmp_path / "config.yaml").write_text(yaml.safe_dump(config))
        args += ["--config", str(tmp_path / "config.yaml")]
    capsys.readouterr()
    assert main(args) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and err.startswith("granet gather: error: "), err
    assert output.read_bytes() == b"an earlier dataset"
    assert not [p for p in tmp_path.iterdir() if p.name.startswith(".dataset.nc")]
    return err


# --- a variable one file lacks ------------------------------------------------------------------


def test_a_file_lacking_a_variable_is_refused_naming_the_file_and_variable(study, tmp_path, capsys):
    config, paths = study
    write_block(opened(paths[2]).drop_vars("triangles"), paths[2])
    with pytest.raises(ValueError, match=rf"{paths[2]} lacks variable 'triangles'"):
        gather(paths, config)
    err = refused_by_command(tmp_path, capsys, paths, config)
    assert str(paths[2]) in err and "'triangles'" in err


def test_a_file_with_a_variable_the_others_lack_is_named(study):
    config, paths = study
    extra = opened(paths[0])
    extra["edge_weight"] = extra["mean_degree"] * 2
    write_block(extra, paths[0])
    with pytest.raises(
        ValueError, match=rf"{paths[0]} has variable 'edge_weight', which the other"
    ):
        gather(paths, config)


# --- packings of other DEM parameters -----------------------------------------------------------


def test_blocks_record_the_dem_parameters_of_their_packings(tmp_path):
    config = small_config()
    paths = write_recorded_blocks(config, tmp_path / "blocks")
    block = load_block(paths["A", 40, 0, "0.000-1.000"])
    assert block.attrs["packing_friction"] == 0.5
    assert block.attrs["packing_cell"] == "square"
    assert load_block(paths["E", 60, 0, "0.000-1.000"]).attrs["packing_cell"] == "circle"
    # recorded and matching the config: gathered as before, no parameter among the attributes
    ds = gather(list(paths.values()), config)
    assert not [key for key in ds.attrs if "friction" in key]
    reference = gather(write_blocks(config, tmp_path / "plain"), config)
    xr.testing.assert_identical(ds.drop_attrs(), reference.drop_attrs())


def test_a_block_of_other_friction_is_refused_against_the_config(tmp_path, capsys):
    config = small_config()
    paths = write_recorded_blocks(config, tmp_path / "blocks")
    other = paths["A", 40, 1, "1.000-2.000"]
    ds = opened(other)
    ds.attrs["packing_friction"] = 0.3
    write_block(ds, other)
    with pytest.raises(
        ValueError,
        match=rf"{other} was made with friction = 0.3, the config's sample A has friction = 0.5",
    ):
        gather(list(paths.values()), config)
    err = refused_by_command(tmp_path, capsys, list(paths.values()), config)
    assert "friction = 0.3" in err and str(other) in err
    # without a config: the files of sample A disagree, both named
    with pytest.raises(ValueError, match=r"sample A: .* friction = 0.5, .* friction = 0.3") as info:
        gather(list(paths.values()))
    assert str(other) in str(info.value) and str(paths["A", 40, 0, "0.000-1.000"]) in str(
        info.value
    )


def test_an_analyze_output_of_friction_0_3_in_a_0_5_study_is_refused(tmp_path, capsys):
    """Seed 2 of A N=40 from one granet analyze file (all thresholds) in place of its blocks."""
    config = small_config()
    paths = write_recorded_blocks(config, tmp_path / "blocks")
    thresholds = study_design(config, check_parameters=False).thresholds
    kept = [p for key, p in paths.items() if key[:3] != ("A", 40, 1)]
    good = raw_metrics(analyze_output(config, "A", 40, 2, thresholds), tmp_path / "seed2.nc")
    gather([*kept, good], config)  # the same parameters: accepted
    bad = raw_metrics(
        analyze_output(config, "A", 40, 2, thresholds, friction=0.3), tmp_path / "seed2-mu03.nc"
    )
    with pytest.raises(ValueError, match=rf"{bad} was made with friction = 0.3"):
        gather([*kept, bad], config)
    with pytest.raises(ValueError, match=r"sample A: .* friction = 0.5, .* friction = 0.3"):
        gather([*kept, bad])
    assert "friction = 0.3" in refused_by_command(tmp_path, capsys, [*kept, bad], config)


def test_packings_of_other_parameters_are_not_stacked_into_one_block():
    config = small_config()
    metrics = [synthetic_metrics(40, seed, [0.0, 0.5]) for seed in (0, 1)]
    metrics[0].attrs.update(recorded_parameters(config, "A"))
    metrics[1].attrs.update(recorded_parameters(config, "A", time_step=2e-4))
    with pytest.raises(ValueError, match=r"seed 0 was made with time_step = 0.0001, seed 1 with"):
        block_from_metrics(metrics, [0, 1], "A", 40)


# --- thresholds off the grid --------------------------------------------------------------------


def test_a_threshold_off_the_grid_of_thousandths_is_refused_not_relabelled(tmp_path, capsys):
    config = small_config()
    off = raw_metrics(analyze_output(config, "A", 40, 0, [0.0001, 0.25]), tmp_path / "off.nc")
    with pytest.raises(ValueError, match=rf"{off}: thresholds f/<F> = 0.0001 are off the"):
        gather([off])
    assert "0.0001" in refused_by_command(tmp_path, capsys, [off])


def test_thresholds_outside_the_config_grid_are_named(study):
    config, paths = study
    for path in (paths[0], paths[2]):  # A N=40, both seed blocks, at 0, 0.25, ..., 1
        ds = opened(path)
        f = ds["f"].values.copy()
        f[1] = 0.3
        write_block(ds.assign_coords(f=f), path)
    with pytest.raises(ValueError, match=r"A N=40 .*f/<F> = 0.3 not in it; f/<F> = 0.25 of it"):
        gather(paths, config)


# --- a file twice, an f axis out of order -------------------------------------------------------


def test_the_same_file_twice_is_named_as_such(study, tmp_path, capsys):
    config, paths = study
    with pytest.raises(ValueError, match=rf"the metric file {paths[0]} is given twice$"):
        gather([*paths, paths[0]], config)
    link = tmp_path / "link.nc"
    os.symlink(paths[0], link)
    with pytest.raises(ValueError, match=rf"{paths[0]} is given twice \(also as {link}\)"):
        gather([*paths, link], config)
    assert "given twice" in refused_by_command(tmp_path, capsys, [*paths, paths[0]], config)


def test_a_copy_of_a_file_is_named_with_the_thresholds_both_hold(study, tmp_path):
    config, paths = study
    copy = shutil.copy(paths[0], tmp_path / "copy.nc")
    with pytest.raises(
        ValueError, match=r"both hold seeds \[0, 1\] at f/<F> = 0 \(the same"
    ) as info:
        gather([*paths, copy], config)
    assert str(paths[0]) in str(info.value) and str(copy) in str(info.value)


def test_an_f_axis_out_of_order_is_named(study, tmp_path, capsys):
    config, paths = study
    reversed_f = raw_metrics(opened(paths[0]).isel(f=slice(None, None, -1)), tmp_path / "rev.nc")
    with pytest.raises(ValueError, match=rf"{reversed_f}: its f axis is not in ascending order"):
        gather([reversed_f, *paths[1:]], config)
    assert "ascending" in refused_by_command(tmp_path, capsys, [reversed_f, *paths[1:]], config)
    twice = raw_metrics(opened(paths[0]).isel(f=[0, 1, 1, 2]), tmp_path / "twice.nc")
    with pytest.raises(ValueError, match=r"f/<F> = 0.25 appears more than once"):
        gather([twice, *paths[1:]], config)


def test_threshold_batches_may_interleave(tmp_path):
    """Two analyze outputs of one packing at 0, 0.5 and at 0.25, 0.75: one f axis, in order."""
    config = small_config()
    parts = [
        raw_metrics(analyze_output(config, "A", 40, 0, f), tmp_path / f"{i}.nc")
        for i, f in enumerate(([0.0, 0.5], [0.25, 0.75]))
    ]
    ds = gather(parts)
    assert ds["f_milli"].values.tolist() == [0, 250, 500, 750]
    whole = gather(
        [raw_metrics(analyze_output(config, "A", 40, 0, [0, 0.25, 0.5, 0.75]), tmp_path / "w.nc")]
    )
    xr.testing.assert_identical(ds["mean_degree"], whole["mean_degree"])


# --- Inf in an input ----------------------------------------------------------------------------


def test_an_infinite_packing_quantity_blames_the_input(tmp_path, capsys):
    config = small_config()
    ds = analyze_output(config, "A", 40, 0, [0.0, 0.25])
    ds.attrs["mean_force"] = np.inf
    path = raw_metrics(ds, tmp_path / "inf.nc")
    with pytest.raises(ValueError, match=rf"{path}: .*attribute 'mean_force' is inf"):
        gather([path])
    err = refused_by_command(tmp_path, capsys, [path])
    assert str(path) in err and "dataset.nc" not in err


def test_an_infinite_coordinate_blames_the_input(study, tmp_path):
    config, paths = study
    ds = opened(paths[0])
    radius = ds["R"].values.copy()
    radius[3] = np.inf
    path = raw_metrics(ds.assign_coords(R=radius), tmp_path / "inf-R.nc")
    with pytest.raises(ValueError, match=rf"{path}: coordinate 'R' holds inf"):
        gather([path, *paths[1:]], config)


def test_an_infinite_variable_blames_the_input(study, tmp_path):
    config, paths = study
    ds = opened(paths[0])
    ds["mean_degree"][0, 0] = np.inf
    path = raw_metrics(ds, tmp_path / "inf-k.nc")
    with pytest.raises(ValueError, match=rf"{path}: variable 'mean_degree' holds"):
        gather([path, *paths[1:]], config)


def test_a_seed_mean_that_overflows_names_the_variable_not_the_output(study, tmp_path, capsys):
    config, paths = study
    for path in paths[:2]:  # A N=40 seeds 0, 1 at every threshold
        ds = opened(path)
        ds["triangles"][:] = 1.7e308
        write_block(ds, path)
    with pytest.raises(ValueError, match=r"triangles_mean overflows float64: .* triangles values"):
        gather(paths, config)
    err = refused_by_command(tmp_path, capsys, paths, config)
    assert "triangles" in err and "dataset.nc" not in err


# --- numbers written as strings -----------------------------------------------------------------


def test_a_config_with_numbers_as_yaml_1_1_strings_gathers_as_the_numbers(tmp_path):
    config = small_config()
    paths = write_recorded_blocks(config, tmp_path / "blocks")
    text = yaml.safe_dump(config).replace("seeds: 3", "seeds: 3e0")
    text = text.replace("dem:\n  friction: 0.5", "dem:\n  friction: 0.5\n  max_steps: 2e6")
    as_strings = yaml.safe_load(text)
    assert as_strings["seeds"] == "3e0" and as_strings["dem"]["max_steps"] == "2e6"
    ds = gather(list(paths.values()), as_strings)
    reference = gather(list(paths.values()), config)
    xr.testing.assert_identical(ds.drop_attrs(), reference.drop_attrs())
