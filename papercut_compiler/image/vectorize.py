"""Vectorisation (Section 3.2; the paper used Autotrace): paper mask -> one smooth polygon in mm.

Marching squares (scikit-image, paper pixels 4-connected) gives sub-pixel outlines at level
0.5 without 90-degree staircases; a Gaussian along each outline removes the 45-degree zigzag
that remains, and Douglas-Peucker within `tolerance` keeps curves as dense as they need.
If smoothing would make the shape fall apart, it is retried with less smoothing, down to the
raw marching-squares outline, which follows the 4-connected raster exactly.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage


@dataclass(frozen=True)
class Placement:
    """Where the image lies on the sheet: lower-left corner (mm) and the size of a pixel (mm)."""

    x: float
    y: float
    pixel: float
    rows: int

    def to_sheet(self, rc: np.ndarray) -> np.ndarray:
        """(row, col) pixel-centre coordinates -> (x, y) mm, y up."""
        x = self.x + (rc[:, 1] + 0.5) * self.pixel
        y = self.y + (self.rows - (rc[:, 0] + 0.5)) * self.pixel
        return np.stack([x, y], axis=1)


def _rings(paper: np.ndarray) -> list[np.ndarray]:
    from skimage import measure

    padded = np.pad(paper.astype(np.float64), 1)
    return [
        c[:-1] - 1.0
        for c in measure.find_contours(padded, 0.5, fully_connected="low")
        if len(c) > 3
    ]


def _smooth(ring: np.ndarray, sigma: float) -> np.ndarray:
    if sigma <= 0 or len(ring) < 8:
        return ring
    return ndimage.gaussian_filter1d(ring, sigma, axis=0, mode="wrap")


def _polygon(rings: list[np.ndarray], place: Placement, sigma: float, tolerance: float):
    import shapely
    from shapely.geometry import Polygon

    polys = [Polygon(place.to_sheet(_smooth(r, sigma))) for r in rings]
    polys = [shapely.make_valid(p) if not p.is_valid else p for p in polys]
    polys.sort(key=lambda p: -p.area)
    shape = polys[0]
    for hole in polys[1:]:
        shape = (
            shape.difference(hole)
            if shape.contains(hole.representative_point())
            else shape.union(hole)
        )
    return shapely.simplify(shape, tolerance, preserve_topology=True)


def vectorize(paper: np.ndarray, place: Placement, tolerance: float, smoothing: float = 1.0):
    """The paper mask as shapely geometry in mm; one Polygon whenever the mask is one piece."""
    from shapely.geometry import Polygon

    rings = _rings(paper)
    if not rings:
        return Polygon()
    for sigma in (smoothing, smoothing / 2, 0.0):
        shape = _polygon(rings, place, sigma, tolerance)
        if shape.geom_type == "Polygon" and shape.is_valid:
            return shape
    return shape
