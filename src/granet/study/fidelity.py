"""The fidelity report: every quantitative statement of Arévalo, Zuriguel & Maza (2007) against the
study dataset, one row each, every number computed from the dataset.

Each :class:`Claim` quotes the paper's words and section, names the paper's value as a range
(how its words are read is stated in ``reading``) and computes our value with its uncertainty
from the dataset: the seed mean ± SEM, or, for the location of a peak or a crossing, the spread
of that location over bootstrap resamples of the seeds. The paper's numbers, their words and
the half-widths of their reading have one home, :mod:`granet.study.paper`: every range below is
built from it. One verdict rule serves every claim:

- **reproduced**: the interval value ± 2 σ meets the paper's range; for a one-sided statement (a
  sign or a bound) the whole interval lies on the paper's side;
- **partly**: it misses the range by at most the range's own width; a one-sided statement whose
  interval straddles the bound; or, for a claim made of several cases, some cases hold and some
  do not;
- **not reproduced**: otherwise.

A claim computed with several estimators (the ``variants``) reports each; the first variant is the
paper's method as we read it, the verdict of each variant is given, none is chosen after the fact.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np
import xarray as xr

from granet.study import paper
from granet.study.statistics import crossing_threshold

__all__ = [
    "LOCAL_SLOPE_CENTRES",
    "SLOPE_RANGES",
    "Claim",
    "Row",
    "CLAIMS",
    "evaluate",
    "local_semilog_slopes",
    "verdict",
]

#: bootstrap resamples of the seeds for locations of peaks and crossings
BOOTSTRAP_RESAMPLES = 400
#: fixed so that the report is reproducible
BOOTSTRAP_SEED = 20070524
#: a point of a curve over f is used only where at least this many seeds give a value
MIN_SEEDS = 15

REPRODUCED, PARTLY, NOT_REPRODUCED, NOT_AVAILABLE = (
    "reproduced",
    "partly",
    "not reproduced",
    "not available",
)


@dataclass(frozen=True)
class Estimate:
    """One computed value: ``value`` ± ``error`` (one σ), for one case (sample, N) and variant."""

    value: float
    error: float
    case: str
    variant: str

    def interval(self) -> tuple[float, float]:
        return self.value - 2.0 * self.error, self.value + 2.0 * self.error


@dataclass(frozen=True)
class Claim:
    """A quantitative statement of the paper and how to compute it from the dataset.

    ``compute(ds)`` returns a list of :class:`Estimate` (one per case and variant); the paper's
    value is the closed range ``paper_range`` (its words read as stated in ``reading``).
    """

    key: str
    section: str
    words: str
    paper_range: tuple[float, float]
    reading: str
    compute: Callable[[xr.Dataset], list[Estimate]]
    unit: str = ""


@dataclass
class Row:
    claim: Claim
    estimates: list[Estimate] = field(default_factory=list)
    verdicts: list[str] = field(default_factory=list)
    overall: str = NOT_AVAILABLE


def verdict(estimate: Estimate, paper_range: tuple[float, float]) -> str:
    """The verdict rule of the module docstring for one estimate."""
    if not np.isfinite(estimate.value):
        return NOT_AVAILABLE
    low, high = estimate.interval() if np.isfinite(estimate.error) else (estimate.value,) * 2
    paper_low, paper_high = paper_range
    if math.isinf(paper_low) or math.isinf(paper_high):
        # a one-sided statement (a sign, a bound) holds only where the whole interval is on its
        # side; an interval across the bound cannot tell
        if low >= paper_low and high <= paper_high:
            return REPRODUCED
        return PARTLY if high >= paper_low and low <= paper_high else NOT_REPRODUCED
    if high >= paper_low and low <= paper_high:
        return REPRODUCED
    gap = paper_low - high if high < paper_low else low - paper_high
    return PARTLY if gap <= paper_high - paper_low else NOT_REPRODUCED


def _overall(verdicts: Sequence[str]) -> str:
    """A claim holds when its first variant holds in every case; partly when some hold."""
    usable = [v for v in verdicts if v != NOT_AVAILABLE]
    if not usable:
        return NOT_AVAILABLE
    if all(v == REPRODUCED for v in usable):
        return REPRODUCED
    if all(v == NOT_REPRODUCED for v in usable):
        return NOT_REPRODUCED
    return PARTLY


# ---------------------------------------------------------------------------------------------
# helpers over the dataset


#: ``sizes`` of a claim read at the largest N the dataset runs: the paper's figures of these
#: statements are of its largest system (N = 2048 in the study; 1024 in the protocol scan,
#: docs/calibration.md)
LARGEST = "largest"


def _cases(ds: xr.Dataset, samples=None, sizes=None) -> list[tuple[str, int]]:
    """The (sample, N) combinations that the study ran, restricted to ``samples`` / ``sizes``
    (a list of N, or :data:`LARGEST`)."""
    if sizes == LARGEST:
        run = ds["run"].values == 1
        sizes = [int(ds["N"].values[np.flatnonzero(run.any(axis=0))].max())] if run.any() else []
    found = []
    for sample in ds["sample"].values:
        for n in ds["N"].values:
            if samples is not None and str(sample) not in samples:
                continue
            if sizes is not None and int(n) not in sizes:
                continue
            if int(ds["run"].sel(sample=sample, N=n)) == 1:
                found.append((str(sample), int(n)))
    return found


def _label(sample: str, n: int) -> str:
    return f"{sample}/{n}"


def _per_seed(ds: xr.Dataset, name: str, sample: str, n: int) -> xr.DataArray:
    """The per-seed variable of one case, seeds without a value dropped."""
    values = ds[name].sel(sample=sample, N=n)
    other = [d for d in values.dims if d != "seed"]
    keep = values.notnull().any(dim=other) if other else values.notnull()
    return values.isel(seed=np.flatnonzero(keep.values))


def _mean_sem(values: np.ndarray) -> tuple[float, float]:
    values = np.asarray(values, dtype=np.float64)
    values = values[np.isfinite(values)]
    if values.size == 0:
        return math.nan, math.nan
    if values.size == 1:
        return float(values[0]), math.nan
    return float(values.mean()), float(values.std(ddof=1) / math.sqrt(values.size))


def _at(ds_var: xr.DataArray, f: float) -> xr.DataArray:
    return ds_var.sel(f=f, method="nearest", tolerance=1e-6)


def _bootstrap_location(curves: np.ndarray, f: np.ndarray, locate) -> tuple[float, float]:
    """Location (``locate(f, mean curve)``) of the seed-mean curve and its bootstrap σ.

    ``curves`` is (seeds, f); NaN entries are left out of each mean; points with fewer than
    :data:`MIN_SEEDS` values are dropped from the curve.
    """
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    counts = np.isfinite(curves).sum(axis=0)
    usable = counts >= min(MIN_SEEDS, curves.shape[0])
    if usable.sum() < 2:
        return math.nan, math.nan
    curves = curves[:, usable]
    f = f[usable]
    value = locate(f, np.nanmean(curves, axis=0))
    located = []
    for _ in range(BOOTSTRAP_RESAMPLES):
        pick = rng.integers(0, curves.shape[0], curves.shape[0])
        with np.errstate(all="ignore"):
            located.append(locate(f, np.nanmean(curves[pick], axis=0)))
    draws = np.asarray(located)
    draws = draws[np.isfinite(draws)]
    error = float(draws.std(ddof=1)) if draws.size > 1 else math.nan
    return float(value), error


def _argmax(f, y):
    return float(f[int(np.nanargmax(y))]) if np.any(np.isfinite(y)) else math.nan


def _argmin(f, y):
    return float(f[int(np.nanargmin(y))]) if np.any(np.isfinite(y)) else math.nan


def semilog_slope(f: np.ndarray, y: np.ndarray, low: float, high: float) -> float:
    """−d ln y / d f by least squares over low ≤ f ≤ high (points with y > 0 only)."""
    keep = (f >= low - 1e-9) & (f <= high + 1e-9) & np.isfinite(y) & (y > 0)
    if keep.sum() < 3:
        return math.nan
    slope = np.polyfit(f[keep], np.log(y[keep]), 1)[0]
    return float(-slope)


#: the fit ranges of the nodes/N slope shown beside the paper's (1–2, the verdict row)
SLOPE_RANGES = {"1_2": (1.0, 2.0), "1_3": (1.0, 3.0), "1.5_3": (1.5, 3.0)}
#: centres and half width of the local nodes/N slope
LOCAL_SLOPE_CENTRES = tuple(0.5 + 0.25 * i for i in range(10))
LOCAL_SLOPE_HALF_WIDTH = 0.25


def local_semilog_slopes(f: np.ndarray, y: np.ndarray) -> np.ndarray:
    """−d ln y / d f at each of :data:`LOCAL_SLOPE_CENTRES`: :func:`semilog_slope` over
    centre ± :data:`LOCAL_SLOPE_HALF_WIDTH` (NaN where fewer than three points have y > 0)."""
    return np.array(
        [
            semilog_slope(f, y, c - LOCAL_SLOPE_HALF_WIDTH, c + LOCAL_SLOPE_HALF_WIDTH)
            for c in LOCAL_SLOPE_CENTRES
        ]
    )


def _f(ds: xr.Dataset) -> np.ndarray:
    return np.asarray(ds["f"].values, dtype=np.float64)


# ---------------------------------------------------------------------------------------------
# the claims


def _peak(name: str, locate, samples=None, sizes=None, window=(0.0, 3.0), transform=None):
    def compute(ds):
        out = []
        f = _f(ds)
        inside = (f >= window[0] - 1e-9) & (f <= window[1] + 1e-9)
        for sample, n in _cases(ds, samples, sizes):
            if name not in ds:
                continue
            curves = np.asarray(_per_seed(ds, name, sample, n).values, dtype=np.float64)
            if transform is not None:
                curves = transform(curves)
            value, error = _bootstrap_location(curves[:, inside], f[inside], locate)
            out.append(Estimate(value, error, _label(sample, n), name))
        return out

    return compute


def _per_seed_scalar(variants, reduce, samples=None, sizes=None):
    """Estimates of ``reduce(ds, name, sample, n) -> per-seed array`` for each variant name."""

    def compute(ds):
        out = []
        for sample, n in _cases(ds, samples, sizes):
            for name in variants:
                if name not in ds:
                    out.append(Estimate(math.nan, math.nan, _label(sample, n), name))
                    continue
                value, error = _mean_sem(reduce(ds, name, sample, n))
                out.append(Estimate(value, error, _label(sample, n), name))
        return out

    return compute


def _value_at(f0: float):
    """Per-seed values at f/<F> = f0 (variables without an f dimension as they are)."""

    def reduce(ds, name, sample, n):
        values = _per_seed(ds, name, sample, n)
        if "f" in values.dims:
            values = _at(values, f0)
        return np.asarray(values.values, dtype=np.float64)

    return reduce


def _mean_over(low: float, high: float):
    def reduce(ds, name, sample, n):
        values = _per_seed(ds, name, sample, n)
        f = _f(ds)
        keep = (f >= low - 1e-9) & (f < high - 1e-9)
        return np.nanmean(np.asarray(values.values)[:, keep], axis=1)

    return reduce


def _degree_share(kmin: int, kmax: int, f0: float = 0.0):
    def reduce(ds, name, sample, n):
        values = _per_seed(ds, name, sample, n)
        if "f" in values.dims:
            values = _at(values, f0)
        k = values["k"].values
        return np.asarray(values.sel(k=k[(k >= kmin) & (k <= kmax)]).sum("k").values)

    return reduce


def _node_slope(low: float, high: float):
    def reduce(ds, name, sample, n):
        values = np.asarray(_per_seed(ds, name, sample, n).values, dtype=np.float64)
        f = _f(ds)
        return np.array([semilog_slope(f, row, low, high) for row in values])

    return reduce


def _crossing_reduce(level: float):
    def reduce(ds, name, sample, n):
        values = np.asarray(_per_seed(ds, name, sample, n).values, dtype=np.float64)
        f = _f(ds)
        return np.array([crossing_threshold(f, row, level) for row in values])

    return reduce


def _difference(name_reduce, other_case, samples=None, sizes=None):
    """Per-case difference (ours − other_case) of a per-seed scalar, σ from both SEMs."""

    def compute(ds):
        out = []
        ref_sample, ref_n = other_case
        for sample, n in _cases(ds, samples, sizes):
            for name, reduce in name_reduce:
                if name not in ds:
                    out.append(Estimate(math.nan, math.nan, _label(sample, n), name))
                    continue
                a, sa = _mean_sem(reduce(ds, name, sample, n))
                b, sb = _mean_sem(reduce(ds, name, ref_sample, ref_n))
                out.append(
                    Estimate(
                        a - b,
                        math.hypot(sa, sb),
                        f"{_label(sample, n)} − {_label(ref_sample, ref_n)}",
                        name,
                    )  # fmt: skip
                )
        return out

    return compute


def _size_spread(name: str, reduce, sample: str = "A"):
    """Largest difference of a per-seed scalar between the sizes of one sample, σ combined."""

    def compute(ds):
        if name not in ds:
            return [Estimate(math.nan, math.nan, sample, name)]
        stats = [(n, *_mean_sem(reduce(ds, name, s, n))) for s, n in _cases(ds, [sample])]
        best = None
        for a in range(len(stats)):
            for b in range(a + 1, len(stats)):
                delta = stats[b][1] - stats[a][1]
                sigma = math.hypot(stats[a][2], stats[b][2])
                if best is None or abs(delta) > abs(best[0]):
                    best = (delta, sigma, f"{sample}/{stats[b][0]} − {sample}/{stats[a][0]}")
        if best is None:
            return [Estimate(math.nan, math.nan, sample, name)]
        return [Estimate(best[0], best[1], best[2], name)]

    return compute


def _change(f_from: float, f_to: float):
    """Per-seed change of a curve: value at f_to minus value at f_from."""

    def reduce(ds, name, sample, n):
        values = _per_seed(ds, name, sample, n)
        return np.asarray(_at(values, f_to).values) - np.asarray(_at(values, f_from).values)

    return reduce


def _triangle_seeds(ds: xr.Dataset) -> list[Estimate]:
    out = []
    for sample, n in _cases(ds, sizes=LARGEST):
        values = np.asarray(
            _at(_per_seed(ds, "triangles", sample, n), paper.NO_TRIANGLES_BEYOND.value).values
        )
        out.append(Estimate(float(np.mean(values > 0)), 0.0, _label(sample, n), "triangles"))
    return out


def _pooled_mle(f0: float):
    def compute(ds):
        out = []
        for sample, n in _cases(ds, sizes=LARGEST):
            for name in ("cluster_exponent", "cluster_exponent_mle"):
                if name not in ds:
                    out.append(Estimate(math.nan, math.nan, _label(sample, n), name))
                    continue
                if name == "cluster_exponent_mle":
                    value = abs(float(_at(ds[name].sel(sample=sample, N=n), f0)))
                    low = abs(float(_at(ds[name + "_low"].sel(sample=sample, N=n), f0)))
                    high = abs(float(_at(ds[name + "_high"].sel(sample=sample, N=n), f0)))
                    error = abs(high - low) / 4.0  # the 95 % interval spans ±2 σ
                else:
                    value, error = _mean_sem(np.abs(_value_at(f0)(ds, name, sample, n)))
                out.append(Estimate(value, error, _label(sample, n), name))
        return out

    return compute


def _alpha_minimum(ds: xr.Dataset) -> list[Estimate]:
    out = []
    f = _f(ds)
    inside = (f >= 1.0 - 1e-9) & (f <= 3.0 + 1e-9)
    for sample, n in _cases(ds, sizes=LARGEST):
        curves = np.abs(np.asarray(_per_seed(ds, "cluster_exponent", sample, n).values))
        value, error = _bootstrap_location(curves[:, inside], f[inside], _argmin)
        out.append(Estimate(value, error, _label(sample, n), "cluster_exponent"))
        if "cluster_exponent_mle" not in ds:
            out.append(Estimate(math.nan, math.nan, _label(sample, n), "cluster_exponent_mle"))
            continue
        # the pooled estimate has no per-seed curves: its location error is the grid spacing
        curve = np.abs(np.asarray(ds["cluster_exponent_mle"].sel(sample=sample, N=n).values))
        usable = inside & np.isfinite(curve)
        value = _argmin(f[usable], curve[usable]) if usable.any() else math.nan
        step = float(np.min(np.diff(f[usable]))) if usable.sum() > 1 else math.nan
        out.append(Estimate(value, step, _label(sample, n), "cluster_exponent_mle"))
    return out


#: estimators of each dimension, the paper's method as we read it first (section 3.5: "tracing
#: circumferences ... around [a node] ... repeated changing the initial node"; "the minimum
#: N_B number of boxes", Song et al. 2007)
MASS_VARIANTS = ["mass_dimension_all_centres", "mass_dimension"]
BOX_VARIANTS = [
    "box_dimension_min",
    "box_dimension",
    "box_dimension_cbb",
    "box_dimension_largest",
    "box_dimension_euclidean",
]


def _drop_difference(ds: xr.Dataset) -> list[Estimate]:
    """Per case: the drop of d_M from f = 1 to 1.5 minus that of d_B (first variants)."""
    out = []
    mass, box = MASS_VARIANTS[0], BOX_VARIANTS[0]
    for sample, n in _cases(ds, sizes=LARGEST):
        if mass not in ds or box not in ds:
            out.append(Estimate(math.nan, math.nan, _label(sample, n), f"{mass} − {box}"))
            continue
        drop = _change(1.5, 1.0)
        mass_drop, box_drop = drop(ds, mass, sample, n), drop(ds, box, sample, n)
        if mass_drop.shape != box_drop.shape:
            # a seed without either dimension (a tiny network) cannot be paired
            out.append(Estimate(math.nan, math.nan, _label(sample, n), f"{mass} − {box}"))
            continue
        value, error = _mean_sem(mass_drop - box_drop)
        out.append(Estimate(value, error, _label(sample, n), f"{mass} − {box}"))
    return out


ALL_SAMPLES_LARGEST = {"sizes": LARGEST}
#: the nodes/N fit range of the verdict row ("beyond f/<F> = 1", read over 1 ≤ f/<F> ≤ 2)
SLOPE_VERDICT_RANGE = SLOPE_RANGES["1_2"]
#: 'almost zero' read as below this fraction of N
ALMOST_ZERO = 0.02

CLAIMS: tuple[Claim, ...] = (
    Claim(
        "degree_mode",
        paper.DEGREE_MODE.section,
        paper.DEGREE_MODE.quote,
        paper.DEGREE_MODE.reading_range,
        f"the mode of P(k) at f/<F> = 0 is k = {paper.DEGREE_MODE.value:g}",
        _per_seed_scalar(
            ["degree_distribution"],
            lambda ds, name, s, n: np.asarray(
                _at(_per_seed(ds, name, s, n), 0.0).idxmax("k").values, dtype=float
            ),
        ),
    ),
    Claim(
        "degree_2_to_4",
        paper.DEGREE_2_TO_4_SHARE.section,
        paper.DEGREE_2_TO_4_SHARE.quote,
        paper.DEGREE_2_TO_4_SHARE.reading_range,
        f"'around {100 * paper.DEGREE_2_TO_4_SHARE.value:g}%' read to the nearest "
        f"{200 * paper.DEGREE_2_TO_4_SHARE.half_width:g} %",
        _per_seed_scalar(
            ["degree_distribution", "degree_distribution_interior"],
            _degree_share(2, 4),
            samples=["A"],
        ),
    ),
    Claim(
        "high_degree_low_friction",
        "3.1",
        "samples C and D display higher number of nodes with higher values of k",
        (0.0, math.inf),
        "P(k ≥ 5) at f/<F> = 0 of C and D minus that of A is positive",
        _difference([("degree_distribution", _degree_share(5, 99))], ("A", 2048), ["C", "D"]),
    ),
    Claim(
        "fewer_two_contacts_low_friction",
        "3.1",
        "a reduction of the amount of particles that display just two contacts [in C and D]",
        (-math.inf, 0.0),
        "P(2) at f/<F> = 0 of C and D minus that of A is negative",
        _difference([("degree_distribution", _degree_share(2, 2))], ("A", 2048), ["C", "D"]),
    ),
    Claim(
        "mean_degree_size",
        "3.1",
        "this property [<k>] seems independent of the system size",
        (0.0, 0.0),
        "the largest difference of <k>(0) between the sizes of sample A is 0 within its error",
        lambda ds: (
            _size_spread("mean_degree", _value_at(0.0))(ds)
            + _size_spread("mean_degree_interior", _value_at(0.0))(ds)
        ),
    ),
    Claim(
        "geodesic_peak",
        paper.GEODESIC_PEAK.section,
        paper.GEODESIC_PEAK.quote,
        paper.GEODESIC_PEAK.reading_range,
        f"'near {paper.GEODESIC_PEAK.value:g}' read as within ±{paper.GEODESIC_PEAK.half_width:g}",
        _peak("geodesic_distance_norm", _argmax),
    ),
    Claim(
        "node_fraction_slope",
        paper.NODE_FRACTION_SLOPE.section,
        paper.NODE_FRACTION_SLOPE.quote,
        paper.NODE_FRACTION_SLOPE.reading_range,
        f"−d ln(nodes/N)/d(f/<F>) over {SLOPE_VERDICT_RANGE[0]:g} ≤ f/<F> ≤ "
        f"{SLOPE_VERDICT_RANGE[1]:g}, per seed",
        _per_seed_scalar(["node_fraction"], _node_slope(*SLOPE_VERDICT_RANGE)),
    ),
    Claim(
        "node_fraction_below_one",
        "3.3",
        "For f/<F> = 0 the normalized number of nodes is not 1",
        (-math.inf, 0.999),
        "nodes/N at f/<F> = 0 below 1",
        _per_seed_scalar(["node_fraction"], _value_at(0.0)),
    ),
    Claim(
        "largest_cluster_drop",
        paper.LARGEST_CLUSTER_DROP.section,
        paper.LARGEST_CLUSTER_DROP.quote,
        paper.LARGEST_CLUSTER_DROP.reading_range,
        "the f/<F> where the largest cluster falls below N/2, within "
        f"±{paper.LARGEST_CLUSTER_DROP.half_width:g} of {paper.LARGEST_CLUSTER_DROP.value:g}",
        _per_seed_scalar(["largest_cluster_fraction"], _crossing_reduce(0.5)),
    ),
    Claim(
        "largest_cluster_zero",
        paper.LARGEST_CLUSTER_GONE.section,
        paper.LARGEST_CLUSTER_GONE.quote,
        (0.0, ALMOST_ZERO),
        f"'almost zero' read as below {100 * ALMOST_ZERO:g} % of N at f/<F> = "
        f"{paper.LARGEST_CLUSTER_GONE.value:g}",
        _per_seed_scalar(["largest_cluster_fraction"], _value_at(paper.LARGEST_CLUSTER_GONE.value)),
    ),
    Claim(
        "cluster_exponent_1_2",
        paper.CLUSTER_EXPONENT.section,
        paper.CLUSTER_EXPONENT.quote,
        paper.CLUSTER_EXPONENT.reading_range,
        f"|α| at f/<F> = {paper.CLUSTER_THRESHOLD.value:g}, samples at N = 2048",
        _pooled_mle(paper.CLUSTER_THRESHOLD.value),
    ),
    Claim(
        "cluster_size_peak",
        paper.CLUSTER_SIZE_PEAK.section,
        paper.CLUSTER_SIZE_PEAK.quote,
        paper.CLUSTER_SIZE_PEAK.reading_range,
        f"'around {paper.CLUSTER_SIZE_PEAK.value:g}' read as within "
        f"±{paper.CLUSTER_SIZE_PEAK.half_width:g}",
        _peak("mean_cluster_size", _argmax, **ALL_SAMPLES_LARGEST),
    ),
    Claim(
        "cluster_exponent_minimum",
        paper.CLUSTER_EXPONENT_MINIMUM.section,
        paper.CLUSTER_EXPONENT_MINIMUM.quote,
        paper.CLUSTER_EXPONENT_MINIMUM.reading_range,
        "the f/<F> of the smallest |α| over 1 ≤ f/<F> ≤ 3, within "
        f"±{paper.CLUSTER_EXPONENT_MINIMUM.half_width:g} of "
        f"{paper.CLUSTER_EXPONENT_MINIMUM.value:g} (curve points with at least {MIN_SEEDS} seeds)",
        _alpha_minimum,
    ),
    Claim(
        "mass_dimension_1_8",
        paper.FRACTAL_DIMENSION.section,
        paper.FRACTAL_DIMENSION.quote + " [the mass dimension]",
        paper.FRACTAL_DIMENSION.reading_range,
        "the mean of d_M over 0 ≤ f/<F> < 1, within "
        f"±{paper.FRACTAL_DIMENSION.half_width:g} of {paper.FRACTAL_DIMENSION.value:g}",
        _per_seed_scalar(MASS_VARIANTS, _mean_over(0.0, 1.0), **ALL_SAMPLES_LARGEST),
    ),
    Claim(
        "box_dimension_1_8",
        paper.FRACTAL_DIMENSION.section,
        paper.FRACTAL_DIMENSION.quote + " [the box-counting dimension]",
        paper.FRACTAL_DIMENSION.reading_range,
        "the mean of d_B over 0 ≤ f/<F> < 1, within "
        f"±{paper.FRACTAL_DIMENSION.half_width:g} of {paper.FRACTAL_DIMENSION.value:g}",
        _per_seed_scalar(BOX_VARIANTS, _mean_over(0.0, 1.0), **ALL_SAMPLES_LARGEST),
    ),
    Claim(
        "mass_dimension_rise",
        "3.5",
        "A slight increase can be perceived from f/<F> = 0 until f/<F> ≃ 1 [d_M]",
        (0.0, math.inf),
        "d_M(1) − d_M(0) is positive",
        _per_seed_scalar(MASS_VARIANTS, _change(0.0, 1.0), **ALL_SAMPLES_LARGEST),
    ),
    Claim(
        "box_dimension_rise",
        "3.5",
        "A slight increase can be perceived from f/<F> = 0 until f/<F> ≃ 1 [d_B]",
        (0.0, math.inf),
        "d_B(1) − d_B(0) is positive",
        _per_seed_scalar(BOX_VARIANTS, _change(0.0, 1.0), **ALL_SAMPLES_LARGEST),
    ),
    Claim(
        "dimensions_drop",
        "3.5",
        "where a marked drop takes place ... clearly present in both cases",
        (-math.inf, 0.0),
        "d(1.5) − d(1) is negative, for d_M and d_B",
        _per_seed_scalar(
            MASS_VARIANTS[:1] + BOX_VARIANTS[:1] + MASS_VARIANTS[1:] + BOX_VARIANTS[1:],
            _change(1.0, 1.5),
            **ALL_SAMPLES_LARGEST,
        ),
    ),
    Claim(
        "mass_drop_deeper",
        "3.5",
        "This fall of the fractal dimension is sharper and deeper for the mass dimension",
        (0.0, math.inf),
        "[d_M(1) − d_M(1.5)] − [d_B(1) − d_B(1.5)] is positive (first variants of each)",
        _drop_difference,
    ),
    Claim(
        "no_triangles",
        paper.NO_TRIANGLES_BEYOND.section,
        paper.NO_TRIANGLES_BEYOND.quote,
        (0.0, 0.0),
        f"the fraction of seeds with a triangle at f/<F> = {paper.NO_TRIANGLES_BEYOND.value:g} "
        "is 0",
        _triangle_seeds,
    ),
    Claim(
        "weak_network",
        paper.WEAK_NETWORK_SHARE.section,
        paper.WEAK_NETWORK_SHARE.quote,
        paper.WEAK_NETWORK_SHARE.reading_range,
        f"'around {100 * paper.WEAK_NETWORK_SHARE.value:g}%' read to the nearest "
        f"{200 * paper.WEAK_NETWORK_SHARE.half_width:g} %; grains with a weak contact, and "
        "(as in Radjai et al. 1998) contacts with F ≤ <F>",
        _per_seed_scalar(
            ["weak_fraction", "weak_contact_fraction"], _value_at(0.0), **ALL_SAMPLES_LARGEST
        ),  # fmt: skip
    ),
)


def evaluate(ds: xr.Dataset, claims: Sequence[Claim] = CLAIMS) -> list[Row]:
    """Every claim's estimates and verdicts from the study dataset ``ds``."""
    rows = []
    for claim in claims:
        row = Row(claim)
        try:
            row.estimates = claim.compute(ds)
        except KeyError:
            row.estimates = []
        row.verdicts = [verdict(e, claim.paper_range) for e in row.estimates]
        first = row.estimates[0].variant if row.estimates else None
        row.overall = _overall(
            [v for e, v in zip(row.estimates, row.verdicts, strict=True) if e.variant == first]
        )
        rows.append(row)
    return rows
