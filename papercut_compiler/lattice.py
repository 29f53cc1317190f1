"""Cells of a tiling or Voronoi diagram -> holes (cells shrunk) or a lattice (edges thickened).

Section 4: "the edges in any tiling can be thickened to produce a valid paper-cut design". Each
cell shrinks by half the line width, so neighbouring holes are a line width apart; holes keep
`border` clear of the clip's boundary, so the lattice keeps a rim. The holes are disjoint and
none has a hole of its own (unless the clip has holes), so the paper left is one piece; the
caller checks it anyway.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from .regions import GRID, polygons_of

if TYPE_CHECKING:
    from .context import EvalContext
    from .regions import Value


def cell_holes(
    cells: Sequence[Polygon] | np.ndarray,
    clip: BaseGeometry,
    line: float,
    border: float,
    min_hole: float,
    rim: bool = False,
) -> list[Polygon]:
    """The holes: each cell shrunk by line/2, kept `border` inside `clip`, none narrower than
    `min_hole`. A sliver the clip's edge leaves of a cell could not be cut cleanly: it stays
    paper, or with `rim` its cell is joined to the neighbour it shares the longest edge with
    (the bar between them goes), so the window keeps the clip's outline as its rim rather than
    the tile edges behind the slivers."""
    cells = np.asarray(cells, dtype=object)
    inner = shapely.buffer(clip, -border, join_style="mitre") if border > 0 else clip
    if inner.is_empty or len(cells) == 0:
        return []
    shapely.prepare(inner)
    shrunk = shapely.buffer(cells, -line / 2.0, join_style="mitre", mitre_limit=10.0)
    inside = shapely.contains_properly(inner, shrunk)
    crossing = ~inside & ~shapely.is_empty(shrunk) & shapely.intersects(inner, shrunk)
    per_cell: list[list[Polygon]] = [[] for _ in range(len(cells))]
    whole = np.nonzero(inside)[0]
    parts, which = shapely.get_parts(shrunk[whole], return_index=True)  # a waisted cell: 2
    for i, part in zip(whole[which].tolist(), parts.tolist(), strict=True):
        per_cell[i].append(part)
    clipped = shapely.intersection(shrunk[crossing], inner, grid_size=GRID)
    for i, g in zip(np.nonzero(crossing)[0], clipped, strict=True):
        per_cell[i] = polygons_of(g)
    known: dict[int, tuple[Polygon, bool]] = {}
    if rim and min_hole > 0:
        per_cell = _join_slivers(cells, per_cell, inner, line, min_hole, known)
        per_cell = _join_corners(cells, per_cell, inner, line, min_hole)
    return wide_enough([h for holes in per_cell for h in holes], min_hole, known)


def _cell_hole(cell: BaseGeometry, inner: BaseGeometry, line: float) -> list[Polygon]:
    """One cell's holes: shrunk by line/2 (a waisted cell gives two), clipped to `inner`."""
    shrunk = shapely.buffer(cell, -line / 2.0, join_style="mitre", mitre_limit=10.0)
    if shrunk.is_empty or not shapely.intersects(inner, shrunk):
        return []
    if shapely.contains_properly(inner, shrunk):
        return list(shapely.get_parts(shrunk))
    return polygons_of(shapely.intersection(shrunk, inner, grid_size=GRID))


def _any_wide(per_cell: list, min_hole: float, known: dict) -> list[bool]:
    """Whether each cell has a hole at least `min_hole` wide: one erosion of every hole at
    once, instead of one buffer call per hole. Each hole's answer goes into `known` (by id,
    with the hole, which keeps the id from being reused) for wide_enough."""
    flat = [h for holes in per_cell for h in holes]
    if not flat:
        return [False] * len(per_cell)
    owner = np.repeat(np.arange(len(per_cell)), [len(h) for h in per_cell])
    wide = ~shapely.is_empty(shapely.buffer(np.asarray(flat, dtype=object), -min_hole / 2.0, quad_segs=2))
    known.update((id(h), (h, w)) for h, w in zip(flat, wide.tolist(), strict=True))
    return (np.bincount(owner, weights=wide, minlength=len(per_cell)) > 0).tolist()


def _join_slivers(cells, per_cell: list, inner, line: float, min_hole: float, known: dict) -> list:
    """Each cell whose holes are all too narrow joined to the neighbour (with a wide hole) it
    shares the longest edge with; the joined cells shrunk and clipped again."""

    ok = _any_wide(per_cell, min_hole, known)
    narrow = [i for i, h in enumerate(per_cell) if h and not ok[i]]
    if not narrow:
        return per_cell
    # every (narrow cell, wide neighbour) pair and the length of edge they share, in bulk
    ask, near = shapely.STRtree(cells).query(cells[narrow], predicate="dwithin", distance=GRID * 10)
    src, dst = np.asarray(narrow)[ask], near
    keep = (dst != src) & np.asarray(ok, dtype=bool)[dst]
    src, dst = src[keep], dst[keep]
    shared = shapely.length(
        shapely.intersection(shapely.boundary(cells[src]), shapely.buffer(cells[dst], GRID * 10, quad_segs=16))
    )
    edges: dict[int, list] = {}
    for i, j, length in zip(src.tolist(), dst.tolist(), shared.tolist(), strict=True):
        edges.setdefault(i, []).append((length, -j, j))
    into: dict[int, list[int]] = {}
    for i in narrow:
        if i in edges and max(edges[i])[0] > line:
            into.setdefault(max(edges[i])[2], []).append(i)
    out = list(per_cell)
    for j, joined in sorted(into.items()):
        merged = shapely.union_all([cells[j], *(cells[i] for i in joined)], grid_size=GRID)
        out[j] = _cell_hole(merged, inner, line)
        for i in joined:
            out[i] = []
    return out


CORNER = 0.5
"""With `rim`, the cells with a hole within this many cell widths of a corner of the window
become one hole."""

SHARP = 100.0
"""A convex vertex of the window's outline narrower than this inside (degrees) is a corner:
a square's, not a hexagon's, whose 120 degrees leave a bar room to meet the rim."""


def _join_corners(cells, per_cell: list, inner, line: float, min_hole: float) -> list:
    """The cells whose holes reach into a corner of `inner` joined into one hole, so that the
    window keeps its corner: one hole fills it, and no bar meets the rim there, where it would
    leave a sliver of a hole between itself and the rim running into the corner. Where a bar
    of a cell left out ends near the rim, the part of the hole between them narrower than
    min_hole goes (`_without_slivers`)."""
    sizes = np.sqrt(shapely.area(cells[[bool(h) for h in per_cell]]))
    if not len(sizes):
        return per_cell
    reach = CORNER * float(np.median(sizes))
    holes = [(i, h) for i, hs in enumerate(per_cell) for h in hs]
    if not holes:
        return per_cell
    tree = shapely.STRtree([h for _, h in holes])
    out = list(per_cell)
    for corner in _corners(inner):
        zone = corner.buffer(reach, quad_segs=4)
        near = sorted({holes[k][0] for k in tree.query(zone, predicate="intersects")})
        near = [i for i in near if out[i]]
        if len(near) < 2:
            continue
        merged = shapely.union_all([cells[i] for i in near], grid_size=GRID)
        first = near[0]
        out[first] = _without_slivers(MultiPolygon(_cell_hole(merged, inner, line)), min_hole)
        for i in near[1:]:
            out[i] = []
    return out


def _without_slivers(hole: BaseGeometry, min_hole: float) -> list[Polygon]:
    """`hole` less its parts narrower than `min_hole` that are more than the tip of a corner:
    what opening by min_hole/2 removes, where it removes more than it rounds off a right angle.
    The corners themselves stay sharp, like every other hole's."""
    r = min_hole / 2.0
    opened = shapely.buffer(shapely.buffer(hole, -r, quad_segs=8), r, quad_segs=8)
    tip = 2 * r * r * (1 - math.pi / 4)
    thin = [q for q in polygons_of(shapely.difference(hole, opened)) if q.area > tip]
    if not thin:
        return polygons_of(hole)
    return polygons_of(shapely.difference(hole, shapely.union_all(thin), grid_size=GRID))


def _corners(inner: BaseGeometry) -> list:
    """The convex vertices of `inner`'s outer rings narrower than SHARP inside."""
    out = []
    for poly in polygons_of(inner):
        ring = np.asarray(poly.exterior.coords)[:-1]
        if len(ring) < 3:
            continue
        ccw = poly.exterior.is_ccw
        prev, nxt = np.roll(ring, 1, axis=0) - ring, np.roll(ring, -1, axis=0) - ring
        cross = prev[:, 0] * nxt[:, 1] - prev[:, 1] * nxt[:, 0]
        convex = cross < 0 if ccw else cross > 0
        cos = (prev * nxt).sum(axis=1) / (np.hypot(*prev.T) * np.hypot(*nxt.T) + 1e-300)
        inside = np.degrees(np.arccos(np.clip(cos, -1.0, 1.0)))
        out.extend(shapely.Point(p) for p in ring[convex & (inside < SHARP)])
    return out


def wide_enough(holes: Sequence[Polygon], min_hole: float, known: dict | None = None) -> list[Polygon]:
    """The holes at least `min_hole` wide somewhere (the rest would be slivers a blade tears).
    `known` maps id(hole) to (hole, wide) for holes already measured at this min_hole."""
    holes = np.asarray(holes, dtype=object)
    if min_hole > 0 and len(holes):
        known = known or {}
        seen = [known.get(id(h), (None, False))[0] is h for h in holes]
        wide = np.array([known[id(h)][1] if s else False for h, s in zip(holes, seen, strict=True)])
        fresh = ~np.asarray(seen, dtype=bool)
        wide[fresh] = ~shapely.is_empty(shapely.buffer(holes[fresh], -min_hole / 2.0, quad_segs=2))
        holes = holes[wide]
    return list(holes)


def lattice(clip: BaseGeometry, holes: Sequence[Polygon]) -> BaseGeometry:
    """The paper left when `holes` are cut from `clip`: the thickened edges and the rim."""
    if not holes:
        return clip
    return shapely.difference(clip, MultiPolygon(list(holes)), grid_size=GRID)


def clip_area(clip: Value | None, ctx: EvalContext) -> BaseGeometry:
    """The area a lattice fills: the clip's paper (a pattern's holes), or the sheet inside its
    margin when there is no clip."""
    if clip is None:
        m, sheet = ctx.sheet.margin, ctx.sheet
        return shapely.box(m, m, sheet.width - m, sheet.height - m)
    return clip.geometry


def finish(
    node: object, ctx: EvalContext, clip: Value | None, area: BaseGeometry, holes: list, noun: str
) -> Value:
    """The leaf's value: the holes as a Pattern, or the lattice as paper (checked)."""
    from .regions import NotOnePiece, Region, as_pattern, as_pieces, as_region

    if not holes:
        ctx.fail(
            f"no {noun} fits inside the clip: make the cells larger or the line thinner", "line"
        )
    if getattr(node, "as_", "paper") == "holes":
        return as_pattern(MultiPolygon(holes))
    paper = lattice(area, holes)
    if clip is not None and not isinstance(clip, Region):
        return as_pieces(paper)
    try:
        return as_region(paper)
    except NotOnePiece as exc:
        ctx.invalid(
            f"the {noun} lattice is not one piece ({exc}): a {noun} that wholly surrounds a hole "
            "of the clip cuts the paper round that hole loose; shift the pattern (`offset`) or "
            "change its cell size so that an edge runs into the hole"
        )
