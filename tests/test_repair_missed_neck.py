"""A design the rules used to pass although it falls apart: repair cannot mend what they miss.

Found by the random designs of tests/test_manufacture_repair.py (which drew new examples on
every run until it was derandomized): a bar that meets the top vertex of a disc across a
0.04 mm neck, 0.002 mm deep. Eroded by a little less than half a bridge it is two pieces,
yet no rule reported it: the neck is so short that the pieces' dilations overlapped in a
waist nowhere wider than dust (or not at all, 1 µm deep), which the measurement dropped
as an artefact. The rules now measure such a neck across (measure._short_necks).

The neighbours below keep the fix from being tuned to one number: bars wider and narrower
(a bar narrower than min_bridge erodes away at the bridge's radius, so the strip rule finds
the neck), necks shallower and deeper, and two discs meeting vertex to vertex.
"""

from __future__ import annotations

import pytest
import shapely
from shapely.geometry import Point, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.repair import repair_checked
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import as_region, polygons_of

MATERIAL = Material()
SHEET = Sheet(100, 100, 0)
TOP = 22.1289  # the disc's top vertex


def bar_on_disc(width: float, depth: float):
    """A bar `width` mm wide whose lower end the disc's top vertex enters `depth` mm deep."""
    disc = Point(20, 20).buffer(2.1289, quad_segs=8)
    return shapely.union(disc, box(20 - width / 2, TOP - depth, 20 + width / 2, 49.8379))


DESIGN = bar_on_disc(1.0, 0.0019)


def _neck(found):
    return [v for v in found if v.rule in ("bridge", "strip") and abs(v.location[0] - 20) < 0.01]


def test_the_design_falls_apart_under_a_bridge_erosion():
    region = as_region(DESIGN)
    eroded = region.polygon.buffer(-0.999 * MATERIAL.min_bridge / 2, quad_segs=32)
    assert len([p for p in polygons_of(eroded) if p.area > 0]) == 2


def test_the_rules_report_the_neck():
    found = check_manufacturable(as_region(DESIGN), MATERIAL, SHEET)
    assert [(v.rule, v.kind) for v in found] == [("bridge", "neck")]
    (v,) = found
    # measured across the neck, at it (the bar's lower edge, above the disc's vertex)
    assert v.width == pytest.approx(0.0386, abs=0.001)
    assert v.location == pytest.approx((20.0, 22.127), abs=0.002)


@pytest.mark.parametrize("width", [0.9, 0.99, 1.0, 1.01, 1.1, 0.55])
@pytest.mark.parametrize("depth", [0.0005, 0.001, 0.0019, 0.003])
def test_a_bar_as_wide_as_a_bridge_or_more_is_held_by_a_reported_bridge(width, depth):
    design = bar_on_disc(width, depth)
    found = check_manufacturable(as_region(design), MATERIAL, SHEET)
    neck = _neck(found)
    assert [(v.rule, v.kind) for v in neck] == [("bridge", "neck")], found
    # the vertex's sides meet the bar's edge about 20 times as far apart as it is deep
    assert neck[0].width == pytest.approx(20.3 * depth, rel=0.1)
    assert neck[0].location[1] == pytest.approx(TOP - depth, abs=0.002)


@pytest.mark.parametrize("width", [0.45, 0.5])
@pytest.mark.parametrize("depth", [0.001, 0.0019])
def test_a_bar_narrower_than_a_bridge_is_held_by_a_reported_strip(width, depth):
    # the bar erodes away at min_bridge / 2 (no second piece for the bridge rule), but not
    # at min_strip / 2: the neck then holds two pieces of the strip rule's erosion
    found = check_manufacturable(as_region(bar_on_disc(width, depth)), MATERIAL, SHEET)
    neck = _neck(found)
    assert [(v.rule, v.kind) for v in neck] == [("strip", "loop")], found
    assert neck[0].width == pytest.approx(20.3 * depth, rel=0.1)


@pytest.mark.parametrize("depth", [0.001, 0.002, 0.005])
def test_two_discs_meeting_vertex_to_vertex_are_held_by_a_reported_bridge(depth):
    design = shapely.union(
        Point(20, 20).buffer(2, quad_segs=8), Point(20, 24 - depth).buffer(2, quad_segs=8)
    )
    found = check_manufacturable(as_region(design), MATERIAL, SHEET)
    assert [(v.rule, v.kind) for v in found] == [("bridge", "neck")], found
    assert found[0].width == pytest.approx(10.2 * depth, rel=0.1)
    assert found[0].location == pytest.approx((20, 22 - depth / 2), abs=0.002)


@pytest.mark.parametrize(
    "width, depth, limit",
    [(1.0, 0.0019, MATERIAL.min_bridge), (1.0, 0.001, MATERIAL.min_bridge)]
    + [(0.45, 0.0019, MATERIAL.min_strip)],
)
def test_repair_mends_the_neck(width, depth, limit):
    design = as_region(bar_on_disc(width, depth))
    fixed, changes, _ = repair_checked(design, MATERIAL, SHEET)
    assert check_manufacturable(fixed, MATERIAL, SHEET) == []
    # mended at the neck, to the rule's limit, and nowhere else
    assert changes
    for c in changes:
        assert c.location == pytest.approx((20, TOP - depth), abs=0.005)
        assert c.limit == limit
    changed = fixed.polygon.symmetric_difference(design.polygon)
    assert changed.within(Point(20, TOP).buffer(2 * limit))


def test_a_neck_a_bridge_wide_is_not_reported():
    # two squares sharing an edge 0.51 mm long: a short neck wider than min_bridge
    design = shapely.union(box(0, 0, 10, 10), box(10, 9.49, 20, 19.49))
    assert check_manufacturable(as_region(design), MATERIAL, SHEET) == []
