"""components() gives what scipy's connected_components gives (count, and labels numbered in
the order of each component's lowest node), on random graphs and the awkward small ones."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import connected_components

from papercut_compiler.components import components


def _scipy(n, i, j):
    graph = coo_matrix((np.ones(len(i)), (i, j)), shape=(n, n))
    return connected_components(graph, directed=False)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(
    st.integers(1, 60).flatmap(
        lambda n: st.tuples(
            st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=90)
        )
    )
)
def test_components_are_scipys(graph):
    n, edges = graph
    i = np.array([e[0] for e in edges], dtype=np.intp)
    j = np.array([e[1] for e in edges], dtype=np.intp)
    count, labels = components(n, i, j)
    want_count, want = _scipy(n, i, j)
    assert count == want_count
    assert np.array_equal(labels, want)


@pytest.mark.parametrize(
    "n, edges",
    [
        (1, []),
        (5, []),
        (4, [(0, 0), (3, 3)]),
        (6, [(5, k) for k in range(5)]),  # a star on the last node
        (8, [(k, k + 1) for k in range(7)][::-1]),  # a path, edges backwards
        (8, [(7 - k, 6 - k) for k in range(7)]),
        (7, [(0, 6), (6, 1), (1, 5), (5, 2), (2, 4), (4, 3)]),  # a zigzag
    ],
)
def test_components_of_small_graphs(n, edges):
    i = np.array([e[0] for e in edges], dtype=np.intp)
    j = np.array([e[1] for e in edges], dtype=np.intp)
    count, labels = components(n, i, j)
    want_count, want = _scipy(n, i, j)
    assert count == want_count and np.array_equal(labels, want)


def test_a_long_random_graph_and_the_edges_checked():
    rng = np.random.default_rng(7)
    n = 20_000
    i, j = rng.integers(0, n, 15_000), rng.integers(0, n, 15_000)
    count, labels = components(n, i, j)
    want_count, want = _scipy(n, i, j)
    assert count == want_count and np.array_equal(labels, want)
    with pytest.raises(ValueError, match="outside"):
        components(3, [0], [3])
    with pytest.raises(ValueError, match="ends"):
        components(3, [0, 1], [2])
