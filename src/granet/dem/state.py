"""The dynamical state of a set of discs: what :func:`granet.dem.advance` takes and returns."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


def disc_mass(radius: np.ndarray, diameter_large: float = 1.0) -> np.ndarray:
    """Mass proportional to disc area, 1 for a disc of diameter ``diameter_large``: (2r/d_L)²."""
    radius = np.asarray(radius, dtype=np.float64)
    return (2.0 * radius / diameter_large) ** 2


def disc_radius(mass: np.ndarray, diameter_large: float = 1.0) -> np.ndarray:
    """The radius of a disc of mass ``mass``: the inverse of :func:`disc_mass`, d_L √m / 2."""
    mass = np.asarray(mass, dtype=np.float64)
    return 0.5 * diameter_large * np.sqrt(mass)


def _as_float(array, shape: tuple[int, ...], name: str) -> np.ndarray:
    out = np.ascontiguousarray(np.asarray(array, dtype=np.float64))
    if out.shape != shape:
        raise ValueError(f"State.{name} has shape {out.shape}, expected {shape}")
    return out


@dataclass
class State:
    """Discs in the plane, with the tangential contact history (float64, C-contiguous arrays).

    Attributes
    ----------
    position : (n, 2) disc centres [d].
    velocity : (n, 2) translational velocities [d/τ].
    omega : (n,) angular velocities [1/τ] (counter-clockwise positive).
    radius : (n,) radii [d], > 0.
    mass : (n,) masses [m], > 0; default :func:`disc_mass` (1 for a disc of diameter 1).
    inertia : (n,) moments of inertia [m d²]; default m r²/2 (uniform disc).
    fixed : (n,) bool; fixed grains feel forces but are not moved by them (walls).
    history_i, history_j : (k,) int64 pairs (i < j) that carry a tangential spring.
    history : (k, 2) the Cundall–Strack tangential displacement of each such pair [d], the
        relative displacement of grain i's contact point with respect to grain j's accumulated
        while the contact lasts, kept in the contact plane.

    An empty history (the default) means no contact has a stretched tangential spring.
    """

    position: np.ndarray
    velocity: np.ndarray
    omega: np.ndarray
    radius: np.ndarray
    mass: np.ndarray
    inertia: np.ndarray
    fixed: np.ndarray
    history_i: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    history_j: np.ndarray = field(default_factory=lambda: np.zeros(0, np.int64))
    history: np.ndarray = field(default_factory=lambda: np.zeros((0, 2)))

    def __post_init__(self) -> None:
        position = np.asarray(self.position)
        if position.ndim != 2 or position.shape[1] != 2:
            raise ValueError(f"State.position must have shape (n, 2), got {position.shape}")
        n = position.shape[0]
        self.position = _as_float(position, (n, 2), "position")
        self.velocity = _as_float(self.velocity, (n, 2), "velocity")
        self.omega = _as_float(self.omega, (n,), "omega")
        self.radius = _as_float(self.radius, (n,), "radius")
        self.mass = _as_float(self.mass, (n,), "mass")
        self.inertia = _as_float(self.inertia, (n,), "inertia")
        fixed = np.ascontiguousarray(np.asarray(self.fixed, dtype=bool))
        if fixed.shape != (n,):
            raise ValueError(f"State.fixed has shape {fixed.shape}, expected ({n},)")
        self.fixed = fixed
        for name in ("radius", "mass", "inertia"):
            values = getattr(self, name)
            if values.size and not (np.all(np.isfinite(values)) and np.all(values > 0)):
                raise ValueError(f"State.{name} must be finite and > 0 for every grain")
        for name in ("position", "velocity", "omega"):
            if not np.all(np.isfinite(getattr(self, name))):
                raise ValueError(f"State.{name} holds NaN or Inf")
        hi = np.ascontiguousarray(np.asarray(self.history_i, dtype=np.int64))
        hj = np.ascontiguousarray(np.asarray(self.history_j, dtype=np.int64))
        k = hi.shape[0]
        if hi.shape != (k,) or hj.shape != (k,):
            raise ValueError("State.history_i and history_j must be 1D arrays of equal length")
        self.history = _as_float(self.history, (k, 2), "history")
        if k and (hi.min() < 0 or hj.min() < 0 or hi.max() >= n or hj.max() >= n):
            raise ValueError("State.history_i/history_j hold grain indices outside 0..n-1")
        # keep pairs as (i < j); the displacement of (j, i) is minus that of (i, j)
        swap = hi > hj
        if np.any(swap):
            hi, hj = np.where(swap, hj, hi), np.where(swap, hi, hj)
            self.history = np.where(swap[:, None], -self.history, self.history)
        self.history_i, self.history_j = hi, hj

    @classmethod
    def create(
        cls,
        position,
        radius,
        velocity=None,
        omega=None,
        mass=None,
        inertia=None,
        fixed=None,
    ) -> State:
        """A state with defaults: zero velocities, area-proportional masses, disc inertia m r²/2,
        nothing fixed, no tangential history."""
        position = np.asarray(position, dtype=np.float64)
        n = position.shape[0]
        radius = np.broadcast_to(np.asarray(radius, dtype=np.float64), (n,))
        mass = disc_mass(radius) if mass is None else np.broadcast_to(mass, (n,))
        inertia = 0.5 * mass * radius**2 if inertia is None else inertia
        return cls(
            position=position,
            velocity=np.zeros((n, 2)) if velocity is None else velocity,
            omega=np.zeros(n) if omega is None else omega,
            radius=radius,
            mass=mass,
            inertia=inertia,
            fixed=np.zeros(n, bool) if fixed is None else fixed,
        )

    @property
    def n(self) -> int:
        """Number of grains."""
        return self.position.shape[0]

    def copy(self) -> State:
        """A deep copy."""
        return State(
            self.position.copy(),
            self.velocity.copy(),
            self.omega.copy(),
            self.radius.copy(),
            self.mass.copy(),
            self.inertia.copy(),
            self.fixed.copy(),
            self.history_i.copy(),
            self.history_j.copy(),
            self.history.copy(),
        )

    def kinetic_energy(self) -> float:
        """Translational plus rotational kinetic energy of the moving grains [m g d]."""
        moving = ~self.fixed
        translation = 0.5 * np.sum(self.mass[moving] * np.sum(self.velocity[moving] ** 2, axis=1))
        rotation = 0.5 * np.sum(self.inertia[moving] * self.omega[moving] ** 2)
        return float(translation + rotation)
