"""The rules measure a design the same whatever precision model its geometry carries.

Every design comes out of regions.settle with the grid's precision model, and GEOS snap-rounds
every buffer and overlay of such a shape: the strip and bridge rules took about twice as long
on it (the strip rule 3.6 s -> 2.1 s CPU over the example batch measured without it), and
measured slightly differently from the same points without the model (a neck's box 20.0066
against 20.00665531821301). The rules now measure the points alone.
"""

from __future__ import annotations

import pytest
import shapely
from shapely.geometry import box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import Region, as_region

SHEET = Sheet(100, 100, 0)
MATERIAL = Material()

DESIGNS = {
    "neck": shapely.union_all([box(10, 10, 20, 20), box(20, 14.9, 24, 15.1), box(24, 10, 34, 20)]),
    "tendril": box(10, 10, 30, 30).union(box(30, 15, 36, 15.2)),
    "perforation": box(10, 40, 30.2, 60).difference(
        shapely.union_all([box(10.2 + 2 * k, 49, 12 + 2 * k, 51) for k in range(10)])
    ),
}


@pytest.mark.parametrize("name", sorted(DESIGNS))
def test_findings_do_not_depend_on_the_precision_model(name):
    region = as_region(DESIGNS[name])
    assert shapely.get_precision(region.polygon) > 0  # as every design is
    plain = Region(shapely.set_precision(region.polygon, 0.0, mode="pointwise"))
    gridded = check_manufacturable(region, MATERIAL, SHEET)
    assert gridded  # each design breaks a rule
    # Violation equality compares rule, width, limit, place, box, severity, message and kind
    assert gridded == check_manufacturable(plain, MATERIAL, SHEET)
