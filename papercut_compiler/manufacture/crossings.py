"""Which thin parts meet a zone in one place at most, told by counting boundary crossings.

A thin part's contacts are the polygons of its intersection with the zone around a piece of
the opened shape (measure.Segments.contacts). Nearly every part is the tip of a corner, which
meets its zone once, and the overlay that says so cost more than the rest of its measurement.

For a polygon P without holes and a connected zone Z: every polygon of P ∩ Z holds a point of
P's boundary inside Z (Z reaches out of P, or lies in P and is the one polygon), so P ∩ Z has
no more polygons than P's boundary has stretches inside Z; and a closed boundary that crosses
Z's boundary c > 0 times has c/2 such stretches, one or none when it crosses it nowhere. So a
part whose boundary crosses its zone's at most twice, every crossing a clean one, meets it in
one place at most. Pairs of edges that nearly touch or run along each other are not counted
but left to the overlay, as are parts with holes. A zone of several polygons is as good as
a connected one when each of them reaches out of the part (none has its box in the part's).
All of this needs valid polygons: a ring that crosses itself (a GEOS buffer can return one)
is two polygons meeting at a point once made valid, with one stretch of boundary through it,
so invalid parts and parts of invalid zones are left to the overlay too.
"""

from __future__ import annotations

import numpy as np
import shapely

from ..unmasked import median, sorted_unique

TOUCH = 1e-9
"""Edges whose ends lie within about this fraction of their lengths of each other's line
are too close to call: touching, nearly so, or overlapping."""


def meet_once(parts: np.ndarray, zone: np.ndarray, zones: np.ndarray) -> np.ndarray:
    """For each pair t of parts[t] and zones[zone[t]], whether the part provably meets the
    zone in one place at most (the overlay would find one polygon in their intersection, or
    none)."""
    n = len(parts)
    if n == 0:
        return np.zeros(0, dtype=bool)
    sure = (shapely.get_type_id(parts) == 3) & (shapely.get_num_interior_rings(parts) == 0)
    sure &= shapely.is_valid(parts)
    # the zones' polygons, each zone once; a polygon of a zone that lies in the part (its box
    # in the part's box) is a place the part's boundary does not see
    used = sorted_unique(zone)
    invalid = used[~shapely.is_valid(zones[used])]
    sure &= ~np.isin(zone, invalid)
    polys, poly_zone = shapely.get_parts(zones[used], return_index=True)
    poly_zone = used[poly_zone]
    if len(polys):
        pbox, zbox = shapely.bounds(parts), shapely.bounds(polys)
        t, q = overlapping(pbox[:, :2], pbox[:, 2:], zbox[:, :2], zbox[:, 2:], 0.0, zone, poly_zone)
        inside = np.all((pbox[t, :2] <= zbox[q, :2]) & (zbox[q, 2:] <= pbox[t, 2:]), axis=1)
        sure[t[inside]] = False
    # the parts' edges: a, b its ends, `pair` its pair; the zones' edges, every ring
    pa, pb, pair = _edges(shapely.get_exterior_ring(parts))
    rings, ring_poly = shapely.get_rings(polys, return_index=True)
    za, zb, zring = _edges(rings)
    zone_edge = poly_zone[ring_poly[zring]]
    crossings = np.zeros(n, dtype=np.int64)
    unsure = np.zeros(n, dtype=bool)
    if len(pa) and len(za):
        # the pairs of a part's edge and an edge of its zone whose boxes meet
        e, f = overlapping(
            np.minimum(pa, pb),
            np.maximum(pa, pb),
            np.minimum(za, zb),
            np.maximum(za, zb),
            1e-7,
            zone[pair],
            zone_edge,
        )
        cross, close = _cross(pa[e], pb[e], za[f], zb[f])
        np.add.at(crossings, pair[e], cross)
        unsure[pair[e[close]]] = True
    return sure & ~unsure & (crossings <= 2)


def _edges(rings: np.ndarray) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The edges of closed rings: their first ends, second ends, and the index of their ring."""
    coords, ring = shapely.get_coordinates(rings, return_index=True)
    same = ring[:-1] == ring[1:]
    return coords[:-1][same], coords[1:][same], ring[:-1][same]


LONG = 16
"""A box over more grid cells than this is not listed cell by cell."""

BRUTE = 1 << 20
"""Up to this many pairs of a long a box and any b box are compared as they are."""


BITS = 22
"""Bits of a cell's column and of its row in a key; the rest (19) hold the group."""


def overlapping(
    alo: np.ndarray,
    ahi: np.ndarray,
    blo: np.ndarray,
    bhi: np.ndarray,
    grow: float,
    ga: np.ndarray | None = None,
    gb: np.ndarray | None = None,
) -> tuple[np.ndarray, np.ndarray]:
    """Every pair (i, j) of boxes a_i (corners alo[i], ahi[i]) and b_j that overlap when grown
    by `grow` (and are of one group, ga[i] == gb[j], when groups are given), sorted, each once.

    Found in a grid of cells about twice a typical box, without making a geometry of each
    box (the zone of a traced outline has tens of thousands of edges, and an R-tree of their
    boxes cost more than the test it narrows): each a box is listed in the cells it covers,
    and each b box looks up its cells, or, when it covers many, the listed cells in the
    columns (or rows) it spans; a large a box is compared with every b box (or, when that
    is too many, looks up the b boxes listed the same way)."""
    ga = np.zeros(len(alo), dtype=np.int64) if ga is None else np.asarray(ga, dtype=np.int64)
    gb = np.zeros(len(blo), dtype=np.int64) if gb is None else np.asarray(gb, dtype=np.int64)
    if len(alo) == 0 or len(blo) == 0:
        return np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64)
    top = int(max(ga.max(), gb.max()))
    if top >= 1 << (63 - 2 * BITS):  # more groups than a key holds: a block of them at a time
        block = 1 << (63 - 2 * BITS)
        found = [
            overlapping(
                alo,
                ahi,
                blo,
                bhi,
                grow,
                np.where(ga // block == k, ga % block, -1),
                np.where(gb // block == k, gb % block, -2),
            )
            for k in range(top // block + 1)
        ]
        pairs = sorted_unique(np.concatenate([i * len(blo) + j for i, j in found]))
        return pairs // len(blo), pairs % len(blo)
    alo, ahi, blo, bhi = alo - grow, ahi + grow, blo - grow, bhi + grow
    size = max(
        median(np.max(ahi - alo, axis=1)), median(np.max(bhi - blo, axis=1))
    )
    origin = np.minimum(alo.min(axis=0), blo.min(axis=0))
    extent = float(np.max(np.maximum(ahi.max(axis=0), bhi.max(axis=0)) - origin))
    h = max(2 * size, extent / (1 << BITS) * 2, 1e-12)
    a0, a1 = _cells(alo, origin, h), _cells(ahi, origin, h)
    b0, b1 = _cells(blo, origin, h), _cells(bhi, origin, h)
    along = np.prod(a1 - a0 + 1, axis=1) > LONG
    blong = np.prod(b1 - b0 + 1, axis=1) > LONG
    sa = _Listed(a0, a1, ga, ~along)
    # a short b box: each of its cells; a long one: the listed cells in its span
    bx, by, ib = _cover(b0[~blong], b1[~blong], np.flatnonzero(~blong))
    keys = _key(gb[ib], bx, by)
    i1, j1 = _matches(sa.kx, sa.owner_x, keys, keys, ib)
    la, lb = np.flatnonzero(along), np.flatnonzero(blong)
    i2, j2 = sa.within(b0[lb], b1[lb], gb[lb], lb)
    # a long a box (a long edge of a part: few): every b box of its group, or when that is
    # many, the b boxes listed too
    if len(la) * len(blo) <= BRUTE:
        i3 = np.repeat(la, len(blo))
        j3 = np.tile(np.arange(len(blo)), len(la))
        i4 = j4 = np.zeros(0, dtype=np.int64)
    else:
        sb = _Listed(b0, b1, gb, ~blong)
        j3, i3 = sb.within(a0[la], a1[la], ga[la], la)
        order = np.argsort(gb[lb], kind="stable")
        i4, j4 = _matches(gb[lb][order], lb[order], ga[la], ga[la], la)[::-1]
    i, j = np.concatenate([i1, i2, i3, i4]), np.concatenate([j1, j2, j3, j4])
    meet = np.all((alo[i] <= bhi[j]) & (blo[j] <= ahi[i]), axis=1) & (ga[i] == gb[j])
    pairs = sorted_unique(i[meet] * len(blo) + j[meet])
    return pairs // len(blo), pairs % len(blo)


def _key(group: np.ndarray, u: np.ndarray, v: np.ndarray) -> np.ndarray:
    return (group << (2 * BITS)) | (u << BITS) | v


def _matches(
    keys: np.ndarray, owner: np.ndarray, lo: np.ndarray, hi: np.ndarray, who: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """Pairs (owner of a key, who[k]) for each key of the sorted `keys` in [lo[k], hi[k]]."""
    start, stop = np.searchsorted(keys, lo, "left"), np.searchsorted(keys, hi, "right")
    count = stop - start
    at = np.repeat(start - np.cumsum(count) + count, count) + np.arange(int(count.sum()))
    return owner[at], np.repeat(who, count)


class _Listed:
    """The cells of some boxes (`keep` of the cell ranges c0 to c1, of groups `group`), keyed
    by group, column, row (`kx`) and by group, row, column (`ky`), sorted, each with its box."""

    def __init__(self, c0: np.ndarray, c1: np.ndarray, group: np.ndarray, keep: np.ndarray):
        index = np.flatnonzero(keep)
        x, y, box = _cover(c0[keep], c1[keep], index)
        kx, ky = _key(group[box], x, y), _key(group[box], y, x)
        ox, oy = np.argsort(kx, kind="stable"), np.argsort(ky, kind="stable")
        self.kx, self.owner_x = kx[ox], box[ox]
        self.ky, self.owner_y = ky[oy], box[oy]

    def within(
        self, c0: np.ndarray, c1: np.ndarray, group: np.ndarray, who: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray]:
        """Pairs (listed box, who[k]) for the listed cells of group[k] in the cell range c0[k]
        to c1[k], looked up column by column, or row by row when it is wider than tall."""
        nx, ny = c1[:, 0] - c0[:, 0] + 1, c1[:, 1] - c0[:, 1] + 1
        out_i, out_j = [], []
        for tall, keys, owner, a, b in (
            (nx <= ny, self.kx, self.owner_x, 0, 1),
            (nx > ny, self.ky, self.owner_y, 1, 0),
        ):
            k = np.flatnonzero(tall)
            span = (c1[k, a] - c0[k, a] + 1).astype(np.int64)
            mine = k[np.repeat(np.arange(len(k)), span)]
            line = (
                c0[mine, a] + np.arange(int(span.sum())) - np.repeat(np.cumsum(span) - span, span)
            )
            lo = _key(group[mine], line, c0[mine, b])
            hi = _key(group[mine], line, c1[mine, b])
            i, j = _matches(keys, owner, lo, hi, who[mine])
            out_i.append(i)
            out_j.append(j)
        return np.concatenate(out_i), np.concatenate(out_j)


def _cells(corner: np.ndarray, origin: np.ndarray, h: float) -> np.ndarray:
    return np.floor((corner - origin) / h).astype(np.int64)


def _cover(
    c0: np.ndarray, c1: np.ndarray, index: np.ndarray
) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Every cell (column, row) each box (cells c0 to c1) covers, and the box's index."""
    nx, ny = c1[:, 0] - c0[:, 0] + 1, c1[:, 1] - c0[:, 1] + 1
    count = nx * ny
    box = np.repeat(np.arange(len(c0)), count)
    k = np.arange(int(count.sum())) - np.repeat(np.cumsum(count) - count, count)
    return c0[box, 0] + k % nx[box], c0[box, 1] + k // nx[box], index[box]


def _orient(a: np.ndarray, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Twice the signed area of (a, b, c), and the size below which its sign is not trusted."""
    u, v = b - a, c - a
    value = u[:, 0] * v[:, 1] - u[:, 1] * v[:, 0]
    scale = (np.abs(u[:, 0]) + np.abs(u[:, 1])) * (np.abs(v[:, 0]) + np.abs(v[:, 1]))
    return value, TOUCH * scale + 1e-300


def _cross(
    a: np.ndarray, b: np.ndarray, c: np.ndarray, d: np.ndarray
) -> tuple[np.ndarray, np.ndarray]:
    """For edge pairs (a, b) and (c, d): whether they cross cleanly, and whether they are too
    close to tell (an end on or near the other's line, where they may touch or overlap)."""
    o1, t1 = _orient(a, b, c)
    o2, t2 = _orient(a, b, d)
    o3, t3 = _orient(c, d, a)
    o4, t4 = _orient(c, d, b)
    close = (np.abs(o1) <= t1) | (np.abs(o2) <= t2) | (np.abs(o3) <= t3) | (np.abs(o4) <= t4)
    cross = ~close & (np.sign(o1) != np.sign(o2)) & (np.sign(o3) != np.sign(o4))
    return cross, close
