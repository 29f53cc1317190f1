"""Voronoi lattices (Figure 7 d): sites scattered in a region, uniformly at random or as blue
noise (Bridson's Poisson-disk sampling), optionally relaxed by Lloyd's algorithm.

Everything random comes from the numpy Generator passed in, so a seed fixes the output.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from ..regions import polygons_of


def uniform_sites(area: BaseGeometry, count: int, rng: np.random.Generator) -> np.ndarray:
    """`count` points uniformly distributed in `area` (rejection from its bounding box)."""
    x0, y0, x1, y1 = area.bounds
    shapely.prepare(area)
    out = np.empty((0, 2))
    fraction = max(area.area / ((x1 - x0) * (y1 - y0)), 1e-3)
    while len(out) < count:
        n = int((count - len(out)) / fraction * 1.2) + 16
        pts = rng.uniform((x0, y0), (x1, y1), size=(n, 2))
        out = np.vstack([out, pts[shapely.contains_xy(area, pts[:, 0], pts[:, 1])]])
    return out[:count]


def poisson_disk_sites(
    area: BaseGeometry, spacing: float, rng: np.random.Generator, attempts: int = 30
) -> np.ndarray:
    """Blue noise: points in `area` no closer than `spacing`, filling it (Bridson 2007)."""
    x0, y0, x1, y1 = area.bounds
    shapely.prepare(area)
    size = spacing / math.sqrt(2.0)
    nx, ny = int((x1 - x0) / size) + 1, int((y1 - y0) / size) + 1
    grid = np.full((ny, nx), -1, dtype=np.int64)
    points: list[tuple[float, float]] = []
    active: list[int] = []

    def cell(p):
        return int((p[1] - y0) / size), int((p[0] - x0) / size)

    def fits(p) -> bool:
        if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            return False
        r, c = cell(p)
        for i in grid[max(r - 2, 0) : r + 3, max(c - 2, 0) : c + 3].ravel():
            if i >= 0 and (points[i][0] - p[0]) ** 2 + (points[i][1] - p[1]) ** 2 < spacing**2:
                return False
        return bool(shapely.contains_xy(area, p[0], p[1]))

    def add(p) -> None:
        grid[cell(p)] = len(points)
        active.append(len(points))
        points.append(p)

    # One seed in every separate part of the area, so each part fills.
    for part in polygons_of(area):
        start = uniform_sites(part, 1, rng)[0]
        if fits(start):
            add((float(start[0]), float(start[1])))
    while active:
        k = int(rng.integers(len(active)))
        px, py = points[active[k]]
        radius = rng.uniform(spacing, 2.0 * spacing, attempts)
        angle = rng.uniform(0.0, 2.0 * math.pi, attempts)
        for r, a in zip(radius, angle, strict=True):
            q = (px + r * math.cos(a), py + r * math.sin(a))
            if fits(q):
                add(q)
                break
        else:
            active[k] = active[-1]
            active.pop()
    return np.asarray(points, dtype=float).reshape(-1, 2)


def voronoi_cells(sites: np.ndarray, area: BaseGeometry) -> np.ndarray:
    """The Voronoi cell of each site (in the sites' order), reaching past `area`'s bounds."""
    x0, y0, x1, y1 = area.bounds
    pad = max(x1 - x0, y1 - y0)
    frame = shapely.box(x0 - pad, y0 - pad, x1 + pad, y1 + pad)
    cells = shapely.voronoi_polygons(shapely.multipoints(sites), extend_to=frame, ordered=True)
    return np.asarray(shapely.get_parts(cells), dtype=object)


def lloyd(sites: np.ndarray, area: BaseGeometry, iterations: int) -> np.ndarray:
    """Move each site to the centroid of its cell within `area`, `iterations` times."""
    shapely.prepare(area)
    for _ in range(iterations):
        cells = voronoi_cells(sites, area)
        cut = ~shapely.contains_properly(area, cells)  # only cells at the edge need clipping
        cells[cut] = shapely.intersection(cells[cut], area)
        keep = ~shapely.is_empty(cells)
        sites = shapely.get_coordinates(shapely.centroid(cells[keep]))
    return sites
