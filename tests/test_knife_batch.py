"""The knife's batched paths (devices/knife.knife_paths, which the HPGL and GPGL writers use)
against a cut-by-cut reference written here, a loop per cut: the same points bit for bit, for
every setting. The reference was the package's own code before the batched one replaced it."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from papercut_compiler.cutplan import Cut
from papercut_compiler.devices.knife import ARC_STEP_DEG, CORNER_MIN_DEG, knife_passes, knife_paths
from papercut_compiler.devices.settings import Machine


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


def reference_passes(cut: Cut, s) -> list[np.ndarray]:
    """The polylines (mm) the pivot follows for `cut`, one per pass, in cutting order."""
    base = _closed_walk(cut.points, s.overcut) if cut.closed else np.asarray(cut.points)
    out = []
    for k in range(s.passes):
        path = base[::-1] if (s.reverse_passes and k % 2 == 1) else base
        out.append(_offset_loops(path, s.blade_offset, cut.closed))
    return out


def _cuts(seed: int) -> list[Cut]:
    rng = np.random.default_rng(seed)
    cuts = []
    for _ in range(int(rng.integers(1, 25))):
        n = int(rng.integers(1, 30))
        kind = rng.integers(0, 4)
        if kind == 0:  # a polygon of random turns
            pts = rng.random((n, 2)) * 50
        elif kind == 1:  # a finely flattened circle: tiny turns, tiny segments
            t = np.linspace(0, 2 * np.pi, n + 3, endpoint=False)
            pts = np.column_stack([20 + 3 * np.cos(t), 20 + 3 * np.sin(t)])
        elif kind == 2:  # repeated points and segments shorter than the overcut
            pts = np.repeat(rng.random((n, 2)) * 0.3, rng.integers(1, 3, n), axis=0)
        else:  # a single point
            pts = rng.random((1, 2)) * 10
        cuts.append(Cut(pts, closed=bool(rng.random() < 0.8)))
    return cuts


SETTINGS = [
    {},
    {"overcut": 0.0, "blade_offset": 0.0},
    {"overcut": 2.5, "blade_offset": 0.5, "passes": 3, "reverse_passes": True},
    {"overcut": 0.05, "blade_offset": 0.25, "passes": 2, "reverse_passes": False},
    {"overcut": 80.0, "blade_offset": 0.0, "passes": 2, "reverse_passes": True},
]


@pytest.mark.parametrize("change", SETTINGS)
@pytest.mark.parametrize("seed", range(12))
def test_batched_knife_paths_equal_the_reference(seed, change):
    s = dataclasses.replace(Machine().settings("hpgl"), **change)
    cuts = _cuts(seed)
    pts, offsets = knife_paths(cuts, s)
    want = [p for cut in cuts for p in reference_passes(cut, s)]
    assert len(offsets) == len(want) + 1
    for k, ref in enumerate(want):
        got = pts[offsets[k] : offsets[k + 1]]
        assert got.shape == ref.shape and (got == ref).all()
    alone = [p for cut in cuts for p in knife_passes(cut, s)]  # one cut at a time
    assert len(alone) == len(want) and all(a.shape == b.shape and (a == b).all() for a, b in zip(alone, want, strict=True))


def test_no_cuts():
    pts, offsets = knife_paths([], Machine().settings("hpgl"))
    assert pts.shape == (0, 2) and offsets.tolist() == [0]


@pytest.mark.parametrize("seed", range(6))
def test_the_point_along_a_ring_is_the_reference_walks_end(seed):
    """devices.knife._along (where the overcut ends, for the planner) walks with the batched
    code: the same point as the end of the reference walk."""
    from papercut_compiler.devices.knife import _along

    rng = np.random.default_rng(100 + seed)
    for cut in _cuts(seed):
        for dist in (0.01, 0.3, float(rng.random() * 60), 500.0):
            assert _along(cut.points, dist).tolist() == _closed_walk(cut.points, dist)[-1].tolist()
