"""Packing-like inputs for the network tests: synthetic lattice packings written as real files."""

from __future__ import annotations

import pytest

from granet.io import write_packing
from granet.network.synthetic import lattice_packing


@pytest.fixture(scope="session")
def packing_file(tmp_path_factory):
    """A 400-grain packing file (jittered triangular lattice, walls, Exp(1) forces)."""
    path = tmp_path_factory.mktemp("packings") / "lattice-400.nc"
    write_packing(lattice_packing(400, seed=11), path)
    return path


@pytest.fixture(scope="session")
def packing_files(tmp_path_factory):
    """Three packing files of different sizes and seeds."""
    folder = tmp_path_factory.mktemp("packings-many")
    paths = []
    for n_bulk, seed in ((120, 1), (300, 2), (700, 3)):
        path = folder / f"lattice-{n_bulk}-{seed}.nc"
        write_packing(lattice_packing(n_bulk, seed=seed), path)
        paths.append(path)
    return paths


@pytest.fixture(scope="session")
def dem_packing_file(tmp_path_factory):
    """A real jammed packing from the DEM: sample A, 256 bulk grains, seed 0 (about 2 s)."""
    from granet.dem import sample_parameters
    from granet.dem.protocol import simulate_packing

    path = tmp_path_factory.mktemp("dem") / "A-256-0.nc"
    write_packing(simulate_packing(sample_parameters("A"), 256, seed=0), path)
    return path
