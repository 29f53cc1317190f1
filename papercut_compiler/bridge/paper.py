"""The paper a bridge is planned on, indexed so that every test of a candidate is local.

A design with a thousand islands, or one large piece with thousands of holes, must not be
overlaid whole for each candidate: `PaperIndex` keeps the pieces' outlines, their holes and
every boundary segment in R-trees, and gives the paper inside a small box, the first boundary
a ray meets, and the direction of a boundary at a point.
"""

from __future__ import annotations

from typing import TYPE_CHECKING

import numpy as np

if TYPE_CHECKING:
    from shapely.geometry import Polygon


class PaperIndex:
    """Pieces of paper (polygons, possibly with holes) with R-trees over their parts."""

    def __init__(self, pieces: list[Polygon]):
        import shapely

        self.pieces = list(pieces)
        self.pieces_array = np.array(self.pieces, dtype=object)
        shapely.prepare(self.pieces_array)
        self.piece_tree = shapely.STRtree(self.pieces_array)
        self._nearest: tuple[float, np.ndarray] | None = None
        self._ring_tree = None
        outer = shapely.get_exterior_ring(self.pieces_array)
        self.exteriors = shapely.polygons(outer)
        self.ext_tree = shapely.STRtree(self.exteriors)
        # every ring, exterior first, as lines (their owner's piece number alongside)
        rings, owner = shapely.get_rings(self.pieces_array, return_index=True)
        first = np.r_[True, owner[1:] != owner[:-1]]
        self.holes = shapely.polygons(rings[~first])
        self.hole_owner = owner[~first]
        self.hole_tree = shapely.STRtree(self.holes)
        coords, which = shapely.get_coordinates(rings, return_index=True)
        self.rings = shapely.linestrings(coords, indices=which)
        self.ring_owner = owner
        self.ring_length = shapely.length(self.rings)
        coords, ring = shapely.get_coordinates(self.rings, return_index=True)
        same = ring[:-1] == ring[1:]
        self.seg_a = coords[:-1][same]
        self.seg_b = coords[1:][same]
        self.seg_ring = ring[:-1][same]
        self.seg_owner = self.ring_owner[self.seg_ring]
        self.segments = shapely.linestrings(np.stack([self.seg_a, self.seg_b], axis=1))
        self.seg_tree = shapely.STRtree(self.segments)

    def ring_pairs(
        self, rings: np.ndarray, reach: np.ndarray
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """Pairs of outline rings of different pieces within `reach` (one a ring of `rings`):
        (ring of `rings`, other ring, distance). Two pieces of paper do not overlap, so their
        distance is that of their nearest rings; and a ring of a sheet with a thousand holes
        is measured where a query on the whole sheet would measure every hole."""
        import shapely

        if self._ring_tree is None:
            self._ring_tree = shapely.STRtree(self.rings)
        q, s = self._ring_tree.query(self.rings[rings], predicate="dwithin", distance=reach)
        r = rings[q]
        other = self.ring_owner[r] != self.ring_owner[s]
        r, s = r[other], s[other]
        return r, s, shapely.distance(self.rings[r], self.rings[s])

    def nearest(self, start: float) -> np.ndarray:
        """Each piece's distance to its nearest other piece (inf for a piece alone).

        Found by `dwithin` queries over the rings from `start`, four times as far each round
        for the pieces still without a neighbour: faster than `query_nearest(exclusive=True)`,
        which tests every candidate for equality."""
        import shapely

        if self._nearest is not None and self._nearest[0] == start:
            return self._nearest[1]
        pieces = self.pieces_array
        n = len(pieces)
        out = np.full(n, np.inf)
        x0, y0, x1, y1 = shapely.total_bounds(pieces) if n else (0, 0, 0, 0)
        diagonal = float(np.hypot(x1 - x0, y1 - y0))
        todo = np.arange(n) if n > 1 else np.arange(0)
        reach = max(start, 1e-6)
        while len(todo):
            rings = np.flatnonzero(np.isin(self.ring_owner, todo))
            r, _, dist = self.ring_pairs(rings, np.full(len(rings), reach))
            np.minimum.at(out, self.ring_owner[r], dist)
            todo = todo[~np.isfinite(out[todo])]
            if reach > diagonal:
                break
            reach *= 4
        self._nearest = (start, out)
        return out

    def local(self, bounds: tuple[float, float, float, float]) -> dict[int, Polygon]:
        """The paper of each piece inside `bounds`, by piece number (pieces absent there left out)."""
        import shapely
        from shapely.geometry import box

        from ..regions import GRID

        frame = box(*bounds)
        out = {}
        holes_here = self.hole_tree.query(frame, predicate="intersects")
        for k in sorted(self.ext_tree.query(frame, predicate="intersects").tolist()):
            paper = shapely.clip_by_rect(self.exteriors[k], *bounds)
            mine = holes_here[self.hole_owner[holes_here] == k]
            if len(mine):
                cut = shapely.union_all(
                    [shapely.clip_by_rect(h, *bounds) for h in self.holes[np.sort(mine)]]
                )
                paper = shapely.difference(paper, cut, grid_size=GRID)
            if not paper.is_empty and paper.area > 0:
                out[k] = paper
        return out

    def cast(
        self, origins: np.ndarray, dirs: np.ndarray, length: float | np.ndarray, skip: float
    ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """The first boundary each ray meets beyond `skip`: (distance, piece, segment), with
        distance inf (and piece -1) where a ray meets none within `length`."""

        m = len(origins)
        length = np.broadcast_to(np.asarray(length, float), (m,))
        start = origins + dirs * skip
        end = origins + dirs * length[:, None]
        r, s = self._crossing(start, end)
        best = np.full(m, np.inf)
        seg = np.full(m, -1)
        if len(r):
            p, d = origins[r], dirs[r]
            q, e = self.seg_a[s], self.seg_b[s] - self.seg_a[s]
            den = d[:, 0] * e[:, 1] - d[:, 1] * e[:, 0]
            w = q - p
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den
            t = np.where(np.abs(den) < 1e-12, np.inf, t)
            t = np.where(t >= skip, t, np.inf)
            order = np.lexsort((s, t, r))
            r, s, t = r[order], s[order], t[order]
            first = np.r_[True, r[1:] != r[:-1]]
            best[r[first]] = t[first]
            seg[r[first]] = s[first]
        piece = np.where(seg >= 0, self.seg_owner[np.maximum(seg, 0)], -1)
        return best, piece, seg

    def _crossing(self, start: np.ndarray, end: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
        """(ray, segment) of every boundary segment that the segment start-end (rows)
        intersects, as a `intersects` query of the segment tree finds them, but faster: the
        tree gives the pairs whose boxes meet, and GEOS's own test (the signs of four
        orientations, `LineIntersector`) decides them in numpy where every sign it needs is
        certain in floating point; the query decides the few others (a ray through a vertex,
        or along a segment)."""
        import shapely

        rays = shapely.linestrings(np.stack([start, end], axis=1))
        if len(rays) < FEW:
            return self.seg_tree.query(rays, predicate="intersects")
        r, s = self.seg_tree.query(rays)
        if len(r) == 0:
            return r, s
        # the segment's ends on one side of the ray (most pairs): no intersection
        a, b = (start[:, 0][r], start[:, 1][r]), (end[:, 0][r], end[:, 1][r])
        c = (self.seg_a[:, 0][s], self.seg_a[:, 1][s])
        d = (self.seg_b[:, 0][s], self.seg_b[:, 1][s])
        pq1, pq1_sure = _orientation(a, b, c)
        pq2, pq2_sure = _orientation(a, b, d)
        open_ = ~(pq1_sure & pq2_sure & (pq1 * pq2 > 0))
        r, s = r[open_], s[open_]
        a, b, c, d = ((x[open_], y[open_]) for x, y in (a, b, c, d))
        pq1, pq1_sure, pq2, pq2_sure = pq1[open_], pq1_sure[open_], pq2[open_], pq2_sure[open_]
        # the ray's ends on one side of the segment: none either; else they cross
        qp1, qp1_sure = _orientation(c, d, a)
        qp2, qp2_sure = _orientation(c, d, b)
        apart = qp1_sure & qp2_sure & (qp1 * qp2 > 0)
        sure = pq1_sure & pq2_sure & qp1_sure & qp2_sure
        cross = sure & (pq1 * pq2 < 0) & (qp1 * qp2 < 0)
        unsure = np.flatnonzero(~apart & ~cross)
        if len(unsure):  # the query itself, for the rays concerned (it differs from
            # shapely.intersects on a ray of no length)
            mine = np.unique(r[unsure])
            qr, qs = self.seg_tree.query(rays[mine], predicate="intersects")
            n = len(self.segments)
            cross[unsure] = np.isin(r[unsure] * n + s[unsure], mine[qr] * n + qs)
        return r[cross], s[cross]

    def owners(self, points: np.ndarray) -> np.ndarray:
        """The piece whose boundary is nearest each point (points on outlines: their piece)."""
        import shapely

        near = self.seg_tree.query_nearest(shapely.points(points), all_matches=False)
        return self.seg_owner[near[1]]

    def tangents(self, points: np.ndarray, pieces: np.ndarray, span: float) -> np.ndarray:
        """Unit directions of the boundary of piece `pieces[i]` near `points[i]`, measured as
        the chord over `span` along it either side (so a vertex has a direction too)."""
        import shapely

        pts = shapely.points(points)
        segs = self.seg_tree.query_nearest(pts, all_matches=False, return_distance=False)
        # query_nearest over every piece; keep it when the nearest segment is the piece's own
        near = segs[1] if segs.ndim == 2 else segs
        ring = self.seg_ring[near]
        wrong = self.seg_owner[near] != pieces
        for i in np.flatnonzero(wrong):
            mine = np.flatnonzero(self.ring_owner == pieces[i])
            ring[i] = mine[np.argmin(shapely.distance(self.rings[mine], pts[i]))]
        rings = self.rings[ring]
        total = self.ring_length[ring]
        at = shapely.line_locate_point(rings, pts)
        ahead = shapely.line_interpolate_point(rings, np.mod(at + span, total))
        behind = shapely.line_interpolate_point(rings, np.mod(at - span, total))
        t = shapely.get_coordinates(ahead) - shapely.get_coordinates(behind)
        norm = np.hypot(t[:, 0], t[:, 1])
        norm[norm == 0] = 1.0
        return t / norm[:, None]


FEW = 64
"""Fewer rays than this (a bridge's ends) go to the `intersects` query at once: numpy's fixed
costs exceed what it saves there."""

SURE = 1e-12
"""An orientation determinant larger than this times the sum of its two products' sizes has
its sign right in floating point (the rounding error is a few 1e-16 of that sum); a smaller
one is left to GEOS, which finds its sign exactly."""


def _orientation(a, b, c) -> tuple[np.ndarray, np.ndarray]:
    """The sign of the orientation of c to the line a-b (each a pair of x and y arrays; GEOS's
    `Orientation::index`, its determinant in the same form) and whether that sign is certain."""
    left = (a[0] - c[0]) * (b[1] - c[1])
    right = (a[1] - c[1]) * (b[0] - c[0])
    det = left - right
    return np.sign(det), np.abs(det) > SURE * (np.abs(left) + np.abs(right))
