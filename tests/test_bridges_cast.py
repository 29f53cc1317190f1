"""The bridge planner's vectorised measurements give what the plain ones give (seeded,
bounded): `PaperIndex._crossing` (the rays' segments decided in numpy where the orientations
are certain) finds the pairs an `intersects` query of the segment tree finds, on random rays
and on the degenerate ones a stencil casts (vertical and horizontal rays along the edges of
boxes and through their corners); a bridge's two ends measured in one call as each alone."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box

from papercut_compiler.bridge import paper
from papercut_compiler.bridge.paper import PaperIndex


def _pairs(r: np.ndarray, s: np.ndarray) -> list[tuple[int, int]]:
    return sorted(zip(r.tolist(), s.tolist(), strict=True))


def _same_as_the_query(index: PaperIndex, start: np.ndarray, end: np.ndarray) -> None:
    rays = shapely.linestrings(np.stack([start, end], axis=1))
    expected = index.seg_tree.query(rays, predicate="intersects")
    few = paper.FEW
    paper.FEW = 0  # numpy decides however few the rays
    try:
        assert _pairs(*index._crossing(start, end)) == _pairs(*expected)
    finally:
        paper.FEW = few


@settings(derandomize=True, max_examples=40, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    grid=st.sampled_from([0.0, 0.5, 1.0]),  # 0: anywhere; else ray ends on a grid of vertices
    count=st.integers(1, 300),
)
def test_crossing_finds_what_the_intersects_query_finds(seed, grid, count):
    rng = np.random.default_rng(seed)
    sheet = box(0, 0, 40, 30)
    holes = [box(4, 4, 12, 10), box(14.5, 4, 20, 26), Point(30, 15).buffer(6, quad_segs=8)]
    islands = [box(6, 6, 10, 8), Point(30, 15).buffer(3, quad_segs=4)]
    index = PaperIndex([sheet.difference(shapely.union_all(holes)), *islands])
    if grid:
        start = np.round(rng.uniform(0, 40, (count, 2)) / grid) * grid
        axis = rng.integers(0, 2, count)
        step = np.round(rng.uniform(-20, 20, count) / grid) * grid
        end = start.copy()
        end[np.arange(count), axis] += step  # vertical or horizontal, along the boxes' edges
    else:
        start = rng.uniform(-5, 45, (count, 2))
        end = start + rng.normal(0, 10, (count, 2))
    # rays through the outlines' vertices, and ones that stop on them
    verts = np.concatenate([index.seg_a, index.seg_b])
    k = rng.integers(0, len(verts), count // 3 + 1)
    end[: len(k)] = verts[k][: len(end)]
    _same_as_the_query(index, start, end)
    _same_as_the_query(index, end, 2 * end - start)  # from a vertex outwards


@settings(derandomize=True, max_examples=30, deadline=None)
@given(seed=st.integers(0, 2**32 - 1), h=st.sampled_from([0.3, 0.75, 2.0]))
def test_a_bridges_two_ends_measure_as_each_end_alone(seed, h):
    """`_Builder.build` measures both ends' tangents and depths in one call each: every row is
    what the row alone gives."""
    from papercut_compiler.bridge.bulk import depths

    rng = np.random.default_rng(seed)
    sheet = box(0, 0, 40, 30)
    holes = [box(4, 4, 12, 10), Point(30, 15).buffer(6, quad_segs=8)]
    index = PaperIndex([sheet.difference(shapely.union_all(holes)), box(6, 6, 10, 8)])
    k = rng.integers(0, len(index.seg_a), 2)
    f = rng.uniform(0, 1, (2, 1))
    pts = index.seg_a[k] + f * (index.seg_b[k] - index.seg_a[k])  # on the outlines
    owners = index.seg_owner[k]
    turn = rng.uniform(0, 2 * np.pi, 2)
    outs = np.column_stack([np.cos(turn), np.sin(turn)])
    normals = np.column_stack([-outs[:, 1], outs[:, 0]])
    both_t = index.tangents(pts, owners, h)
    both_d = depths(index, pts, owners, outs, normals, h)
    for q in range(2):
        one = slice(q, q + 1)
        assert np.array_equal(both_t[q], index.tangents(pts[one], owners[one], h)[0])
        alone = depths(index, pts[one], owners[one], outs[one], normals[one], h)[0]
        assert both_d[q] == alone or (np.isinf(both_d[q]) and np.isinf(alone))
