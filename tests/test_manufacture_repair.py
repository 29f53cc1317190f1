"""Repair makes failing designs pass, locally; designs that pass stay one piece under opening."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.repair import repair
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import NotOnePiece, as_region, polygons_of

SHEET = Sheet(100, 100, 0)
MATERIAL = Material()

FAILING = {
    "neck": shapely.union_all([box(10, 10, 20, 20), box(20, 14.9, 24, 15.1), box(24, 10, 34, 20)]),
    "corner contact": Polygon(
        [(10, 10), (30, 10), (30, 30), (10, 30)],
        [[(12, 12), (20, 12), (20, 20), (12, 20)], [(20, 20), (28, 20), (28, 28), (20, 28)]],
    ),
    "tiny hole": box(10, 10, 30, 30).difference(Point(20, 20).buffer(0.2)),
    "slit": box(10, 10, 30, 30).difference(box(15, 15, 20, 20).union(box(20, 17.4, 25, 17.6))),
    "near the edge": box(0, 0, 100, 100).difference(box(0.3, 40, 5, 60)),
    "holes too close": box(10, 10, 90, 90)
    .difference(Point(30, 50).buffer(3))
    .difference(Point(36.3, 50).buffer(3)),
    "tendril": box(10, 10, 30, 30).union(box(30, 15, 36, 15.2)),
    "speck": box(10, 10, 30, 30).union(box(30, 15, 31.2, 15.1)),
    "perforation": box(10, 40, 30.2, 60).difference(
        shapely.union_all([box(10.2 + 2 * k, 49, 12 + 2 * k, 51) for k in range(10)])
    ),
}


@pytest.mark.parametrize("name", sorted(FAILING))
def test_repair_makes_failing_designs_pass(name):
    region = as_region(FAILING[name])
    before = check_manufacturable(region, MATERIAL, SHEET)
    assert before
    fixed, changes = repair(region, MATERIAL, SHEET)
    assert check_manufacturable(fixed, MATERIAL, SHEET) == []
    assert len(changes) >= len(before)
    # local: the design changes by little more than the thin places it had
    changed = shapely.symmetric_difference(fixed.polygon, region.polygon).area
    assert changed < 0.05 * region.polygon.area


def test_repair_widens_a_neck_to_the_minimum_locally():
    region = as_region(FAILING["neck"])
    fixed, changes = repair(region, MATERIAL, SHEET)
    assert changes == ["widened a 0.20 mm bridge to 0.60 mm at (22.00, 15.00) mm"]
    width = fixed.polygon.intersection(box(21.9, 0, 22.1, 30)).bounds
    assert width[3] - width[1] >= MATERIAL.min_bridge
    # the squares far from the neck are untouched
    far = box(10, 10, 18, 20)
    assert shapely.symmetric_difference(fixed.polygon, region.polygon).intersection(far).area == 0


def test_repair_drops_a_speck_and_fills_a_tiny_hole():
    _, changes = repair(as_region(FAILING["speck"]), MATERIAL, SHEET)
    assert any(c.startswith("dropped a speck of paper") for c in changes)
    _, changes = repair(as_region(FAILING["tiny hole"]), MATERIAL, SHEET)
    assert changes == ["filled a 0.40 mm hole at (20.00, 20.00) mm"]


def test_repair_leaves_a_passing_design_alone():
    region = as_region(box(10, 10, 30, 30).difference(Point(20, 20).buffer(3)))
    fixed, changes = repair(region, MATERIAL, SHEET)
    assert changes == [] and fixed.polygon.equals(region.polygon)


@st.composite
def designs(draw):
    """A few bars and discs joined, with a few round and square holes: often thin somewhere."""
    parts = []
    for _ in range(draw(st.integers(1, 4))):
        x, y = draw(st.floats(20, 80)), draw(st.floats(20, 80))
        if draw(st.booleans()):
            parts.append(Point(x, y).buffer(draw(st.floats(1, 15)), quad_segs=8))
        else:
            w, h = draw(st.floats(0.1, 30)), draw(st.floats(0.1, 30))
            parts.append(box(x - w / 2, y - h / 2, x + w / 2, y + h / 2))
    paper = shapely.union_all(parts)
    cuts = []
    for _ in range(draw(st.integers(0, 5))):
        x, y = draw(st.floats(10, 90)), draw(st.floats(10, 90))
        r = draw(st.floats(0.1, 6))
        cuts.append(
            Point(x, y).buffer(r, quad_segs=8)
            if draw(st.booleans())
            else box(x - r, y - r, x + r, y + r)
        )
    if cuts:
        paper = paper.difference(shapely.union_all(cuts))
    try:
        return as_region(paper)
    except NotOnePiece:
        assume(False)


@settings(
    derandomize=True,
    max_examples=40,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(designs())
def test_designs_that_pass_stay_one_piece_after_the_opening(region):
    found = check_manufacturable(region, MATERIAL, SHEET)
    assume(not any(v.rule in ("bridge", "point_contact") for v in found))
    r = MATERIAL.min_bridge / 2
    # an independent, finer opening: the pieces a disc of diameter min_bridge can travel between
    eroded = [p for p in polygons_of(region.polygon.buffer(-0.999 * r, quad_segs=32)) if p.area > 0]
    assert len(eroded) == 1
    opened = region.polygon.buffer(-0.999 * r, quad_segs=32).buffer(0.999 * r, quad_segs=32)
    # (GEOS may leave a speck of float dust where a dilated ring closes on itself)
    assert len([p for p in polygons_of(opened) if p.area > 1e-6]) == 1


@settings(
    derandomize=True,
    max_examples=25,
    deadline=None,
    suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much],
)
@given(designs())
def test_repaired_random_designs_pass(region):
    fixed, _ = repair(region, MATERIAL, SHEET)
    assert check_manufacturable(fixed, MATERIAL, SHEET) == []


def test_repair_is_deterministic():
    a, ca = repair(as_region(FAILING["perforation"]), MATERIAL, SHEET)
    b, cb = repair(as_region(FAILING["perforation"]), MATERIAL, SHEET)
    assert ca == cb and np.array_equal(
        shapely.get_coordinates(a.polygon), shapely.get_coordinates(b.polygon)
    )
