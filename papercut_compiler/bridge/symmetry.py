"""The symmetry of a design that falls apart, so that its bridges can keep it (`symmetric`).

A rosette or a mirror image is bridged once per orbit: each bridge found for one fundamental
region is repeated by every rotation (and reflection) that maps the design onto itself, so the
bridges have the design's symmetry. The symmetry is found, not declared: rotations of order n
about the design's centroid (largest n first, up to MAX_ORDER), then mirror lines through it,
each tested by mapping sample points of the outlines and measuring how far they land from an
outline.

A group's bridges may not fit: on a round design every order up to MAX_ORDER passes, and 48
bridges around a small island crowd each other out. So the planner is given the group found
and then its subgroups (the divisors of its order, keeping its mirror), largest first, and
keeps the first that bridges everything. A round design (one that a rotation by the golden
angle maps onto itself, which no finite order passes) has every rotation and mirror; it is
bridged with the fewest rotations the bridge count allows, at least two, and no mirror (the
straight bridges of a round design lie on its mirror lines already).
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .paper import PaperIndex

MAX_ORDER = 48
GOLDEN = 180.0 * (3.0 - math.sqrt(5.0))
"""degrees: the golden angle, far from every multiple of 360/n for small n, so only a round
design is mapped onto itself by it."""
TOLERANCE = 0.05
"""mm: a mapped outline point this close to an outline lies on it (outlines are chords within
the scene's tolerance of their curves, so a rotated vertex may land that far off a chord)."""


def _rotation(angle: float, c) -> np.ndarray:
    t = math.radians(angle)
    co, si = math.cos(t), math.sin(t)
    return np.array(
        [[co, -si, c[0] - co * c[0] + si * c[1]], [si, co, c[1] - si * c[0] - co * c[1]]]
    )


def _mirror(angle: float, c) -> np.ndarray:
    t = math.radians(2 * angle)
    co, si = math.cos(t), math.sin(t)
    return np.array(
        [[co, si, c[0] - co * c[0] - si * c[1]], [si, -co, c[1] - si * c[0] + co * c[1]]]
    )


def apply(m: np.ndarray, pts: np.ndarray) -> np.ndarray:
    """Points (n x 2) mapped by the 2 x 3 affine matrix m."""
    return pts @ m[:, :2].T + m[:, 2]


def lands_on(index: PaperIndex, points: np.ndarray, tolerance: float) -> bool:
    """Whether every point lies within `tolerance` of an outline segment: a `dwithin` query,
    which finds that faster than the distances to the nearest segments would."""
    import shapely

    near, _ = index.seg_tree.query(shapely.points(points), predicate="dwithin", distance=tolerance)
    return bool(np.bincount(near, minlength=len(points)).all())


def symmetry_groups(
    index: PaperIndex, tolerance: float = TOLERANCE, count: int = 1
) -> list[tuple[list[np.ndarray], str]]:
    """The design's symmetry (maps other than the identity, and a word for them) followed by
    the subgroups to fall back on when its bridges collide, largest first. A round design
    takes max(2, count) rotations; a group of order 1 (`none`) is listed only when nothing
    else was found."""
    import shapely

    pieces = np.array(index.pieces, dtype=object)
    c = shapely.centroid(shapely.union_all(pieces)).coords[0]
    pts = np.concatenate([index.seg_a, (index.seg_a + index.seg_b) / 2])
    if len(pts) > 4000:
        pts = pts[:: int(math.ceil(len(pts) / 4000))]

    few = pts[:: max(1, len(pts) // 200)]
    tiny = few[:: max(1, len(few) // 12)]

    def fits(m: np.ndarray) -> bool:
        # most maps fail on a few points already
        return all(lands_on(index, apply(m, sample), tolerance) for sample in (tiny, few, pts))

    if fits(_rotation(GOLDEN, c)):
        order = max(2, count)
        return [(_group(d, None, c), f"round, cyclic {d}") for d in _divisors(order) if d > 1]
    order = next((n for n in range(MAX_ORDER, 1, -1) if fits(_rotation(360.0 / n, c))), 1)
    steps = 2 * order
    axis = next(
        (k * 180.0 / steps for k in range(steps) if fits(_mirror(k * 180.0 / steps, c))), None
    )
    out = []
    for d in _divisors(order):
        if axis is None:
            if d > 1 or not out:
                out.append((_group(d, None, c), f"cyclic {d}" if d > 1 else "none"))
        else:
            out.append((_group(d, axis, c), f"dihedral {d}" if d > 1 else "mirror"))
    return out


def _divisors(n: int) -> list[int]:
    """The divisors of n, largest first."""
    return [d for d in range(n, 0, -1) if n % d == 0]


def _group(order: int, axis: float | None, c) -> list[np.ndarray]:
    """The rotations of `order` about c (but the identity), and with a mirror line at `axis`
    degrees through c, every rotation of that mirror."""
    rotations = [_rotation(360.0 * k / order, c) for k in range(order)]
    maps = rotations[1:]
    if axis is not None:
        maps += [r @ np.vstack([_mirror(axis, c), [0, 0, 1]]) for r in rotations]
    return maps
