"""Packing files for the network benchmarks: synthetic lattice packings of any size.

Until DEM packings of every size exist, the benchmarks run on
:func:`granet.network.synthetic.lattice_packing` (jittered triangular lattice, ~2% vacancies,
mean degree 3.8, walls of grains, Exp(1) normal forces), written as real packing files so that
reading and validation are part of what is timed.
"""

from __future__ import annotations

from pathlib import Path

from granet.io import write_packing
from granet.network.synthetic import lattice_packing


def packing_file(n_bulk: int, folder: str | Path, seed: int = 0) -> Path:
    """Write (once) and return the path of a synthetic packing of ``n_bulk`` bulk grains."""
    folder = Path(folder)
    path = folder / f"lattice-{n_bulk}-seed{seed}.nc"
    if not path.exists():
        write_packing(lattice_packing(n_bulk, seed=seed), path)
    return path
