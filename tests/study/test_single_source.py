"""One source for every value: the paper's numbers and reading ranges (granet.study.paper), the
relaxation-tolerance rule (granet.dem.parameters.relaxation_tolerance_at) and the time-step
stability rule (granet.dem.integrate.stability_limit) each have one home that every user takes
them from; the presets of config.yaml follow the tolerance rule and the quasi-static number."""

from __future__ import annotations

import ast
import math
import re

import pytest
import yaml

from granet.dem.parameters import SimulationParameters, relaxation_tolerance_at
from granet.study import fidelity, paper
from granet.study.config import simulation_parameters

from .support import ROOT

SOURCE = ROOT / "src" / "granet"

#: claim key -> the paper's value its range is built from
CLAIM_VALUES = {
    "degree_mode": paper.DEGREE_MODE,
    "degree_2_to_4": paper.DEGREE_2_TO_4_SHARE,
    "geodesic_peak": paper.GEODESIC_PEAK,
    "node_fraction_slope": paper.NODE_FRACTION_SLOPE,
    "largest_cluster_drop": paper.LARGEST_CLUSTER_DROP,
    "cluster_exponent_1_2": paper.CLUSTER_EXPONENT,
    "cluster_size_peak": paper.CLUSTER_SIZE_PEAK,
    "cluster_exponent_minimum": paper.CLUSTER_EXPONENT_MINIMUM,
    "mass_dimension_1_8": paper.FRACTAL_DIMENSION,
    "box_dimension_1_8": paper.FRACTAL_DIMENSION,
    "weak_network": paper.WEAK_NETWORK_SHARE,
}
#: claims that quote a paper's value but read it at a point: their range is a reading of ours
CLAIMS_READ_AT = {
    "largest_cluster_zero": paper.LARGEST_CLUSTER_GONE,
    "no_triangles": paper.NO_TRIANGLES_BEYOND,
}

#: modules that may write the paper's 1.9 as a number or in a string outside docstrings:
#: the home, and the synthetic study dataset, whose made-up curves are paper-like by design (the
#: tests check the claims against them, so they must not move when the home does)
SLOPE_LITERAL_ALLOWED = {"study/paper.py", "testing/study.py"}

PRESETS = ("low_pressure", "low_pressure_300", "low_pressure_slow")


# ---------------------------------------------------------------------------------------------
# the paper's values


def _claims() -> dict[str, fidelity.Claim]:
    return {claim.key: claim for claim in fidelity.CLAIMS}


def test_the_figures_reference_slope_is_the_papers():
    from granet.figures import paper as figures

    # Fig. 5's inset draws the nodes/N slope, Fig. 6 the cluster exponent (the same number)
    assert figures.REFERENCE_SLOPE == paper.NODE_FRACTION_SLOPE.value
    assert figures.CLUSTER_REFERENCE_SLOPE == paper.CLUSTER_EXPONENT.value
    claims = _claims()
    assert figures.REFERENCE_SLOPE == sum(claims["node_fraction_slope"].paper_range) / 2
    assert figures.CLUSTER_REFERENCE_SLOPE == sum(claims["cluster_exponent_1_2"].paper_range) / 2
    assert figures.CLUSTER_FIGURE_THRESHOLD == paper.CLUSTER_THRESHOLD.value


def test_the_claims_ranges_sections_and_words_come_from_the_paper_values():
    claims = _claims()
    for key, value in CLAIM_VALUES.items():
        claim = claims[key]
        assert claim.paper_range == value.reading_range, key
        assert claim.section == value.section, key
        assert claim.words.startswith(value.quote), key
    for key, value in CLAIMS_READ_AT.items():
        assert claims[key].section == value.section and claims[key].words == value.quote, key
        assert f"f/<F> = {value.value:g}" in claims[key].reading, key
    # every claim with a two-sided finite range other than an exact zero is built from a value
    two_sided = {
        key
        for key, claim in claims.items()
        if all(math.isfinite(end) for end in claim.paper_range) and claim.paper_range != (0.0, 0.0)
    }
    assert two_sided - set(CLAIM_VALUES) == {"largest_cluster_zero"}


def test_the_paper_slope_and_exponent_read_as_one_point_nine_plus_minus_a_half_width():
    for value in (paper.NODE_FRACTION_SLOPE, paper.CLUSTER_EXPONENT):
        assert value.value == 1.9 and value.half_width == 0.05
        # the ends are the decimals the report prints, not one bit off them (1.9 - 0.05 is
        # 1.8499999999999999 in binary)
        assert value.reading_range == (1.85, 1.95)
    assert paper.DEGREE_2_TO_4_SHARE.reading_range == (0.925, 0.975)
    assert paper.WEAK_NETWORK_SHARE.reading_range == (0.55, 0.65)
    assert paper.CLUSTER_SIZE_PEAK.reading_range == (1.1, 1.3)


def test_every_paper_value_is_stated_in_its_quote():
    exported = {n for n in paper.__all__ if isinstance(getattr(paper, n), paper.PaperValue)}
    assert set(paper.PAPER_VALUES) == exported
    for name, value in paper.PAPER_VALUES.items():
        assert getattr(paper, name) is value
        stated = (f"{value.value:g}", f"{100 * value.value:g}%")
        assert any(re.search(rf"(?<![\d.]){re.escape(s)}(?![\d])", value.quote) for s in stated), (
            name
        )
        assert re.fullmatch(r"\d(\.\d)?", value.section), name


@pytest.mark.parametrize(
    "changes, problem",
    [
        ({"value": math.nan}, "value must be finite"),
        ({"value": "1.9"}, "value must be a number"),
        ({"half_width": -0.05}, "half_width must be >= 0"),
        ({"quote": ""}, "must not be empty"),
    ],
)
def test_a_bad_paper_value_is_refused_by_name(changes, problem):
    fields = {"value": 1.9, "section": "3.3", "quote": "slope 1.9", "half_width": 0.05}
    with pytest.raises(ValueError, match=problem):
        paper.PaperValue(**{**fields, **changes})


def _strings_outside_docstrings(tree: ast.AST):
    """(line, text) of every string constant that is not a docstring (f-string parts included)."""
    docstrings = set()
    for node in ast.walk(tree):
        if isinstance(node, (ast.Module, ast.ClassDef, ast.FunctionDef, ast.AsyncFunctionDef)):
            body = node.body
            if body and isinstance(body[0], ast.Expr) and isinstance(body[0].value, ast.Constant):
                docstrings.add(id(body[0].value))
        # an attribute docstring: a bare string right after an assignment
        if hasattr(node, "body") and isinstance(node.body, list):
            for before, after in zip(node.body, node.body[1:], strict=False):
                if (
                    isinstance(before, (ast.Assign, ast.AnnAssign))
                    and isinstance(after, ast.Expr)
                    and isinstance(after.value, ast.Constant)
                ):
                    docstrings.add(id(after.value))
    for node in ast.walk(tree):
        if (
            isinstance(node, ast.Constant)
            and isinstance(node.value, str)
            and id(node) not in docstrings
        ):
            yield node.lineno, node.value


def _modules():
    for path in sorted(SOURCE.rglob("*.py")):
        yield path.relative_to(SOURCE).as_posix(), ast.parse(path.read_text(encoding="utf-8"))


def test_no_other_module_writes_the_papers_one_point_nine():
    found = []
    for name, tree in _modules():
        if name in SLOPE_LITERAL_ALLOWED:
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.Constant) and type(node.value) is float and node.value == 1.9:
                found.append(f"{name}:{node.lineno}: the number 1.9")
        for line, text in _strings_outside_docstrings(tree):
            if re.search(r"(?<![\d.])1\.9(?![\d])", text):
                found.append(f"{name}:{line}: {text!r}")
    assert not found, "the paper's 1.9 outside granet.study.paper:\n" + "\n".join(found)


def test_the_scan_sees_a_literal_in_code_and_in_a_string_but_not_in_a_docstring():
    tree = ast.parse('"""slope 1.9"""\nSLOPE = 1.9\nWORDS = f"slope 1.9 at {x}"\n#: 1.9\n')
    numbers = [n.lineno for n in ast.walk(tree) if isinstance(n, ast.Constant) and n.value == 1.9]
    strings = [line for line, text in _strings_outside_docstrings(tree) if "1.9" in text]
    assert numbers == [2] and strings == [3]


# ---------------------------------------------------------------------------------------------
# the relaxation-tolerance rule


def _mentions_tolerance(node: ast.AST) -> bool:
    for child in ast.walk(node):
        if isinstance(child, ast.Attribute) and child.attr == "kinetic_energy_tolerance":
            return True
        if isinstance(child, ast.Constant) and child.value == "kinetic_energy_tolerance":
            return True
    return False


def _has_square(node: ast.AST) -> bool:
    return any(isinstance(c, ast.BinOp) and isinstance(c.op, ast.Pow) for c in ast.walk(node))


def test_no_other_module_scales_the_tolerance_by_hand():
    found = []
    for name, tree in _modules():
        if name == "dem/parameters.py":
            continue
        for node in ast.walk(tree):
            if isinstance(node, ast.BinOp) and isinstance(node.op, ast.Mult):
                sides = (node.left, node.right)
                if any(_mentions_tolerance(s) for s in sides) and any(
                    _has_square(s) for s in sides
                ):
                    found.append(f"{name}:{node.lineno}")
    assert not found, (
        "kinetic_energy_tolerance scaled outside relaxation_tolerance_at: " + ", ".join(found)
    )


def test_the_rule_scales_with_the_square_of_the_target_and_reads_p_star_only():
    default = SimulationParameters()
    # the default protocol is its own reference, bit for bit
    assert relaxation_tolerance_at(default, default.target_pressure) == 9.0e-3
    assert relaxation_tolerance_at(default, 100.0) == pytest.approx(1.0e-5, rel=1e-12)
    assert relaxation_tolerance_at(default, 300.0) == pytest.approx(9.0e-5, rel=1e-12)
    # sample D's 1.5 P* is not read: its tolerance is that of P*
    sample_d = default.replace(friction=0.25, pressure_factor=1.5)
    assert relaxation_tolerance_at(sample_d, 100.0) == relaxation_tolerance_at(default, 100.0)


@pytest.mark.parametrize("pressure", [0.0, -100.0, math.nan, math.inf, True, "100"])
def test_the_rule_refuses_a_bad_target_by_name(pressure):
    with pytest.raises(ValueError, match="target_pressure must be a finite number > 0"):
        relaxation_tolerance_at(SimulationParameters(), pressure)


def test_the_rule_refuses_what_is_not_parameters():
    with pytest.raises(TypeError, match="params must be SimulationParameters"):
        relaxation_tolerance_at({"kinetic_energy_tolerance": 9e-3, "target_pressure": 3e3}, 100.0)


def _config() -> dict:
    return yaml.safe_load((ROOT / "config.yaml").read_text(encoding="utf-8"))


def _preset_lines(name: str) -> list[str]:
    """The lines of config.yaml from ``  name:`` to the next preset (or top-level key)."""
    lines = (ROOT / "config.yaml").read_text(encoding="utf-8").splitlines()
    start = lines.index(f"  {name}:")
    end = start + 1
    while end < len(lines) and not re.match(r"(  )?[^\s#]", lines[end]):
        end += 1
    return lines[start:end]


#: ``wall_speed: v  # u = 0.005 at P = 100`` (or ``at D's P = 150``)
WALL_SPEED_LINE = re.compile(
    r"wall_speed: ([0-9.eE+-]+)\}?\s*# u = ([0-9.]+) at (?:(\w)'s )?P = ([0-9.]+)"
)


@pytest.mark.parametrize("preset", PRESETS)
def test_the_presets_tolerance_follows_the_rule(preset):
    config = _config()
    for sample in config["samples"]:
        study = simulation_parameters({**config, "preset": "paper"}, sample)
        params = simulation_parameters({**config, "preset": preset}, sample)
        expected = relaxation_tolerance_at(study, params.target_pressure)
        # config.yaml writes the rule's number to the decimals it prints
        assert params.kinetic_energy_tolerance == pytest.approx(expected, rel=1e-12), sample


@pytest.mark.parametrize("preset", PRESETS)
def test_the_presets_wall_speeds_follow_the_quasi_static_number_they_state(preset):
    config = _config()
    stated = [WALL_SPEED_LINE.search(line) for line in _preset_lines(preset)]
    stated = [m for m in stated if m]
    assert len(stated) == 2, "a wall speed of the base and one of sample D, each with its u"
    numbers = {float(m.group(2)) for m in stated}
    assert len(numbers) == 1, "every sample of a preset runs at one quasi-static number"
    (u,) = numbers
    by_sample = {m.group(3) or "": m for m in stated}
    for sample in config["samples"]:
        params = simulation_parameters({**config, "preset": preset}, sample)
        line = by_sample.get(sample, by_sample[""])
        assert params.wall_speed == float(line.group(1)), sample
        assert params.pressure == pytest.approx(float(line.group(4)), rel=1e-12), sample
        # u = v sqrt(k m) / (P d) at the sample's own pressure (D's 1.5 P* included)
        assert params.quasi_static_number == pytest.approx(u, rel=1e-12), sample


# ---------------------------------------------------------------------------------------------
# the stability rule


def test_no_module_rederives_the_time_step_limit():
    """2/ω and stability_fraction × (a bound) are written in granet.dem.integrate only; the
    contact laws give ω_max and c_max (ContactLaw.stability_rates)."""
    found = []
    for name, tree in _modules():
        if name == "dem/integrate.py":
            continue
        for node in ast.walk(tree):
            if not isinstance(node, ast.BinOp):
                continue
            names = {
                getattr(side, "attr", getattr(side, "id", None)) for side in (node.left, node.right)
            }
            if isinstance(node.op, ast.Mult) and "stability_fraction" in names:
                found.append(f"{name}:{node.lineno}: stability_fraction x a bound")
            if (
                isinstance(node.op, ast.Div)
                and isinstance(node.left, ast.Constant)
                and node.left.value == 2
                and any("omega" in str(n) or n in ("rate", "c_max") for n in names)
            ):
                found.append(f"{name}:{node.lineno}: 2 / a contact rate")
    assert not found, "the stability limit re-derived: " + ", ".join(found)
