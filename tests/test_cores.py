"""cores.cores: the pieces of paper of a polygon counted from its rings when its holes are far
apart, against the plain erosion of the whole polygon it stands in for."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from papercut_compiler.cores import MANY_HOLES, _one_core, cores
from papercut_compiler.regions import as_region, polygons_of, settle

WIDTH = 0.02


def _plain(poly: Polygon, width: float = WIDTH) -> list:
    return polygons_of(shapely.buffer(poly, -width / 2, quad_segs=2))


def _sheet(holes: list) -> Polygon:
    return Polygon(box(0, 0, 100, 100).exterior, [h.exterior for h in holes])


@st.composite
def hole_grids(draw):
    """A sheet with a grid of square holes; the gaps between them, and to the edge, drawn
    from well above dust down to below it."""
    n = draw(st.integers(4, 9))
    gap = draw(st.sampled_from([2.0, 0.5, 0.05, 0.03, 0.015, 0.0]))
    edge = draw(st.sampled_from([3.0, 0.02]))
    side = (100 - 2 * edge - (n - 1) * gap) / n
    holes = [
        box(edge + i * (side + gap), edge + j * (side + gap), edge + i * (side + gap) + side,
            edge + j * (side + gap) + side)
        for i in range(n)
        for j in range(n)
    ]
    keep = draw(st.lists(st.booleans(), min_size=len(holes), max_size=len(holes)))
    chosen = [h for h, k in zip(holes, keep, strict=True) if k]
    return shapely.union_all(chosen) if gap == 0 and chosen else chosen


@settings(derandomize=True, max_examples=60, deadline=None)
@given(hole_grids())
def test_same_count_as_the_plain_erosion(holes):
    sheet = box(0, 0, 100, 100).difference(holes) if not isinstance(holes, list) else _sheet(holes)
    for poly in polygons_of(sheet):
        got, want = cores(poly, WIDTH), _plain(poly)
        assert len(got) == len(want)
        assert abs(sum(p.area for p in got) - sum(p.area for p in want)) < 1e-6 * poly.area + 1e-6


def test_far_apart_holes_take_the_ring_by_ring_path():
    holes = [box(5 + 6 * i, 5 + 6 * j, 9 + 6 * i, 9 + 6 * j) for i in range(12) for j in range(12)]
    poly = _sheet(holes)
    one = _one_core(poly, WIDTH)
    assert one is not None and one.is_valid
    assert len(one.interiors) == len(holes)
    plain = _plain(poly)
    assert len(plain) == 1
    assert abs(one.area - plain[0].area) < 1e-6


def test_close_holes_fall_back_to_the_erosion():
    # two holes 0.01 mm apart (under the dust width): the neck between them is dust, but the
    # paper stays one piece round them; the check must not decide it from the rings
    holes = [box(5 + 6 * i, 5 + 6 * j, 9 + 6 * i, 9 + 6 * j) for i in range(5) for j in range(5)]
    holes.append(box(9.01, 5, 10, 9))
    poly = _sheet(holes)
    assert _one_core(poly, WIDTH) is None
    assert len(cores(poly, WIDTH)) == len(_plain(poly)) == 1


def test_a_hole_that_closes_round_paper_as_it_grows_is_not_one_core():
    # a C-shaped hole whose mouth (0.01 mm) is under the dust width: the paper inside the C is
    # joined to the sheet only by a neck narrower than dust, so it is a second piece
    c = box(40, 40, 60, 60).difference(box(42, 42, 58, 58)).difference(box(57, 49.995, 61, 50.005))
    holes = [box(5 + 6 * i, 5 + 4 * j, 7 + 6 * i, 7 + 4 * j) for i in range(5) for j in range(5)]
    poly = _sheet([c, *holes])
    assert _one_core(poly, WIDTH) is None
    assert len(cores(poly, WIDTH)) == len(_plain(poly)) == 2
    assert settle(poly, WIDTH).count == 2


def test_an_outline_that_erodes_apart_falls_back():
    # two squares joined by a neck under the dust width, with many holes in each
    left, right = box(0, 0, 40, 40), box(40, 19.995, 80, 20.005).union(box(80, 0, 120, 40))
    holes = [Point(5 + 8 * i, 5 + 8 * j).buffer(1) for i in range(5) for j in range(5)]
    holes += [Point(85 + 8 * i, 5 + 8 * j).buffer(1) for i in range(5) for j in range(5)]
    poly = Polygon(left.union(right).exterior, [h.exterior for h in holes])
    assert len(poly.interiors) >= MANY_HOLES
    assert _one_core(poly, WIDTH) is None
    assert len(cores(poly, WIDTH)) == len(_plain(poly)) == 2


def test_a_tiled_sheet_is_one_region():
    cells = [Point(3 + 2.5 * i, 3 + 2.5 * j).buffer(0.9, quad_segs=3) for i in range(38) for j in range(38)]
    sheet = _sheet(cells)
    assert _one_core(sheet, WIDTH) is not None
    settled = settle(sheet, WIDTH)
    assert settled.count == 1
    region = as_region(sheet, WIDTH)
    assert len(region.polygon.interiors) == len(cells)
    assert np.isclose(region.polygon.area, sheet.area, rtol=1e-4)
