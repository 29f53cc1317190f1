"""The manufacturability stage of the pipeline in one call: repair if asked, check, attribute.

m = manufacturability(region, scene.material, sheet, values, positions)
if m.has_errors: raise DesignError(m.diagnostics(positions.lookup(("design",))))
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
from .repair import repair
from .rules import check_manufacturable
from .settings import Material
from .violation import Violation, has_errors


@dataclass(frozen=True)
class Manufacturability:
    """What the stage found: the design to cut, what is wrong with it, and what repair changed."""

    region: Region
    violations: list[Violation]
    changes: list[str] = field(default_factory=list)

    @property
    def has_errors(self) -> bool:
        return has_errors(self.violations)

    def diagnostics(self, fallback: Position) -> list[Diagnostic]:
        """Errors and warnings, each at its node (or `fallback`), in the editor's format."""
        return [v.diagnostic(fallback) for v in self.violations]

    def to_json(self) -> dict[str, Any]:
        return {
            "violations": [v.to_json() for v in self.violations],
            "errors": sum(v.severity == "error" for v in self.violations),
            "warnings": sum(v.severity == "warning" for v in self.violations),
            "repairs": list(self.changes),
        }


def manufacturability(
    region: Region,
    material: Material,
    sheet: Sheet,
    node_values: dict[tuple, Any] | None = None,
    positions: Any = None,
) -> Manufacturability:
    """Repair (when `material.repair`), check, and name each violation's node.

    `positions` is a dict from node data path to Position, or anything with `lookup(loc)`
    (the scene's PositionMap).
    """
    changes: list[str] = []
    if material.repair:
        region, changes = repair(region, material, sheet)
    found = check_manufacturable(region, material, sheet)
    if found and node_values:
        if isinstance(positions, dict):
            where = positions
        elif positions is not None:
            where = {loc: positions.lookup(loc) for loc in node_values}
        else:
            where = {}
        found = attribute(found, node_values, where)
    return Manufacturability(region, found, changes)
