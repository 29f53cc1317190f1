"""The manufacturability stage of the pipeline in one call: repair if asked, check, attribute.

m = manufacturability(region, scene.material, sheet, values, positions)
diagnostics = m.diagnostics(positions.lookup(("design",)))  # repair's notes, then violations
if m.has_errors: raise DesignError(diagnostics)
region = m.region                                  # repaired when material.repair is on
report_extra["manufacturability"] = m.to_json()
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..context import Sheet
from ..errors import Diagnostic, Position
from ..regions import Region
from .provenance import attribute
from .repair import Change, repair_checked
from .rules import check_manufacturable
from .settings import Material
from .violation import Violation, has_errors


@dataclass(frozen=True)
class Manufacturability:
    """What the stage found: the design to cut, what is wrong with it, and what repair changed."""

    region: Region
    violations: list[Violation]
    changes: list[Change] = field(default_factory=list)

    @property
    def has_errors(self) -> bool:
        return has_errors(self.violations)

    def diagnostics(self, fallback: Position) -> list[Diagnostic]:
        """What repair changed (notes), then errors and warnings, each at its node (or
        `fallback`), in the editor's format."""
        return [c.diagnostic(fallback) for c in self.changes] + [
            v.diagnostic(fallback) for v in self.violations
        ]

    def attributed(self, node_values: dict[tuple, Any], positions: Any) -> Manufacturability:
        """The same findings, each named by the node of `node_values` that made its part."""
        where = _positions(positions, node_values)
        return Manufacturability(
            self.region,
            attribute(self.violations, node_values, where),
            attribute(self.changes, node_values, where),
        )

    def to_json(self) -> dict[str, Any]:
        return {
            "violations": [v.to_json() for v in self.violations],
            "errors": sum(v.severity == "error" for v in self.violations),
            "warnings": sum(v.severity == "warning" for v in self.violations),
            "repairs": [c.text for c in self.changes],
        }


def manufacturability(
    region: Region,
    material: Material,
    sheet: Sheet,
    node_values: dict[tuple, Any] | None = None,
    positions: Any = None,
    tolerance: float | None = None,
) -> Manufacturability:
    """Repair (when `material.repair`), check, and name each violation's node.

    `positions` is a dict from node data path to Position, or anything with `lookup(loc)`
    (the scene's PositionMap). `tolerance` is the scene's: it sets the dust width below
    which a cut is an artefact (regions.dust_width).
    """
    changes: list[Change] = []
    found = None
    if material.repair:
        # the last round of repair measured the design it returns, unless it changed it after
        region, changes, found = repair_checked(region, material, sheet, tolerance)
    if found is None:
        found = check_manufacturable(region, material, sheet, tolerance=tolerance)
    m = Manufacturability(region, found, changes)
    if (found or changes) and node_values:
        m = m.attributed(node_values, positions)
    return m


def _positions(positions: Any, node_values: dict[tuple, Any]) -> dict[tuple, Position]:
    if isinstance(positions, dict):
        return positions
    if positions is not None:
        return {loc: positions.lookup(loc) for loc in node_values}
    return {}
