"""Repair mends in one round what that round's own changes break in the holes they change.

Filling a narrow place of a hole can cut the hole in two. The parts can be closer than a web
(flower_negative's three webs), or too small to cut (fig12_teapot_xor's five holes between the
fills of a long slit). Those were found by a second whole check and mended in a second round,
then a third whole check passed; now the round finds them among the changed holes and mends
them at once, so one whole re-check passes. The number of whole checks is counted (calls of
the rules with the design's own material: the changed holes are checked with the other rules
off), and the last one is on the design repair returns.
"""

from __future__ import annotations

import shapely
from shapely.geometry import box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture import repair
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import as_region

SHEET = Sheet(100, 100, 0)
MATERIAL = Material()

BULB = box(0, 0, 40, 40).difference(
    shapely.union_all(
        [
            box(10, 10, 15, 15),
            box(15, 12.3, 16, 12.7),  # a 0.4 mm slit
            box(16, 12.15, 16.7, 12.85),  # a 0.7 mm bulb, wide enough to cut
            box(16.7, 12.3, 17.4, 12.7),  # another 0.4 mm slit
            box(17.4, 10, 22.4, 15),
        ]
    )
)
"""Two squares joined by a slit with a bulb: filling the slits leaves a bit of the bulb
between the fills that is too small to cut."""

WAIST = box(0, 0, 40, 40).difference(
    shapely.union_all([box(10, 10, 15, 15), box(15, 12.3, 15.25, 12.65), box(15.25, 10, 20.25, 15)])
)
"""Two squares joined by a short 0.35 mm waist: filling it leaves two holes closer than a web."""


def _repair_counting(region):
    whole = []
    rules = repair.check_manufacturable

    def counted(design, material, *args, **kwargs):
        found = rules(design, material, *args, **kwargs)
        if material == MATERIAL:
            whole.append(found)
        return found

    repair.check_manufacturable = counted
    try:
        fixed, changes, last = repair.repair_checked(region, MATERIAL, SHEET)
    finally:
        repair.check_manufacturable = rules
    return fixed, [c.text for c in changes], last, whole


def test_a_bit_of_a_slit_left_between_two_fills_is_filled_in_the_same_round():
    region = as_region(BULB)
    fixed, changes, last, whole = _repair_counting(region)
    assert len(whole) == 2 and whole[1] == [] and last == []
    assert [v.kind for v in whole[0]] == ["slit", "slit"]
    assert changes == [
        "filled a 0.40 mm slit at (15.50, 12.50) mm",
        "filled a 0.40 mm slit at (17.05, 12.50) mm",
        "filled a 0.22 mm hole at (16.35, 12.50) mm",
    ]
    assert check_manufacturable(fixed, MATERIAL, SHEET) == []
    # the paper added is the slit, the bulb and the fills' margins, no more
    assert 0 < fixed.polygon.area - region.polygon.area < 2.0


def test_two_holes_a_filled_waist_leaves_too_close_are_pushed_apart_in_the_same_round():
    region = as_region(WAIST)
    fixed, changes, last, whole = _repair_counting(region)
    assert len(whole) == 2 and whole[1] == [] and last == []
    assert "filled a 0.35 mm slit at (15.12, 12.48) mm" in changes
    assert any(c.startswith("pushed two holes 0.48 mm apart to 0.55 mm") for c in changes)
    assert check_manufacturable(fixed, MATERIAL, SHEET) == []
    # one hole became two, both still there
    assert len(fixed.polygon.interiors) == 2
    assert 0 < fixed.polygon.area - region.polygon.area < 2.0


def test_changed_holes_are_checked_only_for_what_the_changes_can_break():
    """A round that changes no hole (a neck widened on paper without holes) checks nothing
    beyond the whole checks."""
    neck = shapely.union_all([box(10, 10, 20, 20), box(20, 14.9, 24, 15.1), box(24, 10, 34, 20)])
    calls = []
    rules = repair.check_manufacturable

    def counted(design, material, *args, **kwargs):
        calls.append(material == MATERIAL)
        return rules(design, material, *args, **kwargs)

    repair.check_manufacturable = counted
    try:
        repair.repair_checked(as_region(neck), MATERIAL, SHEET)
    finally:
        repair.check_manufacturable = rules
    assert calls == [True, True]
