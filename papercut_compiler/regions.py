"""Region, Pieces and Pattern: the values that flow through the node graph.

All geometry is in millimetres, y up, origin at the sheet's lower left (ARCHITECTURE.md).

- Region: one valid paper-cut, exactly one piece of paper (a shapely Polygon, possibly with
  holes). A function that returns a Region has checked it: the only constructor that takes raw
  geometry is `as_region`, which raises `NotOnePiece` otherwise.
- Pieces: paper in several pieces (the letters of a word, an "i"); a valid operand that an
  operator is expected to join. It never reaches the output.
- Pattern: a set of holes, not a design by itself (tilings as holes, motif strokes). Where an
  operator needs paper, a pattern stands for the sheet with those holes cut (Section 4).

Overlay is done on a fixed grid (shapely 2's `grid_size`) so results do not grow slivers.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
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
    """Raised by `as_region` when paper is empty or in several pieces."""

    def __init__(self, pieces: list[PieceInfo]):
        self.pieces = pieces
        if not pieces:
            msg = "the result is empty: no paper is left"
        else:
            listed = "; ".join(str(p) for p in pieces[:5])
            more = f"; and {len(pieces) - 5} more" if len(pieces) > 5 else ""
            msg = f"the result falls apart into {len(pieces)} pieces: {listed}{more}"
        super().__init__(msg)


def polygons_of(geom: BaseGeometry) -> list[Polygon]:
    """The polygons with positive area in any geometry, largest first (ties by position)."""
    import shapely

    parts = [g for g in shapely.get_parts(geom) if g.geom_type == "Polygon" and g.area > 0]
    collections = [
        g for g in shapely.get_parts(geom) if g.geom_type in ("MultiPolygon", "GeometryCollection")
    ]
    for c in collections:
        parts.extend(polygons_of(c))
    parts.sort(key=lambda p: (-round(p.area, 9), p.bounds))
    return parts


def _clean(geom: BaseGeometry) -> BaseGeometry:
    import shapely

    if not geom.is_valid:
        geom = shapely.make_valid(geom)
    return shapely.set_precision(geom, GRID)


def as_region(geom: BaseGeometry) -> Region:
    """Check that `geom` is exactly one piece of paper with positive area; raise NotOnePiece."""
    polys = polygons_of(_clean(geom))
    if len(polys) != 1:
        raise NotOnePiece([PieceInfo(tuple(p.bounds), p.area) for p in polys])
    return Region(polys[0])


def as_pieces(geom: BaseGeometry) -> Region | Pieces:
    """Paper that may be in several pieces: a Region when it is one, else Pieces."""
    from shapely.geometry import MultiPolygon

    polys = polygons_of(_clean(geom))
    if not polys:
        raise NotOnePiece([])
    if len(polys) == 1:
        return Region(polys[0])
    return Pieces(MultiPolygon(polys))


def as_pattern(geom: BaseGeometry) -> Pattern:
    """A set of holes; overlapping holes merge into one."""
    from shapely.geometry import MultiPolygon

    return Pattern(MultiPolygon(polygons_of(_clean(geom))))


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
        import shapely
        from shapely.geometry import Polygon

        return shapely.union_all(
            [Polygon(p.exterior) for p in self.multipolygon.geoms], grid_size=GRID
        )

    def holes(self) -> BaseGeometry:
        import shapely

        return shapely.difference(self.fill(), self.multipolygon, grid_size=GRID)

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
        import shapely

        return shapely.difference(backing, self.holes_geometry, grid_size=GRID)


Value = Region | Pieces | Pattern
"""What a node evaluates to."""
