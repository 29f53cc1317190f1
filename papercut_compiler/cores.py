"""The cores of a polygon of paper: its connected parts once eroded by half the dust width.

`regions.settle` counts pieces of paper by their cores. Eroding a sheet with thousands of
holes (a tiling cut from a disc) is one GEOS buffer over every ring at once, the slowest step
of making such a design a Region. When the holes lie far apart, the answer is known without
it: the erosion is the eroded outline with each hole grown by the same amount, and it stays
one core. This module checks that case with a few bulk operations on the rings and builds the
core directly; any other polygon is eroded as before.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from shapely.geometry import Polygon

MANY_HOLES = 16
"""Below this many holes the plain erosion is as fast as the check."""

SPACING = 3.0
"""Rings at least this many half-widths apart cannot touch once each is offset by one
half-width (two would be the exact bound; the third leaves room for the offset curves'
flattening and the grid)."""


def cores(poly: Polygon, width: float) -> list[Polygon]:
    """The connected parts of `poly` eroded by width/2, largest first; [] when it is dust.

    A polygon with many holes, each hole at least SPACING half-widths from every other ring,
    an outline that erodes to one polygon and holes that grow without closing round paper,
    has exactly one core: the eroded outline less the grown holes, built ring by ring (the
    same part, up to the flattening of the offsets, that eroding the whole polygon gives).
    """
    import shapely

    from .regions import polygons_of

    one = _one_core(poly, width) if len(poly.interiors) >= MANY_HOLES else None
    if one is not None:
        return [one]
    return polygons_of(shapely.buffer(poly, -width / 2, quad_segs=2))


def one_core(poly: Polygon, width: float) -> bool:
    """Whether `poly` has exactly one core, decided from its rings without building it.

    True when `_one_core` would build one (the same conditions: many holes, far apart, an
    outline that erodes to one polygon, holes that grow without closing round paper). A
    hole star-shaped about its centroid cannot close round paper as it grows, so only the
    others are grown; and the core itself, which `settle` never looks at when there is one,
    is not assembled or validated. Under these conditions it is one valid polygon: every grown
    hole lies at least one half-width inside the eroded outline and from every other one.
    """
    if len(poly.interiors) < MANY_HOLES:
        return False
    far = _far_apart(poly, width)
    if far is None:
        return False
    holes = far[1]
    bent = holes[~_star(holes)]
    return bent.size == 0 or _grow_simply(bent, width / 2) is not None


def _one_core(poly: Polygon, width: float) -> Polygon | None:
    """The single core of `poly` when its holes are far apart (see `cores`), else None."""
    import numpy as np
    import shapely

    far = _far_apart(poly, width)
    if far is None:
        return None
    shell, holes = far
    grown = _grow_simply(holes, width / 2)
    if grown is None:
        return None  # a hole that closes round paper as it grows: that paper is a core
    core = shapely.polygons(shapely.get_exterior_ring(shell), holes=shapely.get_exterior_ring(grown))
    return core if bool(np.all(shapely.is_valid(core))) else None


def _far_apart(poly: Polygon, width: float):
    """(the outline eroded by width/2, the holes as polygons) when the outline erodes to one
    polygon and every hole is SPACING half-widths from the outline and from every other hole;
    else None."""
    import shapely

    r = width / 2
    rings = shapely.get_rings(poly)
    outline, holes = rings[0], shapely.polygons(rings[1:])
    shell = shapely.buffer(shapely.Polygon(outline), -r, quad_segs=2)
    if shell.geom_type != "Polygon" or shell.is_empty:
        return None
    shapely.prepare(outline)
    if shapely.dwithin(outline, holes, SPACING * r).any():
        return None
    if _any_near(holes, SPACING * r):
        return None
    return shell, holes


def _any_near(holes, d: float) -> bool:
    """Whether two of `holes` come within `d` of each other: the pairs whose boxes come that
    close, each pair once, measured with every hole prepared once."""
    import shapely

    x0, y0, x1, y1 = shapely.bounds(holes).T
    i, j = shapely.STRtree(holes).query(shapely.box(x0 - d, y0 - d, x1 + d, y1 + d))
    pair = i < j
    if not pair.any():
        return False
    shapely.prepare(holes)
    return bool(shapely.dwithin(holes[i[pair]], holes[j[pair]], d).any())


def _grow_simply(holes, r: float):
    """Each hole grown by `r`, or None when one of them does not stay a polygon without holes
    (it closes round paper, or comes apart)."""
    import shapely

    grown = shapely.buffer(holes, r, quad_segs=2)
    kinds = shapely.get_type_id(grown)
    if (kinds != 3).any() or (shapely.get_num_interior_rings(grown) > 0).any():
        return None
    return grown


def _star(holes):
    """For each hole (a polygon of a valid polygon's ring), whether it is star-shaped about its
    centroid: the centroid lies strictly on the inner side of every edge. Such a hole grown by
    any amount stays star-shaped about the same point, so it never closes round paper. (Every
    convex hole is one.)"""
    import numpy as np
    import shapely

    n = len(holes)
    centre = shapely.get_coordinates(shapely.centroid(holes))
    if len(centre) != n:  # an empty hole has no centroid: grow them all
        return np.zeros(n, dtype=bool)
    xy, ring = shapely.get_coordinates(shapely.get_exterior_ring(holes), return_index=True)
    edge = xy[1:] - xy[:-1]
    to = centre[ring[:-1]] - xy[:-1]
    side = edge[:, 0] * to[:, 1] - edge[:, 1] * to[:, 0]
    # the step from one ring to the next is not an edge, nor is a repeated point: neither counts
    side[(ring[1:] != ring[:-1]) | ~(edge != 0).any(axis=1)] = np.nan
    first = np.searchsorted(ring, np.arange(n))  # each ring's first vertex (the rings are in order)
    lo, hi = np.fmin.reduceat(side, first), np.fmax.reduceat(side, first)
    return (lo > 0) | (hi < 0)
