"""Every netCDF file granet writes carries CF units that UDUNITS reads as meant (issue 27).

One small file of each kind (a DEM packing, an imported packing, a packing's metrics, a metric
block, the study dataset, a pair-distances file, percolation points and dataset, calibration
points, blocks, claims and dataset, trade-study points and dataset), each checked with cf_units
(UDUNITS-2): every ``units`` parses and is dimensionless (or seconds, for the timings); no
``units`` is a reduced unit UDUNITS reads as something else (``d`` a day, ``m g`` metre gram);
every quantity in granet's reduced units says so in ``units_note``; every seed mean has
``cell_methods``; one ``Conventions`` global attribute.
"""

from __future__ import annotations

import copy
import math
import warnings
from pathlib import Path

import cf_units  # the test extra: its wheel bundles UDUNITS-2
import numpy as np
import pytest
import xarray as xr
import yaml

from granet.cli import main
from granet.dem import sample_parameters
from granet.dem.protocol import simulate_packing
from granet.io import (
    CONVENTIONS,
    REDUCED_UNITS,
    load_packing,
    write_metrics,
    write_packing,
)
from granet.network import analyze_packing
from granet.network.synthetic import periodic_square_packing
from granet.study import calibration, percolation
from granet.study.blocks import block_from_metrics, write_block
from granet.study.calibration.gather import claim_files, claim_jobs
from granet.study.calibration.gather import gather as calibration_gather
from granet.study.dataset import gather, write_dataset
from granet.study.topology import block_diagrams, pair_distances, write_pair_distances
from granet.study.tradeoff import gather as tradeoff_gather
from granet.study.tradeoff import measure as tradeoff_measure
from granet.study.tradeoff.design import expand_grid

ROOT = Path(__file__).resolve().parents[1]

#: thresholds of the small analyses
THRESHOLDS = [0.0, 0.5, 1.0, 1.5]

#: units strings that are no CF unit or that UDUNITS reads with another meaning: <F> does not
#: parse, 1e-3 is refused by pint, and d, m, m g, m g d, ... read as day, metre, metre gram day
NOT_UDUNITS = {"<F>", "1e-3", "m g d", "m g / d", "m g/d", "d / tau", *REDUCED_UNITS}

#: the only dimensional unit a granet file may carry: seconds of the timings
LEGITIMATE = {"s"}

#: quantities in granet's reduced units (lengths in d, forces in m g or <F>, ...), wherever a
#: file holds them (their seed means and errors too): each must name its scale in units_note
REDUCED_QUANTITIES = {
    # packings
    "position", "velocity", "omega", "radius", "mass", "normal_force", "tangential_force",
    "overlap", "periodic_box",
    # per-packing quantities of blocks and studies
    "pressure", "mean_force", "mean_overlap", "kinetic_energy_per_grain", "virial_pressure",
    "wall_pressure", "wall_speed",
    # persistence diagrams and their distances (units of <F>)
    "diagram_birth", "diagram_death", "diagram_distance", "diagram_pair_distance",
    # distribution coordinates in d
    "R", "eps",
}  # fmt: skip

#: file kinds whose threshold coordinate ``f`` (f/<F>) granet.io or the study code describes;
#: the metrics and blocks get theirs from granet.network.analyze as they are
F_WITH_NOTE = {"study dataset", "percolation dataset", "percolation point"}


def _base(name: str) -> str:
    for suffix in ("_mean", "_sem", "_sd", "_runner_up", "_time_step_check"):
        name = name.removesuffix(suffix)
    return name


@pytest.fixture(scope="module")
def files(tmp_path_factory):
    """name -> path of one small file of every kind granet writes."""
    folder = tmp_path_factory.mktemp("cf-units")
    out: dict[str, Path] = {}

    # packings of the DEM (64 bulk grains, a fraction of a second each) and their metrics
    params = {s: sample_parameters(s).replace(time_step=2e-4) for s in ("A", "E")}
    packings = {(s, k): simulate_packing(params[s], 64, seed=k) for s in params for k in (0, 1)}
    for (sample, seed), packing in packings.items():
        write_packing(packing, folder / f"{sample}-{seed}.nc")
    out["packing"] = folder / "A-0.nc"
    periodic = simulate_packing(params["A"].replace(cell="periodic"), 64, seed=0)
    out["periodic packing"] = write_packing(periodic, folder / "periodic.nc")
    metrics = {
        key: analyze_packing(folder / f"{key[0]}-{key[1]}.nc", THRESHOLDS) for key in packings
    }
    out["metrics"] = write_metrics(metrics["A", 0], folder / "metrics.nc")
    blocks = []
    for sample in params:
        block = block_from_metrics([metrics[sample, k] for k in (0, 1)], [0, 1], sample, 64)
        blocks.append(write_block(block, folder / f"block-{sample}.nc"))
    out["metric block"] = blocks[0]
    out["study dataset"] = write_dataset(gather(blocks), folder / "study.nc")
    diagrams = [block_diagrams([path]) for path in blocks]
    out["pair distances"] = write_pair_distances(
        pair_distances(diagrams[0], diagrams[1]), folder / "pairs.nc"
    )

    # an imported packing: the DEM packing's grains and contacts as CSV tables
    packing = packings["A", 0]
    grains = zip(*(packing[name].values.tolist() for name in ("radius", "wall")), strict=True)
    rows = [
        f"{i},{x!r},{y!r},{r!r},{w}"
        for i, ((x, y), (r, w)) in enumerate(
            zip(packing["position"].values.tolist(), grains, strict=True)
        )
    ]
    particles = folder / "particles.csv"
    particles.write_text("id,x,y,radius,wall\n" + "\n".join(rows) + "\n")
    columns = (packing[name].values.tolist() for name in ("contact_i", "contact_j", "normal_force"))
    rows = [f"{i},{j},{f!r}" for i, j, f in zip(*columns, strict=True)]
    contacts = folder / "contacts.csv"
    contacts.write_text("i,j,normal_force\n" + "\n".join(rows) + "\n")
    out["imported packing"] = folder / "imported.nc"
    code = main(
        ["import", "--format", "csv", "--particles", str(particles), "--contacts", str(contacts),
         "-o", str(out["imported packing"])]
    )  # fmt: skip
    assert code == 0

    study_config = yaml.safe_load((ROOT / "config.yaml").read_text())
    out.update(_percolation_files(folder, study_config))
    out.update(_calibration_files(folder))
    out.update(_tradeoff_files(folder))
    return out


def _percolation_files(folder: Path, study_config) -> dict[str, Path]:
    shipped = yaml.safe_load((ROOT / "config" / "percolation.yaml").read_text())
    config = copy.deepcopy(shipped)
    config.update(
        samples=["A"], sizes=[64, 144], seeds=3,
        grid={"ranges": [{"start": 0.0, "stop": 3.0, "step": 0.05}]},
        cluster_thresholds={"values": [0.7]},
        bootstrap={"resamples": 20, "seed": 0, "confidence": 0.95},
    )  # fmt: skip
    design = percolation.percolation_design(config, study_config)
    points = []
    for sample, n in design.cases:
        side = math.isqrt(n)
        measurements, records = [], []
        for seed in design.seeds:
            packing = periodic_square_packing(side, seed=1000 * side + seed)
            measured = percolation.measure_packing(packing, design.grid, design.cluster_thresholds)
            measurements.append(measured)
            records.append({**measured.scalars, "wall_seconds": 0.1, "cpu_seconds": 0.1,
                            "steps": 1.0, "jammed": 1.0})  # fmt: skip
        points.append(
            percolation.point_dataset(
                records,
                measurements,
                design.seeds,
                sample,
                n,
                design.grid,
                design.cluster_thresholds,
            )  # fmt: skip
        )
    return {
        "percolation point": percolation.write_point(points[0], folder / "percolation-point.nc"),
        "percolation dataset": percolation.write_dataset(
            percolation.gather(points, design), folder / "percolation.nc"
        ),
    }


def _calibration_files(folder: Path) -> dict[str, Path]:
    config = {
        "cases": [["A", 64]],
        "seeds": 2,
        "pressures": [300.0, 3000.0],
        "quasi_static": [0.05],
        "overrides": {"time_step": 2.0e-4},
        "runner_up": {"pressure": 3000.0, "quasi_static": 0.05, "cases": [["A", 64], ["E", 64]]},
        "time_step_check": {"pressure": 3000.0, "quasi_static": 0.05, "time_step": 1.0e-4},
    }
    study_config = yaml.safe_load((ROOT / "config" / "test.yaml").read_text())
    design = calibration.calibration_design(config, study_config)
    base = folder / "calibration"
    point_path = str(base / "points" / "{setting}" / "{sample}" / "N{n}.nc")
    block_path = str(base / "blocks" / "{setting}" / "{sample}" / "N{n}.nc")
    points = {}
    for setting, sample, n in design.points():
        packings = base / "packings" / setting / sample / f"N{n}"
        packings.mkdir(parents=True, exist_ok=True)
        block, point = calibration.run_point(
            design.parameters(setting, sample), sample, n, design.seeds, design.thresholds,
            lambda seed, folder=packings: folder / f"seed{seed}.nc", setting,
        )  # fmt: skip
        where = {"setting": setting, "sample": sample, "n": n}
        calibration.write_point(
            point, block, point_path.format(**where), block_path.format(**where)
        )
        points[setting, sample, n] = calibration.load_point(point_path.format(**where))
    claims = {}
    for setting, scope in claim_jobs(design):
        inputs = claim_files(design, setting, scope, point_path, block_path)
        path = base / "claims" / setting / f"{scope}.nc"
        with warnings.catch_warnings():
            # two seeds of 64 grains leave some claims' curves empty: NaN, as the claims say
            warnings.simplefilter("ignore", RuntimeWarning)
            found = calibration.setting_claims(inputs["points"], inputs["blocks"], setting)
        calibration.write_claims(found, path)
        claims[setting, scope] = calibration.load_claims(path)
    first = next(iter(design.points()))
    where = {"setting": first[0], "sample": first[1], "n": first[2]}
    return {
        "calibration point": Path(point_path.format(**where)),
        "calibration block": Path(block_path.format(**where)),
        "calibration claims": base / "claims" / first[0] / "scan.nc",
        "calibration dataset": calibration.write_dataset(
            calibration_gather(points, claims, design), folder / "calibration.nc"
        ),
    }


def _tradeoff_files(folder: Path) -> dict[str, Path]:
    study = {
        "dem": {"friction": 0.5},
        "samples": {"A": {}},
        "presets": {"paper": {}, "fast": {"overrides": {"time_step": 2.0e-4}}},
    }
    grid = {
        "cases": {"A": [64]},
        "seeds": 3,
        "thresholds": {"ranges": [{"start": 0.0, "stop": 2.0, "step": 0.25}], "values": []},
    }
    design = expand_grid(grid, study)
    points = []
    for setting, sample, n in design.points():
        seeds = list(design.setting_seeds(setting))
        records = []
        for seed in seeds:
            record = {q: 1.0 + 0.01 * seed for q in tradeoff_measure.QUANTITIES}
            record.update(wall_seconds=2.0, cpu_seconds=1.0, steps=100.0, jammed=1.0)
            records.append(record)
        points.append(tradeoff_measure.point_dataset(records, seeds, setting, n, sample))
    return {
        "tradeoff point": tradeoff_measure.write_point(points[0], folder / "tradeoff-point.nc"),
        "tradeoff dataset": tradeoff_gather.write_tradeoff(
            tradeoff_gather.gather(points, design), folder / "tradeoff.nc"
        ),
    }


KINDS = [
    "packing", "periodic packing", "imported packing", "metrics", "metric block",
    "study dataset", "pair distances", "percolation point", "percolation dataset",
    "calibration point", "calibration block", "calibration claims", "calibration dataset",
    "tradeoff point", "tradeoff dataset",
]  # fmt: skip


def _open(path: Path) -> xr.Dataset:
    # decode nothing: the attributes as they stand in the file
    with xr.open_dataset(path, engine="netcdf4", decode_cf=False) as ds:
        return ds.load()


@pytest.mark.parametrize("kind", KINDS)
def test_every_units_is_a_udunits_unit_of_the_intended_meaning(files, kind):
    ds = _open(files[kind])
    checked, wrong = 0, []
    for name, var in ds.variables.items():
        units = var.attrs.get("units")
        if units is None:
            continue
        checked += 1
        if not isinstance(units, str) or units in NOT_UDUNITS:
            wrong.append(f"{name} [{units}]")
            continue
        unit = cf_units.Unit(units)  # raises on a string UDUNITS cannot parse
        if not (unit.is_dimensionless() or units in LEGITIMATE):
            wrong.append(f"{name} [{units}]: {unit.definition}")
    assert not wrong, f"{kind}: {', '.join(wrong)}"
    # a claims file holds verdicts and the values of claims of many kinds: no units to state
    assert checked or kind == "calibration claims", f"{kind}: no variable with units"


@pytest.mark.parametrize("kind", KINDS)
def test_reduced_quantities_name_their_scale(files, kind):
    ds = _open(files[kind])
    wrong = []
    for name, var in ds.variables.items():
        reduced = _base(str(name)) in REDUCED_QUANTITIES or (name == "f" and kind in F_WITH_NOTE)
        units, note = var.attrs.get("units"), var.attrs.get("units_note")
        if reduced and units is not None and (units != "1" or not note):
            wrong.append(f"{name} [{units}] ({note})")
        elif note and units != "1":
            wrong.append(f"{name} [{units}] with a units_note")
    assert not wrong, f"{kind}: {', '.join(wrong)}"


@pytest.mark.parametrize("kind", KINDS)
def test_seed_means_have_cell_methods(files, kind):
    ds = _open(files[kind])
    for name, var in ds.data_vars.items():
        if name.endswith("_mean"):
            assert var.attrs.get("cell_methods", "").startswith("realization: mean"), (kind, name)
            ancillary = var.attrs.get("ancillary_variables")
            if f"{name.removesuffix('_mean')}_sem" in ds:
                assert ancillary == f"{name.removesuffix('_mean')}_sem", (kind, name)
        if name.endswith("_sem"):
            assert "standard error" in var.attrs["long_name"], (kind, name)
            assert var.attrs.get("cell_methods", "").startswith("realization: "), (kind, name)
        for other in var.attrs.get("ancillary_variables", "").split():
            assert other in ds, (kind, name, other)
    if any(str(name).endswith("_mean") for name in ds.data_vars) and "seed" in ds:
        assert ds["seed"].attrs.get("standard_name") == "realization", kind


@pytest.mark.parametrize("kind", KINDS)
def test_one_conventions_attribute(files, kind):
    ds = _open(files[kind])
    names = [key for key in ds.attrs if key.lower() == "conventions"]
    assert names == ["Conventions"], (kind, names)
    assert ds.attrs["Conventions"] == CONVENTIONS


def test_the_study_dataset_s_f_milli_is_a_plain_number(files):
    ds = _open(files["study dataset"])
    attrs = ds["f_milli"].attrs
    assert attrs["units"] == "1" and "1000 f/<F>" in attrs["long_name"]
    assert "scale_factor" not in attrs and "add_offset" not in attrs
    decoded = xr.load_dataset(files["study dataset"])
    assert decoded["f_milli"].dtype == np.int32  # not decoded into floats


def test_the_packing_dims_have_coordinates_and_the_data_are_unchanged(files):
    stored = _open(files["packing"])
    n_grain, n_contact = stored.sizes["grain"], stored.sizes["contact"]
    assert stored["grain"].values.tolist() == list(range(n_grain))
    assert stored["contact"].values.tolist() == list(range(n_contact))
    # numeric coordinates (a string one crashed netCDF4 on a second open of the same file)
    assert stored["xy"].values.tolist() == [0, 1] and "0 x, 1 y" in stored["xy"].attrs["long_name"]
    for name in ("grain", "contact", "xy"):
        assert stored[name].attrs["long_name"], name
        assert "units" not in stored[name].attrs, name  # indices and labels: no units
    again = simulate_packing(sample_parameters("A").replace(time_step=2e-4), 64, seed=0)
    back = load_packing(files["packing"])
    for name in again.data_vars:
        np.testing.assert_array_equal(back[name].values, again[name].values, err_msg=name)
        assert back[name].dims == again[name].dims
