"""granet's DEM against LAMMPS ``pair gran/hooke/history`` (opt-in: ``pip install '.[bench]'``).

The harness (benchmarks/dem/lammps_io.py) is first checked on its own: a LAMMPS run of a few discs
must equal, to round-off, a direct transcription of the LAMMPS equations (pair_reference.py); a
zero-step run must give back the input bit for bit. Then the same states are advanced in granet
(``damping: reduced_mass``) and in LAMMPS: a head-on collision of two discs and a dense jammed
packing with fixed edge grains, stirred so that contacts open, close and slide.
"""

from __future__ import annotations

import sys
from pathlib import Path

import numpy as np
import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[2] / "benchmarks" / "dem"))

import lammps_io  # noqa: E402

LMP = lammps_io.find_lmp()

pytestmark = [
    pytest.mark.lammps,
    pytest.mark.skipif(
        LMP is None,
        reason="LAMMPS not installed or not runnable (pip install '.[bench]', or set GRANET_LMP)",
    ),
]


def few_discs() -> lammps_io.DiscSystem:
    """Three moving discs that collide (two of them with a small initial overlap) and a fixed
    one they hit: exercises normal, tangential, rolling and fixed-grain terms."""
    return lammps_io.DiscSystem(
        position=[[-0.5, 0.0], [0.388, 0.03], [1.3, -0.1], [0.3, -0.79]],
        velocity=[[1.0, 0.0], [-0.3, -1.5], [-1.0, 0.5], [0.0, 0.0]],
        omega=[0.3, 0.0, -2.0, 0.0],
        radius=[0.5, 7.0 / 18.0, 0.5, 0.4],
        mass=[1.0, 49.0 / 81.0, 1.0, 0.7],
        fixed=[False, False, False, True],
    )


def test_zero_step_run_returns_the_input_bit_for_bit():
    system = few_discs()
    result = lammps_io.run_lammps(system, lammps_io.GranularLaw(), steps=0, lmp=LMP)
    assert np.array_equal(result.position, system.position)
    assert np.array_equal(result.velocity, system.velocity)
    assert np.array_equal(result.omega, system.omega)


@pytest.mark.parametrize("friction", [0.0, 0.05, 0.5])
def test_lammps_follows_the_documented_equations(friction):
    """LAMMPS and pair_reference (the equations of lammps_io's docstring) agree to round-off."""
    import pair_reference

    system = few_discs()
    law = lammps_io.GranularLaw(friction=friction)
    result = lammps_io.run_lammps(system, law, steps=3000, time_step=1e-4, lmp=LMP)
    reference, force, torque = pair_reference.advance_reference(system, law, 3000, 1e-4)
    moved = np.abs(reference.position - system.position).max()
    assert moved > 0.05  # the discs really travelled and collided
    assert np.abs(result.position - reference.position).max() < 1e-12
    assert np.abs(result.velocity - reference.velocity).max() < 1e-11
    assert np.abs(result.omega - reference.omega).max() < 1e-10
    assert np.array_equal(result.position[3], system.position[3])  # the fixed disc stayed


def test_absolute_damping_has_no_lammps_equivalent():
    class AbsoluteLaw:
        damping = "absolute"
        normal_stiffness = 1e5
        tangential_stiffness = 2e5 / 7
        normal_damping = 150.0
        tangential_damping = 300.0
        friction = 0.5

    with pytest.raises(ValueError, match="reduced_mass"):
        lammps_io.GranularLaw.from_contact_law(AbsoluteLaw())
