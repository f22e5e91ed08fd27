"""Soft-particle DEM of frictional discs producing jammed packings (samples A–E of the study).

Public interface
----------------
State, ContactLaw                     the dynamical state and the contact law
advance(state, law, steps, time_step) advance any state; returns (State, Contacts)
SimulationParameters, SAMPLES, sample_parameters
simulate_packing(params, n, seed)     the full protocol; returns the packing dataset

See docs/dem.md for the physical choices.

The names are loaded on first use: granet.dem.geometry (NumPy only, which granet.io reads)
does not load the compiled engine.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from granet.dem.integrate import Contacts, SimulationError, advance, stability_limit
    from granet.dem.law import ContactLaw
    from granet.dem.parameters import SAMPLES, SimulationParameters, sample_parameters
    from granet.dem.protocol import PlacementError, simulate_packing
    from granet.dem.state import State, disc_mass

#: the module of each public name
_HOMES = {
    "Contacts": "granet.dem.integrate",
    "SimulationError": "granet.dem.integrate",
    "advance": "granet.dem.integrate",
    "stability_limit": "granet.dem.integrate",
    "ContactLaw": "granet.dem.law",
    "SAMPLES": "granet.dem.parameters",
    "SimulationParameters": "granet.dem.parameters",
    "sample_parameters": "granet.dem.parameters",
    "PlacementError": "granet.dem.protocol",
    "simulate_packing": "granet.dem.protocol",
    "State": "granet.dem.state",
    "disc_mass": "granet.dem.state",
}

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


def __getattr__(name: str):
    home = _HOMES.get(name)
    if home is None:
        raise AttributeError(f"module 'granet.dem' has no attribute {name!r}")
    value = getattr(importlib.import_module(home), name)
    globals()[name] = value
    return value


def __dir__() -> list[str]:
    return sorted(set(globals()) | set(_HOMES))
