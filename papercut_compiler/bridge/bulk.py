"""Many bridges built and tested at once, with shapely's vectorised operations.

`_Builder.build` (solve.py) tests one candidate at a time, in Python, with a window of the
paper around it: milliseconds each, seconds for a thousand islands. `build_many` runs the same
construction over arrays of candidates (one GEOS call for all of them per step), and decides
only what it can decide cheaply and safely: a candidate is accepted here when

- it meets both outlines near square and finds paper across its whole width at both ends
  (the same tests as `build`),
- no paper other than its two pieces lies within the clearance of its rectangle (stricter than
  `build`, which measures from the part of the rectangle outside the paper),
- no paper at all lies beside it: the zone within `clearance` of its sides, less a wedge at
  each end where an outline 30 degrees or less off square runs (a hexagon with pointed ends),
  is clear of paper. Then the hole beside the bridge is at least the clearance wide except
  in the 60-degree (or wider) corners where the bridge meets an outline, which the hole rule
  allows, so there is no slit or neck for it to find (`build` measures that, far more
  slowly, with the manufacturability code),
- its rectangle does not cross `avoid`, the part of it outside the two pieces (the corridor)
  is one polygon, and it stays clear of the bridges placed before and of those accepted
  before it in the list. Its polygon is then the rectangle itself (the corridor and the paper
  of the two pieces it overlaps), which `build` reaches with three more overlays.

Everything else is left undecided (None) for `build` to try exactly. So the fast path changes
which candidates are cheap, never what is accepted beyond `build`'s own rules.
"""

from __future__ import annotations

import math
from typing import TYPE_CHECKING

import numpy as np

from .candidates import Candidate

if TYPE_CHECKING:
    from .solve import Bridge, _Builder

SQUARE_TAN = math.tan(math.radians(30))
"""How far an outline within 30 degrees of square strays along the bridge, per unit across."""


def build_many(builder: _Builder, cands: list[Candidate]) -> list[Bridge | str | None]:
    """For each candidate: its bridge when the fast tests accept it; the reason (a key of
    solve.REASONS) when it fails one of `build`'s own tests, which `build` would refuse it
    for too (square, narrow, paper); else None, undecided. Accepted bridges are clear of each
    other (a later one conflicting with an earlier one is undecided)."""
    import shapely

    from ..regions import GRID
    from .solve import SQUARE, Bridge

    m = len(cands)
    out: list[Bridge | str | None] = [None] * m
    if m == 0:
        return out

    def refuse(bad: np.ndarray, why: str) -> None:
        for q in np.flatnonzero(bad & ok):
            out[q] = why

    index = builder.index
    w, clear = builder.o.width, builder.o.clearance
    h = w / 2
    a = np.array([c.a for c in cands], float)
    b = np.array([c.b for c in cands], float)
    i = np.array([c.i for c in cands], int)
    j = np.array([c.j for c in cands], int)
    length = np.hypot(*(b - a).T)
    ok = length > 0.2 * w  # room for the zone beside it
    d = (b - a) / np.maximum(length, 1e-12)[:, None]
    n = np.stack([-d[:, 1], d[:, 0]], axis=1)
    square = np.ones(m, bool)
    for p, k in ((a, i), (b, j)):
        t = index.tangents(p, k, h)
        square &= np.abs(np.einsum("ij,ij->i", t, d)) <= SQUARE
    refuse(~square, "square")
    ok &= square
    depth_a = depths(index, a, i, -d, n, h)
    depth_b = depths(index, b, j, d, n, h)
    deep = np.isfinite(depth_a) & np.isfinite(depth_b)
    refuse(~deep, "narrow")
    ok &= deep
    if not ok.any():
        return out
    p0 = a - (np.where(ok, depth_a, 0) + 0.02 * w)[:, None] * d
    p1 = b + (np.where(ok, depth_b, 0) + 0.02 * w)[:, None] * d
    rects = _rectangles(p0, p1, n, h)
    mids = shapely.points((a + b) / 2)
    pieces = index.pieces_array
    tree = index.piece_tree
    # the middle lies in the gap, and only the two pieces are near the rectangle
    hit, _ = tree.query(mids, predicate="intersects")
    inside = np.zeros(m, bool)
    inside[hit] = True
    refuse(inside, "paper")
    ok &= ~inside
    # (measured against the outlines' segments: paper of a piece near the rectangle has its
    # outline near it, as the rectangle's ends lie on the outlines of i and j, outside any
    # other piece; and a distance to a segment is cheap where one to a sheet with a thousand
    # holes is not)
    segs = index.seg_tree
    r, s = segs.query(rects, predicate="dwithin", distance=clear)
    k = index.seg_owner[s]
    other = (k != i[r]) & (k != j[r])
    ok[r[other]] = False
    # nothing at all beside the bridge: the zone within the clearance of its sides, less a
    # 30-degree wedge at each end where an outline near square (and its corner) may run
    r, _ = segs.query(_beside(a, b, d, n, h + clear, 0.05 * w)[ok], predicate="intersects")
    ok[np.flatnonzero(ok)[r]] = False
    if builder.avoid is not None:
        ok[ok] &= ~shapely.intersects(builder.avoid, rects[ok])
    idx = np.flatnonzero(ok)
    if len(idx) == 0:
        return out
    rect = rects[idx]
    # the corridor is the part of the rectangle outside both pieces; when it is one polygon
    # (an overlay that leaves lines or points beside it is left to `build`), the rest of the
    # rectangle is paper of the two pieces, and the rectangle itself is the bridge: the union
    # of the corridor with the paper it overlaps, which `build` computes
    corridor = shapely.difference(
        shapely.difference(rect, pieces[i[idx]], grid_size=GRID), pieces[j[idx]], grid_size=GRID
    )
    single = (shapely.get_type_id(corridor) == 3) & shapely.intersects(corridor, mids[idx])
    idx, corridor, joined = idx[single], corridor[single], rect[single]
    # clear of the bridges placed before and of those accepted earlier in this list
    keep = np.ones(len(idx), bool)
    if builder.placed:
        placed = np.array([p.polygon for p in builder.placed], dtype=object)
        r, _ = shapely.STRtree(placed).query(corridor, predicate="dwithin", distance=clear)
        keep[r] = False
    if len(idx) > 1:
        r, s = shapely.STRtree(joined).query(corridor, predicate="dwithin", distance=clear)
        later = r > s
        for x, y in sorted(zip(r[later].tolist(), s[later].tolist(), strict=True)):
            if keep[y]:
                keep[x] = False  # the earlier one (y) stays; x goes to the exact path
    areas = shapely.area(corridor)
    for q in np.flatnonzero(keep):
        c = cands[idx[q]]
        out[idx[q]] = Bridge(c.i, c.j, c.a, c.b, w, joined[q], float(areas[q]))
    return out


def _rectangles(p0: np.ndarray, p1: np.ndarray, n: np.ndarray, h: float | np.ndarray) -> np.ndarray:
    """Rectangles from p0 to p1 (rows), reaching h either side along the unit normals n."""
    import shapely

    hn = n * np.broadcast_to(np.asarray(h, float), (len(n),))[:, None]
    ring = np.stack([p0 + hn, p1 + hn, p1 - hn, p0 - hn, p0 + hn], axis=1)
    return shapely.polygons(ring)


def _beside(a, b, d, n, reach: float, apex: float) -> np.ndarray:
    """Hexagons along each segment a-b: `reach` either side of it, their ends pointed wedges
    (apex `apex` inside each end, sides 30 degrees off the normal): the place beside a bridge
    where no paper may be, once an outline within 30 degrees of square is allowed at its ends.
    On a short segment the two wedges meet, and the hexagon is as wide as they leave it."""
    import shapely

    half = np.hypot(*(b - a).T) / 2 - apex
    run = np.minimum(reach * SQUARE_TAN, half)[:, None]
    side = run / SQUARE_TAN * n
    pa, pb = a + apex * d, b - apex * d
    ring = np.stack(
        [
            pa,
            pa + run * d + side,
            pb - run * d + side,
            pb,
            pb - run * d - side,
            pa + run * d - side,
            pa,
        ],
        axis=1,
    )
    return shapely.polygons(ring)


def depths(
    index, p: np.ndarray, k: np.ndarray, out: np.ndarray, n: np.ndarray, h: float
) -> np.ndarray:
    """For each end point p (rows) of a bridge of half width h (unit normals `n`), how far
    beyond it (along `out`, into its piece k) the bridge must reach for paper of piece k to
    lie across its whole width: the deepest of nine rays across the width, each 0 where it
    starts inside the piece; inf where some ray finds no paper of k within one width (a
    corner, or an island narrower than the bridge). `_Builder.build` asks for its two ends."""
    import shapely

    u = np.linspace(-h, h, 9)
    m = len(p)
    origins = (p[:, None, :] + u[None, :, None] * n[:, None, :]).reshape(-1, 2)
    owner = np.repeat(k, len(u))
    inside = shapely.contains_xy(index.pieces_array[owner], origins[:, 0], origins[:, 1])
    dirs = np.repeat(out, len(u), axis=0)
    dist, hit, _ = index.cast(origins, dirs, 2 * h, skip=0.0)
    good = inside | ((hit == owner) & np.isfinite(dist))
    depth = np.where(inside, 0.0, np.where(good, dist, np.inf)).reshape(m, len(u))
    return depth.max(axis=1)
