"""The paper's operators (Section 5) as set formulas (ALGEBRA.md), plus XOR and the unsafe ones.

Each binary operator is one row of the table `FORMULAS`: a function of (A, B, fill(A), fill(B))
computed on shapely geometry with a fixed grid. Every result is checked to be one piece: for
seven of the eight the paper's guarantee holds when A ∩ B has positive area; AND, XOR,
intersect and difference can break it (ALGEBRA.md has the counter-examples), so the check is
what stands between the user and a design that falls apart.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field

from .registry import node_kind
from .schema.base import NodeModel, PositiveLength

if TYPE_CHECKING:
    from .context import EvalContext
    from .regions import Value

SAFE = ("a", "b", "union", "and", "over", "under", "within", "without")
"""The eight operators of the paper's table, in its order."""


def paper_of(value: Value, ctx: EvalContext):
    """The paper a value stands for: a pattern is its holes cut from the sheet inside its margin."""
    from shapely.geometry import box

    from .regions import Pattern

    if isinstance(value, Pattern):
        s = ctx.sheet
        return value.on(box(s.margin, s.margin, s.width - s.margin, s.height - s.margin))
    return value.geometry


def fill_of(geom):
    """Every piece with its holes filled in (the paper's A ∪ A_i)."""
    from shapely.geometry import Polygon

    from .regions import overlay_all, polygons_of

    return overlay_all([Polygon(p.exterior) for p in polygons_of(geom)])


def _formulas():
    from .regions import overlay

    def union(a, b):
        return overlay("union", a, b)

    def inter(first, *rest):
        for g in rest:
            first = overlay("intersection", first, g)
        return first

    def minus(x, y):
        return overlay("difference", x, y)

    # Each row is the cell table of ALGEBRA.md rewritten so that a large operand meets only one
    # overlay: A OVER B keeps A and the part of B outside fill(A), and so on. fA and fB are
    # called for the fills, so that a row that needs neither (union) makes neither.
    return {
        "a": lambda A, B, fA, fB: A,
        "b": lambda A, B, fA, fB: B,
        "union": lambda A, B, fA, fB: union(A, B),
        "and": lambda A, B, fA, fB: union(inter(A, fB()), inter(B, fA())),
        "over": lambda A, B, fA, fB: union(A, minus(B, fA())),
        "under": lambda A, B, fA, fB: union(B, minus(A, fB())),
        "within": lambda A, B, fA, fB: union(inter(A, fB()), B),
        "without": lambda A, B, fA, fB: union(A, inter(B, fA())),
        "intersect": lambda A, B, fA, fB: inter(A, B),
        "difference": lambda A, B, fA, fB: minus(A, B),
    }


_FORMULAS = None


def combine(op: str, a, b):
    """The operator `op` on two paper geometries (no check): the table of ALGEBRA.md."""
    global _FORMULAS
    if _FORMULAS is None:
        _FORMULAS = _formulas()
    return _FORMULAS[op](a, b, lambda: fill_of(a), lambda: fill_of(b))


def _checked(op: str, make, A, B, ctx: EvalContext):
    """The Region `make()` computes, checked to be one piece of paper wider than dust."""
    from .errors import DesignError, Diagnostic, FallsApart
    from .regions import GeometryFailure, NotOnePiece, as_region, overlay

    try:
        return as_region(make(), ctx.tolerance)
    except GeometryFailure as exc:
        raise DesignError([Diagnostic(ctx.position(), f"{op}: {exc}")]) from None
    except NotOnePiece as exc:
        notes = []
        if op in SAFE and overlay("intersection", A, B).area <= 0:
            notes.append(
                "a and b do not overlap; the paper's operators keep one piece only when a ∩ b has positive area"
            )
        if op == "and":
            notes.append("AND can split paper even when both operands are one piece (a U and a bar across its arms)")
        raise FallsApart(
            [Diagnostic(ctx.position(), f"{op}: {exc}", notes=tuple(notes), pieces=exc.polygons)],
            exc.polygons,
        ) from None


_DOCS = {
    "a": "A: keeps A (the paper's first row; B is evaluated and ignored).",
    "b": "B: keeps B.",
    "union": "A UNION B: all paper of both.",
    "and": "A AND B: paper of both, inside both outlines. Checked: it can fall apart.",
    "over": "A OVER B: A's holes cut through B.",
    "under": "A UNDER B: B's holes cut through A (= B OVER A).",
    "within": "A WITHIN B: both, kept inside B's outline.",
    "without": "A WITHOUT B: both, kept inside A's outline (= B WITHIN A).",
    "intersect": "A ∩ B (unsafe, checked): cuts a pattern of holes B into a shape A.",
    "difference": "A − B (unsafe, checked): cuts the paper of B out of A.",
}


def _binary(op: str):
    model = type(
        f"{op.capitalize()}Op",
        (NodeModel,),
        {
            "__doc__": _DOCS[op],
            "__module__": __name__,
            "__annotations__": {"kind": Literal[op], "a": "Operand", "b": "Operand"},
        },
    )

    def evaluate(node, ctx: EvalContext, a: Value, b: Value):
        from .regions import Pattern, cut_holes

        if op == "intersect" and isinstance(b, Pattern) and not isinstance(a, Pattern):
            # cutting a pattern of holes into a shape: A − holes. (A ∩ (sheet − holes) would
            # also clip A to the sheet, silently; the design's place on the sheet is checked
            # once, at the root, where it can say so.)
            A = paper_of(a, ctx)
            return _checked(op, lambda: cut_holes(A, b.geometry), A, b.geometry, ctx)
        A, B = paper_of(a, ctx), paper_of(b, ctx)
        return _checked(op, lambda: combine(op, A, B), A, B, ctx)

    evaluate.__name__ = op
    node_kind(model, operands=("a", "b"))(evaluate)
    return model


BINARY = {op: _binary(op) for op in (*SAFE, "intersect", "difference")}


class Xor(NodeModel):
    """A XOR B: the overlap is cut away, and the edges of one operand (`thicken`) are kept as
    lines `width` wide to hold the pieces together (Figure 11). Checked: it can fall apart."""

    kind: Literal["xor"]
    a: Operand  # noqa: F821
    b: Operand  # noqa: F821
    thicken: Literal["a", "b"] = Field("b", description="Whose edges are thickened into paper.")
    width: PositiveLength = Field(1.0, description="Width of the thickened edges (mm).")


def xor_geometry(A, B, thicken: str, width: float):
    """(A △ B) ∪ (the chosen operand's boundary, `width` wide, inside A ∪ B)."""
    from .regions import overlay

    edges = (B if thicken == "b" else A).boundary.buffer(width / 2, quad_segs=4)
    both = overlay("union", A, B)
    kept = overlay("xor", A, B)
    return overlay("union", kept, overlay("intersection", edges, both))


@node_kind(Xor, operands=("a", "b"))
def xor(node: Xor, ctx: EvalContext, a: Value, b: Value):
    A, B = paper_of(a, ctx), paper_of(b, ctx)
    return _checked("xor", lambda: xor_geometry(A, B, node.thicken, node.width), A, B, ctx)


class Group(NodeModel):
    """Several nodes taken together without a check: holes with holes make one pattern, paper
    with paper makes paper in one or several pieces (for an operator to join)."""

    kind: Literal["group"]
    of: list[Operand] = Field(min_length=1)  # noqa: F821


@node_kind(Group, operands=("of",))
def group(node: Group, ctx: EvalContext, of: list[Value]):
    from shapely.geometry import GeometryCollection

    from .regions import Pattern, as_pattern, as_pieces, union_parts

    holes = [isinstance(v, Pattern) for v in of]
    if any(holes) and not all(holes):
        ctx.fail("a group is all holes or all paper; combine paper and holes with an operator", "of")
    if all(holes):  # as_pattern merges overlapping holes itself
        return as_pattern(GeometryCollection([v.geometry for v in of]))
    return as_pieces(union_parts([v.geometry for v in of]), ctx.tolerance)
