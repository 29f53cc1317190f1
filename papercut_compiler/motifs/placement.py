"""Motifs along strokes (Section 4): placement by spacing or count, and skeletal-stroke bending.

A motif lives in the unit frame (x along the stroke, y across, height 1). Each placed copy is
scaled to `size` mm, jittered from the seed, turned by `angle`, and then bent onto the stroke:
motif x becomes arc length and y the offset along the normal, as in skeletal strokes (Hsu and
Lee), so a crescent on a curve curves with it. The paper places motifs with Barla et al.'s
example-based synthesis; a one-dimensional arrangement by spacing is its simplest case.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ..leaves.svgpath import fill_rings, flatten_path
from ..regions import GRID
from .library import unit_frame
from .stroke import Stroke


@dataclass(frozen=True)
class Placement:
    """How motifs are laid along a stroke; lengths in mm, angles in degrees."""

    size: float
    stretch: float = 1.0
    spacing: float | None = None
    count: int | None = None
    fit: str = "spaced"
    offset: float = 0.0
    angle: float = 0.0
    alternate: bool = False
    size_jitter: float = 0.0
    angle_jitter: float = 0.0
    spacing_jitter: float = 0.0
    deform: bool = True
    min_width: float = 0.0


@dataclass(frozen=True)
class Pose:
    """One placed motif: centre at arc length `s`, scales, turn (degrees), mirrored across."""

    s: float
    sx: float
    sy: float
    angle: float
    mirrored: bool


def motif_length(motif: BaseGeometry) -> float:
    """The extent of a unit-frame motif along the stroke, in motif heights."""
    x0, _, x1, _ = motif.bounds
    return x1 - x0


def centres(
    length: float, closed: bool, item: float, spacing: float | None, count: int | None
) -> np.ndarray:
    """Arc lengths of motif centres: evenly spaced, the row centred on an open stroke.

    On an open stroke the first and last motif (of length `item`) end at the stroke's ends;
    on a closed one the spacing is adjusted so the ring closes evenly.
    """
    if closed:
        n = count if count is not None else max(1, round(length / spacing))
        return (np.arange(n) + 0.5) * (length / n)
    room = max(length - item, 0.0)
    if count is not None:
        n = count
        step = room / (n - 1) if n > 1 else 0.0
    else:
        n = int(math.floor(room / spacing + 1e-9)) + 1
        step = spacing
    start = (length - (n - 1) * step) / 2
    return start + step * np.arange(n)


def poses(
    stroke: Stroke, motif: BaseGeometry, p: Placement, rng: np.random.Generator
) -> list[Pose]:
    """Where each motif goes on `stroke`; draws three numbers per motif from `rng` in order."""
    item = motif_length(motif) * p.size * p.stretch
    if p.fit == "stretch":
        sx = stroke.length / motif_length(motif)
        return [Pose(stroke.length / 2, sx, p.size, p.angle, False)]
    spacing = p.spacing if p.spacing is not None else 1.25 * item
    s = centres(stroke.length, stroke.closed, item, spacing, p.count)
    jit = rng.uniform(-1.0, 1.0, size=(len(s), 3))
    step = stroke.length / len(s) if stroke.closed else spacing
    s = s + jit[:, 2] * p.spacing_jitter * step / 2
    k = 1.0 + jit[:, 0] * p.size_jitter
    a = p.angle + jit[:, 1] * p.angle_jitter
    return [
        Pose(
            float(s[i]),
            p.size * p.stretch * k[i],
            p.size * k[i],
            float(a[i]),
            p.alternate and i % 2 == 1,
        )
        for i in range(len(s))
    ]


def bend(
    stroke: Stroke, motif: BaseGeometry, pose: Pose, p: Placement, tolerance: float
) -> BaseGeometry:
    """One motif copy in sheet mm: scaled, turned, then bent along the stroke (or kept rigid)."""
    g = shapely.affinity.scale(motif, pose.sx, pose.sy, origin=(0, 0))
    g = shapely.affinity.rotate(g, pose.angle, origin=(0, 0))
    sign = -1.0 if pose.mirrored else 1.0
    if not p.deform:
        at, t, n = stroke.frame(np.array([pose.s]))

        def rigid(xy: np.ndarray) -> np.ndarray:
            return at + xy[:, :1] * t + (sign * (xy[:, 1:2] + p.offset)) * n

        return shapely.transform(g, rigid)

    def to_sheet(xy: np.ndarray) -> np.ndarray:
        return stroke.map(pose.s + xy[:, 0], sign * (xy[:, 1] + p.offset))

    # Coarse steps first (so a long straight motif edge bends at all), then split where the
    # bent edge strays from its chord: round the outside of a tight bend.
    g = shapely.segmentize(g, max(pose.sy / 4, tolerance))
    polys = []
    for q in shapely.get_parts(g):
        rings = [
            _bent_ring(np.asarray(r.coords), to_sheet, tolerance)
            for r in (q.exterior, *q.interiors)
        ]
        polys.append(Polygon(rings[0], rings[1:]))
    out = _union_copy(polys)
    # A motif taller than a bend is tight folds over on the inside; the structure method keeps
    # every face the outline encloses, so a fold is filled rather than cut out.
    return out if out.is_valid else shapely.make_valid(out, method="structure")


def bend_many(
    stroke: Stroke, motif: BaseGeometry, poses_: list[Pose], p: Placement, tolerance: float
) -> list[BaseGeometry]:
    """`bend` of each pose on one stroke (p.deform), each step one call for all the copies:
    the same arithmetic on each point as `bend` does copy by copy (shapely.affinity's scale
    and turn, the mapping, the midpoints each round), so each copy is the one `bend` makes."""
    n = len(poses_)
    if n == 0:
        return []
    many = np.empty(n, dtype=object)
    many[:] = [motif] * n
    per = int(shapely.get_num_coordinates(motif))
    sx = np.repeat([q.sx for q in poses_], per)
    sy = np.repeat([q.sy for q in poses_], per)
    turn = [_turn(q.angle) for q in poses_]
    cosp, sinp, xoff, yoff = (np.repeat([t[k] for t in turn], per) for k in range(4))

    def affine(c: np.ndarray) -> np.ndarray:
        x, y = c.T  # shapely.affinity.scale about (0, 0), then rotate about (0, 0)
        x, y = sx * x + 0.0 * y + 0.0, 0.0 * x + sy * y + 0.0
        return np.stack([cosp * x + -sinp * y + xoff, sinp * x + cosp * y + yoff]).T

    g = shapely.segmentize(
        shapely.transform(many, affine), np.maximum([q.sy / 4 for q in poses_], tolerance)
    )
    parts, copy = shapely.get_parts(g, return_index=True)
    rings, part = shapely.get_rings(parts, return_index=True)
    xy, ring = shapely.get_coordinates(rings, return_index=True)
    at_s = np.array([q.s for q in poses_])[copy[part]]  # each ring's pose
    sign = np.array([-1.0 if q.mirrored else 1.0 for q in poses_])[copy[part]]

    def to_sheet(pts: np.ndarray, r: np.ndarray) -> np.ndarray:
        return stroke.map(at_s[r] + pts[:, 0], sign[r] * (pts[:, 1] + p.offset))

    out = _bent_rings(xy, ring, to_sheet, tolerance)
    polys = shapely.polygons(shapely.linearrings(out[0], indices=out[1]), indices=part)
    result = np.empty(n, dtype=object)
    result[:] = [
        _union_copy(list(group)) for group in np.split(polys, np.flatnonzero(np.diff(copy)) + 1)
    ]
    # as `bend`: a fold over on the inside of a tight bend is filled (the structure method)
    valid = shapely.is_valid(result)
    return [
        g if ok else shapely.make_valid(g, method="structure")
        for g, ok in zip(result, valid, strict=True)
    ]


def _union_copy(polys: list[Polygon]) -> BaseGeometry:
    """The parts of one bent copy as one shape. A part folded over itself on a tight bend is
    not valid, and the union of such parts can fail in GEOS (a side location conflict): then
    each part is made valid first (the structure method, as `bend` does a whole copy)."""
    if len(polys) == 1:
        return polys[0]
    try:
        return shapely.union_all(polys)
    except shapely.errors.GEOSException:
        return shapely.union_all([shapely.make_valid(q, method="structure") for q in polys])


def _turn(angle: float) -> tuple[float, float, float, float]:
    """shapely.affinity.rotate's cos, sin and offsets for `angle` degrees about (0, 0)."""
    a = angle * math.pi / 180.0
    cosp, sinp = math.cos(a), math.sin(a)
    if abs(cosp) < 2.5e-16:
        cosp = 0.0
    if abs(sinp) < 2.5e-16:
        sinp = 0.0
    x0 = y0 = 0
    return cosp, sinp, x0 - x0 * cosp + y0 * sinp, y0 - x0 * sinp - y0 * cosp


def _bent_rings(
    xy: np.ndarray, ring: np.ndarray, to_sheet, tolerance: float, rounds: int = 10
) -> tuple[np.ndarray, np.ndarray]:
    """`_bent_ring` of many rings at once: their points `xy` (rows, ring by ring) and ring
    numbers; to_sheet(points, rings) maps points of the given rings. Returns the mapped
    points and their ring numbers. An edge joins two points of one ring."""
    out = to_sheet(xy, ring)
    for _ in range(rounds):
        same = ring[:-1] == ring[1:]
        mid = (xy[:-1] + xy[1:]) / 2
        m = to_sheet(mid, ring[:-1])
        bad = same & (np.hypot(*(m - (out[:-1] + out[1:]) / 2).T) > tolerance)
        if not bad.any():
            break
        at = np.nonzero(bad)[0] + 1
        xy = np.insert(xy, at, mid[bad], axis=0)
        out = np.insert(out, at, m[bad], axis=0)
        ring = np.insert(ring, at, ring[:-1][bad])
    return out, ring


def _bent_ring(xy: np.ndarray, to_sheet, tolerance: float, rounds: int = 10) -> np.ndarray:
    """`to_sheet` of a ring, with midpoints added wherever a mapped edge strays over tolerance."""
    out = to_sheet(xy)
    for _ in range(rounds):
        mid = (xy[:-1] + xy[1:]) / 2
        m = to_sheet(mid)
        bad = np.hypot(*(m - (out[:-1] + out[1:]) / 2).T) > tolerance
        if not bad.any():
            break
        at = np.nonzero(bad)[0] + 1
        xy = np.insert(xy, at, mid[bad], axis=0)
        out = np.insert(out, at, m[bad], axis=0)
    return out


def motifs_along(
    strokes: list[Stroke], motif: BaseGeometry, p: Placement, seed: int, tolerance: float
) -> BaseGeometry:
    """Every motif on every stroke, merged (overlapping copies become one shape)."""
    rng = np.random.default_rng(seed)
    placed = [(stroke, q) for stroke in strokes for q in poses(stroke, motif, p, rng)]
    if not placed:
        return shapely.Polygon()
    # Simplify the fine drawing once, for the largest copy: every copy is then within tolerance.
    largest = max(max(q.sx, q.sy) for _, q in placed)
    drawing = motif.simplify(tolerance / 2 / largest)
    fine = {id(s): s.refined(max(p.size / 8, tolerance)) if p.deform else s for s in strokes}
    if p.deform:
        parts = []
        for stroke in strokes:
            mine = [q for s, q in placed if s is stroke]
            parts += bend_many(fine[id(stroke)], drawing, mine, p, tolerance)
    else:
        parts = [bend(fine[id(s)], drawing, q, p, tolerance) for s, q in placed]
    polys = [q for g in parts for q in shapely.get_parts(g) if q.geom_type == "Polygon"]
    if p.min_width <= 0:
        return merge_overlapping(polys)
    # The width rule applies to the union, not to each copy: where bent copies overlap, their
    # outlines meet in notches and leave slivers between them that no single copy has.
    near = 2 * _radius(p.min_width, tolerance)
    kept = keep_widths(
        [shapely.union_all(g, grid_size=GRID) for g in clusters(polys, near)],
        p.min_width,
        tolerance,
    )
    return shapely.MultiPolygon(
        [q for g in kept for q in shapely.get_parts(g) if q.geom_type == "Polygon"]
    )


def _radius(width: float, tolerance: float) -> float:
    """A little more than half the width: the polygonal arcs of a buffer sit inside the circle."""
    return width / 2 * 1.02 + tolerance / 4


def _quad_segs(r: float, tolerance: float) -> int:
    return max(2, math.ceil((math.pi / 2) / math.acos(max(-1.0, 1 - tolerance / r))))


def blunt(geom: BaseGeometry, width: float, tolerance: float) -> BaseGeometry:
    """`geom` opened by a disc `width` wide: tips and strips narrower than a blade cuts are rounded.

    A sharp horn or tooth is what the motifs draw, but no blade cuts a hole (or leaves a strip)
    narrower than the material allows; opening keeps everything at least `width` across.
    """
    r = _radius(width, tolerance)
    quad = _quad_segs(r, tolerance)
    return geom.buffer(-r, quad_segs=quad).buffer(r, quad_segs=quad)


def keep_width(geom: BaseGeometry, width: float, tolerance: float) -> BaseGeometry:
    """`geom` with no part and no gap narrower than `width`: no tip, strip, notch, slit or
    waist, and no sliver between two copies of a motif, that a blade could not cut.

    Closing by a disc `width` wide fills the gaps narrower than that; the opening after it
    rounds off the tips and strips. Opening alone (`blunt`) leaves the notches where two copies
    of a motif meet. Where two copies nearly meet tip to tip, the closing joins them by a neck
    that the opening takes away again, or the opening leaves a waist between two notches that
    no disc passes; such places are joined by a bar `width` wide (`_joined`), on either side.
    Twice, since what the opening does to one side can leave a neck on the other.
    """
    return keep_widths([geom], width, tolerance)[0]


def keep_widths(geoms: list[BaseGeometry], width: float, tolerance: float) -> list[BaseGeometry]:
    """`keep_width` of each of `geoms`, every step one shapely call over all of them (each
    shape's result is the one it has alone: the steps work on each on its own)."""
    r = _radius(width, tolerance) * MARGIN
    quad = max(QUAD_SEGS, _quad_segs(r, tolerance))
    near = 2 * r + width
    before = np.empty(len(geoms), dtype=object)
    before[:] = geoms
    out = before
    for _ in range(2):
        out = _open_joined(_close_joined(out, r, near, quad), r, near, quad)
    kept = np.empty(len(geoms), dtype=object)
    for k, (g, was) in enumerate(zip(out, before, strict=True)):
        g = _fill_new_islands(g, was)
        # what is left of a copy the width nearly removed, a speck hardly wider than the disc
        parts = np.asarray(shapely.get_parts(g), dtype=object)
        if len(parts):
            small = shapely.area(parts) < SPECK_DISCS * math.pi * r * r
            thin = np.zeros(len(parts), bool)  # only a small part can be a speck: erode those
            thin[small] = shapely.is_empty(shapely.buffer(parts[small], -SPECK * r, quad_segs=2))
            g = shapely.MultiPolygon(list(parts[~(thin & small)]))
        kept[k] = g
    # The overlays leave runs of vertices microns apart, where GEOS's buffer (as the
    # manufacturability check erodes) can split off a speck; they move nothing visible.
    return list(shapely.simplify(kept, tolerance / 8))


def _fill_new_islands(out: BaseGeometry, before: BaseGeometry) -> BaseGeometry:
    """`out` with the enclosures that `before` did not have filled: where copies left the
    space between them open only by slits narrower than the width, the closing shuts it, and
    what it encloses (paper between holes, or a gap between paper motifs) would fall out."""
    parts = shapely.get_parts(out)
    if not shapely.get_num_interior_rings(parts).any():  # no enclosure at all (the usual case)
        return shapely.MultiPolygon([q for q in parts if q.geom_type == "Polygon"])
    old = [Polygon(ring) for q in shapely.get_parts(before) for ring in getattr(q, "interiors", [])]
    tree = shapely.STRtree(old) if old else None
    polys = []
    for q in parts:
        if q.geom_type != "Polygon":
            continue
        if not q.interiors:
            polys.append(q)
            continue
        kept = []
        for ring in q.interiors:
            inside = Polygon(ring).representative_point()
            if tree is not None and len(tree.query(inside, predicate="within")):
                kept.append(ring)
        polys.append(Polygon(q.exterior, kept))
    return shapely.MultiPolygon(polys)


def _open_joined(geoms: np.ndarray, r: float, near: float, quad: int) -> np.ndarray:
    """`geoms` (an array) each opened by a disc of radius r, the parts of its erosion closer
    than `near` joined."""
    eroded = shapely.buffer(geoms, -r, quad_segs=quad)
    several = np.flatnonzero(shapely.get_type_id(eroded) != 3)  # not one polygon: join parts
    eroded[several] = [_joined(e, r, near) for e in eroded[several]]
    return shapely.buffer(eroded, r, quad_segs=quad)


def _close_joined(geoms: np.ndarray, r: float, near: float, quad: int) -> np.ndarray:
    """`geoms` (an array) each closed by a disc of radius r, with the gaps around it opened as
    `_open_joined` opens the shape: the complement within a box around it, far enough out to
    change nothing near it. An empty shape stays as it is."""
    out = geoms.copy()
    live = np.flatnonzero(~shapely.is_empty(geoms))
    if len(live) == 0:
        return out
    m = 2 * near + 4 * r
    x0, y0, x1, y1 = shapely.bounds(geoms[live]).T
    frame = shapely.box(x0 - m, y0 - m, x1 + m, y1 + m)
    gaps = _open_joined(shapely.difference(frame, geoms[live]), r, near, quad)
    out[live] = shapely.intersection(
        shapely.difference(frame, gaps), shapely.box(x0 - m / 2, y0 - m / 2, x1 + m / 2, y1 + m / 2)
    )
    return out


def _joined(eroded: BaseGeometry, r: float, near: float) -> BaseGeometry:
    """`eroded` (the centres of the discs of radius r that make a shape) with every two parts
    closer than `near` joined along the line between their nearest points: dilated by r, two
    such parts would overlap in a waist, or leave a gap between them narrower than the width."""
    if eroded.geom_type == "Polygon":  # the common case: nothing to join
        return eroded
    parts = [q for q in shapely.get_parts(eroded) if q.geom_type == "Polygon"]
    if len(parts) < 2:
        return eroded
    a, b = shapely.STRtree(parts).query(parts, predicate="dwithin", distance=near)
    pairs = sorted((i, j) for i, j in zip(a.tolist(), b.tolist(), strict=True) if i < j)
    if not pairs:
        return eroded
    # a thin sliver along the line between the nearest points: dilated by r it is the bar
    bars = [
        shapely.shortest_line(parts[i], parts[j]).buffer(r / 64, quad_segs=1) for i, j in pairs
    ]
    return shapely.union_all([eroded, *bars])


SPECK = 1.2
SPECK_DISCS = 3.0
"""A part of keep_width's result with no disc SPECK times its own inside, and smaller than
SPECK_DISCS of them, is dropped: the remnant of a copy that the rule nearly removed, a speck
hardly wider than the width, which the manufacturability check measures as thinner than it
(its disc is a polygon). A crescent's horn the width wide but longer is kept."""

MARGIN = 1.04
"""keep_width's disc is this much wider than `blunt`'s, so that the manufacturability check,
which rolls a disc exactly the width through the shape, passes wherever keep_width's did."""

QUAD_SEGS = 8
"""Segments per quarter circle at least in keep_width's buffers, as the check uses."""


def merge_overlapping(polys: list[Polygon]) -> BaseGeometry:
    """The union of `polys`, overlaying only those that touch (most motifs stand apart)."""
    merged = [
        g[0] if len(g) == 1 else shapely.union_all(g, grid_size=GRID) for g in clusters(polys)
    ]
    return shapely.MultiPolygon(
        [q for m in merged for q in shapely.get_parts(m) if q.geom_type == "Polygon"]
    )


def clusters(polys: list[Polygon], near: float = 0.0) -> list[list[Polygon]]:
    """`polys` in groups that touch (or, with `near` > 0, come closer than `near`), each group
    in input order, the groups in the order of their first member."""
    from ..components import components

    if not polys:
        return []
    tree = shapely.STRtree(polys)
    if near > 0:
        i, j = tree.query(polys, predicate="dwithin", distance=near)
    else:
        i, j = tree.query(polys, predicate="intersects")
    n = len(polys)
    _, label = components(n, i, j)
    groups: dict[int, list[Polygon]] = {}
    for k, g in zip(label.tolist(), polys, strict=True):
        groups.setdefault(k, []).append(g)
    return list(groups.values())


def motif_from_path(d: str, size: float, tolerance: float) -> BaseGeometry:
    """A user motif from SVG path data (y up, as in the scene), in the unit frame."""
    return _path_motif(d, size, tolerance, flip=False)


def motif_from_svg(file: str, size: float, tolerance: float) -> BaseGeometry:
    """A user motif from an SVG file: every filled shape in it (SVG y down), in the unit frame."""
    from svgelements import SVG, Path, Shape

    shapes = [Path(e) for e in SVG.parse(file).elements() if isinstance(e, Shape)]
    geoms = [_path_motif(s, size, tolerance, flip=True, frame=False) for s in shapes if len(s) > 0]
    geoms = [g for g in geoms if not g.is_empty]
    if not geoms:
        raise ValueError("the SVG file has no filled shape")
    return unit_frame(shapely.union_all(geoms))


def _path_motif(
    d: object, size: float, tolerance: float, flip: bool, frame: bool = True
) -> BaseGeometry:
    from svgelements import Path

    path = d if isinstance(d, Path) else Path(str(d))
    box = path.bbox()
    if box is None:
        raise ValueError("the motif path is empty")
    height = box[3] - box[1]
    if height <= 0:
        raise ValueError("the motif path has no height")
    rings = [
        pts * (1, -1) if flip else pts for pts, _ in flatten_path(path, tolerance * height / size)
    ]
    geom = fill_rings(rings, "evenodd")
    if geom.is_empty:
        raise ValueError("the motif path encloses no area")
    return unit_frame(geom) if frame else geom
