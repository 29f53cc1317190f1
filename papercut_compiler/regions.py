"""Region, Pieces and Pattern: the values that flow through the node graph.

All geometry is in millimetres, y up, origin at the sheet's lower left (ARCHITECTURE.md).

- Region: one valid paper-cut, exactly one piece of paper (a shapely Polygon, possibly with
  holes). A function that returns a Region has checked it: the only constructor that takes raw
  geometry is `as_region`, which raises `NotOnePiece` otherwise.
- Pieces: paper in several pieces (the letters of a word, an "i"); a valid operand that an
  operator is expected to join. It never reaches the output.
- Pattern: a set of holes, not a design by itself (tilings as holes, motif strokes). Where an
  operator needs paper, a pattern stands for the sheet with those holes cut (Section 4).

Overlay is done on a fixed grid (shapely 2's `grid_size`) so results do not grow slivers, and
every overlay result is reduced to its polygons (`polygonal`) before it is used again. Dust,
paper or a cut narrower than the scene's tolerance, is defined here once (`dust_width`,
`settle`) and taken away from every value the same way, however it was made.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from shapely.geometry import MultiPolygon, Polygon
    from shapely.geometry.base import BaseGeometry

GRID = 1e-4
"""Overlay precision in mm (0.1 micrometre): far below any blade, far above float noise."""


@dataclass(frozen=True)
class PieceInfo:
    """Where one piece of paper is and how large, for error messages."""

    bounds: tuple[float, float, float, float]
    area: float

    def __str__(self) -> str:
        x0, y0, x1, y1 = self.bounds
        return f"{self.area:.3g} mm² at x {x0:.1f}..{x1:.1f} mm, y {y0:.1f}..{y1:.1f} mm"


class NotOnePiece(Exception):
    """Raised by `as_region` when paper is empty or in several pieces. `polygons` are the
    pieces themselves (for a picture of them), in the order of `pieces`."""

    def __init__(self, pieces: list[PieceInfo], polygons: tuple = (), dust: float | None = None):
        self.pieces = pieces
        self.polygons = tuple(polygons)
        if not pieces:
            msg = "the result is empty: no paper is left"
            if dust is not None:
                msg += f" wider than {dust:.3g} mm"
        else:
            listed = "; ".join(str(p) for p in pieces[:5])
            more = f"; and {len(pieces) - 5} more" if len(pieces) > 5 else ""
            msg = f"the result falls apart into {len(pieces)} pieces: {listed}{more}"
        super().__init__(msg)


def polygons_of(geom: BaseGeometry) -> list[Polygon]:
    """The polygons with positive area in any geometry, largest first (ties by position)."""
    import shapely

    if geom.geom_type == "Polygon":
        return [geom] if geom.area > 0 else []
    found = shapely.get_parts(geom)
    kinds = shapely.get_type_id(found)
    if (kinds == 3).all():  # polygons only (a MultiPolygon): their areas and boxes at once
        area = shapely.area(found)
        mine = area > 0
        found, area = found[mine], area[mine].tolist()
        key = [-round(a, 9) for a in area]  # Python's round: numpy's can differ in the last bit
        if len(key) > _SORT_IN_NUMPY:  # the same order as the tuples' sort below, stable
            import numpy as np

            x0, y0, x1, y1 = shapely.bounds(found).T
            return found[np.lexsort((y1, x1, y0, x0, np.array(key)))].tolist()
        boxes = [tuple(b) for b in shapely.bounds(found).tolist()]
        keyed = sorted(zip(key, boxes, range(len(area)), strict=True))
        return found[[k[2] for k in keyed]].tolist()
    parts: list = []
    for g, kind in zip(found, kinds.tolist(), strict=True):
        if kind == 3:
            if g.area > 0:
                parts.append(g)
        elif kind in (6, 7):  # MultiPolygon, GeometryCollection
            parts.extend(polygons_of(g))
    parts.sort(key=lambda p: (-round(p.area, 9), p.bounds))
    return parts


_SORT_IN_NUMPY = 16
"""polygons_of sorts more parts than this with numpy's lexsort (faster there than tuples)."""


def polygonal(geom: BaseGeometry) -> BaseGeometry:
    """An overlay result reduced to its polygons (a Polygon or a MultiPolygon, maybe empty).

    Shapes that share an edge or a point can come back from GEOS as a GeometryCollection with
    a stray LineString or Point, which the next overlay refuses ("mixed-dimension"): every
    overlay result goes through here before it is used again.
    """
    from shapely.geometry import MultiPolygon

    if geom.geom_type in ("Polygon", "MultiPolygon"):
        return geom
    return MultiPolygon(polygons_of(geom))


def _on_grid(geom: BaseGeometry, grid: float) -> BaseGeometry:
    """`geom` valid and snapped to `grid`, reduced to polygons."""
    import shapely

    geom = polygonal(geom)
    if not geom.is_valid:
        geom = polygonal(shapely.make_valid(geom))
    return polygonal(shapely.set_precision(geom, grid))


_OVERLAYS = {
    "union": "union",
    "intersection": "intersection",
    "difference": "difference",
    "xor": "symmetric_difference",
}


def overlay(op: str, a: BaseGeometry, b: BaseGeometry) -> BaseGeometry:
    """`a op b` (union, intersection, difference, xor) on the grid, reduced to polygons.

    GEOS can refuse inputs that are invalid or off the grid (a TopologyException, or a
    mixed-dimension input). Then both inputs are made valid and snapped to the grid and the
    overlay is tried again, then on a grid ten times coarser (still far below dust): the same
    inputs always take the same path, and an overlay that fails all three raises
    GeometryFailure rather than returning something wrong.
    """
    import shapely

    fn = getattr(shapely, _OVERLAYS[op])
    a, b = polygonal(a), polygonal(b)
    try:
        return polygonal(fn(a, b, grid_size=GRID))
    except shapely.errors.GEOSException:
        pass
    for grid in (GRID, 10 * GRID):
        try:
            return polygonal(fn(_on_grid(a, grid), _on_grid(b, grid), grid_size=grid))
        except shapely.errors.GEOSException:
            continue
    raise GeometryFailure(f"the geometry engine could not compute a {op} of these shapes")


def overlay_all(geoms) -> BaseGeometry:
    """The union of many geometries on the grid, reduced to polygons; retried like `overlay`."""
    import shapely

    geoms = [polygonal(g) for g in geoms]
    try:
        return polygonal(shapely.union_all(geoms, grid_size=GRID))
    except shapely.errors.GEOSException:
        pass
    for grid in (GRID, 10 * GRID):
        try:
            return polygonal(shapely.union_all([_on_grid(g, grid) for g in geoms], grid_size=grid))
        except shapely.errors.GEOSException:
            continue
    raise GeometryFailure("the geometry engine could not compute a union of these shapes")


class GeometryFailure(Exception):
    """GEOS refused an overlay even on cleaned, snapped inputs (a bug to report, with a place)."""


def area_only(geom: BaseGeometry) -> BaseGeometry:
    """The polygons of an overlay result (kept for callers outside this module): `polygonal`."""
    return polygonal(geom)


def _clean(geom: BaseGeometry) -> BaseGeometry:
    """Valid and on the grid. Rounding each vertex is enough when the result stays valid;
    GEOS's full snap-and-rebuild is used only where rounding breaks validity."""
    import shapely

    geom = polygonal(geom)
    if not geom.is_valid:
        geom = polygonal(shapely.make_valid(geom))
    rounded = shapely.set_precision(geom, GRID, mode="pointwise")
    if _same_points(geom, rounded):  # on the grid already (an overlay's result): as valid as before
        return polygonal(rounded)
    return polygonal(rounded if rounded.is_valid else shapely.set_precision(geom, GRID))


def _same_points(a: BaseGeometry, b: BaseGeometry) -> bool:
    """Whether `a` and `b` have the very same vertices in the same order."""
    import numpy as np
    import shapely

    return np.array_equal(shapely.get_coordinates(a), shapely.get_coordinates(b))


def _clean_polygons(polys: list) -> np.ndarray:
    """`_clean` of every polygon in `polys`, as an array: the validity checks and the rounding
    to the grid in bulk, the rebuilds one by one where they are needed."""
    import numpy as np
    import shapely

    parts = np.asarray(polys, dtype=object)
    bad = ~shapely.is_valid(parts)
    for k in np.flatnonzero(bad).tolist():
        parts[k] = polygonal(shapely.make_valid(parts[k]))
    rounded = shapely.set_precision(parts, GRID, mode="pointwise")
    # only a polygon that rounding moved can have been broken by it
    before, at = shapely.get_coordinates(parts, return_index=True)
    moved = np.zeros(len(parts), dtype=bool)
    moved[at[(before != shapely.get_coordinates(rounded)).any(axis=1)]] = True
    broken = np.zeros(len(parts), dtype=bool)
    broken[moved] = ~shapely.is_valid(rounded[moved])
    for k in np.flatnonzero(broken).tolist():
        rounded[k] = shapely.set_precision(parts[k], GRID)
    return np.asarray([polygonal(g) for g in rounded], dtype=object)


# --- dust -----------------------------------------------------------------------------------

DUST_FLOOR = 20 * GRID
"""The narrowest dust (2 µm): twenty grid steps, well above what snapping to the grid leaves."""

DUST_CAP = 0.05
"""The widest dust (0.05 mm), whatever the tolerance: finer than any blade or laser cuts."""


def dust_width(tolerance: float | None = None) -> float:
    """The width below which paper (or a cut) is an artefact of the grid and tolerance.

    Two flattenings of one curve (a circle and the circle rotated) differ by up to the chord
    tolerance, and overlay on the grid leaves slivers a few grid steps wide along outlines two
    operands share: anything narrower than the tolerance (at least DUST_FLOOR, at most
    DUST_CAP) says nothing about the design. Without a tolerance, the floor.
    """
    if tolerance is None or not tolerance > 0:
        return DUST_FLOOR
    return max(DUST_FLOOR, min(float(tolerance), DUST_CAP))


def is_dust(poly: Polygon, width: float) -> bool:
    """Whether no disc `width` across fits inside `poly`: it is nowhere wider than dust."""
    import math

    import shapely

    area = poly.area
    if area < math.pi / 4 * width * width:
        return True
    # A shape with no such disc lies within width/2 of its outline, so its area is under
    # about width/2 times its perimeter; twice that leaves room for the fans at its corners.
    if area > width * poly.length:
        return False
    return shapely.buffer(poly, -width / 2, quad_segs=2).is_empty


@dataclass(frozen=True)
class Settled:
    """Paper after dust is taken away: its polygons, and the cores that say how many pieces.

    `cores[i]` are the connected parts of `polygons[i]` eroded by half the dust width, one per
    piece of real paper: a polygon with two cores is two pieces joined only by a neck
    narrower than dust. A polygon with none is dust, and is not among `polygons`. `cores[i]`
    is None for a polygon whose one core was counted from its rings (cores.one_core) and
    never built.
    """

    polygons: list
    cores: list
    width: float

    @property
    def count(self) -> int:
        """How many pieces of paper wider than dust."""
        return sum(1 if c is None else len(c) for c in self.cores)

    def pieces(self) -> tuple[list[PieceInfo], list[Polygon]]:
        """Each piece's place and area, and its polygon, largest first (for a polygon of
        several pieces, each core grown back by the dust width within it)."""
        import shapely

        out = []
        for poly, cores in zip(self.polygons, self.cores, strict=True):
            if cores is None or len(cores) == 1:
                out.append(poly)
                continue
            for core in cores:
                grown = shapely.intersection(shapely.buffer(core, self.width, quad_segs=2), poly)
                out.extend(polygons_of(grown)[:1])
        out.sort(key=lambda p: (-round(p.area, 9), p.bounds))
        return [PieceInfo(tuple(p.bounds), p.area) for p in out], out


def settle(geom: BaseGeometry, tolerance: float | None = None) -> Settled:
    """The paper of `geom` on the grid with its dust removed: the one definition of dust.

    Holes nowhere wider than dust are filled (a hairline cut is not a cut), pieces nowhere
    wider than dust are dropped (a hairline sliver is not paper), and the rest is counted by
    its cores (a hairline neck does not hold paper together). The same function applies to
    every value, however it was made: an operator, a transform, a leaf, the cache.
    """
    import math

    import shapely

    from .cores import one_core

    width = dust_width(tolerance)
    polys = _fill_dust_holes(polygons_of(_clean(geom)), width)
    kept, cores = [], []
    for poly in polys:
        if poly.area < math.pi / 4 * width * width:
            continue
        if one_core(poly, width):
            kept.append(poly)
            cores.append(None)
            continue
        mine = polygons_of(shapely.buffer(poly, -width / 2, quad_segs=2))
        if mine:
            kept.append(poly)
            cores.append(mine)
    return Settled(kept, cores, width)


def _dust_holes(rings: list, width: float) -> tuple[list, list[bool]]:
    """The polygon of each ring and whether it is dust (`is_dust` of every ring, in bulk)."""
    import math

    import numpy as np
    import shapely

    if not rings:
        return [], []
    holes = shapely.polygons(np.asarray(rings, dtype=object))
    area, length = shapely.area(holes), shapely.length(holes)
    dust = area < math.pi / 4 * width * width
    unsure = ~dust & ~(area > width * length)
    dust[unsure] = shapely.is_empty(shapely.buffer(holes[unsure], -width / 2, quad_segs=2))
    return holes.tolist(), dust.tolist()


def _fill_dust_holes(polys: list, width: float) -> list:
    """`polys` with every hole nowhere wider than dust filled in."""
    import shapely
    from shapely.geometry import MultiPolygon, Polygon

    counts = shapely.get_num_interior_rings(polys).tolist() if polys else []
    if not any(counts):
        return polys
    # a point inside each polygon, to find the polygons (islands) that lie in another's hole
    marks = shapely.STRtree(shapely.point_on_surface(polys)) if len(polys) > 1 else None
    out, islands_in = [], []
    for k, (poly, count) in enumerate(zip(polys, counts, strict=True)):
        if not count:
            out.append(poly)
            continue
        keep = []
        rings = shapely.get_rings(poly)[1:].tolist()  # its holes, as poly.interiors gives them
        holes, dusts = _dust_holes(rings, width)
        within: dict[int, list] = {}
        if marks is not None and rings:
            ring_at, poly_at = marks.query(holes, predicate="contains")
            for h, q in sorted(zip(ring_at.tolist(), poly_at.tolist(), strict=True)):
                if q != k:
                    within.setdefault(h, []).append(polys[q])
        for h, (ring, hole, dust) in enumerate(zip(rings, holes, dusts, strict=True)):
            if dust:
                continue
            if h in within:
                islands_in.append((hole, within[h]))
            keep.append(ring)
        if len(keep) < count:
            # the rings are on the grid already; the new polygon gets the grid's precision
            # model back, as every other value has it (later buffers snap to it)
            poly = shapely.set_precision(Polygon(poly.exterior, keep), GRID, mode="pointwise")
        out.append(poly)
    # a hole with islands is filled when what is left of it around them is dust
    extra = []
    for hole, inside in islands_in:
        rest = overlay("difference", hole, MultiPolygon(inside))
        if all(is_dust(p, width) for p in polygons_of(rest)):
            extra.append(rest)
    if not extra:
        return out
    return polygons_of(_clean(overlay_all([MultiPolygon(out), *extra])))


def overlapping_groups(parts, distance: float = 0.0) -> np.ndarray:
    """Labels 0.. of the groups of `parts` (an array of geometries) that intersect (or come
    within `distance`), directly or through others, numbered in the order of each group's
    first part."""
    import numpy as np
    import shapely

    from .components import components

    parts = np.asarray(parts, dtype=object)
    tree = shapely.STRtree(parts)
    # The pairs whose boxes meet (grown by a little more than the distance), each tested once
    # with the first part prepared: what the tree's query with the predicate tests, which
    # tests every pair both ways round (GEOS's prepared intersects and distance-within give
    # the same answer either way: exact predicates, and the same segment distances)
    if distance > 0:
        x0, y0, x1, y1 = shapely.bounds(parts).T
        grow = distance * (1 + 1e-9) + 1e-12 * float(np.nanmax(np.abs(shapely.bounds(parts)), initial=0))
        i, j = tree.query(shapely.box(x0 - grow, y0 - grow, x1 + grow, y1 + grow))
    else:
        i, j = tree.query(parts)
    once = i < j
    i, j = i[once], j[once]
    fresh = np.flatnonzero(~shapely.is_prepared(parts))
    shapely.prepare(parts[fresh])
    try:
        if distance > 0:
            hit = shapely.dwithin(parts[i], parts[j], distance)
        else:
            hit = shapely.intersects(parts[i], parts[j])
    finally:
        shapely.destroy_prepared(parts[fresh])
    return components(len(parts), i[hit], j[hit])[1]


def union_parts(geoms) -> BaseGeometry:
    """The union of many polygons, on the grid; disjoint ones are kept as they are.

    A pattern of thousands of separate holes is the common case, and a full overlay of them
    costs seconds where finding that they are disjoint costs milliseconds.
    """
    import numpy as np
    import shapely

    parts = [p for g in geoms for p in polygons_of(g)]
    if len(parts) <= 1:
        return _clean(parts[0]) if parts else shapely.MultiPolygon()
    parts = _clean_polygons(parts)
    labels = overlapping_groups(parts)
    out = []
    for label in np.flatnonzero(np.bincount(labels)).astype(labels.dtype):  # np.unique loads numpy.ma
        members = parts[labels == label]
        out.append(members[0] if len(members) == 1 else overlay_all(members))
    return out[0] if len(out) == 1 else shapely.MultiPolygon([p for g in out for p in polygons_of(g)])


def as_region(geom: BaseGeometry, tolerance: float | None = None) -> Region:
    """Check that `geom` is exactly one piece of paper wider than dust; raise NotOnePiece."""
    settled = settle(geom, tolerance)
    if settled.count != 1:
        raise NotOnePiece(*settled.pieces(), settled.width)
    return Region(settled.polygons[0])


def as_pieces(geom: BaseGeometry, tolerance: float | None = None) -> Region | Pieces:
    """Paper that may be in several pieces: a Region when it is one, else Pieces.

    Paper empty but for dust raises NotOnePiece. Two pieces joined by a neck narrower than
    dust stay one polygon here (a group of letters is not checked); `as_region` counts them.
    """
    from shapely.geometry import MultiPolygon

    settled = settle(geom, tolerance)
    if not settled.polygons:
        raise NotOnePiece([], (), settled.width)
    if settled.count == 1:
        return Region(settled.polygons[0])
    return Pieces(MultiPolygon(settled.polygons))


def as_pattern(geom: BaseGeometry) -> Pattern:
    """A set of holes; overlapping holes merge into one."""
    from shapely.geometry import MultiPolygon

    return Pattern(MultiPolygon(polygons_of(union_parts([geom]))))


def cut_holes(paper: BaseGeometry, holes: BaseGeometry) -> BaseGeometry:
    """`paper` minus `holes`, fast where a hole lies well inside one polygon of paper.

    A simple hole strictly inside a polygon and clear of its holes becomes an interior ring
    directly; the others go through the overlay. The direct result is checked valid, and the
    plain overlay is used otherwise.
    """
    import numpy as np
    import shapely
    from shapely.geometry import MultiPolygon, Polygon

    polys, hole_parts = polygons_of(paper), polygons_of(holes)
    if not hole_parts:
        return paper
    hole_parts = np.asarray(hole_parts, dtype=object)
    tree = shapely.STRtree(hole_parts)
    rest: list = []
    out = []
    for poly in polys:
        outline = Polygon(poly.exterior)
        shapely.prepare(outline)
        rings = shapely.get_rings(poly)[1:].tolist()  # its holes, as poly.interiors gives them
        mine = hole_parts[np.sort(tree.query(poly))]
        direct = shapely.get_num_interior_rings(mine) == 0
        if rings:  # clear of the polygon's own holes
            touched = shapely.STRtree(shapely.polygons(rings)).query(mine, predicate="intersects")[0]
            direct[touched] = False
        direct[direct] = shapely.contains_properly(outline, mine[direct])
        rings.extend(shapely.get_exterior_ring(mine[direct]).tolist())
        rest.extend(mine[~direct].tolist())
        out.append(Polygon(poly.exterior, rings))
    direct = out[0] if len(out) == 1 else MultiPolygon(out)
    if not direct.is_valid:
        return overlay("difference", paper, holes)
    if rest:
        direct = overlay("difference", direct, MultiPolygon(rest))
    return direct


@dataclass(frozen=True, eq=False)
class Region:
    """One valid paper-cut: a single Polygon of paper, with holes."""

    polygon: Polygon

    @property
    def geometry(self) -> Polygon:
        return self.polygon

    def fill(self) -> Polygon:
        """The area inside the outer boundary: the paper with every hole filled in."""
        from shapely.geometry import Polygon

        return Polygon(self.polygon.exterior)

    def holes(self) -> MultiPolygon:
        """The holes cut into the paper (the paper's A_i), one polygon each."""
        from shapely.geometry import MultiPolygon, Polygon

        return MultiPolygon([Polygon(r) for r in self.polygon.interiors])

    @property
    def pieces(self) -> int:
        return 1


@dataclass(frozen=True, eq=False)
class Pieces:
    """Paper in several pieces, waiting for an operator to join them."""

    multipolygon: MultiPolygon

    @property
    def geometry(self) -> MultiPolygon:
        return self.multipolygon

    def fill(self) -> BaseGeometry:
        from shapely.geometry import Polygon

        return overlay_all([Polygon(p.exterior) for p in self.multipolygon.geoms])

    def holes(self) -> BaseGeometry:
        return overlay("difference", self.fill(), self.multipolygon)

    @property
    def pieces(self) -> int:
        return len(self.multipolygon.geoms)


@dataclass(frozen=True, eq=False)
class Pattern:
    """A set of holes; not a design until it is cut out of paper."""

    holes_geometry: MultiPolygon

    @property
    def geometry(self) -> MultiPolygon:
        return self.holes_geometry

    def on(self, backing: Polygon) -> BaseGeometry:
        """The backing shape with these holes cut: the paper a pattern stands for."""
        return cut_holes(backing, self.holes_geometry)


Value = Region | Pieces | Pattern
"""What a node evaluates to."""
