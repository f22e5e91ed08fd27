"""Disc systems for the granet-vs-LAMMPS comparisons and speed benchmarks.

Both codes must run the *same* state, and granet has no periodic boundaries, so every state here
is confined by fixed grains:

* :func:`dense_packing` — a jammed bidisperse packing. LAMMPS builds it in a periodic square box:
  discs placed at random at packing fraction 0.1, compressed affinely (``fix deform``, positions
  remapped) to ``packing_fraction`` (0.82 by default), then relaxed at constant volume; with the
  paper's contact law (mu = 0.5, damping ~ reduced mass). The periodic images are then dropped:
  every grain whose centre lies within ``wall_width`` (1 d, the largest contact distance) of the
  box edge becomes a fixed grain (velocity and spin zeroed). A bulk grain's contacts are all with
  grains inside the box, so the bulk keeps exactly the forces it had in the periodic packing.
* :func:`dilute_gas` — discs placed at random without overlap at packing fraction 0.1 in a square
  whose edges are rows of touching fixed discs of diameter d, with Gaussian velocities.

Composition (sample A): a fraction 0.15 of discs of diameter 1 (mass 1), the rest of diameter 7/9
(mass (7/9)^2: mass proportional to area).
"""

from __future__ import annotations

import hashlib
import json
import math
import os
import subprocess
import tempfile
from pathlib import Path

import numpy as np
from lammps_io import DiscSystem, GranularLaw, LammpsError, find_lmp, read_dump

DIAMETER_LARGE = 1.0
DIAMETER_SMALL = 7.0 / 9.0


def default_cache_dir() -> Path:
    """Where built packings are kept between runs (``$GRANET_BENCH_CACHE`` or the temp dir)."""
    return Path(
        os.environ.get("GRANET_BENCH_CACHE", Path(tempfile.gettempdir()) / "granet-bench-cache")
    )


def composition(n: int, fraction_large: float, rng: np.random.Generator) -> np.ndarray:
    """Radii of ``n`` discs: round(fraction_large n) of diameter 1, the rest 7/9, shuffled."""
    n_large = int(round(fraction_large * n))
    diameters = np.full(n, DIAMETER_SMALL)
    diameters[:n_large] = DIAMETER_LARGE
    rng.shuffle(diameters)
    return 0.5 * diameters


def disc_mass(radius: np.ndarray) -> np.ndarray:
    """Mass proportional to area, a disc of diameter 1 having mass 1: m = (2 r)^2."""
    return (2.0 * radius) ** 2


def _periodic_packing_script(
    n: int,
    side_initial: float,
    side_final: float,
    n_large: int,
    seed: int,
    law: GranularLaw,
    compress_steps: int,
    relax_steps: int,
    time_step: float,
) -> str:
    half0 = 0.5 * side_initial
    half1 = 0.5 * side_final
    mass_small = DIAMETER_SMALL**2
    return "\n".join(
        [
            "units lj",
            "dimension 2",
            "boundary p p p",
            "atom_style sphere",
            "atom_modify map array",
            "comm_modify vel yes",
            f"region box block {-half0!r} {half0!r} {-half0!r} {half0!r} -0.5 0.5",
            "create_box 2 box",
            # the overlap keyword keeps new centres at least one large diameter apart
            f"create_atoms 1 random {n_large} {seed} NULL overlap 1.0 maxtry 1000",
            f"create_atoms 2 random {n - n_large} {seed + 1} NULL overlap 1.0 maxtry 1000",
            f"set type 1 diameter {DIAMETER_LARGE!r}",
            f"set type 2 diameter {DIAMETER_SMALL!r}",
            "set type 1 mass 1.0",
            f"set type 2 mass {mass_small!r}",
            law.pair_style(),
            "pair_coeff * *",
            "neighbor 0.2 bin",
            "neigh_modify delay 0 every 1 check yes",
            f"timestep {time_step!r}",
            "fix integrate all nve/sphere disc",
            "fix planar all enforce2d",
            f"fix compress all deform 1 x final {-half1!r} {half1!r} "
            f"y final {-half1!r} {half1!r} remap x",
            "thermo_style custom step ke press",
            f"thermo {max(compress_steps, 1)}",
            f"run {compress_steps}",
            "unfix compress",
            f"run {relax_steps}",
            "write_dump all custom packing.dump id type radius x y vx vy omegaz fx fy tqz "
            "modify sort id format float %.17g",
        ]
    )


def dense_packing(
    n: int,
    seed: int = 1,
    packing_fraction: float = 0.82,
    fraction_large: float = 0.15,
    wall_width: float = 1.0,
    compress_steps: int = 20000,
    relax_steps: int = 10000,
    time_step: float = 1e-4,
    law: GranularLaw | None = None,
    cache_dir: str | Path | None = None,
) -> DiscSystem:
    """A jammed packing of ``n`` discs, fixed grains along its edges (see module docstring).

    Parameters
    ----------
    n : total number of grains (bulk + fixed edge grains).
    seed : LAMMPS random seed for the placement.
    packing_fraction : final fraction of the periodic box covered by discs.
    fraction_large : fraction of discs of diameter 1 (the rest 7/9).
    wall_width : grains with centres closer than this to the box edge are fixed [d].
    compress_steps, relax_steps, time_step : the LAMMPS protocol.
    law : contact law for the preparation (default: the paper's, mu = 0.5).
    cache_dir : built packings are stored there as .npz keyed by every argument.

    Returns
    -------
    DiscSystem with the grains in LAMMPS id order (placement order: spatially random).
    """
    if n < 16:
        raise ValueError(f"dense_packing needs n >= 16, got {n}")
    if not 0.1 < packing_fraction < 0.9:
        raise ValueError(f"packing_fraction {packing_fraction} outside (0.1, 0.9)")
    law = law or GranularLaw()
    settings = dict(
        n=n,
        seed=seed,
        packing_fraction=packing_fraction,
        fraction_large=fraction_large,
        wall_width=wall_width,
        compress_steps=compress_steps,
        relax_steps=relax_steps,
        time_step=time_step,
        law=law.pair_style(),
        version=2,
    )
    key = hashlib.sha256(json.dumps(settings, sort_keys=True).encode()).hexdigest()[:16]
    cache = Path(cache_dir) if cache_dir is not None else default_cache_dir()
    cached = cache / f"dense-{n}-{key}.npz"
    if cached.exists():
        with np.load(cached) as stored:
            return DiscSystem(**{name: stored[name] for name in stored.files})

    n_large = int(round(fraction_large * n))
    area = math.pi * (n_large * 0.25 * DIAMETER_LARGE**2 + (n - n_large) * 0.25 * DIAMETER_SMALL**2)
    side_final = math.sqrt(area / packing_fraction)
    side_initial = math.sqrt(area / 0.1)
    lmp = find_lmp()
    if lmp is None:
        raise LammpsError("dense_packing builds its packings with LAMMPS, which was not found")
    with tempfile.TemporaryDirectory(prefix="granet-pack-") as where:
        script = _periodic_packing_script(
            n,
            side_initial,
            side_final,
            n_large,
            seed,
            law,
            compress_steps,
            relax_steps,
            time_step,
        )
        Path(where, "in.pack").write_text(script + "\n")
        done = subprocess.run(
            [lmp, "-in", "in.pack", "-log", "log.lammps", "-screen", "none", "-nocite"],
            cwd=where,
            capture_output=True,
            text=True,
            env=dict(os.environ, OMP_NUM_THREADS="1"),
            stdin=subprocess.DEVNULL,
        )
        log = Path(where, "log.lammps").read_text() if Path(where, "log.lammps").exists() else ""
        if done.returncode != 0 or "ERROR" in log:
            errors = [line for line in log.splitlines() if "ERROR" in line]
            raise LammpsError(f"LAMMPS packing failed: {'; '.join(errors) or done.stderr[-2000:]}")
        data = read_dump(Path(where, "packing.dump"), n)

    radius = data["radius"].copy()
    position = np.column_stack([data["x"], data["y"]])
    half = 0.5 * side_final
    # positions are wrapped into [-half, half); drop the periodicity by fixing the edge grains
    edge_distance = half - np.abs(position).max(axis=1)
    fixed = edge_distance < wall_width
    velocity = np.column_stack([data["vx"], data["vy"]])
    omega = data["omegaz"].copy()
    velocity[fixed] = 0.0
    omega[fixed] = 0.0
    system = DiscSystem(position, velocity, omega, radius, disc_mass(radius), fixed)
    cache.mkdir(parents=True, exist_ok=True)
    partial = cached.with_suffix(".tmp.npz")
    np.savez(
        partial,
        position=system.position,
        velocity=system.velocity,
        omega=system.omega,
        radius=system.radius,
        mass=system.mass,
        fixed=system.fixed,
    )
    os.replace(partial, cached)
    return system


def dilute_gas(
    n: int,
    seed: int = 1,
    packing_fraction: float = 0.1,
    fraction_large: float = 0.15,
    speed: float = 1.0,
) -> DiscSystem:
    """A gas of discs at ``packing_fraction`` inside a square of fixed wall discs; ``n`` total.

    Wall: rows of discs of diameter 1 whose centres sit 1/2 outside the square's edges, spaced
    1 + 1e-9 apart (touching, not overlapping, no gap a disc could pass). Bulk: discs placed one
    by one uniformly at random in the square with no overlap (rejection on a cell grid), velocity
    components Gaussian with standard deviation ``speed`` [d/tau], total momentum zero, no spin.

    Returns
    -------
    DiscSystem, bulk grains first, then the wall grains.
    """
    if not 0.0 < packing_fraction <= 0.3:
        raise ValueError(f"dilute_gas needs 0 < packing_fraction <= 0.3, got {packing_fraction}")
    rng = np.random.default_rng(seed)
    mean_area = (
        math.pi
        / 4
        * (fraction_large * DIAMETER_LARGE**2 + (1 - fraction_large) * DIAMETER_SMALL**2)
    )
    # k wall discs per edge, spaced 1 + 1e-9 (touching, never overlapping): the square's side
    # is k spacing - 1; pick k so that the n - 4k bulk discs come closest to packing_fraction
    spacing = 1.0 + 1e-9

    def fraction_error(k: int) -> float:
        side = k * spacing - 1.0
        return abs((n - 4 * k) * mean_area / side**2 - packing_fraction)

    candidates = [k for k in range(2, n // 4) if n - 4 * k >= 1]
    if not candidates:
        raise ValueError(f"dilute_gas: n = {n} is too small to hold a wall and a bulk")
    per_edge = min(candidates, key=fraction_error)
    n_wall = 4 * per_edge
    n_bulk = n - n_wall
    side = per_edge * spacing - 1.0
    low, high = -0.5, side + 0.5
    step = spacing * np.arange(per_edge)
    wall = np.concatenate(
        [
            np.column_stack([low + step, np.full(per_edge, low)]),  # bottom, left to right
            np.column_stack([np.full(per_edge, high), low + step]),  # right, upwards
            np.column_stack([high - step, np.full(per_edge, high)]),  # top, right to left
            np.column_stack([np.full(per_edge, low), high - step]),  # left, downwards
        ]
    )
    radius_bulk = composition(n_bulk, fraction_large, rng)
    cell = DIAMETER_LARGE
    cells: dict[tuple[int, int], list[int]] = {}
    position_bulk = np.empty((n_bulk, 2))
    for i in range(n_bulk):
        for _ in range(100000):
            candidate = rng.uniform(radius_bulk[i], side - radius_bulk[i], size=2)
            cx, cy = int(candidate[0] // cell), int(candidate[1] // cell)
            clear = True
            for gx in range(cx - 1, cx + 2):
                for gy in range(cy - 1, cy + 2):
                    for j in cells.get((gx, gy), ()):
                        gap = candidate - position_bulk[j]
                        if gap @ gap < (radius_bulk[i] + radius_bulk[j]) ** 2:
                            clear = False
                            break
                    if not clear:
                        break
                if not clear:
                    break
            if clear:
                position_bulk[i] = candidate
                cells.setdefault((cx, cy), []).append(i)
                break
        else:
            raise ValueError("dilute_gas: no free place found (packing fraction too high?)")
    velocity_bulk = rng.normal(0.0, speed, size=(n_bulk, 2))
    velocity_bulk -= velocity_bulk.mean(axis=0)
    radius = np.concatenate([radius_bulk, np.full(n_wall, 0.5 * DIAMETER_LARGE)])
    return DiscSystem(
        position=np.concatenate([position_bulk, wall]),
        velocity=np.concatenate([velocity_bulk, np.zeros((n_wall, 2))]),
        omega=np.zeros(n),
        radius=radius,
        mass=disc_mass(radius),
        fixed=np.concatenate([np.zeros(n_bulk, bool), np.ones(n_wall, bool)]),
    )


def stir(system: DiscSystem, speed: float, seed: int = 0) -> DiscSystem:
    """A copy with Gaussian random velocities (std ``speed`` [d/tau]) and spins (std
    ``speed`` / r) added to the mobile grains: makes contacts open, close and slide during a
    comparison run instead of sitting still."""
    rng = np.random.default_rng(seed)
    stirred = system.copy()
    mobile = ~stirred.fixed
    stirred.velocity[mobile] += rng.normal(0.0, speed, size=(int(mobile.sum()), 2))
    stirred.omega[mobile] += rng.normal(0.0, speed, size=int(mobile.sum())) / stirred.radius[mobile]
    return stirred


def contact_statistics(system: DiscSystem) -> dict[str, float]:
    """Mean overlap [d], mean contacts per bulk grain, and fraction of bulk grains with fewer
    than 2 contacts (rattlers) — to check that a dense state is jammed. O(n) with a cell grid."""
    position, radius = system.position, system.radius
    cell = 2.0 * radius.max()
    keys = np.floor(position / cell).astype(np.int64)
    buckets: dict[tuple[int, int], list[int]] = {}
    for i, (kx, ky) in enumerate(keys):
        buckets.setdefault((int(kx), int(ky)), []).append(i)
    contacts = np.zeros(system.n, dtype=np.int64)
    overlaps = []
    for (kx, ky), members in buckets.items():
        for gx in range(kx - 1, kx + 2):
            for gy in range(ky - 1, ky + 2):
                for j in buckets.get((gx, gy), ()):
                    for i in members:
                        if j <= i:
                            continue
                        gap = position[i] - position[j]
                        overlap = radius[i] + radius[j] - math.sqrt(gap @ gap)
                        if overlap > 0:
                            contacts[i] += 1
                            contacts[j] += 1
                            if not (system.fixed[i] and system.fixed[j]):
                                overlaps.append(overlap)
    bulk = ~system.fixed
    return {
        "mean_overlap": float(np.mean(overlaps)) if overlaps else 0.0,
        "contacts_per_bulk_grain": float(contacts[bulk].mean()),
        "rattler_fraction": float(np.mean(contacts[bulk] < 2)),
        "fixed_fraction": float(np.mean(system.fixed)),
    }


def packing_system(path: str | Path) -> DiscSystem:
    """The disc system of a granet packing file (``granet simulate`` output): wall grains become
    fixed grains with zero velocity and spin (in the protocol they moved as rigid walls)."""
    from granet.io import load_packing

    with load_packing(path) as packing:
        fixed = packing["wall"].values.astype(bool)
        velocity = np.array(packing["velocity"].values, dtype=np.float64)
        omega = np.array(packing["omega"].values, dtype=np.float64)
        velocity[fixed] = 0.0
        omega[fixed] = 0.0
        return DiscSystem(
            position=np.array(packing["position"].values, dtype=np.float64),
            velocity=velocity,
            omega=omega,
            radius=np.array(packing["radius"].values, dtype=np.float64),
            mass=np.array(packing["mass"].values, dtype=np.float64),
            fixed=fixed,
        )
