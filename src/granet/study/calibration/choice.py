"""The rule of docs/calibration.md, applied to results/calibration.nc.

- :func:`ranking`: the grid's points, eligible ones (every seed jammed) first, by score
  (reproduced + ½ partly) descending, then CPU per packing ascending;
- :func:`choose`: the winner and the runner-up;
- :func:`convergence`: the winner against the next slower grid point on the trade study's headline
  quantities (|Δ| ≤ 2 σ_Δ for each), and :func:`default_point`, the rule's default;
- :func:`pareto_front` and :func:`cheapest_within`: the trade between statements reproduced
  and CPU per packing;
- :func:`time_step_rows`: the paired check of one point at another time step.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import xarray as xr

from granet.study.tradeoff.measure import HEADLINES

__all__ = [
    "Point",
    "cheapest_within",
    "choose",
    "convergence",
    "default_point",
    "pareto_front",
    "ranking",
    "slower_point",
    "time_step_rows",
]


@dataclass(frozen=True)
class Point:
    """One grid point as the rule sees it."""

    pressure: float
    quasi_static: float
    score: float
    available: int
    cpu: float
    eligible: bool

    @property
    def label(self) -> str:
        return f"P* = {self.pressure:g}, u = {self.quasi_static:g}"


def ranking(ds: xr.Dataset) -> list[Point]:
    """Every grid point in the rule's order (module docstring)."""
    points = []
    for pressure in ds["pressure"].values:
        for number in ds["quasi_static"].values:
            at = {"pressure": pressure, "quasi_static": number}
            jammed = ds["jammed"].sel(at).values
            points.append(
                Point(
                    float(pressure),
                    float(number),
                    float(ds["score"].sel(at)),
                    int(ds["claims_available"].sel(at)),
                    float(ds["cpu_per_packing"].sel(at)),
                    bool(np.all(jammed == 1)),
                )
            )
    return sorted(points, key=lambda p: (not p.eligible, -p.score, p.cpu))


def choose(ds: xr.Dataset) -> tuple[Point, Point | None]:
    """(winner, runner-up) by the rule; ValueError when no point is eligible."""
    order = [p for p in ranking(ds) if p.eligible]
    if not order:
        raise ValueError("calibration: no grid point jammed every seed")
    return order[0], (order[1] if len(order) > 1 else None)


def _seed_stats(values: np.ndarray) -> tuple[float, float]:
    values = values[np.isfinite(values)]
    if values.size < 2:
        return math.nan, math.nan
    return float(values.mean()), float(values.std(ddof=1) / math.sqrt(values.size))


def slower_point(ds: xr.Dataset, quasi_static: float) -> float | None:
    """The next smaller u of the grid (u/2 on the grid 0.005, 0.01, 0.02; 0.02 for 0.05), or
    None at the grid's smallest u."""
    smaller = [float(u) for u in ds["quasi_static"].values if float(u) < quasi_static]
    return max(smaller) if smaller else None


def convergence(ds: xr.Dataset, pressure: float, quasi_static: float) -> list[dict] | None:
    """The point (P*, u) against the next slower point (P*, u') of the grid
    (:func:`slower_point`) on every headline quantity, per scan case: rows of quantity, case,
    both seed means, Δ, σ_Δ and ``converged`` (|Δ| ≤ 2 σ_Δ). None at the smallest u."""
    slower_u = slower_point(ds, quasi_static)
    if slower_u is None:
        return None
    rows = []
    for case in ds["case"].values:
        for name in HEADLINES:
            here = ds[name].sel(pressure=pressure, quasi_static=quasi_static, case=case).values
            slower = ds[name].sel(pressure=pressure, quasi_static=slower_u, case=case).values
            (a, sa), (b, sb) = _seed_stats(here), _seed_stats(slower)
            delta, sigma = b - a, math.hypot(sa, sb)
            rows.append(
                {
                    "quantity": name,
                    "case": str(case),
                    "here": a,
                    "slower": b,
                    "slower_u": slower_u,
                    "delta": delta,
                    "sigma": sigma,
                    "converged": bool(abs(delta) <= 2 * sigma) if math.isfinite(delta) else False,
                }
            )
    return rows


def default_point(ds: xr.Dataset) -> tuple[float, float, str]:
    """The rule's default (P*, u) and a sentence on how the convergence check decided it."""
    winner, _ = choose(ds)
    rows = convergence(ds, winner.pressure, winner.quasi_static)
    if rows is None:
        return (
            winner.pressure,
            winner.quasi_static,
            (
                "the winner is at the grid's smallest u: no slower point was run, the convergence "
                "check is not made"
            ),
        )
    slower_u = rows[0]["slower_u"]
    moved = sorted({r["quantity"] for r in rows if not r["converged"]})
    if not moved:
        return (
            winner.pressure,
            winner.quasi_static,
            (
                f"slowing the walls (u = {winner.quasi_static:g} → {slower_u:g}) moves no headline "
                "quantity beyond 2 σ"
            ),
        )
    return (
        winner.pressure,
        slower_u,
        (
            f"slowing the walls (u = {winner.quasi_static:g} → {slower_u:g}) moves "
            f"{', '.join(moved)} beyond 2 σ: the default is the winner's pressure "
            f"at u = {slower_u:g}"
        ),
    )


def pareto_front(ds: xr.Dataset) -> list[Point]:
    """The eligible points no other eligible point beats on both score and CPU per packing
    (at least as many statements for no more CPU, one of them strictly), cheapest first."""
    eligible = [p for p in ranking(ds) if p.eligible]
    front = [
        p
        for p in eligible
        if not any(
            q.score >= p.score and q.cpu <= p.cpu and (q.score > p.score or q.cpu < p.cpu)
            for q in eligible
        )
    ]
    return sorted(front, key=lambda p: p.cpu)


def cheapest_within(ds: xr.Dataset, statements: float = 1.0) -> Point:
    """The cheapest eligible point whose score is within ``statements`` of the best."""
    eligible = [p for p in ranking(ds) if p.eligible]
    best = max(p.score for p in eligible)
    return min((p for p in eligible if p.score >= best - statements), key=lambda p: p.cpu)


def time_step_rows(ds: xr.Dataset) -> list[dict] | None:
    """The time-step check against its grid point, paired by seed (the same initial placements):
    per headline quantity and case, the bias (mean of the paired differences), its 95 % interval
    (Student's t) and the bias in units of the grid point's seed SD. None without a check."""
    name = ds.attrs.get("time_step_check", "")
    if not name:
        return None
    pressure, number = _grid_point_of(name)
    t95 = {4: 2.776, 5: 2.571, 8: 2.306, 9: 2.262, 19: 2.093}
    rows = []
    for case in ds["case"].values:
        for quantity in HEADLINES:
            grid = ds[quantity].sel(pressure=pressure, quasi_static=number, case=case).values
            check = ds[f"{quantity}_time_step_check"].sel(case=case).values
            diff = check - grid
            keep = np.isfinite(diff)
            if keep.sum() < 3:
                continue
            d = diff[keep]
            half = t95.get(d.size - 1, 2.0) * d.std(ddof=1) / math.sqrt(d.size)
            spread = float(np.nanstd(grid, ddof=1))
            rows.append(
                {
                    "quantity": quantity,
                    "case": str(case),
                    "grid": float(np.nanmean(grid)),
                    "check": float(np.nanmean(check)),
                    "bias": float(d.mean()),
                    "low": float(d.mean() - half),
                    "high": float(d.mean() + half),
                    "bias_sd": float(d.mean()) / spread if spread > 0 else math.nan,
                }
            )
    return rows


def _grid_point_of(name: str) -> tuple[float, float]:
    """(P*, u) of a setting name ``P<p>_u<u>[_dt<dt>]``."""
    parts = name.split("_")
    return float(parts[0][1:]), float(parts[1][1:])
