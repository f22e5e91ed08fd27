"""Shared states for the DEM tests (imported by the test modules of this folder)."""

import numpy as np

from granet.dem import State


def boxed_state(side=8, spacing=1.02, speed=1.0, spin=0.0, seed=0, polydisperse=True, frame=True):
    """A dense gas: side² discs on a jittered square lattice with Gaussian velocities, inside a
    closed square frame of fixed discs (radius 0.5, centres 0.8 apart). Moving grains first."""
    rng = np.random.default_rng(seed)
    cells = np.stack(np.meshgrid(np.arange(side), np.arange(side)), -1).reshape(-1, 2)
    position = cells * spacing + rng.uniform(-0.005, 0.005, cells.shape)
    n = position.shape[0]
    radius = rng.choice([0.5, 7.0 / 18.0], n) if polydisperse else np.full(n, 0.5)
    velocity = rng.normal(0.0, speed, (n, 2))
    velocity -= velocity.mean(axis=0)
    omega = rng.normal(0.0, spin, n) if spin else np.zeros(n)
    fixed = np.zeros(n, bool)
    if frame:
        low, high = -spacing, side * spacing
        ticks = np.arange(low, high + 0.4, 0.8)
        edges = [np.stack([ticks, np.full_like(ticks, value)], 1) for value in (low, high)]
        edges += [np.stack([np.full_like(ticks, value), ticks], 1) for value in (low, high)]
        walls = np.concatenate(edges)
        position = np.concatenate([position, walls])
        radius = np.concatenate([radius, np.full(len(walls), 0.5)])
        velocity = np.concatenate([velocity, np.zeros((len(walls), 2))])
        omega = np.concatenate([omega, np.zeros(len(walls))])
        fixed = np.concatenate([fixed, np.ones(len(walls), bool)])
    return State.create(position, radius, velocity=velocity, omega=omega, fixed=fixed)
