"""The `bridge` node: a design that falls apart, joined into one piece by straight bridges.

`of` may be paper in several pieces (a word, a group), an operator whose result falls apart
(the evaluator hands its pieces over instead of failing: `loose_operands`), or a pattern whose
holes hold islands (letters cut as holes): then the result is the same pattern with each
island joined to the paper around it, so it can still be cut into any shape.
"""

from __future__ import annotations

from dataclasses import replace
from typing import TYPE_CHECKING, Annotated, ClassVar, Literal

from pydantic import Field

from ..registry import node_kind
from ..schema.base import Angle, Length, NodeModel

if TYPE_CHECKING:
    from ..context import EvalContext
    from ..regions import Value

Style = Literal["shortest", "stencil"]

MIN_WIDTH = 0.01
"""The narrowest bridge a scene may ask for (mm): nothing cuts a narrower one, and the solver's
geometry does not hold one (a bridge of 1e-9 mm took seconds to be called impossible)."""

MAX_ISLANDS = 5000
"""Islands one node joins at most (each costs milliseconds): more is refused before any work."""


class Bridge(NodeModel):
    """Join what falls apart into one piece with the fewest, shortest straight bridges: each
    island to the paper around it (or to another island), at least `width` wide, meeting the
    outlines near square and kept clear of other holes by the material's min_web."""

    kind: Literal["bridge"]
    of: Operand  # noqa: F821
    width: Annotated[Length, Field(ge=MIN_WIDTH)] | None = Field(
        None,
        description="Bridge width (default: 1.5 times the material's min_bridge or min_web, "
        "whichever is larger, so the bridges pass the checks with room to spare; at least 0.01 mm).",
    )
    style: Style = Field(
        "shortest",
        description="shortest: the shortest bridge from each island. stencil: vertical or "
        "horizontal through the thinnest stroke, as stencil fonts bridge their counters.",
    )
    count: int = Field(
        1, ge=1, le=8, description="Bridges per island (2 or more hold a large island rigid)."
    )
    angle: Angle | None = Field(None, description="Every bridge runs in this direction (degrees).")
    avoid: Operand | None = Field(  # noqa: F821
        None, description="A node whose paper (or holes) no bridge may cross, such as a face."
    )
    drop_specks_below: float = Field(
        0.0,
        ge=0,
        description="Islands smaller than this (mm²) are dropped rather than bridged: specks an "
        "overlay leaves that no blade could cut anyway.",
    )
    symmetric: bool = Field(
        False,
        description="Keep the design's symmetry: each bridge is repeated by every rotation "
        "and mirror that maps the design onto itself (found, not declared).",
    )

    loose_operands: ClassVar[tuple[str, ...]] = ("of",)


def options_for(node, ctx: EvalContext, avoid=None):
    """The solver's options from a node's fields and the scene's material."""
    from .solve import Options, hold_for

    m = ctx.material
    min_bridge = m.min_bridge if m is not None else 0.5
    min_web = m.min_web if m is not None else 0.5
    min_hole = m.min_hole if m is not None else 0.6
    width = node.width if getattr(node, "width", None) else 1.5 * max(min_bridge, min_web)
    return Options(
        width=width,
        clearance=max(min_web, min_hole),
        style=getattr(node, "style", "stencil"),
        count=getattr(node, "count", 1),
        angle=getattr(node, "angle", None),
        avoid=avoid,
        symmetric=getattr(node, "symmetric", False),
        tolerance=ctx.tolerance,
        hold=hold_for(min_bridge, min_web),
    )


@node_kind(Bridge, operands=("of", "avoid"))
def bridge(node: Bridge, ctx: EvalContext, of: Value, avoid: Value | None = None) -> Value:
    from ..regions import Pattern, Region, as_pattern, as_region, polygons_of
    from .solve import bridge_holes, plan_bridges

    options = options_for(node, ctx, None if avoid is None else avoid.geometry)
    if isinstance(of, Region):
        ctx.note("bridge: the design is one piece already; nothing to bridge")
        return of
    if isinstance(of, Pattern):
        _check_count(sum(len(p.interiors) for p in polygons_of(of.geometry)), ctx, "of")
        holes, plan = bridge_holes(of.geometry, options)
        _report(plan, ctx, options.symmetric)
        return as_pattern(holes)
    pieces = polygons_of(of.geometry)
    kept = pieces[:1] + [p for p in pieces[1:] if p.area >= node.drop_specks_below]
    _check_count(len(kept) - 1, ctx, "of")
    if len(kept) < len(pieces):
        ctx.note(
            f"bridge: dropped {len(pieces) - len(kept)} speck(s) smaller than "
            f"{node.drop_specks_below:g} mm² instead of bridging them"
        )
    plan = plan_bridges(kept, options)
    _report(plan, ctx, options.symmetric)
    return as_region(plan.geometry())


def _check_count(islands: int, ctx: EvalContext, *field: str) -> None:
    if islands > MAX_ISLANDS:
        ctx.fail(
            f"bridge: {islands} islands to join, over the limit of {MAX_ISLANDS} a bridge node joins",
            *field,
        )


def stencil_holes(holes, ctx: EvalContext, size: float):
    """Glyph holes with their counters bridged in the stencil style (`text` with stencil: true);
    each bridge is noted at the text node."""
    from ..regions import polygons_of
    from .solve import bridge_holes

    _check_count(sum(len(p.interiors) for p in polygons_of(holes)), ctx)
    options = options_for(None, ctx)
    # a stencil font's bridges grow with the letters: a twelfth of the em, at least the default
    options = replace(options, width=max(options.width, size / 12))
    out, plan = bridge_holes(holes, options)
    _report(plan, ctx)
    return out


def _report(plan, ctx: EvalContext, symmetric: bool = False) -> None:
    """A note per bridge; a DesignError naming the islands no bridge could join."""
    if plan.stranded:
        from ..errors import DesignError, Diagnostic

        listed = "; ".join(_island(s) for s in plan.stranded[:5])
        more = f"; and {len(plan.stranded) - 5} more" if len(plan.stranded) > 5 else ""
        raise DesignError(
            [
                Diagnostic(
                    ctx.position(),
                    f"bridge: {len(plan.stranded)} island(s) cannot be joined: {listed}{more}",
                )
            ]
        )
    if symmetric and plan.pieces:
        if plan.symmetry == "none":
            ctx.note("bridge: symmetric: the design has no rotation or mirror symmetry to keep")
        else:
            ctx.note(f"bridge: the bridges keep the design's symmetry ({plan.symmetry})")
    for b in plan.bridges:
        (x, y), (ax, ay), (bx, by) = b.middle, b.a, b.b
        ctx.note(
            f"bridge {b.width:.2f} mm wide, {b.length:.2f} mm long at ({x:.2f}, {y:.2f}) mm",
            {
                "at_mm": [round(x, 3), round(y, 3)],
                "from_mm": [round(ax, 3), round(ay, 3)],
                "to_mm": [round(bx, 3), round(by, 3)],
                "width_mm": round(b.width, 4),
                "length_mm": round(b.length, 4),
                "angle_deg": round(b.angle, 2),
            },
        )


def _island(s) -> str:
    x0, y0, x1, y1 = s.polygon.bounds
    return f"the island of {s.polygon.area:.3g} mm² at x {x0:.1f}..{x1:.1f} mm, y {y0:.1f}..{y1:.1f} mm: {s.reason}"
