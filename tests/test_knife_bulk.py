"""The knife's exit points for every cut at once (orient_for_exits, tool_travel) against their
one-cut-at-a-time definition through exit_and_hops: the same cuts and the same travel, bit
for bit, for every setting."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from papercut_compiler.cutplan import Cut
from papercut_compiler.devices.knife import (
    _along,
    _flip,
    exit_and_hops,
    orient_and_travel,
    orient_for_exits,
    tool_travel,
)
from papercut_compiler.devices.settings import Machine


def _cuts(seed: int) -> list[Cut]:
    """Random cuts: polygons, fine circles (first edges shorter than the overcut), repeated
    points, single points, open marks."""
    rng = np.random.default_rng(seed)
    cuts = []
    for _ in range(int(rng.integers(1, 40))):
        n = int(rng.integers(1, 30))
        kind = rng.integers(0, 4)
        if kind == 0:
            pts = rng.random((n, 2)) * 50
        elif kind == 1:
            t = np.linspace(0, 2 * np.pi, n + 3, endpoint=False)
            pts = np.column_stack([20 + 3 * np.cos(t), 20 + 3 * np.sin(t)])
        elif kind == 2:
            pts = np.repeat(rng.random((n, 2)) * 0.3, rng.integers(1, 3, n), axis=0)
        else:
            pts = rng.random((1, 2)) * 10
        cuts.append(Cut(pts, closed=bool(rng.random() < 0.8)))
    return cuts


def _orient_one_by_one(cuts, s, home):
    out = list(cuts)
    if s.overcut <= 0 or (s.reverse_passes and s.passes % 2 == 0):
        return out
    for k, cut in enumerate(out):
        if not cut.closed or len(cut.points) < 3:
            continue
        nxt = out[k + 1].points[0] if k + 1 < len(out) else home
        ahead = _along(cut.points, s.overcut)
        other = _along(_flip(cut.points), s.overcut)
        if np.hypot(*(other - nxt)) < np.hypot(*(ahead - nxt)) - 1e-12:
            out[k] = dataclasses.replace(cut, points=_flip(cut.points))
    return out


def _travel_one_by_one(cuts, s, home):
    pos, total = np.asarray(home, dtype=float), 0.0
    for cut in cuts:
        total += float(np.hypot(*(cut.points[0] - pos)))
        pos, hops = exit_and_hops(cut, s)
        total += hops
    return total + float(np.hypot(*(np.asarray(home) - pos)))


SETTINGS = [
    {},
    {"overcut": 0.0, "blade_offset": 0.0},
    {"overcut": 2.5, "passes": 3, "reverse_passes": True},
    {"overcut": 2.5, "passes": 2, "reverse_passes": True},
    {"overcut": 0.05, "passes": 2, "reverse_passes": False},
    {"overcut": 40.0, "passes": 1},
]


@pytest.mark.parametrize("seed", range(12))
@pytest.mark.parametrize("machine", SETTINGS, ids=lambda m: ",".join(f"{k}={v}" for k, v in m.items()) or "default")
def test_bulk_exits_equal_one_by_one(seed, machine):
    s = Machine(**machine).settings()
    home = np.array([0.0, 7.5])
    cuts = _cuts(seed)
    got, want = orient_for_exits(cuts, s, home), _orient_one_by_one(cuts, s, home)
    assert [c.points.tobytes() for c in got] == [c.points.tobytes() for c in want]
    assert tool_travel(got, s, home) == _travel_one_by_one(want, s, home)
    both, travel = orient_and_travel(cuts, s, home)
    assert [c.points.tobytes() for c in both] == [c.points.tobytes() for c in want]
    assert travel == _travel_one_by_one(want, s, home)


@pytest.mark.parametrize("overcut", [0.3, 2.0, 2.9, 3.1, 6.0, 30.0])
def test_long_walks_equal_one_by_one(overcut):
    """Rings of many short edges, where the overcut's walk takes tens of edges, more than
    WALK_EDGES, a whole lap or more: the bulk walk and its fallback give the one-by-one
    floats."""
    rng = np.random.default_rng(7)
    cuts = []
    for n in (40, 150, 400, 1200):
        t = np.sort(rng.random(n)) * 2 * np.pi
        r = 3 + 0.2 * rng.random(n)
        pts = np.column_stack([10 + r * np.cos(t), 10 + r * np.sin(t)])
        pts[rng.random(n) < 0.1] = pts[0]  # some edges of length 0, one at the start
        cuts += [Cut(pts), Cut(pts[::-1].copy())]
    s = Machine(overcut=overcut).settings()
    home = np.array([0.0, 0.0])
    got, want = orient_for_exits(cuts, s, home), _orient_one_by_one(cuts, s, home)
    assert [c.points.tobytes() for c in got] == [c.points.tobytes() for c in want]
    both, travel = orient_and_travel(cuts, s, home)
    assert [c.points.tobytes() for c in both] == [c.points.tobytes() for c in want]
    assert travel == tool_travel(want, s, home) == _travel_one_by_one(want, s, home)


def test_no_cuts_no_travel():
    s = Machine().settings()
    assert orient_for_exits([], s, np.zeros(2)) == []
    assert tool_travel([], s, np.zeros(2)) == 0.0
