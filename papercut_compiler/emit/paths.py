"""Shared by the emitters: the knife's paths in device units, the frame of a plotter job, and
fitted cuts as path text, fast."""

from __future__ import annotations

import numpy as np


def job_settings(job, fmt: str):
    """The job's machine settings (devices.settings.Settings) for the output format `fmt`
    ("hpgl", "gpgl", "svg", "dxf"): the scene's machine, or the default one."""
    from ..devices.settings import Machine

    return (job.machine if job.machine is not None else Machine()).settings(fmt)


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
    from ..devices.knife import knife_paths, to_device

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
