"""Periodic packings: minimum-image distances in every Euclidean measure of the analysis."""

import numpy as np
import pytest

from granet.io import packing_from_arrays
from granet.network import analyze_packing
from granet.network.fractal import DEFAULT_RADII, boundary_distance, grid_box_counts
from granet.network.graph import bulk_contacts, wrap_into_box

N_SIDE = 20  # half the box (10 d) exceeds the largest radius of the d_M fit range (8 d)


def square_lattice(n=N_SIDE, shift=0.5):
    """n x n touching unit discs on a square lattice in the periodic box [0, n)^2, each disc in
    contact with its four neighbours (those across the boundary through their minimum image)."""
    ix, iy = np.meshgrid(np.arange(n), np.arange(n), indexing="ij")
    position = np.column_stack([ix.ravel(), iy.ravel()]) + shift
    index = (ix * n + iy).ravel()
    right = (((ix + 1) % n) * n + iy).ravel()
    up = (ix * n + (iy + 1) % n).ravel()
    first, second = np.concatenate([index, index]), np.concatenate([right, up])
    rng = np.random.default_rng(3)
    force = rng.uniform(0.5, 1.5, first.size)
    return packing_from_arrays(
        position, np.full(n * n, 0.5), first, second, force, box=(0, n, 0, n)
    )


def lattice_points_within(radius):
    """Integer points (a, b) with a^2 + b^2 <= R^2 (the Gauss circle count), by enumeration."""
    r = int(np.floor(radius))
    a, b = np.meshgrid(np.arange(-r, r + 1), np.arange(-r, r + 1))
    return int(np.count_nonzero(a * a + b * b <= radius * radius))


@pytest.fixture(scope="module")
def lattice_metrics():
    return analyze_packing(square_lattice(), [0.0])


def test_periodic_lattice_mass_profile_is_the_gauss_circle_count(lattice_metrics):
    m = lattice_metrics.isel(f=0)
    usable = DEFAULT_RADII <= N_SIDE / 2
    expected = [lattice_points_within(r) for r in DEFAULT_RADII[usable]]
    # every disc is a centre (no boundary on a torus) up to half the box side
    assert m["mass_profile_centres"].values[usable].tolist() == [N_SIDE**2] * int(usable.sum())
    assert m["mass_profile_centres"].values[~usable].tolist() == [0] * int((~usable).sum())
    np.testing.assert_array_equal(m["mass_profile"].values[usable], expected)
    np.testing.assert_array_equal(m["mass_profile_all"].values[usable], expected)
    assert abs(float(m["mass_dimension"]) - 2.0) < 0.1


def test_periodic_lattice_degree_counts_contacts_across_the_boundary(lattice_metrics):
    m = lattice_metrics.isel(f=0)
    assert float(m["mean_degree"]) == 4.0 == float(m["mean_degree_interior"])
    assert int(m["node_count_interior"]) == N_SIDE**2
    assert int(m["cluster_count"]) == 1


def test_periodic_analysis_does_not_depend_on_where_the_box_is_cut():
    # the same torus with the lattice shifted by 7.25 d (dyadic: the ties at R = 1, 2, 4 stay exact)
    a = analyze_packing(square_lattice(shift=0.5), [0.0, 1.0])
    b = analyze_packing(square_lattice(shift=7.25), [0.0, 1.0])
    for name in ("mass_profile", "mean_degree", "box_count_min", "edge_count"):
        np.testing.assert_array_equal(a[name].values, b[name].values)


def test_without_box_the_lattice_edge_is_a_boundary():
    # the same lattice in a plane: the contacts across the seam go, the edge discs are boundary
    ds = square_lattice().drop_vars("periodic_box")
    position = ds["position"].values
    span = position[ds["contact_i"].values] - position[ds["contact_j"].values]
    ds = ds.isel(contact=np.flatnonzero(np.abs(span).max(axis=1) < 1.5))
    m = analyze_packing(ds, [0.0]).isel(f=0)
    assert float(m["mean_degree"]) < 4.0
    assert int(m["mass_profile_centres"].values[0]) < N_SIDE**2


def test_periodic_boundary_distance_and_grid_boxes():
    box = np.array([0.0, 10.0, 0.0, 6.0])
    position = np.array([[0.5, 0.5], [9.5, 5.5], [5.0, 3.0]])
    np.testing.assert_array_equal(boundary_distance(position, np.zeros((0, 2)), box), [3, 3, 3])
    wall = np.array([[9.8, 0.5]])
    # the wall grain at x = 9.8 is 0.7 d from x = 0.5 through the boundary
    np.testing.assert_allclose(boundary_distance(position, wall, box)[0], 0.7)
    # two discs astride the seam x = 0 == 10 share one box of side 2 on the torus
    pair = np.array([[9.9, 1.0], [0.1, 1.0]])
    assert grid_box_counts(pair, [2.0, 4.0], 4, box).tolist() == [1, 1]
    assert grid_box_counts(pair, [2.0, 4.0], 4).tolist() == [2, 2]  # 9.8 d apart in a plane
    far = np.array([[0.1, 1.0], [5.0, 1.0]])
    assert grid_box_counts(far, [2.0], 4, box).tolist() == [2]


def test_positions_are_wrapped_into_the_box():
    box = np.array([0.0, 4.0, -2.0, 2.0])
    wrapped = wrap_into_box(np.array([[-0.5, 2.5], [4.0, -2.0], [-1e-17, 0.0]]), box)
    assert np.all((wrapped[:, 0] >= 0) & (wrapped[:, 0] < 4))
    assert np.all((wrapped[:, 1] >= -2) & (wrapped[:, 1] < 2))
    np.testing.assert_allclose(wrapped[:2], [[3.5, -1.5], [0.0, -2.0]])
    ds = square_lattice(n=6, shift=-0.25)
    contacts = bulk_contacts(ds)
    assert contacts.position.min() >= 0 and contacts.position.max() < 6


def test_periodic_mass_profile_matches_brute_force_minimum_image_counts():
    from granet.io import minimum_image
    from granet.network.fractal import CellList, euclidean_mass_profile

    rng = np.random.default_rng(11)
    box = np.array([-3.0, 17.0, 2.0, 15.0])  # 20 x 13: cells of unequal sides, reach <= 6.5
    position = rng.uniform([box[0], box[2]], [box[1], box[3]], (400, 2))
    label = rng.integers(-1, 3, 400)
    radii = np.array([0.5, 1.0, 2.0, 4.0, 6.5, 9.0])
    boundary = boundary_distance(position, np.zeros((0, 2)), box)
    same, every, centres = euclidean_mass_profile(
        CellList(position, 2.0, box), label, boundary, radii
    )
    delta = minimum_image(position[:, None, :] - position[None, :, :], box)
    distance = np.hypot(delta[..., 0], delta[..., 1])
    node = label >= 0
    for r, radius in enumerate(radii):
        if radius > 6.5:
            assert centres[r] == 0 and np.isnan(same[r])
            continue
        within = (distance <= radius) & node[None, :] & node[:, None]
        assert centres[r] == node.sum()
        assert every[r] == within.sum() / node.sum()
        assert same[r] == (within & (label[:, None] == label[None, :])).sum() / node.sum()
