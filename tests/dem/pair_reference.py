"""A direct, all-pairs transcription of the LAMMPS granular step, for a handful of discs.

It exists to check that :mod:`granet.testing.lammps` drives LAMMPS the way its docstring says
(data-file masses, Velocities section, history reset, setup force without history update,
integrator order, fixed grains): the same few-disc system advanced here and in LAMMPS must agree
to round-off. It is O(n^2) per step and plain Python: use it for n of order ten and a few thousand
steps.

Per step (velocity Verlet as ``fix nve/sphere disc``, inertia m r^2 / 2):

    v += dt/2 F/m,  w += dt/2 T/I,  x += dt v,  (F, T) = forces(x, v, w),  v += dt/2 F/m,  w += ...

with the pair law of ``pair gran/hooke/history`` written out in :mod:`granet.testing.lammps`.
"""

from __future__ import annotations

import numpy as np

from granet.testing.lammps import DiscSystem, GranularLaw


def pair_forces(
    system: DiscSystem,
    law: GranularLaw,
    history: dict,
    time_step: float,
    update_history: bool,
) -> tuple[np.ndarray, np.ndarray]:
    """Forces (n, 2) and torques (n,) on every disc; ``history[(i, j)]`` (i < j) is the
    tangential displacement xi (2,) of a touching pair, updated in place when
    ``update_history`` (not at the setup evaluation), and dropped for pairs that do not touch."""
    n = system.n
    force = np.zeros((n, 2))
    torque = np.zeros(n)
    x, v, w, r, m = system.position, system.velocity, system.omega, system.radius, system.mass
    for i in range(n):
        for j in range(i + 1, n):
            separation = x[i] - x[j]
            distance_sq = separation @ separation
            radius_sum = r[i] + r[j]
            if distance_sq >= radius_sum * radius_sum:
                history.pop((i, j), None)
                continue
            distance = np.sqrt(distance_sq)
            relative_velocity = v[i] - v[j]
            normal_speed_times_distance = relative_velocity @ separation
            normal_velocity = separation * normal_speed_times_distance / distance_sq
            spin = (r[i] * w[i] + r[j] * w[j]) / distance
            # (v_t) minus separation x (0, 0, spin): x component + dy*spin, y component - dx*spin
            tangential_velocity = relative_velocity - normal_velocity
            tangential_velocity = tangential_velocity + spin * np.array(
                [separation[1], -separation[0]]
            )
            reduced_mass = m[i] * m[j] / (m[i] + m[j])
            normal_over_distance = (
                law.normal_stiffness * (radius_sum - distance) / distance
                - reduced_mass * law.normal_damping * normal_speed_times_distance / distance_sq
            )
            xi = history.get((i, j), np.zeros(2))
            if update_history:
                xi = xi + tangential_velocity * time_step
            xi_magnitude = np.sqrt(xi @ xi)
            if update_history:
                xi = xi - separation * (xi @ separation) / distance_sq
            damping_term = reduced_mass * law.tangential_damping * tangential_velocity
            tangential = -(law.tangential_stiffness * xi + damping_term)
            tangential_magnitude = np.sqrt(tangential @ tangential)
            coulomb = law.friction * abs(normal_over_distance * distance)
            if tangential_magnitude > coulomb:
                if xi_magnitude != 0.0:
                    scale = coulomb / tangential_magnitude
                    shift = damping_term / law.tangential_stiffness
                    xi = scale * (xi + shift) - shift
                    tangential = tangential * scale
                else:
                    tangential = np.zeros(2)
            history[(i, j)] = xi
            pair_force = separation * normal_over_distance + tangential
            force[i] += pair_force
            force[j] -= pair_force
            cross = (separation[0] * tangential[1] - separation[1] * tangential[0]) / distance
            torque[i] -= r[i] * cross
            torque[j] -= r[j] * cross
    return force, torque


def advance_reference(
    system: DiscSystem, law: GranularLaw, steps: int, time_step: float
) -> tuple[DiscSystem, np.ndarray, np.ndarray]:
    """Advance a copy of ``system`` ``steps`` velocity-Verlet steps; fixed grains never move.

    Returns the final system, forces and torques (those of the last force evaluation)."""
    state = system.copy()
    mobile = ~state.fixed
    inertia = 0.5 * state.mass * state.radius**2
    history: dict = {}
    force, torque = pair_forces(state, law, history, time_step, update_history=False)
    half = 0.5 * time_step
    for _ in range(steps):
        state.velocity[mobile] += half * force[mobile] / state.mass[mobile, None]
        state.omega[mobile] += half * torque[mobile] / inertia[mobile]
        state.position[mobile] += time_step * state.velocity[mobile]
        force, torque = pair_forces(state, law, history, time_step, update_history=True)
        state.velocity[mobile] += half * force[mobile] / state.mass[mobile, None]
        state.omega[mobile] += half * torque[mobile] / inertia[mobile]
    return state, force, torque
