"""The ten figures of Arévalo, Zuriguel & Maza (2007) from the study dataset.

Each ``figureNN`` function returns a :class:`matplotlib.figure.Figure` laid out like the paper's
figure of that number (panels, insets, axis scales, normalisations); :func:`make_figures` writes all
ten as PNG and PDF. Curves are seed means with the standard error of the mean as error bars
(``<name>_mean``, ``<name>_sem`` of :func:`granet.study.dataset.gather`).

Which data each figure shows (the paper's "sample A" is ``reference_sample``; "all samples with
N = 2048" is every sample at its largest size in the dataset):

====  ============================================================================================
fig   content
====  ============================================================================================
1     one packing: discs, wall grains, contact lines of width proportional to the normal force
2     P(k) at f = 0: (a) reference sample at each N, (b) all samples at their largest N
3     <k> against f/<F>: (a) reference sample at each N, (b) all samples
4     (a) l* = l / (sqrt(N)/2) for the reference sample, inset all samples; (b) D* = D / sqrt(2N)
5     (a) largest cluster / N for the reference sample, inset node fraction (semilog) with the
      reference line of slope -1.9; (b) the same for all samples
6     n(s, f/<F> = 1.2) for all samples, log-log and log-binned, the pooled MLE power law with
      its 95 % band, and the reference slope -1.9
7     <s> (largest cluster removed) against f/<F>; inset the exponent alpha of n(s) ∝ s^-alpha
      (alpha > 0, the paper's convention) where at least 15 seeds give it
8     (a) mass dimension d_M, (b) box-counting dimension d_B, all samples and estimators, where
      the largest cluster holds at least 5 % of N; one y range
9     triangles (third-order loops) against f/<F>, inset in semilog scale
10    P(k) of the weak (F <= <F>) and strong (F > <F>) subnetworks of the reference sample
====  ============================================================================================

Beside Fig. 8, :func:`figure_dimension_estimators` (file ``dimensions``) draws every dimension
estimator. The figures beyond the paper (topology, rigidity) are in :mod:`granet.figures.beyond`;
:func:`granet.figures.study.make_figures` writes them all.

Figures are built on :class:`matplotlib.figure.Figure` directly (Agg canvas, no pyplot state).
"""

from __future__ import annotations

import numpy as np
import xarray as xr
from matplotlib.collections import LineCollection, PatchCollection
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Rectangle
from matplotlib.ticker import NullFormatter

from granet.figures.base import F_LABEL, MARKERS, new_figure
from granet.figures.curves import (
    curve_series,
    panel_label,
    plot_against_f,
    run_sizes,
    seed_curve,
)
from granet.io import minimum_image, packing_box
from granet.network.graph import bulk_contacts, wrap_into_box
from granet.study.paper import CLUSTER_EXPONENT, CLUSTER_THRESHOLD, NODE_FRACTION_SLOPE

#: slope of the reference line of Fig. 5's inset: the paper's nodes/N slope (section 3.3)
REFERENCE_SLOPE = NODE_FRACTION_SLOPE.value
#: slope of the reference line of Fig. 6: the paper's cluster exponent at f/<F> = 1.2 (section 3.4)
CLUSTER_REFERENCE_SLOPE = CLUSTER_EXPONENT.value
#: threshold of Fig. 6 (the paper's n(s, 1.2))
CLUSTER_FIGURE_THRESHOLD = CLUSTER_THRESHOLD.value


# --------------------------------------------------------------------------------------------------
# selection helpers


def _nearest_f(ds: xr.Dataset, value: float) -> float:
    f = ds["f"].values
    return float(f[np.argmin(np.abs(f - value))])


def _exponential_reference(ax, ds, name, series, slope: float, start: float = 1.0) -> None:
    """A line y = y(start) e^{-slope (f - start)} for f >= start, anchored on the first curve."""
    if not series:
        return
    f = ds["f"].values
    sample, n, _ = series[0]
    mean, _ = seed_curve(ds, name, sample, n)
    anchor = np.argmin(np.abs(f - start))
    if not np.isfinite(mean[anchor]) or mean[anchor] <= 0:
        return
    x = f[f >= f[anchor]]
    ax.plot(
        x,
        mean[anchor] * np.exp(-slope * (x - f[anchor])),
        color="black",
        linestyle="--",
        linewidth=1.2,
        zorder=5,
        label=f"slope {-slope:g}",
    )


# --------------------------------------------------------------------------------------------------
# the figures


#: disc colours of the force-network drawings (RGBA): bulk grains faint, wall grains darker
BULK_COLOUR = (0.85, 0.85, 0.88, 1.0)
WALL_COLOUR = (0.35, 0.35, 0.4, 1.0)


def default_line_width(n_bulk: int) -> float:
    """The widest contact line of a force-network drawing [points]: 2.5 for 2000 bulk grains,
    scaled as 1/sqrt(N) so that lines keep to the discs, at most 4."""
    return min(4.0, 2.5 * np.sqrt(2000.0 / max(int(n_bulk), 1)))


def draw_force_network(
    ax, packing: xr.Dataset, threshold: float | None = None, max_line_width: float | None = None
) -> tuple[int, int]:
    """Draw a packing's discs and its force network on ``ax`` (Fig. 1, ``granet plot``).

    Discs are drawn at their radius (bulk grains light, wall grains darker). Each contact is a
    line between the two centres of width w = w_max F_n / max(F_n), the maximum taken over every
    contact that could be drawn, so the widths of drawings at different thresholds compare;
    w_max is :func:`default_line_width` unless given.

    ``threshold`` None draws every contact (bulk and wall grains); a number f draws the network
    at f/<F> = f: the bulk–bulk contacts with F_n > f <F>, <F> their mean (all of them at f = 0;
    :meth:`granet.network.graph.BulkContacts.edge_mask`, the edges granet analyze counts).

    In a periodic cell (``periodic_box``) the discs are wrapped into the box and drawn also where
    they reach across an edge; a contact through the boundary is drawn from each disc towards
    the nearest image of the other (minimum image), and everything is clipped to the box, so no
    line spans the box. Without a box the view frames the bulk and the wall grains next to it.

    Returns (contacts drawn, contacts that could be drawn: every contact, or every bulk–bulk
    contact with a threshold).
    """
    position = np.asarray(packing["position"].values, dtype=float)
    radius = np.asarray(packing["radius"].values, dtype=float)
    if "wall" in packing:
        wall = np.asarray(packing["wall"].values).astype(bool)
    else:
        wall = np.zeros(radius.size, dtype=bool)
    box = packing_box(packing)
    if box is not None:
        position = wrap_into_box(position, box)
    if threshold is None:
        ci = np.asarray(packing["contact_i"].values, dtype=np.int64)
        cj = np.asarray(packing["contact_j"].values, dtype=np.int64)
        force = np.asarray(packing["normal_force"].values, dtype=float)
        largest = float(force.max()) if force.size else 0.0
        available = int(force.size)
    else:
        contacts = bulk_contacts(packing)
        edges = contacts.edge_mask(threshold)
        ci = contacts.grain[contacts.first[edges]]
        cj = contacts.grain[contacts.second[edges]]
        force = contacts.normal_force[edges]
        largest = float(contacts.normal_force.max())
        available = int(contacts.normal_force.size)

    colours = np.where(wall[:, None], [WALL_COLOUR], [BULK_COLOUR])
    discs = PatchCollection(
        [Circle((x, y), r) for (x, y), r in zip(position, radius, strict=True)],
        facecolors=colours,
        edgecolors="none",
    )
    ax.add_collection(discs)
    clip = None
    if box is not None:
        clip = Rectangle(
            (box[0], box[2]),
            box[1] - box[0],
            box[3] - box[2],
            fill=False,
            edgecolor="0.6",
            linewidth=0.5,
            transform=ax.transData,
        )
        ax.add_patch(clip)
        # set after add_collection, which would replace a rectangular clip with the axes
        discs.set_clip_path(clip)
        images, image_colours = _periodic_disc_images(position, radius, box)
        if images:
            copies = PatchCollection(images, facecolors=colours[image_colours], edgecolors="none")
            ax.add_collection(copies)
            copies.set_clip_path(clip)

    drawn = 0
    if force.size and largest > 0:
        if max_line_width is None:
            max_line_width = default_line_width(int((~wall).sum()))
        start = position[ci]
        delta = minimum_image(position[cj] - start, box)
        widths = max_line_width * force / largest
        keep = widths > 0
        drawn = int(np.count_nonzero(keep))
        segments = np.stack([start, start + delta], axis=1)[keep]
        line_widths = widths[keep]
        if box is not None:
            # the other half of a contact through the boundary, drawn from the second disc
            crossing = keep & np.any(position[cj] - start != delta, axis=1)
            end = position[cj[crossing]]
            segments = np.concatenate([segments, np.stack([end, end - delta[crossing]], axis=1)])
            line_widths = np.concatenate([line_widths, widths[crossing]])
        chains = LineCollection(segments, linewidths=line_widths, colors="black", capstyle="round")
        ax.add_collection(chains)
        if clip is not None:
            chains.set_clip_path(clip)

    if box is not None:
        margin = 0.02 * max(box[1] - box[0], box[3] - box[2])
        ax.set_xlim(box[0] - margin, box[1] + margin)
        ax.set_ylim(box[2] - margin, box[3] + margin)
    else:
        # frame the bulk and the wall grains next to it; wall rows may reach far past the corners
        bulk = ~wall if (~wall).any() else np.ones_like(wall)
        low = (position[bulk] - radius[bulk, None]).min(axis=0)
        high = (position[bulk] + radius[bulk, None]).max(axis=0)
        margin = 2.2 * float(radius.max()) + 0.01 * (high - low).max()
        ax.set_xlim(low[0] - margin, high[0] + margin)
        ax.set_ylim(low[1] - margin, high[1] + margin)
    ax.set_aspect("equal")
    ax.set_axis_off()
    return drawn, available


def _periodic_disc_images(
    position: np.ndarray, radius: np.ndarray, box: np.ndarray
) -> tuple[list[Circle], np.ndarray]:
    """The periodic images of the discs that reach into the box across an edge, and the index
    of the disc each image copies."""
    length = np.array([box[1] - box[0], box[3] - box[2]])
    images, index = [], []
    for sx in (-1, 0, 1):
        for sy in (-1, 0, 1):
            if sx == 0 and sy == 0:
                continue
            shifted = position + length * np.array([sx, sy])
            inside = (
                (shifted[:, 0] - radius < box[1])
                & (shifted[:, 0] + radius > box[0])
                & (shifted[:, 1] - radius < box[3])
                & (shifted[:, 1] + radius > box[2])
            )
            for k in np.flatnonzero(inside):
                images.append(Circle(tuple(shifted[k]), radius[k]))
                index.append(k)
    return images, np.asarray(index, dtype=np.int64)


def figure01(packing: xr.Dataset, max_line_width: float | None = None) -> Figure:
    """Fig. 1: a packing with its force chains.

    Every contact is drawn, with line width proportional to the normal force
    (:func:`draw_force_network`, which ``granet plot`` draws at a threshold).
    """
    figure = new_figure(6.0, 6.0)
    ax = figure.add_subplot()
    draw_force_network(ax, packing, max_line_width=max_line_width)
    title = "compressed packing, line width ∝ normal force"
    if "packing_fraction" in packing.attrs:
        title += f" (φ = {float(packing.attrs['packing_fraction']):.3f})"
    ax.set_title(title, fontsize=10)
    return figure


def figure02(ds: xr.Dataset, reference_sample: str = "A", k_max: int = 9) -> Figure:
    """Fig. 2: degree distribution P(k) of the full network (f = 0), (a) the reference sample at
    each N, (b) all samples at their largest N."""
    figure = new_figure(10.0, 4.2)
    f0 = _nearest_f(ds, 0.0)
    k = ds["k"].values
    keep = k <= k_max
    for ax, by, label in zip(figure.subplots(1, 2), ("size", "sample"), "ab", strict=True):
        for index, (sample, n, text) in enumerate(curve_series(ds, reference_sample, by)):
            mean, sem = seed_curve(ds, "degree_distribution", sample, n, f=f0)
            ax.errorbar(
                k[keep],
                mean[keep],
                yerr=sem[keep],
                marker=MARKERS[index % len(MARKERS)],
                markersize=4,
                capsize=2,
                linewidth=1,
                label=text,
            )
        ax.set_xlabel("$k$")
        ax.set_ylabel("$P(k)$")
        ax.legend(fontsize=8, title=reference_sample if by == "size" else None)
        panel_label(ax, f"({label})")
    return figure


def figure03(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Fig. 3: mean degree <k> against f/<F>, (a) reference sample at each N, (b) all samples."""
    figure = new_figure(10.0, 4.2)
    for ax, by, label in zip(figure.subplots(1, 2), ("size", "sample"), "ab", strict=True):
        plot_against_f(ax, ds, "mean_degree", curve_series(ds, reference_sample, by))
        ax.set_ylabel(r"$\langle k\rangle$")
        ax.legend(fontsize=8)
        panel_label(ax, f"({label})")
    return figure


def figure04(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Fig. 4: (a) l* = l / (sqrt(N)/2) of the reference sample, inset all samples; (b) D* =
    D / sqrt(2N), inset all samples. l and D over all clusters (``geodesic_distance_norm``,
    ``diameter_norm``)."""
    figure = new_figure(10.0, 4.2)
    axes = figure.subplots(1, 2)
    panels = (("geodesic_distance_norm", "$l^*$"), ("diameter_norm", "$D^*$"))
    for ax, (name, ylabel), label in zip(axes, panels, "ab", strict=True):
        plot_against_f(ax, ds, name, curve_series(ds, reference_sample, "size"))
        ax.set_ylabel(ylabel)
        ax.legend(fontsize=7, loc="lower left", title=reference_sample)
        inset = ax.inset_axes((0.58, 0.55, 0.4, 0.42))
        plot_against_f(inset, ds, name, curve_series(ds, reference_sample, "sample"), markersize=2)
        inset.tick_params(labelsize=6)
        inset.set_xlabel(F_LABEL, fontsize=6)
        inset.legend(fontsize=5)
        panel_label(ax, f"({label})")
    return figure


def figure05(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Fig. 5: (a) largest cluster / N of the reference sample at each N, inset node fraction in
    semilog scale; (b) the same for all samples. The insets carry the paper's reference line
    e^{-1.9 (f - 1)} (slope -1.9 in ln), anchored at f/<F> = 1 on the first curve."""
    figure = new_figure(10.0, 4.2)
    for ax, by, label in zip(figure.subplots(1, 2), ("size", "sample"), "ab", strict=True):
        series = curve_series(ds, reference_sample, by)
        plot_against_f(ax, ds, "largest_cluster_fraction", series)
        ax.set_ylabel("largest cluster / $N$")
        ax.legend(fontsize=7, loc="lower left")
        inset = ax.inset_axes((0.55, 0.5, 0.43, 0.47))
        plot_against_f(inset, ds, "node_fraction", series, logy=True, markersize=2)
        _exponential_reference(inset, ds, "node_fraction", series, REFERENCE_SLOPE)
        inset.legend(handles=inset.get_lines()[-1:], fontsize=6, loc="lower left")
        inset.set_ylabel("nodes / $N$", fontsize=6)
        inset.set_xlabel(F_LABEL, fontsize=6)
        inset.tick_params(labelsize=6)
        panel_label(ax, f"({label})")
    return figure


def log_binned(s: np.ndarray, density: np.ndarray, factor: float = 2.0):
    """Log-binned distribution: bins [s_0 b^i, s_0 b^(i+1)) from s_0 = s[0], each the sum of
    ``density`` over its integer sizes divided by the number of integers in it (so a power law
    keeps its slope). Returns (geometric bin centres, binned density), empty bins left out."""
    s = np.asarray(s, dtype=float)
    density = np.nan_to_num(np.asarray(density, dtype=float))
    bin_edges = [s[0]]
    while bin_edges[-1] <= s[-1]:
        bin_edges.append(max(np.ceil(bin_edges[-1] * factor), bin_edges[-1] + 1))
    edges = np.asarray(bin_edges)
    index = np.searchsorted(edges, s, side="right") - 1
    total = np.bincount(index, weights=density, minlength=edges.size - 1)
    # the last bin ends at the largest size stored
    upper = np.minimum(edges[1:], s[-1] + 1)
    width = upper - edges[:-1]
    centre = np.sqrt(edges[:-1] * (upper - 1))
    keep = total > 0
    return centre[keep], total[keep] / width[keep]


def _seed_count(ds: xr.Dataset, name: str, sample: str, n: int) -> np.ndarray:
    """Seeds with a value of ``name`` at each f."""
    return np.asarray(ds[name].sel(sample=sample, N=n).notnull().sum("seed").values)


def figure06(
    ds: xr.Dataset, reference_sample: str = "A", threshold: float = CLUSTER_FIGURE_THRESHOLD
) -> Figure:
    """Fig. 6: cluster size distribution n(s, f/<F> = 1.2) (largest cluster removed, per bulk
    grain, seed mean) for all samples in log-log scale, log-binned (edge ratio 2) so that single
    clusters make no floor; the pooled discrete MLE power law of each sample
    (``cluster_exponent_mle``, from its s_min, with its 95 % band) where the dataset has it, and
    the paper's reference slope −1.9."""
    figure = new_figure(5.5, 4.5)
    ax = figure.add_subplot()
    f_value = _nearest_f(ds, threshold)
    s = ds["s"].values.astype(float)
    first = None
    for index, (sample, n, text) in enumerate(curve_series(ds, reference_sample, "sample")):
        mean, _ = seed_curve(ds, "cluster_size_distribution", sample, n, f=f_value)
        x, y = log_binned(s, mean)
        if not x.size:
            continue
        line = ax.plot(
            x, y, marker=MARKERS[index % len(MARKERS)], markersize=4, linestyle="none", label=text
        )[0]
        if first is None:
            first = (x, y)
        if "cluster_exponent_mle" in ds:
            at = dict(sample=sample, N=n, f=f_value)
            alpha = float(ds["cluster_exponent_mle"].sel(at))
            s_min = float(ds["cluster_exponent_mle_smin"].sel(at))
            if np.isfinite(alpha) and np.isfinite(s_min):
                # normalised on the clusters at and above s_min: Σ_{s ≥ s_min} n(s) = C Σ s^−α
                tail = s >= s_min
                grid = np.geomspace(s_min, s[tail][np.nan_to_num(mean[tail]) > 0].max(), 40)
                for value, style in (
                    (alpha, "-"),
                    (float(ds["cluster_exponent_mle_low"].sel(at)), ":"),
                    (float(ds["cluster_exponent_mle_high"].sel(at)), ":"),
                ):
                    norm = np.nansum(mean[tail]) / np.sum(s[tail] ** -abs(value))
                    ax.plot(
                        grid,
                        norm * grid ** -abs(value),
                        style,
                        color=line.get_color(),
                        linewidth=0.8,
                    )
    if first is not None:
        x = np.geomspace(first[0][0], max(first[0][-1], first[0][0] * 10), 50)
        ax.plot(
            x,
            first[1][0] * (x / first[0][0]) ** -CLUSTER_REFERENCE_SLOPE,
            "k--",
            linewidth=1,
            label=f"slope {-CLUSTER_REFERENCE_SLOPE:g} (paper)",
        )
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.xaxis.set_minor_formatter(NullFormatter())
    ax.yaxis.set_minor_formatter(NullFormatter())
    ax.set_xlabel("$s$")
    ax.set_ylabel(f"$n(s, {f_value:g})$ (log bins)")
    title = "lines: pooled MLE, dotted: 95 %" if "cluster_exponent_mle" in ds else None
    ax.legend(fontsize=7, title=title, title_fontsize=7)
    return figure


#: fewest seeds that must give an exponent for a point of Fig. 7's inset
MIN_EXPONENT_SEEDS = 15


def figure07(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Fig. 7: mean cluster size <s> = Σ s n_s / Σ n_s (largest cluster removed) against f/<F>
    for all samples; inset the exponent of n(s) ∝ s^−α in the paper's sign convention (α > 0,
    its "slope around 1.9"), for 1 ≤ f/<F> ≤ 3, at the f where at least
    :data:`MIN_EXPONENT_SEEDS` seeds give a per-seed fit (``cluster_exponent``, points), and the
    pooled MLE (``cluster_exponent_mle``, lines) where the dataset has it."""
    figure = new_figure(5.5, 4.5)
    ax = figure.add_subplot()
    series = curve_series(ds, reference_sample, "sample")
    plot_against_f(ax, ds, "mean_cluster_size", series)
    ax.set_ylabel(r"$\langle s\rangle$")
    ax.legend(fontsize=7, loc="upper left")
    inset = ax.inset_axes((0.58, 0.52, 0.4, 0.45))
    f = ds["f"].values
    for index, (sample, n, _) in enumerate(series):
        mean, sem = seed_curve(ds, "cluster_exponent", sample, n)
        keep = (_seed_count(ds, "cluster_exponent", sample, n) >= MIN_EXPONENT_SEEDS) & (f >= 1.0)
        points = inset.errorbar(
            f[keep],
            np.abs(mean[keep]),
            yerr=sem[keep],
            linestyle="none",
            marker=MARKERS[index % len(MARKERS)],
            markersize=2,
            capsize=1,
        )
        if "cluster_exponent_mle" in ds:
            mle = np.abs(np.asarray(ds["cluster_exponent_mle"].sel(sample=sample, N=n).values))
            inset.plot(
                f[f >= 1.0], mle[f >= 1.0], "-", linewidth=0.8, color=points.lines[0].get_color()
            )
    inset.set_xlim(1.0, float(f.max()))
    inset.set_ylabel(r"$\alpha$", fontsize=7)
    inset.set_xlabel(F_LABEL, fontsize=6)
    inset.tick_params(labelsize=6)
    return figure


#: Fig. 8 shows a dimension only where the largest cluster holds at least this fraction of N
DIMENSION_MIN_LARGEST = 0.05
#: the estimators drawn in Fig. 8, per panel (those the dataset has), with their line styles
DIMENSION_VARIANTS = {
    "mass": (
        ("mass_dimension_all_centres", "-", "every node a centre"),
        ("mass_dimension", "--", "centres ≥ R from the walls"),
    ),
    "box": (
        ("box_dimension_min", "-", "minimum of 10 coverings, plateau fit"),
        ("box_dimension", "--", "one greedy colouring, l_B 2-10"),
        ("box_dimension_largest", "-.", "largest cluster"),
        ("box_dimension_euclidean", ":", "Euclidean grid boxes"),
    ),
}


#: the estimator of each panel of Fig. 8: the one the study's headlines and fidelity claims read
#: (the paper's d_M around centres away from the walls, d_B by one greedy colouring)
PAPER_DIMENSIONS = {"mass": "mass_dimension", "box": "box_dimension"}


def _dimension_curve(ax, ds, name, sample, n, f, **style) -> None:
    """One d(f) curve with its seed SEM, drawn only where the largest cluster holds at least
    DIMENSION_MIN_LARGEST of N (beyond, the fits mean nothing)."""
    mean, sem = seed_curve(ds, name, sample, n)
    largest, _ = seed_curve(ds, "largest_cluster_fraction", sample, n)
    keep = np.isfinite(mean) & (largest >= DIMENSION_MIN_LARGEST)
    ax.errorbar(
        f[keep], mean[keep], yerr=sem[keep], linewidth=1, marker="o", markersize=2, capsize=1,
        **style,
    )  # fmt: skip


def figure08(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Fig. 8: (a) mass dimension d_M, (b) box-counting dimension d_B against f/<F>, one curve
    per sample at its largest N (the estimators of :data:`PAPER_DIMENSIONS`, as in the paper);
    a point is drawn only where the largest cluster holds at least 5 % of N; one y range for
    both panels, as in the paper; the samples' legend below the panels, clear of the curves.
    The other estimators the dataset holds: :func:`figure_dimension_estimators`."""
    figure = new_figure(10.0, 5.0)
    series = curve_series(ds, reference_sample, "sample")
    f = ds["f"].values
    axes = figure.subplots(1, 2, sharey=True)
    colours = [f"C{i}" for i in range(len(series))]
    for ax, (panel, ylabel), label in zip(
        axes, (("mass", "$d_M$"), ("box", "$d_B$")), "ab", strict=True
    ):
        name = PAPER_DIMENSIONS[panel]
        if f"{name}_mean" in ds:
            for colour, (sample, n, _) in zip(colours, series, strict=True):
                _dimension_curve(ax, ds, name, sample, n, f, color=colour, linestyle="-")
        ax.set_xlabel(F_LABEL)
        ax.set_ylabel(ylabel)
        panel_label(ax, f"({label})")
    handles = [axes[1].plot([], [], color=c, marker="o")[0] for c in colours]
    # one legend for both panels, below them (the constrained layout makes room): inside a
    # panel it covers a sample's curve
    figure.legend(
        handles, [text for _, _, text in series], fontsize=7, loc="outside lower center",
        ncol=len(series),
    )  # fmt: skip
    return figure


def figure_dimension_estimators(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Beyond the paper: every estimator of (a) d_M and (b) d_B the dataset holds
    (:data:`DIMENSION_VARIANTS`, line style), for the reference sample at each of its N
    (colour); the same cut at 5 % of N as Fig. 8."""
    figure = new_figure(10.0, 4.6)
    series = curve_series(ds, reference_sample, "size")
    f = ds["f"].values
    axes = figure.subplots(1, 2, sharey=True)
    colours = [f"C{i}" for i in range(len(series))]
    for ax, (panel, ylabel), label in zip(
        axes, (("mass", "$d_M$"), ("box", "$d_B$")), "ab", strict=True
    ):
        styles = []
        for name, style, text in DIMENSION_VARIANTS[panel]:
            if f"{name}_mean" not in ds:
                continue
            styles.append((style, text))
            for colour, (sample, n, _) in zip(colours, series, strict=True):
                _dimension_curve(ax, ds, name, sample, n, f, color=colour, linestyle=style)
        ax.set_xlabel(F_LABEL)
        ax.set_ylabel(ylabel)
        panel_label(ax, f"({label})")
        handles = [ax.plot([], [], color="k", linestyle=st)[0] for st, _ in styles]
        ax.legend(handles, [text for _, text in styles], fontsize=7, loc="lower left")
    handles = [axes[1].plot([], [], color=c, marker="o")[0] for c in colours]
    axes[1].add_artist(axes[1].get_legend())
    axes[1].legend(handles, [text for _, _, text in series], fontsize=7, loc="upper right")
    return figure


def figure09(ds: xr.Dataset, reference_sample: str = "A") -> Figure:
    """Fig. 9: number of triangles (third-order loops, trace(A^3)/6) against f/<F> for all
    samples; inset the same in semilog scale."""
    figure = new_figure(5.5, 4.5)
    ax = figure.add_subplot()
    series = curve_series(ds, reference_sample, "sample")
    plot_against_f(ax, ds, "triangles", series)
    ax.set_ylabel("triangles")
    ax.legend(fontsize=7, loc="upper right", bbox_to_anchor=(1.0, 0.5))
    inset = ax.inset_axes((0.45, 0.55, 0.5, 0.42))
    plot_against_f(inset, ds, "triangles", series, logy=True, markersize=2)
    inset.set_xlabel(F_LABEL, fontsize=6)
    inset.tick_params(labelsize=6)
    return figure


def figure10(ds: xr.Dataset, reference_sample: str = "A", k_max: int = 9) -> Figure:
    """Fig. 10: degree distributions of the weak (F <= <F>) and strong (F > <F>) subnetworks of the
    reference sample at its largest N."""
    figure = new_figure(5.5, 4.5)
    ax = figure.add_subplot()
    n = run_sizes(ds, reference_sample)[-1]
    k = ds["k"].values
    keep = k <= k_max
    for index, (name, text) in enumerate(
        (
            ("weak_degree_distribution", r"$F \leq \langle F\rangle$ (weak)"),
            ("strong_degree_distribution", r"$F > \langle F\rangle$ (strong)"),
        )
    ):
        mean, sem = seed_curve(ds, name, reference_sample, n)
        ax.errorbar(
            k[keep],
            mean[keep],
            yerr=sem[keep],
            marker=MARKERS[index],
            markersize=4,
            capsize=2,
            linewidth=1,
            label=text,
        )
    ax.set_xlabel("$k$")
    ax.set_ylabel("$P(k)$")
    ax.legend(fontsize=8, title=f"{reference_sample}, N = {n}")
    return figure


DATASET_FIGURES = {
    2: figure02,
    3: figure03,
    4: figure04,
    5: figure05,
    6: figure06,
    7: figure07,
    8: figure08,
    9: figure09,
    10: figure10,
}
