"""A design the rules pass although it falls apart: repair cannot mend what they do not find.

Found by the random designs of tests/test_manufacture_repair.py (which drew new examples on
every run until it was derandomized): a bar that meets the top vertex of a disc across a
0.04 mm neck, 0.002 mm deep. Eroded by a little less than half a bridge it is two pieces,
yet no rule reports it: the neck is too short to leave a thin part outside the regrown
erosion. The fault is in the measurement (manufacture/measure.py), not in repair; the test
fails (strict) once the rules report the neck, and should then assert it.
"""

from __future__ import annotations

import pytest
import shapely
from shapely.geometry import Point, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import as_region, polygons_of

MATERIAL = Material()
DESIGN = shapely.union(Point(20, 20).buffer(2.1289, quad_segs=8), box(19.5, 22.127, 20.5, 49.8379))


def test_the_design_falls_apart_under_a_bridge_erosion():
    region = as_region(DESIGN)
    eroded = region.polygon.buffer(-0.999 * MATERIAL.min_bridge / 2, quad_segs=32)
    assert len([p for p in polygons_of(eroded) if p.area > 0]) == 2


@pytest.mark.xfail(strict=True, reason="the bridge rule misses a neck 0.04 mm wide, 0.002 deep")
def test_the_rules_report_the_neck():
    found = check_manufacturable(as_region(DESIGN), MATERIAL, Sheet(100, 100, 0))
    assert any(v.rule in ("bridge", "point_contact") for v in found)
