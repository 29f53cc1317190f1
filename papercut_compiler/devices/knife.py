"""How a drag knife follows a planned cut: overcut, blade-offset corner loops, multipass.

A drag knife's tip trails its pivot by the blade offset r, so the machine must move the pivot
ahead of the tip along each segment and swing it round each corner on an arc of radius r
(the "corner loop" of Inkscape's plot extension and of cutter firmware that does it itself).
"""

from __future__ import annotations

import math

import numpy as np

from ..cutplan import Cut
from .settings import Settings

CORNER_MIN_DEG = 10.0
"""Turns gentler than this are joined straight: the tip drags round them well enough."""
ARC_STEP_DEG = 15.0


def _closed_walk(points: np.ndarray, overcut: float) -> np.ndarray:
    """The closed path from its start back to it, then `overcut` mm further along it."""
    ring = np.vstack([points, points[:1]])
    if overcut <= 0:
        return ring
    seg = np.diff(ring, axis=0)
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    extra, left = [], overcut
    for i, length in enumerate(lengths):
        if length <= 0:
            continue
        if length >= left:
            extra.append(ring[i] + seg[i] * (left / length))
            break
        extra.append(ring[i + 1])
        left -= length
    return np.vstack([ring, np.asarray(extra)]) if extra else ring


def _offset_loops(path: np.ndarray, r: float, closed: bool) -> np.ndarray:
    """The pivot path that makes a tip trailing by `r` cut `path` (corner loops at turns).

    Along segment i the pivot runs r ahead of the tip: from path[i] + r d[i] to
    path[i + 1] + r d[i]. At a turn of at least CORNER_MIN_DEG it swings about the vertex on
    an arc of radius r, in steps of at most ARC_STEP_DEG. Built for all segments at once."""
    keep = np.r_[True, np.any(np.abs(np.diff(path, axis=0)) > 1e-9, axis=1)]
    path = path[keep]
    if r <= 0 or len(path) < 2:
        return path
    seg = np.diff(path, axis=0)
    d = seg / np.hypot(seg[:, 0], seg[:, 1])[:, None]
    m = len(seg)
    angle = np.arctan2(d[:, 1], d[:, 0])
    turn = (angle[1:] - angle[:-1] + np.pi) % (2 * np.pi) - np.pi
    degrees = np.abs(np.degrees(turn))
    steps = np.where(
        degrees >= CORNER_MIN_DEG, np.maximum(2, np.ceil(degrees / ARC_STEP_DEG)), 0
    ).astype(np.int64)
    steps = np.r_[steps, 0]  # no turn after the last segment
    # Each segment's block: its end b_i, then the arc's points after it (as np.linspace).
    block = 1 + steps
    first = np.cumsum(block) - block
    owner = np.repeat(np.arange(m), block)
    k = np.arange(owner.size) - first[owner]
    out = np.empty((owner.size + 1, 2))
    out[0] = path[0] + r * d[0]
    ends = path[1:] + r * d
    out[1:] = ends[owner]
    arc = k > 0
    i, kk = owner[arc], k[arc]
    start = angle[i]
    stop = start + np.r_[turn, 0.0][i]
    t = np.where(kk == steps[i], stop, kk * ((stop - start) / steps[i]) + start)
    out[1:][arc] = path[i + 1] + r * np.column_stack([np.cos(t), np.sin(t)])
    return out


def knife_passes(cut: Cut, s: Settings) -> list[np.ndarray]:
    """The polylines (mm) the pivot follows for `cut`, one per pass, in cutting order."""
    base = _closed_walk(cut.points, s.overcut) if cut.closed else np.asarray(cut.points)
    out = []
    for k in range(s.passes):
        path = base[::-1] if (s.reverse_passes and k % 2 == 1) else base
        out.append(_offset_loops(path, s.blade_offset, cut.closed))
    return out


def to_device(points: np.ndarray, s: Settings, sheet: tuple[float, float]) -> np.ndarray:
    """Sheet mm (y up, lower left) -> integer device units in the profile's axis order."""
    p = s.profile
    x, y = points[:, 0], points[:, 1]
    if p.origin == "upper-left":
        y = sheet[1] - y
    cols = (x, y) if p.axis_order == "xy" else (y, x)
    dev = np.rint(np.column_stack(cols) * p.units_per_mm).astype(np.int64)
    # Rounding can push a point on the sheet's edge a unit below zero; devices reject that.
    return np.maximum(dev, 0)


def _along(points: np.ndarray, dist: float) -> np.ndarray:
    """The point `dist` mm along the closed ring `points` from its start."""
    if dist <= 0:
        return points[0]
    (x0, y0), (x1, y1) = points[0].tolist(), points[1 % len(points)].tolist()
    first = math.hypot(x1 - x0, y1 - y0)
    if first >= dist:  # the usual case, without building the walk
        t = dist / first
        return np.array([x0 + t * (x1 - x0), y0 + t * (y1 - y0)])
    return _closed_walk(points, dist)[-1]


def _flip(points: np.ndarray) -> np.ndarray:
    """The same closed ring from the same start, the other way round."""
    return np.concatenate((points[:1], points[:0:-1]))


def exit_and_hops(cut: Cut, s: Settings) -> tuple[np.ndarray, float]:
    """Where the knife comes up after its last pass of `cut`, and the tool-up distance between
    its passes (a pass that does not reverse goes back from the overcut's end to the start)."""
    if not cut.closed:
        forward, start = cut.points[-1], cut.points[0]
        if s.reverse_passes:
            return (forward if s.passes % 2 else start), 0.0
        return forward, (s.passes - 1) * float(np.hypot(*(forward - start)))
    end = _along(cut.points, s.overcut)
    if s.reverse_passes:
        return (end if s.passes % 2 else cut.points[0]), 0.0
    return end, (s.passes - 1) * float(np.hypot(*(end - cut.points[0])))


def _along_first(cuts: list[Cut], dist: float, back: bool = False) -> np.ndarray:
    """`_along` of every closed cut in `cuts` at once (each turned the other way round first
    when `back`): the usual case, a first edge at least `dist` long, in bulk with the same
    arithmetic; the others walked one by one."""
    if not cuts:
        return np.zeros((0, 2))
    if dist <= 0:
        return np.array([c.points[0] for c in cuts], dtype=float)
    p0 = np.array([c.points[0] for c in cuts], dtype=float)
    p1 = np.array([c.points[-1 if back else 1 % len(c.points)] for c in cuts], dtype=float)
    d = p1 - p0
    first = np.array([math.hypot(a, b) for a, b in d.tolist()])
    short = first < dist
    with np.errstate(divide="ignore", invalid="ignore"):  # short edges are walked below
        out = p0 + (dist / first)[:, None] * d
    for k in np.flatnonzero(short).tolist():
        pts = _flip(cuts[k].points) if back else cuts[k].points
        out[k] = _closed_walk(pts, dist)[-1]
    return out


def orient_for_exits(cuts: list[Cut], s: Settings, home: np.ndarray) -> list[Cut]:
    """Turn each closed cut the way whose overcut ends nearer the next cut's start: the
    direction choice that matters once the knife does not come up where it went down.
    (Turning a cut keeps its start, so each choice is independent of the others.)"""
    from dataclasses import replace

    if s.overcut <= 0 or (s.reverse_passes and s.passes % 2 == 0):
        return cuts
    out = list(cuts)
    idx = [k for k, c in enumerate(out) if c.closed and len(c.points) >= 3]
    if not idx:
        return out
    starts = np.array([c.points[0] for c in out[1:]] + [home], dtype=float)
    nxt = starts[idx]
    mine = [out[k] for k in idx]
    ahead = _along_first(mine, s.overcut)
    other = _along_first(mine, s.overcut, back=True)
    turn = np.hypot(*(other - nxt).T) < np.hypot(*(ahead - nxt).T) - 1e-12
    for k in np.asarray(idx)[turn].tolist():
        out[k] = replace(out[k], points=_flip(out[k].points))
    return out


def tool_travel(cuts: list[Cut], s: Settings, home: np.ndarray) -> float:
    """Tool-up distance (mm) of the whole job as the knife does it: home, every cut from its
    start, up where its last pass ends (overcut included), and home again."""
    home = np.asarray(home, dtype=float)
    if not cuts:
        return float(np.hypot(*(home - home)))
    closed = [k for k, c in enumerate(cuts) if c.closed]
    exits = np.array([c.points[-1] for c in cuts], dtype=float)
    hops = np.zeros(len(cuts))
    if closed:
        end = _along_first([cuts[k] for k in closed], s.overcut)
        start = exits[closed] = np.array([cuts[k].points[0] for k in closed], dtype=float)
        if s.reverse_passes:
            exits[closed] = end if s.passes % 2 else start
        else:
            exits[closed] = end
            hops[closed] = (s.passes - 1) * np.hypot(*(end - start).T)
    opened = [k for k, c in enumerate(cuts) if not c.closed]
    if opened and not s.reverse_passes:
        start = np.array([cuts[k].points[0] for k in opened], dtype=float)
        hops[opened] = (s.passes - 1) * np.hypot(*(exits[opened] - start).T)
    elif opened and s.passes % 2 == 0:
        exits[opened] = [cuts[k].points[0] for k in opened]
    starts = np.array([c.points[0] for c in cuts], dtype=float)
    reach = np.hypot(*(starts - np.vstack([home, exits[:-1]])).T)
    total = 0.0
    for step, hop in zip(reach.tolist(), hops.tolist(), strict=True):
        total += step
        total += hop
    return total + float(np.hypot(*(home - exits[-1])))
