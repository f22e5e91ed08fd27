"""granet.dem.parameters: the paper's defaults, the sample table, validation errors."""

import math

import pytest

from granet.dem import SAMPLES, SimulationParameters, sample_parameters


def test_defaults_are_the_papers_values():
    params = SimulationParameters()
    assert params.friction == 0.5
    assert params.normal_stiffness == 1e5
    assert math.isclose(params.tangential_stiffness_ratio, 2 / 7)
    assert params.normal_damping == 150 and params.tangential_damping == 300
    assert params.time_step == 1e-4
    assert math.isclose(params.diameter_small / params.diameter_large, 7 / 9)
    assert params.fraction_large == 0.15
    assert params.damping == "absolute" and params.cell == "square"


def test_samples_override_only_what_they_change():
    base = SimulationParameters()
    assert sample_parameters("A") == base
    assert sample_parameters("B").fraction_large == 1.0
    assert sample_parameters("C").friction == 0.25
    d = sample_parameters("D")
    assert d.friction == 0.25 and math.isclose(d.pressure, 1.5 * base.target_pressure)
    assert sample_parameters("E").cell == "circle"
    assert set(SAMPLES) == set("ABCDE")


def test_order_defaults_base_sample_overrides():
    params = sample_parameters("C", overrides={"wall_speed": 0.25}, base={"friction": 0.1})
    assert params.friction == 0.25  # the sample's value beats the base
    assert params.wall_speed == 0.25
    params = sample_parameters("C", overrides={"friction": 0.3})
    assert params.friction == 0.3  # overrides beat the sample
    custom = sample_parameters("X", samples={"X": {"cell": "circle"}})
    assert custom.cell == "circle"


@pytest.mark.parametrize(
    ("overrides", "message"),
    [
        ({"normal_stiffness": -1.0}, "normal_stiffness"),
        ({"friction": -0.1}, "friction"),
        ({"fraction_large": 1.5}, "fraction_large"),
        ({"initial_packing_fraction": 0.0}, "initial_packing_fraction"),
        ({"cell": "hexagon"}, "cell"),
        ({"contact_law": "hertz"}, "contact_law"),
        ({"damping": "viscous"}, "damping"),
        ({"normal_damping": "strong"}, "normal_damping"),
        ({"max_steps": 10.5}, "max_steps"),
        ({"limit_damping": 1}, "limit_damping"),
        ({"time_step": float("nan")}, "time_step"),
        ({"frction": 0.3}, "frction"),
        ({"diameter_small": 2.0}, "diameter_small"),
    ],
)
def test_bad_values_name_the_parameter(overrides, message):
    with pytest.raises(ValueError, match=message):
        sample_parameters("A", overrides)


def test_servo_speed_and_quasi_static_number_scale_with_the_laws_stiffness():
    """The Hooke law's stiffness is k_n: v_s = servo_gain P*/√k_n and u = v √k_n/(P* d), the
    expressions of the servo and of docs/calibration.md, to the bit."""
    params = SimulationParameters()
    assert params.contact_law == "hooke"
    assert params.contact_stiffness == params.normal_stiffness
    k_n = params.normal_stiffness
    assert params.servo_speed == params.servo_gain * params.pressure / math.sqrt(k_n)
    assert params.quasi_static_number == params.wall_speed * math.sqrt(k_n) / params.pressure
    stiffer = params.replace(normal_stiffness=4 * k_n)
    assert stiffer.servo_speed == pytest.approx(params.servo_speed / 2)


def test_a_sample_selects_the_hertz_mindlin_law_and_its_stiffness_scale():
    """Two large discs (R_eff = d/4) carrying P* d overlap by δ = (P* d/(k_n √R_eff))^(2/3);
    their stiffness 3/2 k_n √(R_eff δ) sets the servo speed and the quasi-static number."""
    samples = {"H": {"contact_law": "hertz_mindlin", "normal_stiffness": "1.5e6"}}
    params = sample_parameters("H", samples=samples)
    assert params.contact_law == "hertz_mindlin" and params.normal_stiffness == 1.5e6
    overlap = (params.pressure / (1.5e6 * math.sqrt(0.25))) ** (2.0 / 3.0)
    stiffness = 1.5 * 1.5e6 * math.sqrt(0.25 * overlap)
    assert params.contact_stiffness == pytest.approx(stiffness, rel=1e-12)
    speed = params.servo_gain * params.pressure / math.sqrt(stiffness)
    assert params.servo_speed == pytest.approx(speed, rel=1e-12)
    number = params.wall_speed * math.sqrt(stiffness) / params.pressure
    assert params.quasi_static_number == pytest.approx(number, rel=1e-12)
    assert params.to_attrs()["contact_law"] == "hertz_mindlin"


def test_unknown_sample():
    with pytest.raises(ValueError, match="unknown sample 'F'"):
        sample_parameters("F")


def test_yaml_number_forms_are_accepted():
    params = sample_parameters("A", {"normal_stiffness": "1e6", "target_pressure": 80})
    assert params.normal_stiffness == 1e6 and isinstance(params.target_pressure, float)


def test_to_attrs_is_netcdf_safe():
    attrs = SimulationParameters().to_attrs()
    assert attrs["limit_damping"] == 1 and isinstance(attrs["limit_damping"], int)
    assert attrs["cell"] == "square"
    assert all(isinstance(value, (int, float, str)) for value in attrs.values())
