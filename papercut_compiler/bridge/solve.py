"""Join pieces of paper into one with the fewest, shortest bridges (a minimum spanning tree).

Candidates (candidates.py) are tried shortest first, Kruskal's way: a candidate that joins two
parts not yet joined is built and tested, and kept when it passes. A bridge is a rectangle
`width` wide along the candidate's segment, reaching past both ends into the paper and cut
there by the outlines (so its ends follow them and its sides stay parallel); what it adds is
the part of that rectangle outside the paper that holds the segment. It is kept only when

- it meets both outlines near square (at least 60 degrees) with paper across its whole width,
- it stays `clearance` (the material's min_web and min_hole) away from all other paper and
  from the bridges already placed, so it leaves no slit or thin web beside it,
- it does not cross the `avoid` region.

A shortest line that fails is replaced by rays along the outline's normals of both pieces. With
`count` above 1 each island gets more bridges, spread around it (in the stencil style, also
an island one bridge cannot hold: `needs_two`). Deterministic: candidates are sorted by length
and position, and nothing is random.

Before the one-by-one loop, the candidates go in rounds (`_bulk_tree`, `_bulk_pools`): each
round takes Kruskal's forest of the best untried candidates across the parts still apart and
builds it at once (bulk.py), the exact build taking only what the fast tests leave undecided.
The symmetric option keeps to the loop (each bridge is built with its images).
"""

from __future__ import annotations

import heapq
import math
from collections.abc import Callable
from dataclasses import dataclass, field
from typing import TYPE_CHECKING

import numpy as np

from .candidates import Candidate, centred, pair_lines, rays, rays_many, samples_many
from .paper import PaperIndex

if TYPE_CHECKING:
    from shapely.geometry import Polygon
    from shapely.geometry.base import BaseGeometry

SQUARE = 0.5
"""A bridge meets an outline at 60 degrees or more: |cos| of its angle with the outline."""

HOLD = 4000.0
"""The stencil style's rule (`needs_two`): one bridge holds an island while its area times
its lever over the bridge's width is at most HOLD times the square of the material's thinnest
paper: 1,000 mm² for the default 0.5 mm card. The counters of letters up to about 24 mm keep
one bridge each; an O of 36 mm (Vera), or a counter long for its width, gets two."""

BULK_ROUNDS = 3
"""Rounds of the bulk build: each takes, for the parts still apart, the next shortest lines."""

POOL_ROUNDS = 12
"""Rounds of the bulk build in the directed styles: each takes every unjoined island's next
ray (rays from neighbouring points along an outline often fail together, at a corner)."""

LONG = 2.0
"""The stencil style tries a vertical or horizontal bridge longer than LONG times an island's
shortest way out (plus two widths) only after the bridges along the outline's normals."""

REASONS = {
    "paper": "every way across meets other paper first",
    "clearance": "every bridge there comes within {clearance:g} mm of other paper or another bridge (min_web, min_hole)",
    "square": "no bridge meets both outlines near square",
    "narrow": "the island is too narrow to hold a bridge {width:g} mm wide",
    "avoid": "every bridge there crosses the `avoid` region",
    "none": "no other paper lies within reach{direction}",
}


@dataclass(frozen=True)
class Options:
    width: float
    clearance: float
    style: str = "shortest"  # or "stencil"
    count: int = 1
    angle: float | None = None  # degrees; bridges run along it (either way)
    avoid: BaseGeometry | None = None
    symmetric: bool = False  # repeat each bridge by the design's rotations and mirrors
    tolerance: float = 0.02  # the scene's chord tolerance: how far a symmetric outline may stray
    # stencil: area x lever / width (mm²) one bridge holds; None: no limit
    hold: float | None = None


@dataclass(frozen=True)
class Bridge:
    """One bridge: from `a` on piece `i` to `b` on piece `j`, the paper it adds."""

    i: int
    j: int
    a: tuple[float, float]
    b: tuple[float, float]
    width: float
    polygon: Polygon  # the bridge, overlapping the paper it joins at both ends
    area: float  # the paper it adds

    @property
    def length(self) -> float:
        return math.dist(self.a, self.b)

    @property
    def middle(self) -> tuple[float, float]:
        return ((self.a[0] + self.b[0]) / 2, (self.a[1] + self.b[1]) / 2)

    @property
    def angle(self) -> float:
        """Its direction in degrees, 0 to 180 (0 is horizontal)."""
        return math.degrees(math.atan2(self.b[1] - self.a[1], self.b[0] - self.a[0])) % 180.0


@dataclass
class Stranded:
    """A piece no bridge could join, and why."""

    piece: int
    polygon: Polygon
    reason: str


@dataclass
class Plan:
    pieces: list[Polygon]
    bridges: list[Bridge] = field(default_factory=list)
    stranded: list[Stranded] = field(default_factory=list)
    symmetry: str = "none"  # what `symmetric` found: cyclic 8, dihedral 6, mirror, none
    refused: dict[str, int] = field(default_factory=dict)  # candidates refused, by reason

    def geometry(self) -> BaseGeometry:
        """The pieces and the bridges, unioned."""
        import shapely

        from ..regions import GRID, union_parts

        if not self.bridges:
            return union_parts(self.pieces)
        return shapely.union_all([*self.pieces, *(b.polygon for b in self.bridges)], grid_size=GRID)


class _Sets:
    def __init__(self, n: int):
        self.parent = list(range(n))

    def find(self, x: int) -> int:
        while self.parent[x] != x:
            self.parent[x] = self.parent[self.parent[x]]
            x = self.parent[x]
        return x

    def join(self, x: int, y: int) -> bool:
        rx, ry = self.find(x), self.find(y)
        if rx == ry:
            return False
        self.parent[max(rx, ry)] = min(rx, ry)
        return True


class _Builder:
    """Builds and tests bridges on one PaperIndex, remembering those placed."""

    def __init__(self, index: PaperIndex, options: Options):
        import shapely

        self.index = index
        self.o = options
        self.placed: list[Bridge] = []
        self._bounds: np.ndarray | None = None  # of the bridges placed, made when needed
        self.avoid = options.avoid
        if self.avoid is not None:
            shapely.prepare(self.avoid)

    def build(self, c: Candidate) -> Bridge | str:
        """The bridge along candidate `c`, or the reason it fails (a key of REASONS)."""
        got = self._build(c, defer=False)
        return got if isinstance(got, str) else got[0]

    def _build(self, c: Candidate, defer: bool) -> str | tuple[Bridge, Callable[[], bool] | None]:
        """`build`, the reason or (the bridge, None). With `defer`, the slit test
        (`_leaves_slit`, the costly one) is left to the caller when the answer would turn on
        it alone: (the bridge, a function telling whether a slit refuses it, as "clearance").

        The tests run in an order that gives the same answer as slit, then avoid, then the
        bridges placed (`_near_placed`): one near a bridge placed and clear of `avoid` is
        refused for its clearance whatever the slit test says, so that test is skipped."""
        import shapely
        from shapely.geometry import Point, Polygon

        from ..regions import GRID, polygons_of
        from .bulk import depths

        w, clear = self.o.width, self.o.clearance
        a, b = np.asarray(c.a), np.asarray(c.b)
        length = float(np.hypot(*(b - a)))
        if length < 1e-9:
            return "paper"
        d = (b - a) / length
        n = np.array([-d[1], d[0]])
        # both ends at once (each row is measured on its own, as one end alone would be)
        pts, owners = np.stack([a, b]), np.array([c.i, c.j])
        for t in self.index.tangents(pts, owners, w / 2):
            if abs(float(t @ d)) > SQUARE:
                return "square"
        h = w / 2
        outs = np.stack([-d, d])
        deep = depths(self.index, pts, owners, outs, np.stack([n, n]), h)
        if not np.isfinite(deep).all():
            return "narrow"
        p0, p1 = (p + (float(e) + 0.02 * w) * out for p, e, out in zip(pts, deep, outs, strict=True))
        rect = Polygon([p0 + h * n, p1 + h * n, p1 - h * n, p0 - h * n])
        x0, y0, x1, y1 = rect.bounds
        m = 3 * clear + w
        local = self.index.local((x0 - 2 * m, y0 - 2 * m, x1 + 2 * m, y1 + 2 * m))
        if c.i not in local or c.j not in local:
            return "paper"
        paper = shapely.union_all(list(local.values()), grid_size=GRID)
        mid = Point((a + b) / 2)
        if paper.intersects(mid):
            return "paper"
        free = [
            g
            for g in polygons_of(shapely.difference(rect, paper, grid_size=GRID))
            if g.distance(mid) < 1e-6
        ]
        if not free:
            return "paper"
        corridor = max(free, key=lambda g: g.area)
        for k, g in local.items():
            if k not in (c.i, c.j) and shapely.distance(corridor, g) < clear:
                return "clearance"
        crossed = self.avoid is not None and self.avoid.intersects(corridor)
        if not crossed and self._near_placed(corridor):
            return "clearance"

        def slit() -> bool:
            return self._leaves_slit(corridor, paper, (x0 - m, y0 - m, x1 + m, y1 + m))

        if crossed:
            return "clearance" if slit() else "avoid"
        if not defer and slit():
            return "clearance"
        # overlap the ends' paper, so that the union joins them whatever the rounding (the
        # corridor's ends follow the outlines only to the grid: grown by a few grid steps)
        ends_paper = [shapely.intersection(rect, local[k], grid_size=GRID) for k in (c.i, c.j)]
        grown = shapely.buffer(corridor, 3 * GRID, quad_segs=1, join_style="mitre")
        joined = shapely.union_all([grown, *ends_paper], grid_size=GRID)
        polygon = max(
            (g for g in polygons_of(joined) if g.distance(mid) < 1e-6), key=lambda g: g.area
        )
        return Bridge(c.i, c.j, c.a, c.b, w, polygon, corridor.area), slit if defer else None

    def _leaves_slit(self, corridor, paper, bounds) -> bool:
        """Whether a part of the hole narrower than the clearance that the hole rule would
        report (a wedge beside the bridge, or a neck it pinches off) lies by the bridge.
        Measured by the manufacturability code in a window around it; a thin part the window
        cuts off is not counted. (A thin part there before counts too: which ones the bridge
        made cannot be told inside the window, and another place is usually free.)"""
        import shapely
        from shapely.geometry import box

        from ..manufacture.measure import thin_parts
        from ..manufacture.rules import _counts
        from ..regions import GRID

        r = self.o.clearance / 2
        frame = box(*bounds)
        after = shapely.difference(
            shapely.difference(frame, paper, grid_size=GRID), corridor, grid_size=GRID
        )
        if not self._may_be_thin(after, corridor, frame, r):
            return False
        keep = lambda t: _counts(t, 2 * r)  # noqa: E731
        new = [
            t.polygon
            for t in thin_parts(after, r, keep=keep)
            if t.polygon.distance(frame.exterior) > 10 * GRID
        ]
        return bool(new)

    @staticmethod
    def _may_be_thin(after, corridor, frame, r: float) -> bool:
        """A cheap test that finds every place `_leaves_slit` may report (and some more): by a
        part of the hole beside the bridge, something narrower than 2r that an opening
        removes, or a neck (the part erodes into several pieces)."""
        import shapely

        from ..regions import GRID, polygons_of

        for g in polygons_of(after):
            if g.distance(corridor) > 10 * GRID:
                continue
            eroded = shapely.buffer(g, -r, quad_segs=4)
            inner = [e for e in polygons_of(eroded) if e.distance(frame.exterior) > 2 * r]
            if len(polygons_of(eroded)) > 1 and inner:
                return True  # a neck, unless the window's edge made the pieces
            opened = shapely.buffer(eroded, r + 20 * GRID, quad_segs=4)
            for part in polygons_of(shapely.difference(g, opened)):
                if part.area < (100 * GRID) ** 2 or part.distance(corridor) > 2 * r:
                    continue
                if part.distance(frame.exterior) < 10 * GRID:
                    continue
                pts = shapely.points(shapely.get_coordinates(part))
                if opened.is_empty or float(np.max(shapely.distance(pts, opened))) > 1.5 * r:
                    return True  # longer than the tip of a corner
        return False

    def _near_placed(self, corridor) -> bool:
        import shapely

        if not self.placed:
            return False
        x0, y0, x1, y1 = corridor.bounds
        c = self.o.clearance
        if self._bounds is None:
            self._bounds = shapely.bounds(np.array([b.polygon for b in self.placed], dtype=object))
        bb = self._bounds
        close = np.flatnonzero(
            (bb[:, 0] <= x1 + c)
            & (bb[:, 2] >= x0 - c)
            & (bb[:, 1] <= y1 + c)
            & (bb[:, 3] >= y0 - c)
        )
        return any(shapely.distance(self.placed[k].polygon, corridor) < c for k in close)

    def place(self, bridge: Bridge) -> None:
        self.placed.append(bridge)
        self._bounds = None

    def forget(self, count: int) -> None:
        """Take back the bridges placed after the first `count`."""
        del self.placed[count:]
        self._bounds = None

    def orbit(self, c: Candidate, maps: list) -> list[Bridge] | str:
        """The bridge along `c` and its images under `maps`, all placed; or the reason one
        fails (and none is placed). An image that falls on a bridge already in the orbit (a
        bridge through the centre, or on a mirror line) is the same bridge.

        The slit tests are left to the end (`_build`'s `defer`): an orbit is mostly refused
        because an image comes within the clearance of the bridge, and then whether one of
        them leaves a slit does not change the answer ("clearance" either way)."""
        from .symmetry import apply

        start = len(self.placed)
        got = self._build(c, defer=True)
        if isinstance(got, str):
            return got
        self.place(got[0])
        slits = [got[1]]

        def refused(why: str) -> str:
            """The orbit's answer when a build fails for `why`: "clearance" if a bridge built
            before it leaves a slit (the first refusal, had the slits been tested in turn)."""
            self.forget(start)
            if why != "clearance" and any(s() for s in slits if s is not None):
                return "clearance"
            return why

        ends = np.array([c.a, c.b], float)
        seen = _distinct(np.stack([ends, *(apply(m, ends) for m in maps)]))
        # the nearest images are built first: they are the ones that collide with this bridge,
        # so an orbit that fails is refused after a build or two instead of dozens; the orbit
        # is then placed in its maps' order, as if built in that order
        middle = ends.mean(axis=0)
        near = sorted(
            range(1, len(seen)), key=lambda k: float(np.linalg.norm(seen[k].mean(axis=0) - middle))
        )
        built: dict[int, Bridge] = {}
        for k in near:
            i, j = self.index.owners(seen[k])
            (ax, ay), (bx, by) = seen[k]
            other = self._build(
                Candidate(c.length, int(i), int(j), (float(ax), float(ay)), (float(bx), float(by))),
                defer=True,
            )
            if isinstance(other, str):
                return refused(other)
            self.place(other[0])
            slits.append(other[1])
            built[k] = other[0]
        if any(s() for s in slits if s is not None):
            return refused("clearance")
        self.forget(start + 1)
        for k in sorted(built):
            self.place(built[k])
        return self.placed[start:]


def _distinct(images: np.ndarray) -> list[np.ndarray]:
    """The segments (k x 2 x 2) that are not an earlier one kept, either way round (within
    np.allclose's tolerance, atol 1e-6), in their order."""
    m = len(images)
    flat = images.reshape(m, 4)
    back = images[:, ::-1].reshape(m, 4)
    room = 1e-6 + 1e-5 * np.abs(flat)  # np.allclose(x, e): |x - e| <= atol + rtol |e|
    same = np.all(np.abs(flat[:, None, :] - flat[None, :, :]) <= room[None, :, :], axis=2)
    same |= np.all(np.abs(back[:, None, :] - flat[None, :, :]) <= room[None, :, :], axis=2)
    kept = np.zeros(m, bool)
    for k in range(m):
        kept[k] = not np.any(same[k, :k] & kept[:k])
    return [images[k] for k in np.flatnonzero(kept)]


def _directions(options: Options) -> list[np.ndarray] | None:
    """The ray directions a style allows: None for normals (shortest), else unit vectors."""
    if options.angle is not None:
        t = math.radians(options.angle)
        d = np.array([math.cos(t), math.sin(t)])
        return [np.stack([d, -d])]
    if options.style == "stencil":
        return [np.array([[0.0, 1.0], [0.0, -1.0]]), np.array([[1.0, 0.0], [-1.0, 0.0]])]
    return None


def plan_bridges(pieces: list[Polygon], options: Options) -> Plan:
    """Bridges that join `pieces` (largest first; piece 0 is the paper the rest hangs from).

    With `symmetric`, the design's symmetry group is tried first and then its subgroups,
    largest first (symmetry.py), until one bridges every island: a group whose repeated
    bridges collide gives way to a smaller one (only while some bridge was refused for its
    clearance: other refusals do not depend on the group). When none does, the plan of the
    first says why."""
    if len(pieces) < 2:
        return Plan(list(pieces))
    index = PaperIndex(list(pieces))
    if not options.symmetric:
        return _plan(index, options, [], "none")
    from .symmetry import symmetry_groups

    first: Plan | None = None
    for maps, name in symmetry_groups(index, 2.5 * options.tolerance, options.count):
        plan = _plan(index, options, maps, name)
        if not plan.stranded:
            return plan
        first = first or plan
        if "clearance" not in plan.refused:
            break  # no bridge met another: a smaller group would fail the same way
    return first if first is not None else _plan(index, options, [], "none")


def _plan(index: PaperIndex, options: Options, maps: list, symmetry: str) -> Plan:
    """One attempt of plan_bridges, each bridge repeated by `maps`."""
    import shapely

    plan = Plan(list(index.pieces), symmetry=symmetry)
    n = len(plan.pieces)
    builder = _Builder(index, options)
    sets = _Sets(n)
    arr = np.array(plan.pieces, dtype=object)
    x0, y0, x1, y1 = shapely.total_bounds(arr)
    diagonal = float(np.hypot(x1 - x0, y1 - y0))
    # rays reach a few times as far as the piece's nearest neighbour: enough for every
    # alternative worth building, and a ray across the whole design costs a query per segment
    near = np.minimum(index.nearest(2 * options.width), diagonal)
    reaches = np.minimum(diagonal, 4 * near + 10 * options.width)
    directions = _directions(options)
    failures: dict[int, dict[str, int]] = {}
    reasons: dict[str, int] = {}

    def fail(c: Candidate, why: str) -> None:
        for k in (c.i, c.j):
            failures.setdefault(k, {}).setdefault(why, 0)
            failures[k][why] += 1
        reasons[why] = reasons.get(why, 0) + 1

    pools: dict[int, list[tuple[int, Candidate]]] = {}

    if directions is not None and options.angle is None:  # stencil: one orientation a glyph
        pools.update(_stencil_pools(index, options, reaches, directions))

    def pool(k: int) -> list[tuple[int, Candidate]]:
        """(tier, candidate) from piece k's outline, best first (made when first needed)."""
        if k not in pools:
            if directions is None:
                pools[k] = [(0, c) for c in rays(index, k, options.width, float(reaches[k]))]
            else:
                pools[k] = _directed_pool(index, k, options, float(reaches[k]), directions)
        return pools[k]

    # (tier, length, position, order made, candidate): equal keys never compare candidates
    heap: list[tuple] = []
    made = iter(range(1 << 62))
    joined = 1
    if directions is None:
        pairs, ends, rings = pair_lines(index, options.width)
        if not maps:
            tried = np.zeros(len(pairs), bool)
            for _ in range(BULK_ROUNDS):
                joins = _bulk_tree(builder, sets, index, (pairs, ends, rings), tried, fail)
                joined += joins
                if joins == 0 or joined == n:
                    break
            apart = np.array([sets.find(int(a)) != sets.find(int(b)) for a, b in pairs], bool)
            pairs, ends, rings = pairs[apart], ends[apart], rings[apart]
        first = centred(index, pairs, ends, rings, options.width)
        heap = [(0, round(c.length, 9), c.a, next(made), c) for c in first]
    else:
        heap = sorted(
            (t, round(c.length, 9), c.a, next(made), c) for k in range(1, n) for t, c in pool(k)
        )
        if not maps:
            done = _bulk_pools(builder, sets, heap, fail)
            joined += done[0]
            heap = [
                e for e in heap if e[3] not in done[1] and sets.find(e[-1].i) != sets.find(e[-1].j)
            ]
    heapq.heapify(heap)
    expanded: set[int] = set()
    while heap and joined < n:
        c = heapq.heappop(heap)[-1]
        if sets.find(c.i) == sets.find(c.j):
            continue
        got = builder.orbit(c, maps)
        if isinstance(got, str):
            fail(c, got)
            for k in (c.i, c.j):
                if k not in expanded and directions is None:
                    expanded.add(k)
                    for t, alt in pool(k):
                        heapq.heappush(heap, (t, round(alt.length, 9), alt.a, next(made), alt))
            continue
        for b in got:
            joined += sets.join(b.i, b.j)
    if options.count > 1 or (options.style == "stencil" and options.hold is not None):
        _extra_bridges(plan, builder, pool, options, maps)
    plan.bridges = list(builder.placed)
    plan.refused = reasons
    root = sets.find(0)
    for k in range(1, n):
        if sets.find(k) != root:
            counts = failures.get(k, {})
            why = min(counts, key=lambda r: (-counts[r], r)) if counts else "none"
            plan.stranded.append(Stranded(k, plan.pieces[k], _reason(why, options)))
    return plan


def _bulk_tree(
    builder: _Builder,
    sets: _Sets,
    index: PaperIndex,
    lines: tuple[np.ndarray, np.ndarray, np.ndarray],
    tried: np.ndarray,
    fail: Callable[[Candidate, str], None],
) -> int:
    """Kruskal's tree over the shortest lines between neighbours (shortest first) not `tried`
    yet, across the parts `sets` has not joined, built in one round (`_round`). Marks the
    lines tried; returns the joins made. `lines`: pair_lines' pairs, ends and rings."""
    pairs, ends, rings = lines
    if len(pairs) == 0:
        return 0
    length = np.round(np.hypot(*(ends[:, 1] - ends[:, 0]).T), 9)
    order = np.lexsort((ends[:, 0, 1], ends[:, 0, 0], pairs[:, 1], pairs[:, 0], length))
    trial = _Sets(len(index.pieces))
    trial.parent = [sets.find(k) for k in range(len(index.pieces))]
    tree = np.array(
        [
            k
            for k in order.tolist()
            if not tried[k] and trial.join(int(pairs[k, 0]), int(pairs[k, 1]))
        ],
        int,
    )
    if len(tree) == 0:
        return 0
    tried[tree] = True
    return _round(
        builder, sets, centred(index, pairs[tree], ends[tree], rings[tree], builder.o.width), fail
    )


def _bulk_pools(builder: _Builder, sets: _Sets, entries: list[tuple], fail) -> tuple[int, set[int]]:
    """The directed styles' candidates (heap entries, best first) in bulk rounds: each round
    takes every unjoined island's best candidate not tried yet, keeps Kruskal's forest of
    them over the parts still apart, and builds it (`_round`). Returns the joins made and
    the entries tried (by their order-made number)."""
    mine: dict[int, list[tuple]] = {}
    for e in entries:
        mine.setdefault(e[-1].i, []).append(e)
    at = dict.fromkeys(mine, 0)
    tried: set[int] = set()
    joins = 0
    for _ in range(POOL_ROUNDS):
        root = sets.find(0)
        picks = []
        for k in sorted(mine):
            if sets.find(k) == root:
                continue
            row = mine[k]
            while at[k] < len(row) and sets.find(row[at[k]][-1].i) == sets.find(row[at[k]][-1].j):
                at[k] += 1
            if at[k] < len(row):
                picks.append(row[at[k]])
        if not picks:
            break
        trial = _Sets(len(sets.parent))
        trial.parent = [sets.find(k) for k in range(len(sets.parent))]
        tree = [e for e in sorted(picks) if trial.join(e[-1].i, e[-1].j)]
        for e in tree:
            tried.add(e[3])
            at[e[-1].i] += 1
        joins += _round(builder, sets, [e[-1] for e in tree], fail)
    return joins, tried


def _round(builder: _Builder, sets: _Sets, cands: list[Candidate], fail) -> int:
    """Candidates joining parts apart (a forest: no two join the same parts) built at once
    (bulk.py): those accepted are placed, those refused by a test `build` shares are failed,
    and the undecided are built one by one, exactly, after them. Returns the joins made."""
    from .bulk import build_many

    got = build_many(builder, cands)
    joins = 0
    for c, g in zip(cands, got, strict=True):
        if isinstance(g, Bridge):
            builder.place(g)
            joins += sets.join(g.i, g.j)
        elif isinstance(g, str):
            fail(c, g)
    for c, g in zip(cands, got, strict=True):
        if g is None and sets.find(c.i) != sets.find(c.j):
            exact = builder.build(c)
            if isinstance(exact, str):
                fail(c, exact)
            else:
                builder.place(exact)
                joins += sets.join(exact.i, exact.j)
    return joins


def _reason(key: str, options: Options) -> str:
    direction = ""
    if options.angle is not None:
        direction = f" along {options.angle:g} degrees"
    elif options.style == "stencil":
        direction = " vertically or horizontally"
    return REASONS[key].format(
        clearance=options.clearance, width=options.width, direction=direction
    )


def _stencil_pools(index: PaperIndex, options: Options, reaches, directions) -> dict:
    """The stencil style's candidates: for each glyph (the hole that holds its counters), the
    orientation (vertical or horizontal) whose shortest rays are shortest in sum over its
    counters is tier 0 for all of them, so a glyph's bridges run one way and cross its
    thinnest strokes; the other orientation is tier 1, rays along the normals tier 2. A
    vertical or horizontal ray more than LONG times the island's shortest way out (plus two
    widths) is tier 3: a long bridge across a letter reads as a stroke, not a stencil's cut."""
    import shapely

    n = len(index.pieces)
    islands = np.arange(1, n)
    samples = samples_many(index, islands, options.width / 2)  # the same for every direction
    cast = [
        rays_many(index, islands, options.width, reaches[islands], d, samples) for d in directions
    ]
    normal_rays = rays_many(index, islands, options.width, reaches[islands], samples=samples)
    found = {int(k): [c[q] for c in cast] for q, k in enumerate(islands)}
    glyph: dict[int, object] = {}
    for k in range(1, n):
        inside = index.hole_tree.query(
            shapely.point_on_surface(index.pieces[k]), predicate="within"
        )
        glyph[k] = (
            int(min(inside, key=lambda h: (index.holes[h].area, h))) if len(inside) else ("own", k)
        )
    totals: dict[object, list[float]] = {}
    for k, options_k in found.items():
        best = [o[0].length if o else 1e9 for o in options_k]
        totals[glyph[k]] = [
            a + b for a, b in zip(totals.get(glyph[k], [0.0] * len(best)), best, strict=True)
        ]
    out = {}
    for k, options_k in found.items():
        chosen = min(range(len(options_k)), key=lambda t: (totals[glyph[k]][t], t))
        normals = normal_rays[k - 1]
        shortest = min((c.length for o in (*options_k, normals) for c in o), default=0.0)
        far = LONG * shortest + 2 * options.width  # longer: tried after the normals
        out[k] = [
            ((0 if t == chosen else 1) if c.length <= far else 3, c)
            for t, o in enumerate(options_k)
            for c in o
        ]
        out[k] += [(2, c) for c in normals]
    return out


def _directed_pool(
    index: PaperIndex, k: int, options: Options, reach: float, directions
) -> list[tuple[int, Candidate]]:
    """Rays in the allowed directions, tier 0 for the preferred one. For the stencil style that
    is the orientation (vertical or horizontal) with the shorter shortest ray, so each counter
    is bridged across its thinnest stroke and its bridges run one way, as a stencil font's
    do; the other orientation is tier 1, and (stencil only) rays along the normals tier 2."""
    found = [rays(index, k, options.width, reach, d) for d in directions]
    ranked = sorted((o for o in found if o), key=lambda o: (o[0].length, o[0].a))
    out = [(t, c) for t, o in enumerate(ranked) for c in o]
    if options.angle is None:
        out += [(2, c) for c in rays(index, k, options.width, reach)]
    return out


def needs_two(island: Polygon, at: tuple[float, float], options: Options) -> bool:
    """Whether an island hung from one bridge at `at` swings (the stencil style's rule).

    The island's weight turns it about the bridge: its moment is its area times its lever (the
    distance from the bridge to its farthest point), and the bridge resists in proportion to
    its width. One bridge holds the island while area x lever / width is at most
    `options.hold` (mm²), which grows with the card's stiffness (see `hold_for`)."""
    import shapely

    if options.hold is None:
        return False
    pts = shapely.get_coordinates(island.exterior)
    lever = float(np.max(np.hypot(pts[:, 0] - at[0], pts[:, 1] - at[1])))
    return island.area * lever / options.width > options.hold


def hold_for(min_bridge: float, min_web: float) -> float:
    """The stencil style's `hold` for a material: HOLD times the square of the thinnest paper
    it holds (the larger of min_bridge and min_web). The material has no stiffness of its
    own; a card that needs wider necks is a thicker one, and a card's resistance to bending
    grows with the cube of its thickness while its weight grows with it, so what one bridge
    holds grows with the square."""
    return HOLD * max(min_bridge, min_web, 1e-3) ** 2


def _extra_bridges(plan: Plan, builder: _Builder, pool, options: Options, maps: list) -> None:
    """Up to `count` bridges on every island (in the stencil style, two on an island that one
    bridge cannot hold: `needs_two`), each extra one as far from the island's other bridges
    as it can be (opposite, for two), among those not much longer than its shortest."""
    for k in range(1, len(plan.pieces)):
        mine = [b for b in builder.placed if k in (b.i, b.j)]
        count = options.count
        if options.style == "stencil" and len(mine) == 1 and count < 2:
            b = mine[0]
            if needs_two(plan.pieces[k], b.a if b.i == k else b.b, options):
                count = 2
        if len(mine) >= count:
            continue
        found = [c for t, c in pool(k) if t == min(t for t, _ in pool(k))] if pool(k) else []
        if not found:
            continue
        limit = 1.5 * min(c.length for c in found) + builder.o.width
        found = [c for c in found if c.length <= limit]
        while len(mine) < count:
            ends = [b.a if b.i == k else b.b for b in mine]

            def apart(c: Candidate, ends=ends) -> float:
                return min((math.dist(c.a, e) for e in ends), default=0.0)

            step = builder.o.width
            order = sorted(found, key=lambda c: (-round(apart(c) / step), round(c.length, 9), c))
            placed = False
            for c in order:
                if apart(c) < 2 * step:
                    break  # the rest are no further apart: this island is done
                got = builder.orbit(c, maps)
                if not isinstance(got, str):
                    mine.append(got[0])
                    placed = True
                    break
            if not placed:
                break


def bridge_holes(holes: BaseGeometry, options: Options) -> tuple[BaseGeometry, Plan]:
    """Holes whose islands are joined to the paper around them: the bridges are cut out of
    the holes. (The paper is planned as a frame around the holes with them cut out.)"""
    import shapely
    from shapely.geometry import box

    from ..regions import GRID, polygons_of

    if all(not p.interiors for p in polygons_of(holes)):
        return holes, Plan([])
    margin = 2 * options.width + options.clearance + 1.0
    x0, y0, x1, y1 = holes.bounds
    frame = box(x0 - margin, y0 - margin, x1 + margin, y1 + margin)
    pieces = polygons_of(shapely.difference(frame, holes, grid_size=GRID))
    outer = [p for p in pieces if p.exterior.distance(frame.exterior) < GRID]
    pieces = outer[:1] + [p for p in pieces if p is not (outer[0] if outer else None)]
    plan = plan_bridges(pieces, options)
    if not plan.bridges:
        return holes, plan
    cut = shapely.union_all([b.polygon for b in plan.bridges], grid_size=GRID)
    return shapely.difference(holes, cut, grid_size=GRID), plan
