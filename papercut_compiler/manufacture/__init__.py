"""Manufacturability: can the design really be cut (bridges, holes, strips)? Where not, and a repair.

The pipeline needs these entry points:

- `check_manufacturable(region, material, sheet) -> list[Violation]`
- `repair(region, material, sheet) -> (Region, list[str])`
- `attribute(violations, node_values, node_positions) -> list[Violation]`
- `markup_pdf(region, violations, sheet) -> bytes`, `markup_png(...) -> bytes`
"""

from __future__ import annotations

from .settings import Material
from .violation import Violation, has_errors

__all__ = [
    "Material",
    "Violation",
    "attribute",
    "check_manufacturable",
    "has_errors",
    "markup_pdf",
    "markup_png",
    "repair",
]


def __getattr__(name: str):
    # The checks import shapely and numpy; `papercut check` imports only the settings.
    if name == "check_manufacturable":
        from .rules import check_manufacturable

        return check_manufacturable
    if name == "repair":
        from .repair import repair

        return repair
    if name == "attribute":
        from .provenance import attribute

        return attribute
    if name in ("markup_pdf", "markup_png"):
        from . import markup

        return getattr(markup, name)
    raise AttributeError(name)
