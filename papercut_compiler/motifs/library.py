"""The built-in motifs: conventionalised motifs of Chinese paper-cutting (Figure 8 of the paper).

Each is drawn in the unit motif frame: x along the stroke, y across it, height 1 (y in
[-0.5, 0.5]) and centred on the origin, so `size` scales it to millimetres. The shapes are
smooth curves sampled finely enough for a motif of 100 mm at 0.05 mm tolerance.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
import shapely
import shapely.affinity
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

_N = 400
"""Samples per curve in the unit frame."""


def tapered(centre: np.ndarray, half_width: np.ndarray) -> Polygon:
    """A band along a centreline with a varying half-width: how brush and knife draw motifs."""
    d = np.gradient(centre, axis=0)
    d /= np.maximum(np.hypot(*d.T), 1e-12)[:, None]
    n = np.column_stack([-d[:, 1], d[:, 0]])
    left = centre + half_width[:, None] * n
    right = centre - half_width[:, None] * n
    return shapely.make_valid(Polygon(np.vstack([left, right[::-1]])))


def _spiral(c: tuple[float, float], r0: float, r1: float, a0: float, a1: float) -> np.ndarray:
    a = np.linspace(a0, a1, _N)
    r = r0 * (r1 / r0) ** np.linspace(0.0, 1.0, _N)
    return np.column_stack([c[0] + r * np.cos(a), c[1] + r * np.sin(a)])


def _bezier(*p: tuple[float, float]) -> np.ndarray:
    t = np.linspace(0.0, 1.0, _N)[:, None]
    p0, p1, p2, p3 = (np.asarray(q, float) for q in p)
    return (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * p1 + 3 * (1 - t) * t**2 * p2 + t**3 * p3


def _rise_fall(t: np.ndarray, rise: float, tip: float) -> np.ndarray:
    """A width profile: 0 at t=0, full after `rise`, down to `tip` (a fraction) at t=1."""
    up = np.sin(np.pi / 2 * np.clip(t / rise, 0.0, 1.0)) ** 0.6
    return up * (1 - (1 - tip) * t)


def crescent() -> BaseGeometry:
    """Moon teeth (yueya wen): a crescent between two circular arcs, horns across the stroke."""
    y = np.linspace(-0.5, 0.5, _N)

    def arc(bulge: float) -> np.ndarray:
        r = (0.25 + bulge**2) / (2 * bulge)
        return np.column_stack([bulge - r + np.sqrt(r**2 - y**2), y])

    return Polygon(np.vstack([arc(0.24), arc(0.07)[::-1]]))


def sawtooth() -> BaseGeometry:
    """Sawtooth (juchi wen): one slender tooth; a row of them makes the serrated edge."""
    return Polygon([(-0.16, -0.5), (0.16, -0.5), (0.03, 0.5)])


def water() -> BaseGeometry:
    """Water (shui wen): a wave crest that rolls over into a curl."""
    tail = _bezier((-0.95, -0.42), (-0.55, -0.38), (-0.3, -0.1), (-0.25, 0.08))[:-1]
    curl = _spiral((0.12, 0.08), 0.37, 0.06, np.pi, -1.1 * np.pi)
    c = np.vstack([tail, curl])
    t = np.linspace(0.0, 1.0, len(c))
    return tapered(c, 0.085 * _rise_fall(t, 0.2, 0.25))


def fire() -> BaseGeometry:
    """Fire (huo wen): a flame of three tongues rising from one base."""
    main = _bezier((0.0, -0.5), (0.18, -0.15), (-0.18, 0.2), (0.06, 0.5))
    left = _bezier((-0.06, -0.46), (-0.2, -0.25), (-0.32, -0.05), (-0.26, 0.16))
    right = _bezier((0.06, -0.46), (0.22, -0.28), (0.34, -0.1), (0.3, 0.1))
    t = np.linspace(0.0, 1.0, _N)
    prof = np.sin(np.pi / 2 * np.clip(t / 0.12, 0, 1)) ** 0.5 * (1 - t) ** 0.9
    tongues = [tapered(main, 0.17 * prof), tapered(left, 0.1 * prof), tapered(right, 0.1 * prof)]
    return shapely.union_all(tongues)


def cloud() -> BaseGeometry:
    """Cloud (yun wen, the ruyi scroll): two lobes curling inwards from a shared point."""
    right = _spiral((0.3, 0.0), 0.3, 0.08, np.pi, -0.95 * np.pi)
    t = np.linspace(0.0, 1.0, _N)
    w = 0.06 * (1 - 0.6 * t)
    half = tapered(right, w)
    mirrored = shapely.affinity.scale(half, -1.0, 1.0, origin=(0, 0))
    joint = shapely.Point(0.0, 0.0).buffer(0.06, quad_segs=16)
    return shapely.union_all([half, mirrored, joint])


def petal() -> BaseGeometry:
    """Petal (hua ban): a teardrop, round at the stroke and pointed away from it."""
    t = np.linspace(0.0, 2 * np.pi, _N, endpoint=False)
    return Polygon(np.column_stack([0.36 * np.sin(t) * np.sin(t / 2), 0.5 * np.cos(t)]))


def willow_leaf() -> BaseGeometry:
    """Willow leaf (liuye wen): a long slender leaf pointed at both ends, slightly bowed."""
    t = np.linspace(0.0, 1.0, _N)
    centre = np.column_stack([0.07 * (1 - (2 * t - 1) ** 2), t - 0.5])
    return tapered(centre, 0.1 * np.sin(np.pi * t) ** 1.1)


def dot() -> BaseGeometry:
    """Dot: a round punch, the smallest motif."""
    return shapely.Point(0.0, 0.0).buffer(0.5, quad_segs=64)


def band() -> BaseGeometry:
    """Band: a plain strip; with `fit: stretch` it thickens the whole stroke."""
    return shapely.box(-0.5, -0.5, 0.5, 0.5)


def brush() -> BaseGeometry:
    """Brush: a calligraphic stroke, full in the middle and pointed at both ends."""
    x = np.linspace(-0.5, 0.5, _N)
    w = 0.5 * np.sin(np.pi * (x + 0.5)) ** 0.5
    return Polygon(np.vstack([np.column_stack([x, w]), np.column_stack([x, -w])[::-1]]))


def unit_frame(geom: BaseGeometry) -> BaseGeometry:
    """Scale and move a shape into the unit motif frame: height 1, bounding box centred at 0."""
    x0, y0, x1, y1 = geom.bounds
    if y1 - y0 <= 0:
        raise ValueError("a motif needs a positive height")
    moved = shapely.affinity.translate(geom, -(x0 + x1) / 2, -(y0 + y1) / 2)
    return shapely.affinity.scale(moved, 1 / (y1 - y0), 1 / (y1 - y0), origin=(0, 0))


BUILTIN: dict[str, Callable[[], BaseGeometry]] = {
    "crescent": crescent,
    "sawtooth": sawtooth,
    "water": water,
    "fire": fire,
    "cloud": cloud,
    "petal": petal,
    "willow_leaf": willow_leaf,
    "dot": dot,
    "band": band,
    "brush": brush,
}
"""Motif name -> its drawing (before `unit_frame`)."""

_CACHE: dict[str, BaseGeometry] = {}


def builtin_motif(name: str) -> BaseGeometry:
    """The built-in motif `name` in the unit frame (drawn once per process)."""
    if name not in _CACHE:
        _CACHE[name] = unit_frame(BUILTIN[name]())
    return _CACHE[name]
