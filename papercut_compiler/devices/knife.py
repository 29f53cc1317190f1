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


def _take(xy: np.ndarray, idx) -> np.ndarray:
    """xy[idx] for (n, 2) float points, gathered as complex numbers (one 16-byte item per point,
    several times faster than rows); the same values."""
    z = np.ascontiguousarray(xy, dtype=float).view(complex).ravel()
    return z[idx].view(float).reshape(-1, 2)


def _put(out: np.ndarray, idx, xy: np.ndarray) -> None:
    """out[idx] = xy for (n, 2) float points (out C-contiguous), scattered as complex."""
    out.view(complex).ravel()[idx] = np.ascontiguousarray(xy, dtype=float).view(complex).ravel()


def knife_paths(cuts, s: Settings) -> tuple[np.ndarray, np.ndarray]:
    """The polylines (mm) the pivot follows for every pass of every cut, in cutting order,
    concatenated, and the offsets of the paths in them. Each closed cut is walked from its
    start back to it and `s.overcut` mm further (`_walks`); each pass follows that walk, odd
    passes reversed when `s.reverse_passes`; then the pivot is put ahead of the tip
    (`_offset_loops`). All cuts at once, without a dozen numpy calls per cut
    (tests/test_knife_batch.py checks it against a cut-by-cut reference)."""
    cuts = list(cuts)
    if not cuts:
        return np.zeros((0, 2)), np.zeros(1, dtype=np.int64)
    base, bofs = _walks(cuts, s.overcut)
    # every pass of every cut, cut by cut; odd passes reversed when the settings say so
    nb = np.diff(bofs)
    passes = s.passes
    lengths = np.repeat(nb, passes)
    offsets = np.r_[0, np.cumsum(lengths)].astype(np.int64)
    rid = np.repeat(np.arange(len(lengths)), lengths)
    j = np.arange(int(offsets[-1])) - offsets[rid]
    cut, k = rid // passes, rid % passes
    back = (k % 2 == 1) if s.reverse_passes else np.zeros(len(rid), dtype=bool)
    pts = _take(base, bofs[cut] + np.where(back, nb[cut] - 1 - j, j))
    return _offset_loops(pts, offsets, s.blade_offset)


def _walks(cuts, overcut: float) -> tuple[np.ndarray, np.ndarray]:
    """Each closed cut from its start back to it, then `overcut` mm further along it (the
    walk stops at the end of a lap); an open cut as it is. Concatenated, with offsets."""
    points = [np.asarray(cut.points, dtype=float).reshape(-1, 2) for cut in cuts]
    m = np.array([len(p) for p in points], dtype=np.int64)
    closed = np.array([c.closed for c in cuts], dtype=bool)
    n = m + closed  # a closed cut's start again at its end
    ofs = np.r_[0, np.cumsum(n)].astype(np.int64)
    src = np.r_[0, np.cumsum(m)[:-1]].astype(np.int64)
    pid = np.repeat(np.arange(len(cuts)), n)
    j = np.arange(int(ofs[-1])) - ofs[pid]
    ring = _take(np.concatenate(points), src[pid] + np.where(j < m[pid], j, 0))
    if overcut <= 0 or not closed.any():
        return ring, ofs
    seg = np.zeros_like(ring)
    seg[:-1] = ring[1:] - ring[:-1]
    lengths = np.hypot(seg[:, 0], seg[:, 1])
    # walk every closed path along its segments at once, step k the k-th segment (`left`
    # decreases by one segment's length at a time, and the walk ends inside the segment
    # longer than what is left)
    extra_path, extra_step, extra_pt = [], [], []
    active = np.flatnonzero(closed)
    left = np.full(len(active), float(overcut))
    k = 0
    while len(active):
        more = k < n[active] - 1  # segments of the ring left
        active, left = active[more], left[more]
        if not len(active):
            break
        i = ofs[active] + k
        length = lengths[i]
        live = length > 0
        end = live & (length >= left)
        on = live & ~end
        if end.any():
            hit = i[end]
            extra_path.append(active[end])
            extra_step.append(np.full(int(end.sum()), k))
            extra_pt.append(ring[hit] + seg[hit] * (left[end] / length[end])[:, None])
        if on.any():
            extra_path.append(active[on])
            extra_step.append(np.full(int(on.sum()), k))
            extra_pt.append(ring[i[on] + 1])
        left = np.where(on, left - length, left)
        keep = ~end
        active, left = active[keep], left[keep]
        k += 1
    if not extra_path:
        return ring, ofs
    ep = np.concatenate(extra_path)
    es = np.concatenate(extra_step)
    pts = np.concatenate(extra_pt)
    # each path's own points, then its extra points in walk order
    counts = n + np.bincount(ep, minlength=len(cuts))
    new_ofs = np.r_[0, np.cumsum(counts)].astype(np.int64)
    out = np.empty((int(new_ofs[-1]), 2))
    _put(out, new_ofs[pid] + j, ring)
    sort = np.lexsort((es, ep))
    ep, pts = ep[sort], pts[sort]
    rank = np.arange(len(ep)) - np.searchsorted(ep, ep)  # among the path's extra points
    out[new_ofs[ep] + n[ep] + rank] = pts
    return out, new_ofs


def _offset_loops(pts: np.ndarray, offsets: np.ndarray, r: float):
    """The pivot paths that make a tip trailing by `r` cut the paths (`pts`, `offsets`), all
    at once: repeated points are dropped; along segment i the pivot runs r ahead of the tip,
    from p[i] + r d[i] to p[i + 1] + r d[i]; at a turn of at least CORNER_MIN_DEG it swings
    about the vertex on an arc of radius r, in steps of at most ARC_STEP_DEG (the last step
    lands on the turn's end exactly). (points, offsets)."""
    npath = len(offsets) - 1
    n = np.diff(offsets)
    pid = np.repeat(np.arange(npath), n)
    keep = np.ones(len(pts), dtype=bool)
    if len(pts) > 1:
        keep[1:] = np.any(np.abs(pts[1:] - pts[:-1]) > 1e-9, axis=1)
    keep[offsets[:-1][n > 0]] = True
    pts, pid = _take(pts, keep), pid[keep]
    n = np.bincount(pid, minlength=npath)
    start = np.r_[0, np.cumsum(n)[:-1]].astype(np.int64)
    if r <= 0 or not len(pts):
        return pts, np.r_[0, np.cumsum(n)].astype(np.int64)
    # segments: every point but each path's last begins one
    last = np.zeros(len(pts), dtype=bool)
    last[(start + n - 1)[n > 0]] = True
    sj = np.flatnonzero(~last)
    seg = _take(pts, sj + 1) - _take(pts, sj)
    d = seg / np.hypot(seg[:, 0], seg[:, 1])[:, None]
    angle = np.arctan2(d[:, 1], d[:, 0])
    spid = pid[sj]
    has_next = np.r_[spid[1:] == spid[:-1], False]  # a turn after this segment
    turn = np.zeros(len(sj))
    nxt = np.flatnonzero(has_next)
    turn[nxt] = (angle[nxt + 1] - angle[nxt] + np.pi) % (2 * np.pi) - np.pi
    degrees = np.abs(np.degrees(turn[nxt]))
    steps = np.zeros(len(sj), dtype=np.int64)
    steps[nxt] = np.where(
        degrees >= CORNER_MIN_DEG, np.maximum(2, np.ceil(degrees / ARC_STEP_DEG)), 0
    ).astype(np.int64)
    block = 1 + steps
    # a path of one point is that point; a longer one its first point moved, then the blocks
    head = np.where(n > 0, 1, 0)
    size = head + np.bincount(spid, weights=block, minlength=npath).astype(np.int64)
    out_ofs = np.r_[0, np.cumsum(size)].astype(np.int64)
    out = np.empty((int(out_ofs[-1]), 2))
    lone = np.flatnonzero(n == 1)
    out[out_ofs[lone]] = pts[start[lone]]
    multi = np.flatnonzero(n > 1)
    first_seg = np.searchsorted(sj, start[multi])
    out[out_ofs[multi]] = pts[start[multi]] + r * d[first_seg]
    # the blocks of each path follow its first point, in segment order
    seg_first = np.cumsum(block) - block  # within all blocks
    path_block0 = np.zeros(npath, dtype=np.int64)
    path_block0[multi] = seg_first[first_seg]
    owner = np.repeat(np.arange(len(sj)), block)
    k = np.arange(owner.size) - seg_first[owner]
    at = out_ofs[spid[owner]] + 1 + (seg_first[owner] - path_block0[spid[owner]]) + k
    ends = pts[sj + 1] + r * d
    _put(out, at, _take(ends, owner))
    arc = k > 0
    i, kk = owner[arc], k[arc]
    a0 = angle[i]
    stop = a0 + turn[i]
    t = np.where(kk == steps[i], stop, kk * ((stop - a0) / steps[i]) + a0)
    out[at[arc]] = pts[sj[i] + 1] + r * np.column_stack([np.cos(t), np.sin(t)])
    return out, out_ofs


def knife_passes(cut: Cut, s: Settings) -> list[np.ndarray]:
    """The polylines (mm) the pivot follows for `cut`, one per pass, in cutting order
    (`knife_paths` of the one cut)."""
    pts, offsets = knife_paths([cut], s)
    return [pts[a:b] for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist(), strict=True)]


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
    ring, _ = _walks([Cut(points)], dist)
    return ring[-1]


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
    arithmetic; the others walked together (`_walks`)."""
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
    walk = np.flatnonzero(short)
    if len(walk):  # one batched walk for all of them (the same arithmetic as one by one)
        out[walk], rest = _walk_ends([cuts[k].points for k in walk.tolist()], dist, back)
        if len(rest):  # walks of a lap or more, or of many edges: as `_walks` does them
            rest = walk[rest]
            rings = [_flip(cuts[k].points) if back else cuts[k].points for k in rest.tolist()]
            ring, offsets = _walks([Cut(r) for r in rings], dist)
            out[rest] = ring[offsets[1:] - 1]
    return out


WALK_EDGES = 64
"""Edges of a ring `_walk_ends` walks at most; a longer walk is left to `_walks`."""


def _walk_ends(rings: list[np.ndarray], dist: float, back: bool) -> tuple[np.ndarray, np.ndarray]:
    """Where `_walks` ends its walk `dist` along each closed ring (each turned the other way
    round first when `back`), for the walks that end within WALK_EDGES edges and before the
    end of a lap: the same edge vectors, lengths and subtractions, edge after edge, so the
    same floats, but only over the edges the walks reach. The end points (the rows of the
    other walks are undefined) and the positions of the other walks in `rings`."""
    sizes = np.array([len(r) for r in rings], dtype=np.int64)
    start = np.r_[0, np.cumsum(sizes)[:-1]]
    flat = np.concatenate(rings).astype(float, copy=False).reshape(-1, 2)
    # edge k of ring i runs from its vertex k to vertex k + 1 along the walk; vertex m (the
    # lap's end) is the start again; the walk's vertex j is p[j], or p[-j] the other way
    m = sizes[:, None]
    j = np.arange(WALK_EDGES + 1)[None, :]
    at = np.minimum(j, m)  # past the lap's end: the start again, edges of length 0
    at = np.where(at == m, 0, (m - at) % m if back else at)
    pts = flat[start[:, None] + at]
    seg = pts[:, 1:] - pts[:, :-1]
    lengths = np.hypot(seg[..., 0], seg[..., 1])
    left = np.full(len(rings), float(dist))
    done = np.zeros(len(rings), dtype=bool)
    out = np.zeros((len(rings), 2))
    need = np.cumsum(lengths, axis=1)  # about where each walk ends: no column past the last
    reach = int(np.max(np.argmax(need >= dist * (1 + 1e-9), axis=1))) + 1
    for k in range(min(reach + 1, WALK_EDGES)):
        length = lengths[:, k]
        live = ~done & (length > 0) & (k < sizes)  # a ring of m vertices has m edges
        end = live & (length >= left)
        if end.any():
            out[end] = pts[end, k] + seg[end, k] * (left[end] / length[end])[:, None]
            done |= end
        left = np.where(live & ~end, left - length, left)
    return out, np.flatnonzero(~done)


def orient_for_exits(cuts: list[Cut], s: Settings, home: np.ndarray) -> list[Cut]:
    """Turn each closed cut the way whose overcut ends nearer the next cut's start: the
    direction choice that matters once the knife does not come up where it went down.
    (Turning a cut keeps its start, so each choice is independent of the others.)"""
    return _oriented(cuts, s, home)[0]


def orient_and_travel(cuts: list[Cut], s: Settings, home: np.ndarray) -> tuple[list[Cut], float]:
    """`orient_for_exits` and the `tool_travel` of its cuts, the overcut's ends of the cuts it
    measured (both ways round) not measured again for the travel."""
    out, known = _oriented(cuts, s, home)
    return out, tool_travel(out, s, home, known)


def _oriented(cuts: list[Cut], s: Settings, home: np.ndarray) -> tuple[list[Cut], dict]:
    """`orient_for_exits`, and where the overcut of each cut it measured ends, by position,
    the way round the cut now is (`_along_first` of it: each row of that is its own)."""
    if s.overcut <= 0 or (s.reverse_passes and s.passes % 2 == 0):
        return cuts, {}
    out = list(cuts)
    idx = [k for k, c in enumerate(out) if c.closed and len(c.points) >= 3]
    if not idx:
        return out, {}
    starts = np.array([c.points[0] for c in out[1:]] + [home], dtype=float)
    nxt = starts[idx]
    mine = [out[k] for k in idx]
    ahead = _along_first(mine, s.overcut)
    other = _along_first(mine, s.overcut, back=True)
    turn = np.hypot(*(other - nxt).T) < np.hypot(*(ahead - nxt).T) - 1e-12
    for k in np.asarray(idx)[turn].tolist():
        c = out[k]  # dataclasses.replace, without its per-call field inspection
        out[k] = Cut(_flip(c.points), c.closed, c.role, c.depth, c.parent, c.source)
    ends = np.where(turn[:, None], other, ahead)
    return out, dict(zip(idx, ends, strict=True))


def tool_travel(cuts: list[Cut], s: Settings, home: np.ndarray, known: dict | None = None) -> float:
    """Tool-up distance (mm) of the whole job as the knife does it: home, every cut from its
    start, up where its last pass ends (overcut included), and home again. `known`: where the
    overcut of some cuts ends (by position), as `_along_first` finds it."""
    home = np.asarray(home, dtype=float)
    if not cuts:
        return float(np.hypot(*(home - home)))
    known = known or {}
    closed = [k for k, c in enumerate(cuts) if c.closed]
    exits = np.array([c.points[-1] for c in cuts], dtype=float)
    hops = np.zeros(len(cuts))
    if closed:
        end = np.empty((len(closed), 2))
        todo = [i for i, k in enumerate(closed) if k not in known]
        if len(todo) < len(closed):
            end[[i for i, k in enumerate(closed) if k in known]] = [known[k] for k in closed if k in known]
        if todo:
            end[todo] = _along_first([cuts[closed[i]] for i in todo], s.overcut)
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
