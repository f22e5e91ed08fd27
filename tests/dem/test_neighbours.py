"""granet.dem.neighbours: Verlet lists against brute force, history carry-over, ordering."""

import numpy as np

from granet.dem.neighbours import build_pairs, carry_history, history_rows, spatial_order


def _brute_force(position, radius, fixed, skin):
    pairs = set()
    n = len(radius)
    for i in range(n):
        for j in range(i + 1, n):
            if fixed[i] and fixed[j]:
                continue
            if np.linalg.norm(position[i] - position[j]) < radius[i] + radius[j] + skin:
                pairs.add((i, j))
    return pairs


def test_pairs_equal_brute_force():
    rng = np.random.default_rng(0)
    n = 400
    position = rng.uniform(0, 15, (n, 2))
    radius = rng.choice([0.5, 7 / 18], n)
    fixed = rng.random(n) < 0.2
    pair_i, pair_j, row_start, count = build_pairs(position, radius, fixed, 0.3, 4)
    found = set(zip(pair_i[:count].tolist(), pair_j[:count].tolist(), strict=True))
    assert found == _brute_force(position, radius, fixed, 0.3)
    assert len(found) == count  # no duplicates
    for i in range(n):  # rows sorted by j, in order of i
        row = pair_j[row_start[i] : row_start[i + 1]]
        assert np.all(np.diff(row) > 0) and np.all(pair_i[row_start[i] : row_start[i + 1]] == i)


def test_sparse_wide_set_stays_linear_in_cells():
    position = np.array([[0.0, 0.0], [1e5, 1e5], [1e5 + 0.9, 1e5]])
    pair_i, pair_j, _, count = build_pairs(position, np.full(3, 0.5), np.zeros(3, bool), 0.2, 4)
    assert count == 1 and (pair_i[0], pair_j[0]) == (1, 2)


def test_history_carried_by_pair_identity():
    n = 5
    old_i = np.array([0, 0, 2, 3])
    old_j = np.array([1, 4, 3, 4])
    old_history = np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0], [7.0, 8.0]])
    old_start, old_rows, old_values = history_rows(n, old_i, old_j, old_history)
    new_i = np.array([0, 1, 2, 3])
    new_j = np.array([4, 2, 3, 4])
    new_start = np.searchsorted(new_i, np.arange(n + 1)).astype(np.int64)
    new_history = np.full((4, 2), np.nan)
    carry_history(old_start, old_rows, old_values, new_start, new_j, new_history)
    assert np.array_equal(new_history, [[3.0, 4.0], [0.0, 0.0], [5.0, 6.0], [7.0, 8.0]])


def test_spatial_order_is_a_permutation_grouping_cells():
    rng = np.random.default_rng(1)
    position = rng.uniform(0, 20, (500, 2))
    order = spatial_order(position, 1.2)
    assert np.array_equal(np.sort(order), np.arange(500))
    steps = np.linalg.norm(np.diff(position[order], axis=0), axis=1)
    shuffled = np.linalg.norm(np.diff(position, axis=0), axis=1)
    assert np.median(steps) < 0.5 * np.median(shuffled)
