"""The hole rule measured cut by cut, in tiles, and remembered by the content of each tile.

What the blade cuts away (measure.cut_area) is a set of separate polygons: every hole of the
paper, and the frame outside it. A thin part of one of them lies in it, and the measurement
of a part (measure.thin_parts) looks no further than 4 eps from its cut for the pieces it
meets, and finds its flanks among the cut's own sides; so cuts further apart than that are
measured independently. Cuts closer than that (holes nearly touching, a web far below any
limit) form one cluster, measured together. The one exception is the reach of a part that
meets its cut's wide part once (a slit or a corner's tip): the rules measure it to the
nearest wide part of any cut, so the few parts kept for their reach are measured again
against the cuts around them (`_reach_past_cuts`).

Clusters are grouped into square tiles of a fixed grid (by the lower left corner of their
box), and each tile is measured on its own: a tile's findings depend only on the exact
geometry of its cuts, so they are kept in memory under a digest of those bytes and reused
when the same tile comes back (the next round of repair, which changes a few holes; the
next check in an editor, after an edit elsewhere). A cold check measures tile by tile too,
so a reused finding is the one a cold check makes, to the bit.
"""

from __future__ import annotations

import hashlib
import math
import struct
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import replace

import numpy as np
import shapely
from shapely.geometry import MultiPolygon, Polygon, box

from ..regions import DUST_FLOOR, GRID, is_dust, overlapping_groups, polygons_of
from ..unmasked import unique_rows
from .measure import QUAD_SEGS, ThinPart, thin_parts

TILE = 30.0
"""Side of a tile in mm: a few dozen holes of a lattice, and a GEOS call of useful size."""

RINGS = 16
"""A tile's cuts are offset one by one above this many rings (measure.buffer_rings): GEOS's
buffer of many separate rings at once grows faster than their number."""

KEEP = 4096
"""Tiles remembered (least recently used dropped first): a few designs' worth."""

KEEP_PARTS = 100_000
"""Thin parts remembered in all tiles, at most (about 1.5 kB each): one tile can hold
hundreds of them (a lattice of holes too small to cut), and an editor checks for hours."""

_memo: OrderedDict[bytes, list[ThinPart]] = OrderedDict()
_held = [0]  # the thin parts in _memo


def clear() -> None:
    """Forget every remembered tile (tests, and a process that wants its memory back)."""
    _memo.clear()
    _held[0] = 0


def _remember(key: bytes, parts: list[ThinPart]) -> None:
    """Keep `parts` under `key`, dropping the least recently used tiles beyond the bounds."""
    _memo[key] = parts
    _held[0] += len(parts)
    while len(_memo) > KEEP or _held[0] > KEEP_PARTS:
        _held[0] -= len(_memo.popitem(last=False)[1])


def cuts_of(polygon: Polygon, margin: float) -> np.ndarray:
    """What the blade cuts away, as separate polygons in a canonical form: the frame (the box
    of the design grown by `margin`, less the design's outline), then each hole."""
    x0, y0, x1, y1 = polygon.bounds
    frame = Polygon(
        box(x0 - margin, y0 - margin, x1 + margin, y1 + margin).exterior, [polygon.exterior]
    )
    return np.concatenate([[shapely.normalize(frame)], holes_of(polygon)])


def holes_of(polygon: Polygon) -> np.ndarray:
    """The holes of `polygon` as polygons in a canonical form (equal holes have equal bytes)."""
    holes = shapely.polygons(np.asarray(polygon.interiors, dtype=object))
    return shapely.normalize(np.atleast_1d(holes))


def thin_cuts(
    polygon: Polygon,
    r: float,
    backend: str,
    keep: Callable[[ThinPart], bool],
    tips: float,
    margin: float,
    rule: str,
) -> list[ThinPart]:
    """`thin_parts(cut_area(polygon, margin), r, backend, keep, tips=tips)`, tile by tile.

    `rule` names what `keep` keeps (the rule and its limit), for the memory's key."""
    cuts = cuts_of(polygon, margin)
    eps = max(20 * GRID, 0.02 * r)  # as in thin_parts
    label = overlapping_groups(cuts, 4 * eps)
    # each cluster goes to the tile of the lower left corner of its box
    bounds = shapely.bounds(cuts)
    corner = np.full((int(label.max()) + 1, 2), np.inf)
    np.minimum.at(corner, label, bounds[:, :2])
    tile = np.floor(corner[label] / TILE).astype(np.int64)
    salt = struct.pack("<3d", r, tips, margin) + f"{backend} {rule}".encode()
    found: list[ThinPart] = []
    for t in unique_rows(tile):
        mine = np.flatnonzero((tile == t).all(axis=1))
        # members in a canonical order: by box, then by their bytes
        wkb = shapely.to_wkb(cuts[mine])
        order = sorted(range(len(mine)), key=lambda i: (tuple(bounds[mine[i]]), wkb[i]))
        members, blobs = cuts[mine[order]], [wkb[i] for i in order]
        key = hashlib.blake2b(salt + b"".join(blobs), digest_size=20).digest()
        parts = _memo.get(key)
        if parts is None:
            geom = members[0] if len(members) == 1 else MultiPolygon(list(members))
            parts = thin_parts(geom, r, backend, keep, tips=tips, rings=RINGS, near=True)
            _remember(key, parts)
        else:
            _memo.move_to_end(key)
        found.extend(parts)
    found = _reach_past_cuts(found, cuts, r, keep)
    found.sort(key=lambda t: (round(t.location[1], 6), round(t.location[0], 6)))
    return found


def _reach_past_cuts(
    found: list[ThinPart], cuts: np.ndarray, r: float, keep: Callable[[ThinPart], bool]
) -> list[ThinPart]:
    """`found` with the reach of each part that meets one piece once measured as the rules
    always have: from each of its points to the nearest piece of any cut (another hole's
    wide part may lie nearer, across the paper, than its own), and kept or not again.

    A tile measures the reach to its own pieces only, which is never shorter; so a part it
    dropped stays dropped, and the few it kept for their reach are measured here."""
    out: list[ThinPart] = []
    tree = None
    for t in found:
        if t.contacts != 1 or len(t.pieces) != 1 or not math.isfinite(t.reach):
            out.append(t)
            continue
        if tree is None:
            tree = shapely.STRtree(cuts)
        # a piece nearer a point than the reach lies in a cut that near the part
        near = cuts[np.sort(tree.query(t.polygon, predicate="dwithin", distance=t.reach + r))]
        eroded = shapely.buffer(near, -r, quad_segs=QUAD_SEGS)
        pieces = [p for g in eroded for p in polygons_of(g) if not is_dust(p, DUST_FLOOR)]
        if not pieces:
            out.append(t)
            continue
        points = shapely.points(shapely.get_coordinates(t.polygon))
        sides = shapely.boundary(np.asarray(pieces, dtype=object))
        nearest = shapely.distance(points[:, None], sides[None, :]).min(axis=1)
        t = replace(t, reach=max(0.0, float(nearest.max()) - r))
        if keep(t):
            out.append(t)
    return out
