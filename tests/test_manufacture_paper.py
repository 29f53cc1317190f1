"""The strip rule measured tile by tile (manufacture/paper.py): what the tiles find is what one
window over the whole paper finds (the same parts, widths within r/100), a part across a
tile's edge is found once, pieces that join outside a window are one piece, and a check
after a local edit measures only the windows the edit changed."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box

from papercut_compiler.manufacture import measure, paper
from papercut_compiler.manufacture.rules import REACH, _counts
from papercut_compiler.regions import as_region

LIMIT = 0.8
R = LIMIT / 2


@contextmanager
def tiles(side: float) -> Iterator[None]:
    was = paper.TILE
    paper.TILE = side
    paper.clear()
    try:
        yield
    finally:
        paper.TILE = was
        paper.clear()


def _thin(polygon, side: float) -> list:
    with tiles(side):
        return paper.thin_paper(
            polygon, R, "shapely", lambda p: _counts(p, LIMIT), REACH * LIMIT, "strip test"
        )


def _whole(polygon) -> list:
    """The strip rule's parts as measured on the whole paper at once (before the tiles)."""
    return measure.thin_parts(
        polygon, R, keep=lambda p: _counts(p, LIMIT), tips=REACH * LIMIT, necks=True
    )


def _same(a: list, b: list) -> None:
    assert len(a) == len(b)
    for x, y in zip(a, b, strict=True):
        assert (x.contacts, len(x.pieces)) == (y.contacts, len(y.pieces))
        assert abs(x.width - y.width) <= R / 100
        assert shapely.distance(x.polygon, y.polygon) <= R / 100


def _design(holes: list, square: bool = False):
    shape = (lambda x, y, s: box(x - s, y - s, x + s, y + s)) if square else None
    shape = shape or (lambda x, y, s: Point(x, y).buffer(s, quad_segs=6))
    cuts = shapely.union_all([shape(x, y, s) for x, y, s in holes])
    return as_region(shapely.difference(box(8, 8, 112, 82), cuts), 0.02).polygon


hole = st.tuples(st.floats(12, 108), st.floats(12, 78), st.floats(0.5, 4.0))


@settings(derandomize=True, max_examples=25, deadline=None)
@given(st.lists(hole, min_size=3, max_size=25))
def test_tiles_find_what_the_whole_paper_shows(holes):
    polygon = _design(holes)
    small = _thin(polygon, 15.0)
    _same(small, _thin(polygon, 1000.0))
    _same(small, _whole(polygon))


def _frame_with_waist(depth: float):
    """A frame around a large hole, narrowed at one place by two facing notches: the two
    sides of the waist are one piece of the paper, joined all round the frame."""
    notches = [box(58, 9, 62, depth), box(59, 13.2, 61, 17)]
    g = shapely.difference(
        box(10, 10, 110, 90), shapely.union_all([box(16, 16, 104, 84), *notches])
    )
    return as_region(g, 0.02).polygon


def test_pieces_that_join_outside_a_window_are_one_piece(monkeypatch):
    polygon = _frame_with_waist(12.8)
    whole = _whole(polygon)
    assert [(t.contacts, len(t.pieces)) for t in whole] == [(2, 1)]
    _same(_thin(polygon, 20.0), whole)
    # the window of the waist sees two pieces: told they are two, it reports two
    monkeypatch.setattr(paper._Classes, "labels", lambda self, pieces: list(range(len(pieces))))
    assert [len(t.pieces) for t in _thin(polygon, 20.0)] == [2]


def _bar_on_disc(x: float, width: float):
    """A bar that a disc's top vertex meets 2 µm deep, across 0.04 mm (test_repair_missed_neck)."""
    disc = Point(x, 40).buffer(2.1289, quad_segs=8)
    return as_region(shapely.union(disc, box(x - width / 2, 42.127, x + width / 2, 60))).polygon


@pytest.mark.parametrize("x", [60.0, 68.0, 68.5, 69.0])
def test_a_short_neck_is_found_in_any_tile(x):
    # at a tile's edge (tiles of 20 mm start at the paper's corner, x = 8) or inside one
    polygon = _bar_on_disc(x, 3.0)
    whole = _whole(polygon)
    assert [(len(t.pieces), round(t.width, 3)) for t in whole] == [(2, 0.039)]
    assert whole[0].location == pytest.approx((x, 42.127), abs=0.002)
    _same(_thin(polygon, 20.0), whole)
    _same(_thin(polygon, 1000.0), whole)


def test_a_short_neck_beside_a_part_that_reports_it_is_not_found_again():
    # a bar 1 mm wide: the slivers at its corners meet both pieces, measured across the neck
    whole = _whole(_bar_on_disc(60.0, 1.0))
    assert [(len(t.pieces), round(t.width, 3)) for t in whole] == [(2, 0.039)] * 2
    assert all(t.polygon.area > 0.01 for t in whole)


def test_a_long_strip_across_tiles_is_found_once(monkeypatch):
    # a strip of paper 0.5 mm wide and 60 mm long between two slots, across three tiles
    slots = [box(20, 40, 80, 43), box(20, 43.5, 80, 46)]
    polygon = as_region(
        shapely.difference(box(8, 8, 112, 82), shapely.union_all(slots)), 0.02
    ).polygon
    whole = _whole(polygon)
    assert len(whole) == 1 and abs(whole[0].width - 0.5) < 0.01
    seen = []
    measured = paper._window

    def window(polygon, cell, halo, *rest):
        if rest[-1] is None:  # not measured again with its pieces labelled
            seen.append((cell, halo))
        return measured(polygon, cell, halo, *rest)

    monkeypatch.setattr(paper, "_window", window)
    _same(_thin(polygon, 20.0), whole)
    # the tiles it crosses grew their windows once, then took it from one window over the
    # whole paper (not each a window as large)
    assert sum(cell is None for cell, _ in seen) == 1
    grown = [cell for cell, halo in seen if cell is not None and halo > 8 * R]
    assert 0 < len(grown) == len(set(grown)) <= paper.GROWTHS * len({c for c, _ in seen})


def test_a_ring_whose_box_corner_is_far_from_it_is_found():
    # a strip of paper 0.5 mm wide round a disc hole, joined to the paper at a gap in the
    # slit outside it: the corner of its box lies in a tile whose window sees nothing of it,
    # and the tiles it crosses take their parts from the whole paper (lost before)
    ring = shapely.difference(Point(60, 60).buffer(51.5, 32), Point(60, 60).buffer(50.5, 32))
    cut = shapely.union_all(
        [Point(60, 60).buffer(50, quad_segs=32), shapely.difference(ring, box(58, 0, 62, 30))]
    )
    polygon = as_region(shapely.difference(box(0, 0, 120, 120), cut), 0.02).polygon
    whole = _whole(polygon)
    assert [(t.contacts, len(t.pieces)) for t in whole] == [(2, 1)]
    for side in (10.0, 20.0):
        _same(_thin(polygon, side), whole)


def test_tiles_after_the_whole_paper_take_their_parts_from_it(monkeypatch):
    # the ring above crosses many tiles that stay unsure: once one has measured the whole
    # paper, the others measure no window of their own (each grew its own before)
    ring = shapely.difference(Point(60, 60).buffer(51.5, 32), Point(60, 60).buffer(50.5, 32))
    cut = shapely.union_all(
        [Point(60, 60).buffer(50, quad_segs=32), shapely.difference(ring, box(58, 0, 62, 30))]
    )
    polygon = as_region(shapely.difference(box(0, 0, 120, 120), cut), 0.02).polygon
    seen = []
    measured = paper._window

    def window(polygon, cell, halo, *rest):
        got = measured(polygon, cell, halo, *rest)
        seen.append((cell, got is not None and got[1].parts is None))
        return got

    monkeypatch.setattr(paper, "_window", window)
    _same(_thin(polygon, 20.0), _whole(polygon))
    assert sum(unsure for _, unsure in seen) > 2
    assert [cell for cell, _ in seen].count(None) == 1 and seen[-1][0] is None


def test_a_design_as_wide_as_two_tiles_has_two_columns_of_them(monkeypatch):
    # no tile starts at the paper's right or upper edge: no part's box can start there
    slots = [box(5, 19, 35, 19.8), box(5, 20.3, 35, 21)]
    polygon = as_region(
        shapely.difference(box(0, 0, 40, 20.5 + 19.5), shapely.union_all(slots)), 0.02
    ).polygon
    cells = set()
    measured = paper._window

    def window(polygon, cell, halo, *rest):
        cells.add(cell)
        return measured(polygon, cell, halo, *rest)

    monkeypatch.setattr(paper, "_window", window)
    _same(_thin(polygon, 20.0), _whole(polygon))
    assert cells <= {(0, 0), (1, 0), (0, 1), (1, 1), None} and len(cells - {None}) == 4


def test_a_window_is_the_paper_within_it(monkeypatch):
    # windows inside the exterior are clipped with a box round the paper for a shell: the
    # same bytes as the paper clipped, for windows inside, across and outside its edge,
    # inside a hole, and across holes
    monkeypatch.setattr(paper, "CHUNK", 3)
    holes = [(15 + 9 * i, 15 + 7 * j, 3.25) for i in range(10) for j in range(9)]
    disc = Point(60, 45).buffer(55, quad_segs=64)  # an exterior of short edges
    outline = shapely.difference(disc, Point(60, 0).buffer(20, quad_segs=16))
    cuts = shapely.union_all([Point(x, y).buffer(s, quad_segs=6) for x, y, s in holes])
    polygon = as_region(shapely.difference(outline, cuts), 0.02).polygon
    polygon = shapely.normalize(shapely.set_precision(polygon, 0.0, mode="pointwise"))
    tiled = paper._Paper(polygon)
    inside = 0
    for x in range(-4, 120, 3):
        for y in range(-14, 104, 5):
            for side in (0.8, 4.0, 13.0):
                clipped = shapely.clip_by_rect(polygon, x, y, x + side, y + side * 0.7)
                got = tiled.clip((x, y, x + side, y + side * 0.7))
                e = tiled.runs
                inside += (
                    shapely.intersects(polygon.envelope, box(x, y, x, y))
                    and not (
                        (e[:, 0] <= x + side)
                        & (e[:, 2] >= x)
                        & (e[:, 1] <= y + side * 0.7)
                        & (e[:, 3] >= y)
                    ).any()
                )
                if clipped.is_empty:
                    assert got is None
                else:
                    assert shapely.to_wkb(got) == shapely.to_wkb(shapely.normalize(clipped))
    assert inside > 300


def test_a_local_edit_measures_only_the_windows_it_changed():
    # square holes 0.5 mm apart in columns: a strip of paper between each two
    holes = [(15 + 9 * i, 15 + 7 * j, 3.25) for i in range(10) for j in range(9)]
    polygon = _design(holes, square=True)
    with tiles(20.0):
        keep = lambda p: _counts(p, LIMIT)  # noqa: E731
        first = paper.thin_paper(polygon, R, "shapely", keep, REACH * LIMIT, "t")
        assert len(first) > 20  # the paper between neighbouring holes is too thin
        windows = len(paper._memo)
        assert windows > 12
        moved = holes.copy()
        moved[40] = (moved[40][0] + 0.3, moved[40][1], moved[40][2])
        edited = _design(moved, square=True)
        again = paper.thin_paper(edited, R, "shapely", keep, REACH * LIMIT, "t")
        new = len(paper._memo) - windows
        # the windows that hold the moved hole, some of them grown for the long strips
        assert 1 <= new <= windows // 3
        paper.clear()
        assert paper.thin_paper(edited, R, "shapely", keep, REACH * LIMIT, "t") == again


def test_the_memory_holds_a_bounded_number_of_points(monkeypatch):
    polygon = _design([(15 + 9 * i, 15 + 7 * j, 3.25) for i in range(10) for j in range(9)], True)
    keep = lambda p: _counts(p, LIMIT)  # noqa: E731
    with tiles(20.0):
        cold = paper.thin_paper(polygon, R, "shapely", keep, REACH * LIMIT, "t")
        most = max(w.points for w in paper._memo.values())
        monkeypatch.setattr(paper, "KEEP_POINTS", 3 * most)
        paper.clear()
        for _ in range(2):
            assert paper.thin_paper(polygon, R, "shapely", keep, REACH * LIMIT, "t") == cold
            assert sum(w.points for w in paper._memo.values()) == paper._held[0] <= 3 * most


def _lattice(lo: float, hi: float):
    """Square holes on a 4 mm grid, each with webs of a random width in [lo, hi) mm beside it
    (review-b's hostile design, /tmp/review-b/hostile.py, at 16 x 16 holes): with most webs
    thinner than the limit, thin parts run on across the tiles."""
    rng = np.random.default_rng(1)
    holes = []
    for i in range(16):
        for j in range(16):
            s = (4.0 - rng.uniform(lo, hi)) / 2
            holes.append(box(6 + 4 * i - s, 6 + 4 * j - s, 6 + 4 * i + s, 6 + 4 * j + s))
    cuts = shapely.union_all(holes)
    return as_region(shapely.difference(box(0, 0, 72, 72), cuts), 0.02).polygon


@pytest.mark.parametrize("webs", [(0.3, 1.0), (1.2, 1.6)])
def test_a_design_thin_across_its_tiles_is_measured_whole_at_once(monkeypatch, webs):
    # webs mostly too thin: the first windows of two of the four tiles are unsure, and the
    # whole paper is measured at once, before any window is grown or the last tile measured;
    # webs wide enough: every tile is sure and the whole paper is not measured
    polygon = _lattice(*webs)
    seen = []
    measured = paper._window

    def window(polygon, cell, halo, *rest):
        got = measured(polygon, cell, halo, *rest)
        seen.append((cell, halo, got is not None and got[1].parts is None))
        return got

    monkeypatch.setattr(paper, "_window", window)
    found = _thin(polygon, 36.0)
    cells = [(cell, unsure) for cell, halo, unsure in seen if cell is not None]
    assert all(halo == max(paper.HALO, 8 * R) for cell, halo, _ in seen if cell is not None)
    monkeypatch.setattr(paper, "_window", measured)
    # what one window over the whole paper finds (the windows that stay unsure take their
    # parts from it), to the bit, and as many parts as the whole paper measured at once
    whole = _thin(polygon, 1000.0)
    assert [(t.width, t.location, t.contacts, t.polygon.wkb) for t in found] == [
        (t.width, t.location, t.contacts, t.polygon.wkb) for t in whole
    ]
    assert len(_whole(polygon)) == len(found)
    if webs[0] < LIMIT:
        assert len(whole) > 100
        assert [cell for cell, _, _ in seen].count(None) == 1 and seen[-1][0] is None
        assert sum(u for _, u in cells) == 2 and len(cells) < 4
    else:
        assert whole == [] and len(cells) == 4 and not any(u for _, u in cells)
