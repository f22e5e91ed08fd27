"""granet.figures: the ten figures from a synthetic study dataset."""

from __future__ import annotations

import numpy as np
import pytest
from matplotlib.collections import LineCollection

from granet import figures
from granet.figures import paper
from granet.network.synthetic import lattice_packing
from granet.study.dataset import gather
from granet.testing.study import write_blocks


def synthetic_config(stop: float) -> dict:
    """The synthetic study of these tests: A at two sizes, C at one, 3 seeds, f = 0..stop."""
    return {
        "preset": "paper",
        "presets": {"paper": {}},
        "dem": {},
        "samples": {"A": {}, "C": {"friction": 0.25}},
        "sizes": {"A": [50, 100], "C": [100]},
        "seeds": 3,
        "thresholds": {"ranges": [{"start": 0.0, "stop": stop, "step": 0.1}]},
        "workflow": {"seed_block": 3, "threshold_batch_width": 3.0},
    }


@pytest.fixture(scope="module")
def dataset(tmp_path_factory):
    config = synthetic_config(stop=2.5)
    paths = write_blocks(config, tmp_path_factory.mktemp("blocks"))
    return gather(paths, config)


@pytest.fixture(scope="module")
def packing():
    return lattice_packing(120, seed=5)


def test_make_figures_writes_ten_png_and_pdf(dataset, packing, tmp_path):
    written = figures.make_figures(dataset, packing, tmp_path / "figs", reference_sample="A")
    names = sorted(p.name for p in written)
    # the paper's ten and the estimators of Fig. 8 (this dataset has no topology or rigidity)
    stems = [f"fig{i:02d}" for i in range(1, 11)] + ["dimensions"]
    assert names == sorted(f"{stem}.{ext}" for stem in stems for ext in ("png", "pdf"))
    for path in written:
        head = path.read_bytes()[:8]
        assert head.startswith(b"\x89PNG") if path.suffix == ".png" else head.startswith(b"%PDF")
    assert not list((tmp_path / "figs").glob(".*tmp"))


def test_figure01_line_width_is_proportional_to_normal_force(packing):
    figure = figures.figure01(packing)
    chains = [c for c in figure.axes[0].collections if isinstance(c, LineCollection)]
    assert len(chains) == 1
    widths = np.asarray(chains[0].get_linewidths())
    force = packing["normal_force"].values
    force = force[force > 0]
    assert widths.size == force.size
    ratio = widths / force
    np.testing.assert_allclose(ratio, ratio[0], rtol=1e-12)
    # wall grains are drawn: the discs include every grain, walls in a darker colour
    discs = figure.axes[0].collections[0]
    assert len(discs.get_paths()) == packing.sizes["grain"]
    colours = np.unique(np.round(discs.get_facecolors()[:, 0], 3))
    assert colours.size == 2


def test_figure03_plots_seed_means_with_sem_error_bars(dataset):
    figure = figures.figure03(dataset, "A")
    left, right = figure.axes[:2]
    assert len(left.containers) == 2  # sample A at N = 100 and 50
    assert len(right.containers) == 2  # samples A and C at their largest N
    line = left.containers[0].lines[0]
    np.testing.assert_allclose(
        line.get_ydata(), dataset["mean_degree_mean"].sel(sample="A", N=100).values
    )
    # the error bar of each point spans mean +- sem
    segments = left.containers[0].lines[2][0].get_segments()
    heights = np.array([seg[1, 1] - seg[0, 1] for seg in segments])
    np.testing.assert_allclose(
        heights, 2 * dataset["mean_degree_sem"].sel(sample="A", N=100).values, rtol=1e-9
    )


def test_figure05_and_06_draw_the_reference_slopes(dataset):
    figure = figures.figure05(dataset, "A")
    inset = figure.axes[0].child_axes[0]
    assert inset.get_yscale() == "log"
    reference = [line for line in inset.get_lines() if line.get_linestyle() == "--"]
    assert len(reference) == 1
    x, y = reference[0].get_xdata(), reference[0].get_ydata()
    assert x.min() == pytest.approx(1.0)
    np.testing.assert_allclose(np.diff(np.log(y)) / np.diff(x), -1.9, rtol=1e-9)

    figure = figures.figure06(dataset, "A")
    ax = figure.axes[0]
    assert ax.get_xscale() == "log" and ax.get_yscale() == "log"
    reference = [line for line in ax.get_lines() if line.get_linestyle() == "--"]
    x, y = reference[0].get_xdata(), reference[0].get_ydata()
    np.testing.assert_allclose(np.diff(np.log(y)) / np.diff(np.log(x)), -1.9, rtol=1e-9)


def test_figures_use_each_sample_at_its_largest_size(dataset):
    assert figures.run_sizes(dataset, "A") == [50, 100]
    assert figures.run_sizes(dataset, "C") == [100]
    figure = figures.figure08(dataset, "A")
    labels = [t.get_text() for t in figure.legends[0].get_texts()]
    assert labels == ["A (N = 100)", "C (N = 100)"]


def test_figure08_draws_one_curve_per_sample_and_its_legend_clear_of_the_axes(dataset):
    figure = figures.figure08(dataset, "A")
    for ax in figure.axes[:2]:
        # one errorbar container per sample: A at N = 100 and C at N = 100
        assert len(ax.containers) == 2
    legend = figure.legends[0]
    figure.canvas.draw()
    box = legend.get_window_extent()
    for ax in figure.axes[:2]:
        assert box.y1 <= ax.get_window_extent().y0, "the legend overlaps a panel"


def test_dimension_estimators_figure_draws_every_estimator_per_size(dataset):
    figure = figures.figure_dimension_estimators(dataset, "A")
    present = {
        panel: [name for name, _, _ in variants if f"{name}_mean" in dataset]
        for panel, variants in figures.DIMENSION_VARIANTS.items()
    }
    # the reference sample at both of its sizes, every estimator the dataset holds
    assert len(figure.axes[0].containers) == 2 * len(present["mass"])
    assert len(figure.axes[1].containers) == 2 * len(present["box"])


def test_figure08_cuts_where_the_largest_cluster_is_small_and_shares_y(dataset):
    figure = figures.figure08(dataset, "A")
    left, right = figure.axes[:2]
    assert left.get_ylim() == right.get_ylim()
    f = dataset["f"].values
    largest = dataset["largest_cluster_fraction_mean"].sel(sample="A", N=100).values
    drawn = right.containers[0].lines[0].get_xdata()
    assert set(np.round(drawn, 6)) <= set(np.round(f[largest >= 0.05], 6))
    assert (largest < 0.05).any(), "the synthetic data should test the cut"


def test_figure07_inset_is_positive_and_needs_enough_seeds(dataset, monkeypatch):
    # the synthetic study has 3 seeds: require all of them, then one more than there are
    monkeypatch.setattr(paper, "MIN_EXPONENT_SEEDS", 3)
    inset = figures.figure07(dataset, "A").axes[0].child_axes[0]
    values = np.concatenate([c.lines[0].get_ydata() for c in inset.containers])
    assert values.size and (values[np.isfinite(values)] > 0).all()
    monkeypatch.setattr(paper, "MIN_EXPONENT_SEEDS", 4)
    inset = figures.figure07(dataset, "A").axes[0].child_axes[0]
    assert sum(c.lines[0].get_xdata().size for c in inset.containers) == 0


def test_figure10_legend_names_the_force_not_the_threshold(dataset):
    labels = [t.get_text() for t in figures.figure10(dataset, "A").axes[0].get_legend().get_texts()]
    assert labels == [r"$F \leq \langle F\rangle$ (weak)", r"$F > \langle F\rangle$ (strong)"]


def test_log_binned_keeps_a_power_law_slope():
    s = np.arange(2, 4097)
    x, y = figures.log_binned(s, s**-2.0)
    slope = np.polyfit(np.log(x), np.log(y), 1)[0]
    assert slope == pytest.approx(-2.0, abs=0.03)
    # bins [2, 4), [4, 8), ... [2048, 4096), and [4096, 4097) cut at the largest size
    assert x.size == 12 and y[0] == pytest.approx((2.0**-2 + 3.0**-2) / 2)


def _with_rigidity(make):
    """synthetic_metrics plus model rigidity curves (shapes only: the rigid cluster collapses
    before the connected one, floppy modes rise towards 3 per grain)."""

    def metrics(n, seed, thresholds, *args, **kwargs):
        ds = make(n, seed, thresholds, *args, **kwargs)
        f = ds["f"].values
        noise = 1.0 + 0.02 * np.cos(29.0 * f + 0.7 * seed)
        curves = {
            "rigid_fraction": 0.95 / (1 + np.exp((f - 0.7) / 0.05)) * noise,
            "rigid_cluster_count": np.round(1 + 5 * np.exp(-((f - 0.7) ** 2) / 0.05)),
            "floppy_modes_per_grain": 3.0 - 2.95 * np.exp(-1.5 * f) * noise,
            "rigid_largest_contact_fraction": 0.9 / (1 + np.exp((f - 0.7) / 0.05)),
        }
        for name, values in curves.items():
            ds[name] = ("f", values, {"units": "1", "long_name": name, "allow_nan": 1})
        return ds

    return metrics


@pytest.fixture(scope="module")
def rigidity_dataset(tmp_path_factory):
    from granet.testing import study

    config = synthetic_config(stop=2.0)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(study, "synthetic_metrics", _with_rigidity(study.synthetic_metrics))
        paths = write_blocks(config, tmp_path_factory.mktemp("rigidity-blocks"))
    return gather(paths, config)


def test_figure_rigidity_draws_rigid_beside_connected_clusters(rigidity_dataset, tmp_path):
    ds = rigidity_dataset
    figure = figures.figure_rigidity(ds, "A")
    left, middle, right = figure.axes[:3]
    # (a) sample A at N = 100 and 50, each a rigid (solid) and a connected (dashed) curve
    assert len(left.containers) == 4
    rigid, connected = left.containers[:2]
    for container, name in ((rigid, "rigid_fraction"), (connected, "largest_cluster_fraction")):
        np.testing.assert_allclose(
            container.lines[0].get_ydata(), ds[f"{name}_mean"].sel(sample="A", N=100).values
        )
    assert rigid.lines[0].get_linestyle() == "-" and connected.lines[0].get_linestyle() == "--"
    assert rigid.lines[0].get_color() == connected.lines[0].get_color()
    # (b), (c): one curve per sample at its largest N
    for ax, name in ((middle, "rigid_fraction"), (right, "floppy_modes_per_grain")):
        assert len(ax.containers) == 2
        np.testing.assert_allclose(
            ax.containers[1].lines[0].get_ydata(), ds[f"{name}_mean"].sel(sample="C", N=100)
        )
    labels = [t.get_text() for t in middle.get_legend().get_texts()]
    assert labels == ["A (N = 100)", "C (N = 100)"]

    written = figures.make_figures(ds, lattice_packing(60, seed=1), tmp_path, formats=("png",))
    assert (tmp_path / "rigidity.png") in written
    assert (tmp_path / "rigidity.png").read_bytes()[:4] == b"\x89PNG"


def test_figure_rigidity_needs_the_rigidity_variables(dataset, tmp_path, packing):
    with pytest.raises(ValueError, match="rigid_fraction_mean"):
        figures.figure_rigidity(dataset, "A")
    written = figures.make_figures(dataset, packing, tmp_path, formats=("png",))
    assert not [path for path in written if path.name.startswith("rigidity")]
