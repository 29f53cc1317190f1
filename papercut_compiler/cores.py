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


def _one_core(poly: Polygon, width: float) -> Polygon | None:
    """The single core of `poly` when its holes are far apart (see `cores`), else None."""
    import numpy as np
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
    near, other = shapely.STRtree(holes).query(holes, predicate="dwithin", distance=SPACING * r)
    if (near != other).any():
        return None
    grown = shapely.buffer(holes, r, quad_segs=2)
    kinds = shapely.get_type_id(grown)
    if (kinds != 3).any() or (shapely.get_num_interior_rings(grown) > 0).any():
        return None  # a hole that closes round paper as it grows: that paper is a core
    core = shapely.polygons(shapely.get_exterior_ring(shell), holes=shapely.get_exterior_ring(grown))
    return core if bool(np.all(shapely.is_valid(core))) else None
