"""What granet reproduces bit for bit on every machine, and what only to rounding.

The same config and seed give bit-identical arrays on one machine. Across machines:

**Bit-exact everywhere** (compared with ``np.array_equal``):

- the DEM's arrays (positions, velocities, forces, contacts, step counts): the compiled engine
  evaluates +, −, ×, ÷ and √ in a fixed order, without fast-math, so IEEE 754 gives the same bits
  whatever the CPU's vector width;
- everything made of counts and of those arrays by fixed-order arithmetic: the networks at each
  threshold, degrees, clusters, distances, triangles, box counts, mass profiles, Betti numbers,
  node and cluster fractions, packing fraction, pressure, <F>, and their seed means and standard
  errors (numpy's pairwise sums have a fixed order).

**Exact only to rounding** (compared with the relative tolerance :data:`ROUNDING_RTOL`):

- every value that passes through BLAS (``np.dot`` and ``@``, whose summation order depends on
  the kernel OpenBLAS picks for the CPU) or through numpy's transcendental functions
  (``np.log``: numpy dispatches other implementations on AVX-512 machines, which differ by an ulp
  from the AVX2 ones): the fitted dimensions and exponents, their standard errors and fit ranges
  and the seed statistics of those (:data:`ROUNDING_NAMES`), and the distances between
  persistence diagrams (GUDHI's compiled code).

Two values of that class agree when ``|a − b| <= ROUNDING_RTOL · max(|a|, |b|, 1)``. A tolerance
of 1e-12 admits rounding differences (a few ulp, 1e-16 relative, carried through a fit of a
dozen points) and nothing physical: a changed network or a fit range that flips moves a value by
far more. The floor of 1 is there because these quantities are of order one (dimensions,
exponents, distances in units of <F>): where one comes out near zero by cancellation (the slope
of a flat profile), its rounding error is that of its order-one inputs, not of itself.

**Exact only to the maximiser's resolution** (relative tolerance :data:`OPTIMUM_RTOL`): the
maximum-likelihood exponents of the cluster-size distribution (:data:`OPTIMUM_NAMES`: the pooled
estimate and its bootstrap interval). The log-likelihood is flat to rounding over a range of α
near its maximum (a quadratic maximum resolves α only to about the square root of the
likelihood's relative rounding), so an ulp of difference in its logarithms moves the
golden-section maximiser's answer by up to about 1e-7 relative: measured 4.9e-8 between the
dataset committed from another CPU and this machine's rerun of the same packings (the bootstrap
ends; the point estimate agreed bit for bit). 1e-6 admits that and nothing physical (a fit's
statistical error is 1e-3 to 1e-1).

:func:`compare_arrays` applies the rule; the tests and ``granet verify`` (the checks of
:mod:`granet.study.verify`) call it.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

#: relative tolerance for the values that are exact only to rounding
ROUNDING_RTOL = 1e-12

#: a variable whose name contains one of these is exact only to rounding (fits through np.log
#: and BLAS; persistence-diagram distances)
ROUNDING_NAMES = ("dimension", "exponent", "diagram_distance")

#: relative tolerance for the maximisers' outputs (the module docstring)
OPTIMUM_RTOL = 1e-6

#: a variable whose name contains one of these is a maximum-likelihood estimate
OPTIMUM_NAMES = ("cluster_exponent_mle",)


def tolerance(name: str) -> float:
    """The relative tolerance of variable ``name`` across machines: 0 (bit-exact),
    :data:`ROUNDING_RTOL` or :data:`OPTIMUM_RTOL` (the module docstring)."""
    if any(part in name for part in OPTIMUM_NAMES):
        return OPTIMUM_RTOL
    return 0.0 if exact_across_machines(name) else ROUNDING_RTOL


def exact_across_machines(name: str) -> bool:
    """Whether the variable ``name`` is bit-exact on every machine (see the module docstring)."""
    return not any(part in name for part in ROUNDING_NAMES)


@dataclass(frozen=True)
class Comparison:
    """The verdict of :func:`compare_arrays` on one variable."""

    name: str
    exact_expected: bool
    identical: bool
    within_rounding: bool
    max_relative_difference: float
    rtol: float = ROUNDING_RTOL

    @property
    def ok(self) -> bool:
        """True when the values agree as the variable's class demands."""
        return self.identical or (not self.exact_expected and self.within_rounding)

    def describe(self) -> str:
        """One phrase: identical, equal to rounding or DIFFERENT, with the largest difference."""
        if self.identical:
            return "identical"
        largest = f"largest relative difference {self.max_relative_difference:.1e}"
        if self.ok:
            return f"equal to rounding ({largest})"
        kind = "bit-exact" if self.exact_expected else f"rounding, rtol {self.rtol:g}"
        return f"DIFFERENT ({kind} expected; {largest})"


def compare_arrays(name: str, mine, theirs) -> Comparison:
    """Compare two arrays of the variable ``name`` by its class.

    Parameters
    ----------
    name : the variable's name (decides the class, :func:`exact_across_machines`)
    mine, theirs : array-likes; NaN equals NaN, shapes must agree

    Returns
    -------
    :class:`Comparison`: identical (same values, NaN where the other has NaN), within rounding
    (``|a − b| <= rtol · max(|a|, |b|, 1)`` everywhere, rtol = :func:`tolerance` of the name,
    with the same NaN and infinities) and the largest difference relative to
    ``max(|a|, |b|, 1)``.
    """
    a, b = np.asarray(mine), np.asarray(theirs)
    exact = exact_across_machines(name)
    rtol = tolerance(name) if not exact else ROUNDING_RTOL
    if a.shape != b.shape:
        return Comparison(name, exact, False, False, float("inf"), rtol)
    numeric = a.dtype.kind in "fc" or b.dtype.kind in "fc"
    identical = bool(np.array_equal(a, b, equal_nan=numeric))
    if identical:
        return Comparison(name, exact, True, True, 0.0, rtol)
    if not numeric or a.dtype.kind not in "biufc" or b.dtype.kind not in "biufc":
        return Comparison(name, exact, False, False, float("inf"), rtol)
    a, b = a.astype(np.float64), b.astype(np.float64)
    same_kind = (np.isnan(a) == np.isnan(b)).all() and np.array_equal(
        a[np.isinf(a)], b[np.isinf(a)]
    )
    finite = np.isfinite(a) & np.isfinite(b)
    scale = np.maximum(np.maximum(np.abs(a[finite]), np.abs(b[finite])), 1.0)
    relative = np.abs(a[finite] - b[finite]) / scale
    largest = float(relative.max()) if relative.size else 0.0
    if not same_kind:
        largest = float("inf")
    return Comparison(name, exact, False, bool(same_kind) and largest <= rtol, largest, rtol)


def compare_datasets(mine, theirs, names=None) -> list[Comparison]:
    """:func:`compare_arrays` for every data variable the two xarray datasets share (or
    ``names``), ``theirs`` transposed to ``mine``'s dims."""
    if names is None:
        names = [k for k in mine.data_vars if k in theirs.data_vars]
    results = []
    for name in names:
        other = theirs[name]
        if set(other.dims) == set(mine[name].dims):
            other = other.transpose(*mine[name].dims)
        results.append(compare_arrays(name, mine[name].values, other.values))
    return results
