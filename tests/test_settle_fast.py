"""The faster verdict (regions.settle) against the code it replaced, on random inputs.

settle counts a many-holed polygon's one core from its rings (cores.one_core) instead of
building and validating it (cores._one_core), finds the islands in a hole with one query per
polygon instead of one test per hole and polygon, and skips a second validity check when
rounding to the grid moved nothing. Each property compares the new path with the old one,
kept here as the reference where the module no longer has it.
"""

from __future__ import annotations

import math

import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPolygon, Point, Polygon, box

from papercut_compiler import regions
from papercut_compiler.cores import MANY_HOLES, _one_core, _star, one_core
from papercut_compiler.regions import (
    GRID,
    _dust_holes,
    is_dust,
    overlay,
    overlay_all,
    polygons_of,
    settle,
)

WIDTH = 0.02


def _old_fill_dust_holes(polys: list, width: float) -> list:
    """regions._fill_dust_holes as it was: a `contains` for every hole and every other polygon."""
    if not any(p.interiors for p in polys):
        return polys
    out, islands_in = [], []
    for poly in polys:
        keep = []
        rings = list(poly.interiors)
        others = [q for q in polys if q is not poly]
        for ring, hole, dust in zip(rings, *_dust_holes(rings, width), strict=True):
            if dust:
                continue
            inside = [q for q in others if hole.contains(q.representative_point())]
            if inside:
                islands_in.append((hole, inside))
            keep.append(ring)
        if len(keep) < len(poly.interiors):
            poly = shapely.set_precision(Polygon(poly.exterior, keep), GRID, mode="pointwise")
        out.append(poly)
    extra = []
    for hole, inside in islands_in:
        rest = overlay("difference", hole, MultiPolygon(inside))
        if all(is_dust(p, width) for p in polygons_of(rest)):
            extra.append(rest)
    if not extra:
        return out
    return polygons_of(regions._clean(overlay_all([MultiPolygon(out), *extra])))


def _old_clean(geom):
    """regions._clean as it was: the rounded geometry's validity always checked."""
    geom = regions.polygonal(geom)
    if not geom.is_valid:
        geom = regions.polygonal(shapely.make_valid(geom))
    rounded = shapely.set_precision(geom, GRID, mode="pointwise")
    return regions.polygonal(rounded if rounded.is_valid else shapely.set_precision(geom, GRID))


def _same(a, b) -> bool:
    return shapely.to_wkb(a) == shapely.to_wkb(b) and shapely.get_precision(a) == shapely.get_precision(b)


@st.composite
def holed_sheets(draw):
    """A sheet with a grid of holes of several shapes (squares, discs, L's, C's with a mouth from
    well above dust to below it), the gaps between them from wide to under dust."""
    n = draw(st.integers(4, 7))
    gap = draw(st.sampled_from([2.0, 0.5, 0.05, 0.025, 0.012]))
    side = (100 - 6 - (n - 1) * gap) / n
    mouth = draw(st.sampled_from([1.0, 0.05, 0.015]))
    holes = []
    for i in range(n):
        for j in range(n):
            x, y = 3 + i * (side + gap), 3 + j * (side + gap)
            shape = draw(st.sampled_from(["square", "disc", "l", "c", "none"]))
            cell = box(x, y, x + side, y + side)
            if shape == "square":
                holes.append(cell)
            elif shape == "disc":
                holes.append(Point(x + side / 2, y + side / 2).buffer(side / 2, quad_segs=4))
            elif shape == "l":
                holes.append(cell.difference(box(x + side / 2, y + side / 2, x + side, y + side)))
            elif shape == "c":
                t = side / 5
                ring = cell.difference(box(x + t, y + t, x + side - t, y + side - t))
                ring = ring.difference(box(x + side - t - 0.1, y + side / 2 - mouth / 2, x + side + 0.1, y + side / 2 + mouth / 2))
                holes.extend(polygons_of(ring))
    return Polygon(box(0, 0, 100, 100).exterior, [h.exterior for h in holes if h.geom_type == "Polygon"])


@settings(derandomize=True, max_examples=40, deadline=None)
@given(holed_sheets())
def test_one_core_is_building_the_core_and_finding_it_valid(sheet):
    for poly in polygons_of(sheet.buffer(0)):
        if len(poly.interiors) < MANY_HOLES:
            continue
        assert one_core(poly, WIDTH) == (_one_core(poly, WIDTH) is not None)
        plain = polygons_of(shapely.buffer(poly, -WIDTH / 2, quad_segs=2))
        assert settle(poly, WIDTH).count == len(plain)


def test_a_c_shaped_hole_with_a_dust_mouth_is_not_one_core():
    # the C is not convex, so it is grown, and it closes round the paper inside it
    c = box(40, 40, 60, 60).difference(box(42, 42, 58, 58)).difference(box(57, 49.995, 61, 50.005))
    holes = [box(5 + 6 * i, 5 + 4 * j, 7 + 6 * i, 7 + 4 * j) for i in range(5) for j in range(5)]
    poly = Polygon(box(0, 0, 100, 100).exterior, [c.exterior, *[h.exterior for h in holes]])
    assert not one_core(poly, WIDTH)
    assert settle(poly, WIDTH).count == 2


@st.composite
def rings(draw):
    """A ring of a valid polygon: the convex hull of random points, or a star-shaped one that
    may bend inwards, in either orientation."""
    k = draw(st.integers(3, 12))
    pts = draw(st.lists(st.tuples(st.floats(-50, 50), st.floats(-50, 50)), min_size=k, max_size=k))
    if draw(st.booleans()):
        poly = shapely.MultiPoint(pts).convex_hull
    else:
        radii = draw(st.lists(st.floats(1, 20), min_size=k, max_size=k))
        poly = Polygon([(r * math.cos(2 * math.pi * i / k), r * math.sin(2 * math.pi * i / k)) for i, r in enumerate(radii)])
    if poly.geom_type != "Polygon" or not poly.is_valid or poly.area < 1e-3:
        return None
    ring = poly.exterior
    return ring if draw(st.booleans()) else shapely.reverse(ring)


def _star_reference(ring) -> bool:
    """The centroid strictly inside every edge's half-plane, edge by edge, by the ring's turn."""
    c = Polygon(ring).centroid
    sign = 1 if ring.is_ccw else -1
    pts = list(ring.coords)
    for (x0, y0), (x1, y1) in zip(pts, pts[1:], strict=False):
        if (x0, y0) == (x1, y1):
            continue
        if sign * ((x1 - x0) * (c.y - y0) - (y1 - y0) * (c.x - x0)) <= 0:
            return False
    return True


@settings(derandomize=True, max_examples=150, deadline=None)
@given(st.lists(rings(), min_size=1, max_size=6))
def test_star_is_the_centroid_inside_every_edge(found):
    found = [r for r in found if r is not None]
    if not found:
        return
    holes = shapely.polygons(found)
    got = _star(holes)
    for ring, hole, star in zip(found, holes, got.tolist(), strict=True):
        assert star == _star_reference(ring), ring.wkt
        hull = hole.convex_hull.area
        if hull - hole.area <= 1e-12 * hull:
            assert star, ring.wkt  # every convex hole is star-shaped about its centroid
        if star:  # and a star-shaped one grows without closing round paper
            for r in (0.01, 1.0, 5.0):
                grown = hole.buffer(r, quad_segs=2)
                assert grown.geom_type == "Polygon" and not grown.interiors


@st.composite
def islands(draw):
    """Paper with holes, some holding an island whose gap to the hole's edge is wide or dust."""
    polys, holes = [], []
    for i in range(draw(st.integers(1, 5))):
        x = 5 + 20 * i
        gap = draw(st.sampled_from([3.0, 0.5, 0.015, 0.005]))
        hole = box(x, 5, x + 10, 15)
        holes.append(hole)
        if draw(st.booleans()):
            polys.append(box(x + gap, 5 + gap, x + 10 - gap, 15 - gap))
        if draw(st.booleans()):
            holes.append(box(x, 20, x + 10, 20 + draw(st.sampled_from([0.01, 2.0]))))  # a slot
    sheet = Polygon(box(0, 0, 20 * len(holes) + 10, 30).exterior, [h.exterior for h in holes])
    if draw(st.booleans()):
        polys.append(box(-20, 0, -5, 30))  # paper outside the sheet too
    return shapely.set_precision(MultiPolygon([sheet, *polys]), GRID)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(islands())
def test_dust_holes_and_their_islands_as_before(paper):
    polys = polygons_of(paper)
    new, old = regions._fill_dust_holes(polys, WIDTH), _old_fill_dust_holes(polys, WIDTH)
    assert len(new) == len(old)
    assert all(_same(a, b) for a, b in zip(new, old, strict=True))


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    st.lists(st.tuples(st.floats(0, 20), st.floats(0, 20), st.floats(0.001, 10)), min_size=1, max_size=6),
    st.sampled_from(["as drawn", "on the grid", "overlaid"]),
)
def test_clean_as_before(discs, how):
    geom = shapely.union_all([Point(x, y).buffer(r, quad_segs=3) for x, y, r in discs])
    if how == "on the grid":
        geom = shapely.set_precision(geom, GRID)
    elif how == "overlaid":
        geom = overlay("difference", box(-5, -5, 35, 35), geom)
    assert _same(regions._clean(geom), _old_clean(geom))


def _tuple_sorted(geom) -> list:
    """polygons_of's order as the tuples' sort gives it (the reference for its numpy path)."""
    parts = [p for p in shapely.get_parts(geom) if p.area > 0]
    return sorted(parts, key=lambda p: (-round(p.area, 9), p.bounds))


@settings(derandomize=True, max_examples=40, deadline=None)
@given(
    st.lists(
        st.tuples(st.integers(0, 6), st.integers(0, 6), st.sampled_from([1.0, 1.0, 2.0, 1e-10, 3e-10])),
        min_size=1,
        max_size=60,
    )
)
def test_polygons_of_order_as_tuples(cells):
    """Many parts (sorted by numpy's lexsort) and few (by tuples): the same order, largest
    first, equal areas (after rounding) by their boxes, equal boxes in input order. Squares on
    a grid repeat areas and boxes; the tiny ones round to the same area."""
    polys = [box(10 * x, 10 * y, 10 * x + s, 10 * y + s) for x, y, s in cells]
    geom = MultiPolygon(polys)
    want = _tuple_sorted(geom)
    got = polygons_of(geom)
    assert [p.wkb for p in got] == [p.wkb for p in want]


def _groups_both_ways(parts, distance: float = 0.0):
    """overlapping_groups as it was: the tree's query with the predicate, every pair tested
    both ways round (the reference for testing each pair once)."""
    import numpy as np

    from papercut_compiler.components import components

    tree = shapely.STRtree(parts)
    if distance > 0:
        i, j = tree.query(parts, predicate="dwithin", distance=distance)
    else:
        i, j = tree.query(parts, predicate="intersects")
    return components(len(parts), np.asarray(i), np.asarray(j))[1]


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    st.lists(
        st.tuples(
            st.integers(0, 8), st.integers(0, 8), st.integers(1, 4), st.integers(1, 4), st.integers(0, 4)
        ),
        min_size=1,
        max_size=40,
    ),
    st.sampled_from([0.0, 0.5, 1.0, 1.0 + 1e-12, 2.0]),
)
def test_overlapping_groups_test_each_pair_once(cells, distance):
    """Boxes on a grid that overlap, share edges or corners, or stand exactly the distance
    apart, some with a hole, some rotated a little, some empty: the same groups as testing
    every pair both ways round."""
    import numpy as np
    from shapely import affinity

    parts = []
    for x, y, w, h, kind in cells:
        g = box(x, y, x + w, y + h)
        if kind == 1 and w > 2 and h > 2:
            g = g.difference(box(x + 1, y + 1, x + w - 1, y + h - 1))
        elif kind == 2:
            g = affinity.rotate(g, 7, origin=(x, y))
        elif kind == 3 and x == 0:
            g = Polygon()
        parts.append(g)
    arr = np.asarray(parts, dtype=object)
    got = regions.overlapping_groups(arr, distance)
    assert got.tolist() == _groups_both_ways(arr, distance).tolist()
    assert not shapely.is_prepared(arr).any()  # prepared for the tests only
