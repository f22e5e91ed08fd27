"""granet.study.percolation: the design, the measurement, the point files, the gather, the
verdicts, the report; the figures (granet.figures.percolation); the workflow target on a tiny
config; the layering (no study module imports the plotting layer)."""

from __future__ import annotations

import ast
import copy
import math
import re
from pathlib import Path

import numpy as np
import pytest
import xarray as xr
import yaml

from granet import __version__
from granet.dem import sample_parameters
from granet.figures.percolation import plot_collapse, plot_wrapping
from granet.io import GranetFileError, git_commit
from granet.network.clusters import connected_components
from granet.network.graph import bulk_contacts
from granet.network.percolation import WRAP_KINDS, percolation_sweep
from granet.network.synthetic import periodic_square_packing
from granet.study import percolation
from granet.study.config import parameter_record, simulation_parameters
from granet.study.percolation import (
    EXPONENTS,
    RANDOM_PERCOLATION,
    SETTING,
    PercolationConfigError,
    compatibility,
    gather,
    gather_points,
    measure_packing,
    percolation_design,
    point_dataset,
    point_resources,
    report,
)

from . import support
from .support import ROOT

#: square lattices of sides 8, 12, 16, 24: bond percolation with Exp(1) forces, whose threshold
#: is e^(-f_c) = 1/2, f_c = ln 2, and whose exponents are those of random percolation
SIDES = (8, 12, 16, 24)


@pytest.fixture(scope="module")
def study_config():
    return yaml.safe_load((ROOT / "config.yaml").read_text())


@pytest.fixture(scope="module")
def shipped():
    return yaml.safe_load((ROOT / "config" / "percolation.yaml").read_text())


def tiny(config, **changes):
    config = copy.deepcopy(config)
    config.update(
        sizes=[64, 128],
        seeds=3,
        grid={"ranges": [{"start": 0.0, "stop": 4.0, "step": 0.01}]},
        cluster_thresholds={"ranges": [{"start": 1.0, "stop": 1.6, "step": 0.05}]},
        bootstrap={"resamples": 50, "seed": 0, "confidence": 0.95},
    )
    config.update(changes)
    return config


def test_the_shipped_design(shipped, study_config):
    design = percolation_design(shipped, study_config)
    assert design.name == "percolation"
    assert design.sample_names == ("A", "C", "B")
    assert design.sizes == (1024, 2048, 4096, 8192) and len(design.seeds) == 40
    assert design.points() == [(SETTING, s, n) for s in ("A", "C", "B") for n in design.sizes]
    assert np.array_equal(design.grid, np.arange(3001) / 1000.0)
    for sample in design.sample_names:
        # the study's sample in a periodic box, the default protocol otherwise
        expected = parameter_record(simulation_parameters(study_config, sample))
        expected["cell"] = "periodic"
        assert design.record(sample) == expected
        params = design.parameters(SETTING, sample)
        default = sample_parameters(sample)
        assert (params.stopping, params.target_pressure) == (
            default.stopping,
            default.target_pressure,
        )
    # the census covers the thresholds where the packings wrap (1.1-1.5 in a first look)
    assert design.cluster_thresholds[0] <= 1.1 and design.cluster_thresholds[-1] >= 1.5


def test_the_large_design_adds_sizes_and_nothing_else(shipped, study_config):
    large = yaml.safe_load((ROOT / "config" / "percolation-large.yaml").read_text())
    design = percolation_design(large, study_config)
    assert {16384, 32768} <= set(design.sizes) and len(design.seeds) >= 20
    assert design.name != "percolation"  # its own files
    for key in set(shipped) - {"name", "sizes", "seeds"}:
        assert large[key] == shipped[key], key


@pytest.mark.parametrize(
    ("change", "key"),
    [
        (lambda c: c.update(bogus=1), "unknown keys"),
        (lambda c: c.pop("grid"), "missing keys"),
        (lambda c: c.update(name="a/b"), "name"),
        (lambda c: c.update(samples=["A", "A"]), "samples"),
        (lambda c: c.update(samples=["Z"]), "samples: 'Z'"),
        (lambda c: c.update(sizes=[64]), "sizes"),
        (lambda c: c.update(sizes=[64, 8]), "sizes"),
        (lambda c: c.update(sizes=[64, 64]), "sizes"),
        (lambda c: c.update(seeds=1), "seeds"),
        (lambda c: c.update(overrides={}), "cell: periodic"),
        (lambda c: c.update(overrides={"cell": "periodic", "time_step": 1.0}), "overrides"),
        (lambda c: c.update(overrides={"cell": "periodic", "bogus": 1}), "overrides"),
        (lambda c: c.update(grid={"ranges": [{"start": 0, "stop": 1, "step": 0.0001}]}), "grid"),
        (lambda c: c.update(grid={"values": [1.0]}), "grid"),
        (lambda c: c.update(cluster_thresholds={"values": [5.0]}), "cluster_thresholds"),
        (lambda c: c.update(wrapping="z"), "wrapping"),
        (lambda c: c.update(evaluate_at="middle"), "evaluate_at"),
        (lambda c: c.update(critical_estimate="mean"), "critical_estimate"),
        (lambda c: c.update(bootstrap={"resamples": 10}), "bootstrap"),
        (lambda c: c["bootstrap"].update(confidence=1.5), "bootstrap.confidence"),
        (lambda c: c["bootstrap"].update(resamples=0), "bootstrap.resamples"),
    ],
)
def test_bad_configs_name_the_key(shipped, study_config, change, key):
    config = tiny(shipped)
    change(config)
    with pytest.raises(PercolationConfigError, match=re.escape(key)):
        percolation_design(config, study_config)


def test_measure_packing_is_the_exact_sweep_on_the_grid():
    packing = periodic_square_packing(10, seed=3, bond_fraction=0.8)
    grid = np.round(np.arange(0.0, 3.0001, 0.01), 3)
    census = [0.5, 0.8]
    m = measure_packing(packing, grid, census)
    sweep = percolation_sweep(packing)
    at = sweep.at(grid)
    assert np.array_equal(m.curves["largest_cluster_fraction"], at["largest_cluster_fraction"])
    assert np.array_equal(m.curves["susceptibility"], at["susceptibility"])
    for k, kind in enumerate(WRAP_KINDS):
        assert np.array_equal(m.wraps[k], at[f"wraps_{kind}"].values.astype(np.int8))
        assert m.scalars[f"wrapping_threshold_{kind}"] == sweep.wrapping_threshold(kind)
    assert m.scalars["largest_threshold"] == sweep.threshold[0]
    # the census: every finite cluster (all but the largest) at each census threshold
    contacts = bulk_contacts(packing)
    for f in census:
        finite = connected_components(contacts.network(f)).finite_sizes
        rows = m.census_threshold == f
        rebuilt = np.repeat(m.census_size[rows], m.census_count[rows])
        assert np.array_equal(np.sort(rebuilt), np.sort(finite))
        assert rebuilt.sum() + at["largest_cluster_size"].sel(f=f) == at["node_count"].sel(f=f)


def test_a_packing_without_a_box_is_refused():
    from granet.network.synthetic import lattice_packing

    with pytest.raises(ValueError, match="periodic"):
        measure_packing(lattice_packing(64), [0.0, 1.0], [1.0])


def _lattice_points(design, sides, failed=()):
    """Point datasets of bond percolation on side x side tori, one 'sample' per design sample
    (Exp(1) forces, seed = the seed); the seeds in ``failed`` have no packing."""
    points = []
    for sample, n in design.cases:
        side = math.isqrt(n)
        assert side in sides
        measurements, records = [], []
        for seed in design.seeds:
            if seed in failed:
                measurements.append(None)
                record = dict.fromkeys(percolation.POINT_SCALARS, math.nan)
                record.update(wall_seconds=0.1, cpu_seconds=0.1, jammed=0.0)
            else:
                packing = periodic_square_packing(side, seed=1000 * side + seed)
                measurements.append(
                    measure_packing(packing, design.grid, design.cluster_thresholds)
                )
                record = {**measurements[-1].scalars, "wall_seconds": 0.1, "cpu_seconds": 0.1,
                          "steps": 1.0, "jammed": 1.0}  # fmt: skip
            records.append(record)
        points.append(
            point_dataset(
                records,
                measurements,
                design.seeds,
                sample,
                n,
                design.grid,
                design.cluster_thresholds,
            )  # fmt: skip
        )
    return points


@pytest.fixture(scope="module")
def lattice(shipped, study_config):
    config = tiny(
        shipped,
        samples=["A"],
        sizes=[side * side for side in SIDES],
        seeds=40,
        grid={"ranges": [{"start": 0.0, "stop": 3.0, "step": 0.005}]},
        cluster_thresholds={"ranges": [{"start": 0.5, "stop": 0.9, "step": 0.01}]},
        bootstrap={"resamples": 200, "seed": 0, "confidence": 0.95},
        critical_estimate="crossing",
    )
    design = percolation_design(config, study_config)
    return design, gather(_lattice_points(design, SIDES), design)


def test_the_gather_on_bond_percolation_finds_random_percolation(lattice):
    design, ds = lattice
    assert dict(ds.sizes) == {"sample": 1, "N": 4, "seed": 40, "f": design.grid.size,
                              "direction": 5, "cluster_threshold": 41, "pair": 3,
                              "exponent": 4, "census": ds.sizes["census"]}  # fmt: skip
    for name in ("largest_cluster_fraction", "susceptibility", "wrapping_probability"):
        assert ds[name].dims == ("sample", "N", "seed", "f")
    assert ds["wraps"].dims == ("sample", "N", "seed", "direction", "f")
    assert ds["wrapping_probability_mean"].dims == ("sample", "N", "f")
    # R = (R_x + R_y) / 2 of each seed, and its seed mean
    r = ds["wrapping_probability"].values
    wraps = ds["wraps"].values
    assert np.array_equal(r, 0.5 * (wraps[..., 0, :] + wraps[..., 1, :]))
    assert np.allclose(ds["wrapping_probability_mean"].values, r.mean(axis=2))
    # f_c = ln 2 for Exp(1) forces: near both estimates, inside the width-extrapolated interval
    for name in ("critical_threshold", "critical_threshold_width"):
        assert abs(float(ds[name][0]) - math.log(2.0)) < 0.05, name
    low = float(ds["critical_threshold_width_low"][0])
    high = float(ds["critical_threshold_width_high"][0])
    assert low <= math.log(2.0) <= high
    for name in ("nu", "beta_over_nu", "gamma_over_nu"):
        assert int(ds["verdict_random"].sel(sample="A", exponent=name)) == 1, name
    # τ read at the census threshold nearest f_c^x, at the largest N
    assert int(ds["tau_N"][0]) == SIDES[-1] ** 2
    assert abs(float(ds["tau_threshold"][0]) - float(ds["critical_threshold"][0])) <= 0.005
    assert math.isfinite(float(ds["tau"][0])) and int(ds["tau_n_tail"][0]) >= 50
    assert np.all(ds["scaling_seeds"].values == 40)


def test_the_verdicts_are_those_of_the_stored_intervals(lattice):
    _, ds = lattice
    for e in EXPONENTS:
        low, high = float(ds[f"{e}_low"][0]), float(ds[f"{e}_high"][0])
        assert int(ds["verdict_random"].sel(exponent=e)[0]) == compatibility(
            low, high, RANDOM_PERCOLATION[e]
        )
        assert float(ds["random_percolation"].sel(exponent=e)) == RANDOM_PERCOLATION[e]
    # Ostojic et al.: no values in the notes, so every verdict is undetermined
    assert np.all(np.isnan(ds["ostojic"].values)) and np.all(ds["verdict_ostojic"].values == -1)


def test_a_reference_value_gives_a_verdict(lattice, monkeypatch):
    _, ds = lattice
    nu = ds["nu"][0]
    inside = 0.5 * (float(ds["nu_low"][0]) + float(ds["nu_high"][0]))
    monkeypatch.setitem(percolation.OSTOJIC, "nu", inside)
    monkeypatch.setitem(percolation.OSTOJIC, "beta_over_nu", float(ds["beta_over_nu_high"][0]) + 1)
    redone = percolation.scaling_estimates(ds)
    assert float(redone["nu"][0]) == float(nu)  # same seeds, same bootstrap stream
    assert int(redone["verdict_ostojic"].sel(exponent="nu")[0]) == 1
    assert int(redone["verdict_ostojic"].sel(exponent="beta_over_nu")[0]) == 0
    assert int(redone["verdict_ostojic"].sel(exponent="gamma_over_nu")[0]) == -1


@pytest.mark.parametrize(
    ("low", "high", "reference", "verdict"),
    [
        (1.0, 2.0, 4 / 3, 1),
        (1.0, 4 / 3, 4 / 3, 1),  # the bounds belong to the interval
        (1.4, 2.0, 4 / 3, 0),
        (0.5, 1.0, 4 / 3, 0),
        (math.nan, 2.0, 4 / 3, -1),
        (1.0, 2.0, None, -1),
        (1.0, 2.0, math.nan, -1),
    ],
)
def test_compatibility(low, high, reference, verdict):
    assert compatibility(low, high, reference) == verdict


def test_failed_seeds_are_kept_out_and_points_must_match(shipped, study_config, tmp_path):
    config = tiny(shipped, samples=["A"], sizes=[64, 144], seeds=4,
                  grid={"ranges": [{"start": 0.0, "stop": 3.0, "step": 0.01}]},
                  cluster_thresholds={"values": [0.7]})  # fmt: skip
    design = percolation_design(config, study_config)
    points = _lattice_points(design, (8, 12), failed=(2,))
    # the point file round trip
    path = tmp_path / "point.nc"
    percolation.write_point(points[0], path)
    loaded = percolation.load_point(path)
    assert np.all(np.isnan(loaded["largest_cluster_fraction"].values[2]))
    assert np.all(loaded["wraps"].values[2] == -1) and loaded["jammed"].values[2] == 0
    with pytest.raises(GranetFileError):
        percolation.load_dataset(path)  # a point is no dataset
    ds = gather(points, design)
    assert np.all(ds["scaling_seeds"].values == 3)
    kept = ds["wrapping_probability"].values[0, 0, [0, 1, 3]]
    assert np.allclose(ds["wrapping_probability_mean"].values[0, 0], kept.mean(axis=0))
    assert 2 not in ds["census_seed"].values
    with pytest.raises(ValueError, match="missing"):
        gather_points(points[1:], design)
    with pytest.raises(ValueError, match="twice"):
        gather_points([*points, points[0]], design)
    other = points[0].assign_coords(f=points[0]["f"].values + 0.001)
    with pytest.raises(ValueError, match="grid"):
        gather_points([other, points[1]], design)


def test_the_report_and_figures_come_from_the_dataset(lattice, tmp_path):
    _, ds = lattice
    text = report(ds)
    nu = ds["nu"][0]
    assert f"| A | {float(ds['critical_threshold'][0]):.3f} [" in text
    assert f"{float(nu):.3f} [{float(ds['nu_low'][0]):.3f}, {float(ds['nu_high'][0]):.3f}]" in text
    assert "| A | compatible | compatible | compatible |" in text
    assert "Ostojic (no value)" in text and "undetermined" in text
    assert f"| A | {SIDES[-1] ** 2} | 40/40 |" in text
    for plot, name in ((plot_wrapping, "w.png"), (plot_collapse, "c.png")):
        path = plot(ds, tmp_path / name)
        assert path.stat().st_size > 10_000


def test_point_resources_grow_with_the_work():
    small, large = point_resources(1024, 40), point_resources(32768, 40)
    assert small["runtime"] >= 10 and large["runtime"] > small["runtime"]
    assert large["mem_mb"] > small["mem_mb"] >= 500
    assert point_resources(32768, 20)["runtime"] < large["runtime"]
    retry = point_resources(32768, 40, attempt=2)
    assert retry == {key: 2 * value for key, value in large.items()}


# ---------------------------------------------------------------------------------------------
# the workflow target


def copy_workflow(target: Path, percolation_config: dict) -> Path:
    """The workflow in ``target`` with the given percolation config."""
    return support.copy_workflow(target, {"config/percolation.yaml": percolation_config})


def snakemake(workdir: Path, *args: str, timeout: int = 600):
    return support.snakemake(workdir, *args, timeout=timeout)


def test_dry_run_plans_one_job_per_sample_and_size(tmp_path, shipped):
    workdir = copy_workflow(tmp_path / "w", shipped)
    code, output = snakemake(workdir, "-n", "percolation")
    assert code == 0, output[-3000:]
    counts = dict(re.findall(r"^(percolation\w*)\s+(\d+)$", output, flags=re.MULTILINE))
    assert counts == {"percolation_point": "12", "percolation_gather": "1",
                      "percolation_report": "1", "percolation": "1"}  # fmt: skip
    assert "results/percolation/points/C/N8192.nc" in output


def test_a_bad_config_stops_the_target_only(tmp_path, shipped):
    workdir = copy_workflow(tmp_path / "w", {**shipped, "seeds": 1})
    code, output = snakemake(workdir, "-n", "percolation")
    assert code != 0 and "invalid percolation config" in output and "seeds" in output
    code, output = snakemake(workdir, "-n")  # the paper's study does not need it
    assert code == 0, output[-3000:]


def test_tiny_real_run(tmp_path, shipped):
    config = tiny(shipped, samples=["A"])
    workdir = copy_workflow(tmp_path / "w", config)
    code, output = snakemake(workdir, "--cores", "2", "percolation")
    assert code == 0, output[-3000:]
    ds = xr.load_dataset(workdir / "results" / "percolation.nc")
    assert ds.attrs["granet_kind"] == percolation.DATASET_KIND
    # provenance: the code that gathered it, named in the report too
    assert ds.attrs["git_commit"] == git_commit() and ds.attrs["granet_version"] == __version__
    assert (
        f"Dataset commit `{git_commit()}`" in (workdir / "results" / "percolation.md").read_text()
    )
    assert dict(ds["largest_cluster_fraction"].sizes) == {"sample": 1, "N": 2, "seed": 3, "f": 401}
    assert np.all(ds["jammed"].values == 1)
    # jammed periodic packings wrap at f = 0 and lose every edge above the largest force
    assert np.all(ds["wraps"].values[..., 0] == 1) and np.all(ds["wraps"].values[..., -1] == 0)
    phi = ds["packing_fraction"].values
    assert np.all((phi > 0.8) & (phi < 0.9)), phi
    assert np.all(ds["cpu_seconds"].values > 0)
    doc = (workdir / "results" / "percolation.md").read_text()
    assert "| A | 64 | 3/3 |" in doc and "## Verdicts" in doc
    for name in ("wrapping", "collapse"):
        assert (workdir / "results" / "figures" / f"percolation_{name}.png").stat().st_size > 0
    assert (workdir / "results" / "logs" / "percolation" / "A" / "N64.log").exists()


def test_the_design_file_is_named_by_the_study_config_not_the_environment(
    tmp_path, shipped, monkeypatch
):
    """studies.percolation names the design (a variable left in the environment changes
    nothing), the files carry the design's name and lie under workflow.results."""
    other = {**tiny(shipped, samples=["A"]), "name": "percolation-other"}
    workdir = support.copy_workflow(tmp_path / "w", {"config/other.yaml": other})
    monkeypatch.setenv("GRANET_PERCOLATION_CONFIG", "config/missing.yaml")
    code, output = support.snakemake(
        workdir,
        "-n",
        "percolation",
        "--config",
        "studies={percolation: config/other.yaml}",
        "workflow={results: out/study}",
        timeout=600,
    )
    assert code == 0, output[-3000:]
    outputs = set(re.findall(r"^\s+output: (.+)$", output, flags=re.MULTILINE))
    outputs = {path for line in outputs for path in line.split(", ")}
    assert outputs == {
        "out/study/percolation-other/points/A/N64.nc",
        "out/study/percolation-other/points/A/N128.nc",
        "out/study/percolation-other.nc",
        "out/study/percolation-other.md",
        "out/study/figures/percolation-other_wrapping.png",
        "out/study/figures/percolation-other_collapse.png",
    }, outputs


def test_the_rule_file_reads_no_environment_and_writes_no_literal_results_path():
    source = (ROOT / "workflow" / "rules" / "percolation.smk").read_text()
    code = "\n".join(line for line in source.splitlines() if not line.lstrip().startswith("#"))
    assert "environ" not in code and "GRANET_PERCOLATION_CONFIG" not in code
    assert 'PERCOLATION_CONFIG_FILE = study_file(config, "percolation")' in code
    # every path of its rules is built on RESULTS (workflow.results)
    assert not re.search(r"""["']results/""", code), "a literal results/ path"


# ---------------------------------------------------------------------------------------------
# the layering: the plotting layer (granet.figures, matplotlib) sits above the study code

STUDY_SOURCE = ROOT / "src" / "granet" / "study"
PLOTTING = ("granet.figures", "matplotlib")


def _imported_modules(source: str, package: tuple[str, ...]) -> list[tuple[int, str]]:
    """(line, module) of every import in the source of a module of ``package``: ``import a.b``,
    ``from a import b`` (as a and a.b), relative imports resolved, and
    ``importlib.import_module`` or ``__import__`` of a literal name."""
    found = []
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, ast.Import):
            found += [(node.lineno, alias.name) for alias in node.names]
        elif isinstance(node, ast.ImportFrom):
            base = package[: len(package) - node.level + 1] if node.level else ()
            module = ".".join([*base, *([node.module] if node.module else [])])
            found.append((node.lineno, module))
            found += [(node.lineno, f"{module}.{alias.name}") for alias in node.names]
        elif (
            isinstance(node, ast.Call)
            and getattr(node.func, "attr", getattr(node.func, "id", None))
            in ("import_module", "__import__")
            and node.args
            and isinstance(node.args[0], ast.Constant)
            and isinstance(node.args[0].value, str)
        ):
            found.append((node.lineno, node.args[0].value))
    return found


def _is_plotting(module: str) -> bool:
    return any(module == name or module.startswith(name + ".") for name in PLOTTING)


def _plotting_imports(folder: Path) -> list[str]:
    """'path:line module' of every import of the plotting layer in the modules under
    ``folder`` (a folder of src/)."""
    found = []
    for path in sorted(folder.rglob("*.py")):
        package = path.relative_to(ROOT / "src").with_suffix("").parts[:-1]
        found += [
            f"{path.relative_to(ROOT)}:{line} {module}"
            for line, module in _imported_modules(path.read_text(), package)
            if _is_plotting(module)
        ]
    return found


def test_the_layering_check_sees_every_form_of_import():
    source = (
        "import matplotlib.pyplot as plt\n"
        "from granet import figures\n"
        "from ...figures.base import new_figure\n"
        "def later():\n"
        "    importlib.import_module('matplotlib')\n"
        "from granet.figuresque import x\n"
        "from . import design\n"
    )
    modules = _imported_modules(source, ("granet", "study", "percolation"))
    assert sorted({line for line, module in modules if _is_plotting(module)}) == [1, 2, 3, 5]
    assert (7, "granet.study.percolation.design") in modules


def test_the_percolation_study_imports_no_plotting():
    assert _plotting_imports(STUDY_SOURCE / "percolation") == []


def test_no_study_module_imports_plotting():
    """Every module of src/granet/study: the plots of the sub-studies live in granet.figures."""
    assert _plotting_imports(STUDY_SOURCE) == []
