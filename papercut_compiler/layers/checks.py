"""What only the stack shows: paper hidden behind the layers in front, and paper seen only
through a gap too narrow to read. Both are warnings at the layer (the stack can still be cut).
"""

from __future__ import annotations

from typing import Any


def stack_findings(papers: list, min_holes: list[float], tolerance: float) -> list[tuple[int, str]]:
    """(layer index, message) for each layer whose paper the layers in front hide entirely,
    and for each layer with parts of paper visible only through gaps narrower than its
    `min_hole` (each part seen from the front is narrower than that everywhere)."""
    from ..regions import dust_width, overlay, polygons_of

    dust = dust_width(tolerance)
    out: list[tuple[int, str]] = []
    front: Any = None
    for k, paper in enumerate(papers):
        if front is not None:
            visible = [_Part(p) for p in polygons_of(overlay("difference", paper, front))]
            parts = [p for p in visible if not p.eroded(dust / 2)]
            if not parts:
                out.append(
                    (k, "its paper is hidden entirely by the layers in front of it (cutting it is wasted)")
                )
            else:
                narrow = [p.polygon for p in parts if p.eroded(min_holes[k] / 2)]
                if narrow:
                    out.append((k, _narrow_message(narrow, min_holes[k])))
        if k + 1 < len(papers):  # the union of every layer is not needed
            front = paper if front is None else overlay("union", front, paper)
    return out


class _Part:
    """A part of paper seen from the front, and whether eroding it by a distance leaves
    nothing (`polygon.buffer(-r).is_empty`), told without the buffer where that is certain."""

    def __init__(self, polygon: Any) -> None:
        self.polygon = polygon
        x0, y0, x1, y1 = polygon.bounds
        self.short = min(x1 - x0, y1 - y0)
        self._depth: float | None = None

    def eroded(self, r: float) -> bool:
        # GEOS erodes a ring whose envelope is under 2 r across to nothing, before any work
        if self.short < 1.99 * r:
            return True
        # a point of the part farther than r from its outline is left by the erosion (GEOS's
        # approximates arcs by chords, which keeps slightly more, and simplifies the outline
        # by 1% of r at most before offsetting it)
        if self.depth > 1.05 * r:
            return False
        return self.polygon.buffer(-r).is_empty

    @property
    def depth(self) -> float:
        """The distance from an interior point of the part to its outline (GEOS's interior
        point: the middle of a widest horizontal chord)."""
        if self._depth is None:
            self._depth = self.polygon.boundary.distance(self.polygon.representative_point())
        return self._depth


def _narrow_message(parts: list, min_hole: float) -> str:
    biggest = max(parts, key=lambda p: (p.area, p.bounds))
    x0, y0, x1, y1 = biggest.bounds
    n = len(parts)
    what = "a part of its paper is" if n == 1 else f"{n} parts of its paper are"
    return (
        f"{what} seen only through gaps narrower than min_hole {min_hole:g} mm, which would not "
        f"read (the largest {biggest.area:.3g} mm² at x {x0:.1f}..{x1:.1f}, y {y0:.1f}..{y1:.1f} mm)"
    )
