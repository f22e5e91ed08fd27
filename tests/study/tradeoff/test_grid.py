"""granet.study.tradeoff.grid: config/tradeoff.yaml expanded into checked settings."""

from __future__ import annotations

import math
import re

import pytest

from granet.study.tradeoff.grid import TradeoffConfigError, expand_grid

from .support import grid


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
