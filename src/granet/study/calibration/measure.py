"""What the protocol scan measures: per packing, per (setting, sample, N) point, per setting.

A point job (:func:`run_point`) simulates every seed of one (setting, sample, N), keeps the
packing, runs the study's full analysis over the study's thresholds (the metric block that the
fidelity claims need) and measures per packing:

- the trade study's headline quantities (:func:`granet.study.tradeoff.measure.headline_values`);
- the nodes/N slope −d ln(nodes/N)/d(f/<F>) read three ways: over the paper's 1 ≤ f ≤ 2 (the
  fidelity report's verdict row), over 1–3 and 1.5–3, and locally (:data:`LOCAL_SLOPE_CENTRES`,
  least squares over ±:data:`LOCAL_SLOPE_HALF_WIDTH`);
- where the strong network lives (:func:`wall_measures`): the share of nodes at f/<F> = 1, 2, 3
  within 2 d of a wall grain and within 4 d of a corner of the cell, beside the share of all
  grains there, and the share of the contacts above <F> within 2 d of a wall;
- the interior-only reading of the slope, the geometry variant of docs/calibration.md: nodes /
  grains among the grains farther than :data:`INTERIOR_DISTANCE` from every wall grain.

A setting's claims (:func:`setting_claims`) gather its blocks into a study dataset and evaluate
every claim of :mod:`granet.study.fidelity` with the report's own rule.
"""

from __future__ import annotations

import math
import time
from collections.abc import Callable, Sequence
from pathlib import Path

import numpy as np
import xarray as xr

from granet.dem import SimulationError, SimulationParameters
from granet.dem.protocol import simulate_packing
from granet.io import open_checked, reduced_unit_attrs, write_netcdf_atomic, write_packing
from granet.network import analyze_packing
from granet.network.graph import BulkContacts, bulk_contacts
from granet.study import fidelity, sweep
from granet.study.blocks import block_from_metrics, write_block
from granet.study.dataset import gather as gather_blocks
from granet.study.fidelity import (
    LOCAL_SLOPE_CENTRES,
    LOCAL_SLOPE_HALF_WIDTH,
    SLOPE_RANGES,
    local_semilog_slopes,
    semilog_slope,
)
from granet.study.tradeoff.measure import QUANTITIES as HEADLINE_QUANTITIES
from granet.study.tradeoff.measure import headline_values

__all__ = [
    "CLAIMS_KIND",
    "INTERIOR_DISTANCE",
    "LOCAL_SLOPE_CENTRES",
    "POINT_KIND",
    "POINT_VARIABLES",
    "SLOPE_RANGES",
    "VERDICT_CODES",
    "load_claims",
    "load_point",
    "run_point",
    "setting_claims",
    "wall_measures",
    "write_claims",
    "write_point",
]

POINT_KIND = "granet-calibration-point"
CLAIMS_KIND = "granet-calibration-claims"

#: thresholds at which the strong network's place in the cell is measured
WALL_THRESHOLDS = (1.0, 2.0, 3.0)
#: "near a wall": centre within this distance of a wall grain's centre [d]
NEAR_WALL = 2.0
#: "near a corner": centre within this distance of a corner of the cell [d]
NEAR_CORNER = 4.0
#: interior-only counting: grains farther than this from every wall grain [d]
INTERIOR_DISTANCE = 4.0

#: verdicts as stored (fidelity's words -> int8)
VERDICT_CODES = {
    fidelity.REPRODUCED: 2,
    fidelity.PARTLY: 1,
    fidelity.NOT_REPRODUCED: 0,
    fidelity.NOT_AVAILABLE: -1,
}


def _tag(f: float) -> str:
    return f"{f:g}".replace(".", "_")


SLOPE_VARIABLES = {
    f"node_fraction_slope_{key}": (
        f"-d ln(nodes/N) / d(f/<F>) over {low:g} <= f/<F> <= {high:g} (least squares)",
        "1",
    )
    for key, (low, high) in SLOPE_RANGES.items()
}
WALL_VARIABLES = {
    **{
        f"node_near_wall_f{_tag(f)}": (
            f"share of the nodes at f/<F> = {f:g} within {NEAR_WALL:g} d of a wall grain",
            "1",
        )
        for f in WALL_THRESHOLDS
    },
    **{
        f"node_near_corner_f{_tag(f)}": (
            f"share of the nodes at f/<F> = {f:g} within {NEAR_CORNER:g} d of a corner",
            "1",
        )
        for f in WALL_THRESHOLDS
    },
    "grain_near_wall": (f"share of the bulk grains within {NEAR_WALL:g} d of a wall grain", "1"),
    "grain_near_corner": (f"share of the bulk grains within {NEAR_CORNER:g} d of a corner", "1"),
    "strong_contact_near_wall": (
        f"share of the contacts with F > <F> whose midpoint is within {NEAR_WALL:g} d of a wall",
        "1",
    ),
    "interior_node_fraction_slope_1_2": (
        f"nodes/N slope over 1 <= f/<F> <= 2 counting only grains farther than "
        f"{INTERIOR_DISTANCE:g} d from every wall grain",
        "1",
    ),
    "interior_node_fraction_slope_1_3": (
        "the same over 1 <= f/<F> <= 3 (interior grains only)",
        "1",
    ),
}
PACKING_VARIABLES = {
    "mean_overlap": ("mean overlap of the contacts", "d"),
    "wall_pressure": ("final mean wall pressure", "m g / d"),
    "wall_speed": ("wall speed of the final compression", "d / tau"),
}
#: every per-seed variable of a point file -> (long name, units)
POINT_VARIABLES: dict[str, tuple[str, str]] = {
    **{name: (long_name, units) for name, (long_name, units, _) in HEADLINE_QUANTITIES.items()},
    **SLOPE_VARIABLES,
    **WALL_VARIABLES,
    **PACKING_VARIABLES,
    **sweep.COSTS,
    **sweep.STATUS,
}


def _distance_to(points: np.ndarray, targets: np.ndarray) -> np.ndarray:
    """Distance of each point to its nearest target (brute force: the targets are few)."""
    if targets.size == 0:
        return np.full(points.shape[0], np.inf)
    nearest = np.full(points.shape[0], np.inf)
    for start in range(0, targets.shape[0], 256):
        chunk = targets[start : start + 256]
        delta = points[:, None, :] - chunk[None, :, :]
        nearest = np.minimum(nearest, np.sqrt((delta**2).sum(axis=2)).min(axis=1))
    return nearest


def _nodes(contacts: BulkContacts, f: float) -> np.ndarray:
    keep = contacts.edge_mask(f)
    mask = np.zeros(contacts.n_bulk, dtype=bool)
    mask[contacts.first[keep]] = True
    mask[contacts.second[keep]] = True
    return mask


def wall_measures(
    packing: xr.Dataset, thresholds: Sequence[float] | np.ndarray
) -> dict[str, float]:
    """Where the strong network lives in the cell, and the interior-only slope (module
    docstring). Corners are those of the bounding box of the bulk grains' centres: NaN for a
    circular cell (``cell: circle``), every wall quantity NaN for a periodic box."""
    contacts = bulk_contacts(packing)
    out = dict.fromkeys(WALL_VARIABLES, math.nan)
    walls = contacts.wall_position
    if contacts.box is not None or walls.shape[0] == 0:
        return out
    wall_distance = _distance_to(contacts.position, walls)
    near_wall = wall_distance <= NEAR_WALL
    square = str(packing.attrs.get("cell", "square")) == "square"
    near_corner = np.zeros(contacts.n_bulk, dtype=bool)
    if square:
        # the wall rows reach past the final cell, so its corners are those of the bulk's
        # bounding box (within a grain radius of the inner corners)
        (xlo, ylo), (xhi, yhi) = contacts.position.min(axis=0), contacts.position.max(axis=0)
        corners = np.array([[xlo, ylo], [xlo, yhi], [xhi, ylo], [xhi, yhi]])
        near_corner = _distance_to(contacts.position, corners) <= NEAR_CORNER
    out["grain_near_wall"] = float(near_wall.mean())
    out["grain_near_corner"] = float(near_corner.mean()) if square else math.nan
    for f in WALL_THRESHOLDS:
        nodes = _nodes(contacts, f)
        if nodes.any():
            out[f"node_near_wall_f{_tag(f)}"] = float(near_wall[nodes].mean())
            if square:
                out[f"node_near_corner_f{_tag(f)}"] = float(near_corner[nodes].mean())
    strong = contacts.normal_force > contacts.mean_force
    if strong.any():
        middle = 0.5 * (contacts.position[contacts.first] + contacts.position[contacts.second])
        out["strong_contact_near_wall"] = float(
            (_distance_to(middle[strong], walls) <= NEAR_WALL).mean()
        )
    interior = wall_distance > INTERIOR_DISTANCE
    if interior.any():
        grid = np.asarray(thresholds, dtype=np.float64)
        share = np.array([_nodes(contacts, x)[interior].mean() for x in grid])
        for key in ("1_2", "1_3"):
            low, high = SLOPE_RANGES[key]
            out[f"interior_node_fraction_slope_{key}"] = semilog_slope(grid, share, low, high)
    return out


def slope_measures(metrics: xr.Dataset) -> tuple[dict[str, float], np.ndarray]:
    """The nodes/N slope over :data:`SLOPE_RANGES` and its local slope at
    :data:`LOCAL_SLOPE_CENTRES` of one packing's metrics."""
    f = np.asarray(metrics["f"].values, dtype=np.float64)
    order = np.argsort(f)
    f = f[order]
    nodes = np.asarray(metrics["node_fraction"].values, dtype=np.float64)[order]
    ranges = {
        f"node_fraction_slope_{key}": semilog_slope(f, nodes, low, high)
        for key, (low, high) in SLOPE_RANGES.items()
    }
    return ranges, local_semilog_slopes(f, nodes)


def run_point(
    params: SimulationParameters,
    sample: str,
    n: int,
    seeds: Sequence[int],
    thresholds: Sequence[float],
    packing_path: Callable[[int], str | Path],
    setting: str = "",
    log: Callable[[str], None] | None = None,
) -> tuple[xr.Dataset | None, xr.Dataset]:
    """Simulate, keep and measure every seed of one (setting, sample, N).

    Parameters
    ----------
    params, sample, n : the setting's parameters on ``sample``, and N
    seeds : the simulation seeds
    thresholds : the study's threshold grid (f/<F>)
    packing_path : seed -> where its packing file is written
    setting : the setting's name (attributes, log lines)
    log : receives one line per seed

    Returns
    -------
    (metric block of the jammed seeds, or None if none jammed; the point dataset along seed with
    every variable of :data:`POINT_VARIABLES` and ``local_slope(seed, f_local)``). A protocol
    that stops with ``SimulationError`` is recorded with ``jammed`` = 0 and NaN quantities.
    """
    values = np.asarray(thresholds, dtype=np.float64)
    records, local_slopes, metrics, jammed_seeds = [], [], [], []
    for seed in seeds:
        cpu_start, wall_start = time.process_time(), time.perf_counter()
        try:
            packing = simulate_packing(params, int(n), int(seed))
        except SimulationError as exc:
            record = dict.fromkeys(POINT_VARIABLES, math.nan)
            record.update(
                wall_seconds=time.perf_counter() - wall_start,
                cpu_seconds=time.process_time() - cpu_start,
                jammed=0.0,
            )
            records.append(record)
            local_slopes.append(np.full(len(LOCAL_SLOPE_CENTRES), math.nan))
            if log is not None:
                log(f"{setting} {sample} N={n} seed={seed}: no jammed packing: {exc}")
            continue
        write_packing(packing, packing_path(int(seed)))
        analysis = analyze_packing(packing, values)
        ranges, local = slope_measures(analysis)
        record = {
            **headline_values(analysis),
            **ranges,
            **wall_measures(packing, values),
            "mean_overlap": float(packing.attrs["mean_overlap"]),
            "wall_pressure": float(packing.attrs["wall_pressure"]),
            "wall_speed": float(params.wall_speed),
            "wall_seconds": float(packing.attrs["wall_seconds"]),
            "cpu_seconds": float(packing.attrs.get("cpu_seconds", time.process_time() - cpu_start)),
            "steps": float(packing.attrs["steps"]),
            "jammed": 1.0,
        }
        records.append(record)
        local_slopes.append(local)
        metrics.append(analysis)
        jammed_seeds.append(int(seed))
        if log is not None:
            log(
                f"{setting} {sample} N={n} seed={seed}: steps={record['steps']:.0f}, "
                f"cpu={record['cpu_seconds']:.1f} s, slope(1-2)="
                f"{record['node_fraction_slope_1_2']:.3f}"
            )
    point = sweep.point_dataset(records, seeds, setting, n, POINT_VARIABLES, POINT_KIND, sample)
    point["local_slope"] = (
        ("seed", "f_local"),
        np.array(local_slopes),
        {
            "long_name": "local nodes/N slope: least squares of -ln(nodes/N) over "
            f"f/<F> = centre ± {LOCAL_SLOPE_HALF_WIDTH:g}",
            "units": "1",
            "allow_nan": 1,
        },
    )
    point = point.assign_coords(f_local=np.array(LOCAL_SLOPE_CENTRES))
    point["f_local"].attrs = {
        "long_name": "centre f/<F> of the local slope",
        **reduced_unit_attrs("<F>"),
    }
    point.attrs.update(pressure=float(params.target_pressure), time_step=float(params.time_step))
    block = block_from_metrics(metrics, jammed_seeds, sample, n) if metrics else None
    return block, point


def write_point(
    point: xr.Dataset, block: xr.Dataset | None, path: str | Path, block_path: str | Path
) -> None:
    """Write a point file and its metric block (a block without variables when no seed jammed:
    :func:`setting_claims` leaves such a point out)."""
    if block is None:
        write_netcdf_atomic(xr.Dataset(attrs={"no_jammed_seed": 1}), block_path)
    else:
        write_block(block, block_path)
    sweep.write_point(point, path, POINT_KIND)


def load_point(path: str | Path) -> xr.Dataset:
    """A point file of :func:`write_point`."""
    return sweep.load_point(path, POINT_KIND)


def setting_claims(
    point_paths: Sequence[str | Path], block_paths: Sequence[str | Path], setting: str
) -> xr.Dataset:
    """Every fidelity claim of a setting, evaluated on the study dataset of its blocks (the
    blocks of points with at least one jammed seed).

    Returns a dataset along ``claim`` (the claim keys, in :data:`granet.study.fidelity.CLAIMS`
    order) and ``case``: ``overall`` (:data:`VERDICT_CODES`), and per case the first variant's
    ``value``, ``error`` (one σ) and ``verdict``; the attribute ``score`` = reproduced + ½ partly
    and ``available`` = the claims not "not available".
    """
    usable = [
        block
        for point, block in zip(point_paths, block_paths, strict=True)
        if np.nansum(load_point(point)["jammed"].values) > 0
    ]
    keys = [claim.key for claim in fidelity.CLAIMS]
    rows = fidelity.evaluate(gather_blocks(usable)) if usable else []
    cases = sorted({e.case for row in rows for e in row.estimates})
    value = np.full((len(keys), len(cases)), np.nan)
    error = np.full_like(value, np.nan)
    verdict = np.full(value.shape, VERDICT_CODES[fidelity.NOT_AVAILABLE], dtype=np.int8)
    overall = np.full(len(keys), VERDICT_CODES[fidelity.NOT_AVAILABLE], dtype=np.int8)
    for i, row in enumerate(rows):
        overall[i] = VERDICT_CODES[row.overall]
        first = row.estimates[0].variant if row.estimates else None
        for estimate, word in zip(row.estimates, row.verdicts, strict=True):
            if estimate.variant != first:
                continue
            j = cases.index(estimate.case)
            value[i, j], error[i, j] = estimate.value, estimate.error
            verdict[i, j] = VERDICT_CODES[word]
    codes = "; ".join(f"{code} {word}" for word, code in VERDICT_CODES.items())
    ds = xr.Dataset(
        {
            "overall": ("claim", overall, {"long_name": "verdict of the claim", "codes": codes}),
            "value": (
                ("claim", "case"),
                value,
                {"long_name": "value (first variant)", "allow_nan": 1},
            ),
            "error": (("claim", "case"), error, {"long_name": "one sigma", "allow_nan": 1}),
            "verdict": (
                ("claim", "case"),
                verdict,
                {"long_name": "verdict of the case", "codes": codes},
            ),
        },
        coords={"claim": np.array(keys, dtype=str), "case": np.array(cases, dtype=str)},
    )
    ds.attrs.update(setting=setting, **score(overall))
    return ds


def score(overall: np.ndarray) -> dict[str, float]:
    """score = reproduced + ½ partly, and the number of claims available (docs/calibration.md)."""
    overall = np.asarray(overall)
    return {
        "score": float((overall == 2).sum() + 0.5 * (overall == 1).sum()),
        "available": int((overall >= 0).sum()),
    }


def write_claims(ds: xr.Dataset, path: str | Path) -> Path:
    """Write a setting's claims atomically."""
    ds = ds.copy()
    ds.attrs["granet_kind"] = CLAIMS_KIND
    return write_netcdf_atomic(ds, path)


def load_claims(path: str | Path) -> xr.Dataset:
    """A claims file of :func:`write_claims`."""
    return open_checked(path, CLAIMS_KIND)
