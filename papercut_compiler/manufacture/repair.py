"""Repair: change the design locally until it can be cut, and say what was changed.

Every change adds paper where it is too thin or where a cut is too narrow, except specks
(tiny dangling bits of paper), which are dropped. Adding paper only shrinks holes, so webs
and bridges never get thinner and a few rounds settle; the caller checks the result again.
"""

from __future__ import annotations

from collections.abc import Callable

import shapely
from shapely.geometry import Point, box
from shapely.geometry.base import BaseGeometry

from ..context import Sheet
from ..regions import GRID, Region, as_region, polygons_of
from .measure import QUAD_SEGS
from .rules import check_manufacturable
from .settings import Material
from .violation import Violation

ROUNDS = 6
MARGIN = 0.1
"""Widen to the limit plus this fraction of it, so the re-check passes despite chord error."""


def repair(region: Region, material: Material, sheet: Sheet) -> tuple[Region, list[str]]:
    """The design changed locally until no rule (error or warning) is broken, and the changes.

    Stops after a few rounds; the caller checks the result again and reports what is left.
    """
    polygon = region.polygon
    changes: list[str] = []
    for _ in range(ROUNDS):
        found = check_manufacturable(Region(polygon), material, sheet)
        if not found:
            break
        add: list[BaseGeometry] = []
        drop: list[BaseGeometry] = []
        for v in found:
            fix = FIXES[v.rule](v, material, sheet)
            if fix is None:
                continue
            geom, removes, note = fix
            (drop if removes else add).append(geom)
            changes.append(f"{note} at ({v.location[0]:.2f}, {v.location[1]:.2f}) mm")
        if not add and not drop:
            break
        paper = shapely.union_all([polygon, *add], grid_size=GRID)
        if drop:
            paper = shapely.difference(paper, shapely.union_all(drop), grid_size=GRID)
            # crumbs of a dropped speck that its outline missed by a hair
            parts = polygons_of(paper)
            paper = shapely.union_all([parts[0], *(p for p in parts[1:] if p.area > GRID)])
        polygon = as_region(paper).polygon
    return Region(polygon), changes


Fix = tuple[BaseGeometry, bool, str] | None


def _contact(v: Violation, m: Material, sheet: Sheet) -> Fix:
    d = max(m.min_bridge, m.min_web, m.min_strip) * (1 + MARGIN)
    x, y = v.location
    return (
        Point(x, y).buffer(d, quad_segs=QUAD_SEGS),
        False,
        f"joined a point contact with {d:.2f} mm of paper",
    )


def _widen(v: Violation, m: Material, sheet: Sheet) -> Fix:
    part = v.geometry
    if v.kind == "tendril" and part.area < v.limit**2:
        return part.buffer(GRID, quad_segs=2), True, f"dropped a speck of paper {part.area:.3f} mm²"
    grow = max((v.limit - v.width) / 2, 0.0) + MARGIN * v.limit
    what = "bridge" if v.rule == "bridge" else "strip"
    note = f"widened a {v.width:.2f} mm {what} to {v.width + 2 * grow:.2f} mm"
    return part.buffer(grow, quad_segs=QUAD_SEGS), False, note


def _fill(v: Violation, m: Material, sheet: Sheet) -> Fix:
    part = v.geometry
    what = "hole" if v.kind == "small_hole" else "slit"
    return part.buffer(20 * GRID, quad_segs=2), False, f"filled a {v.width:.2f} mm {what}"


def _web(v: Violation, m: Material, sheet: Sheet) -> Fix:
    need = v.limit * (1 + MARGIN)
    holes = list(shapely.get_parts(v.geometry))
    if len(holes) == 1:
        inside = box(need, need, sheet.width - need, sheet.height - need)
        grow = shapely.difference(holes[0], inside)
        return grow, False, f"moved a hole's edge to {need:.2f} mm from the sheet's edge"
    if len(holes) != 2:
        return None
    small, large = sorted(holes, key=lambda h: (h.area, h.bounds))
    grow = shapely.intersection(large, small.buffer(need, quad_segs=QUAD_SEGS))
    return grow, False, f"pushed two holes {v.width:.2f} mm apart to {need:.2f} mm"


FIXES: dict[str, Callable[[Violation, Material, Sheet], Fix]] = {
    "point_contact": _contact,
    "bridge": _widen,
    "strip": _widen,
    "hole": _fill,
    "web": _web,
}
"""Rule -> the local change that mends one violation of it."""
