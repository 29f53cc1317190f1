"""Splitting a design larger than the cut area onto overlapping sheets with registration marks."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, Polygon, box

from papercut_compiler.devices.settings import Machine
from papercut_compiler.devices.sheets import _tiles, plan_sheets
from papercut_compiler.plan import check_cut_area
from papercut_compiler.regions import as_region


def wide_design():
    paper = box(10, 10, 490, 190)
    for i in range(12):
        paper = paper.difference(Point(30 + 40 * i, 100).buffer(12, quad_segs=8))
    return as_region(paper)


def test_tiles_cover_the_axis_with_the_overlap():
    tiles = _tiles(500, 304.8, 10)
    assert len(tiles) == 2
    (a0, la), (b0, lb) = tiles
    assert a0 == 0 and la == lb <= 304.8
    assert b0 + lb == pytest.approx(500) and a0 + la - b0 == pytest.approx(10)
    assert _tiles(200, 304.8, 10) == [(0.0, 200)]


def test_split_sheets_fit_and_together_make_the_design():
    machine = Machine(profile="silhouette-gpgl")
    region = wide_design()
    plans = plan_sheets(region, (500, 200), machine)
    assert len(plans) == 2
    rebuilt = []
    for plan in plans:
        check_cut_area(plan.sheet, (0, 0, *plan.sheet), machine.settings().profile)
        paper = [c for c in plan.cuts if c.role != "mark"]
        outlines = [Polygon(c.points + plan.offset) for c in paper if c.depth == 0]
        holes = [Polygon(c.points + plan.offset) for c in paper if c.depth == 1]
        rebuilt.append(shapely.difference(shapely.union_all(outlines), shapely.union_all(holes)))
        assert plan.cuts[-1].depth == 0  # an outline comes last on every sheet
    union = shapely.union_all(rebuilt)
    assert union.symmetric_difference(region.polygon).area < 1e-3


def test_registration_marks_coincide_on_neighbouring_sheets():
    plans = plan_sheets(wide_design(), (500, 200), Machine(profile="silhouette-gpgl"))
    marks = [
        sorted(
            tuple(np.round(c.points.mean(axis=0) + p.offset, 6)) for c in p.cuts if c.role == "mark"
        )
        for p in plans
    ]
    assert len(marks[0]) == 2 and marks[0] == marks[1]
    for p in plans:
        pos = [k for k, c in enumerate(p.cuts) if c.role == "mark"]
        assert max(pos) < len(p.cuts) - 1  # marks are holes: cut before the outline frees the sheet
        assert p.notes["marks"] == 2


def test_a_design_that_fits_is_one_plan():
    region = as_region(box(10, 10, 100, 100))
    plans = plan_sheets(region, (120, 120), Machine(profile="silhouette-gpgl"))
    assert len(plans) == 1 and plans[0].offset == (0.0, 0.0)
