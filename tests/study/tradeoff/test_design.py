"""granet.study.tradeoff.design: config/tradeoff.yaml expanded into checked settings over cases;
which points read the study's packings (granet.study.tradeoff.measure.study_packings)."""

from __future__ import annotations

import math
import re

import pytest
import yaml

from granet.study.config import simulation_parameters
from granet.study.tradeoff.design import (
    TradeoffConfigError,
    design_record,
    expand_grid,
    study_parts,
    workflow_design,
)
from granet.study.tradeoff.measure import study_packings

from .support import ROOT, grid, study


def test_settings_expand_over_the_cases_with_the_reference_first():
    config = grid(
        cases={"A": [64, 128], "C": [128]},
        reference="accurate",
        settings={
            "accurate": {"overrides": {"time_step": 5.0e-5}},
            "fast": {"preset": "fast"},
            "fix": {"preset": "fast", "overrides": {"wall_speed": 1.0}, "cases": {"C": [128]}},
        },
        vary={"time_step": [2.0e-4], "wall_speed": {"values": [7.5], "sizes": [64]}},
    )
    design = expand_grid(config, study())
    assert design.cases == (("A", 64), ("A", 128), ("C", 128))
    assert design.names == (
        "accurate", "paper", "fast", "fix", "time_step-0.0002", "wall_speed-7.5"
    )  # fmt: skip
    kinds = [s.kind for s in design.settings]
    assert kinds == ["reference", "paper", "preset", "fix", "single", "single"]
    assert all(s.reference == "accurate" for s in design.settings)
    assert design.setting("fix").cases == (("C", 128),)
    assert design.setting("wall_speed-7.5").cases == (("A", 64),)
    assert len(design.points()) == 3 + 3 + 3 + 1 + 3 + 1
    # every single knob changes one parameter of paper, on every sample
    for sample in ("A", "C"):
        assert design.changes("time_step-0.0002", sample) == {"time_step": 2.0e-4}
        assert design.changes("accurate", sample) == {"time_step": 5.0e-5}
    # C keeps its own friction under every setting
    assert design.parameters("fast", "C").friction == 0.25
    assert design.parameters("paper", "A").friction == 0.5


def test_a_preset_setting_is_what_the_study_runs_with_that_preset():
    config = grid(cases={"A": [64], "C": [64]}, settings={"fast": {"preset": "fast"},
                  "fix": {"preset": "fast", "overrides": {"wall_speed": 1.0}}})  # fmt: skip
    design = expand_grid(config, study())
    for sample in ("A", "C"):
        expected = simulation_parameters(dict(study(), preset="fast"), sample)
        assert design.parameters("fast", sample) == expected
    # the preset's per-sample override of C, and the fix on top of it
    assert design.changes("fast", "C") == {"time_step": 2.0e-4, "kinetic_energy_tolerance": 1e-4}
    assert design.changes("fix", "C") == {
        "time_step": 2.0e-4, "kinetic_energy_tolerance": 1e-4, "wall_speed": 1.0
    }  # fmt: skip
    assert design.presets["fast"]["samples"] == {"C": {"kinetic_energy_tolerance": 1e-4}}
    record = yaml.safe_load(design_record(design))
    assert record["cases"] == ["A/64", "C/64"]
    fix = next(s for s in record["settings"] if s["name"] == "fix")
    assert fix["changes"]["C"]["wall_speed"] == 1.0 and fix["preset"] == "fast"


def test_the_grid_of_one_sample_still_reads():
    design = expand_grid({"sample": "A", "sizes": [128, 64], "seeds": 2,
                          "thresholds": grid()["thresholds"]}, study())  # fmt: skip
    assert design.cases == (("A", 64), ("A", 128)) and design.reference == "paper"
    assert design.names == ("paper",) and design.settings[0].kind == "reference"


def test_varying_stiffness_keeps_the_damping_ratio():
    design = expand_grid(grid(vary={"normal_stiffness": [1.0e4, 1.0e6]}), study())
    paper = design.parameters("paper", "A")
    m_eff = 0.5 * (7.0 / 9.0) ** 2  # two small discs
    for name in ("normal_stiffness-10000", "normal_stiffness-1e+06"):
        params = design.parameters(name, "A")
        zeta_n = params.normal_damping / (2 * math.sqrt(params.normal_stiffness * m_eff))
        zeta_n_ref = paper.normal_damping / (2 * math.sqrt(paper.normal_stiffness * m_eff))
        zeta_t = params.tangential_damping / (2 * math.sqrt(params.normal_stiffness * m_eff))
        zeta_t_ref = paper.tangential_damping / (2 * math.sqrt(paper.normal_stiffness * m_eff))
        assert zeta_n == pytest.approx(zeta_n_ref, rel=1e-12)
        assert zeta_t == pytest.approx(zeta_t_ref, rel=1e-12)
        assert params.normal_stiffness != paper.normal_stiffness
        omega_dt = math.sqrt(params.normal_stiffness / m_eff) * params.time_step
        assert omega_dt == pytest.approx(
            math.sqrt(paper.normal_stiffness / m_eff) * paper.time_step
        )


@pytest.mark.parametrize(
    "changes, key",
    [
        ({"vary": {"stiffness": [1.0]}}, "vary.stiffness"),
        ({"vary": {"time_step": [1.0e-4]}}, "vary.time_step[0]"),  # the paper's own value
        ({"vary": {"time_step": [1.0e-3]}}, "stability limit"),
        ({"vary": {"time_step": [{"values": [2e-4], "sizes": [7]}]}}, "vary.time_step[0].sizes"),
        ({"vary": {"wall_speed": [-1.0]}}, "wall_speed"),
        ({"vary": {"cell": ["hexagon"]}}, "cell"),
        ({"settings": {"x": {"overrides": {"time_step": 2e-4}, "reference": "nope"}}}, "nope"),
        ({"settings": {"x": {"overrides": {}}}}, "settings.x.overrides"),
        ({"settings": {"x": {"preset": "turbo"}}}, "unknown preset 'turbo'"),
        ({"settings": {"x": {"preset": "fast", "kind": "reduction"}}}, "settings.x"),
        ({"settings": {"paper": {"overrides": {"time_step": 2e-4}}}}, "settings.paper"),
        (
            {"settings": {"x": {"overrides": {"time_step": 2e-4}, "cases": {"A": [99]}}}},
            "A/99 is not one of the grid's cases",
        ),
        ({"cases": {"Q": [64]}}, "unknown sample 'Q'"),
        ({"sample": "A"}, "either cases or sample"),
        ({"reference": "accurate"}, "reference: unknown setting 'accurate'"),
        ({"contract": {"tolerance": -1.0}}, "contract.tolerance"),
        ({"thresholds": {"ranges": [{"start": 0.0, "stop": 0.75, "step": 0.25}]}}, "= 1"),
        ({"seeds": 1}, "seeds"),
        ({"settings": {"x": {"overrides": {"time_step": 2e-4}, "seeds": 4}}}, "settings.x.seeds"),
        ({"settings": {"x": {"overrides": {"time_step": 2e-4}, "seeds": 1}}}, "settings.x.seeds"),
        (
            {"settings": {"x": {"overrides": {"time_step": 2e-4}, "seeds": [0, 7]}}},
            "seeds [7] are not among the grid's seeds",
        ),
        ({"colour": "red"}, "colour"),
    ],
)
def test_bad_grids_are_refused_naming_the_key(changes, key):
    with pytest.raises(TradeoffConfigError, match=re.escape(key)):
        expand_grid(grid(**changes), study())


def test_a_knob_the_sample_sets_itself_is_refused():
    config = grid(cases={"A": [64], "C": [64]}, vary={"friction": [0.3]})
    with pytest.raises(TradeoffConfigError, match="sample C sets friction itself"):
        expand_grid(config, study())
    # restricted to A, where it applies, it is accepted
    only_a = {"values": [0.3], "cases": {"A": [64]}}
    config = grid(cases={"A": [64], "C": [64]}, vary={"friction": only_a})
    assert expand_grid(config, study()).parameters("friction-0.3", "A").friction == 0.3


def test_the_reference_must_run_at_every_case():
    config = grid(
        reference="accurate",
        settings={"accurate": {"overrides": {"time_step": 5e-5}, "sizes": [64]}},
    )
    with pytest.raises(TradeoffConfigError, match="must run at every case"):
        expand_grid(config, study())


def test_the_shipped_grid_expands_on_the_shipped_config():
    study_config = yaml.safe_load((ROOT / "config.yaml").read_text())
    grid_config = yaml.safe_load((ROOT / "config" / "tradeoff.yaml").read_text())
    design = workflow_design(grid_config, study_config)
    assert design.reference == "accurate" and design.settings[0].name == "accurate"
    assert set(design.cases) == {
        (sample, n) for sample, sizes in study_config["sizes"].items() for n in sizes
    }
    assert len(design.seeds) == 20
    fast = simulation_parameters(dict(study_config, preset="fast"), "C")
    assert design.parameters("fast", "C") == fast
    # the contract is the study's output, not its input: left out of what the design reads
    assert "contract" in study_config["presets"]["fast"]
    assert "contract" not in study_parts(study_config)["presets"]["fast"]


def test_only_a_setting_equal_to_the_studys_reads_the_studys_packings():
    config = grid(cases={"A": [64, 128]}, seeds=3, vary={"time_step": [2.0e-4]})
    design = expand_grid(config, study())
    paper = {"A": design.paper_record("A")}
    pattern = "results/packings/{sample}/N{n}/seed{seed}.nc"
    sizes, seeds = {"A": (64,)}, (0, 1, 2, 3)
    found = study_packings(design, "paper", "A", 64, paper, sizes, seeds, pattern)
    assert found == [f"results/packings/A/N64/seed{k}.nc" for k in (0, 1, 2)]
    # another setting, a size the study does not run, a seed it lacks: simulated
    assert study_packings(design, "time_step-0.0002", "A", 64, paper, sizes, seeds, pattern) == []
    assert study_packings(design, "paper", "A", 128, paper, sizes, seeds, pattern) == []
    assert study_packings(design, "paper", "A", 64, paper, sizes, (0, 1), pattern) == []
    # the study runs other parameters (e.g. another preset): simulated
    other = {"A": {**paper["A"], "time_step": 2.0e-4}}
    assert study_packings(design, "paper", "A", 64, other, sizes, seeds, pattern) == []


def test_a_setting_may_run_fewer_seeds_than_the_grid():
    config = grid(
        seeds=4,
        reference="accurate",
        settings={
            "accurate": {"overrides": {"time_step": 5.0e-5}, "seeds": 2},
            "check": {"overrides": {"time_step": 2.5e-5}, "seeds": [1, 3], "kind": "convergence"},
            "all": {"overrides": {"time_step": 2.0e-4}, "seeds": 4},
        },
    )
    design = expand_grid(config, study())
    assert design.seeds == (0, 1, 2, 3)
    assert design.setting_seeds("accurate") == (0, 1)  # a count: the grid's first n
    assert design.setting_seeds("check") == (1, 3)
    assert design.setting_seeds("paper") == (0, 1, 2, 3)
    # a count equal to the grid's is the grid's seeds, not a setting of its own
    assert design.setting("all").seeds is None
    record = yaml.safe_load(design_record(design))
    assert {s["name"]: s["seeds"] for s in record["settings"]}["accurate"] == [0, 1]
    # a study run with the reference's parameters gives it the packings of its own seeds
    study_run = {"A": design.parameter_record("accurate", "A")}
    sizes, seeds, pattern = {"A": (64,)}, (0, 1, 2, 3), "{sample}/N{n}/seed{seed}.nc"
    found = study_packings(design, "accurate", "A", 64, study_run, sizes, seeds, pattern)
    assert found == ["A/N64/seed0.nc", "A/N64/seed1.nc"]
