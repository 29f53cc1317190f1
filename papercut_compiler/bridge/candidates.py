"""Where a bridge may go: segments from the boundary of one piece across the gap to another.

- `nearest_pairs`: the shortest line between each piece and its neighbours (shapely's
  shortest_line), the bridge a paper-cutter draws first: it meets both outlines square.
- `rays`: from points spaced along a piece's outline, straight out until the first other
  boundary: along the outline's normal (alternatives when the shortest line is blocked), or
  in fixed directions (`angle`; the stencil style's vertical and horizontal).

Every candidate is (length, from piece, to piece, start point, end point); lists are sorted by
length, then by position, so the choice never depends on iteration order.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from .paper import PaperIndex


@dataclass(frozen=True, order=True)
class Candidate:
    length: float
    i: int
    j: int
    a: tuple[float, float]
    b: tuple[float, float]


def _sorted(cands: list[Candidate]) -> list[Candidate]:
    return sorted(cands, key=lambda c: (round(c.length, 9), c.i, c.j, c.a, c.b))


def nearest_pairs(index: PaperIndex, width: float) -> list[Candidate]:
    """Shortest lines between neighbouring pieces (`pair_lines`), each moved to the middle of
    where the two outlines run closest (`centred`)."""
    pairs, ends, rings = pair_lines(index, width)
    return centred(index, pairs, ends, rings, width)


def pair_lines(index: PaperIndex, width: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The neighbouring pairs (i < j, rows), the shortest line between each (m x 2 x 2, from
    i to j) and the rings of i and j it joins (m x 2): each piece to every piece within twice
    its nearest neighbour's distance (plus two widths), widened until the pairs connect all."""
    import shapely

    from ..components import components

    pieces = index.pieces_array
    n = len(pieces)
    if n < 2:
        return np.empty((0, 2), int), np.empty((0, 2, 2)), np.empty((0, 2), int)
    x0, y0, x1, y1 = shapely.total_bounds(pieces)
    diagonal = float(np.hypot(x1 - x0, y1 - y0))
    reach = np.minimum(2 * index.nearest(2 * width), 2 * diagonal) + 2 * width
    every = np.arange(len(index.rings))
    owner = index.ring_owner
    while True:
        r, s, dist = index.ring_pairs(every, reach[owner])
        flip = owner[r] > owner[s]
        r, s = np.where(flip, s, r), np.where(flip, r, s)  # r on the lower-numbered piece
        # the nearest rings of each pair of pieces (ties: the lowest ring numbers)
        order = np.lexsort((s, r, dist, owner[s], owner[r]))
        r, s = r[order], s[order]
        key = owner[r] * n + owner[s]
        first = np.r_[True, key[1:] != key[:-1]] if len(key) else np.zeros(0, bool)
        r, s = r[first], s[first]
        pairs = np.stack([owner[r], owner[s]], axis=1)
        count, labels = components(n, pairs[:, 0], pairs[:, 1])
        if count == 1 or reach.min() > diagonal:
            break
        reach = np.where(labels != labels[0], reach * 2, reach)  # widen the stranded pieces'
    lines = shapely.shortest_line(index.rings[r], index.rings[s])
    return pairs, shapely.get_coordinates(lines).reshape(-1, 2, 2), np.stack([r, s], axis=1)


def centred(
    index: PaperIndex, pairs: np.ndarray, ends: np.ndarray, rings: np.ndarray, width: float
) -> list[Candidate]:
    """Candidates along the lines `ends` between the `pairs` (joining `rings`), moved by
    `_centred`, sorted."""
    if len(pairs) == 0:
        return []
    ends = _centred(index.rings[rings[:, 0]], index.rings[rings[:, 1]], ends, width)
    lengths = np.hypot(*(ends[:, 1] - ends[:, 0]).T)
    return _sorted(
        [
            Candidate(float(L), int(a), int(b), tuple(map(float, e[0])), tuple(map(float, e[1])))
            for (a, b), e, L in zip(pairs, ends, lengths, strict=True)
        ]
    )


def _centred(ring_a: np.ndarray, ring_b: np.ndarray, ends: np.ndarray, width: float) -> np.ndarray:
    """The shortest lines moved to the middle of where the two outlines run closest.

    Where two outlines run parallel (two cells of a lattice, the two sides of a stroke) every
    point of the stretch is nearest, and shapely gives one end of it: a corner, where no bridge
    fits. The stretch of the first outline within a twentieth of a width of that distance from
    the second is found near the line, and the line is moved to its middle.
    """
    import shapely

    a, b = ends[:, 0], ends[:, 1]
    d = np.hypot(*(b - a).T)
    pad = d + 4 * width
    lo = np.minimum(a, b) - pad[:, None]
    hi = np.maximum(a, b) + pad[:, None]
    windows = shapely.box(lo[:, 0], lo[:, 1], hi[:, 0], hi[:, 1])
    # the two outlines near the line (the rings it joins: the paper of the second lies beyond
    # its ring, so distances to it are distances to the ring)
    first = shapely.intersection(ring_a, windows)
    second = shapely.intersection(ring_b, windows)
    near = shapely.buffer(second, d + 0.05 * width, quad_segs=4)
    close = shapely.intersection(first, near)
    out = ends.copy()
    nz = np.flatnonzero(~shapely.is_empty(close))
    if len(nz) == 0:
        return out
    parts, owner = shapely.get_parts(shapely.line_merge(close[nz]), return_index=True)
    line = shapely.get_type_id(parts) == 1
    parts, owner = parts[line], nz[owner[line]]
    if len(parts) == 0:
        return out
    # the longest stretch of each (ties: the one starting furthest along x, then y)
    length = np.round(shapely.length(parts), 9)
    start = shapely.get_coordinates(shapely.get_point(parts, 0))
    order = np.lexsort((start[:, 1], start[:, 0], length, owner))
    last = np.r_[owner[order][1:] != owner[order][:-1], True]
    best = order[last]
    best = best[length[best] >= width]
    if len(best) == 0:
        return out
    k = owner[best]
    m = shapely.line_interpolate_point(parts[best], 0.5, normalized=True)
    lines = shapely.shortest_line(m, second[k])
    coords, which = shapely.get_coordinates(lines, return_index=True)
    two = np.bincount(which, minlength=len(k)) == 2
    q = np.full((len(k), 2, 2), np.nan)
    q[two] = coords[np.isin(which, np.flatnonzero(two))].reshape(-1, 2, 2)
    fits = two & (np.hypot(*(q[:, 1] - q[:, 0]).T) <= d[k] + 0.1 * width)
    out[k[fits]] = q[fits]
    return out


def samples_many(
    index: PaperIndex, pieces: np.ndarray, spacing: float, most: int = 4000
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Points spaced along each piece's outline (at most `most` a piece), the outline's
    outward normals there, and the number of the piece (of `pieces`) each belongs to."""
    import shapely

    first = np.r_[True, index.ring_owner[1:] != index.ring_owner[:-1]]
    exterior = np.flatnonzero(first)[np.searchsorted(index.ring_owner[first], pieces)]
    rings = index.rings[exterior]
    total = index.ring_length[exterior]
    count = np.minimum(most, np.maximum(8, np.ceil(total / spacing))).astype(int)
    which = np.repeat(np.arange(len(pieces)), count)
    start = np.r_[0, np.cumsum(count)[:-1]]
    step = np.arange(len(which)) - np.repeat(start, count)
    at = (step + 0.5) * (total / count)[which]
    ring, length = rings[which], total[which]
    pts = shapely.get_coordinates(shapely.line_interpolate_point(ring, at))
    ahead = shapely.get_coordinates(
        shapely.line_interpolate_point(ring, np.mod(at + spacing / 2, length))
    )
    behind = shapely.get_coordinates(
        shapely.line_interpolate_point(ring, np.mod(at - spacing / 2, length))
    )
    t = ahead - behind
    t /= np.maximum(np.hypot(t[:, 0], t[:, 1]), 1e-12)[:, None]
    normal = np.stack([t[:, 1], -t[:, 0]], axis=1)  # right of the direction of travel
    # counter-clockwise rings have the outside on the right; clockwise ones on the left
    normal[~shapely.is_ccw(rings)[which]] *= -1
    return pts, normal, which


def rays(
    index: PaperIndex,
    piece: int,
    width: float,
    reach: float,
    directions: np.ndarray | None = None,
) -> list[Candidate]:
    """Rays from the piece's outline to the first boundary of another piece within `reach`:
    along the outward normal (no `directions`) or along each of `directions` (unit vectors)."""
    return rays_many(index, np.array([piece]), width, np.array([reach]), directions)[0]


def rays_many(
    index: PaperIndex,
    pieces: np.ndarray,
    width: float,
    reaches: np.ndarray,
    directions: np.ndarray | None = None,
    samples: tuple[np.ndarray, np.ndarray, np.ndarray] | None = None,
) -> list[list[Candidate]]:
    """`rays` for each of `pieces` (with its reach), cast all at once. `samples`:
    `samples_many(index, pieces, width / 2)` when the caller has it already (casting the
    same pieces in several directions), as it is made otherwise."""
    if samples is None:
        samples = samples_many(index, pieces, width / 2)
    pts, normal, which = samples
    if directions is None:
        origins, dirs = pts, normal
    else:
        m = len(directions)
        origins = np.repeat(pts, m, axis=0)
        dirs = np.tile(np.asarray(directions, float), (len(pts), 1))
        which = np.repeat(which, m)
        outward = np.einsum("ij,ij->i", np.repeat(normal, m, axis=0), dirs) > 0.1
        origins, dirs, which = origins[outward], dirs[outward], which[outward]
    out: list[list[Candidate]] = [[] for _ in pieces]
    if len(origins) == 0:
        return out
    dist, hit, _ = index.cast(origins, dirs, np.asarray(reaches, float)[which], skip=width * 1e-3)
    own = np.asarray(pieces)[which]
    ok = np.isfinite(dist) & (hit >= 0) & (hit != own)
    dist, hit, origins, which, own = dist[ok], hit[ok], origins[ok], which[ok], own[ok]
    ends = origins + dirs[ok] * dist[:, None]
    # as Python numbers first (tolist: the same floats and ints), not numpy scalars one by one
    rows = zip(dist.tolist(), hit.tolist(), origins.tolist(), ends.tolist(), which.tolist(), own.tolist(), strict=True)
    for d, h, (ox, oy), (ex, ey), w, k in rows:
        out[w].append(Candidate(d, k, h, (ox, oy), (ex, ey)))
    return [_sorted(c) for c in out]
