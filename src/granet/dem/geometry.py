"""Geometry of the cells in NumPy: separations by minimum image in a periodic box.

A periodic box is given by its bounds (xlo, xhi, ylo, yhi) [d] (the ``periodic_box`` of a
packing file); ``None`` is a cell that is not periodic. The compiled kernels read the box as a
box array instead (granet.dem.neighbours.box_array).
"""

from __future__ import annotations

import numpy as np


def minimum_image(delta: np.ndarray, box: np.ndarray | None) -> np.ndarray:
    """Separation vectors (..., 2) reduced to their minimum image in a periodic ``box``.

    Formula: ``dx - L_x round(dx / L_x)`` (and the same in y) with ``L_x = xhi - xlo``, the
    shortest of the separations between one disc and the periodic images of the other
    (M. P. Allen & D. J. Tildesley, *Computer Simulation of Liquids*, 2nd ed., section 1.6).
    ``box`` None returns ``delta`` unchanged.
    """
    delta = np.asarray(delta, dtype=np.float64)
    if box is None:
        return delta
    length = np.array([box[1] - box[0], box[3] - box[2]], dtype=np.float64)
    return delta - length * np.round(delta / length)


def pair_distance(position, first, second, box) -> np.ndarray:
    """Distances |x_first − x_second| [d] of the pairs (minimum image in a periodic ``box``)."""
    delta = minimum_image(position[first] - position[second], box)
    return np.hypot(delta[:, 0], delta[:, 1])
