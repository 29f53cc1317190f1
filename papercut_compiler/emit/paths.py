"""Shared by the emitters: the knife's paths in device units, the frame of a plotter job, and
fitted cuts as path text, fast."""

from __future__ import annotations

import numpy as np


def job_settings(job, dialect: str):
    """The job's machine settings (devices.settings.Settings) for `dialect` ("hpgl" or "gpgl"):
    the scene's machine, or the default one."""
    from ..devices.settings import Machine

    return (job.machine if job.machine is not None else Machine()).settings(dialect)


def framed(head: list[str], body: bytes, tail: list[str], end: str, encoding: str) -> bytes:
    """A plotter job's bytes: the `head` commands, the cuts' `body` (its commands joined by
    `end`, the last one without it), then the `tail` commands, each command ended by `end`."""
    e = end.encode(encoding)
    before = "".join(c + end for c in head).encode(encoding)
    after = "".join(c + end for c in tail).encode(encoding)
    return before + body + (e if body else b"") + after


def device_points(job, s) -> tuple[np.ndarray, np.ndarray]:
    """The knife's paths of every cut of the plan, in order, in device units: (n, 2) integers
    and the offsets of the paths in them. For the HPGL and GPGL writers, which differ only in
    how they group the points."""
    from ..devices.knife import to_device

    mm, offsets = knife_paths(job.plan.cuts, s)
    if not len(mm):
        return np.zeros((0, 2), dtype=np.int64), offsets
    return to_device(mm, s, job.sheet), offsets  # point by point: the same as path by path


def device_paths(job, s) -> tuple[list[str], np.ndarray]:
    """`device_points` with each point as "x,y" text, for the writers' command lists."""
    dev, offsets = device_points(job, s)
    if not len(dev):
        return [], offsets
    points = ("%d,%d\0" * len(dev) % tuple(dev.ravel().tolist())).split("\0")[:-1]
    return points, offsets


def point_commands(dev, offsets, group: int, table) -> bytes:
    """The points of every path as text in bulk (emit.numtext): each x after a prefix from
    `table`, each y after ","; the prefixes are table[0] at the first path's start, table[1]
    at another path's start, table[2] where a group of `group` points after a path's start
    begins, and "," elsewhere."""
    from .numtext import ints_text

    n = len(dev)
    if not n:
        return b""
    starts = offsets[:-1][np.diff(offsets) > 0]
    pid = np.searchsorted(starts, np.arange(n), side="right") - 1
    k = np.arange(n) - starts[pid]  # the point's place in its path
    kind = np.where((k - 1) % group == 0, 2, 3)
    kind[starts] = 1
    kind[0] = 0
    prefix = np.column_stack([kind, np.full(n, 3)]).ravel()
    return ints_text(dev.ravel(), prefix, [*table, b","])


def _take(xy: np.ndarray, idx) -> np.ndarray:
    """xy[idx] for (n, 2) float points, gathered as complex numbers (one 16-byte item per point,
    several times faster than rows); the same values."""
    z = np.ascontiguousarray(xy, dtype=float).view(complex).ravel()
    return z[idx].view(float).reshape(-1, 2)


def _put(out: np.ndarray, idx, xy: np.ndarray) -> None:
    """out[idx] = xy for (n, 2) float points (out C-contiguous), scattered as complex."""
    out.view(complex).ravel()[idx] = np.ascontiguousarray(xy, dtype=float).view(complex).ravel()


def knife_paths(cuts, s) -> tuple[np.ndarray, np.ndarray]:
    """`devices.knife.knife_passes` of every cut, concatenated in order (mm, and the paths'
    offsets), computed for all cuts at once: the same points bit for bit (tests/test_knife_batch.py),
    without a dozen numpy calls per cut."""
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
    """knife._closed_walk of each closed cut (its start repeated, then `overcut` mm further),
    an open cut as it is; concatenated, with offsets."""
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
    # walk every closed path along its segments at once, step k the k-th segment, with the
    # same arithmetic as the loop in knife._closed_walk (left decreases one length at a time)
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
    """knife._offset_loops of every path at once (repeated points dropped, the pivot `r`
    ahead along each segment, arcs round the turns): (points, offsets)."""
    from ..devices.knife import ARC_STEP_DEG, CORNER_MIN_DEG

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


def fit_text(
    fit, scaled, decimals: int, lead=("", "", ""), trail=("", "", ""), close="", sep=""
) -> bytes:
    """Every path of a `curves.Fit` as text, in bulk (emit.numtext): a row per path start
    (kind 0, two values), per line (1, two) and per cubic (2, six), each row `lead[kind]`,
    its values separated by spaces, `trail[kind]`; `close` after a closed path, whose last
    segment is left to the close when it is a line back to the start; `sep` between paths.
    `scaled(xy)` maps (n, 2) mm to the integers written, 10**decimals per unit."""
    from .numtext import fixed_text

    offsets = fit.offsets
    npath, nseg = len(fit), fit.segments
    if not npath:
        return b""
    seg_path = np.repeat(np.arange(npath), np.diff(offsets))
    last = np.zeros(nseg, dtype=bool)
    last[offsets[1:][offsets[1:] > offsets[:-1]] - 1] = True
    keep = ~(last & ~fit.cubic & fit.closed[seg_path])
    kept = np.bincount(seg_path[keep], minlength=npath)
    # rows: each path's start, then its kept segments
    first_row = np.r_[0, np.cumsum(kept + 1)[:-1]]
    nrow = npath + int(kept.sum())
    kind = np.ones(nrow, dtype=np.int64)
    kind[first_row] = 0
    is_seg = kind > 0
    kind[is_seg] = np.where(fit.cubic[keep], 2, 1)
    ends = np.zeros((nrow, 2), dtype=np.int64)
    ends[first_row] = scaled(fit.starts)
    pts = scaled(fit.ctrl[keep].reshape(-1, 2)).reshape(-1, 3, 2)
    ends[is_seg] = pts[:, 2]
    # the values row by row: a cubic's two handles, then every row's end point
    nval = np.where(kind == 2, 6, 2)
    vofs = np.r_[0, np.cumsum(nval)]
    values = np.empty(int(vofs[-1]), dtype=np.int64)
    cub_rows = np.flatnonzero(kind == 2)
    handles = pts[fit.cubic[keep]][:, :2].reshape(-1, 4)
    values[(vofs[cub_rows][:, None] + np.arange(4)).ravel()] = handles.ravel()
    values[(vofs[1:][:, None] - 2 + np.arange(2)).ravel()] = ends.ravel()
    # each row's first value follows the text between rows: the row before's trail, then
    # where a path begins the close of the one before (if closed) and `sep`, then the row's
    # lead; the other values follow a space
    shut = np.zeros(nrow, dtype=bool)
    shut[first_row + kept] = fit.closed
    between = ["", sep, close + sep]  # same path, after an open one, after a closed one
    table = [lead[0].encode(), b" "]
    for k_prev in range(3):
        for state in range(3):
            for k in range(3):
                table.append((trail[k_prev] + between[state] + lead[k]).encode())
    state = np.zeros(nrow, dtype=np.int64)
    state[first_row[1:]] = np.where(shut[first_row[1:] - 1], 2, 1)
    rows_prefix = np.zeros(nrow, dtype=np.int64)
    rows_prefix[1:] = 2 + (kind[:-1] * 3 + state[1:]) * 3 + kind[1:]
    prefix = np.ones(len(values), dtype=np.int64)
    prefix[vofs[:-1]] = rows_prefix
    body = fixed_text(values, decimals, prefix, table)
    tail = trail[kind[-1]] + (close if shut[-1] else "")
    return body + tail.encode()
