"""The manufacturability rules, each measured geometrically at the scale the design is cut.

- point_contact: two boundaries of the paper touch (two parts meet at a corner); always an error.
- bridge: the paper falls into several pieces under erosion by min_bridge/2, so some neck that
  holds two parts together is narrower than min_bridge.
- web: two holes closer than min_web, or a hole closer than min_web to the sheet's edge.
- strip: paper narrower than min_strip that is not just the tip of a corner: a thin spot in a
  loop, a tendril, or the whole design.
- hole: a cut narrower than min_hole: a hole (or a notch from outside) that vanishes under
  opening by min_hole/2, or a slit of a larger hole.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..context import Sheet
from ..regions import GRID, GeometryFailure, Region, dust_width, is_dust
from ..unmasked import sorted_unique, unique_rows
from .local import thin_cuts
from .measure import BACKEND, ThinPart, thin_parts
from .paper import thin_paper
from .settings import RULES, Material
from .violation import Violation, mm

CONTACT = 10 * GRID
"""Boundaries closer than this (1 µm) touch: the blade cuts both in one line."""

REACH = 2.0
"""A thin part counts as a strip (or a slit) when it reaches more than REACH x the limit beyond
the wide paper; shorter ones are the tips of corners, sharper than about 23 degrees when longer."""


def check_manufacturable(
    region: Region,
    material: Material,
    sheet: Sheet,
    backend: str = BACKEND,
    tolerance: float | None = None,
) -> list[Violation]:
    """Every violation of the material's rules (warnings included, rules set off skipped).

    A cut narrower than dust at the scene's `tolerance` (regions.dust_width) is not a cut
    but an artefact of the overlay, so no such hole or slit is reported; paper that narrow
    is reported as a bridge or strip like any other, since the paper parts there.
    """
    # measured without the grid's precision model: GEOS snap-rounds every buffer and overlay
    # of a shape that has one (regions.settle gives it to every design), at twice the cost
    polygon = shapely.set_precision(region.polygon, 0.0, mode="pointwise")
    dust = dust_width(tolerance)
    found: list[Violation] = []
    for rule in RULES:
        severity = material.severity_of(rule)
        if severity != "off":
            try:
                checked = CHECKS[rule](polygon, material, sheet, severity, backend)
                if rule == "hole":
                    checked = [v for v in checked if not _dust_cut(v, dust)]
            except GeometryFailure as exc:
                checked = [_unmeasured(rule, polygon, material, severity, exc)]
            # narrowest first, so that of several reports of one place the narrowest is kept
            found.extend(sorted(checked, key=lambda v: (v.width, v.location)))
    return _distinct(found)


def _dust_cut(v: Violation, dust: float) -> bool:
    """A hole nowhere wider than dust (the test regions.settle fills them by), or a slit
    narrower than dust across: an artefact of the overlay, not a cut."""
    if v.kind == "small_hole":
        return v.geometry is not None and is_dust(v.geometry, dust)
    return v.width < dust


def _unmeasured(rule: str, polygon: Polygon, material: Material, severity: str, exc) -> Violation:
    """A rule the geometry engine could not measure: reported, never passed in silence."""
    p = polygon.representative_point()
    limit = getattr(material, f"min_{rule}", 0.0)
    return Violation(
        rule,
        0.0,
        limit,
        (p.x, p.y),
        tuple(polygon.bounds),
        severity,
        f"{rule} could not be checked: {exc} (a bug in papercut_compiler; please report it)",
        "unmeasured",
    )


def point_contacts(
    polygon: Polygon, material: Material, sheet: Sheet, severity: str, backend: str
) -> list[Violation]:
    """Rings of the paper that touch each other (or themselves) at a point."""
    rings = np.array([polygon.exterior, *polygon.interiors])
    out = []
    for k in np.flatnonzero(~shapely.is_simple(rings)):
        x, y = rings[k].coords[0]
        out.append(_contact((x, y), material, severity, "a boundary of the paper touches itself"))
    tree = shapely.STRtree(rings)
    a, b = tree.query(rings, predicate="dwithin", distance=CONTACT)
    for i, j in sorted((int(i), int(j)) for i, j in zip(a, b, strict=True) if i < j):
        touch = shapely.shortest_line(rings[i], rings[j])
        (ax, ay), (bx, by) = touch.coords
        what = "the outline touches a hole" if i == 0 else "two holes touch"
        out.append(_contact(((ax + bx) / 2, (ay + by) / 2), material, severity, what))
    return out


def _contact(at, material, severity, what) -> Violation:
    x, y = at
    d = material.min_bridge
    return Violation(
        "point_contact",
        0.0,
        d,
        (x, y),
        (x - d, y - d, x + d, y + d),
        severity,
        f"point contact: {what}, so two parts meet at a corner and the paper splits there",
        "contact",
        geometry=shapely.Point(x, y),
    )


def bridges(polygon, material, sheet, severity, backend) -> list[Violation]:
    """Necks narrower than min_bridge that hold two parts of the paper together."""
    limit = material.min_bridge
    out = []
    parts = thin_parts(
        polygon,
        limit / 2,
        backend,
        lambda p: len(p.pieces) != 1,
        contacts=False,
        apart=True,
        necks=True,
    )
    for p in parts:
        if p.contacts > 0:
            what = f"bridge {mm(p.width, limit)} mm wide holds two parts together"
            out.append(_thin(p, "bridge", limit, severity, what, "neck"))
        elif p.width < limit:
            what = f"the whole design is narrower than a bridge (widest {mm(p.width, limit)} mm)"
            out.append(_thin(p, "bridge", limit, severity, what, "whole"))
    return out


def strips(polygon, material, sheet, severity, backend) -> list[Violation]:
    """Paper narrower than min_strip: thin spots in loops, tendrils, or the whole design."""
    limit = material.min_strip
    out = []
    found = thin_paper(
        polygon,
        limit / 2,
        backend,
        keep=lambda p: _counts(p, limit),
        tips=REACH * limit,
        rule=f"strip {limit!r}",
    )
    for p in found:
        if p.contacts == 0:
            kind, what = (
                "whole",
                f"the whole design is thinner than {limit:g} mm (widest {mm(p.width, limit)} mm)",
            )
        elif p.contacts >= 2 or len(p.pieces) >= 2:
            kind, what = "loop", f"strip of paper {mm(p.width, limit)} mm wide"
        else:
            kind, what = (
                "tendril",
                f"strip of paper {mm(p.width, limit)} mm wide, {p.reach:.2f} mm long",
            )
        out.append(_thin(p, "strip", limit, severity, what, kind))
    return out


def holes(polygon, material, sheet, severity, backend) -> list[Violation]:
    """Cuts narrower than min_hole: small holes and notches, and slits of larger ones."""
    limit = material.min_hole
    out = []
    found = thin_cuts(
        polygon,
        limit / 2,
        backend,
        keep=lambda p: _counts(p, limit),
        tips=REACH * limit,
        margin=4 * limit,
        rule=f"hole {limit!r}",
    )
    for p in found:
        if p.contacts == 0:
            kind, what = "small_hole", f"hole {mm(p.width, limit)} mm wide is too small to cut"
        else:
            kind, what = "slit", f"slit {mm(p.width, limit)} mm wide is too narrow to cut"
        out.append(_thin(p, "hole", limit, severity, what, kind))
    return out


def _around(bounds, at) -> tuple[float, float, float, float]:
    x0, y0, x1, y1 = bounds
    return (min(x0, at[0]), min(y0, at[1]), max(x1, at[0]), max(y1, at[1]))


def _counts(p: ThinPart, limit: float) -> bool:
    """A thin part that matters: isolated, joining paper twice, or longer than a corner's tip."""
    return p.contacts == 0 or p.contacts >= 2 or len(p.pieces) >= 2 or p.reach > REACH * limit


def _thin(p: ThinPart, rule: str, limit: float, severity: str, what: str, kind: str) -> Violation:
    return Violation(
        rule,
        p.width,
        limit,
        p.location,
        _around(p.polygon.bounds, p.location),
        severity,
        f"{what} (min_{rule} {limit:g} mm)",
        kind,
        geometry=p.polygon,
    )


def webs(polygon, material, sheet, severity, backend) -> list[Violation]:
    """Holes closer than min_web to each other or to the sheet's edge."""
    limit = material.min_web
    hole_polys = np.array([Polygon(r) for r in polygon.interiors])
    if len(hole_polys) == 0:
        return []
    out = []
    tree = shapely.STRtree(hole_polys)
    a, b = tree.query(hole_polys, predicate="dwithin", distance=limit)
    keep = a < b
    a, b = a[keep], b[keep]
    dist = shapely.distance(hole_polys[a], hole_polys[b])
    for i, j, d in sorted(zip(a.tolist(), b.tolist(), dist.tolist(), strict=True)):
        if d <= CONTACT:
            continue  # a point contact, reported as such
        at, bbox = _web_place(hole_polys[i], hole_polys[j], d, limit)
        pair = shapely.union_all([hole_polys[i], hole_polys[j]])
        out.append(
            Violation(
                "web",
                d,
                limit,
                at,
                bbox,
                severity,
                f"two holes {mm(d, limit)} mm apart (min_web {limit:g} mm)",
                "holes",
                geometry=pair,
            )
        )
    out.extend(_edge_webs(hole_polys, limit, sheet, severity))
    return out


def _web_place(a: Polygon, b: Polygon, d: float, limit: float) -> tuple[tuple, tuple]:
    """Where the web between holes `a` and `b` (`d` apart) is: the middle of the stretch of
    `a` nearest `b`, halfway across, and the box of both stretches closer than the limit.

    Two parallel sides are close along their whole length; the shortest line between them is
    one end of that stretch, and a strip rule that measures the same paper in its middle
    must see the same place (one violation per place).
    """
    (ax, ay), (bx, by) = shapely.shortest_line(a, b).coords
    at = ((ax + bx) / 2, (ay + by) / 2)
    bbox = (min(ax, bx), min(ay, by), max(ax, bx), max(ay, by))
    near_b = shapely.buffer(b, d + 0.01 * limit, quad_segs=4)
    near_a = shapely.buffer(a, d + 0.01 * limit, quad_segs=4)
    side_a = shapely.intersection(a.exterior, near_b)
    side_b = shapely.intersection(b.exterior, near_a)
    if side_a.is_empty or side_b.is_empty:
        return at, bbox
    # the side may meet the other's band only at points, which line_merge drops
    lines = shapely.get_parts(shapely.line_merge(side_a))
    if len(lines) == 0:
        return at, bbox
    stretch = max(lines, key=lambda g: g.length)
    if stretch.geom_type != "LineString" or stretch.length == 0:
        return at, bbox
    mid = stretch.interpolate(0.5, normalized=True)
    far = shapely.shortest_line(mid, b).coords[1]
    at = ((mid.x + far[0]) / 2, (mid.y + far[1]) / 2)
    x0, y0, x1, y1 = shapely.union(side_a, side_b).bounds
    return at, (min(x0, bbox[0]), min(y0, bbox[1]), max(x1, bbox[2]), max(y1, bbox[3]))


def _edge_webs(
    hole_polys: np.ndarray, limit: float, sheet: Sheet, severity: str
) -> list[Violation]:
    coords, owner = shapely.get_coordinates(
        shapely.get_exterior_ring(hole_polys), return_index=True
    )
    x, y = coords[:, 0], coords[:, 1]
    to_edge = np.minimum.reduce([x, y, sheet.width - x, sheet.height - y])
    out = []
    for k in sorted_unique(owner[to_edge < limit]):
        mine = np.flatnonzero(owner == k)
        v = mine[np.argmin(to_edge[mine])]
        d = float(to_edge[v])
        edge = np.argmin([x[v], y[v], sheet.width - x[v], sheet.height - y[v]])
        ties = mine[np.abs(to_edge[mine] - d) < 1e-6]
        side = np.argmin(
            np.stack([x[ties], y[ties], sheet.width - x[ties], sheet.height - y[ties]]), axis=0
        )
        ties = ties[side == edge]
        # the middle of the nearest stretch of the hole, halfway to the edge
        at = unique_rows(np.stack([x[ties], y[ties]], axis=1)).mean(axis=0)
        at[edge % 2] = (
            at[edge % 2] + (0.0 if edge < 2 else (sheet.width, sheet.height)[edge % 2])
        ) / 2
        out.append(
            Violation(
                "web",
                max(d, 0.0),
                limit,
                (float(at[0]), float(at[1])),
                _around(hole_polys[k].bounds, at),
                severity,
                f"hole {mm(d, limit)} mm from the sheet's edge (min_web {limit:g} mm)",
                "edge",
                geometry=hole_polys[k],
            )
        )
    return out


CHECKS: dict[str, Callable[..., list[Violation]]] = {
    "point_contact": point_contacts,
    "bridge": bridges,
    "web": webs,
    "strip": strips,
    "hole": holes,
}
"""Rule name -> its check, run in the order of settings.RULES."""

_PAPER = ("point_contact", "bridge", "web", "strip")
"""Rules about too little paper: one thin place is reported once, by the first rule that finds it."""


def _distinct(found: list[Violation]) -> list[Violation]:
    """Drop a paper violation at a place an earlier rule already reported; sort the rest.

    Each violation is compared only with the kept ones whose box, grown by the largest
    limit, holds its location (an R-tree query for all at once): every other pair fails
    `_same_place`'s box test, and comparing each with all kept was quadratic (16,000
    violations of a lattice of holes too small to cut: minutes)."""
    if not found:
        return []
    pad = max(max(v.limit for v in found), 0.0) * 1.001 + 1e-6
    x0, y0, x1, y1 = np.asarray([v.bbox for v in found], dtype=float).T
    grown = shapely.box(x0 - pad, y0 - pad, x1 + pad, y1 + pad)
    at, near = shapely.STRtree(grown).query(
        shapely.points([v.location for v in found]), predicate="intersects"
    )
    around: list[list[int]] = [[] for _ in found]
    for i, k in zip(at.tolist(), near.tolist(), strict=True):
        around[i].append(k)
    kept_at = [False] * len(found)  # only earlier ones are kept yet
    for i, v in enumerate(found):
        family = _PAPER if v.rule in _PAPER else ("point_contact",)
        if any(
            kept_at[k] and found[k].rule in family and _same_place(v, found[k]) for k in around[i]
        ):
            continue
        kept_at[i] = True
    kept = [v for v, keep in zip(found, kept_at, strict=True) if keep]
    order = {r: i for i, r in enumerate(RULES)}
    kept.sort(key=lambda v: (order[v.rule], round(v.location[1], 4), round(v.location[0], 4)))
    return kept


def _same_place(v: Violation, k: Violation) -> bool:
    """Whether `v` lies within the limit of the thin part (or the web) `k` reported."""
    x, y = v.location
    d = max(k.limit, v.limit)
    x0, y0, x1, y1 = k.bbox
    if not (x0 - d <= x <= x1 + d and y0 - d <= y <= y1 + d):
        return False
    if k.rule == "web" or k.geometry is None:
        return True
    return k.geometry.distance(shapely.Point(x, y)) <= d
