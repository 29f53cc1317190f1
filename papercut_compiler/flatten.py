"""Curves to polylines within a chord tolerance: the one place that decides how fine is fine."""

from __future__ import annotations

import math


def segments_for_arc(radius: float, sweep: float, tolerance: float, minimum: int = 8) -> int:
    """How many chords keep an arc of `radius` and `sweep` radians within `tolerance` (sagitta)."""
    if radius <= tolerance:
        return max(minimum, 4)
    step = 2.0 * math.acos(max(-1.0, 1.0 - tolerance / radius))
    return max(minimum, math.ceil(abs(sweep) / step))


def ellipse_points(cx: float, cy: float, rx: float, ry: float, angle_deg: float, tolerance: float):
    """Points of an ellipse (counter-clockwise), rotated by `angle_deg` about its centre."""
    import numpy as np

    n = segments_for_arc(max(rx, ry), 2 * math.pi, tolerance, minimum=16)
    t = np.linspace(0.0, 2 * math.pi, n, endpoint=False)
    x, y = rx * np.cos(t), ry * np.sin(t)
    a = math.radians(angle_deg)
    ca, sa = math.cos(a), math.sin(a)
    return np.column_stack([cx + ca * x - sa * y, cy + sa * x + ca * y])
