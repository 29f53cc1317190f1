"""Region -> CutPlan: which cut comes when, where each starts, and how long it takes.

Inner first (CUTTERS.md): a closed cut enclosed by another is made before it, at any depth, so
the paper is still held when a cut frees a part; the outline is last. Within that order the
travel with the tool up is minimised: greedy nearest neighbour over every vertex (so each closed
path is entered at its best vertex; a grid of cells finds the neighbour), then 2-opt and Or-opt
over neighbour lists (a grid search in numpy, _neighbours), a re-pick of start vertices, and
each cut's direction chosen for where the knife comes up after its overcut (devices/knife.py).
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np

from .cutplan import Cut, CutPlan
from .devices.knife import _flip, orient_and_travel

LIFT_SECONDS = 0.1
"""Time for one tool lift and drop, added per pass of every cut in the estimate."""


class CutAreaError(ValueError):
    """The sheet or the design does not fit the device's cut area; the message says by how much."""


def nesting(rings: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(parent, depth) of each closed ring: the smallest ring enclosing it (-1) and how many do.

    General over any set of non-crossing rings: islands in holes in outlines, several outlines.
    """
    import shapely

    n = len(rings)
    sizes = [len(r) for r in rings]
    polys = shapely.polygons(
        shapely.linearrings(np.vstack(rings), indices=np.repeat(np.arange(n), sizes))
    )
    areas = shapely.area(polys)
    inside = shapely.point_on_surface(polys)
    tree = shapely.STRtree(polys)
    pts, hosts = tree.query(inside, predicate="within")
    keep = (areas[hosts] > areas[pts]) & (pts != hosts)
    pts, hosts = pts[keep], hosts[keep]
    parent = np.full(n, -1, dtype=np.int64)
    depth = np.bincount(pts, minlength=n).astype(np.int64)
    # The parent is the smallest enclosing ring: the last of each point's hosts by falling area.
    by = np.lexsort((-areas[hosts], pts))
    pts, hosts = pts[by], hosts[by]
    last = np.r_[pts[1:] != pts[:-1], True] if len(pts) else np.zeros(0, dtype=bool)
    parent[pts[last]] = hosts[last]
    return parent, depth


def rings_of(geom) -> list[np.ndarray]:
    """Every boundary ring of a Region, Pieces, Pattern or shapely geometry, outlines first."""
    import shapely

    from .regions import polygons_of

    geometry = getattr(geom, "geometry", geom)
    polys = polygons_of(geometry)
    if not polys:
        return []
    # every ring's coordinates in one call, split per ring; a ring's closing point dropped
    coords, which = shapely.get_coordinates(
        shapely.get_rings(np.asarray(polys, dtype=object)), return_index=True
    )
    cuts = np.flatnonzero(np.diff(which)) + 1
    rings = np.split(coords, cuts)
    return [r[:-1] if len(r) > 1 and np.array_equal(r[0], r[-1]) else r for r in rings]


def travel_of(cuts: Sequence[Cut], home: np.ndarray) -> float:
    """Pen-up distance (mm) from home through every cut in order and back home."""
    if not cuts:
        return 0.0
    return _hops(np.array([c.points[0] for c in cuts]), np.array([c.end for c in cuts]), home)


def _hops(starts: np.ndarray, ends: np.ndarray, home: np.ndarray) -> float:
    if not len(starts):  # no cuts (a split sheet the design does not reach): no travel
        return 0.0
    hops = np.vstack([starts[:1] - home, starts[1:] - ends[:-1], home - ends[-1:]])
    return float(np.hypot(hops[:, 0], hops[:, 1]).sum())


def _greedy(cand, owner, off, parent, closed, home):
    """Nearest neighbour over every candidate entry vertex of the cuts inner first allows.

    Vertices are bucketed on a grid; square rings of cells are searched outwards until the
    nearest vertex found is provably the nearest (no farther than the searched radius). A
    single-point cKDTree query costs ~75 us here, several times this, and the walk is serial,
    so the loop keeps to Python floats and one small numpy distance per ring of cells.
    """
    n = len(off) - 1
    lo = cand.min(axis=0)
    span = np.maximum(cand.max(axis=0) - lo, 1e-9)
    h = max(float(np.sqrt(span[0] * span[1] / max(n, 1))), float(span.max()) / 4096, 1e-6)
    keys = np.floor((cand - lo) / h).astype(np.int64)
    code = keys[:, 0] * _ROW + keys[:, 1]
    by = np.argsort(code, kind="stable")
    uniq, first = np.unique(code[by], return_index=True)
    cells = dict(zip(uniq.tolist(), np.split(by, first[1:]), strict=True))
    waiting = np.bincount(parent[parent >= 0], minlength=n).tolist()
    free = np.repeat(np.asarray(waiting) == 0, np.diff(off))  # per vertex: its cut may come next
    xs, ys = np.ascontiguousarray(cand[:, 0]), np.ascontiguousarray(cand[:, 1])
    xl, yl, owners, offs = xs.tolist(), ys.tolist(), owner.tolist(), off.tolist()
    closed_l, parents = closed.tolist(), parent.tolist()
    lo0, lo1 = lo.tolist()
    order, entry = [], [0] * n
    x, y = (float(v) for v in home)
    r_max = 6
    for _ in range(n):
        fx, fy = (x - lo0) / h, (y - lo1) / h
        cx, cy = math.floor(fx), math.floor(fy)
        margin = h * min(fx - cx, cx + 1 - fx, fy - cy, cy + 1 - fy)
        best_d, best = math.inf, -1
        base = cx * _ROW + cy
        for r in range(1, r_max + 1):
            parts = [cells[base + k] for k in _RINGS[r] if base + k in cells]
            if parts:
                ids = np.concatenate(parts) if len(parts) > 1 else parts[0]
                ids = ids[free[ids]]
                if len(ids):
                    d = np.hypot(xs[ids] - x, ys[ids] - y)
                    f = int(d.argmin())
                    if d[f] < best_d:
                        best_d, best = float(d[f]), int(ids[f])
            if best_d <= r * h + margin:
                break
        if best < 0 or best_d > r_max * h + margin:
            ids = np.flatnonzero(free)
            d = np.hypot(xs[ids] - x, ys[ids] - y)
            best = int(ids[d.argmin()])
        c = owners[best]
        free[offs[c] : offs[c + 1]] = False
        order.append(c)
        entry[c] = best - offs[c]
        at = best if closed_l[c] else offs[c] + offs[c + 1] - 1 - best
        x, y = xl[at], yl[at]
        p = parents[c]
        if p >= 0:
            waiting[p] -= 1
            if waiting[p] == 0:
                free[offs[p] : offs[p + 1]] = True
    return np.array(order, dtype=np.int64), np.array(entry, dtype=np.int64)


_ROW = 1_000_003
"""Grid cell (i, j) is keyed i * _ROW + j."""
_RINGS = [[]] + [
    [dx * _ROW + dy for dx in range(-1, 2) for dy in range(-1, 2)]
    if r == 1
    else [dx * _ROW + dy for dx in (-r, r) for dy in range(-r, r + 1)]
    + [dx * _ROW + dy for dx in range(-r + 1, r) for dy in (-r, r)]
    for r in range(1, 7)
]
"""The key offsets of the cells at Chebyshev distance r (all of the 3 x 3 block for r = 1),
in the order the search visits them."""


def _neighbours(P: np.ndarray, k: int) -> np.ndarray:
    """The k nearest other points of each point of P (n x 2), nearest first, ties by index.

    An n x k array, k cut to n - 1. Exact: each row is what sorting every other point by
    squared distance, then by index, begins with. A small P is that sort. Otherwise a point
    with k or more equal points has the first k of them; the others are bucketed on a grid of
    about 1.5 points a cell (_grid_pass), and a point whose 5 x 5 cells round its own are
    crowded is searched again on a grid finer by the crowding, up to _LEVELS times; what is
    left (a point whose k-th candidate is not provably its k-th nearest) is sorted against
    every point. numpy only: scipy's cKDTree costs about 0.4 s CPU to import, more than this
    search takes in all the rounds of planning 8,000 cuts.
    """
    P = np.ascontiguousarray(P, dtype=float)
    n = len(P)
    k = min(k, n - 1)
    if k <= 0:
        return np.zeros((n, 0), dtype=np.int64)
    if n <= _BRUTE_N:
        return _nearest_by_sort(P, np.arange(n), k)
    out = np.empty((n, k), dtype=np.int64)
    todo = _equal_points(P, k, out)
    span = P.max(axis=0) - P.min(axis=0)
    # ~1.5 points a cell over the bounding box; along a line, ~3 points a cell of the line
    h = max(math.sqrt(float(span[0] * span[1]) * 1.5 / n), 3.0 * float(span.max()) / n)
    # (rows, cell side, the largest side too fine for them and the smallest too coarse so far)
    queue = [(todo, h, 0.0, math.inf)] if len(todo) else []
    rest = [todo[:0]]
    finest, coarsest = _FINEST * float(span.max()), 4 * float(span.max())
    for _ in range(_LEVELS):
        later = []
        for rows, side, fine, coarse in queue:
            few = len(rows) * n <= _BLOCK_CELLS  # one block of the sort: cheaper than a grid
            if few or not (finest < side < coarsest) or coarse < 1.5 * fine:
                rest.append(rows)
                continue
            (crowd, most), lonely = _grid_pass(P, rows, side, k, out)
            # crowded: cells as much finer as the most crowded asks (2 to 64 times), or
            # halfway (in log) to the side that was too fine; lonely: 4 times coarser, or
            # halfway to the side that was too coarse
            if len(crowd):
                down = side / min(64.0, max(2.0, math.sqrt(most / (25 * 1.5))))
                later.append((crowd, math.sqrt(fine * side) if fine else down, fine, side))
            if len(lonely):
                up = math.sqrt(side * coarse) if coarse < math.inf else 4 * side
                later.append((lonely, up, side, coarse))
        queue = later
    rest = np.sort(np.concatenate([*rest, *(rows for rows, *_ in queue)]))
    if len(rest):
        out[rest] = _nearest_by_sort(P, rest, k)
    return out


def _equal_points(P: np.ndarray, k: int, out: np.ndarray) -> np.ndarray:
    """Fill the rows of `out` of the points of P with k or more others equal to them (the
    first k of those by index: nothing is nearer, and ties go by index); the other rows."""
    n = len(P)
    by = np.lexsort((np.arange(n), P[:, 1], P[:, 0]))
    q = P[by]
    new = np.r_[True, np.any(q[1:] != q[:-1], axis=1)]
    group = np.cumsum(new) - 1
    first = np.flatnonzero(new)
    size = np.diff(np.r_[first, n])[group]
    many = size > k
    if not many.any():
        return np.arange(n)
    rows = by[many]
    cand = by[first[group[many]][:, None] + np.arange(k + 1)]  # the group's first k + 1
    keep = cand != rows[:, None]
    keep[keep.all(axis=1), k] = False  # not among them: its first k
    out[rows] = cand[keep].reshape(len(rows), k)
    return np.sort(by[~many])


def _grid_pass(P, rows, h, k, out):
    """Fill the rows of `out` (at `rows` of P) whose answer a grid of cells of side h proves.

    Each row's candidates are the points of the 5 x 5 cells round its own (five strips of
    five cells, each a run of the points sorted by cell); the answer is exact when its k-th
    candidate is nearer than the block's edge (an edge with no cells past it does not count).
    Returns ((the rows whose block held more than _CROWDED candidates, the most any held),
    the other rows it could not prove)."""
    n = len(P)
    lo = P.min(axis=0)
    frac = (P - lo) / h
    cell = np.floor(frac).astype(np.int64)
    frac -= cell
    nx, ny = (int(v) + 1 for v in cell.max(axis=0))
    wide = ny + 4  # two empty cells round the grid, so that every block is inside it
    key = (cell[:, 0] + 2) * wide + (cell[:, 1] + 2)
    by = np.argsort(key, kind="stable")
    sorted_keys = key[by]
    strip = key[rows, None] + (np.arange(-2, 3) * wide - 2)  # first cell of each strip
    begin = np.searchsorted(sorted_keys, strip)  # the points of a strip: by[begin : end]
    size = np.searchsorted(sorted_keys, strip + 5) - begin
    # distance to the block's edge, each side counted only where there are cells past it
    c, f = cell[rows], frac[rows]
    left = np.where(c[:, 0] > 2, f[:, 0] + 2, np.inf)
    right = np.where(c[:, 0] < nx - 3, 3 - f[:, 0], np.inf)
    low = np.where(c[:, 1] > 2, f[:, 1] + 2, np.inf)
    high = np.where(c[:, 1] < ny - 3, 3 - f[:, 1], np.inf)
    edge = h * np.minimum(np.minimum(left, right), np.minimum(low, high))
    edge -= 1e-6 * h + 1e-12 * float(np.abs(P).max())  # room for rounding in the distances
    bound = np.where(edge > 0, edge * edge, -1.0)
    xs, ys = np.append(P[:, 0], np.inf), np.append(P[:, 1], np.inf)  # index n: padding
    by = np.append(by, n)
    longest = size.max(axis=1)
    total = size.sum(axis=1)
    crowded = total > _CROWDED
    order = np.flatnonzero(~crowded)
    order = order[np.argsort(longest[order], kind="stable")]
    proved = np.zeros(len(rows), dtype=bool)
    at = 0
    while at < len(order):  # rows in chunks of similar width, each padded to its longest strip
        part = order[at : at + _CHUNK]
        w = max(int(longest[part[-1]]), -(-k // 5))  # at least k columns
        part = part[: max(1, _BLOCK_CELLS // (5 * w))]
        at += len(part)
        step = np.arange(w)
        idx = np.where(step < size[part, :, None], begin[part, :, None] + step, n)
        cand = by[idx.reshape(len(part), 5 * w)]
        me = rows[part]
        dx = xs[cand] - P[me, 0:1]
        dy = ys[cand] - P[me, 1:2]
        d2 = dx * dx + dy * dy
        d2[cand == me[:, None]] = np.inf
        got, ok = _k_smallest(d2, cand, k)
        ok &= np.take_along_axis(d2, got[:, -1:], axis=1)[:, 0] < bound[part]
        out[me[ok]] = np.take_along_axis(cand[ok], got[ok], axis=1)
        proved[part[ok]] = True
    most = int(total[crowded].max()) if crowded.any() else 0
    return (rows[crowded], most) if most else (rows[:0], 0), rows[~crowded & ~proved]


def _k_smallest(d2: np.ndarray, ids: np.ndarray, k: int) -> tuple[np.ndarray, np.ndarray]:
    """The columns of the k smallest of each row of d2, by value then by ids (m x k), and
    which rows have k finite values. One partition, then a sort of the k taken; a row with
    more than k values at most its k-th (a tie at the k-th) is sorted whole."""
    part = np.argpartition(d2, k - 1, axis=1)[:, :k]
    val = np.take_along_axis(d2, part, axis=1)
    order = np.lexsort((np.take_along_axis(ids, part, axis=1), val), axis=1)
    got = np.take_along_axis(part, order, axis=1)
    kth = np.take_along_axis(val, order[:, -1:], axis=1)
    tied = np.flatnonzero((d2 <= kth).sum(axis=1) > k)
    if len(tied):
        got[tied] = np.lexsort((ids[tied], d2[tied]), axis=1)[:, :k]
    return got, np.isfinite(kth[:, 0])


def _nearest_by_sort(P: np.ndarray, rows: np.ndarray, k: int) -> np.ndarray:
    """The k nearest other points of P[rows], by distance then index, against every point, in
    blocks of rows of about _BLOCK_CELLS distances."""
    n = len(P)
    out = np.empty((len(rows), k), dtype=np.int64)
    step = max(1, _BLOCK_CELLS // n)
    ids = np.arange(n)
    for a in range(0, len(rows), step):
        part = rows[a : a + step]
        dx = P[None, :, 0] - P[part, None, 0]
        dy = P[None, :, 1] - P[part, None, 1]
        d2 = dx * dx + dy * dy
        d2[np.arange(len(part)), part] = np.inf
        out[a : a + step] = _k_smallest(d2, np.broadcast_to(ids, d2.shape), k)[0]
    return out


_BRUTE_N = 200
"""Up to this many points the neighbour search sorts every pair (faster than the grid there)."""
_BLOCK_CELLS = 1 << 20
"""Distances computed at once by the neighbour search (1 M: 8 MB a float array)."""
_CHUNK = 2048
"""Rows of the grid search padded to one width at a time."""
_CROWDED = 400
"""A point with more candidates than this in its 25 cells is searched again on a finer grid."""
_LEVELS = 12
"""Grids a point is searched on (finer for a crowded one, coarser for a lonely one) before it
is sorted against every point."""
_FINEST = 1e-9
"""The smallest cell, as a fraction of P's extent (the cells on an axis fit in an int64)."""


def _tour_state(t, parent):
    """What 2-opt and Or-opt keep while they edit the tour `t` (cut ids): the tour as a list,
    each cut's place in it, each cut's parent (-1 for none) and the cuts each one encloses."""
    t = t.tolist()
    pos = [0] * len(t)
    for p, c in enumerate(t):
        pos[c] = p
    par = parent.tolist()
    children: list[list[int]] = [[] for _ in range(len(par))]
    for c, p in enumerate(par):
        if p >= 0:
            children[p].append(c)
    return t, pos, par, children


def _two_opt(t, E, X, parent, home, rounds=6, k=6):
    """2-opt over the tour `t` (cut ids), neighbour lists with the gain criterion; a move that
    would put a parent before its child is refused, so inner first is kept. The gain of a
    move is checked inline; only a move that gains is checked against inner first and made."""
    n = len(t)
    if n < 4:
        return t
    hyp = math.hypot
    t, pos, par, children = _tour_state(t, parent)
    hosts = [q for q in range(n) if children[q]]
    ends_differ = bool((E != X).any())  # closed cuts start and end at one vertex
    neigh = _neighbours(E, k).tolist()
    Ex, Ey, Xx, Xy = E[:, 0].tolist(), E[:, 1].tolist(), X[:, 0].tolist(), X[:, 1].tolist()
    hx, hy = float(home[0]), float(home[1])

    def gains(lo: int, hi: int) -> bool:
        """Whether reversing t[lo+1..hi] shortens the tour."""
        if hi <= lo + 1:
            return False
        b, c = t[lo + 1], t[hi]
        if lo >= 0:
            a = t[lo]
            ax, ay = Xx[a], Xy[a]
        else:
            ax, ay = hx, hy
        if hi + 1 < n:
            d = t[hi + 1]
            dx, dy = Ex[d], Ey[d]
        else:
            dx, dy = hx, hy
        old = hyp(ax - Ex[b], ay - Ey[b]) + hyp(Xx[c] - dx, Xy[c] - dy)
        # reversed, the segment is entered at c's exit and left at b's entry
        new = hyp(ax - Xx[c], ay - Xy[c]) + hyp(Ex[b] - dx, Ey[b] - dy)
        return new < old - 1e-9

    def reverse(lo: int, hi: int) -> bool:
        """Reverse t[lo+1..hi] unless that puts a parent before its child. The check goes
        over the segment's cuts or over the cuts that enclose others, whichever are fewer."""
        seg = t[lo + 1 : hi + 1]
        if len(seg) > len(hosts):
            for q in hosts:
                if lo < pos[q] <= hi and any(lo < pos[x] <= hi for x in children[q]):
                    return False
        else:
            for s in seg:
                if par[s] >= 0 and lo < pos[par[s]] <= hi:
                    return False
        seg.reverse()
        t[lo + 1 : hi + 1] = seg
        for p, s in enumerate(seg, lo + 1):
            pos[s] = p
        if ends_differ:  # an open path in the segment is now cut from its other end
            for s in seg:
                Ex[s], Xx[s], Ey[s], Xy[s] = Xx[s], Ex[s], Xy[s], Ey[s]
        return True

    for _ in range(rounds):
        improved = 0
        for a in range(n):
            i = pos[a]
            xa, ya = Xx[a], Xy[a]
            if i + 1 < n:
                succ = t[i + 1]
                d_succ = hyp(xa - Ex[succ], ya - Ey[succ])
            else:
                d_succ = hyp(xa - hx, ya - hy)
            if i > 0:
                pred = t[i - 1]
                d_pred = hyp(Ex[a] - Xx[pred], Ey[a] - Xy[pred])
            else:
                d_pred = hyp(Ex[a] - hx, Ey[a] - hy)
            for c in neigh[a]:
                g = hyp(xa - Xx[c], ya - Xy[c])
                if g >= d_succ and g >= d_pred:
                    break
                j = pos[c]
                lo, hi = (i, j) if i < j else (j, i)
                if g < d_succ and gains(lo, hi) and reverse(lo, hi):
                    improved += 1
                    break
                if g < d_pred and gains(lo - 1, hi - 1) and reverse(lo - 1, hi - 1):
                    improved += 1
                    break
        if not improved:
            break
    E[:, 0], E[:, 1], X[:, 0], X[:, 1] = Ex, Ey, Xx, Xy
    return np.array(t, dtype=np.int64)


def _or_opt(t, E, X, parent, closed, home, rounds=1, k=8, longest=3):
    """Or-opt over the tour `t`: a run of up to `longest` consecutive cuts taken out and put
    back, either way round (closed cuts only), next to one of the k nearest cuts of its first
    or last, where that shortens the tour most. Neighbours are tried nearest first and only
    while one is nearer than what taking the run out saves. A move that would put a parent
    before its child is refused (a cut enclosing more than MANY_CHILDREN others is never moved
    earlier, which bounds that check), so inner first is kept."""
    n = len(t)
    if n < 5:
        return t
    hyp = math.hypot
    t, pos, par, children = _tour_state(t, parent)
    shut = closed.tolist()
    neigh = _neighbours(E, k).tolist()
    Ex, Ey, Xx, Xy = E[:, 0].tolist(), E[:, 1].tolist(), X[:, 0].tolist(), X[:, 1].tolist()
    hx, hy = float(home[0]), float(home[1])

    def leave(p: int) -> tuple[float, float]:
        """Where the tool comes up after the cut at position p (home before the first)."""
        if p < 0:
            return hx, hy
        c = t[p]
        return Xx[c], Xy[c]

    def enter(p: int) -> tuple[float, float]:
        """Where the tool goes down for the cut at position p (home after the last)."""
        if p >= n:
            return hx, hy
        c = t[p]
        return Ex[c], Ey[c]

    def allowed(run: list[int], i: int, gap: int) -> bool:
        """Whether moving t[i..i+len(run)-1] to just after position `gap` keeps inner first."""
        if gap >= i + len(run):  # later: past t[i+len..gap], which must hold no parent of it
            return not any(par[s] >= 0 and i + len(run) <= pos[par[s]] <= gap for s in run)
        for s in run:  # earlier: before t[gap+1..i-1], which must hold no child of it
            if len(children[s]) > MANY_CHILDREN or any(gap < pos[x] < i for x in children[s]):
                return False
        return True

    for _ in range(rounds):
        improved = 0
        for i in range(n):
            for size in range(1, longest + 1):
                if i + size > n:
                    break
                run = t[i : i + size]
                f, last = run[0], run[-1]
                px, py = leave(i - 1)
                nx, ny = enter(i + size)
                fx, fy, lx, ly = Ex[f], Ey[f], Xx[last], Xy[last]
                saved = hyp(px - fx, py - fy) + hyp(lx - nx, ly - ny) - hyp(px - nx, py - ny)
                if saved <= 1e-9:
                    continue
                turnable = all(shut[s] for s in run) and not any(par[s] in run for s in run)
                best = None
                for qx, qy, near in ((fx, fy, neigh[f]), (lx, ly, neigh[last])):
                    for c in near:
                        if hyp(qx - Ex[c], qy - Ey[c]) >= saved:
                            break
                        j = pos[c]
                        if i <= j < i + size:
                            continue
                        for gap in (j, j - 1):  # just after c, or just before it
                            if i - 1 <= gap < i + size:
                                continue
                            ax, ay = leave(gap)
                            bx, by = enter(gap + 1)
                            there = hyp(ax - bx, ay - by)
                            cost = hyp(ax - fx, ay - fy) + hyp(lx - bx, ly - by) - there
                            if cost < saved - 1e-9 and (best is None or cost < best[0]):
                                best = (cost, gap, False)
                            if turnable:
                                cost = hyp(ax - lx, ay - ly) + hyp(fx - bx, fy - by) - there
                                if cost < saved - 1e-9 and (best is None or cost < best[0]):
                                    best = (cost, gap, True)
                if best is None or not allowed(run, i, best[1]):
                    continue
                _, gap, turn = best
                moved = run[::-1] if turn else run
                if gap >= i + size:
                    t[i : gap + 1] = t[i + size : gap + 1] + moved
                    lo, hi = i, gap
                else:
                    t[gap + 1 : i + size] = moved + t[gap + 1 : i]
                    lo, hi = gap + 1, i + size - 1
                for p in range(lo, hi + 1):
                    pos[t[p]] = p
                improved += 1
                break
        if not improved:
            break
    return np.array(t, dtype=np.int64)


MANY_CHILDREN = 64
"""Or-opt never moves a cut enclosing more than this many others earlier in the order."""


def _repick(t, cand, owner, off, closed, E, X, entry, home):
    """Re-choose every closed cut's start vertex between its tour neighbours (even positions,
    then odd, so each choice sees its neighbours' latest)."""
    n = len(t)
    pos = np.empty(n, dtype=np.int64)
    pos[t] = np.arange(n)
    for parity in (0, 1):
        prev = np.vstack([home, X[t[:-1]]])[pos]
        nxt = np.vstack([E[t[1:]], home])[pos]
        # the candidate vertices of the closed cuts at this parity's positions, in order
        cuts = np.flatnonzero((pos % 2 == parity) & closed)
        if not len(cuts):
            continue
        size = off[cuts + 1] - off[cuts]
        o = np.repeat(cuts, size)
        idx = np.arange(len(o)) + np.repeat(off[cuts] - (np.cumsum(size) - size), size)
        at = cand[idx]
        cost = np.hypot(*(at - prev[o]).T) + np.hypot(*(at - nxt[o]).T)
        best = idx[_first_least(cost, o)]
        c = owner[best]
        entry[c] = best - off[c]
        E[c] = X[c] = cand[best]


def _first_least(cost: np.ndarray, group: np.ndarray) -> np.ndarray:
    """For each run of equal values in `group` (sorted, each group one run), the position of
    its least `cost`, the first of equal ones: what a stable sort by (group, cost) puts first
    in each group, in linear time (no NaN among the costs)."""
    starts = np.flatnonzero(np.r_[True, group[1:] != group[:-1]])
    least = np.minimum.reduceat(cost, starts)
    at = np.flatnonzero(cost == np.repeat(least, np.diff(np.r_[starts, len(cost)])))
    return at[np.r_[True, group[at][1:] != group[at][:-1]]]


def order_paths(rings, closed, parent, home, scale):
    """Candidate cut orders, each (order, start vertex, reversed) per path, inner first, with
    minimal travel in scaled space: the one 2-opt and the re-pick find, then, if it differs,
    that one shortened by Or-opt (plan_paths keeps the one the knife travels least)."""
    n = len(rings)
    if n == 0:
        return [([], [], [])]
    closed = np.asarray(closed, dtype=bool)
    rings_s = [np.asarray(r, dtype=float) * scale for r in rings]
    cand = np.vstack([r if closed[i] else r[[0, -1]] for i, r in enumerate(rings_s)])
    sizes = np.array([len(r) if closed[i] else 2 for i, r in enumerate(rings_s)])
    off = np.concatenate([[0], np.cumsum(sizes)])
    owner = np.repeat(np.arange(n), sizes)
    home_s = np.asarray(home, dtype=float) * scale
    t, entry = _greedy(cand, owner, off, parent, closed, home_s)
    E = cand[off[:-1] + entry]
    X = np.where(closed[:, None], E, cand[off[1:] - 1 - entry])
    for rounds in (6, 3):
        t = _two_opt(t, E, X, parent, home_s, rounds=rounds)
        _repick(t, cand, owner, off, closed, E, X, entry, home_s)

    def found() -> tuple[list, list, list]:
        flipped = ~closed & np.any(E != cand[off[:-1]], axis=1)  # entered at its last point
        return t.tolist(), np.where(closed, entry, 0).tolist(), flipped.tolist()

    out = [found()]
    # last, so that it can only shorten what 2-opt and the re-pick found
    t = _or_opt(t, E, X, parent, closed, home_s, rounds=2)
    _repick(t, cand, owner, off, closed, E, X, entry, home_s)
    if found() != out[0]:
        out.append(found())
    return out


def _ring_sums(rings: Sequence[np.ndarray]) -> tuple[np.ndarray, np.ndarray]:
    """(signed area, perimeter) of every closed ring at once (shoelace over the concatenation)."""
    sizes = np.array([len(r) for r in rings])
    starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
    pts = np.vstack(rings)
    nxt = np.arange(len(pts)) + 1
    nxt[starts + sizes - 1] = starts
    cross = pts[:, 0] * pts[nxt, 1] - pts[:, 1] * pts[nxt, 0]
    step = np.hypot(*(pts[nxt] - pts).T)
    return 0.5 * np.add.reduceat(cross, starts), np.add.reduceat(step, starts)


def _role(depth: int) -> str:
    return "outline" if depth == 0 else ("hole" if depth % 2 else "island")


def check_cut_area(
    sheet: tuple[float, float], bounds: tuple[float, float, float, float], profile
) -> None:
    """Raise CutAreaError when the sheet or the design exceeds the device's cut area."""
    aw, ah = profile.cut_area
    problems = []
    for axis, size, limit in (("width", sheet[0], aw), ("height", sheet[1], ah)):
        if size > limit + 1e-9:
            problems.append(f"the sheet's {axis} {size:g} mm exceeds it by {size - limit:g} mm")
    if problems:
        problems[-1] += (
            " (machine: {split: true} cuts it on several sheets with registration marks)"
        )
    x0, y0, x1, y1 = bounds
    if x0 < -1e-9 or y0 < -1e-9 or x1 > sheet[0] + 1e-9 or y1 > sheet[1] + 1e-9:
        problems.append(
            f"the design spans x {x0:.2f}..{x1:.2f}, y {y0:.2f}..{y1:.2f} mm, outside the "
            f"{sheet[0]:g} x {sheet[1]:g} mm sheet"
        )
    if problems:
        raise CutAreaError(
            f"{profile.name} cuts at most {aw:g} x {ah:g} mm: " + "; ".join(problems)
        )


def estimate_seconds(cut_mm: float, travel_mm: float, lifts: int, settings) -> float:
    """Cut length at the cutting speed, travel at the profile's travel speed, and the lifts."""
    return (
        cut_mm / settings.speed_mm_s
        + travel_mm / settings.profile.travel_speed
        + lifts * LIFT_SECONDS
    )


def plan_paths(
    paths: Sequence[np.ndarray],
    sheet: tuple[float, float],
    settings,
    closed: Sequence[bool] | None = None,
) -> CutPlan:
    """Order closed paths (mm) inner first with minimal travel, for the resolved `settings`."""
    closed = [True] * len(paths) if closed is None else list(closed)
    rings = [np.asarray(p, dtype=float) for p in paths]
    closed_idx = [i for i, c in enumerate(closed) if c]
    parent = np.full(len(rings), -1, dtype=np.int64)
    depth = np.zeros(len(rings), dtype=np.int64)
    if closed_idx:
        par, dep = nesting([rings[i] for i in closed_idx])
        ci = np.asarray(closed_idx)
        parent[ci] = np.where(par >= 0, ci[np.maximum(par, 0)], -1)
        depth[ci] = dep
    perimeter = np.zeros(len(rings))
    if closed_idx:
        area, perimeter[closed_idx] = _ring_sums([rings[i] for i in closed_idx])
        for i, a in zip(closed_idx, area.tolist(), strict=True):
            # paper on the blade's left: outlines counterclockwise, holes clockwise
            if (a > 0) != (depth[i] % 2 == 0):
                rings[i] = _flip(rings[i])  # same start
    for i, c in enumerate(closed):
        if not c:
            perimeter[i] = float(np.hypot(*np.diff(rings[i], axis=0).T).sum())
    p = settings.profile
    home = np.array([0.0, sheet[1] if p.origin == "upper-left" else 0.0])
    scale = np.ones(2)
    if p.roller_axis in ("x", "y"):
        scale[0 if p.roller_axis == "x" else 1] = settings.roller_weight
    if settings.order == "design":
        order = _design_inner_first(parent)
        candidates = [(order, [0] * len(rings), [False] * len(rings))]
    else:
        candidates = order_paths(rings, closed, parent, home, scale)
    best = None
    for order, starts, reverse in candidates:  # the first unless a later one travels less
        cuts = _cuts(rings, closed, parent, depth, order, starts, reverse)
        cuts, travel = orient_and_travel(cuts, settings, home)
        if best is None or travel < best[1]:
            best = cuts, travel
    cuts, travel = best
    plan = CutPlan(sheet=tuple(sheet), cuts=tuple(cuts), travel=travel, home=tuple(home))
    plan.notes.update(_notes(plan, settings, rings, closed, home, float(perimeter.sum())))
    return plan


def _cuts(rings, closed, parent, depth, order, starts, reverse) -> list[Cut]:
    """The Cuts of `rings` in `order`, each from its start vertex, reversed where asked."""
    new_index = {old: k for k, old in enumerate(order)}
    cuts = []
    for old in order:
        pts = rings[old]
        k = starts[old]
        pts = np.concatenate([pts[k:], pts[:k]]) if closed[old] and k else pts
        if reverse[old]:
            pts = _flip(pts) if closed[old] else pts[::-1]
        par = int(parent[old])
        cuts.append(
            Cut(
                points=pts,
                closed=closed[old],
                role=_role(int(depth[old])) if closed[old] else "mark",
                depth=int(depth[old]),
                parent=new_index[par] if par >= 0 else -1,
                source=old,
            )
        )
    return cuts


def _design_inner_first(parent: np.ndarray) -> list[int]:
    """The design's order, each cut moved after nothing but before its ancestors (stable)."""
    n = len(parent)
    children = [[] for _ in range(n)]
    for i in range(n):
        if parent[i] >= 0:
            children[parent[i]].append(i)
    out: list[int] = []

    def visit(i: int) -> None:
        stack = [(i, False)]
        while stack:
            node, expanded = stack.pop()
            if expanded:
                out.append(node)
            else:
                stack.append((node, True))
                stack.extend((c, False) for c in reversed(children[node]))

    roots = [i for i in range(n) if parent[i] < 0]
    for r in roots:
        visit(r)
    return out


def _notes(plan: CutPlan, settings, rings, closed, home, cut_length: float) -> dict:
    cut_mm = cut_length * settings.passes
    cut_mm += settings.overcut * settings.passes * sum(c.closed for c in plan.cuts)
    lifts = len(plan.cuts) * settings.passes
    seconds = estimate_seconds(cut_mm, plan.travel, lifts, settings)
    return {
        "profile": settings.profile.name,
        "cuts": len(plan.cuts),
        "passes": settings.passes,
        "travel_mm": round(plan.travel, 3),
        "travel_design_order_mm": round(
            _hops(
                np.array([r[0] for r in rings]),
                np.array([r[0] if c else r[-1] for r, c in zip(rings, closed, strict=True)]),
                home,
            ),
            3,
        ),
        "blade_down_mm": round(cut_mm, 3),
        "speed_mm_s": settings.speed_mm_s,
        "estimated_seconds": round(seconds, 1),
        "estimated_time": f"{int(seconds // 3600)}:{int(seconds % 3600 // 60):02d}:{int(seconds % 60):02d}",
    }


def plan_cuts(region, sheet: tuple[float, float], machine=None) -> CutPlan:
    """Plan the cuts of `region` (a Region, or any geometry) on a sheet for the scene's machine.

    Raises CutAreaError when the sheet or design exceed the profile's cut area.
    """
    from .devices.settings import Machine

    machine = machine if machine is not None else Machine()
    settings = machine.settings()
    geometry = getattr(region, "geometry", region)
    check_cut_area(tuple(sheet), tuple(geometry.bounds), settings.profile)
    return plan_paths(rings_of(region), tuple(sheet), settings)
