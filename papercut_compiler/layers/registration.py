"""Registration: the same pin holes (or cross marks) cut in every layer, so the stack lines up.

The holes go near the four corners of the sheet's usable area (inside its margin, which is kept
free of cuts), all at the same inset, chosen as the smallest that leaves each hole inside every
layer's paper with `min_web` (and `min_bridge`) of paper around it: the holes never touch a
layer's own cuts. Where no inset up to a few centimetres does that, the scene is refused.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any

MAX_EXTRA_INSET = 30.0
"""How far (mm) past the tightest inset the holes may move inward looking for paper."""
STEP = 0.5


@dataclass(frozen=True)
class Registration:
    kind: str  # "holes" or "marks"
    centers: tuple[tuple[float, float], ...]
    shape: Any  # shapely geometry: the holes, all of them
    size: float


class NoRoom(Exception):
    """No inset leaves the registration holes clear of every layer's cuts."""


def hole_shape(kind: str, size: float, width: float, tolerance: float, at: tuple[float, float]):
    """One registration hole centred at `at`: a circle of diameter `size` flattened within
    `tolerance`, or a cross `size` across with arms `width` wide."""
    from shapely.geometry import Point, box
    from shapely.ops import unary_union

    x, y = at
    r = size / 2
    if kind == "holes":
        n = max(8, math.ceil(math.pi / math.acos(max(-1.0, 1 - tolerance / r))))
        return Point(x, y).buffer(r, quad_segs=max(2, math.ceil(n / 4)))
    w = width / 2
    return unary_union([box(x - r, y - w, x + r, y + w), box(x - w, y - r, x + w, y + r)])


def place(
    kind: str,
    size: float,
    width: float,
    sheet: tuple[float, float, float],
    papers: list,
    clearances: list[float],
    tolerance: float,
) -> Registration:
    """The registration holes for layers whose paper is `papers` (shapely polygons), each hole
    `clearances[k]` clear of layer k's cuts; NoRoom with the reason otherwise."""
    import shapely
    from shapely.ops import unary_union

    w, h, m = sheet
    base = size / 2 + max(clearances)
    for prepared in papers:
        shapely.prepare(prepared)
    inset = base
    while inset <= base + MAX_EXTRA_INSET + 1e-9:
        centers = _corners(w, h, m, inset)
        if (w - 2 * m) - 2 * inset < size or (h - 2 * m) - 2 * inset < size:
            break
        holes = [hole_shape(kind, size, width, tolerance, c) for c in centers]
        if all(
            paper.covers(hole.buffer(c, quad_segs=4))
            for paper, c in zip(papers, clearances, strict=True)
            for hole in holes
        ):
            return Registration(kind, tuple(centers), unary_union(holes), size)
        inset += STEP
    centers = _corners(w, h, m, base)
    holes = [hole_shape(kind, size, width, tolerance, c) for c in centers]
    missing = []
    for k, (paper, c) in enumerate(zip(papers, clearances, strict=True)):
        bad = [ctr for ctr, hole in zip(centers, holes, strict=True) if not paper.covers(hole.buffer(c, quad_segs=4))]
        if bad:
            missing.append((k, c, bad))
    raise NoRoom(missing)


def _corners(w: float, h: float, m: float, inset: float) -> list[tuple[float, float]]:
    lo_x, hi_x = m + inset, w - m - inset
    lo_y, hi_y = m + inset, h - m - inset
    return [(lo_x, lo_y), (hi_x, lo_y), (hi_x, hi_y), (lo_x, hi_y)]
