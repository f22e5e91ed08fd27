"""Soft-particle DEM of frictional discs producing jammed packings (samples A–E of the study).

Public interface
----------------
State, ContactLaw                     the dynamical state and the contact law
advance(state, law, steps, time_step) advance any state; returns (State, Contacts)
SimulationParameters, SAMPLES, sample_parameters
simulate_packing(params, n, seed)     the full protocol; returns the packing dataset

See docs/dem.md for the physical choices.
"""

from granet.dem.integrate import Contacts, SimulationError, advance, stability_limit
from granet.dem.law import ContactLaw
from granet.dem.parameters import SAMPLES, SimulationParameters, sample_parameters
from granet.dem.protocol import PlacementError, simulate_packing
from granet.dem.state import State, disc_mass

__all__ = [
    "SAMPLES",
    "ContactLaw",
    "Contacts",
    "PlacementError",
    "SimulationError",
    "SimulationParameters",
    "State",
    "advance",
    "disc_mass",
    "sample_parameters",
    "simulate_packing",
    "stability_limit",
]
