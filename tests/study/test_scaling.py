"""Finite-size scaling estimators: closed forms, exact scaling input, 2D bond percolation."""

from __future__ import annotations

import numpy as np
import pytest

from granet.network.clusters import connected_components
from granet.network.graph import csr_from_edges
from granet.network.percolation import percolation_sweep, percolation_sweep_edges
from granet.network.powerlaw import pooled_power_law
from granet.network.synthetic import periodic_square_packing, square_lattice_bonds
from granet.study.scaling import (
    curve_crossing,
    curves_from_sweeps,
    finite_size_scaling,
    fisher_exponent,
    wrapping_thresholds,
)


def test_crossing_of_two_lines_is_exact():
    f = np.linspace(0.0, 1.0, 11)
    # 2 - 3 f and 0.5 + 0 f cross at f = 0.5; D changes sign between grid points
    assert curve_crossing(f, 2 - 3 * f, np.full(11, 0.5)) == pytest.approx(0.5)
    a, b = 1 - f, 1 - f**2  # cross at f = 0 and 1 only: D = f - f^2 never changes sign
    assert np.isnan(curve_crossing(f, a, b))
    # a crossing off the grid: D = 0.3 - f between f = 0.2 and 0.4
    assert curve_crossing(f, f, np.full(11, 0.3)) == pytest.approx(0.3)


def test_crossing_keeps_the_change_between_the_heaviest_runs():
    f = np.linspace(0.0, 1.0, 101)
    d = np.where(f < 0.62, 0.3, -0.3) * np.exp(-(((f - 0.62) / 0.15) ** 2))
    d[:5] = [0.0, -1e-3, 1e-3, -1e-3, 1e-3]  # tail noise: small runs of both signs
    d[-3:] = [1e-3, -1e-3, 1e-3]
    d[62] = 0.0  # a zero at the crossing is skipped
    crossing = curve_crossing(f, np.zeros(101), d)
    assert 0.61 <= crossing <= 0.63


def test_wrapping_thresholds_of_step_curves():
    f = np.linspace(0.0, 2.0, 201)  # spacing 0.01
    true = np.array([0.5, 1.234, 1.9])
    steps = (f[None, :] < true[:, None]).astype(float)
    np.testing.assert_allclose(wrapping_thresholds(f, steps), true, atol=0.005)
    # increasing curves are mirrored
    np.testing.assert_allclose(wrapping_thresholds(f, 1 - steps), true, atol=0.005)
    with pytest.raises(ValueError, match="extend the grid"):
        wrapping_thresholds(f, (f[None, :] < 2.5).astype(float))
    with pytest.raises(ValueError, match=r"\[0, 1\]"):
        wrapping_thresholds(f, 2 * steps)


def exact_scaling_curves(sizes, f, f_c, inverse_nu, beta_over_nu, gamma_over_nu, shift, z):
    """Per-seed curves that obey the scaling forms exactly: seed k wraps below
    f_c + L^(-1/nu) (shift + z_k); P and chi are L^(-b) F(x) and L^(g) G(x) for every seed."""
    wrapping, largest, chi = [], [], []
    for size in sizes:
        scale = size**-inverse_nu
        threshold = f_c + scale * (shift + z)
        wrapping.append((f[None, :] < threshold[:, None]).astype(float))
        x = (f - f_c) / scale
        p = size**-beta_over_nu * (1.0 / (1.0 + np.exp(2.0 * x)) + 0.1)
        c = size**gamma_over_nu * (np.exp(-(x**2)) + 0.05)
        largest.append(np.repeat(p[None, :], z.size, axis=0))
        chi.append(np.repeat(c[None, :], z.size, axis=0))
    return wrapping, largest, chi


def test_exact_scaling_input_gives_its_exponents_back():
    sizes = [16, 32, 64, 128]
    f = np.linspace(0.4, 1.2, 4001)
    z = np.linspace(-1.0, 1.0, 101)
    curves = exact_scaling_curves(sizes, f, 0.8, 0.75, 0.125, 1.75, 0.3, z)
    result = finite_size_scaling(f, sizes, *curves, n_boot=20)
    assert result.inverse_nu.value == pytest.approx(0.75, abs=2e-3)
    assert result.nu.value == pytest.approx(4 / 3, abs=4e-3)
    assert result.beta_over_nu.value == pytest.approx(0.125, abs=1e-3)
    assert result.gamma_over_nu.value == pytest.approx(1.75, abs=1e-3)
    assert result.critical_threshold_width.value == pytest.approx(0.8, abs=1e-3)
    np.testing.assert_allclose(result.crossing.value, 0.8, atol=2e-3)
    # the pseudo-critical points move as L^(-1/nu): f_L = f_c + 0.3 L^(-3/4)
    np.testing.assert_allclose(
        result.pseudo_critical.value, 0.8 + 0.3 * np.array(sizes) ** -0.75, atol=2e-4
    )
    for name in ("inverse_nu", "beta_over_nu", "gamma_over_nu", "critical_threshold_width"):
        estimate = getattr(result, name)
        assert estimate.low <= estimate.value <= estimate.high, name
    # read at the known f_c, every size sits at x = 0: the same exponents
    at_fc = finite_size_scaling(f, sizes, *curves, evaluate_at=0.8, n_boot=5)
    assert at_fc.beta_over_nu.value == pytest.approx(0.125, abs=1e-3)
    assert at_fc.gamma_over_nu.value == pytest.approx(1.75, abs=1e-3)
    np.testing.assert_allclose(at_fc.largest_fraction.value * np.array(sizes) ** 0.125, 0.6)


def test_bootstrap_is_reproducible_and_seeded():
    sizes = [16, 32, 64]
    f = np.linspace(0.4, 1.2, 801)
    z = np.random.default_rng(0).normal(size=30)
    curves = exact_scaling_curves(sizes, f, 0.8, 0.75, 0.125, 1.75, 0.3, z)
    a = finite_size_scaling(f, sizes, *curves, n_boot=50, seed=3)
    b = finite_size_scaling(f, sizes, *curves, n_boot=50, seed=3)
    c = finite_size_scaling(f, sizes, *curves, n_boot=50, seed=4)
    assert (a.inverse_nu.low, a.inverse_nu.high) == (b.inverse_nu.low, b.inverse_nu.high)
    assert (a.inverse_nu.low, a.inverse_nu.high) != (c.inverse_nu.low, c.inverse_nu.high)
    assert a.inverse_nu.value == c.inverse_nu.value  # the point estimate uses every seed


def test_bad_scaling_input_is_refused():
    f = np.linspace(0.0, 1.0, 11)
    one = [(f[None, :] < np.array([[0.4], [0.6]])).astype(float)]
    ok = one * 2
    with pytest.raises(ValueError, match="two sizes"):
        finite_size_scaling(f, [8], one, one, one)
    with pytest.raises(ValueError, match="distinct"):
        finite_size_scaling(f, [8, 8], ok, ok, ok)
    with pytest.raises(ValueError, match="evaluate_at"):
        finite_size_scaling(f, [8, 16], ok, ok, ok, evaluate_at="peak")
    with pytest.raises(ValueError, match="L = 16.*shape"):
        finite_size_scaling(f, [8, 16], ok, [ok[0], ok[0][:, :5]], ok)
    with pytest.raises(ValueError, match="increasing"):
        finite_size_scaling(f[::-1], [8, 16], ok, ok, ok)


def test_curves_from_sweeps_are_the_sweeps_on_the_grid():
    sweeps = [percolation_sweep(periodic_square_packing(8, seed=s)) for s in range(3)]
    f = np.linspace(0.0, 3.0, 31)
    wrapping, largest, chi = curves_from_sweeps(sweeps, f, kind="x")
    mean, _, _ = curves_from_sweeps(sweeps, f, kind="mean")
    assert wrapping.shape == largest.shape == chi.shape == (3, 31)
    for k, sweep in enumerate(sweeps):
        at = sweep.at(f)
        np.testing.assert_array_equal(wrapping[k], at["wraps_x"].values)
        np.testing.assert_array_equal(largest[k], at["largest_cluster_fraction"].values)
        np.testing.assert_array_equal(chi[k], at["susceptibility"].values)
        np.testing.assert_array_equal(
            mean[k], 0.5 * (at["wraps_x"].values + at["wraps_y"].values.astype(float))
        )
    with pytest.raises(ValueError, match="unknown wrapping kind"):
        curves_from_sweeps(sweeps, f, kind="z")


def test_fisher_exponent_is_the_pooled_mle_of_the_sizes():
    rng = np.random.default_rng(1)
    per_seed = [np.floor(rng.pareto(1.1, 400) + 1).astype(np.int64) for _ in range(5)]
    result = fisher_exponent(per_seed, n_boot=50)
    largest = max(int(s.max()) for s in per_seed)
    counts = np.stack([np.bincount(s, minlength=largest + 1)[1:] for s in per_seed])
    pooled = pooled_power_law(counts, None, n_boot=50)
    assert result.tau.value == pooled.fit.exponent
    assert (result.tau.low, result.tau.high) == (pooled.low, pooled.high)
    assert result.s_min == pooled.fit.s_min and result.n_seeds == 5
    with pytest.raises(ValueError, match="integers >= 1"):
        fisher_exponent([np.array([0, 2])])


#: sizes and seeds of the bond-percolation check (about 6 s of CPU)
BOND_SEEDS = {16: 600, 24: 500, 32: 400, 48: 300, 64: 300, 96: 200}


@pytest.fixture(scope="module")
def bond_percolation():
    """Bond percolation on L x L tori: uniform forces on the bonds, edges where force > f / 2,
    so that the bond probability is p = 1 - f / 2 and the exact threshold is f_c = 1 (p_c = 1/2).
    Returns the grid, the per-size curves (R = mean of the x and y wrap flags) and the finite
    clusters of each seed of the largest size at f_c."""
    f = np.linspace(0.6, 1.4, 401)
    curves = ([], [], [])
    finite = []
    largest = max(BOND_SEEDS)
    for size, n_seeds in BOND_SEEDS.items():
        position, first, second, box = square_lattice_bonds(size)
        rng = np.random.default_rng([0, size])
        sweeps = []
        for _ in range(n_seeds):
            force = rng.random(first.size)
            sweeps.append(
                percolation_sweep_edges(size * size, first, second, force, 0.5, position, box)
            )
            if size == largest:
                keep = force > 0.5
                graph = csr_from_edges(size * size, first[keep], second[keep])
                finite.append(connected_components(graph).finite_sizes)
        for store, array in zip(curves, curves_from_sweeps(sweeps, f, kind="mean"), strict=True):
            store.append(array)
    return f, curves, finite


def test_bond_percolation_exponents_are_recovered(bond_percolation):
    # 99% percentile intervals: over six independent sets of seeds of this design, every exact
    # value fell inside them (one of 30 fell outside the 95% ones: the crossing of the two
    # largest sizes, the noisiest estimate). The widths are bounded too, so that the check
    # cannot pass on a uselessly wide interval.
    f, curves, _ = bond_percolation
    result = finite_size_scaling(f, list(BOND_SEEDS), *curves, n_boot=400, confidence=0.99)
    exact = {
        "inverse_nu": (0.75, 0.2),
        "nu": (4 / 3, 0.4),
        "beta_over_nu": (5 / 48, 0.06),
        "gamma_over_nu": (43 / 24, 0.5),
        "critical_threshold": (1.0, 0.2),
        "critical_threshold_width": (1.0, 0.02),
    }
    for name, (value, widest) in exact.items():
        estimate = getattr(result, name)
        assert estimate.contains(value), (name, estimate)
        assert estimate.high - estimate.low < widest, (name, estimate)
    # every successive crossing within 0.05 of f_c = 1
    np.testing.assert_allclose(result.crossing.value, 1.0, atol=0.05)


def test_bond_percolation_fisher_exponent(bond_percolation):
    # at L = 96 the discrete MLE (s_min by the KS rule, about 4) gives tau = 2.08-2.12 over six
    # seed sets, 0.03-0.07 above 187/91 = 2.055: corrections to scaling of n(s) at small s,
    # which a cut-off at large s does not remove. The bound allows for them.
    _, _, finite = bond_percolation
    result = fisher_exponent(finite, n_boot=300)
    assert abs(result.tau.value - 187 / 91) < 0.1
    assert result.tau.high - result.tau.low < 0.1
    assert result.n_tail > 1000
