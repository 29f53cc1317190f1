"""The boundary-crossing test that spares the contact count its overlays (manufacture/
crossings.py): a part it says meets a zone once never meets it in two places, and the box
pairing it rests on finds exactly the overlapping pairs."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import LineString, Point, Polygon, box

from papercut_compiler.manufacture import crossings
from papercut_compiler.manufacture.crossings import meet_once, overlapping
from papercut_compiler.manufacture.measure import CRUMB, _plain

point = st.tuples(st.floats(0, 10), st.floats(0, 10))


def _places(part, zone) -> int:
    """How many places the overlay finds the part in the zone (as Segments.contacts counts)."""
    return int(np.count_nonzero(shapely.area(shapely.get_parts(part.intersection(zone))) > CRUMB))


@settings(derandomize=True, max_examples=150, deadline=None)
@given(
    st.lists(point, min_size=2, max_size=6),  # the part: a wiggly band along these points
    st.floats(0.05, 1.0),
    st.lists(st.tuples(point, st.floats(0.3, 3.0)), min_size=1, max_size=4),  # zone: discs
    st.floats(0.0, 1.0),
)
def test_a_part_said_to_meet_once_meets_once(line, width, discs, hollow):
    part = LineString(line).buffer(width, quad_segs=3)
    zone = shapely.union_all([Point(c).buffer(r, quad_segs=4) for c, r in discs])
    if hollow > 0.5:  # a zone with a hole
        (cx, cy), r = discs[0]
        zone = zone.difference(Point(cx, cy).buffer(r * (hollow - 0.5), quad_segs=4))
    parts = np.array([part], dtype=object)
    zones = np.array([zone], dtype=object)
    if meet_once(parts, np.array([0]), zones)[0]:
        assert _places(part, zone) <= 1


def test_two_places_are_left_to_the_overlay_and_one_is_not():
    zone = box(0, 0, 10, 10)
    # a U whose two arms reach into the zone: two places
    u = shapely.union_all([box(2, 8, 3, 14), box(7, 8, 8, 14), box(2, 13, 8, 14)])
    tip = box(4, 9, 5, 12)  # reaches in once
    inside = box(4, 4, 5, 5)  # all inside: one place, crossing nothing
    apart = box(20, 20, 21, 21)  # nowhere near
    parts = np.array([u, tip, inside, apart], dtype=object)
    got = meet_once(parts, np.zeros(4, dtype=int), np.array([zone], dtype=object))
    assert got.tolist() == [False, True, True, True]
    assert [_places(p, zone) for p in parts] == [2, 1, 1, 0]


def test_a_zone_piece_inside_the_part_is_left_to_the_overlay():
    # the zone's second polygon lies in the part, away from its boundary: the part's
    # boundary crosses the zone's twice (its tip in the big polygon) yet meets it twice
    zone = shapely.union_all([box(0, 0, 10, 10), box(14, 1, 15, 2)])
    part = box(8, 0, 20, 3)
    got = meet_once(np.array([part], dtype=object), np.array([0]), np.array([zone], dtype=object))
    assert not got[0]
    assert _places(part, zone) == 2


def test_edges_that_touch_are_left_to_the_overlay():
    zone = box(0, 0, 10, 10)
    part = box(10, 2, 12, 4)  # shares a side with the zone
    got = meet_once(np.array([part], dtype=object), np.array([0]), np.array([zone], dtype=object))
    assert not got[0]


boxes = st.lists(
    st.tuples(
        st.floats(0, 10), st.floats(0, 10), st.sampled_from([0, 0.01, 0.3, 1, 8]), st.floats(0, 3)
    ),
    min_size=1,
    max_size=40,
)


@settings(derandomize=True, max_examples=150, deadline=None)
@given(
    boxes,
    boxes,
    st.sampled_from([0.0, 1e-7, 0.5]),
    st.integers(1, 3),
    st.booleans(),
    st.randoms(use_true_random=False),
)
def test_overlapping_finds_every_overlapping_pair_once(a, b, grow, groups, listed, rnd):
    a, b = np.asarray(a), np.asarray(b)
    alo, ahi = a[:, :2], a[:, :2] + a[:, 2:]
    blo, bhi = b[:, :2], b[:, :2] + b[:, 2:]
    # groups, some beyond what one key holds
    high = 1 << 19 if groups == 3 else 0
    ga = np.array([rnd.randrange(groups) + high * rnd.randrange(2) for _ in a])
    gb = np.array([rnd.randrange(groups) + high * rnd.randrange(2) for _ in b])
    was = crossings.BRUTE
    crossings.BRUTE = 0 if listed else was  # long a boxes looked up among listed b boxes
    try:
        i, j = overlapping(alo, ahi, blo, bhi, grow, ga, gb)
    finally:
        crossings.BRUTE = was
    meet = np.all(
        (alo[:, None] - grow <= bhi[None] + grow) & (blo[None] - grow <= ahi[:, None] + grow),
        axis=2,
    ) & (ga[:, None] == gb[None])
    want_i, want_j = np.nonzero(meet)
    assert i.tolist() == want_i.tolist()
    assert j.tolist() == want_j.tolist()


def test_rings_that_cross_themselves_are_left_to_the_overlay():
    # a bow-tie (its ring crosses itself at the origin) is two triangles once made valid: the
    # part's boundary crosses the zone's twice, through the bow-tie's crossing, yet the
    # overlay finds two places; the same with the bow-tie as the zone
    bow = Polygon([(-2, -1), (2, 1), (2, -1), (-2, 1)])
    for part, zone in ((bow, box(-10, -10, 1.5, 10)), (box(-3, -3, 1.5, 3), bow)):
        got = meet_once(np.array([part], dtype=object), np.array([0]), np.array([zone], dtype=object))
        assert not got[0]
        found = _plain("intersection", part, zone)  # GEOS refuses; the grid's overlay
        assert np.count_nonzero(shapely.area(shapely.get_parts(found)) > CRUMB) == 2
