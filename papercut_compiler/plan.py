"""Region -> CutPlan: which cut comes when.

Inner first: every hole of a one-piece Region lies inside its outline, so holes are cut before
the outline, which frees the design last.
"""

from __future__ import annotations

import numpy as np

from .cutplan import Cut, CutPlan
from .regions import Region


def _ring_points(ring) -> np.ndarray:
    pts = np.asarray(ring.coords, dtype=float)
    return pts[:-1] if len(pts) > 1 and np.array_equal(pts[0], pts[-1]) else pts


def plan_cuts(region: Region, sheet: tuple[float, float]) -> CutPlan:
    """Holes (in the order the design gives them) then the outline; travel from the origin."""
    poly = region.polygon
    cuts = [Cut(_ring_points(r), True, "hole", 1) for r in poly.interiors]
    cuts.append(Cut(_ring_points(poly.exterior), True, "outline", 0))
    pos = np.zeros(2)
    travel = 0.0
    for c in cuts:
        travel += float(np.hypot(*(c.points[0] - pos)))
        pos = c.points[0]
    travel += float(np.hypot(*pos))
    return CutPlan(sheet=sheet, cuts=tuple(cuts), travel=travel)
