"""Synthetic metric datasets for the tests of gathering and figures (no DEM engine needed)."""

from __future__ import annotations

import copy
import math
from collections.abc import Iterable

import numpy as np
import xarray as xr

from granet.study.blocks import block_from_metrics, write_block
from granet.study.design import study_design

__all__ = ["small_config", "synthetic_metrics", "write_blocks"]


def synthetic_metrics(
    n: int,
    seed: int,
    thresholds: Iterable[float],
    packing_fraction: float = 0.84,
) -> xr.Dataset:
    """A metric dataset with the layout of ``granet.network.analyze_packing`` and plausible curves.

    Model curves (not physics, only shapes resembling the paper's figures, with seed noise): mean
    degree 3.6 e^{-1.2 f}; node fraction 0.95 for f <= 1, then 0.95 e^{-1.9 (f-1)}; largest
    cluster fraction a logistic step at f = 1; cluster sizes n(s) ∝ s^{-α(f)}; triangles
    ∝ e^{-4 f}. Used by tests of gathering and figures, which must not depend on the DEM engine.

    Parameters
    ----------
    n : number of bulk grains
    seed : seed of the noise
    thresholds : f/<F> values
    packing_fraction : the packing attribute to report

    Returns
    -------
    xr.Dataset with dims f, k (0..16), s (1..n), l_B (1..25), R (20 radii) and the attributes
    mean_force, n_bulk, packing_packing_fraction, packing_wall_pressure, packing_seed.
    """
    # packing-level values from the seed alone; noise along f a fixed function of (f, seed), so that
    # any split of the thresholds into batches gives the same values
    rng = np.random.default_rng([int(n), int(seed)])
    f = np.asarray(list(thresholds), dtype=np.float64)
    k = np.arange(17)
    s = np.arange(1, n + 1)
    l_b = np.arange(1, 26)
    radius = np.geomspace(1.0, math.sqrt(n), 20)
    noise = 1.0 + 0.02 * np.sin(37.0 * f + 1.3 * seed + 0.01 * n)
    mean_degree = 3.6 * np.exp(-1.2 * f) * noise
    degree = np.exp(-((k[None, :] - mean_degree[:, None]) ** 2) / 1.5)
    degree /= degree.sum(axis=1, keepdims=True)
    node_fraction = np.where(f <= 1, 0.95 - 0.1 * f, 0.85 * np.exp(-1.9 * (f - 1))) * noise
    largest = node_fraction / (1 + np.exp((f - 1.0) / 0.08))
    alpha = 1.9 + 0.6 * (f - 1.5) ** 2
    sizes = s[None, :].astype(np.float64) ** (-alpha[:, None]) * node_fraction[:, None] * 0.1
    sizes[:, 40:] = 0.0  # finite clusters stay small
    sizes[f < 0.2, 10:] = 0.0
    mean_cluster = 1 + 3 * np.exp(-((f - 1.2) ** 2) / 0.1) * noise
    geodesic = (1 + 0.5 * np.exp(-((f - 1.0) ** 2) / 0.05)) * np.exp(-0.3 * f) * noise
    triangles = np.round(0.05 * n * np.exp(-4 * f) * noise)
    triangles[f >= 1.5] = 0
    dimension = np.where(f <= 1.1, 1.8 + 0.05 * f, np.nan) * noise
    dims_f = ("f",)
    variables = {
        "mean_degree": (dims_f, mean_degree, "1"),
        "degree_distribution": (("f", "k"), degree, "1"),
        "geodesic_distance": (dims_f, geodesic * math.sqrt(n) / 2, "1"),
        "geodesic_distance_largest": (dims_f, geodesic * math.sqrt(n) / 2, "1"),
        "geodesic_distance_norm": (dims_f, geodesic, "1"),
        "diameter": (dims_f, 1.2 * geodesic * math.sqrt(2 * n), "1"),
        "diameter_largest": (dims_f, 1.2 * geodesic * math.sqrt(2 * n), "1"),
        "diameter_norm": (dims_f, 1.2 * geodesic, "1"),
        "node_fraction": (dims_f, node_fraction, "1"),
        "largest_cluster_fraction": (dims_f, largest, "1"),
        "cluster_count": (dims_f, np.round(1 + n * 0.1 * np.exp(-((f - 1.3) ** 2))), "1"),
        "cluster_size_distribution": (("f", "s"), sizes, "1"),
        "mean_cluster_size": (dims_f, mean_cluster, "1"),
        "mean_cluster_size_weighted": (dims_f, 1.5 * mean_cluster, "1"),
        "cluster_exponent": (dims_f, np.where(f >= 1, alpha, np.nan), "1"),
        "cluster_exponent_err": (dims_f, np.where(f >= 1, 0.05, np.nan), "1"),
        "triangles": (dims_f, triangles, "1"),
        "clustering": (dims_f, 0.1 * np.exp(-4 * f), "1"),
        "transitivity": (dims_f, 0.1 * np.exp(-4 * f), "1"),
        "mass_dimension": (dims_f, dimension, "1"),
        "mass_dimension_err": (dims_f, np.where(np.isfinite(dimension), 0.02, np.nan), "1"),
        "box_dimension": (dims_f, dimension * 0.98, "1"),
        "box_dimension_err": (dims_f, np.where(np.isfinite(dimension), 0.02, np.nan), "1"),
        "box_count": (
            ("f", "l_B"),
            n * node_fraction[:, None] * l_b[None, :].astype(float) ** -1.8,
            "1",
        ),
        "mass_profile": (("f", "R"), radius[None, :] ** 1.8 * node_fraction[:, None], "1"),
        "weak_degree_distribution": (("k",), np.exp(-((k - 2.6) ** 2) / 1.2), "1"),
        "strong_degree_distribution": (("k",), np.exp(-((k - 2.0) ** 2) / 1.0), "1"),
        "weak_fraction": ((), 0.6 + 0.01 * rng.standard_normal(), "1"),
        "strong_fraction": ((), 0.4 + 0.01 * rng.standard_normal(), "1"),
    }
    data = {}
    for name, (dims, values, units) in variables.items():
        values = np.asarray(values, dtype=np.float64)
        if name.endswith("_degree_distribution"):
            values = values / values.sum()
        data[name] = xr.DataArray(
            values, dims=dims, attrs={"units": units, "long_name": name, "allow_nan": 1}
        )
    ds = xr.Dataset(data, coords={"f": f, "k": k, "s": s, "l_B": l_b, "R": radius})
    ds.attrs = {
        "mean_force": 1.0 + 0.01 * rng.standard_normal(),
        "n_bulk": int(n),
        "source": f"synthetic-{n}-{seed}",
        "packing_packing_fraction": packing_fraction + 0.002 * rng.standard_normal(),
        "packing_wall_pressure": 10.0 + 0.1 * rng.standard_normal(),
        "packing_seed": int(seed),
        "fit_range_cluster_exponent": "1 <= s <= 40",
    }
    return ds


def small_config(**changes):
    """A config with three samples (two run), two sizes, three seeds and ten thresholds."""
    config = {
        "preset": "paper",
        "presets": {"paper": {}, "fast": {"time_step": 2e-4}},
        "dem": {"friction": 0.5},
        "samples": {"A": {}, "C": {"friction": 0.25}, "E": {"cell": "circle"}},
        "sizes": {"A": [40, 60], "E": [60]},
        "seeds": 3,
        "thresholds": {"ranges": [{"start": 0.0, "stop": 2.0, "step": 0.25}], "values": [1.1]},
        "workflow": {"seed_block": 2, "threshold_batch_width": 1.0},
    }
    config.update(changes)
    return config


def write_blocks(config, folder, width=None, seed_block=None):
    """Block files of synthetic metrics for every metric job of ``config``."""
    config = copy.deepcopy(config)
    if width is not None:
        config["workflow"]["threshold_batch_width"] = width
    if seed_block is not None:
        config["workflow"]["seed_block"] = seed_block
    design = study_design(config, check_parameters=False)
    folder.mkdir(parents=True, exist_ok=True)
    paths = []
    for sample, n, block, batch in design.metric_jobs():
        seeds = design.seed_blocks()[block]
        thresholds = np.array(design.batches()[batch]) / 1000
        metrics = [synthetic_metrics(n, seed, thresholds) for seed in seeds]
        path = folder / f"{sample}-{n}-{block}-{batch}.nc"
        write_block(block_from_metrics(metrics, seeds, sample, n), path)
        paths.append(path)
    return paths
