"""Rosettes and annuli: geometry repeated about a centre with cyclic or dihedral symmetry.

Traditional round paper-cuts are folded and cut: the part of the design in one wedge is
repeated by rotations (cyclic order n) or by rotations and mirrors (dihedral order n, which
folding gives). Many feature a centre surrounded by annuli of different orders (the paper's
future work, after Liu et al., "Digital papercutting", 2005).
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely import affinity
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from ..flatten import segments_for_arc
from ..regions import GRID


def _reach(geom: BaseGeometry, center: tuple[float, float]) -> float:
    coords = shapely.get_coordinates(geom)
    if len(coords) == 0:
        return 1.0
    return float(np.hypot(coords[:, 0] - center[0], coords[:, 1] - center[1]).max()) + 1.0


def sector(center: tuple[float, float], start: float, sweep: float, radius: float) -> Polygon:
    """The wedge from angle `start` through `sweep` degrees, reaching past `radius`."""
    steps = max(2, math.ceil(abs(sweep) / 10.0))
    far = radius / math.cos(math.radians(sweep / steps) / 2.0) * 1.01
    a = np.radians(start + np.linspace(0.0, sweep, steps + 1))
    arc = np.column_stack([center[0] + far * np.cos(a), center[1] + far * np.sin(a)])
    return Polygon(np.vstack([[center], arc]))


def circle(
    center: tuple[float, float],
    radius: float,
    tolerance: float,
    multiple: int = 1,
    start: float = 0.0,
) -> Polygon:
    """A circle within `tolerance`, its vertex count a multiple of `multiple` and one vertex at
    angle `start`, so the rotations and mirrors of an order dividing `multiple` map it onto
    itself exactly (a rosette drawn on it stays symmetric to the last vertex)."""
    n = segments_for_arc(radius, 2 * math.pi, tolerance, minimum=32)
    if multiple <= 4096:
        n = math.ceil(n / multiple) * multiple
    a = np.radians(start) + np.arange(n) * (2 * math.pi / n)
    return Polygon(
        np.column_stack([center[0] + radius * np.cos(a), center[1] + radius * np.sin(a)])
    )


def annulus(
    center: tuple[float, float],
    inner: float,
    outer: float,
    tolerance: float,
    multiple: int = 1,
    start: float = 0.0,
) -> BaseGeometry:
    """The band between two circles (a disc when `inner` is 0); see `circle`."""
    disc = circle(center, outer, tolerance, multiple, start)
    if inner <= 0:
        return disc
    hole = circle(center, inner, tolerance, multiple, start)
    return Polygon(disc.exterior, [hole.exterior])


def fundamental_wedge(
    center: tuple[float, float], order: int, dihedral: bool, axis: float, radius: float
) -> Polygon:
    """One wedge that the group's images tile the plane with: from the mirror `axis` through
    180/n degrees (dihedral), or 360/n degrees centred on `axis` (cyclic)."""
    if dihedral:
        return sector(center, axis, 180.0 / order, radius)
    return sector(center, axis - 180.0 / order, 360.0 / order, radius)


def images(
    geom: BaseGeometry, center: tuple[float, float], order: int, dihedral: bool, axis: float
) -> list[BaseGeometry]:
    """`geom` under every element of the cyclic group C_n, or of the dihedral group D_n with
    a mirror line through `center` at angle `axis`."""
    out = []
    base = [geom]
    if dihedral:
        # Reflect across the line at `axis`: rotate it onto the x axis, flip y, rotate back.
        flipped = affinity.rotate(geom, -axis, origin=center)
        flipped = affinity.scale(flipped, 1.0, -1.0, origin=center)
        base.append(affinity.rotate(flipped, axis, origin=center))
    for k in range(order):
        for g in base:
            out.append(affinity.rotate(g, 360.0 * k / order, origin=center) if k else g)
    return out


def rosette(
    geom: BaseGeometry,
    center: tuple[float, float],
    order: int,
    dihedral: bool,
    axis: float,
    fold: bool = False,
) -> BaseGeometry:
    """The union of `geom`'s images; with `fold`, only its part in the fundamental wedge is
    used, as when a folded sheet is cut."""
    if fold and (dihedral or order > 1):
        wedge = fundamental_wedge(center, order, dihedral, axis, _reach(geom, center))
        # Cut a hair (10 grid steps) past the wedge's sides, so neighbouring pieces overlap
        # rather than touch: pieces that only touch can part by a grid step when snapped.
        wedge = shapely.buffer(wedge, 10 * GRID, join_style="mitre")
        geom = shapely.intersection(geom, wedge, grid_size=GRID)
    return shapely.union_all(images(geom, center, order, dihedral, axis), grid_size=GRID)
