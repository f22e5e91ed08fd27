"""granet's DEM against LAMMPS ``pair gran/hooke/history`` and, for the Hertz–Mindlin law,
``pair_style granular`` (opt-in: ``pip install '.[bench]'``).

The harness (granet.testing.lammps) is first checked on its own: a LAMMPS run of a few discs
must equal, to round-off, a direct transcription of the LAMMPS equations (pair_reference.py); a
zero-step run must give back the input bit for bit. Then the same states are advanced in granet
(``damping: reduced_mass``) and in LAMMPS: a head-on collision of two discs and a dense jammed
packing with fixed edge grains, stirred so that contacts open, close and slide.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from granet.dem import advance
from granet.testing import lammps

from .pair_reference import advance_reference

LMP = lammps.find_lmp()

pytestmark = [
    pytest.mark.lammps,
    pytest.mark.skipif(
        LMP is None,
        reason="LAMMPS not installed or not runnable (pip install '.[bench]', or set GRANET_LMP)",
    ),
]


def few_discs() -> lammps.DiscSystem:
    """Three moving discs that collide (two of them with a small initial overlap) and a fixed
    one they hit: exercises normal, tangential, rolling and fixed-grain terms."""
    return lammps.DiscSystem(
        position=[[-0.5, 0.0], [0.388, 0.03], [1.3, -0.1], [0.3, -0.79]],
        velocity=[[1.0, 0.0], [-0.3, -1.5], [-1.0, 0.5], [0.0, 0.0]],
        omega=[0.3, 0.0, -2.0, 0.0],
        radius=[0.5, 7.0 / 18.0, 0.5, 0.4],
        mass=[1.0, 49.0 / 81.0, 1.0, 0.7],
        fixed=[False, False, False, True],
    )


def test_zero_step_run_returns_the_input_bit_for_bit():
    system = few_discs()
    result = lammps.run_lammps(system, lammps.GranularLaw(), steps=0, lmp=LMP)
    assert np.array_equal(result.position, system.position)
    assert np.array_equal(result.velocity, system.velocity)
    assert np.array_equal(result.omega, system.omega)


@pytest.mark.parametrize("friction", [0.0, 0.05, 0.5])
def test_lammps_follows_the_documented_equations(friction):
    """LAMMPS and pair_reference (the equations of granet.testing.lammps' docstring) agree to
    round-off."""
    system = few_discs()
    law = lammps.GranularLaw(friction=friction)
    result = lammps.run_lammps(system, law, steps=3000, time_step=1e-4, lmp=LMP)
    reference, force, torque = advance_reference(system, law, 3000, 1e-4)
    moved = np.abs(reference.position - system.position).max()
    assert moved > 0.05  # the discs really travelled and collided
    assert np.abs(result.position - reference.position).max() < 1e-12
    assert np.abs(result.velocity - reference.velocity).max() < 1e-11
    assert np.abs(result.omega - reference.omega).max() < 1e-10
    assert np.array_equal(result.position[3], system.position[3])  # the fixed disc stayed


def test_many_distinct_masses_are_set_grain_by_grain():
    """More distinct masses than atom types allowed: masses go through per-grain ``set atom``
    lines; the run must still follow the equations to round-off."""
    rng = np.random.default_rng(3)
    n = lammps.MAX_MASS_TYPES + 4
    radius = rng.uniform(0.35, 0.5, n)
    x = np.cumsum(2 * radius) - radius - 0.002 * np.arange(n)  # a row, neighbours overlapping
    system = lammps.DiscSystem(
        position=np.column_stack([x, rng.uniform(-0.05, 0.05, n)]),
        velocity=rng.normal(0.0, 0.3, (n, 2)),
        omega=rng.normal(0.0, 1.0, n),
        radius=radius,
        mass=(2 * radius) ** 2,
        fixed=np.zeros(n, bool),
    )
    law = lammps.GranularLaw()
    result = lammps.run_lammps(system, law, steps=200, lmp=LMP)
    reference, _, _ = advance_reference(system, law, 200, 1e-4)
    assert np.abs(reference.position - system.position).max() > 1e-4  # the row moved
    assert np.abs(result.position - reference.position).max() < 1e-12
    assert np.abs(result.velocity - reference.velocity).max() < 1e-11


def test_bad_systems_are_refused_with_the_field_named():
    good = few_discs()
    with pytest.raises(ValueError, match="position"):
        lammps.DiscSystem(
            np.full((4, 2), np.nan), good.velocity, good.omega, good.radius, good.mass, good.fixed
        )
    with pytest.raises(ValueError, match="velocity"):
        lammps.DiscSystem(
            good.position, np.zeros((3, 2)), good.omega, good.radius, good.mass, good.fixed
        )
    with pytest.raises(ValueError, match="positive"):
        lammps.DiscSystem(
            good.position, good.velocity, good.omega, -good.radius, good.mass, good.fixed
        )


def test_absolute_damping_has_no_lammps_equivalent():
    class AbsoluteLaw:
        damping = "absolute"
        normal_stiffness = 1e5
        tangential_stiffness = 2e5 / 7
        normal_damping = 150.0
        tangential_damping = 300.0
        friction = 0.5

    with pytest.raises(ValueError, match="reduced_mass"):
        lammps.GranularLaw.from_contact_law(AbsoluteLaw())


# --- granet against LAMMPS -------------------------------------------------------------------


def run_both(system, law, steps, granet_law=None):
    """Final states of LAMMPS and granet (``granet_law`` overrides the converted law)."""

    reference = lammps.run_lammps(system, law, steps, time_step=1e-4, lmp=LMP)
    state, _ = advance(
        lammps.granet_state(system), granet_law or lammps.granet_law(law), steps, 1e-4
    )
    return reference, lammps.system_of(state)


def largest_differences(reference, final):
    return (
        float(np.abs(final.position - reference.position).max()),
        float(np.abs(final.velocity - reference.velocity).max()),
        float(np.abs(final.omega - reference.omega).max()),
    )


@pytest.mark.parametrize("impact_parameter, spin", [(0.0, 0.0), (0.3, 3.0)])
def test_two_disc_collision_agrees_to_round_off(impact_parameter, spin):
    system = lammps.two_discs(impact_parameter=impact_parameter, spin=spin)
    law = lammps.GranularLaw()
    reference, final = run_both(system, law, 600)
    dx, dv, dw = largest_differences(reference, final)
    assert dx < 1e-14 and dv < 1e-12 and dw < 1e-12
    # the collision happened and ended: the discs separate
    assert final.velocity[0, 0] - final.velocity[1, 0] < 0
    if impact_parameter == 0.0:
        expected = lammps.restitution_formula(law, system.mass[0], system.mass[1])
        assert lammps.restitution(system, final) == pytest.approx(expected, rel=0.01)
    else:
        assert abs(final.omega[1]) > 0.1  # friction spun the second disc


@pytest.fixture(scope="module")
def stirred_packing():
    packing = lammps.dense_packing(512, seed=1)
    statistics = lammps.contact_statistics(packing)
    assert 3.0 < statistics["contacts_per_bulk_grain"] < 4.5  # a jammed state, not a gas
    return lammps.stir(packing, speed=0.1, seed=1)


@pytest.mark.parametrize("friction", [0.0, 0.5])
def test_dense_packing_agrees_to_round_off(stirred_packing, friction):
    law = lammps.GranularLaw(friction=friction)
    reference, final = run_both(stirred_packing, law, 1000)
    moved = np.linalg.norm(reference.position - stirred_packing.position, axis=1).max()
    assert moved > 1e-3  # contacts really changed during the run
    dx, dv, dw = largest_differences(reference, final)
    assert dx < 1e-10, f"max |dx| = {dx:.3g} d"
    assert dv < 1e-8, f"max |dv| = {dv:.3g} d/tau"
    assert dw < 1e-7, f"max |domega| = {dw:.3g} 1/tau"


def test_the_comparison_sees_a_changed_law(stirred_packing):
    """Clamping the attractive dashpot (granet's default, not LAMMPS') must show up far above
    the round-off tolerances used above: the comparison can fail."""

    law = lammps.GranularLaw()
    clamped = dataclasses.replace(lammps.granet_law(law), limit_damping=True)
    reference, final = run_both(stirred_packing, law, 1000, granet_law=clamped)
    dx, dv, _ = largest_differences(reference, final)
    assert dx > 1e-8 and dv > 1e-6


# --- the Hertz–Mindlin law against LAMMPS pair_style granular ---------------------------------


@pytest.mark.parametrize("impact_parameter, spin", [(0.0, 0.0), (0.3, 3.0)])
def test_hertz_mindlin_collision_agrees_to_round_off(impact_parameter, spin):
    system = lammps.two_discs(impact_parameter=impact_parameter, spin=spin)
    reference, final = run_both(system, lammps.GranularHertzMindlin(), 600)
    dx, dv, dw = largest_differences(reference, final)
    assert dx < 1e-14 and dv < 1e-12 and dw < 1e-12
    assert final.velocity[0, 0] - final.velocity[1, 0] < 0  # the discs separate
    if impact_parameter:
        assert abs(final.omega[1]) > 0.1  # friction spun the second disc


@pytest.mark.parametrize("friction, limit_damping", [(0.0, False), (0.5, False), (0.5, True)])
def test_hertz_mindlin_dense_packing_agrees_to_round_off(stirred_packing, friction, limit_damping):
    """2000 steps of the stirred packing under pair_style granular (hertz, damping
    viscoelastic, tangential mindlin) and under granet's Hertz–Mindlin law."""
    law = lammps.GranularHertzMindlin(friction=friction, limit_damping=limit_damping)
    reference, final = run_both(stirred_packing, law, 2000)
    moved = np.linalg.norm(reference.position - stirred_packing.position, axis=1).max()
    assert moved > 1e-3  # contacts really changed during the run
    dx, dv, dw = largest_differences(reference, final)
    assert dx < 1e-10, f"max |dx| = {dx:.3g} d"
    assert dv < 1e-8, f"max |dv| = {dv:.3g} d/tau"
    assert dw < 1e-7, f"max |domega| = {dw:.3g} 1/tau"


def test_the_hertz_mindlin_comparison_sees_a_changed_law(stirred_packing):
    """granet clipping the attractive dashpot where LAMMPS does not: far above round-off."""
    law = lammps.GranularHertzMindlin()
    clamped = dataclasses.replace(lammps.granet_law(law), limit_damping=True)
    reference, final = run_both(stirred_packing, law, 1000, granet_law=clamped)
    dx, dv, _ = largest_differences(reference, final)
    assert dx > 1e-8 and dv > 1e-6
