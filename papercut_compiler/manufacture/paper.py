"""The strip rule measured tile by tile, and remembered by the content of each tile.

A thin part of the paper (measure.thin_parts) depends only on the paper within a few r of
it: the opening there, the pieces of the erosion it meets, the sides it is measured across.
So the paper is cut into square tiles of a fixed grid, and each tile is measured on the
paper inside a window (the tile grown by a halo): erosion commutes with clipping (the
erosion of paper ∩ window is the erosion of the paper within the window shrunk by r), so
away from the window's edge the window sees what the whole paper shows. A tile reports the
thin parts whose box's lower left corner lies in it, and only when each lies far enough
inside the window (`_inside`) for its measurement to be the whole paper's; otherwise the tile
is measured again in a window twice as wide (GROWTHS), and then takes its parts from one
window over the whole paper, shared by every such tile; a part of that window that no tile
reported (its box's corner lies in a tile whose window does not hold it) is kept too.

What a window cannot see is how its pieces of the erosion join outside it: two pieces of
a window may be one piece of the paper. That matters only where a waist between two such
pieces, or a part that meets two of them, is found; then the pieces of every tile are
joined where they overlap (the windows overlap, so the joins of a piece of the paper show
in them), and the tile is measured again with its pieces so labelled.

A tile's findings depend only on the bytes of its window (and the labels its pieces were
given), so they are kept in memory under a digest of those and reused when the same window
comes back: the next round of repair, or the next check in an editor, after a change
elsewhere. A cold check measures tile by tile too, so a reused finding is the one a cold
check makes, to the bit.
"""

from __future__ import annotations

import hashlib
import math
import struct
from collections import OrderedDict
from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
import shapely
from shapely.geometry import Polygon, box
from shapely.geometry.base import BaseGeometry

from ..components import components
from ..regions import GRID, GeometryFailure, polygons_of
from .measure import RINGS, ThinPart, _wider_than_dust, offset, thin_parts_of, waist_pairs

TILE = 100.0
"""Side of a tile in mm, from the lower left corner of the paper's box. Smaller tiles are
measured again less after a local change, but each costs a window's edge: over the 50 strip
checks of a build of the example scenes, cold, 100 mm tiles took 0.62x the CPU of the whole
paper measured at once on its precision grid (as before the tiles), 60 mm tiles 0.77x and
40 mm tiles 0.96x."""

HALO = 2.0
"""How far (mm, at least 8 r) a tile's window reaches past it: the parts of a tile that
lie within that reach of its edge, less their margin (`_inside`), are measured in it."""

UNITE = 16
"""A window's slivers are united and closed group by group above this many
(measure.union_local, measure.buffer_rings): one GEOS call for hundreds of small separate
polygons took longer than their number."""

GROWTHS = 1
"""How many times a tile's window is grown (its halo doubled) for a part too near its edge,
before the tile takes its parts from one window over the whole paper, which every such tile
shares: a part as long as the design (a border, a line drawing) would otherwise have each
tile it crosses measure the whole paper."""

EARLY = 0.5
"""The share of the tiles whose first windows are unsure (at least two) from which the whole
paper is measured at once, before any window is grown: thin parts that run across the design
(a lattice whose webs are all too thin) leave every tile unsure, and each would grow its
window and then take its parts from the whole paper anyway, so tiles and growth cost about
as much again as the whole paper (review-b's lattice of 8,000 holes: 65.6 s against 36.5 s).
Half, not a quarter: a design of long strips that grown windows do measure (columns of
holes, test_a_local_edit_measures_only_the_windows_it_changed) has from a quarter to half of
its first windows unsure, and measured whole it would be measured whole again after any
local edit. No example scene has an unsure first window. The first windows decide, so the
decision depends only on the geometry: a cold check and one that reuses remembered windows
take the same path."""

SLACK = 1e-6
"""How far (mm) past its tile a tile reports a part whose box's corner lies there (`_once`)."""

CHUNK = 256
"""Edges of the paper's exterior in a run whose box a window is tested against (`_Paper`)."""

KEEP = 2048
"""Windows remembered (least recently used dropped first)."""

KEEP_POINTS = 2_000_000
"""Vertices of the pieces and thin parts remembered in all windows, at most (a window's
pieces of the erosion are most of its paper)."""


@dataclass(frozen=True)
class Window:
    """What one window of a tile measured."""

    pieces: list[Polygon]  # the pieces of its erosion
    parts: list[ThinPart] | None  # the tile's thin parts, None when one was not `_inside`
    pairs: frozenset[tuple[int, int]]  # pieces whose being one piece would change `parts`
    points: int  # vertices held


_memo: OrderedDict[bytes, Window] = OrderedDict()
_held = [0]


def clear() -> None:
    """Forget every remembered window (tests, and a process that wants its memory back)."""
    _memo.clear()
    _held[0] = 0


def _remember(key: bytes, found: Window) -> None:
    _memo[key] = found
    _held[0] += found.points
    while len(_memo) > KEEP or _held[0] > KEEP_POINTS:
        _held[0] -= _memo.popitem(last=False)[1].points


def thin_paper(
    polygon: Polygon,
    r: float,
    backend: str,
    keep: Callable[[ThinPart], bool],
    tips: float,
    rule: str,
) -> list[ThinPart]:
    """`thin_parts(polygon, r, backend, keep, tips=tips)`, tile by tile.

    `rule` names what `keep` keeps (the rule and its limit), for the memory's key."""
    if polygon.is_empty:
        return []
    x0, y0, x1, y1 = polygon.bounds
    polygon = shapely.normalize(polygon)  # its rings in a canonical order and orientation
    salt = struct.pack("<3d", r, tips, TILE) + f"{backend} {rule}".encode()
    halo = max(HALO, 8 * r)
    # no tile from the paper's upper or right edge on: a part's box starts before it
    cells = [
        (i, j)
        for j in range(max(1, math.ceil((y1 - y0) / TILE)))
        for i in range(max(1, math.ceil((x1 - x0) / TILE)))
    ]
    first: dict[tuple[int, int], tuple[tuple, Window]] = {}
    polygon = _Paper(polygon)
    eps = max(20 * GRID, 0.02 * r)
    # every part's box, less its margin (_inside), lies in the paper's box
    margin = math.hypot(x1 - x0, y1 - y0) + 3 * r + 6 * eps + 1.0
    unsure = 0
    for cell in cells:
        got = _window(polygon, cell, halo, salt, r, backend, keep, tips, None)
        if got is not None:
            first[cell] = got
            unsure += got[1].parts is None
            if unsure >= max(2, EARLY * len(cells)):
                # thin parts run across the design: the whole paper at once is the cheaper way
                return _sorted(_whole(polygon, margin, salt, r, backend, keep, tips).parts)
    classes: _Classes | None = None
    found: list[tuple[tuple[int, int], ThinPart]] = []
    whole: Window | None = None
    sure: dict[tuple[int, int], tuple] = {}  # the tiles measured in a window: its frame
    for cell, (frame, w) in first.items():
        if whole is not None and (w.parts is None or w.pairs):
            # the whole paper is measured already: its parts are this tile's, at no cost
            found.extend((cell, t) for t in whole.parts if _owned(t, cell, polygon.origin))
            continue
        reach = halo
        for step in range(GROWTHS + 1):
            if w.pairs:
                classes = classes or _Classes(first)
                labels = classes.labels(w.pieces)
                if any(labels[i] == labels[j] for i, j in w.pairs):
                    got = _window(polygon, cell, reach, salt, r, backend, keep, tips, labels)
                    frame, w = got if got is not None else (frame, w)
            if w.parts is not None or step == GROWTHS:
                break
            reach *= 2
            got = _window(polygon, cell, reach, salt, r, backend, keep, tips, None)
            if got is not None:  # always: the larger window holds the smaller one's paper
                frame, w = got
        if w.parts is None:
            # a part longer than the windows: the tile's parts are the whole paper's
            if whole is None:
                whole = _whole(polygon, margin, salt, r, backend, keep, tips)
            found.extend((cell, t) for t in whole.parts if _owned(t, cell, polygon.origin))
        else:
            sure[cell] = frame
            found.extend((cell, t) for t in w.parts)
    if whole is not None and whole.parts:
        fell = set(first) - set(sure)
        found.extend(_unseen(whole.parts, sure, fell, polygon.origin, 3 * r + 6 * eps))
    return _sorted(_once(found, polygon.origin))


def _sorted(parts: list[ThinPart]) -> list[ThinPart]:
    """`parts` in the order of their locations, row by row."""
    return sorted(parts, key=lambda t: (round(t.location[1], 6), round(t.location[0], 6)))


def _whole(
    polygon: _Paper,
    margin: float,
    salt: bytes,
    r: float,
    backend: str,
    keep: Callable[[ThinPart], bool],
    tips: float,
) -> Window:
    """The window over the whole paper (its box grown by `margin`), measured or remembered."""
    got = _window(polygon, None, margin, salt, r, backend, keep, tips, None)
    whole = got[1] if got is not None else Window([], [], frozenset(), 0)
    if whole.parts is None:
        raise GeometryFailure("the strip rule found a part too long for the whole paper")
    return whole


def _unseen(
    parts: list[ThinPart],
    sure: dict[tuple[int, int], tuple],
    fell: set[tuple[int, int]],
    origin: tuple,
    base: float,
) -> list[tuple[tuple[int, int], ThinPart]]:
    """The parts of the whole paper that no tile reported: those whose tiles (`_owned`)
    neither took their parts from the whole paper (`fell`) nor were measured in a window
    that holds them more than `base` inside (`sure`: the tile's window).

    The corner of a part's box need not lie near the part (an arc, a spiral), so the window
    of its tile may see nothing of it and report nothing, while the tiles the part crosses,
    which took their parts from the whole paper, keep only those whose corner lies in them."""
    x0, y0 = origin
    out = []
    for t in parts:
        box = np.asarray([t.polygon.bounds])
        near = [
            (i, j)
            for j in sorted({math.floor((box[0, 1] - y0 + d) / TILE) for d in (-SLACK, SLACK)})
            for i in sorted({math.floor((box[0, 0] - x0 + d) / TILE) for d in (-SLACK, SLACK)})
        ]
        owners = [c for c in near if _owned(t, c, origin)]
        if any(c in fell for c in owners):
            continue
        if any(c in sure and _inside(box, sure[c], base).all() for c in owners):
            continue
        out.append((owners[0] if owners else (-1, -1), t))
    return out


def _owned(t: ThinPart, cell: tuple[int, int], origin: tuple) -> bool:
    """Whether the tile `cell` reports the part `t` (the corner of its box lies in it, or
    within SLACK of it), as _measure picks them."""
    bx, by = t.polygon.bounds[:2]
    x, y = origin[0] + cell[0] * TILE, origin[1] + cell[1] * TILE
    return x - SLACK <= bx < x + TILE + SLACK and y - SLACK <= by < y + TILE + SLACK


def _once(found: list[tuple[tuple[int, int], ThinPart]], origin: tuple) -> list[ThinPart]:
    """The parts of every tile, a part that two tiles both reported kept once.

    Two windows measure a part near the edge between their tiles from different paper, so
    the corner of its box may differ in the last bits between them: each tile reports the
    parts whose corner lies in it or within SLACK of it (`_measure`), and of two such
    reports of one part (the same part: they overlap), the first tile's is kept."""
    x0, y0 = origin
    edge = []
    for k, (_, t) in enumerate(found):
        bx, by = t.polygon.bounds[:2]
        u, v = (bx - x0) / TILE, (by - y0) / TILE
        near = min(abs(u - round(u)), abs(v - round(v))) * TILE <= 2 * SLACK
        if near:
            edge.append(k)
    dropped: set[int] = set()
    if len(edge) > 1:
        polys = np.asarray([found[k][1].polygon for k in edge], dtype=object)
        a, b = shapely.STRtree(polys).query(polys, predicate="intersects")
        for i, j in sorted(zip(a.tolist(), b.tolist(), strict=True)):
            ki, kj = edge[i], edge[j]
            if ki < kj and found[ki][0] != found[kj][0] and ki not in dropped:
                dropped.add(kj)
    return [t for k, (_, t) in enumerate(found) if k not in dropped]


def _window(
    polygon: _Paper,
    cell: tuple[int, int] | None,
    halo: float,
    salt: bytes,
    r: float,
    backend: str,
    keep: Callable[[ThinPart], bool],
    tips: float,
    labels: list[int] | None,
) -> tuple[tuple, Window] | None:
    """The window of `cell` grown by `halo`, measured (or remembered); None when it holds
    no paper. The cell None is the whole paper: its box grown by `halo`, all of it owned."""
    if cell is None:
        i = j = -1
        x0, y0, x1, y1 = polygon.bounds
        core = frame = (x0 - halo, y0 - halo, x1 + halo, y1 + halo)
    else:
        i, j = cell
        x, y = polygon.origin
        core = (x + i * TILE, y + j * TILE, x + (i + 1) * TILE, y + (j + 1) * TILE)
        frame = (core[0] - halo, core[1] - halo, core[2] + halo, core[3] + halo)
    geom = polygon.clip(frame)
    if geom is None:
        return None
    key = hashlib.blake2b(
        salt
        + struct.pack("<2q5d", i, j, *frame, halo)
        + (b"" if labels is None else struct.pack(f"<{len(labels)}q", *labels))
        + shapely.to_wkb(geom),
        digest_size=20,
    ).digest()
    w = _memo.get(key)
    if w is None:
        w = _measure(geom, core, frame, r, backend, keep, tips, labels)
        _remember(key, w)
    else:
        _memo.move_to_end(key)
    return frame, w


def _measure(
    geom,
    core: tuple,
    frame: tuple,
    r: float,
    backend: str,
    keep: Callable[[ThinPart], bool],
    tips: float,
    labels: list[int] | None,
) -> Window:
    """The thin parts of the tile `core`, measured on the paper `geom` of its window."""
    eps = max(20 * GRID, 0.02 * r)  # as in thin_parts
    eroded = offset(geom, -r, backend, RINGS)
    pieces = _wider_than_dust(polygons_of(eroded))
    # a piece that comes near the window's edge may go on outside it
    pbox = shapely.bounds(np.asarray(pieces, dtype=object)) if pieces else np.zeros((0, 4))
    m = r + 4 * eps
    open_ = (
        (pbox[:, 0] < frame[0] + m)
        | (pbox[:, 1] < frame[1] + m)
        | (pbox[:, 2] > frame[2] - m)
        | (pbox[:, 3] > frame[3] - m)
    )
    base = 3 * r + 6 * eps  # see _inside

    def owned(parts: np.ndarray) -> np.ndarray:
        b = shapely.bounds(parts)
        x0, y0, x1, y1 = core[0] - SLACK, core[1] - SLACK, core[2] + SLACK, core[3] + SLACK
        mine = (b[:, 0] >= x0) & (b[:, 0] < x1) & (b[:, 1] >= y0) & (b[:, 1] < y1)
        if not _inside(b[mine], frame, base).all():
            raise _Unsure
        return mine

    pairs: set[tuple[int, int]] = set()
    local = labels if labels is not None else list(range(len(pieces)))
    first: dict[int, int] = {}  # label -> its first piece
    wide: dict[int, bool] = {}  # label -> whether one of its pieces is open
    for k, label in enumerate(local):
        first.setdefault(label, k)
        wide[label] = wide.get(label, False) or bool(open_[k])

    def noted(t: ThinPart) -> bool:
        if len(t.pieces) == 1 and t.contacts <= 1:
            b = np.asarray([t.polygon.bounds])
            diag = float(np.hypot(b[0, 2] - b[0, 0], b[0, 3] - b[0, 1]))
            if diag + 4 * eps > tips and not _inside(b, frame, base + diag).all():
                raise _Unsure
        # the open pieces of labels a part meets: were they one, it would be classified anew
        ends = sorted(first[label] for label in t.pieces if wide[label])
        pairs.update((a, b) for n, a in enumerate(ends) for b in ends[n + 1 :])
        return keep(t)

    inside = (frame[0] + 2 * r + 2 * eps, frame[1] + 2 * r + 2 * eps)
    inside += (frame[2] - 2 * r - 2 * eps, frame[3] - 2 * r - 2 * eps)
    try:
        parts = thin_parts_of(
            geom,
            r,
            eroded,
            pieces,
            backend,
            noted,
            True,
            tips,
            UNITE,
            labels,
            inside,
            owned,
            near=True,
            necks=True,
        )
    except _Unsure:
        return Window(pieces, None, frozenset(), _points(pieces))
    # a waist between two open pieces is one only if they are two pieces of the paper
    # (only pieces of open labels can make one: the whole paper's window has none)
    ends = [k for k in range(len(pieces)) if wide[local[k]]]
    for a, b in waist_pairs([pieces[k] for k in ends], r):
        a, b = ends[a], ends[b]
        if local[a] != local[b]:
            pairs.add((first[local[a]], first[local[b]]))
    points = _points(pieces) + _points([t.polygon for t in parts])
    return Window(pieces, parts, frozenset(pairs), points)


class _Unsure(Exception):
    """A part of the tile lies too near its window's edge to be measured in it."""


def _points(geoms: list) -> int:
    return int(np.sum(shapely.get_num_coordinates(np.asarray(geoms, dtype=object)))) if geoms else 0


def _inside(b: np.ndarray, frame: tuple, margin: float) -> np.ndarray:
    """Which boxes (rows) lie more than `margin` inside the window `frame`.

    A part 3 r + 6 eps inside is measured in the window as the whole paper would measure
    it: the part itself (the opening is the paper's beyond 2r + eps of the edge), the
    pieces' edges within r + 3 eps of it, the sides within 2.5 r + eps it is measured
    across. A part that meets one piece once and is long enough to have its reach measured
    (measure._classify) needs its diagonal more: the nearest piece's edge from each of its
    points lies no further than r + 3 eps plus that."""
    return (
        (b[:, 0] - margin > frame[0])
        & (b[:, 1] - margin > frame[1])
        & (b[:, 2] + margin < frame[2])
        & (b[:, 3] + margin < frame[3])
    )


class _Paper:
    """A polygon, clipped to windows."""

    def __init__(self, polygon: Polygon):
        self.bounds = polygon.bounds
        self.origin = polygon.bounds[:2]
        self.exterior = polygon.exterior
        self.holes = np.asarray(polygon.interiors, dtype=object)
        self.boxes = shapely.bounds(self.holes) if len(self.holes) else np.zeros((0, 4))
        # the boxes of the exterior's runs of CHUNK edges: a window that none of them meets
        # lies inside or outside the exterior, and is clipped without it
        xy = shapely.get_coordinates(self.exterior)
        starts = np.arange(0, len(xy) - 1, CHUNK)
        last = xy[np.minimum(starts + CHUNK, len(xy) - 1)]
        lo = np.minimum(np.minimum.reduceat(xy, starts), last)
        hi = np.maximum(np.maximum.reduceat(xy, starts), last)
        self.runs = np.hstack([lo, hi])
        self.fill = Polygon(self.exterior)
        shapely.prepare(self.fill)
        x0, y0, x1, y1 = self.bounds
        self.frame = shapely.get_exterior_ring(box(x0 - 1.0, y0 - 1.0, x1 + 1.0, y1 + 1.0))

    def clip(self, frame: tuple) -> BaseGeometry | None:
        """The polygon within the box `frame`, in a canonical form (normalized, off the
        grid: a tile is measured in floating point), or None when that is empty.

        GEOS's rectangle clipping treats each edge on its own, so the result depends only on
        the rings that meet the box, as they are there; the rare invalid result (a ring
        touching the box's side) is made valid."""
        x0, y0, x1, y1 = frame
        b = self.boxes
        near = (b[:, 0] <= x1) & (b[:, 2] >= x0) & (b[:, 1] <= y1) & (b[:, 3] >= y0)
        e = self.runs
        exterior = self.exterior
        if not ((e[:, 0] <= x1) & (e[:, 2] >= x0) & (e[:, 1] <= y1) & (e[:, 3] >= y0)).any():
            # the window lies inside the exterior (or outside it, and holds no paper): the
            # clipped shell is the window's box either way, made from a box round the paper
            if not shapely.contains_xy(self.fill, x0, y0):
                return None
            exterior = self.frame
        poly = shapely.polygons(exterior, self.holes[near]) if near.any() else Polygon(exterior)
        geom = shapely.clip_by_rect(poly, x0, y0, x1, y1)
        if not geom.is_valid:
            geom = shapely.make_valid(geom)
        paper = polygons_of(geom)
        if not paper:
            return None
        return shapely.normalize(paper[0] if len(paper) == 1 else shapely.multipolygons(paper))


class _Classes:
    """Which pieces of the windows are one piece of the paper: those that overlap, joined."""

    def __init__(self, first: dict[tuple[int, int], tuple[tuple, Window]]):
        pieces = [p for cell in sorted(first) for p in first[cell][1].pieces]
        self.pieces = np.asarray(pieces, dtype=object)
        self.tree = shapely.STRtree(self.pieces)
        a, b = self.tree.query(self.pieces, predicate="intersects")
        self.label = components(len(pieces), a, b)[1]

    def labels(self, pieces: list[Polygon]) -> list[int]:
        """Labels 0.. of `pieces` (of one window): the same for pieces of one piece of the
        paper, numbered in the order of their first piece."""
        ids = []
        arr = np.asarray(pieces, dtype=object)
        which, k = self.tree.query(arr, predicate="intersects")
        for n in range(len(pieces)):
            mine = k[which == n]
            ids.append(int(self.label[mine].min()) if len(mine) else -1 - n)
        rank: dict[int, int] = {}
        return [rank.setdefault(x, len(rank)) for x in ids]
