"""granet.study.calibration: the design, the measurement, the dataset, the choice, the report."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml

from granet.dem import sample_parameters
from granet.dem.protocol import simulate_packing
from granet.study import calibration, sweep
from granet.study.calibration import (
    POINT_VARIABLES,
    QUANTITIES,
    CalibrationConfigError,
    calibration_design,
    choose,
    gather,
    measure_packing,
    report,
)
from granet.study.fidelity import semilog_slope

ROOT = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def study_config():
    return yaml.safe_load((ROOT / "config.yaml").read_text())


@pytest.fixture(scope="module")
def shipped():
    return yaml.safe_load((ROOT / "config" / "calibration.yaml").read_text())


def small(config):
    config = copy.deepcopy(config)
    config.update(sizes=[64, 128], seeds=3, pressures=[10.0, 100.0])
    config["wall_speed_line"] = {"pressure": 100.0, "N": 64, "speeds": {"threshold": [0.2]}}
    return config


def test_the_shipped_design(shipped, study_config):
    design = calibration_design(shipped, study_config)
    # both rules over three decades of P* (hence of the mean overlap P*/k_n), N = 1024 and 2048
    assert design.rules == ("servo", "threshold")
    assert max(design.pressures) / min(design.pressures) >= 1e3
    assert design.sizes == (1024, 2048) and len(design.seeds) >= 10
    for setting in design.settings:
        params = design.parameters(setting.name)
        assert params.stopping == setting.rule
        assert params.target_pressure == setting.pressure
        assert params.wall_speed == setting.wall_speed
        # the relaxation tolerance scales with the elastic energy of a contact, ∝ P*²
        ratio = params.kinetic_energy_tolerance / sample_parameters("A").kinetic_energy_tolerance
        assert ratio == pytest.approx((setting.pressure / shipped["reference_pressure"]) ** 2)
    # the wall-speed line: extra speeds at one pressure and size only
    line = [s for s in design.settings if s.sizes == (shipped["wall_speed_line"]["N"],)]
    assert {s.wall_speed for s in line} == {
        v for values in shipped["wall_speed_line"]["speeds"].values() for v in values
    }
    assert len(design.points()) == 2 * len(design.pressures) * 2 + len(line)


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda c: c.update(pressures=[10.0, -1.0]), "pressures"),
        (lambda c: c.update(reference_pressure=5.0), "reference_pressure"),
        (lambda c: c.update(rules={"servo": {"wall_speed": 2.0}, "hold": {}}), "rules"),
        (lambda c: c.update(seeds=1), "seeds"),
        (lambda c: c.update(bogus=1), "unknown keys"),
        (lambda c: c["overrides"].update(time_step=1.0), "time_step"),
        (lambda c: c.update(thresholds={"ranges": [], "values": [0.0, 1.0]}), "1.2"),
        (lambda c: c["wall_speed_line"].update(N=999), "wall_speed_line"),
    ],
)
def test_bad_configs_name_the_key(shipped, study_config, change, key):
    config = small(shipped)
    change(config)
    with pytest.raises(CalibrationConfigError, match=key):
        calibration_design(config, study_config)


def _fake_points(design, slope_of):
    """Point files whose slope is slope_of(setting) + seed/100 and whose other values are
    their setting's pressure."""
    points = []
    for name, n in design.points():
        setting = design.setting(name)
        records = []
        for seed in design.seeds:
            record = dict.fromkeys(POINT_VARIABLES, float(setting.pressure))
            record["node_fraction_slope"] = slope_of(setting) + seed / 100.0
            record["jammed"] = 1.0
            records.append(record)
        points.append(
            sweep.point_dataset(
                records, design.seeds, name, n, POINT_VARIABLES, calibration.POINT_KIND
            )
        )
    return points


def test_gather_places_every_point_and_the_line(shipped, study_config):
    design = calibration_design(small(shipped), study_config)

    def slope_of(setting):
        return {"servo": 1.0, "threshold": 2.0}[setting.rule] + setting.wall_speed

    ds = gather(_fake_points(design, slope_of), design)
    assert dict(ds.sizes) == {"rule": 2, "pressure": 2, "N": 2, "seed": 3, "wall_speed": 3}
    for name in ("mean_overlap", "node_fraction_slope", "largest_cluster_half"):
        assert ds[name].dims == ("rule", "pressure", "N", "seed")
    scan = ds["node_fraction_slope"].sel(rule="threshold", pressure=10.0, N=128).values
    assert np.allclose(scan, 2.05 + np.arange(3) / 100.0)
    # the line at P* = 100, N = 64 holds the scan's speed and the extra one, NaN elsewhere
    line = ds["node_fraction_slope_line"].sel(rule="threshold")
    assert np.allclose(line.sel(wall_speed=0.2).values, 2.2 + np.arange(3) / 100.0)
    assert np.allclose(line.sel(wall_speed=0.05).values, 2.05 + np.arange(3) / 100.0)
    assert np.all(np.isnan(line.sel(wall_speed=2.0).values))
    assert ds["pressure"].attrs["units"] == "m g / d"
    # a missing point is refused
    with pytest.raises(ValueError, match="missing"):
        gather(_fake_points(design, slope_of)[1:], design)


def test_choice_is_the_slope_nearest_the_paper_and_the_report_says_so(shipped, study_config):
    design = calibration_design(small(shipped), study_config)

    def slope_of(setting):
        return 1.88 if (setting.rule, setting.pressure) == ("threshold", 10.0) else 1.2

    ds = gather(_fake_points(design, slope_of), design)
    assert choose(ds) == ("threshold", 10.0)
    text = report(ds, ("servo", 100.0))
    assert "rule **threshold**, P* = **10** m g/d" in text
    assert "| servo | 100 | 128 |" in text
    assert "| threshold | 0.2 |" in text  # the wall-speed line


def test_measure_packing_agrees_with_the_metrics():
    packing = simulate_packing(sample_parameters("A"), 96, seed=2)
    thresholds = [0.0, *np.round(np.arange(0.5, 2.0001, 0.05), 3)]
    values = measure_packing(packing, thresholds)
    assert set(values) == set(QUANTITIES)
    from granet.network import analyze_packing

    metrics = analyze_packing(packing, thresholds)
    f = metrics["f"].values
    assert values["node_fraction_slope"] == pytest.approx(
        semilog_slope(f, metrics["node_fraction"].values, 1.0, 2.0)
    )
    assert values["mean_degree"] == pytest.approx(float(metrics["mean_degree"].sel(f=0.0)))
    assert values["triangles_1_5"] in (0.0, 1.0)
    peak = f[np.nanargmax(metrics["mean_cluster_size"].values)]
    assert values["cluster_size_peak"] == peak
    assert values["virial_pressure"] == pytest.approx(packing.attrs["virial_pressure"])
    assert math.isfinite(values["largest_cluster_half"])


def test_study_quantities_are_those_of_measure_packing():
    """The paired check of the calibration's time step reads the study dataset with the same
    estimators as the calibration's own measurement."""
    import xarray as xr

    from granet.network import analyze_packing
    from granet.study.calibration import study_quantities

    f_study = np.round(np.arange(0.0, 3.0001, 0.05), 3)  # the study's grid holds the calibration's
    thresholds = [0.0, *np.round(np.arange(0.5, 2.0001, 0.05), 3)]
    servo = {"stopping": "servo", "target_pressure": 100.0, "wall_speed": 2.0}
    params = sample_parameters("A", {**servo, "kinetic_energy_tolerance": 1e-5})
    packings = [simulate_packing(params, 96, seed) for seed in (0, 1)]
    metrics = [analyze_packing(p, f_study) for p in packings]
    names = ["node_fraction", "largest_cluster_fraction", "geodesic_distance_norm",
             "mean_cluster_size", "cluster_exponent", "triangles", "mean_degree"]  # fmt: skip
    data = {
        name: (
            ("sample", "N", "seed", "f"),
            np.stack([m[name].values for m in metrics])[None, None],
        )
        for name in names
    }
    for name in ("packing_fraction", "mean_overlap"):
        values = [p.attrs[name] for p in packings]
        data[name] = (("sample", "N", "seed"), np.array(values)[None, None])
    dataset = xr.Dataset(data, coords={"sample": ["A"], "N": [96], "seed": [0, 1], "f": f_study})
    study = study_quantities(dataset, "A", 96, [0, 1], thresholds)
    for k, packing in enumerate(packings):
        own = measure_packing(packing, thresholds)
        for name, values in study.items():
            assert values[k] == pytest.approx(own[name], nan_ok=True), name
