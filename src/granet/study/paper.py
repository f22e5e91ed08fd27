"""The numbers of Arévalo, Zuriguel & Maza (2007) that the study reads, each with its section and
the words that state it, and how those words are read: the one home of every such value.

A :class:`PaperValue` is one number of the paper. Its ``half_width`` is our reading of the
paper's words ("around 1.9", "near 1"): the range the fidelity report accepts is the value ±
``half_width`` (:attr:`PaperValue.reading_range`). :mod:`granet.study.fidelity` builds its claims
from these values, the calibration study scores those claims, and :mod:`granet.figures.paper`
draws its reference slope from :data:`NODE_FRACTION_SLOPE`; none of them writes a value again.

Numbers the study chooses itself (fit windows, seed counts, the reading of a sign) are not the
paper's and live with the code that uses them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

__all__ = [
    "CLUSTER_EXPONENT",
    "CLUSTER_EXPONENT_MINIMUM",
    "CLUSTER_SIZE_PEAK",
    "CLUSTER_THRESHOLD",
    "DEGREE_2_TO_4_SHARE",
    "DEGREE_MODE",
    "FRACTAL_DIMENSION",
    "GEODESIC_PEAK",
    "LARGEST_CLUSTER_DROP",
    "LARGEST_CLUSTER_GONE",
    "NODE_FRACTION_SLOPE",
    "NO_TRIANGLES_BEYOND",
    "PAPER_VALUES",
    "PaperValue",
    "RANGE_DECIMALS",
    "WEAK_NETWORK_SHARE",
]

#: decimals of the ends of a reading range: the ends are decimal numbers (1.9 ± 0.05 reads
#: 1.85 – 1.95), so they are rounded to the double nearest that decimal, not left one bit off it
RANGE_DECIMALS = 9


@dataclass(frozen=True)
class PaperValue:
    """One number of the paper and how its words are read.

    Parameters
    ----------
    value : the number as the paper states it (a share as a fraction: 95 % is 0.95).
    section : the paper's section that states it ("3.3").
    quote : the paper's words (ellipses and bracketed words are ours).
    half_width : our reading of the words, ≥ 0: the range accepted is value ± half_width
        (0 for an exact statement such as "k = 3").

    Raises
    ------
    ValueError when the value or the half-width is not a finite number, the half-width is
    negative, or the section or the quote is empty.
    """

    value: float
    section: str
    quote: str
    half_width: float = 0.0

    def __post_init__(self) -> None:
        for name in ("value", "half_width"):
            number = getattr(self, name)
            if isinstance(number, bool) or not isinstance(number, (int, float)):
                raise ValueError(f"paper value: {name} must be a number, got {number!r}")
            if not math.isfinite(number):
                raise ValueError(f"paper value: {name} must be finite, got {number!r}")
        if self.half_width < 0:
            raise ValueError(f"paper value: half_width must be >= 0, got {self.half_width!r}")
        if not self.section or not self.quote:
            raise ValueError("paper value: the section and the quote must not be empty")

    @property
    def reading_range(self) -> tuple[float, float]:
        """(value − half_width, value + half_width), each end rounded to
        :data:`RANGE_DECIMALS` decimals: the closed range of the fidelity report's verdict."""
        low = round(self.value - self.half_width, RANGE_DECIMALS)
        high = round(self.value + self.half_width, RANGE_DECIMALS)
        return float(low), float(high)


# section 3.1: the degree distribution
DEGREE_MODE = PaperValue(3.0, "3.1", "In all the cases the maximum P(k) is found for k = 3")
#: read to the nearest 5 %
DEGREE_2_TO_4_SHARE = PaperValue(
    0.95, "3.1", "around 95% of the particles present values of k between 2 and 4", 0.025
)

# section 3.2: distances
GEODESIC_PEAK = PaperValue(1.0, "3.2", "The peak [of l*] near f/<F> = 1", 0.1)

# section 3.3: the nodes and the largest cluster
#: the nodes/N slope of Fig. 5, also the reference line of the figure
NODE_FRACTION_SLOPE = PaperValue(
    1.9,
    "3.3",
    "The number of nodes in the network decays exponentially, the line in both figures has "
    "slope 1.9, as the force threshold is increased beyond f/<F> = 1",
    0.05,
)
LARGEST_CLUSTER_DROP = PaperValue(
    1.0, "3.3", "The largest cluster size dramatically drops in the vicinity of f/<F> = 1", 0.1
)
#: the f/<F> beyond which the largest cluster is "almost zero" (where the statement is read)
LARGEST_CLUSTER_GONE = PaperValue(
    1.5, "3.3", "[the largest cluster] is almost zero beyond f/<F> ≃ 1.5"
)

# section 3.4: clusters
#: the threshold of the cluster-size distribution n(s, 1.2) (Fig. 6)
CLUSTER_THRESHOLD = PaperValue(1.2, "3.4", "n(s, 1.2)")
#: |α| of n(s, 1.2) ∝ s^α
CLUSTER_EXPONENT = PaperValue(
    1.9,
    "3.4",
    "n(s, 1.2) ... In logarithmic scale it can be fitted by a line whose slope, in this case "
    "is around 1.9",
    0.05,
)
CLUSTER_SIZE_PEAK = PaperValue(1.2, "3.4", "a peak [of <s>] around f/<F> ≃ 1.2", 0.1)
CLUSTER_EXPONENT_MINIMUM = PaperValue(
    1.5, "3.4", "accompanied by a minimum in α(f/<F>) around f/<F> = 1.5", 0.1
)

# section 3.5: fractal dimensions (both the mass and the box-counting dimension)
FRACTAL_DIMENSION = PaperValue(
    1.8,
    "3.5",
    "Both dimensions are fairly equal to 1.8 for values of f/<F>, roughly, lower than 1",
    0.05,
)

# section 3.6: loops
#: the f/<F> from which no triangle is left
NO_TRIANGLES_BEYOND = PaperValue(1.5, "3.6", "There are no triangles beyond f/<F> ≥ 1.5")

# section 4: the weak and the strong network
#: read to the nearest 10 %
WEAK_NETWORK_SHARE = PaperValue(
    0.6,
    "4",
    "one 'weak' network composed of small forces and containing around 60% of grains",
    0.05,
)

#: every value above by its name
PAPER_VALUES: dict[str, PaperValue] = {
    "DEGREE_MODE": DEGREE_MODE,
    "DEGREE_2_TO_4_SHARE": DEGREE_2_TO_4_SHARE,
    "GEODESIC_PEAK": GEODESIC_PEAK,
    "NODE_FRACTION_SLOPE": NODE_FRACTION_SLOPE,
    "LARGEST_CLUSTER_DROP": LARGEST_CLUSTER_DROP,
    "LARGEST_CLUSTER_GONE": LARGEST_CLUSTER_GONE,
    "CLUSTER_THRESHOLD": CLUSTER_THRESHOLD,
    "CLUSTER_EXPONENT": CLUSTER_EXPONENT,
    "CLUSTER_SIZE_PEAK": CLUSTER_SIZE_PEAK,
    "CLUSTER_EXPONENT_MINIMUM": CLUSTER_EXPONENT_MINIMUM,
    "FRACTAL_DIMENSION": FRACTAL_DIMENSION,
    "NO_TRIANGLES_BEYOND": NO_TRIANGLES_BEYOND,
    "WEAK_NETWORK_SHARE": WEAK_NETWORK_SHARE,
}
