"""Violation: one place where the design cannot be cut as drawn, and how it is reported."""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import TYPE_CHECKING, Any

from ..errors import Diagnostic, Position

if TYPE_CHECKING:
    from shapely.geometry.base import BaseGeometry


@dataclass(frozen=True)
class Violation:
    """A rule broken at one place: measured width against the limit, where (mm), and by whom.

    `geometry` is the thin part (or the pair of holes) that was measured; repair and markup
    use it. `node` and `position` are set by `attribute`: the scene node that made that part.
    """

    rule: str
    width: float
    limit: float
    location: tuple[float, float]
    bbox: tuple[float, float, float, float]
    severity: str
    message: str
    kind: str = (
        ""  # what was found: neck, loop, tendril, whole, small_hole, slit, holes, edge, contact
    )
    node: tuple | None = None
    position: Position | None = None
    geometry: BaseGeometry | None = field(default=None, compare=False, repr=False)

    def text(self) -> str:
        """The message with the place: `bridge 0.21 mm wide (min_bridge 0.5 mm) at (x, y) mm`."""
        x, y = self.location
        return f"{self.message} at ({x:.2f}, {y:.2f}) mm"

    def diagnostic(self, fallback: Position) -> Diagnostic:
        """The violation as a diagnostic at its node (or at `fallback`, e.g. the design's key)."""
        notes = () if self.node is None else (f"made by node {_path(self.node)}",)
        return Diagnostic(self.position or fallback, self.text(), self.severity, notes)

    def to_json(self) -> dict[str, Any]:
        """For report.json: plain numbers rounded to a micrometre, so the report is stable."""
        return {
            "rule": self.rule,
            "kind": self.kind,
            "severity": self.severity,
            "width_mm": round(self.width, 4),
            "limit_mm": round(self.limit, 4),
            "at_mm": [round(self.location[0], 3), round(self.location[1], 3)],
            "bbox_mm": [round(v, 3) for v in self.bbox],
            "message": self.message,
            "node": None if self.node is None else _path(self.node),
            "position": None if self.position is None else str(self.position),
        }


def mm(width: float, limit: float) -> str:
    """`width` in mm, to 2 decimals or as many more (up to 6) as it takes not to read as
    `limit`: 0.4974 against 0.5 is `0.497`, not `0.50`, which would look like no violation."""
    for digits in range(2, 7):
        if round(width, digits) != round(limit, digits):
            return f"{width:.{digits}f}"
    if width < limit:  # closer than a micrometre: round down, so that it still reads as under
        return f"{math.floor(width * 1e6) / 1e6:.6f}"
    return f"{width:.6f}"


def _path(loc: tuple) -> str:
    return ".".join(str(p) for p in loc)


def has_errors(violations: list[Violation]) -> bool:
    """True when any violation is an error (the build must stop, exit 1)."""
    return any(v.severity == "error" for v in violations)
