"""The cut order's search in plan.py. _greedy, the nearest-neighbour start: at every step the
vertex it takes is the nearest vertex of any cut inner first allows (against a brute-force
search). Then 2-opt, Or-opt and the re-pick of start vertices: none lengthens the tour, and
after each every path is still there once, each child before its parent."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.plan import _greedy, _hops, _or_opt, _repick, _two_opt, nesting


def _design(seed: int, n: int, spread: float):
    """Random star-shaped rings at random centres (some holding a smaller one), and open paths."""
    rng = np.random.default_rng(seed)
    rings, closed = [np.array([[0.0, 0.0], [spread, 0.0], [spread, spread], [0.0, spread]])], [True]
    for _ in range(n):
        c = rng.uniform(0.1 * spread, 0.9 * spread, 2)
        m = int(rng.integers(3, 12))
        a = np.sort(rng.uniform(0, 2 * np.pi, m))
        r = rng.uniform(0.3, 1.0, m) * spread / 40
        rings.append(c + np.column_stack([r * np.cos(a), r * np.sin(a)]))
        closed.append(True)
        if rng.random() < 0.3:
            rings.append(c + 0.2 * (rings[-1] - c))
            closed.append(True)
        if rng.random() < 0.2:
            rings.append(rng.uniform(0, spread, (int(rng.integers(2, 5)), 2)))
            closed.append(False)
    return rings, np.array(closed)


def _parents(rings, closed):
    """Nesting among the closed rings (open paths have no parent); like plan_paths does."""
    parent = np.full(len(rings), -1, dtype=np.int64)
    ci = np.flatnonzero(closed)
    par, _ = nesting([rings[i] for i in ci])
    parent[ci] = np.where(par >= 0, ci[np.maximum(par, 0)], -1)
    return parent


def _candidates(seed, n, spread):
    """A design and the walk's inputs: every vertex of a closed ring and both ends of an open
    path as candidate entries, their owners and offsets, and the tool's home."""
    rings, closed = _design(seed, n, spread)
    parent = _parents(rings, closed)
    cand = np.vstack([r if closed[i] else r[[0, -1]] for i, r in enumerate(rings)])
    sizes = np.array([len(r) if closed[i] else 2 for i, r in enumerate(rings)])
    off = np.concatenate([[0], np.cumsum(sizes)])
    owner = np.repeat(np.arange(len(rings)), sizes)
    return rings, closed, parent, cand, owner, off, np.array([0.0, spread])


@settings(derandomize=True, max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 120), st.sampled_from([10.0, 300.0, 5000.0]))
def test_every_step_takes_the_nearest_allowed_vertex(seed, n, spread):
    rings, closed, parent, cand, owner, off, home = _candidates(seed, n, spread)
    order, entry = _greedy(cand, owner, off, parent, closed, home)
    assert sorted(order.tolist()) == list(range(len(rings)))
    done = np.zeros(len(rings), dtype=bool)
    cur = home
    for c in order.tolist():
        waiting = np.array([not done[k] for k in range(len(rings))])
        blocked = np.zeros(len(rings), dtype=bool)
        blocked[parent[waiting & (parent >= 0)]] = True
        allowed = ~done & ~blocked
        assert allowed[c], "a parent came before its child"
        ids = np.flatnonzero(allowed[owner])
        d = np.hypot(*(cand[ids] - cur).T)
        took = off[c] + entry[c]
        assert np.hypot(*(cand[took] - cur)) == d.min()
        done[c] = True
        cur = cand[took] if closed[c] else cand[off[c] + off[c + 1] - 1 - took]


def _check_order(t, parent, n):
    assert sorted(t.tolist()) == list(range(n))
    pos = np.empty(n, dtype=np.int64)
    pos[t] = np.arange(n)
    assert all(pos[i] < pos[p] for i, p in enumerate(parent.tolist()) if p >= 0)


@settings(derandomize=True, max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 150), st.sampled_from([10.0, 300.0]))
def test_local_search_never_lengthens_and_keeps_inner_first(seed, n, spread):
    rings, closed, parent, cand, owner, off, home = _candidates(seed, n, spread)
    t, entry = _greedy(cand, owner, off, parent, closed, home)
    E = cand[off[:-1] + entry]
    X = np.where(closed[:, None], E, cand[off[1:] - 1 - entry])
    length = _hops(E[t], X[t], home)
    for step in ("two_opt", "or_opt", "repick", "two_opt", "or_opt", "repick"):
        if step == "two_opt":
            t = _two_opt(t, E, X, parent, home, rounds=3)
        elif step == "or_opt":
            t = _or_opt(t, E, X, parent, closed, home)
        else:
            _repick(t, cand, owner, off, closed, E, X, entry, home)
        _check_order(t, parent, len(rings))
        now = _hops(E[t], X[t], home)
        assert now <= length + 1e-9, step
        length = now
    # the entry and exit points are still each cut's own vertices (ends, for open paths)
    for c in range(len(rings)):
        pts = cand[off[c] : off[c + 1]]
        assert (pts == E[c]).all(axis=1).any() and (pts == X[c]).all(axis=1).any()
        if not closed[c]:
            assert not np.array_equal(E[c], X[c]) or np.array_equal(pts[0], pts[-1])


def test_or_opt_takes_a_stray_cut_back_into_its_row():
    # a row of holes visited in order except one, left for the end: Or-opt makes the tour
    # shorter, and the stray hole no longer comes last
    holes = [np.array([[x, 0.0], [x + 1, 0.0], [x + 1, 1.0], [x, 1.0]]) for x in range(0, 40, 2)]
    n = len(holes)
    E = np.array([h[0] for h in holes])
    X = E.copy()
    order = np.array([k for k in range(n) if k != 3] + [3])
    parent = np.full(n, -1, dtype=np.int64)
    home = np.array([0.0, 30.0])
    before = _hops(E[order], X[order], home)
    t = _or_opt(order, E, X, parent, np.ones(n, dtype=bool), home)
    _check_order(t, parent, n)
    assert _hops(E[t], X[t], home) < before - 1
    assert t[-1] != 3


@settings(derandomize=True, max_examples=20, deadline=None)
@given(st.integers(0, 10_000), st.integers(4, 120), st.sampled_from([0.0, 1.0, 5.0]))
def test_the_plan_travels_no_more_than_the_two_opt_order(seed, n, overcut):
    from papercut_compiler.devices.knife import orient_for_exits, tool_travel
    from papercut_compiler.devices.settings import Machine
    from papercut_compiler.plan import _cuts, order_paths, plan_paths

    rings, closed = _design(seed, n, 300.0)
    parent = _parents(rings, closed)
    depth = np.zeros(len(rings), dtype=np.int64)
    for i in range(len(rings)):
        p = parent[i]
        while p >= 0:
            depth[i] += 1
            p = parent[p]
    for i in np.flatnonzero(closed):  # as plan_paths turns them: paper on the blade's left
        x, y = rings[i].T
        ccw = (x * np.roll(y, -1) - np.roll(x, -1) * y).sum() > 0
        if ccw != (depth[i] % 2 == 0):
            rings[i] = np.vstack([rings[i][:1], rings[i][:0:-1]])
    s = Machine(overcut=overcut).settings()
    plan = plan_paths(rings, (300.0, 300.0), s, closed=closed.tolist())
    home = np.array(plan.home)
    candidates = order_paths(rings, closed, parent, home, np.ones(2))
    assert 1 <= len(candidates) <= 2
    first = orient_for_exits(_cuts(rings, closed, parent, depth, *candidates[0]), s, home)
    assert [c.points.tolist() for c in plan.cuts] in (
        [c.points.tolist() for c in first],
        [c.points.tolist() for c in orient_for_exits(_cuts(rings, closed, parent, depth, *candidates[-1]), s, home)],
    )
    assert plan.travel <= tool_travel(first, s, home)


def _with_open_lines(seed: int):
    """_design with 30 more open two-point paths over the sheet."""
    rings, closed = _design(seed, 60, 300.0)
    rng = np.random.default_rng(seed)
    rings += [rng.uniform(0, 300, (2, 2)) for _ in range(30)]
    return rings, np.r_[closed, np.zeros(30, dtype=bool)]


def test_two_opt_counts_the_open_paths_it_turns_round():
    # reversing a segment also turns its open paths round: the segment is then left at its
    # first cut's entry; the gain was counted from that cut's exit, and on these designs
    # (30 open paths among 70 or more cuts) 2-opt lengthened the tour
    for seed in (10, 15, 258):
        rings, closed = _with_open_lines(seed)
        parent = _parents(rings, closed)
        cand = np.vstack([r if closed[i] else r[[0, -1]] for i, r in enumerate(rings)])
        sizes = np.array([len(r) if closed[i] else 2 for i, r in enumerate(rings)])
        off = np.concatenate([[0], np.cumsum(sizes)])
        owner = np.repeat(np.arange(len(rings)), sizes)
        home = np.array([0.0, 300.0])
        t, entry = _greedy(cand, owner, off, parent, closed, home)
        E = cand[off[:-1] + entry]
        X = np.where(closed[:, None], E, cand[off[1:] - 1 - entry])
        before = _hops(E[t], X[t], home)
        t = _two_opt(t, E, X, parent, home)
        _check_order(t, parent, len(rings))
        assert _hops(E[t], X[t], home) <= before + 1e-9, seed


def test_an_open_path_along_an_axis_is_cut_from_the_end_it_is_entered_at():
    # ten vertical lines 2 mm apart: cut up, down, up, ... (the two ends of a vertical line
    # have the same x, and the planner took such a line as entered at its first point
    # whichever end it had chosen: every line was cut upwards, 524 mm of travel)
    from papercut_compiler.devices.settings import Machine
    from papercut_compiler.plan import plan_paths

    s = Machine().settings()
    for axis in (0, 1):
        lines = [np.array([[2.0 + 2 * k, 10.0], [2.0 + 2 * k, 60.0]])[:, ::1 - 2 * axis] for k in range(10)]
        plan = plan_paths(lines, (100.0, 100.0), s, closed=[False] * 10)
        starts = [float(c.points[0, 1 - axis]) for c in plan.cuts]
        assert starts == [10.0, 60.0] * 5, axis
        # home (0, 0) to the first line, 9 hops of 2 mm, the last line's end home
        assert plan.travel < np.hypot(2, 10) + 18 + np.hypot(20, 10) + 1e-6


def test_no_cut_and_one_cut():
    # a sheet of a split design that the design does not reach has no cuts: its plan is
    # empty (the design-order travel of no cuts was an internal error)
    from shapely.geometry import box

    from papercut_compiler.devices.settings import Machine
    from papercut_compiler.devices.sheets import plan_sheets
    from papercut_compiler.plan import plan_paths
    from papercut_compiler.regions import as_region

    s = Machine().settings()
    empty = plan_paths([], (100.0, 100.0), s)
    assert empty.cuts == () and empty.travel == 0.0 and empty.notes["travel_design_order_mm"] == 0.0
    plans = plan_sheets(as_region(box(10, 10, 100, 100)), (700, 200), Machine(profile="silhouette-gpgl"))
    assert [len(p.cuts) > 0 for p in plans] == [True, False, False]
    square = np.array([[0.0, 0.0], [10.0, 0.0], [10.0, 10.0], [0.0, 10.0]])
    (cut,) = plan_paths([square], (100.0, 100.0), s).cuts
    assert cut.role == "outline" and len(cut.points) == 4


def _repick_by_sort(t, cand, owner, off, closed, E, X, entry, home):
    """_repick as it was written: every vertex's cost, the best of each cut by a stable sort
    (the reference for its linear-time form)."""
    n = len(t)
    pos = np.empty(n, dtype=np.int64)
    pos[t] = np.arange(n)
    for parity in (0, 1):
        prev = np.vstack([home, X[t[:-1]]])[pos]
        nxt = np.vstack([E[t[1:]], home])[pos]
        cost = np.hypot(*(cand - prev[owner]).T) + np.hypot(*(cand - nxt[owner]).T)
        idx = np.flatnonzero((pos[owner] % 2 == parity) & closed[owner])
        if not len(idx):
            continue
        best = idx[np.lexsort((cost[idx], owner[idx]))]
        best = best[np.r_[True, owner[best][1:] != owner[best][:-1]]]
        c = owner[best]
        entry[c] = best - off[c]
        E[c] = X[c] = cand[best]


@settings(derandomize=True, max_examples=40, deadline=None)
@given(st.integers(0, 10_000), st.integers(1, 30), st.booleans())
def test_repick_is_the_sorted_choice(seed, n, grid):
    """The re-pick's start vertices and ends equal the sort's, ties (vertices on a grid,
    repeated vertices, equal costs) to the first vertex of the cut."""
    rng = np.random.default_rng(seed)
    sizes = rng.integers(1, 12, n)
    cand = rng.random((int(sizes.sum()), 2)) * 20
    if grid:
        cand = np.round(cand / 5) * 5  # many equal distances
    off = np.r_[0, np.cumsum(sizes)]
    owner = np.repeat(np.arange(n), sizes)
    closed = rng.random(n) < 0.8
    home = np.array([0.0, 0.0])
    t = rng.permutation(n)
    entry = np.zeros(n, dtype=np.int64)
    E = cand[off[:-1]].copy()
    X = np.where(closed[:, None], E, cand[off[1:] - 1])
    got = (entry.copy(), E.copy(), X.copy())
    want = (entry.copy(), E.copy(), X.copy())
    _repick(t, cand, owner, off, closed, got[1], got[2], got[0], home)
    _repick_by_sort(t, cand, owner, off, closed, want[1], want[2], want[0], home)
    for a, b in zip(got, want, strict=True):
        assert a.tobytes() == b.tobytes()
