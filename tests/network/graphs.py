"""Graphs for the comparisons with networkx: random families and exact known cases."""

from __future__ import annotations

import networkx as nx


def random_graphs(count: int = 12):
    """Random graphs of several families and densities (seeded), for comparisons with networkx."""
    graphs = []
    for seed in range(count):
        kind = seed % 4
        if kind == 0:
            graph = nx.gnm_random_graph(60 + 7 * seed, 70 + 9 * seed, seed=seed)
        elif kind == 1:
            graph = nx.random_geometric_graph(80 + 5 * seed, 0.13, seed=seed)
        elif kind == 2:
            graph = nx.gnp_random_graph(40 + seed, 0.08, seed=seed)
        else:
            graph = nx.random_regular_graph(3, 50 + 2 * seed, seed=seed)
        graphs.append(nx.convert_node_labels_to_integers(graph))
    return graphs


def square_lattice(m: int) -> nx.Graph:
    """m x m square grid, nodes labelled row by row."""
    return nx.convert_node_labels_to_integers(nx.grid_2d_graph(m, m), ordering="sorted")


def triangular_rhombus(m: int) -> nx.Graph:
    """m x m rhombus of the triangular lattice: (a, b) ~ (a+1, b), (a, b+1), (a+1, b-1)."""
    graph = nx.Graph()
    graph.add_nodes_from(range(m * m))
    for a in range(m):
        for b in range(m):
            for da, db in ((1, 0), (0, 1), (1, -1)):
                aa, bb = a + da, b + db
                if 0 <= aa < m and 0 <= bb < m:
                    graph.add_edge(a * m + b, aa * m + bb)
    return graph


def sierpinski_gasket(generation: int) -> nx.Graph:
    """Graph of the Sierpinski gasket: corners of the smallest triangles, joined along their edges.

    Generation g has (3^(g+1) + 3) / 2 nodes and diameter 2^g.
    """
    edges = set()

    def subdivide(a, b, c, level):
        if level == 0:
            for u, v in ((a, b), (b, c), (a, c)):
                edges.add((min(u, v), max(u, v)))
            return
        ab = ((a[0] + b[0]) // 2, (a[1] + b[1]) // 2)
        bc = ((b[0] + c[0]) // 2, (b[1] + c[1]) // 2)
        ac = ((a[0] + c[0]) // 2, (a[1] + c[1]) // 2)
        subdivide(a, ab, ac, level - 1)
        subdivide(ab, b, bc, level - 1)
        subdivide(ac, bc, c, level - 1)

    side = 2**generation
    subdivide((0, 0), (side, 0), (0, side), generation)
    graph = nx.Graph()
    graph.add_edges_from(edges)
    return nx.convert_node_labels_to_integers(graph, ordering="sorted")


def graph_from_pairs(n: int, pairs) -> nx.Graph:
    """Simple graph on 0..n-1 from a list of (a, b) pairs (self pairs dropped)."""
    graph = nx.Graph()
    graph.add_nodes_from(range(n))
    graph.add_edges_from((a, b) for a, b in pairs if a != b)
    return graph


def small_graph_cases():
    """Hypothesis strategy: (n, pairs) for graphs of 1..90 vertices and up to 3n edges."""
    from hypothesis import strategies as st

    return st.integers(min_value=1, max_value=90).flatmap(
        lambda n: st.tuples(
            st.just(n),
            st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=3 * n),
        )
    )
