"""Choosing the presets: per knob the fastest value within seed error, and the ``fast`` preset.

The ``fast`` preset is the fastest *combination* setting whose headline results all stay within
seed error of the reference at every size (:func:`choose_fast`); :func:`knob_candidates` gives,
per knob, the fastest single value within seed error (the material from which combinations are
built, see results/tradeoff.md).
"""

from __future__ import annotations

from typing import Any

import numpy as np
import xarray as xr
import yaml

from granet.study.tradeoff.grid import REFERENCE

__all__ = ["choose_fast", "knob_candidates", "speedup"]


def speedup(ds: xr.Dataset, name: str, cost: str = "cpu_seconds") -> float:
    """The speed-up of setting ``name`` over its reference in ``cost`` (wall_seconds,
    cpu_seconds or steps): Σ_N total[reference] / Σ_N total over the sizes it is run at."""
    i = list(ds["setting"].values).index(name)
    ref = list(ds["setting"].values).index(str(ds["reference"].values[i]))
    run = ds["run"].values[i].astype(bool)
    total = ds[f"{cost}_total"].values
    return float(np.sum(total[ref][run]) / np.sum(total[i][run]))


def knob_candidates(ds: xr.Dataset, cost: str = "steps") -> dict[str, dict[str, Any]]:
    """Per varied knob, the fastest single setting within seed error at every N it is run at.

    Returns
    -------
    knob -> {"setting", "value", "speedup"} (only knobs with a candidate faster than the
    reference, i.e. speed-up > 1).
    """
    out: dict[str, dict[str, Any]] = {}
    for i, name in enumerate(ds["setting"].values):
        if ds["kind"].values[i] != "single":
            continue
        run = ds["run"].values[i].astype(bool)
        if not np.all(ds["within_error"].values[i][run] == 1):
            continue
        gain = speedup(ds, str(name), cost)
        knob = str(ds["knob"].values[i])
        if gain > 1.0 and gain > out.get(knob, {}).get("speedup", 1.0):
            out[knob] = {"setting": str(name), "value": float(ds["value"].values[i]),
                         "speedup": gain}  # fmt: skip
    return out


def choose_fast(ds: xr.Dataset, cost: str = "steps") -> dict[str, Any] | None:
    """The ``fast`` preset: the cheapest setting within seed error of ``paper`` at every size.

    Candidates are the settings of kind ``combination`` or ``single`` whose reference is
    ``paper`` and that are run at every size of the dataset, each verified as a whole (a
    combination is run, not inferred from its single-knob parts). The cost ranks them by
    Σ_N cost[paper] / Σ_N cost[setting]; steps by default, because on a shared machine the
    CPU and wall times of jobs run at different moments carry the load of the moment, while the
    cost of a step is the same for every setting that keeps the contact law and the skin.

    Returns
    -------
    {"setting", "overrides" (dict), "speedup" (by ``cost``), "speedup_steps", "speedup_cpu",
    "speedup_wall"} or None when no setting qualifies.
    """
    best = None
    for i, name in enumerate(ds["setting"].values):
        if ds["kind"].values[i] not in ("single", "combination"):
            continue
        if ds["reference"].values[i] != REFERENCE:
            continue
        if not np.all(ds["run"].values[i] == 1) or not np.all(ds["within_error"].values[i] == 1):
            continue
        gain = speedup(ds, str(name), cost)
        if gain > 1.0 and (best is None or gain > best["speedup"]):
            best = {
                "setting": str(name),
                "overrides": yaml.safe_load(str(ds["overrides"].values[i])),
                "speedup": gain,
                "speedup_steps": speedup(ds, str(name), "steps"),
                "speedup_cpu": speedup(ds, str(name), "cpu_seconds"),
                "speedup_wall": speedup(ds, str(name), "wall_seconds"),
            }
    return best
