"""Repair: change the design locally until it can be cut, and say what was changed.

Every change adds paper where it is too thin or where a cut is too narrow, except specks
(tiny dangling bits of paper), which are dropped. Adding paper only shrinks holes, so webs
and bridges never get thinner and a few rounds settle; the caller checks the result again.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box
from shapely.geometry.base import BaseGeometry

from ..context import Sheet
from ..errors import Diagnostic, Position
from ..regions import (
    DUST_FLOOR,
    GRID,
    Region,
    as_region,
    is_dust,
    overlay,
    overlay_all,
    polygons_of,
)
from .local import holes_of
from .measure import QUAD_SEGS
from .rules import check_manufacturable
from .settings import Material
from .violation import Violation, mm

ROUNDS = 6
SETTLE = 3
"""Passes per round that mend what its own changes broke in the holes they changed (`_split`)."""
MARGIN = 0.1
"""Widen to the limit plus this fraction of it, so the re-check passes despite chord error."""


@dataclass(frozen=True)
class Change:
    """One local change repair made: what (with where, in mm), and the thin place it mended.

    `location`, `width` and `limit` are the violation's, so that `provenance.attribute` can
    name the scene node that made that part, as it does for violations (`node`, `position`).
    """

    text: str
    location: tuple[float, float]
    width: float
    limit: float
    node: tuple | None = None
    position: Position | None = None

    def diagnostic(self, fallback: Position) -> Diagnostic:
        """A note at the node that made the part (or at `fallback`): `note: repaired: ...`."""
        notes = () if self.node is None else (f"made by node {'.'.join(map(str, self.node))}",)
        return Diagnostic(self.position or fallback, f"repaired: {self.text}", "note", notes)


def repair(
    region: Region, material: Material, sheet: Sheet, tolerance: float | None = None
) -> tuple[Region, list[str]]:
    """The design changed locally until no rule (error or warning) is broken, and the changes.

    Stops after a few rounds; the caller checks the result again and reports what is left.
    """
    fixed, changes = repair_changes(region, material, sheet, tolerance)
    return fixed, [c.text for c in changes]


def repair_changes(
    region: Region, material: Material, sheet: Sheet, tolerance: float | None = None
) -> tuple[Region, list[Change]]:
    """`repair`, with each change as a Change (its text and the place it mended)."""
    fixed, changes, _ = repair_checked(region, material, sheet, tolerance)
    return fixed, changes


def repair_checked(
    region: Region, material: Material, sheet: Sheet, tolerance: float | None = None
) -> tuple[Region, list[Change], list[Violation] | None]:
    """`repair_changes`, and what the rules find on the repaired design when the last round
    measured it as it is returned (None when a change followed the last check), so that the
    caller need not measure the same design again."""
    polygon = region.polygon
    changes: list[Change] = []
    last: list[Violation] | None = None
    for _ in range(ROUNDS):
        found = check_manufacturable(Region(polygon), material, sheet, tolerance=tolerance)
        last = found
        if not found:
            break
        mended = _mend(polygon, found, material, sheet, tolerance)
        if mended is None:
            break
        passes = 0
        while mended is not None:
            before, (polygon, made) = polygon, mended
            changes.extend(made)
            passes += 1
            if passes > SETTLE:
                break
            broken = _split(before, polygon, material, sheet, tolerance)
            mended = _mend(polygon, broken, material, sheet, tolerance)
        last = None
    # two findings at one place (the same text, its place included) are one change
    seen: set[str] = set()
    unique = [c for c in changes if not (c.text in seen or seen.add(c.text))]
    return Region(polygon), unique, last


def _mend(
    polygon: Polygon,
    found: list[Violation],
    material: Material,
    sheet: Sheet,
    tolerance: float | None,
) -> tuple[Polygon, list[Change]] | None:
    """`polygon` with a local change for each violation in `found`, and the changes; None
    when no violation has a change that mends it."""
    add: list[BaseGeometry] = []
    drops: list[tuple[Violation, BaseGeometry, str]] = []
    changes: list[Change] = []
    for v in found:
        fix = FIXES[v.rule](v, material, sheet)
        if fix is None:
            continue
        geom, removes, note = fix
        if removes:
            drops.append((v, geom, note))
        else:
            add.append(geom)
            changes.append(_at(note, v))
    if not add and not drops:
        return None
    # the additions united first: a union of all at once took the whole paper through one
    # overlay per level of its cascade (about four times the work of this one)
    paper = overlay("union", polygon, overlay_all(add)) if add else polygon
    paper, dropped = _drop(_main_piece(paper, material), drops)
    changes.extend(dropped)
    return as_region(paper, tolerance).polygon, changes


def _split(
    before: Polygon, after: Polygon, material: Material, sheet: Sheet, tolerance: float | None
) -> list[Violation]:
    """What a round's additions broke in the holes they changed, found without a whole check.

    Paper added where a hole narrows (a slit filled, a waist closed) can cut the hole in two:
    the parts may be closer than a web (flower_negative), or too small to cut (a long slit
    filled at its narrow places leaves short bits of it between the fills: fig12_teapot_xor).
    Adding paper never brings two holes closer otherwise, so these are the webs between the
    changed holes, and the changed holes too small to cut (they meet no wide part of a cut,
    so a hole measured alone is measured as in the whole design). Anything else the
    additions did is left to the next whole check.
    """
    holes = holes_of(after)
    if len(holes) == 0:
        return []
    old = set(shapely.to_wkb(holes_of(before)).tolist())
    changed = [
        h for h, b in zip(holes, shapely.to_wkb(holes).tolist(), strict=True) if b not in old
    ]
    if not changed:
        return []
    # a hole too small to cut has no part a disc of min_hole can travel (measure.thin_parts)
    r = material.min_hole / 2
    eroded = shapely.buffer(np.asarray(changed, dtype=object), -r, quad_segs=QUAD_SEGS)
    small = [
        h
        for h, e in zip(changed, eroded.tolist(), strict=True)
        if all(is_dust(p, DUST_FLOOR) for p in polygons_of(e))
    ]
    return _alone(changed, "web", "holes", material, sheet, tolerance) + _alone(
        small, "hole", "small_hole", material, sheet, tolerance
    )


def _alone(
    holes: list[Polygon],
    rule: str,
    kind: str,
    material: Material,
    sheet: Sheet,
    tolerance: float | None,
) -> list[Violation]:
    """The violations of `rule` of that `kind` among `holes` alone, in paper far wider than
    every limit around them."""
    if not holes or material.severity_of(rule) == "off":
        return []
    pad = 1 + 10 * max(material.limit_of(r) for r in ("bridge", "strip", "hole", "web"))
    x0, y0, x1, y1 = shapely.total_bounds(holes)
    frame = box(x0 - pad, y0 - pad, x1 + pad, y1 + pad).exterior
    off = {r: "off" for r in ("bridge", "strip", "hole", "web") if r != rule}
    found = check_manufacturable(
        Region(Polygon(frame, [h.exterior for h in holes])),
        material.model_copy(update={"severity": {**material.severity, **off}}),
        sheet,
        tolerance=tolerance,
    )
    return [v for v in found if v.kind == kind]


Fix = tuple[BaseGeometry, bool, str] | None


def _at(note: str, v: Violation) -> Change:
    x, y = v.location
    return Change(f"{note} at ({x:.2f}, {y:.2f}) mm", (x, y), v.width, v.limit)


def _main_piece(paper: BaseGeometry, material: Material) -> BaseGeometry:
    """The paper, less islands under a bridge's size that an addition could leave."""
    parts = polygons_of(paper)
    small = max(material.min_bridge, material.min_strip, material.min_hole) ** 2
    return shapely.union_all([parts[0], *(p for p in parts[1:] if p.area >= small)])


def _drop(paper: BaseGeometry, drops: list) -> tuple[BaseGeometry, list[Change]]:
    """The paper without its specks; a speck whose removal would cut paper off is widened."""
    notes = []
    for v, geom, note in drops:
        trial = polygons_of(overlay("difference", paper, geom))
        # crumbs of the speck its outline missed by a hair go with it
        if trial and all(p.area < v.limit**2 for p in trial[1:]):
            paper = trial[0]
            notes.append(_at(note, v))
        else:
            grown, _, wide = _widen(v, None, None, drop=False)
            paper = overlay_all([paper, grown])
            notes.append(_at(wide, v))
    return paper, notes


def _contact(v: Violation, m: Material, sheet: Sheet) -> Fix:
    d = max(m.min_bridge, m.min_web, m.min_strip) * (1 + MARGIN)
    x, y = v.location
    return (
        Point(x, y).buffer(d, quad_segs=QUAD_SEGS),
        False,
        f"joined a point contact with {d:.2f} mm of paper",
    )


def _widen(v: Violation, m: Material | None, sheet: Sheet | None, drop: bool = True) -> Fix:
    part = v.geometry
    if drop and v.kind == "tendril" and part.area < v.limit**2:
        return part.buffer(GRID, quad_segs=2), True, f"dropped a speck of paper {part.area:.3f} mm²"
    grow = max((v.limit - v.width) / 2, 0.0) + MARGIN * v.limit
    what = "bridge" if v.rule == "bridge" else "strip"
    note = f"widened a {mm(v.width, v.limit)} mm {what} to {v.width + 2 * grow:.2f} mm"
    return part.buffer(grow, quad_segs=QUAD_SEGS), False, note


def _fill(v: Violation, m: Material, sheet: Sheet) -> Fix:
    # A narrow cut is under min_hole wide, so paper within half of that of its thin part
    # closes it from both sides, also where the part is a waist in the middle of a notch.
    part = v.geometry
    what = "hole" if v.kind == "small_hole" else "slit"
    return (
        part.buffer(v.limit / 2, quad_segs=QUAD_SEGS),
        False,
        f"filled a {mm(v.width, v.limit)} mm {what}",
    )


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
    return grow, False, f"pushed two holes {mm(v.width, v.limit)} mm apart to {need:.2f} mm"


FIXES: dict[str, Callable[[Violation, Material, Sheet], Fix]] = {
    "point_contact": _contact,
    "bridge": _widen,
    "strip": _widen,
    "hole": _fill,
    "web": _web,
}
"""Rule -> the local change that mends one violation of it."""
