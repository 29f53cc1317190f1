"""The paper's operators as laws (hypothesis), against a raster evaluation of the nine-cell table,
and the counter-examples of ALGEBRA.md."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from papercut_compiler.operators import SAFE, combine, fill_of, xor_geometry
from papercut_compiler.regions import GRID, NotOnePiece, as_region, polygons_of

# The paper's table: which of the cells AB, AB_i, AB_o, A_iB, A_oB each operator keeps.
TABLE = {
    "a": (1, 1, 1, 0, 0),
    "b": (1, 0, 0, 1, 1),
    "union": (1, 1, 1, 1, 1),
    "and": (1, 1, 0, 1, 0),
    "over": (1, 1, 1, 0, 1),
    "under": (1, 0, 1, 1, 1),
    "within": (1, 1, 0, 1, 1),
    "without": (1, 1, 1, 1, 0),
}
ALWAYS_ONE_PIECE = ("union", "over", "under", "within", "without")


@st.composite
def designs(draw):
    """A valid paper-cut: a blob (a union of discs and bars) with round and square holes."""
    cx, cy = draw(st.floats(30, 70)), draw(st.floats(30, 70))
    parts = [Point(cx, cy).buffer(draw(st.floats(10, 22)), quad_segs=8)]
    for _ in range(draw(st.integers(0, 3))):
        angle = draw(st.floats(0, 180))
        length, width = draw(st.floats(15, 45)), draw(st.floats(5, 12))
        bar = shapely.affinity.rotate(box(cx, cy - width / 2, cx + length, cy + width / 2), angle, origin=(cx, cy))
        parts.append(bar)
    shape = shapely.union_all(parts, grid_size=GRID)
    holes = []
    for _ in range(draw(st.integers(0, 4))):
        hx, hy, r = draw(st.floats(0, 100)), draw(st.floats(0, 100)), draw(st.floats(1.5, 5))
        hole = Point(hx, hy).buffer(r, quad_segs=4) if draw(st.booleans()) else box(hx - r, hy - r, hx + r, hy + r)
        if shape.buffer(-0.5).contains(hole):
            holes.append(hole)
    design = shapely.difference(shape, shapely.union_all(holes), grid_size=GRID) if holes else shape
    try:
        return as_region(design).polygon
    except NotOnePiece:
        assume(False)


pairs = st.tuples(designs(), designs()).filter(lambda ab: ab[0].intersection(ab[1]).area > 1.0)
SETTINGS = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _pieces(geom) -> int:
    return len(polygons_of(geom))


@SETTINGS
@given(pairs)
def test_five_operators_keep_one_piece(ab):
    a, b = ab
    for op in ALWAYS_ONE_PIECE:
        assert _pieces(combine(op, a, b)) == 1, op


@SETTINGS
@given(pairs)
def test_over_is_swapped_under_and_without_is_swapped_within(ab):
    a, b = ab
    assert combine("over", a, b).symmetric_difference(combine("under", b, a)).area < 1e-6
    assert combine("without", a, b).symmetric_difference(combine("within", b, a)).area < 1e-6


def _raster(geom, xs, ys):
    return shapely.contains_xy(geom, xs, ys)


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(pairs)
def test_vector_operators_agree_with_the_raster_nine_cell_table(ab):
    a, b = ab
    n = 160
    xs, ys = np.meshgrid(np.linspace(0, 100, n), np.linspace(0, 100, n))
    xs, ys = xs.ravel(), ys.ravel()
    A, fA = _raster(a, xs, ys), _raster(fill_of(a), xs, ys)
    B, fB = _raster(b, xs, ys), _raster(fill_of(b), xs, ys)
    Ai, Ao, Bi, Bo = fA & ~A, ~fA, fB & ~B, ~fB
    cells = (A & B, A & Bi, A & Bo, Ai & B, Ao & B)
    # pixels within 1.5 px of any boundary may go either way
    edges = shapely.union_all([a.boundary, b.boundary])
    far = shapely.distance(edges, shapely.points(xs, ys)) > 1.5 * 100 / (n - 1)
    for op, keep in TABLE.items():
        expected = np.zeros_like(A)
        for cell, k in zip(cells, keep, strict=True):
            if k:
                expected |= cell
        got = _raster(combine(op, a, b), xs, ys)
        assert not np.any((got != expected) & far), op


def test_and_can_fall_apart_u_shape_and_bar():
    """ALGEBRA.md: a U-shaped A and a bar B across both arms: A AND B is two pieces."""
    u = shapely.union_all([box(0, 0, 10, 40), box(30, 0, 40, 40), box(0, 0, 40, 10)])
    bar = box(-5, 25, 45, 32)
    assert u.intersection(bar).area > 0
    assert _pieces(combine("and", u, bar)) == 2


def test_xor_counter_example_annulus_over_disc():
    """ALGEBRA.md: B an annulus, A a disc covering fill(B): XOR cuts A's middle off."""
    annulus = Point(50, 50).buffer(30).difference(Point(50, 50).buffer(20))
    disc = Point(50, 50).buffer(35)
    assert _pieces(xor_geometry(disc, annulus, "a", 1.0)) > 1


def test_xor_thickened_edges_restore_two_discs():
    a, b = Point(40, 50).buffer(20), Point(60, 50).buffer(20)
    for side in ("a", "b"):
        result = xor_geometry(a, b, side, 1.5)
        assert _pieces(result) == 1
        assert result.area < a.union(b).area  # the overlap is really cut away


def test_touching_at_a_point_is_two_pieces():
    with_corner = shapely.union(box(0, 0, 10, 10), box(10, 10, 20, 20))
    try:
        as_region(with_corner)
    except NotOnePiece as exc:
        assert len(exc.pieces) == 2
    else:
        raise AssertionError("corner contact taken for one piece")


def test_safe_names_are_the_papers_eight():
    assert SAFE == tuple(TABLE)


def test_region_fill_and_holes():
    poly = Polygon([(0, 0), (10, 0), (10, 10), (0, 10)], [[(2, 2), (4, 2), (4, 4), (2, 4)]])
    r = as_region(poly)
    assert r.fill().area == 100 and r.holes().area == 4


def test_operands_sharing_an_edge_give_area_only():
    """B ∩ fill(A) is a square plus the edge B shares with A: the edge must not reach the union."""
    a = box(0, 0, 10, 10)
    b = shapely.union(box(5, 5, 15, 15), box(10, -5, 15, 5.5))
    assert shapely.intersection(a, b).geom_type == "GeometryCollection"
    for op in TABLE:
        result = combine(op, a, b)
        assert result.geom_type in ("Polygon", "MultiPolygon"), op
    assert _pieces(combine("without", a, b)) == 1
