"""The exact diagram distances (granet.study.diagram_matching) against GUDHI, and the diagram
distances of the workflow (per pair of samples, merged by gather) against gather's own."""

from __future__ import annotations

import itertools

import gudhi
import networkx as nx
import numpy as np
import pytest
from gudhi.hera import wasserstein_distance as hera_wasserstein
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.optimize import linear_sum_assignment

from granet.study import diagram_matching
from granet.study.diagram_matching import bottleneck_distance, wasserstein_1_distance
from granet.study.topology import METRICS, reference_distance

#: hera's own relative error when asked for a tight one: the reference of "exact" below
HERA_TIGHT = 1e-10


def _diagram(rng, n, on_line, grid=None):
    """n (birth, death) pairs with birth > death >= 0; a fraction ``on_line`` with death 0 (the
    essential loops of a force network); on a grid of 1/grid, many equal costs."""
    birth = rng.uniform(0.0, 3.0, n)
    death = birth * rng.uniform(0.0, 1.0, n)
    if grid:
        birth = np.round(birth * grid) / grid
        death = np.minimum(np.round(death * grid) / grid, birth)
    death[rng.uniform(size=n) < on_line] = 0.0
    keep = birth > death
    return np.column_stack([birth[keep], death[keep]])


def _cases(seed, count, grid=True):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        on_line = rng.choice([0.0, 0.5, 0.9, 1.0])
        spacing = rng.choice([0, 4, 10]) if grid else 0
        yield tuple(_diagram(rng, rng.integers(0, 40), on_line, spacing) for _ in range(2))


def _half_persistence(point):
    middle = (point[0] + point[1]) / 2
    return max(abs(point[0] - middle), abs(point[1] - middle))


def _cost(p, q):
    return max(abs(p[0] - q[0]), abs(p[1] - q[1]))


def _bottleneck_by_enumeration(first, second):
    """The bottleneck distance by trying every partial matching (small diagrams only)."""
    best = np.inf
    for image in itertools.product(range(-1, len(second)), repeat=len(first)):
        used = [j for j in image if j >= 0]
        if len(used) != len(set(used)):
            continue
        cost = max(
            [_cost(first[i], second[j]) if j >= 0 else _half_persistence(first[i])
             for i, j in enumerate(image)]
            + [_half_persistence(q) for j, q in enumerate(second) if j not in used]
            + [0.0]
        )  # fmt: skip
        best = min(best, cost)
    return best


def _can_match_within(first, second, r):
    """Whether some matching costs at most r everywhere: a perfect matching of the points and
    the diagonal copies of the other diagram's points (GUDHI's graph), by maximum flow."""
    graph = nx.DiGraph()
    for i, p in enumerate(first):
        graph.add_edge("source", ("first", i), capacity=1)
        graph.add_edge(("first diagonal", i), "sink", capacity=1)
        graph.add_edge("diagonal", ("first diagonal", i), capacity=1)
        if _half_persistence(p) <= r:
            graph.add_edge(("first", i), ("first diagonal", i), capacity=1)
        for j, q in enumerate(second):
            if _cost(p, q) <= r:
                graph.add_edge(("first", i), ("second", j), capacity=1)
    for j, q in enumerate(second):
        graph.add_edge("source", ("second diagonal", j), capacity=1)
        graph.add_edge(("second", j), "sink", capacity=1)
        graph.add_edge(("second diagonal", j), "diagonal", capacity=1)
        if _half_persistence(q) <= r:
            graph.add_edge(("second diagonal", j), ("second", j), capacity=1)
    if not len(first) + len(second):
        return True
    return nx.maximum_flow_value(graph, "source", "sink") == len(first) + len(second)


def _bottleneck_by_flow(first, second):
    """The smallest cost at which :func:`_can_match_within` holds, by bisection over the costs."""
    costs = sorted(
        {0.0}
        | {_cost(p, q) for p in first for q in second}
        | {_half_persistence(p) for p in (*first, *second)}
    )
    lo, hi = 0, len(costs) - 1
    while lo < hi:
        mid = (lo + hi) // 2
        if _can_match_within(first, second, costs[mid]):
            hi = mid
        else:
            lo = mid + 1
    return costs[lo]


def test_bottleneck_is_the_exact_value_bit_for_bit():
    for first, second in _cases(1, 120):
        assert bottleneck_distance(first, second) == _bottleneck_by_flow(first, second)


def test_where_gudhis_exact_mode_differs_ours_is_the_optimum():
    """GUDHI's exact mode (e=0) gives the same double on most diagrams, not on all: where it
    differs it is above a matching that exists (e.g. 0.67865... against 0.67766...)."""
    differ = 0
    for first, second in _cases(1, 100, grid=False):
        ours = bottleneck_distance(first, second)
        theirs = gudhi.bottleneck_distance(-first, -second, 0) if first.size + second.size else 0
        if ours != theirs:
            differ += 1
            assert ours < theirs
            assert ours == _bottleneck_by_flow(first, second)
    assert 0 < differ < 10


def test_bottleneck_is_the_best_matching_where_costs_tie():
    rng = np.random.default_rng(8)
    for _ in range(150):
        first, second = (_diagram(rng, rng.integers(0, 6), 0.5, 10) for _ in range(2))
        assert bottleneck_distance(first, second) == _bottleneck_by_enumeration(first, second)
    # here GUDHI's exact mode returns 0.7: its candidate list and its matching test round
    # differently; the best matching sends every point to the diagonal but (1.9, 0.1) -> (2.3, 0.1)
    first = np.array([[2.0, 0.8], [1.4, 0.7], [1.9, 0.1], [0.7, 0.3]])
    second = np.array([[1.6, 1.5], [2.6, 1.8], [2.2, 1.6], [2.3, 0.1]])
    assert bottleneck_distance(first, second) == _bottleneck_by_enumeration(first, second)
    assert bottleneck_distance(first, second) == _half_persistence(first[0])


def test_wasserstein_is_the_exact_optimum_on_both_paths():
    paths = set()
    for first, second in _cases(2, 300):
        expected = hera_wasserstein(-first, -second, order=1.0, internal_p=np.inf, delta=HERA_TIGHT)
        x1, y1 = diagram_matching._points(first)
        x2, y2 = diagram_matching._points(second)
        value, path = diagram_matching._wasserstein(x1, y1, x2, y2)
        paths.add(int(path))
        assert value == pytest.approx(expected, rel=1e-9, abs=1e-12)
        assert wasserstein_1_distance(first, second) == value
        # symmetric
        assert wasserstein_1_distance(second, first) == pytest.approx(value, rel=1e-12, abs=1e-15)
    assert paths == {0, 1}  # through the line and by the dense assignment


def test_wasserstein_line_path_equals_the_dense_assignment():
    rng = np.random.default_rng(3)
    for _ in range(40):
        first, second = (_diagram(rng, rng.integers(5, 60), 0.9) for _ in range(2))
        x1, y1 = diagram_matching._points(first)
        x2, y2 = diagram_matching._points(second)
        line, ok = diagram_matching._line_graph_wasserstein(x1, y1, x2, y2, 0.0)
        assert ok
        dense = diagram_matching._assignment_wasserstein(x1, y1, x2, y2)
        assert line == pytest.approx(dense, rel=1e-12, abs=1e-14)


def test_the_old_wasserstein_values_are_within_hera_s_bound():
    """hera's W1 (relative error 0.01, GUDHI's default) is above the optimum by at most 1 %."""
    for first, second in _cases(4, 100):
        if first.size + second.size:
            old = reference_distance(first, second, "wasserstein_1")
            new = wasserstein_1_distance(first, second)
            assert new * (1 - 1e-12) <= old <= new * 1.01 + 1e-12


def test_force_network_diagram_shapes():
    """Most beta_1 points on death 0, a few off it, ties in birth: the shape of the study's."""
    rng = np.random.default_rng(7)
    for _ in range(10):
        diagrams = []
        for _ in range(2):
            loops = np.column_stack([np.round(rng.gamma(4, 0.2, 300), 3), np.zeros(300)])
            filled = _diagram(rng, 30, 0.0)
            diagrams.append(np.concatenate([loops, filled]))
        first, second = diagrams
        for metric in METRICS:
            value = (bottleneck_distance if metric == "bottleneck" else wasserstein_1_distance)(
                first, second
            )
            if metric == "bottleneck":
                assert value == gudhi.bottleneck_distance(-first, -second, 0)
            else:
                expected = hera_wasserstein(
                    -first, -second, order=1.0, internal_p=np.inf, delta=HERA_TIGHT
                )
                assert value == pytest.approx(expected, rel=1e-9)


def test_empty_and_single_diagrams():
    point = np.array([[3.0, 1.0]])
    empty = np.zeros((0, 2))
    assert bottleneck_distance(empty, empty) == 0.0
    assert wasserstein_1_distance(empty, empty) == 0.0
    assert bottleneck_distance(point, empty) == 1.0
    assert wasserstein_1_distance(empty, point) == 1.0
    assert bottleneck_distance(point, np.array([[3.5, 1.0]])) == 0.5
    with pytest.raises(ValueError, match="finite"):
        bottleneck_distance(np.array([[np.inf, 0.0]]), point)


def _wasserstein_by_full_assignment(first, second):
    """W1 as a plain square assignment: the points of each diagram and the diagonal copies of
    the other's (GUDHI's and hera's graph), solved by scipy."""
    n1, n2 = len(first), len(second)
    size = n1 + n2
    if size == 0:
        return 0.0
    big = 1e9
    cost = np.full((size, size), big)
    for i, p in enumerate(first):
        for j, q in enumerate(second):
            cost[i, j] = _cost(p, q)
        cost[i, n2 + i] = _half_persistence(p)
    for j, q in enumerate(second):
        cost[n1 + j, j] = _half_persistence(q)
    cost[n1:, n2:] = 0.0
    rows, cols = linear_sum_assignment(cost)
    return float(cost[rows, cols].sum())


def _grid_point(pair):
    """(birth, death) on a grid of 0.1 (ties in every cost), death 0 for a third of them."""
    birth, death = pair
    return (birth / 10, max(min(death, birth - 1), 0) / 10)


_grid_diagrams = st.lists(
    st.tuples(st.integers(1, 30), st.integers(-15, 30)).map(_grid_point), max_size=25
)
_float_diagrams = st.lists(
    st.tuples(st.floats(0.01, 3.0), st.floats(0.0, 1.0), st.booleans()).map(
        lambda t: (t[0], 0.0 if t[2] else t[0] * t[1])
    ),
    max_size=25,
)


def _as_diagram(points):
    diagram = np.array(points, dtype=np.float64).reshape(-1, 2)
    return diagram[diagram[:, 0] > diagram[:, 1]]


@settings(max_examples=150, deadline=None)
@given(
    st.one_of(
        st.tuples(_grid_diagrams, _grid_diagrams), st.tuples(_float_diagrams, _float_diagrams)
    )
)
def test_wasserstein_paths_equal_the_plain_assignment(pair):
    """The line path (the path's flow, then the routing of the off-line points over the arcs an
    optimal flow needs, from potentials tightened towards the deficits) and the dense assignment
    (row reduction, each row's edges cheaper than the diagonal) give the optimum of the plain
    square assignment, on ties too."""
    first, second = (_as_diagram(points) for points in pair)
    expected = _wasserstein_by_full_assignment(first, second)
    x1, y1 = diagram_matching._points(first)
    x2, y2 = diagram_matching._points(second)
    dense = diagram_matching._assignment_wasserstein(x1, y1, x2, y2)
    assert dense == pytest.approx(expected, rel=1e-12, abs=1e-12)
    for a, b in (((x1, y1), (x2, y2)), ((x2, y2), (x1, y1))):
        line, ok = diagram_matching._line_graph_wasserstein(*a, *b, 0.0)
        assert ok
        assert line == pytest.approx(expected, rel=1e-12, abs=1e-12)
    assert wasserstein_1_distance(first, second) == pytest.approx(expected, rel=1e-12, abs=1e-12)


def test_wasserstein_line_path_with_as_many_off_line_points_on_both_sides():
    """Equal numbers of off-line points: the diagonal has no deficit and units may pass it."""
    rng = np.random.default_rng(11)
    for _ in range(30):
        loops = [np.column_stack([rng.uniform(0.1, 2.0, 40), np.zeros(40)]) for _ in range(2)]
        filled = [_diagram(rng, 12, 0.0) for _ in range(2)]
        count = min(len(filled[0]), len(filled[1]))
        first, second = (
            np.concatenate([lo, fi[:count]]) for lo, fi in zip(loops, filled, strict=True)
        )
        x1, y1 = diagram_matching._points(first)
        x2, y2 = diagram_matching._points(second)
        line, ok = diagram_matching._line_graph_wasserstein(x1, y1, x2, y2, 0.0)
        assert ok
        expected = _wasserstein_by_full_assignment(first, second)
        assert line == pytest.approx(expected, rel=1e-12, abs=1e-12)


@settings(max_examples=60, deadline=None)
@given(
    st.tuples(
        st.lists(st.tuples(st.integers(1, 30), st.integers(-15, 30)).map(_grid_point), max_size=12),
        st.lists(st.tuples(st.integers(1, 30), st.integers(-15, 30)).map(_grid_point), max_size=12),
    )
)
def test_bottleneck_equals_the_plain_search_where_it_must_raise(pair):
    """The threshold search that goes on from where it was blocked (the reached rows' cheapest
    edges kept in a heap) gives the smallest feasible cost, as the bisection by maximum flow."""
    first, second = (_as_diagram(points) for points in pair)
    assert bottleneck_distance(first, second) == _bottleneck_by_flow(first, second)
