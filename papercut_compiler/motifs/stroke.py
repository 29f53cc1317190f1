"""A stroke: a smooth path parametrised by arc length, with tangents and normals (Section 4).

Motifs are placed along a stroke and bent to follow it, as in skeletal strokes (Hsu and Lee):
a motif point (x, y) goes to `point(x) + y * normal(x)`, x being arc length along the stroke.
A stroke comes from SVG path data (parsed with svgelements) or from points joined by a
centripetal Catmull-Rom spline. Geometry in mm, y up; the normal is the tangent turned left.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from dataclasses import dataclass, field

import numpy as np

from ..leaves.svgpath import dedupe, flatten_curve, flatten_path


def catmull_rom(points: Sequence[Sequence[float]], closed: bool, tolerance: float) -> np.ndarray:
    """A centripetal Catmull-Rom spline through `points` (no cusps or self-loops within a span)."""
    p = dedupe(np.asarray(points, dtype=float))
    if len(p) < 3:
        return p
    if closed:
        ext = np.vstack([p[-1], p, p[0], p[1]])
    else:
        ext = np.vstack([2 * p[0] - p[1], p, 2 * p[-1] - p[-2]])
    out = [ext[1:2]]
    for i in range(1, len(ext) - 2):
        p0, p1, p2, p3 = ext[i - 1], ext[i], ext[i + 1], ext[i + 2]
        out.append(flatten_curve(_cr_span(p0, p1, p2, p3), tolerance)[1:])
    return np.concatenate(out)


def _cr_span(p0, p1, p2, p3) -> Callable[[np.ndarray], np.ndarray]:
    # Barry-Goldman pyramid with knot steps |d|^0.5 (centripetal parametrisation).
    t1 = np.linalg.norm(p1 - p0) ** 0.5 or 1e-9
    t2 = t1 + (np.linalg.norm(p2 - p1) ** 0.5 or 1e-9)
    t3 = t2 + (np.linalg.norm(p3 - p2) ** 0.5 or 1e-9)

    def fn(u: np.ndarray) -> np.ndarray:
        t = (t1 + u * (t2 - t1))[:, None]
        a1 = (t1 - t) / t1 * p0 + t / t1 * p1
        a2 = (t2 - t) / (t2 - t1) * p1 + (t - t1) / (t2 - t1) * p2
        a3 = (t3 - t) / (t3 - t2) * p2 + (t - t2) / (t3 - t2) * p3
        b1 = (t2 - t) / t2 * a1 + t / t2 * a2
        b2 = (t3 - t) / (t3 - t1) * a2 + (t - t1) / (t3 - t1) * a3
        return (t2 - t) / (t2 - t1) * b1 + (t - t1) / (t2 - t1) * b2

    return fn


@dataclass(frozen=True, eq=False)
class Stroke:
    """A polyline fine enough to stand for a smooth curve, with arc length s at each vertex."""

    points: np.ndarray
    closed: bool = False
    s: np.ndarray = field(init=False, repr=False)
    normals: np.ndarray = field(init=False, repr=False)

    def __post_init__(self) -> None:
        pts = dedupe(np.asarray(self.points, dtype=float))
        if self.closed and len(pts) > 2 and np.hypot(*(pts[-1] - pts[0])) > 1e-9:
            pts = np.vstack([pts, pts[:1]])
        if len(pts) < 2:
            raise ValueError("a stroke needs at least two distinct points")
        seg = np.diff(pts, axis=0)
        seglen = np.hypot(*seg.T)
        unit = seg / seglen[:, None]
        # Vertex tangents bisect the two neighbouring segments, so the normal turns smoothly.
        tang = np.vstack([unit[:1], unit[:-1] + unit[1:], unit[-1:]])
        if self.closed:
            tang[0] = tang[-1] = unit[-1] + unit[0]
        norm = np.hypot(*tang.T)
        bad = norm < 1e-9  # a hairpin: the bisector vanishes; use the incoming direction
        tang[bad] = np.vstack([unit[:1], unit])[bad]
        tang /= np.hypot(*tang.T)[:, None]
        object.__setattr__(self, "points", pts)
        object.__setattr__(self, "s", np.concatenate([[0.0], np.cumsum(seglen)]))
        object.__setattr__(self, "normals", np.column_stack([-tang[:, 1], tang[:, 0]]))

    @property
    def length(self) -> float:
        return float(self.s[-1])

    def refined(self, max_step: float) -> Stroke:
        """The same stroke with no segment longer than `max_step`, so normals turn only at corners."""
        p = self.points
        seg = np.hypot(*np.diff(p, axis=0).T)
        n = np.maximum(1, np.ceil(seg / max_step)).astype(int)
        # segment i in n[i] steps, k / n[i] of the way for k = 1..n[i]: all segments at once,
        # the same divisions, products and sums as one segment at a time
        i = np.repeat(np.arange(len(n)), n)
        k = np.arange(len(i)) - np.repeat(np.cumsum(n) - n, n) + 1
        f = (k / n[i])[:, None]
        return Stroke(np.concatenate([p[:1], p[i] + f * (p[i + 1] - p[i])]), self.closed)

    def frame(self, u: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Points, unit tangents and unit normals at arc lengths `u` (wrapped if closed).

        An open stroke continues straight past its ends, so a motif may overhang them.
        """
        u = np.asarray(u, dtype=float)
        L = self.length
        if self.closed:
            u = np.mod(u, L)
        i = np.clip(np.searchsorted(self.s, u, side="right") - 1, 0, len(self.s) - 2)
        seglen = self.s[i + 1] - self.s[i]
        f = (u - self.s[i]) / seglen
        pts = self.points[i] + f[:, None] * (self.points[i + 1] - self.points[i])
        fn = np.clip(f, 0.0, 1.0)[:, None]
        n = (1 - fn) * self.normals[i] + fn * self.normals[i + 1]
        n /= np.maximum(np.hypot(*n.T), 1e-12)[:, None]
        return pts, np.column_stack([n[:, 1], -n[:, 0]]), n

    def map(self, x: np.ndarray, y: np.ndarray) -> np.ndarray:
        """The skeletal-stroke mapping: arc length x and normal offset y to the sheet."""
        pts, _, n = self.frame(x)
        return pts + np.asarray(y, dtype=float)[:, None] * n


def strokes_from_path(d: str, tolerance: float) -> list[Stroke]:
    """One stroke per subpath of SVG path data, in sheet millimetres (y up as written)."""
    return [Stroke(pts, closed) for pts, closed in flatten_path(d, tolerance)]


def stroke_from_points(
    points: Sequence[Sequence[float]], *, smooth: bool, closed: bool, tolerance: float
) -> Stroke:
    """A stroke through `points`: a Catmull-Rom spline when `smooth`, else the polyline."""
    pts = catmull_rom(points, closed, tolerance) if smooth else np.asarray(points, float)
    return Stroke(pts, closed)
