"""Which scene node made the part of the design where a violation is, so the user fixes the scene.

A violation is a thin place between boundaries; the node that made it is the one whose own
boundary passes there. Every operator above a leaf keeps that boundary too, so among the nodes
whose boundary is (nearly) as close as any, the one with the smallest area is the most specific.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import shapely
from shapely.geometry import Polygon

from ..errors import Position
from ..regions import Pattern, polygons_of
from .violation import Violation


def attribute(
    violations: list[Violation],
    node_values: dict[tuple, object],
    node_positions: dict[tuple, Position],
) -> list[Violation]:
    """The violations with `.node` (a data path) and `.position` (file:line:col) set.

    Anything with a violation's `location`, `width` and `limit` (a repair's Change) is named
    the same way."""
    if not violations or not node_values:
        return list(violations)
    points = shapely.points([v.location for v in violations])
    locs = sorted(node_values, key=lambda p: tuple(str(x) for x in p))
    dist = np.full((len(locs), len(violations)), np.inf)
    areas = np.zeros(len(locs))
    for k, loc in enumerate(locs):
        geom = getattr(node_values[loc], "geometry", None)
        if geom is None or geom.is_empty:
            continue
        rings = shapely.get_rings(np.array(polygons_of(geom)))
        if len(rings) == 0:
            continue
        tree = shapely.STRtree(rings)
        (which, _), d = tree.query_nearest(points, return_distance=True, all_matches=False)
        dist[k, which] = d
        areas[k] = _area(node_values[loc], geom)
    out = []
    for j, v in enumerate(violations):
        near = dist[:, j]
        if not np.isfinite(near).any():
            out.append(v)
            continue
        slack = near.min() + 0.25 * max(v.limit, v.width) + 1e-3
        candidates = [k for k in range(len(locs)) if near[k] <= slack]
        k = min(candidates, key=lambda k: (round(areas[k], 6), -len(locs[k]), str(locs[k])))
        out.append(dataclasses.replace(v, node=locs[k], position=node_positions.get(locs[k])))
    return out


def _area(value: object, geom) -> float:
    """A pattern's holes, or the paper with its holes filled: what the node spans."""
    if isinstance(value, Pattern):
        return float(geom.area)
    return float(sum(Polygon(p.exterior).area for p in polygons_of(geom)))
