"""`keep_width` skips work whose result it does not use (the speck test of parts too large to be
specks, the islands test of a shape with no enclosure, the joining of a shape in one part),
and `keep_widths` runs each step over many shapes in one call; they give the bytes of the
plain way (one shape at a time) on bent, overlapping copies of every built-in motif
(seeded, bounded), with and without enclosures and specks."""

from __future__ import annotations

import math

import numpy as np
import shapely
from hypothesis import example, given, settings
from hypothesis import strategies as st
from shapely.geometry import Polygon

from papercut_compiler.motifs import placement as P
from papercut_compiler.motifs.library import builtin_motif
from papercut_compiler.motifs.stroke import strokes_from_path
from papercut_compiler.regions import GRID

TOL = 0.05


def _open(geom, r: float, near: float, quad: int):
    return P._joined(geom.buffer(-r, quad_segs=quad), r, near).buffer(r, quad_segs=quad)


def _close(geom, r: float, near: float, quad: int):
    if geom.is_empty:
        return geom
    m = 2 * near + 4 * r
    x0, y0, x1, y1 = geom.bounds
    frame = shapely.box(x0 - m, y0 - m, x1 + m, y1 + m)
    gaps = _open(frame.difference(geom), r, near, quad)
    return frame.difference(gaps).intersection(
        shapely.box(x0 - m / 2, y0 - m / 2, x1 + m / 2, y1 + m / 2)
    )


def plain_keep_width(geom, width: float, tolerance: float):
    """keep_width as it was: one shape at a time, every part eroded for the speck test,
    every part's enclosures looked up among `geom`'s."""
    r = P._radius(width, tolerance) * P.MARGIN
    quad = max(P.QUAD_SEGS, P._quad_segs(r, tolerance))
    near = 2 * r + width
    out = geom
    for _ in range(2):
        out = _open(_close(out, r, near, quad), r, near, quad)
    old = [Polygon(ring) for q in shapely.get_parts(geom) for ring in getattr(q, "interiors", [])]
    tree = shapely.STRtree(old) if old else None
    polys = []
    for q in shapely.get_parts(out):
        if q.geom_type != "Polygon":
            continue
        kept = [
            ring
            for ring in q.interiors
            if tree is not None
            and len(tree.query(Polygon(ring).representative_point(), predicate="within"))
        ]
        polys.append(Polygon(q.exterior, kept) if q.interiors else q)
    out = shapely.MultiPolygon(polys)
    parts = np.asarray(shapely.get_parts(out), dtype=object)
    if len(parts):
        thin = shapely.is_empty(shapely.buffer(parts, -P.SPECK * r, quad_segs=2))
        small = shapely.area(parts) < P.SPECK_DISCS * math.pi * r * r
        out = shapely.MultiPolygon(list(parts[~(thin & small)]))
    return out.simplify(tolerance / 8)


MOTIFS = ["crescent", "sawtooth", "water", "fire", "cloud", "petal", "willow_leaf", "dot", "band"]


@settings(derandomize=True, max_examples=25, deadline=None)
@given(
    r1=st.floats(2.0, 8.0),
    r2=st.floats(1.5, 6.0),
    motif=st.sampled_from(MOTIFS),
    size=st.floats(2.0, 14.0),
    spacing=st.floats(1.0, 6.0),
    width=st.sampled_from([0.5, 0.8, 1.2, 2.0]),
    ring=st.booleans(),
)
# petals round a circle, their long sides closer than the width: the closing shuts the gaps
# between them, and what they enclose is paper the copies did not have (filled)
@example(r1=5.75, r2=2.0, motif="petal", size=5.0, spacing=6.0, width=1.2, ring=True)
def test_keep_width_gives_the_plain_ways_bytes(r1, r2, motif, size, spacing, width, ring):
    if ring:  # copies around a circle enclose paper, and gaps between them shut into islands
        r = r1 + size / 4
        stroke = f"M {100 - r} 100 A {r} {r} 0 1 1 {100 + r} 100 A {r} {r} 0 1 1 {100 - r} 100 Z"
    else:
        stroke = f"M {100 - r1} 100 A {r1} {r1} 0 1 1 {100 + r1} 100 A {r2} {r2} 0 1 0 {100 + r1 + 2 * r2} 100"
    (line,) = strokes_from_path(stroke, TOL)
    spacing = spacing / 2 if ring else spacing
    shape = builtin_motif(motif)
    p = P.Placement(size=size, spacing=spacing, min_width=width)
    fine = line.refined(max(size / 8, TOL))
    drawing = shape.simplify(TOL / 2 / size)
    copies = [
        P.bend(fine, drawing, q, p, TOL) for q in P.poses(line, shape, p, np.random.default_rng(0))
    ]
    polys = [q for g in copies for q in shapely.get_parts(g) if q.geom_type == "Polygon"]
    geoms = [
        shapely.union_all(g, grid_size=GRID) for g in P.clusters(polys, 2 * P._radius(width, TOL))
    ]
    together = P.keep_widths(geoms, width, TOL)  # all the clusters in one call, as motifs_along
    for geom, got in zip(geoms, together, strict=True):
        plain = shapely.to_wkb(plain_keep_width(geom, width, TOL))
        assert shapely.to_wkb(got) == plain
        assert shapely.to_wkb(P.keep_width(geom, width, TOL)) == plain
