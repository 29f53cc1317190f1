"""Cells of a tiling or Voronoi diagram -> holes (cells shrunk) or a lattice (edges thickened).

Section 4: "the edges in any tiling can be thickened to produce a valid paper-cut design". Each
cell shrinks by half the line width, so neighbouring holes are a line width apart; holes keep
`border` clear of the clip's boundary, so the lattice keeps a rim. The holes are disjoint and
none has a hole of its own (unless the clip has holes), so the paper left is one piece; the
caller checks it anyway.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon
from shapely.geometry.base import BaseGeometry

from ..regions import GRID, polygons_of

if TYPE_CHECKING:
    from ..context import EvalContext
    from ..regions import Value


def cell_holes(
    cells: Sequence[Polygon] | np.ndarray,
    clip: BaseGeometry,
    line: float,
    border: float,
    min_hole: float,
) -> list[Polygon]:
    """The holes: each cell shrunk by line/2, kept `border` inside `clip`, none narrower than
    `min_hole` (a sliver at the clip's edge could not be cut cleanly, so it stays paper)."""
    cells = np.asarray(cells, dtype=object)
    inner = shapely.buffer(clip, -border, join_style="mitre") if border > 0 else clip
    if inner.is_empty or len(cells) == 0:
        return []
    shrunk = shapely.buffer(cells, -line / 2.0, join_style="mitre", mitre_limit=10.0)
    shrunk = shapely.get_parts(shrunk[~shapely.is_empty(shrunk)])  # a waisted cell: 2 holes
    shapely.prepare(inner)
    inside = shapely.contains_properly(inner, shrunk)
    crossing = ~inside & shapely.intersects(inner, shrunk)
    edge = shapely.intersection(shrunk[crossing], inner, grid_size=GRID)
    holes = list(shrunk[inside])
    for g in edge:
        holes.extend(polygons_of(g))
    return wide_enough(holes, min_hole)


def wide_enough(holes: Sequence[Polygon], min_hole: float) -> list[Polygon]:
    """The holes at least `min_hole` wide somewhere (the rest would be slivers a blade tears)."""
    holes = np.asarray(holes, dtype=object)
    if min_hole > 0 and len(holes):
        wide = ~shapely.is_empty(shapely.buffer(holes, -min_hole / 2.0, quad_segs=2))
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
    from ..regions import NotOnePiece, Region, as_pattern, as_pieces, as_region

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
