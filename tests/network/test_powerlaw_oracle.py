"""granet.network.powerlaw against independent implementations.

The Hurwitz zeta against :func:`scipy.special.zeta`; the discrete MLE and the KS choice of s_min
against the ``powerlaw`` package (J. Alstott, E. Bullmore & D. Plenz, PLoS ONE 9, e85777, 2014),
used only as an oracle here; the MLE also against a 30-digit root of its score equation (mpmath).

Samples are discrete power laws p(s) = s^-alpha / zeta(alpha, s_min) drawn by
``numpy.random.Generator.zipf`` (p(k) = k^-alpha / zeta(alpha), k >= 1) kept at s >= s_min,
from generators seeded by the case, so every run sees the same samples.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest
from scipy import special

from granet.network.powerlaw import (
    ALPHA_BRACKET,
    choose_s_min,
    fit_discrete_power_law,
    hurwitz_zeta,
)

powerlaw = pytest.importorskip("powerlaw")  # a test tool (the oracle), not a granet dependency

#: Nelder-Mead tolerance (xatol = fatol) that powerlaw 2.0's Distribution.fit passes to
#: scipy.optimize.minimize: its alpha is good to about this much
POWERLAW_TOL = 1e-4
#: granet's golden section stops at a bracket of 1e-10, but ln L is flat to rounding over a
#: wider range: measured within 9e-8 of the exact maximiser (test below), so allow 1e-6
GRANET_TOL = 1e-6
#: powerlaw's alpha range: its default [0, 3] would flag steep tails as noise; granet searches
#: ALPHA_BRACKET = (1.0001, 8)
RANGES = {"alpha": [1.0, ALPHA_BRACKET[1]]}


def _tail_sample(rng, alpha, n, s_min):
    """n draws of the discrete power law with exponent alpha from s_min on."""
    out = np.empty(0, dtype=np.int64)
    while out.size < n:
        drawn = rng.zipf(alpha, size=4 * n)
        out = np.concatenate([out, drawn[drawn >= s_min]])
    return out[:n]


def _headed_sample(rng, alpha, n, s_star):
    """30 % of the draws uniform on 1..s_star-1, the rest a power law from s_star: a tail that
    starts at s_star, for the KS rule to find (all of it a power law when s_star = 1)."""
    n_head = int(0.3 * n) if s_star > 1 else 0
    head = rng.integers(1, s_star, size=n_head) if n_head else np.empty(0, dtype=np.int64)
    return np.concatenate([head, _tail_sample(rng, alpha, n - n_head, s_star)])


def _powerlaw_fit(sample, xmin):
    """powerlaw's fit with ``xmin`` fixed (a number) or chosen in a range, and its power law."""
    with warnings.catch_warnings():
        # its notes on small xmin; at a steep tail from s_min = 1 its start 1 + n / sum ln s
        # lies above the range and scipy warns that it is moved inside
        warnings.simplefilter("ignore")
        fit = powerlaw.Fit(
            sample,
            discrete=True,
            estimate_discrete=False,
            xmin=xmin,
            parameter_ranges=RANGES,
            verbose=0,
        )
        return fit, fit.power_law


def test_hurwitz_zeta_against_scipy():
    # measured: within 8.7e-16 relative of scipy.special.zeta on this grid (and within 6.6e-16
    # for alpha in 1.0001..10, q up to 5000), so the hand-written sum, which compiled code
    # needs (scipy cannot be called from numba's nopython mode), stays
    alphas = np.linspace(1.05, 6.0, 100)
    qs = np.unique(np.concatenate([np.arange(1, 51), np.geomspace(1, 500, 60).round()]))
    qs = np.concatenate([qs, [1.5, 2.25, 7.7, 123.4]])
    ours = np.array([[hurwitz_zeta(a, q) for q in qs] for a in alphas])
    reference = special.zeta(alphas[:, None], qs[None, :])
    np.testing.assert_allclose(ours, reference, rtol=5e-15, atol=0)


_FIXED = [(a, n, s) for a in (1.8, 2.2, 2.7, 3.5) for n in (200, 2000, 20000) for s in (1, 3, 10)]


@pytest.mark.parametrize(("alpha", "n", "s_min"), _FIXED)
def test_discrete_mle_at_a_fixed_s_min_against_powerlaw(alpha, n, s_min):
    # powerlaw with estimate_discrete=False maximises the same exact likelihood
    # -alpha sum ln s - n ln zeta(alpha, s_min) by Nelder-Mead; measured |difference| <= 4.6e-5
    rng = np.random.default_rng([int(10 * alpha), n, s_min])
    sample = _tail_sample(rng, alpha, n, s_min)
    sizes, counts = np.unique(sample, return_counts=True)
    ours = fit_discrete_power_law(sizes, counts, s_min)
    _, oracle = _powerlaw_fit(sample, s_min)
    assert not oracle.noise_flag
    assert ours.n_tail == n
    assert abs(ours.exponent - oracle.alpha) <= POWERLAW_TOL + GRANET_TOL


@pytest.mark.parametrize(("alpha", "n", "s_min"), _FIXED[::4])
def test_discrete_mle_against_the_root_of_its_score_equation(alpha, n, s_min):
    # d ln L / d alpha = 0  <=>  mean ln s = -zeta'(alpha, s_min) / zeta(alpha, s_min): its root
    # at 30 digits, and the observed information n d^2 ln zeta / d alpha^2 for the error
    mp = pytest.importorskip("mpmath")
    rng = np.random.default_rng([int(10 * alpha), n, s_min])
    sizes, counts = np.unique(_tail_sample(rng, alpha, n, s_min), return_counts=True)
    ours = fit_discrete_power_law(sizes, counts, s_min)
    with mp.workdps(30):
        mean_log = mp.fsum(int(c) * mp.log(int(s)) for s, c in zip(sizes, counts, strict=True)) / n
        exact = mp.findroot(
            lambda a: mean_log + mp.zeta(a, s_min, 1) / mp.zeta(a, s_min), mp.mpf(ours.exponent)
        )
        information = n * mp.diff(lambda a: mp.log(mp.zeta(a, s_min)), exact, 2)
        stderr = 1 / mp.sqrt(information)
    assert abs(ours.exponent - float(exact)) < GRANET_TOL
    # central differences with h = 1e-4 on a double ln zeta: measured within 4.1e-7 relative
    assert ours.stderr == pytest.approx(float(stderr), rel=1e-5)


def _ks_sides(sample, alpha, s_min):
    """max over the observed tail sizes s of |F_n - F| just below s (the left limit) and at s,
    with powerlaw's model CDF (its ``cdf(x)`` is P(X < x) of the discrete law, so P(X <= s) is
    ``cdf(s + 1)``) and the empirical CDF of the tail."""
    tail = np.sort(sample[sample >= s_min])
    observed = np.unique(tail)
    model = powerlaw.Power_Law(
        xmin=s_min, parameters=[alpha], discrete=True, parameter_ranges=RANGES, verbose=0
    )
    below = np.searchsorted(tail, observed, "left") / tail.size
    up_to = np.searchsorted(tail, observed, "right") / tail.size
    left = np.max(np.abs(below - model.cdf(observed)))
    return left, np.max(np.abs(up_to - model.cdf(observed + 1)))


_HEADED = [(a, n, s) for a in (2.0, 2.5, 3.0) for n in (300, 1000, 3000) for s in (1, 4, 12)]


def test_ks_choice_of_s_min_against_powerlaw():
    """granet's choose_s_min against powerlaw's Fit.find_xmin (Clauset, Shalizi & Newman 2009).

    Both fit alpha at every candidate and keep the candidate of smallest KS distance D (the
    smallest on ties). They differ in two rules:

    - candidates: granet takes the observed sizes with at least ``min_tail`` (50) clusters at
      s >= s_min and at least one observed size above; powerlaw every observed value but the
      largest, however few clusters are above it. Passing powerlaw ``xmin=(1, next + 1)``,
      ``next`` the observed size after granet's last candidate, restricts it to granet's set.
    - D: granet's is sup over the integers s_min..s_max of |F_n(s) - F(s)| with F(s) = P(S <= s),
      i.e. both sides of every step of the empirical CDF (the largest tail size included);
      powerlaw's is max over the observed x of |F_n(x-) - F(x-)|, the left limits only (its
      empirical CDF counts values < x, its model 1 - zeta(alpha, x) normalised is P(X < x)).
      So granet's D >= powerlaw's at the same alpha, and the two can rank close candidates
      differently.

    Checked at every candidate, with both sides computed from powerlaw's model CDF at granet's
    alpha: the exponents agree within the two optimisers' tolerances; granet's D is the larger
    side (measured within 1e-12, allowed 1e-10) and powerlaw's D the left side (within 1e-4:
    its alpha is off by up to 1e-4; measured 2.8e-5). Then granet's choice is the argmin of its
    D, and powerlaw's choice the argmin of the left side up to that 1e-4 (measured: exactly, in
    all 27 samples). The two choices agree in 26 of the 27; the other (alpha 2, n 1000, tail
    from 12) is the D rule: s_min 30 by granet's, 31 by powerlaw's, whose D at 31 (0.0336)
    misses the right side of a step that granet's counts (0.0345 against 0.0340 at 30).
    """
    same = 0
    for alpha, n, s_star in _HEADED:
        rng = np.random.default_rng([int(10 * alpha), n, s_star, 1])
        sample = _headed_sample(rng, alpha, n, s_star)
        sizes, counts = np.unique(sample, return_counts=True)
        chosen = choose_s_min(sizes, counts)
        tail_counts = np.cumsum(counts[::-1])[::-1]
        last = int(np.flatnonzero(tail_counts >= 50)[-1])
        candidates = sizes[: min(last, sizes.size - 2) + 1]
        oracle, _ = _powerlaw_fit(sample, (1, int(sizes[candidates.size]) + 1))
        results = oracle.xmin_fitting_results
        case = (alpha, n, s_star)
        np.testing.assert_array_equal(results["xmins"], candidates, err_msg=str(case))
        assert results["valid_fits"].all(), case
        fits = [fit_discrete_power_law(sizes, counts, int(s)) for s in candidates]
        np.testing.assert_allclose(
            [f.exponent for f in fits],
            results["alphas"],
            rtol=0,
            atol=POWERLAW_TOL + GRANET_TOL,
            err_msg=str(case),
        )
        sides = np.array([_ks_sides(sample, f.exponent, f.s_min) for f in fits])
        ours_d = np.array([f.ks_distance for f in fits])
        np.testing.assert_allclose(ours_d, sides.max(axis=1), rtol=0, atol=1e-10, err_msg=str(case))
        np.testing.assert_allclose(
            results["distances"], sides[:, 0], rtol=0, atol=POWERLAW_TOL, err_msg=str(case)
        )
        assert chosen.s_min == candidates[np.argmin(ours_d)], case
        theirs = int(np.flatnonzero(candidates == oracle.xmin)[0])
        assert sides[theirs, 0] <= sides[:, 0].min() + POWERLAW_TOL, case
        same += int(oracle.xmin == chosen.s_min)
    assert same >= 0.8 * len(_HEADED)
