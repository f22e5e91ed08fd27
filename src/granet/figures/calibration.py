"""results/figures/calibration.png: statements reproduced over the (P*, u) plane, the cost beside
it, and the trade between them (the Pareto front)."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import xarray as xr

from granet.study.calibration import choice

__all__ = ["plot"]


def plot(ds: xr.Dataset, path: str | Path) -> Path:
    """Three panels: the score over (P*, u), the CPU per packing over (P*, u), and score
    against CPU per packing with the Pareto front and the winner marked."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import matplotlib.ticker

    pressures = [float(p) for p in ds["pressure"].values]
    numbers = [float(u) for u in ds["quasi_static"].values]
    fig, axes = plt.subplots(1, 3, figsize=(15, 4.6), constrained_layout=True)
    panels = (
        (ds["score"].values, "statements reproduced (+ ½ partly)", "viridis", "{:g}"),
        (ds["cpu_per_packing"].values, "CPU per packing [s]", "magma_r", "{:.3g}"),
    )
    for ax, (values, title, cmap, fmt) in zip(axes[:2], panels, strict=True):
        image = ax.imshow(values, origin="lower", cmap=cmap, aspect="auto")
        middle = np.nanmean([np.nanmin(values), np.nanmax(values)])
        for i in range(len(pressures)):
            for j in range(len(numbers)):
                if np.isfinite(values[i, j]):
                    # dark text on the light half of the colour map
                    light = (values[i, j] > middle) == (cmap == "viridis")
                    ax.text(
                        j,
                        i,
                        fmt.format(values[i, j]),
                        ha="center",
                        va="center",
                        color="k" if light else "w",
                        fontsize=9,
                    )
        ax.set_xticks(range(len(numbers)), [f"{u:g}" for u in numbers])
        ax.set_yticks(range(len(pressures)), [f"{p:g}" for p in pressures])
        ax.set_xlabel("quasi-static number u = v √(k_n m) / (P d)")
        ax.set_ylabel("final pressure P* [m g / d]")
        ax.set_title(title)
        fig.colorbar(image, ax=ax, shrink=0.85)
    ax = axes[2]
    points = choice.ranking(ds)
    for point in points:
        ax.scatter(point.cpu, point.score, color="C0" if point.eligible else "0.7", zorder=2)
        ax.annotate(
            f"{point.pressure:g}/{point.quasi_static:g}",
            (point.cpu, point.score),
            fontsize=7,
            xytext=(3, 3),
            textcoords="offset points",
        )
    front = choice.pareto_front(ds)
    ax.plot([p.cpu for p in front], [p.score for p in front], color="C1", label="Pareto front")
    try:
        winner, _ = choice.choose(ds)
        ax.scatter(
            winner.cpu,
            winner.score,
            s=160,
            facecolors="none",
            edgecolors="C3",
            label=f"winner ({winner.label})",
            zorder=3,
        )
    except ValueError:
        pass
    costs = [p.cpu for p in points if np.isfinite(p.cpu) and p.cpu > 0]
    if costs and max(costs) > 10 * min(costs):
        ax.set_xscale("log")
        ax.xaxis.set_major_formatter(matplotlib.ticker.ScalarFormatter())
    ax.set_xlabel("CPU per packing [s]")
    ax.set_ylabel("statements reproduced (+ ½ partly)")
    ax.set_title("the trade: labels P*/u")
    ax.legend(fontsize=8)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.tmp.png")
    fig.savefig(tmp, dpi=110)
    plt.close(fig)
    tmp.replace(path)
    return path
