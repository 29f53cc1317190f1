"""Morphological measurement: what an opening by half a width removes, and how thin it is.

Opening a shape by r (erode by r, dilate by r) keeps exactly the points a disc of radius r can
reach inside it. What it removes are the parts narrower than 2r: necks, strips, and the tips of
sharp corners. Each removed part is classified by where it meets the opened shape (its
contacts) and measured across its narrowest place.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass, replace

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, box
from shapely.geometry.base import BaseGeometry

from ..regions import (
    DUST_FLOOR,
    GRID,
    overlapping_groups,
    overlay,
    overlay_all,
    polygonal,
    polygons_of,
)
from ..unmasked import sorted_unique
from .crossings import meet_once, overlapping

QUAD_SEGS = 8
"""Segments per quarter circle in offsets: chord error r·(1 − cos 5.6°), under 0.5% of r."""

RINGS = 512
"""Shapes with up to this many rings are buffered by GEOS at once (fast enough, and the
measurements every example scene was checked against); larger ones ring by ring."""

GROW = 0
"""Shapes with up to this many rings are grown by GEOS at once: growing an erosion ring by
ring (its outline grown, less each hole shrunk) measured twice as fast at 277 rings."""

LOCAL = 256
"""Zones with up to this many vertices are intersected with a part as they are; with larger
ones (the main paper's), a part that provably meets the zone once (crossings.meet_once) is
not intersected at all, and the others are intersected with the zone clipped to their box."""

MANY = 2048
"""Segments keeps the edges near its boxes, not every edge of the rings near them, above this
many edges (below, sorting them out costs more than the lines it spares)."""

NECK = 0.01
"""A short neck (`_short_necks`) is reported when the paper across it is narrower than 2r by
more than this fraction of r, the tolerance of a width: where the paper is just 2r wide, the
erosion may part by rounding, two pieces a hair apart."""

BACKEND = "shapely"
"""shapely's buffer measured faster than manifold3d's offset here (bench/manufacture.py)."""


@dataclass(frozen=True)
class ThinPart:
    """A connected part that the opening removed, with its measurements."""

    polygon: Polygon
    contacts: int  # separate places where it meets the opened shape
    pieces: frozenset[int]  # which pieces of the opened shape it meets
    reach: float  # how far it extends beyond the opened shape (inf when it meets none; nan
    # when it meets the opened shape twice or two pieces of it, where no rule needs it)
    width: float  # narrowest width across it
    location: tuple[float, float]  # where that width is measured


def _plain(op: str, a: BaseGeometry, b: BaseGeometry) -> BaseGeometry:
    """`a op b` in floating point as measured so far; where GEOS refuses (a buffer can come
    back self-intersecting), the same overlay on valid inputs on the grid (regions.overlay)."""
    fn = {"intersection": shapely.intersection, "difference": shapely.difference}[op]
    try:
        return fn(a, b)
    except shapely.errors.GEOSException:
        return overlay(op, a, b)


def _plain_union(geoms: list) -> BaseGeometry:
    """The union of `geoms`, falling back like `_plain`."""
    try:
        return shapely.union_all(geoms)
    except shapely.errors.GEOSException:
        return overlay_all(geoms)


def offset(
    geom: BaseGeometry, delta: float, backend: str = BACKEND, rings: int = RINGS
) -> BaseGeometry:
    """`geom` grown by delta (shrunk when negative), with round joins."""
    if backend == "manifold":
        return _offset_manifold(geom, delta)
    return buffer_rings(geom, delta, QUAD_SEGS, rings)


def buffer_rings(
    geom: BaseGeometry, delta: float, quad_segs: int, rings: int = RINGS
) -> BaseGeometry:
    """`shapely.buffer(geom, delta)` of a polygonal geometry, worked out ring by ring.

    GEOS's buffer of a shape with thousands of separate rings (a lattice's holes) is
    quadratic in them: it finds each ring's depth against every other ring and assigns each
    hole of its result to a shell by a linear search. Offsets distribute over rings instead:
    a polygon grown by d is its outline grown by d less each of its holes shrunk by d (a disc
    of the complement lies in one of its parts), and shrunk by d it is its outline shrunk by
    d less each hole grown by d; a collection grown is the union of its polygons grown, and
    shrunk it is its polygons shrunk (they share no area). Each of those is a small buffer,
    and the unions and differences are overlays, which index their edges.
    """
    if _rings(geom) <= rings:
        return shapely.buffer(geom, delta, quad_segs=quad_segs)
    polys = polygons_of(geom)
    # The parts are made afresh: they keep the shape's precision grid (regions.GRID), on
    # which GEOS then buffers and overlays them, as it does the whole shape.
    grid = float(shapely.get_precision(polys[0]))

    def on_grid(geoms):
        return shapely.set_precision(geoms, grid, mode="pointwise") if grid > 0 else geoms

    outlines = shapely.buffer(
        on_grid(shapely.polygons(shapely.get_exterior_ring(np.asarray(polys, dtype=object)))),
        delta,
        quad_segs=quad_segs,
    )
    done = outlines.copy()
    holed = ~shapely.is_empty(outlines) & (
        shapely.get_num_interior_rings(np.asarray(polys, dtype=object)) > 0
    )
    for k in np.flatnonzero(holed).tolist():
        holes = shapely.buffer(
            on_grid(shapely.polygons(np.asarray(polys[k].interiors, dtype=object))),
            -delta,
            quad_segs=quad_segs,
        )
        holes = [h for h in holes if not h.is_empty]
        if holes:
            cut = union_local(holes, rings) if delta < 0 else _collect(polygons_of_all(holes))
            done[k] = _minus(outlines[k], on_grid(cut))
    done = done[~shapely.is_empty(done)].tolist()
    if not done:
        return Polygon()
    if delta < 0:
        return on_grid(_collect(polygons_of_all(done)))
    return on_grid(union_local(done, rings) if len(done) > 1 else done[0])


CRUMB = DUST_FLOOR * DUST_FLOOR
"""A contact of a thin part with the band of the opened shape smaller than this (mm²) is a
crumb of the overlay on the precision grid (5e-9 mm² seen), not a second place it meets."""


def _count_polygons(geom: BaseGeometry) -> int:
    """How many polygons of geom are larger than a crumb."""
    if geom.geom_type == "Polygon":
        return int(geom.area > CRUMB)
    if geom.geom_type == "MultiPolygon":
        return int(np.count_nonzero(shapely.area(shapely.get_parts(geom)) > CRUMB))
    return sum(p.area > CRUMB for p in polygons_of(geom))


def _rings(geom: BaseGeometry) -> int:
    """How many rings the polygons of a geometry have, about (nested collections count one)."""
    parts = shapely.get_parts(geom)
    return len(parts) + int(np.sum(shapely.get_num_interior_rings(parts)))


def _minus(outline: BaseGeometry, cut: BaseGeometry) -> BaseGeometry:
    """`outline` less `cut` (polygons that share no points with each other), where the cut
    polygons that lie strictly inside a polygon of `outline`, without holes of their own,
    become its holes as they are: an overlay would only copy them, after sorting thousands
    of rings into shells. The others are taken away by an overlay."""
    cuts = shapely.get_parts(cut)
    shells = np.asarray(polygons_of(outline), dtype=object)
    if len(cuts) == 0 or len(shells) == 0:
        return outline
    shapely.prepare(shells)
    owner, k = shapely.STRtree(cuts).query(shells, predicate="contains_properly")
    plain = shapely.get_num_interior_rings(cuts[k]) == 0
    owner, k = owner[plain], k[plain]
    inside = np.zeros(len(cuts), dtype=bool)
    inside[k] = True
    rest = cuts[~inside]
    out = []
    for i, shell in enumerate(shells):
        mine = cuts[k[owner == i]]
        if len(mine):
            rings = [*shell.interiors, *shapely.get_exterior_ring(mine)]
            shell = Polygon(shell.exterior, rings)
        out.append(shell)
    result = _collect(out)
    if len(rest):
        result = polygonal(_plain("difference", result, _collect(list(rest))))
    return result


def _collect(polys: list[Polygon]) -> BaseGeometry:
    """Polygons that share no area as one geometry."""
    return shapely.multipolygons(np.asarray(polys, dtype=object)) if polys else Polygon()


def polygons_of_all(geoms: list[BaseGeometry]) -> list[Polygon]:
    """The polygons with area of every geometry in `geoms`, in no particular order."""
    arr = np.asarray(geoms, dtype=object)
    if len(arr) == 0:
        return []
    kinds, area = shapely.get_type_id(arr), shapely.area(arr)
    if (kinds == 3).all():
        return arr[area > 0].tolist()
    out: list[Polygon] = []
    for g, kind, a in zip(arr.tolist(), kinds.tolist(), area.tolist(), strict=True):
        if kind == 3:
            if a > 0:
                out.append(g)
        else:
            out.extend(polygons_of(g))
    return out


def union_local(geoms: list[BaseGeometry], rings: int = RINGS) -> BaseGeometry:
    """The union of polygonal `geoms`, each group of overlapping ones united on its own.

    One union of tens of thousands of small polygons took GEOS time quadratic in them (its
    cascade merges ever larger collections); the groups that touch are found in an R-tree,
    and the unions of different groups share no area, so they are put together as they are.
    Up to `rings` polygons, one union (what every example scene was checked against).
    """
    arr = np.asarray(geoms, dtype=object)
    n = len(arr)
    if n == 0:
        return Polygon()
    if n <= rings:
        return polygonal(_plain_union(list(arr)))
    label = overlapping_groups(arr)
    count = int(label.max()) + 1
    order = np.argsort(label, kind="stable")
    starts = np.searchsorted(label[order], np.arange(count + 1))
    # a part that overlaps no other is its own union
    out = arr[order[starts[:-1]]]
    for k in np.flatnonzero(np.diff(starts) > 1).tolist():
        out[k] = _plain_union(list(arr[order[starts[k] : starts[k + 1]]]))
    return _collect(polygons_of_all(out))


def opening(geom: BaseGeometry, r: float, backend: str = BACKEND) -> BaseGeometry:
    """The morphological opening of `geom` by a disc of radius r (erode, then dilate)."""
    eroded = offset(geom, -r, backend)
    return eroded if eroded.is_empty else offset(eroded, r, backend)


def _offset_manifold(geom: BaseGeometry, delta: float) -> BaseGeometry:
    import manifold3d as m

    rings = []
    for p in polygons_of(geom):
        rings.append(np.asarray(p.exterior.coords)[:-1])
        rings.extend(np.asarray(h.coords)[:-1] for h in p.interiors)
    cs = m.CrossSection(rings, m.FillRule.EvenOdd)
    cs = cs.offset(delta, m.JoinType.Round, 2.0, 4 * QUAD_SEGS)
    polys = []
    for part in cs.decompose():
        contours = [np.asarray(c) for c in part.to_polygons()]
        # Clipper2 orients outer contours counter-clockwise (positive area), holes clockwise.
        outer = [c for c in contours if _signed_area(c) > 0]
        inner = [c for c in contours if _signed_area(c) <= 0]
        if outer:
            polys.append(Polygon(outer[0], inner))
    return MultiPolygon(polys) if polys else Polygon()


def _signed_area(c: np.ndarray) -> float:
    x, y = c[:, 0], c[:, 1]
    return 0.5 * float(np.dot(x, np.roll(y, -1)) - np.dot(np.roll(x, -1), y))


class Segments:
    """The edges of some rings, one LineString each, in an R-tree; `labels[i]` names edge i's owner.

    With `band`, also the zone within `band` of each owner's paper (`zone`), for telling the
    places where a thin part meets it apart.

    With `near` (boxes, one row x0, y0, x1, y1 each), only the edges whose box meets one of
    them are kept, in their order: every query whose answers lie in those boxes finds what it
    would among all edges. A lattice's thin parts are a few places of a paper
    of thousands of rings, and making a line of each of its edges cost more than the rule."""

    def __init__(
        self,
        geoms: list[BaseGeometry],
        band: float | None = None,
        near: np.ndarray | None = None,
    ):
        polys: list[Polygon] = []
        owners: list[int] = []
        for label, g in enumerate(geoms):
            mine = polygons_of(g)
            polys.extend(mine)
            owners.extend([label] * len(mine))
        self.lines = np.empty(0, dtype=object)
        self.labels = np.empty(0, dtype=int)
        if polys:
            # every ring of every owner at once; an edge joins two points of one ring
            rings, poly = shapely.get_rings(np.asarray(polys, dtype=object), return_index=True)
            if near is not None:
                boxes = shapely.box(near[:, 0], near[:, 1], near[:, 2], near[:, 3])
                kept = sorted_unique(shapely.STRtree(rings).query(boxes)[1])
                rings, poly = rings[kept], poly[kept]
            coords, ring = shapely.get_coordinates(rings, return_index=True)
            same = ring[:-1] == ring[1:]
            if same.any():
                ends = np.stack([coords[:-1][same], coords[1:][same]], axis=1)
                labels = np.asarray(owners)[poly[ring[:-1][same]]]
                if near is not None and len(ends) > MANY:
                    # and of those rings (the main outline is most of them), the edges that
                    # meet a box, in their order
                    lo, hi = ends.min(axis=1), ends.max(axis=1)
                    meet = sorted_unique(overlapping(near[:, :2], near[:, 2:], lo, hi, 0.0)[1])
                    ends, labels = ends[meet], labels[meet]
                if len(ends):
                    self.lines, self.labels = shapely.linestrings(ends), labels
        self.tree = shapely.STRtree(self.lines)
        self._geoms, self._band = geoms, band

    def _zone_index(self, parts: np.ndarray) -> tuple[np.ndarray, shapely.STRtree]:
        """The zones within the band of each owner's paper where they meet `parts`, and
        their R-tree (the bridge rule never counts contacts, and the zones are large buffers).

        An owner's hole shrunk by the band lies in the hole's box, so the holes whose box
        meets no part's are left out: the zone then differs only away from every part. The
        main paper of a lattice has thousands."""
        if self._band is None:
            raise ValueError("Segments made without a band have no zones")
        zones = np.asarray(self._geoms, dtype=object)
        simple = (shapely.get_type_id(zones) == 3) & (shapely.get_num_interior_rings(zones) == 0)
        zones[simple] = shapely.buffer(zones[simple], self._band, quad_segs=QUAD_SEGS)
        for k in np.flatnonzero(~simple):
            zones[k] = buffer_rings(_holes_near(zones[k], parts), self._band, QUAD_SEGS, GROW)
        return zones, shapely.STRtree(zones)

    def contacts(self, parts: np.ndarray) -> np.ndarray:
        """For each part, the number of separate places where it lies within the band of the
        owners' paper (the same as within the band of their edges, for a part outside the
        paper's erosion; every thin part is: it lies outside the opening, or in a waist,
        which reaches less than the band into a piece)."""
        zones, tree = self._zone_index(parts)
        which, k = tree.query(parts)
        shapely.prepare(zones)
        meets = shapely.intersects(zones[k], parts[which])
        which, k = which[meets], k[meets]
        out = np.zeros(len(parts), dtype=int)
        # a part that meets one large zone, and provably in one place: 1 (as the overlay's
        # 0 or 1 polygons are for the rules: a part that meets a piece meets it at least once)
        alone = np.bincount(which, minlength=len(parts))[which] == 1
        alone &= shapely.get_num_coordinates(zones[k]) > LOCAL
        once = np.zeros(len(which), dtype=bool)
        once[alone] = meet_once(parts[which[alone]], k[alone], zones)
        out[which[once]] = 1
        which, k = which[~once], k[~once]
        small = shapely.get_num_coordinates(zones[k]) <= LOCAL
        try:
            near = [shapely.intersection(parts[which[small]], zones[k[small]])]
        except shapely.errors.GEOSException:
            # a zone (a buffer) GEOS made crossing itself: each pair on its own, falling back
            pairs = zip(parts[which[small]], zones[k[small]], strict=True)
            near = [np.array([_plain("intersection", a, b) for a, b in pairs] or [], dtype=object)]
        for i, j in zip(which[~small].tolist(), k[~small].tolist(), strict=True):
            # clipped to the part's box first: the zone of the main paper is the whole design
            x0, y0, x1, y1 = parts[i].bounds
            clipped = shapely.clip_by_rect(zones[j], x0, y0, x1, y1)
            near.append(np.array([_plain("intersection", parts[i], clipped)], dtype=object))
        owner = np.concatenate([which[small], which[~small]])
        found = np.concatenate(near)
        met = ~shapely.is_empty(found)
        owner, found = owner[met], found[met]
        # a part that meets one zone: the polygons of what it has in it, counted at once
        alone = np.bincount(owner, minlength=len(parts))[owner] == 1
        one, at = found[alone], owner[alone]
        kind = shapely.get_type_id(one)
        poly = kind == 3
        out[at[poly]] = shapely.area(one[poly]) > CRUMB
        multi = kind == 6
        bits, whose = shapely.get_parts(one[multi], return_index=True)
        out[at[multi]] = np.bincount(whose[shapely.area(bits) > CRUMB], minlength=int(multi.sum()))
        for i, g in zip(at[~poly & ~multi].tolist(), one[~poly & ~multi], strict=True):
            out[i] = _count_polygons(g)
        # one that meets several: what it has in them together (in the order met)
        for i in sorted_unique(owner[~alone]).tolist():
            out[i] = _count_polygons(_plain_union(list(found[owner == i])))
        return out

    def near(self, geom: BaseGeometry, distance: float) -> np.ndarray:
        """Indices of the edges within `distance` of `geom`."""
        return np.sort(self.tree.query(geom, predicate="dwithin", distance=distance))

    def within(self, geom: BaseGeometry) -> BaseGeometry:
        """The edges clipped to `geom` and merged into lines."""
        idx = self.tree.query(geom, predicate="intersects")
        if len(idx) == 0:
            return shapely.GeometryCollection()
        lines = self.lines[np.sort(idx)]
        try:
            clipped = shapely.intersection(lines, geom)
        except shapely.errors.GEOSException:
            # GEOS's buffer of a valid part can come back crossing itself, and the clip then
            # fails ("side location conflict"): the same area, made valid
            clipped = shapely.intersection(lines, shapely.make_valid(geom))
        return shapely.line_merge(shapely.union_all(clipped))


def thin_parts(
    geom: BaseGeometry,
    r: float,
    backend: str = BACKEND,
    keep: Callable[[ThinPart], bool] | None = None,
    contacts: bool = True,
    tips: float = 0.0,
    rings: int = RINGS,
    apart: bool = False,
    near: bool = False,
    necks: bool = False,
) -> list[ThinPart]:
    """Every part of `geom` narrower than 2r (that `keep` accepts), measured; sorted by position.

    With `apart`, `keep` accepts only parts that meet no piece or two pieces or more (the
    bridge rule), and a polygon whose erosion is one piece has none: every part of it meets
    that piece, as the paper is connected and a part of it ends on the piece's dilation.

    With `contacts` false, parts are only told apart by the pieces they meet (1 contact for
    any), which is all the bridge rule needs, and much cheaper. A part too small to reach
    more than `tips` beyond the opened shape (a corner's tip, for a rule that only counts
    longer ones) gets that bound as its reach instead of a measurement. Shapes with up to
    `rings` rings are offset and united by one GEOS call each, larger ones ring by ring.
    With `near`, the closing that joins parts touching at points closes only the parts closer
    than eps to another (`_closing_near`): closing every corner's tip was a fifth of a check.
    With `necks`, the shortest necks too (thin_parts_of).

    Pieces are the connected parts of the erosion by r (where a disc of radius r can travel).
    A part narrower than 2r lies outside the opening, or where two pieces' dilations overlap
    (a short waist between two notches, which the opening bridges but no disc passes).
    Distances to the opening are distances to the erosion less r, so only the erosion is kept.
    """
    eroded = offset(geom, -r, backend, rings)
    # a speck of the erosion a grid step across is the buffer's artefact where the shape is
    # just 2r wide, not a place a disc travels: as a piece it made a "bridge" to the rest
    pieces = _wider_than_dust(polygons_of(eroded))
    if apart and len(pieces) == 1 and geom.geom_type == "Polygon":
        # no speck either: a part that ends on a speck's dilation alone meets no piece
        if len(polygons_of(eroded)) == 1:
            return []
    return thin_parts_of(
        geom, r, eroded, pieces, backend, keep, contacts, tips, rings, near=near, necks=necks
    )


def thin_parts_of(
    geom: BaseGeometry,
    r: float,
    eroded: BaseGeometry,
    pieces: list[Polygon],
    backend: str = BACKEND,
    keep: Callable[[ThinPart], bool] | None = None,
    contacts: bool = True,
    tips: float = 0.0,
    rings: int = RINGS,
    labels: list[int] | None = None,
    inside: tuple[float, float, float, float] | None = None,
    owned: Callable[[np.ndarray], np.ndarray] | None = None,
    near: bool = False,
    necks: bool = False,
) -> list[ThinPart]:
    """thin_parts of `geom`, given its erosion by r and the pieces of that erosion.

    A tile of a larger shape (manufacture/paper.py) says more: `labels` names the piece of
    the whole shape each piece belongs to (pieces of one label are one piece: no waist
    between them, one contact zone); slivers that do not meet the box `inside` are artefacts
    of the tile's edge and dropped; and `owned` (an array of parts -> which to keep) picks
    the parts the tile reports before any of them is classified. With `near`, only the
    parts closer than eps to another are closed (`_closing_near`).

    With `necks`, also the shortest necks (`_short_necks`): where two pieces come within
    2r + 2 eps of each other but their dilations by r overlap nowhere wider than dust, or
    not at all, the paper between them is a neck too short for the opening to remove more
    than dust (a bar that a disc's vertex meets 2 µm deep, across 0.04 mm), and it is
    reported when the paper across it is narrower than (2 - NECK) r. The paper rules ask
    for them; a cut that short is no slit.
    """
    # The opened boundary lies on the original one wherever the shape is wide; without this
    # margin their float difference leaves hairline slivers along every edge.
    eps = max(20 * GRID, 0.02 * r)
    grown = offset(eroded, r + eps, backend, GROW) if pieces else Polygon()
    slivers = polygons_of(_plain("difference", geom, grown))
    if inside is not None and slivers:
        box_ = shapely.bounds(np.asarray(slivers, dtype=object))
        x0, y0, x1, y1 = inside
        meet = (box_[:, 0] <= x1) & (box_[:, 2] >= x0) & (box_[:, 1] <= y1) & (box_[:, 3] >= y0)
        slivers = [s for s, m in zip(slivers, meet.tolist(), strict=True) if m]
    owners = pieces if labels is None else _grouped(pieces, labels)
    removed = union_local([*slivers, *polygons_of_all(_waists(pieces, r, labels))], rings)
    # A waist and the slivers beside it touch at points: close them into one part.
    removed = _closing_near(removed, eps / 2, rings) if near else _closing(removed, eps / 2, rings)
    # parts nowhere wider than dust are artefacts of the overlay, not paper (regions.settle)
    parts = _wider_than_dust(polygons_of(removed), 4 * eps * eps)
    short = _short_necks(geom, pieces, owners, parts, r, eps, labels) if necks else []
    if (parts or short) and owned is not None:
        mine = owned(np.asarray([*parts, *(n.polygon for n in short)], dtype=object)).tolist()
        k = len(parts)
        parts = [p for p, m in zip(parts, mine[:k], strict=True) if m]
        short = [n for n, m in zip(short, mine[k:], strict=True) if m]
    found: list[ThinPart] = []
    if parts:
        # A part's classification looks at the pieces' edges within r + 3 eps of it, and its
        # reach at the nearest from each of its points: no further than that plus its diagonal.
        box = shapely.bounds(np.asarray(parts, dtype=object))
        grow = r + 4 * eps + np.hypot(box[:, 2] - box[:, 0], box[:, 3] - box[:, 1])
        edges = Segments(owners, r + 3 * eps, _grown(box, grow)) if pieces else None
        found = _classify(parts, edges, eps, r, contacts, tips)
        found = [t for t in found if keep is None or keep(t)]
    # a short neck meets two pieces, each in one place
    short = [replace(n, contacts=2 if contacts else 1) for n in short]
    short = [n for n in short if keep is None or keep(n)]
    if not found and not short:
        return []
    # a width is measured between the sides within 2r of the part
    box = shapely.bounds(np.asarray([t.polygon for t in [*found, *short]], dtype=object))
    sides = Segments([geom], near=_grown(box, np.full(len(box), 2.5 * r + eps)))
    shapely.prepare(geom)
    result = [_measure_width(t, sides, geom, r) for t in found]
    for n in short:
        width, where = _across(n.polygon, sides, geom, r)
        if width is not None and width < (2 - NECK) * r:
            result.append(replace(n, width=width, location=where))
    result.sort(key=lambda t: (round(t.location[1], 6), round(t.location[0], 6)))
    return result


def _short_necks(
    geom: BaseGeometry,
    pieces: list[Polygon],
    owners: list[BaseGeometry],
    parts: list[Polygon],
    r: float,
    eps: float,
    labels: list[int] | None,
) -> list[ThinPart]:
    """The paper between two pieces within 2r + 2 eps of each other whose waist (`_waists`)
    is nowhere wider than dust, or empty: where their dilations by r + eps overlap, each
    polygon of it that meets both dilations by r (so the paper joins them through it), and
    that no part of `parts` meeting both pieces comes within 2r of (that part's flanks are
    the neck's: it reports the neck already). Unmeasured;
    `pieces` holds the labels of the two pieces (their indices without `labels`).

    Such a neck is so short that the slivers it leaves lie within the opening's margin eps,
    and a disc of radius r from either side covers it, so thin_parts_of's parts miss it."""
    if len(pieces) < 2:
        return []
    label = labels if labels is not None else list(range(len(pieces)))
    d = 2 * r + 2 * eps
    a, b = shapely.STRtree(pieces).query(pieces, predicate="dwithin", distance=d)
    tree = shapely.STRtree(parts) if parts else None
    none = (math.nan, math.nan)
    out = []
    for i, j in zip(a.tolist(), b.tolist(), strict=True):
        if i >= j or label[i] == label[j]:
            continue
        ax0, ay0, ax1, ay1 = pieces[i].bounds
        bx0, by0, bx1, by1 = pieces[j].bounds
        clip = (max(ax0, bx0) - d, max(ay0, by0) - d, min(ax1, bx1) + d, min(ay1, by1) + d)
        ci, cj = shapely.clip_by_rect(pieces[i], *clip), shapely.clip_by_rect(pieces[j], *clip)
        near_i = shapely.buffer(ci, r, quad_segs=QUAD_SEGS)
        near_j = shapely.buffer(cj, r, quad_segs=QUAD_SEGS)
        waist = polygons_of(polygonal(_plain("intersection", near_i, near_j)))
        if _wider_than_dust(waist, 4 * eps * eps):
            continue  # a part of thin_parts_of
        zone = polygonal(
            _plain(
                "intersection",
                shapely.buffer(ci, r + eps, quad_segs=QUAD_SEGS),
                shapely.buffer(cj, r + eps, quad_segs=QUAD_SEGS),
            )
        )
        if zone.is_empty:
            continue
        paper = shapely.clip_by_rect(geom, *zone.bounds)
        for p in polygons_of(polygonal(_plain("intersection", zone, paper))):
            if not (p.intersects(near_i) and p.intersects(near_j)):
                continue
            if tree is not None and any(
                parts[k].distance(owners[label[i]]) <= r + 3 * eps
                and parts[k].distance(owners[label[j]]) <= r + 3 * eps
                for k in tree.query(p, predicate="dwithin", distance=2 * r).tolist()
            ):
                continue
            pair = frozenset((label[i], label[j]))
            out.append(ThinPart(p, 1, pair, math.nan, math.nan, none))
    return out


def _grouped(pieces: list[Polygon], labels: list[int]) -> list[BaseGeometry]:
    """The pieces of each label (0, 1, ...) as one geometry each, in label order."""
    out: list[list[Polygon]] = [[] for _ in range(max(labels) + 1)]
    for p, label in zip(pieces, labels, strict=True):
        out[label].append(p)
    return [g[0] if len(g) == 1 else MultiPolygon(g) for g in out]


def _holes_near(geom: BaseGeometry, parts: np.ndarray) -> BaseGeometry:
    """A polygon `geom` with only the holes whose box meets the box of one of `parts`, on
    `geom`'s precision grid (anything else as it is)."""
    if geom.geom_type != "Polygon":
        return geom
    holes = np.asarray(geom.interiors, dtype=object)
    near = sorted_unique(shapely.STRtree(holes).query(parts)[1])
    if len(near) == len(holes):
        return geom
    kept = Polygon(geom.exterior, holes[near].tolist())
    grid = float(shapely.get_precision(geom))
    return shapely.set_precision(kept, grid, mode="pointwise") if grid > 0 else kept


def _grown(box: np.ndarray, by: np.ndarray) -> np.ndarray:
    """Boxes (rows x0, y0, x1, y1) grown by `by` on every side, one amount a row."""
    return box + np.stack([-by, -by, by, by], axis=1)


def _wider_than_dust(polys: list[Polygon], area_over: float = -1.0) -> list[Polygon]:
    """The polygons of area over `area_over` that are not dust at the floor width (not
    regions.is_dust(p, DUST_FLOOR), its three tests made for all of them at once), in order."""
    if not polys:
        return []
    arr = np.asarray(polys, dtype=object)
    area, length = shapely.area(arr), shapely.length(arr)
    w = DUST_FLOOR
    large = area > area_over
    dust = area < math.pi / 4 * w * w
    unsure = large & ~dust & ~(area > w * length)
    dust[unsure] = shapely.is_empty(shapely.buffer(arr[unsure], -w / 2, quad_segs=2))
    return arr[large & ~dust].tolist()


def _closing(geom: BaseGeometry, d: float, rings: int = RINGS) -> BaseGeometry:
    """`geom` grown by d and shrunk by d again (coarse round joins): parts closer than 2d
    become one."""
    return buffer_rings(buffer_rings(geom, d, 2, rings), -d, 2, rings)


def _closing_near(geom: BaseGeometry, d: float, rings: int = RINGS) -> BaseGeometry:
    """`_closing(geom, d)` of each group of the polygons of `geom` closer than 2d to each
    other; a polygon alone is left as it is. What the closing is for is joining the parts
    that touch at points, and closing every corner's tip cost more than the rest of a tile."""
    polys = polygons_of(geom)
    if len(polys) < 2:
        return geom
    arr = np.asarray(polys, dtype=object)
    label = overlapping_groups(arr, 2 * d)
    size = np.bincount(label)
    together = size[label] > 1
    if not together.any():
        return geom
    closed = polygons_of(_closing(_collect(arr[together].tolist()), d, rings))
    return _collect([*arr[~together].tolist(), *closed])


def waist_pairs(pieces: list[Polygon], r: float) -> list[tuple[int, int]]:
    """The pairs (i < j) of pieces whose dilations by r may overlap: within 2r."""
    if len(pieces) < 2:
        return []
    a, b = shapely.STRtree(pieces).query(pieces, predicate="dwithin", distance=2 * r)
    return [(i, j) for i, j in zip(a.tolist(), b.tolist(), strict=True) if i < j]


def _waists(pieces: list[Polygon], r: float, labels: list[int] | None = None) -> list[BaseGeometry]:
    """Where the dilations by r of two different pieces overlap, worked out locally (pieces
    of one label are parts of one piece)."""
    out = []
    for i, j in waist_pairs(pieces, r):
        if labels is not None and labels[i] == labels[j]:
            continue
        ax0, ay0, ax1, ay1 = pieces[i].bounds
        bx0, by0, bx1, by1 = pieces[j].bounds
        d = 2 * r
        clip = (max(ax0, bx0) - d, max(ay0, by0) - d, min(ax1, bx1) + d, min(ay1, by1) + d)
        near_i = shapely.buffer(shapely.clip_by_rect(pieces[i], *clip), r, quad_segs=QUAD_SEGS)
        near_j = shapely.buffer(shapely.clip_by_rect(pieces[j], *clip), r, quad_segs=QUAD_SEGS)
        out.append(polygonal(_plain("intersection", near_i, near_j)))
    return out


def _classify(
    parts: list[Polygon],
    edges: Segments | None,
    eps: float,
    r: float,
    count: bool = True,
    tips: float = 0.0,
) -> list[ThinPart]:
    """Where each part meets the opened shape: how many places, which pieces, how far it
    reaches. The R-tree queries are made for all parts at once."""
    none = (math.nan, math.nan)
    if edges is None:
        return [ThinPart(p, 0, frozenset(), math.inf, math.nan, none) for p in parts]
    arr = np.asarray(parts, dtype=object)
    which, edge = edges.tree.query(arr, predicate="dwithin", distance=r + 3 * eps)
    ids: list[set[int]] = [set() for _ in parts]
    for i, label in zip(which.tolist(), edges.labels[edge].tolist(), strict=True):
        ids[i].add(label)
    met = np.flatnonzero([bool(i) for i in ids])
    places = np.zeros(len(parts), dtype=int)
    if count and len(met):
        places[met] = edges.contacts(arr[met])
    # The reach tells a tendril from a corner's tip: only parts that meet one piece once
    # need it. A part meets the pieces' edges within r + 3 eps, so none of its points is
    # further from them than that plus its diagonal: a bound at most `tips` (less a margin
    # of eps for rounding) settles it without measuring.
    reach = np.full(len(parts), -np.inf)
    alone = np.array([len(i) == 1 for i in ids], dtype=bool) & (places <= 1)
    x0, y0, x1, y1 = shapely.bounds(arr).T
    bound = np.hypot(x1 - x0, y1 - y0) + 3 * eps
    short = alone & (bound + eps <= tips)
    reach[short] = r + bound[short]
    if count and (alone & ~short).any():
        met = np.flatnonzero(alone & ~short)
        coords, owner = shapely.get_coordinates(arr[met], return_index=True)
        (k, _), dist = edges.tree.query_nearest(
            shapely.points(coords), return_distance=True, all_matches=False
        )
        np.maximum.at(reach, met[owner[k]], dist)
    out = []
    for i, part in enumerate(parts):
        if not ids[i]:
            out.append(ThinPart(part, 0, frozenset(), math.inf, math.nan, none))
        elif not count:
            out.append(ThinPart(part, 1, frozenset(ids[i]), math.nan, math.nan, none))
        else:
            contacts = max(1, int(places[i]))
            far = max(0.0, float(reach[i]) - r) if alone[i] else math.nan
            out.append(ThinPart(part, contacts, frozenset(ids[i]), far, math.nan, none))
    return out


def _measure_width(t: ThinPart, sides: Segments, paper: BaseGeometry, r: float) -> ThinPart:
    """The part's narrowest width: across its flanks when it joins paper twice, else inscribed."""
    width = where = None
    if t.contacts >= 2 or len(t.pieces) >= 2:
        width, where = _across(t.polygon, sides, paper, r)
    # no disc of radius r fits in the part, so a width of 2r or more was measured elsewhere
    if width is None or width >= 2 * r:
        width, where = _inscribed(t.polygon, r)
    return replace(t, width=width, location=where)


def _inscribed(part: Polygon, r: float) -> tuple[float, tuple[float, float]]:
    """Twice the radius of the largest disc inside `part`, and its centre."""
    line = shapely.maximum_inscribed_circle(part, tolerance=max(r / 100, GRID))
    x, y = line.coords[0]
    return 2 * line.length, (x, y)


def _across(
    part: Polygon, sides: Segments, paper: BaseGeometry, r: float
) -> tuple[float | None, tuple | None]:
    """The narrowest distance between two sides of a part that joins paper on two sides.

    The sides are the shape's boundary within 2r of the part (a part may be a sliver beside
    one flank of the neck, the other flank up to 2r away): for a neck, its two flanks.
    """
    lines = sides.within(shapely.buffer(part, 2 * r, quad_segs=QUAD_SEGS))
    flanks = [s for s in shapely.get_parts(lines) if s.length > 0]
    if len(flanks) < 2:
        return None, None
    for reach in (0.05 * r, r):
        found = _facing(part, flanks, paper, reach)
        if found is not None:
            break
    else:
        return None, None
    dist, i, j = found
    # Where the flanks run parallel the narrowest place is a stretch: take its middle.
    close = shapely.intersection(flanks[i], shapely.buffer(flanks[j], dist + 0.01 * r))
    close = max(shapely.get_parts(close), key=lambda g: g.length, default=None)
    if close is None or close.length == 0:
        (ax, ay), (bx, by) = shapely.shortest_line(flanks[i], flanks[j]).coords
    else:
        a = close.interpolate(0.5, normalized=True)
        ax, ay = a.x, a.y
        (bx, by) = shapely.shortest_line(a, flanks[j]).coords[1]
    return float(dist), ((ax + bx) / 2, (ay + by) / 2)


def _facing(part: Polygon, flanks: list, paper: BaseGeometry, reach: float) -> tuple | None:
    """The closest pair of flanks whose shortest line crosses paper within `reach` of the part."""
    across = None
    for i in range(len(flanks)):
        for j in range(i + 1, len(flanks)):
            dist = shapely.distance(flanks[i], flanks[j])
            if across is not None and dist >= across[0]:
                continue
            # Facing flanks are measured across the paper of the part; not across a slit
            # beside it, nor between two pieces of one wiggly side clipped apart at the
            # edge of the search zone.
            mid = shapely.line_interpolate_point(
                shapely.shortest_line(flanks[i], flanks[j]), 0.5, normalized=True
            )
            if shapely.distance(part, mid) <= reach and shapely.intersects(paper, mid):
                across = (dist, i, j)
    return across


def cut_area(geom: BaseGeometry, margin: float) -> BaseGeometry:
    """What the blade cuts away: every hole, and the outside within `margin` of the design."""
    x0, y0, x1, y1 = geom.bounds
    frame = box(x0 - margin, y0 - margin, x1 + margin, y1 + margin)
    return _plain("difference", frame, geom)
