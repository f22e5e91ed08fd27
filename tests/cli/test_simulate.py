"""granet simulate: config layering, overrides, errors, the written file."""

import pytest
import yaml

from granet.cli import main
from granet.cli.simulate import config_parameters, parse_overrides
from granet.dem import sample_parameters
from granet.io import load_packing

FAST = ["--set", "kinetic_energy_tolerance=1e-4"]


def test_simulate_writes_a_packing(tmp_path, capsys):
    out = tmp_path / "p.nc"
    assert (
        main(["simulate", "--sample", "A", "--n", "24", "--seed", "2", "-o", str(out), *FAST]) == 0
    )
    packing = load_packing(out)
    assert packing.attrs["seed"] == 2 and packing.attrs["n_bulk"] == 24
    assert packing.attrs["kinetic_energy_tolerance"] == 1e-4
    assert "done" in capsys.readouterr().err  # the progress bar names the phase


def test_config_layers(tmp_path):
    config = {
        "preset": "quick",
        "presets": {"quick": {"wall_speed": 1.0}, "paper": {}},
        "dem": {"friction": 0.3, "normal_stiffness": "1e5"},
        "samples": {"A": {}, "C": {"friction": 0.25}},
    }
    params = config_parameters(config, "A", {"target_pressure": 80.0})
    assert (params.friction, params.wall_speed, params.target_pressure) == (0.3, 1.0, 80.0)
    assert config_parameters(config, "C", {}).friction == 0.25
    with pytest.raises(ValueError, match="unknown sample 'E'"):
        config_parameters(config, "E", {})  # the config's sample table replaces the built-in
    with pytest.raises(ValueError, match="unknown preset 'fast'"):
        config_parameters({**config, "preset": "fast"}, "A", {})
    path = tmp_path / "config.yaml"
    path.write_text(yaml.safe_dump(config))
    out = tmp_path / "p.nc"
    args = ["simulate", "--sample", "C", "--n", "24", "--seed", "0", "-o", str(out), "--quiet"]
    assert main([*args, "--config", str(path), *FAST]) == 0
    attrs = load_packing(out).attrs
    assert attrs["friction"] == 0.25 and attrs["wall_speed"] == 1.0


def test_overrides_parse_types():
    values = parse_overrides(
        ["friction=0.25", "cell=circle", "limit_damping=false", "max_steps=10"]
    )
    assert values == {"friction": 0.25, "cell": "circle", "limit_damping": False, "max_steps": 10}
    stiff = sample_parameters("A", parse_overrides(["normal_stiffness=1e6"]))
    assert stiff.normal_stiffness == 1e6 and isinstance(stiff.normal_stiffness, float)


@pytest.mark.parametrize(
    ("extra", "message"),
    [
        (["--set", "frction=0.3"], "frction"),
        (["--set", "friction"], "KEY=VALUE"),
        (["--set", "friction=-1"], "friction"),
        (["--sample", "Z"], "unknown sample"),
        (["--config", "missing.yaml"], "not found"),
    ],
)
def test_bad_input_is_one_clear_line(tmp_path, capsys, extra, message):
    out = tmp_path / "p.nc"
    args = ["simulate", "--sample", "A", "--n", "24", "--seed", "0", "-o", str(out), "--quiet"]
    assert main([*args, *extra]) == 2
    assert message in capsys.readouterr().err
    assert not out.exists()


def test_failed_simulation_leaves_no_file(tmp_path, capsys):
    out = tmp_path / "p.nc"
    args = ["simulate", "--sample", "A", "--n", "24", "--seed", "0", "-o", str(out), "--quiet"]
    assert main([*args, "--set", "max_steps=500"]) == 3
    assert "max_steps" in capsys.readouterr().err
    assert not out.exists() and not list(tmp_path.iterdir())


def test_config_gives_the_workflow_parameters():
    from pathlib import Path

    from granet.study.config import simulation_parameters

    root = Path(__file__).resolve().parents[2]
    for name in ("config.yaml", "config/test.yaml"):
        config = yaml.safe_load((root / name).read_text())
        for preset in config["presets"]:
            chosen = {**config, "preset": preset}
            for sample in config["samples"]:
                assert config_parameters(chosen, sample, {}) == simulation_parameters(
                    chosen, sample
                )
