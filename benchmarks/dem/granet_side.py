"""The granet half of a comparison: the same :class:`lammps_io.DiscSystem` advanced by granet.dem.

``granet.dem.advance(state, law, steps, time_step)`` with ``damping="reduced_mass"`` and
``limit_damping=False`` is, by construction, the model of LAMMPS ``pair gran/hooke/history`` with
``fix nve/sphere disc`` (see granet.dem.law and lammps_io): this module only converts the inputs.
"""

from __future__ import annotations

import numpy as np
from lammps_io import DiscSystem, GranularLaw


def granet_state(system: DiscSystem):
    """A fresh ``granet.dem.State`` (no tangential history, inertia m r^2/2) of ``system``."""
    from granet.dem import State

    return State(
        position=system.position.copy(),
        velocity=system.velocity.copy(),
        omega=system.omega.copy(),
        radius=system.radius.copy(),
        mass=system.mass.copy(),
        inertia=0.5 * system.mass * system.radius**2,
        fixed=system.fixed.copy(),
    )


def granet_law(law: GranularLaw, frictionless_reduction: bool = True):
    """The ``granet.dem.ContactLaw`` equal to the LAMMPS coefficients ``law``: damping
    proportional to the reduced mass, attractive dashpot allowed (LAMMPS' default)."""
    from granet.dem import ContactLaw

    return ContactLaw(
        normal_stiffness=law.normal_stiffness,
        tangential_stiffness=law.tangential_stiffness,
        normal_damping=law.normal_damping,
        tangential_damping=law.tangential_damping,
        friction=law.friction,
        damping="reduced_mass",
        limit_damping=False,
        frictionless_reduction=frictionless_reduction,
    )


def system_of(state) -> DiscSystem:
    """The DiscSystem of a granet State (history dropped)."""
    return DiscSystem(
        position=np.array(state.position),
        velocity=np.array(state.velocity),
        omega=np.array(state.omega),
        radius=np.array(state.radius),
        mass=np.array(state.mass),
        fixed=np.array(state.fixed),
    )


def advance_granet(system: DiscSystem, law: GranularLaw, steps: int, time_step: float = 1e-4):
    """Advance ``system`` in granet; returns (final DiscSystem, granet State, granet Contacts)."""
    from granet.dem import advance

    state, contacts = advance(granet_state(system), granet_law(law), steps, time_step)
    return system_of(state), state, contacts
