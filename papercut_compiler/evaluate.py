"""Node graph -> a Value per node: leaves first, then operators, each node once.

Evaluation functions come from the node table (registry.KINDS). A leaf that returns raw
geometry becomes paper or holes by its `as` field; a value that falls apart where one piece
is required becomes a DesignError at that node's position.
"""

from __future__ import annotations

from typing import Any

from .context import EvalContext
from .errors import DesignError, Diagnostic
from .regions import NotOnePiece, Pattern, Pieces, Region, as_pattern, as_pieces
from .resolve import Graph, Loc


def _as_value(result: Any, node: Any) -> Region | Pieces | Pattern:
    if isinstance(result, (Region, Pieces, Pattern)):
        return result
    if getattr(node, "as_", "paper") == "holes":
        return as_pattern(result)
    return as_pieces(result)


def _vertex_count(value: Any) -> int:
    import shapely

    return int(shapely.get_num_coordinates(value.geometry))


def evaluate(graph: Graph, ctx: EvalContext) -> dict[Loc, Region | Pieces | Pattern]:
    """The value of every node reachable from the root, in dependency order."""
    from .registry import KINDS

    values: dict[Loc, Any] = {}
    for loc in graph.order:
        node = graph.nodes[loc]
        kind = KINDS[node.kind]
        args = {
            name: [values[r] for r in ref] if isinstance(ref, list) else values[ref]
            for name, ref in graph.operands[loc].items()
        }
        here = ctx.at(loc)
        try:
            value = _as_value(kind.evaluate(node, here, **args), node)
        except NotOnePiece as exc:
            raise DesignError([Diagnostic(here.position(), f"{node.kind}: {exc}")]) from None
        here.check_vertices(_vertex_count(value))
        values[loc] = value
    return values
