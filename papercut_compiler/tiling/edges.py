"""Tiling edge shapes: Bezier curves from control points, kept true to each edge's symmetry.

An edge runs from (0, 0) to (1, 0) in its own frame (Kaplan's Tactile convention). A J edge may
be any curve; a U edge is mirror-symmetric about x = 0.5 and an S edge is symmetric under a
half-turn about (0.5, 0), so for both only the first half's control points are given and the
rest follow; an I edge is both at once, so it stays straight.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

Control = Sequence[tuple[float, float]]


def bezier(points: np.ndarray, n: int) -> np.ndarray:
    """n + 1 points of the Bezier curve with control polygon `points` (Bernstein form)."""
    d = len(points) - 1
    t = np.linspace(0.0, 1.0, n + 1)[:, None]
    basis = np.hstack([math.comb(d, k) * t**k * (1 - t) ** (d - k) for k in range(d + 1)])
    return basis @ points


def segments_for(points: np.ndarray, length_mm: float, tolerance: float) -> int:
    """Chords that keep a Bezier of this control polygon within `tolerance` at `length_mm`."""
    d = len(points) - 1
    if d < 2:
        return 1
    # |B''| <= d(d-1) max|second difference|; a chord's sagitta is at most |B''| h^2 / 8.
    second = np.abs(np.diff(points, n=2, axis=0)).max() * d * (d - 1) * length_mm
    n = math.ceil(math.sqrt(second / (8.0 * max(tolerance, 1e-6))))
    return max(2, min(n, 256))


def symmetric_polygon(shape: str, control: Control) -> np.ndarray:
    """The whole edge's control polygon: the given points, then their image under the edge's
    symmetry (a Bezier whose control polygon is mirror- or half-turn-symmetric is so too)."""
    pts = np.asarray(control, dtype=float).reshape(-1, 2)
    if shape == "U":
        pts = np.vstack([pts, (pts * [-1.0, 1.0] + [1.0, 0.0])[::-1]])
    elif shape == "S":
        pts = np.vstack([pts, (pts * [-1.0, -1.0] + [1.0, 0.0])[::-1]])
    return np.vstack([[0.0, 0.0], pts, [1.0, 0.0]])


def edge_curve(shape: str, control: Control, length_mm: float, tolerance: float) -> np.ndarray:
    """The flattened curve of one edge shape, (0, 0) to (1, 0), within `tolerance` in mm."""
    poly = symmetric_polygon(shape, control)
    return bezier(poly, segments_for(poly, length_mm, tolerance))
