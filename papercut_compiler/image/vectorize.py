"""Vectorisation (Section 3.2; the paper used Autotrace): paper mask -> one smooth polygon in mm.

The outline is the marching-squares outline at level 0.5 (paper 4-connected, holes
8-connected): a ring through the midpoints of the pixel edges between paper and hole, with
45-degree cuts at corners. It is traced by OpenCV's border following (`cv2.findContours` on
the holes, RETR_TREE) and turned into those midpoints with a table (`_cracks`); RETR_TREE's
nesting says which ring is an outline and which a hole of which outline, so polygons are built
directly, without overlay. Then, for every ring at once:

- a ring of a few pixels (a lone pixel's lozenge, a 2x2 blob's octagon) is rounded by
  subdivision (`_round_small`), so that the curve fit makes it a round dot and not a polygon
  with sharp corners; it is not simplified;
- a Gaussian along every other ring (`smoothing` px) removes the staircase, each vertex moved
  at most `MAX_SHIFT` px from where it was;
- Douglas-Peucker within the scene's tolerance, at most `MAX_SIMPLIFY` px.

Why the bounds: no two parts of the raw outline come closer than 0.707 px (a saddle), and no
pixel centre is nearer to it than 0.354 px (a 45-degree cut). Moving every point less than half
of that keeps the rings apart (the one-piece guarantee holds: no ring touches itself or
another) and every pixel centre on its side, paper inside and holes outside, with no bias either
way. The result is still checked (`shapely.is_valid`, and pieces kept apart); a polygon that
fails falls back to its raw rings, which are valid by construction.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

MAX_SHIFT = 0.25
"""How far (px) smoothing may move a vertex of the raw outline. Not the most the bounds allow
(0.3): a vertex moved less leaves the curve fit more room before it crosses a pixel centre, and
on bench/trace.py's 1024² connected camera mask the curves' IoU at a 0.2 px tolerance is 0.9955
instead of 0.99498 at 0.3, for 1-2 % more segments. (At first 0.25 made flower_positive's repair
widen "0.00 mm strips" on wide paper; that was the strip rule counting a crumb of the precision
grid as a contact, fixed there: manufacture/measure.py CRUMB, tests/test_trace_repairs.py.) The
outline stays nearer the pixels: flower_positive has two gaps between holes of 0.487 mm that
0.3 measures just over its 0.5 mm web, and its repair pushes them apart (9 pushes to 7)."""

MAX_SIMPLIFY = 0.05
"""The largest Douglas-Peucker tolerance (px); MAX_SHIFT + MAX_SIMPLIFY < 0.354. Small: it only
drops vertices the curve fit would not need, where a coarser one would leave long edges with
sharp turns that the fit keeps as lines and corners (more segments, measured in bench/trace.py)."""

MAX_SIGMA = 16.0
"""The widest smoothing (px): with each vertex kept within MAX_SHIFT of where it was, a wider
Gaussian changes almost nothing, and its cost grows with its width."""

SMALL_RING = 16
"""Rings with fewer vertices (blobs and holes of a few pixels) are rounded by subdivision
(`_round_small`) instead of the Gaussian."""

CHUNK = 1 << 22
"""Padded points smoothed per batch."""

_PAD = 2  # OpenCV treats a 1 px frame as background; a second keeps the holes' frame whole

# the 8 directions of OpenCV's chain, counter-clockwise on screen (x right, y down)
_D8 = np.array([(1, 0), (1, -1), (0, -1), (-1, -1), (-1, 0), (-1, 1), (0, 1), (1, 1)])
_STEP = np.full(9, -1, dtype=np.int64)
_STEP[(_D8[:, 1] + 1) * 3 + _D8[:, 0] + 1] = np.arange(8)


def _crack_table() -> tuple[np.ndarray, np.ndarray]:
    """For a border pixel entered from direction `back` and left towards `out` (pair back*8 +
    out), the edge neighbours swept between them, in order: OpenCV's border following looks at
    the neighbours counter-clockwise from the one it came from, so all of those are paper, and
    the pixel edges towards them are the outline's. Pair 64 is a lone pixel: all four."""
    count = np.zeros(65, dtype=np.int64)
    dirs = np.zeros((65, 4), dtype=np.int64)
    for back in range(8):
        for out in range(8):
            m = (out - back) % 8 or 8
            swept = [(back + j) % 8 for j in range(1, m) if (back + j) % 2 == 0]
            count[back * 8 + out] = len(swept)
            dirs[back * 8 + out, : len(swept)] = swept
    count[64], dirs[64] = 4, (0, 2, 4, 6)
    return count, dirs


_COUNT, _DIRS = _crack_table()
# the same as one table of offsets from the border pixel: pair * 4 + j -> (dx, dy), the frame
# of the padding taken off
_HALF_Z = (0.5 * _D8[_DIRS.ravel()] - _PAD).astype(float).view(complex).ravel()


@dataclass(frozen=True)
class Placement:
    """Where the image lies on the sheet: lower-left corner (mm) and the size of a pixel (mm)."""

    x: float
    y: float
    pixel: float
    rows: int

    def to_sheet(self, rc: np.ndarray) -> np.ndarray:
        """(row, col) pixel-centre coordinates -> (x, y) mm, y up."""
        x = self.x + (rc[:, 1] + 0.5) * self.pixel
        y = self.y + (self.rows - (rc[:, 0] + 0.5)) * self.pixel
        return np.stack([x, y], axis=1)


@dataclass(frozen=True, eq=False)
class Rings:
    """Rings concatenated: ring r is `xy[offsets[r]:offsets[r + 1]]` ((col, row) px, not
    closed); `shell[r]` is the ring's polygon (the index of its outline ring)."""

    xy: np.ndarray
    offsets: np.ndarray
    shell: np.ndarray


def _z(xy: np.ndarray) -> np.ndarray:
    """(n, 2) float points as n complex numbers x + iy, sharing memory: fancy indexing of
    whole points is then one 16-byte item per point instead of a row, several times faster."""
    return np.ascontiguousarray(xy, dtype=float).view(complex).ravel()


def _xy(z: np.ndarray) -> np.ndarray:
    """The inverse of `_z`."""
    return z.view(float).reshape(-1, 2)


def _ring_ids(offsets: np.ndarray) -> np.ndarray:
    return np.repeat(np.arange(len(offsets) - 1), np.diff(offsets))


def nesting_depth(parent: np.ndarray) -> np.ndarray:
    """How many ancestors each contour has (`parent` -1 at a root), by pointer jumping: each
    round adds the depth already known of a contour's farthest known ancestor and jumps to
    that ancestor's, so it takes log2 of the deepest nesting rounds, not the nesting itself (a
    noisy mask nests thousands deep, and a round per level was quadratic)."""
    has = parent >= 0
    depth = has.astype(np.int64)  # edges counted so far, to `up`
    up = parent.copy()
    while (up >= 0).any():
        live = up >= 0
        at = np.maximum(up, 0)
        depth = np.where(live, depth + depth[at] * live, depth)
        up = np.where(live, up[at], -1)
    return depth


def boundary_edges(paper: np.ndarray) -> int:
    """The pixel edges between paper and hole (the frame included): what the raw outline's
    vertex count is, found in one pass before any tracing."""
    p = np.asarray(paper, dtype=bool)
    if not p.size:
        return 0
    inner = np.count_nonzero(p[:, 1:] != p[:, :-1]) + np.count_nonzero(p[1:] != p[:-1])
    frame = np.count_nonzero(p[0]) + np.count_nonzero(p[-1]) + np.count_nonzero(p[:, 0]) + np.count_nonzero(p[:, -1])
    return int(inner + frame)


def trace(paper: np.ndarray) -> Rings:
    """The marching-squares rings of a boolean mask (see the module docstring), the frame of
    the holes dropped; each hole ring's `shell` is the outline it lies in."""
    import cv2

    paper = np.asarray(paper, dtype=bool)
    holes = np.ones((paper.shape[0] + 2 * _PAD, paper.shape[1] + 2 * _PAD), dtype=np.uint8)
    holes[_PAD:-_PAD, _PAD:-_PAD] = ~paper
    contours, hierarchy = cv2.findContours(holes, cv2.RETR_TREE, cv2.CHAIN_APPROX_NONE)
    empty = Rings(np.zeros((0, 2)), np.zeros(1, dtype=np.int64), np.zeros(0, dtype=np.int64))
    if not contours:
        return empty
    parent = hierarchy[0][:, 3].astype(np.int64)
    depth = nesting_depth(parent)
    # depth 0: the frame around the image; odd: outlines of paper; even: holes in the parent
    keep = np.flatnonzero(depth > 0)
    if not len(keep):
        return empty
    n = np.array([len(contours[i]) for i in keep], dtype=np.int64)
    pix = np.concatenate([contours[i] for i in keep]).reshape(-1, 2).astype(np.int64)
    start = np.r_[0, np.cumsum(n)[:-1]]
    rid = np.repeat(np.arange(len(keep)), n)
    idx = np.arange(len(pix))
    nxt = np.where(idx + 1 < (start + n)[rid], idx + 1, start[rid])
    step = pix[nxt] - pix
    out = _STEP[(step[:, 1] + 1) * 3 + step[:, 0] + 1]
    prev = np.where(idx > start[rid], idx - 1, (start + n - 1)[rid])
    back = (out[prev] + 4) % 8
    pair = np.where(n[rid] == 1, 64, back * 8 + out)
    cnt = _COUNT[pair]
    src = np.repeat(idx, cnt)
    j = np.arange(len(src)) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    xy = _xy(_z(pix)[src] + _HALF_Z[pair[src] * 4 + j])
    per_ring = np.bincount(rid[src], minlength=len(keep))
    offsets = np.r_[0, np.cumsum(per_ring)].astype(np.int64)
    where = np.full(len(parent), -1, dtype=np.int64)
    where[keep] = np.arange(len(keep))
    kd = depth[keep]
    shell = np.where(kd % 2 == 1, np.arange(len(keep)), where[parent[keep]])
    return Rings(xy, offsets, shell)


def _midpoints(rings: Rings, which: np.ndarray) -> Rings:
    """The rings marked in `which` with the midpoint of each edge added."""
    xy, ofs = rings.xy, rings.offsets
    n = np.diff(ofs)
    rid = _ring_ids(ofs)
    nxt = np.arange(len(xy)) + 1
    nxt[ofs[1:] - 1] = ofs[:-1]
    twice = which[rid]
    count = np.where(twice, 2, 1)
    at = np.cumsum(count) - count
    z = _z(xy)
    out = np.empty(int(count.sum()), dtype=complex)
    out[at] = z
    mid = np.flatnonzero(twice)
    out[at[mid] + 1] = 0.5 * (z[mid] + z[nxt[mid]])
    offsets = np.r_[0, np.cumsum(np.where(which, 2 * n, n))].astype(np.int64)
    return Rings(_xy(out), offsets, rings.shell)


def _round_small(rings: Rings) -> tuple[Rings, np.ndarray]:
    """Rings of fewer than SMALL_RING vertices (blobs and holes of a few pixels: a lone
    pixel's lozenge, a 2x2 octagon) subdivided until they have that many: each edge's midpoint
    added, then every vertex of the ring moved to (previous + 2 x itself + next) / 4, so that
    their 45- and 90-degree turns become turns the curve fit rounds, as a punched dot is
    round. A round moves a vertex by a quarter of the turn it makes, 0.125 px at a lozenge's
    corner, 0.19 px in all for a lone pixel: within MAX_SHIFT of the raw outline. Returns the
    rings and which were subdivided (the Gaussian and the simplification leave them). Not
    done where the small rings would more than double the vertices (a mask of specks)."""
    n = np.diff(rings.offsets)
    small = n < SMALL_RING
    # a mask of nothing but specks (noise) would grow up to four times: then it keeps its
    # rings as they are, so that the trace stays within twice the raw outline's vertices
    extra = np.where(n < SMALL_RING // 2, 3 * n, n)[small].sum()
    if extra > len(rings.xy):
        return rings, np.zeros(len(n), dtype=bool)
    while True:
        n = np.diff(rings.offsets)
        grow = small & (n < SMALL_RING)
        if not grow.any():
            return rings, small
        rings = _midpoints(rings, grow)
        xy, ofs = rings.xy, rings.offsets
        rid = _ring_ids(ofs)
        idx = np.flatnonzero(grow[rid])
        prev, nxt = idx - 1, idx + 1
        first, last = ofs[:-1][rid[idx]], ofs[1:][rid[idx]] - 1
        prev = np.where(idx == first, last, prev)
        nxt = np.where(idx == last, first, nxt)
        z = _z(xy)
        new = z.copy()
        new[idx] = 0.25 * (z[prev] + 2.0 * z[idx] + z[nxt])
        rings = Rings(_xy(new), ofs, rings.shell)


def _smooth(rings: Rings, sigma: float, skip: np.ndarray | None = None) -> np.ndarray:
    """Every ring of at least 8 vertices, but those marked in `skip`, filtered by a Gaussian
    along it (circular), each vertex moved at most MAX_SHIFT; sigma at most MAX_SIGMA. Rings
    are filtered in batches of about CHUNK padded points, so memory stays bounded whatever
    the mask."""
    out = rings.xy.copy()
    n = np.diff(rings.offsets)
    big = (n >= 8) if skip is None else (n >= 8) & ~skip
    if sigma > 0 and big.any():
        _filter(rings, out, np.flatnonzero(big), min(sigma, MAX_SIGMA))
    return out


def _filter(rings: Rings, out: np.ndarray, big: np.ndarray, sigma: float) -> None:
    """The rings `big` of `rings` Gaussian-filtered into `out` (see _smooth)."""
    from .smooth1d import correlate_nearest  # scipy.ndimage's correlate1d, without its import

    z, zout = _z(rings.xy), _z(out)  # zout shares out's memory
    n = np.diff(rings.offsets)
    radius = int(4.0 * sigma + 0.5)
    x = np.arange(-radius, radius + 1)
    w = np.exp(-0.5 * (x / sigma) ** 2)
    w /= w.sum()
    span_all = n[big] + 2 * radius
    batch = np.cumsum(span_all) // CHUNK
    for lo, hi in _batches(batch):
        nb, ob, span = n[big[lo:hi]], rings.offsets[big[lo:hi]], span_all[lo:hi]
        rid = np.repeat(np.arange(hi - lo), span)
        j = np.arange(int(span.sum())) - np.repeat(np.cumsum(span) - span, span) - radius
        padded = _xy(z[ob[rid] + j % nb[rid]])
        filtered = _z(correlate_nearest(padded, w))
        inner = (j >= 0) & (j < nb[rid])
        at = ob[rid[inner]] + j[inner]
        here = z[at]
        shift = filtered[inner] - here
        scale = np.minimum(1.0, MAX_SHIFT / np.maximum(np.abs(shift), 1e-12))
        zout[at] = here + shift * scale


def _batches(batch: np.ndarray):
    """(lo, hi) index ranges of equal values of a non-decreasing array."""
    cut = np.flatnonzero(np.diff(batch)) + 1
    edges = np.r_[0, cut, len(batch)]
    return zip(edges[:-1].tolist(), edges[1:].tolist(), strict=True)


def _polygons(
    rings: Rings, xy: np.ndarray, place: Placement, eps: float, keep: np.ndarray | None = None
) -> np.ndarray:
    """One shapely Polygon per outline ring, its holes inside, from the vertices `xy`; the
    rings not marked in `keep` simplified within `eps` px."""
    import shapely

    rid = _ring_ids(rings.offsets)
    sheet = place.to_sheet(xy[:, ::-1])
    lr = shapely.linearrings(sheet, indices=rid)
    if eps > 0:
        some = np.flatnonzero(~keep) if keep is not None else np.arange(len(lr))
        simple = shapely.simplify(lr[some], eps * place.pixel, preserve_topology=False)
        lr[some] = np.where(shapely.get_num_coordinates(simple) >= 4, simple, lr[some])
    order = np.lexsort((rings.shell != np.arange(len(lr)), rings.shell))
    return shapely.polygons(
        lr[order], indices=np.unique(rings.shell[order], return_inverse=True)[1]
    )


def vectorize(paper: np.ndarray, place: Placement, tolerance: float, smoothing: float = 1.0):
    """The paper mask as shapely geometry in mm; one Polygon whenever the mask is one piece
    (4-connected), a MultiPolygon of its pieces otherwise. Every pixel centre of paper is
    inside it and every other outside."""
    import shapely
    from shapely.geometry import Polygon

    rings = trace(paper)
    if not len(rings.shell):
        return Polygon()
    eps = min(tolerance / place.pixel, MAX_SIMPLIFY)
    # the few-pixel rings densified (twice: a lone pixel's lozenge has 4 vertices, an
    # octagon 8), and not simplified: that would take the new vertices out again
    small = None
    if smoothing > 0:
        rings, small = _round_small(rings)
    polys = _polygons(rings, _smooth(rings, smoothing, small), place, eps, small)
    # each polygon checked on its own; pieces cannot meet (every point stays within
    # MAX_SHIFT + MAX_SIMPLIFY of the raw outline, whose pieces are 0.707 px apart)
    bad = ~shapely.is_valid(polys)
    if bad.any():
        polys = np.where(bad, _polygons(rings, rings.xy, place, 0.0), polys)
        if not shapely.is_valid(polys).all():
            raise RuntimeError("vectorize: the raw outline is not a valid polygon (a bug)")
    if len(polys) == 1:
        return polys[0]
    return shapely.multipolygons(polys)


def rings_px(geom, place: Placement) -> list[np.ndarray]:
    """Every ring of a (Multi)Polygon in mm as (col, row) pixel-centre coordinates, not closed."""
    import shapely

    parts = shapely.get_parts(geom)
    rings = shapely.get_rings(parts)
    out = []
    for ring in rings:
        xy = shapely.get_coordinates(ring)[:-1]
        out.append(
            np.column_stack(
                [
                    (xy[:, 0] - place.x) / place.pixel - 0.5,
                    place.rows - (xy[:, 1] - place.y) / place.pixel - 0.5,
                ]
            )
        )
    return out


def inside(rings: list[np.ndarray], shape: tuple[int, int]) -> np.ndarray:
    """Which pixel centres of an image of `shape` lie inside the rings ((col, row) px, the
    centre of pixel (r, c) at (c, r)), even-odd: an exact scanline fill, for checking a trace
    against its mask."""
    h, w = shape
    if not rings:
        return np.zeros(shape, dtype=bool)
    p = np.concatenate(rings)
    q = np.concatenate([np.roll(r, -1, axis=0) for r in rings])
    lo, hi = np.minimum(p[:, 1], q[:, 1]), np.maximum(p[:, 1], q[:, 1])
    r0 = np.clip(np.ceil(lo), 0, h).astype(np.int64)
    r1 = np.clip(np.ceil(hi), 0, h).astype(np.int64)  # the rows r with lo <= r < hi
    cnt = np.maximum(r1 - r0, 0)
    e = np.repeat(np.arange(len(p)), cnt)
    row = r0[e] + np.arange(int(cnt.sum())) - np.repeat(np.cumsum(cnt) - cnt, cnt)
    x = p[e, 0] + (row - p[e, 1]) / (q[e, 1] - p[e, 1]) * (q[e, 0] - p[e, 0])
    order = np.lexsort((x, row))
    row, x = row[order], x[order]
    c0 = np.clip(np.ceil(x[0::2]), 0, w).astype(np.int64)
    c1 = np.clip(np.ceil(x[1::2]), 0, w).astype(np.int64)
    acc = np.zeros((h, w + 1), dtype=np.int64)
    np.add.at(acc, (row[0::2], c0), 1)
    np.add.at(acc, (row[0::2], c1), -1)
    return np.cumsum(acc, axis=1)[:, :w] > 0
