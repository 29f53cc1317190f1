"""Symmetry nodes: `rosette` (a node repeated about a centre, cyclic or dihedral of order n)
and `annuli` (concentric bands, each filled with its own node at its own order), as
traditional round paper-cuts are made (the paper's future work, after Liu et al.)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field, model_validator

from ..registry import node_kind
from ..schema.base import Angle, NodeModel, NonNegativeLength, Point

if TYPE_CHECKING:
    from ..context import EvalContext
    from ..regions import Value

Symmetry = Literal["cyclic", "dihedral"]


def _center(center, ctx: EvalContext) -> tuple[float, float]:
    return tuple(center) if center is not None else (ctx.sheet.width / 2, ctx.sheet.height / 2)


class Rosette(NodeModel):
    """`of` repeated about `center`: n rotations (cyclic), or n rotations and their mirror
    images (dihedral, as a sheet folded n times and cut)."""

    kind: Literal["rosette"]
    of: Operand  # noqa: F821
    order: int = Field(ge=1, le=720, description="n: the number of rotated copies.")
    symmetry: Symmetry = "dihedral"
    center: Point | None = Field(None, description="Centre of symmetry (default: the sheet's).")
    axis: Angle = Field(90.0, description="Direction of a mirror line (dihedral), degrees.")
    fold: bool = Field(
        False, description="Use only the part of `of` in one wedge, as when cutting folded paper."
    )


@node_kind(Rosette, operands=("of",))
def rosette(node: Rosette, ctx: EvalContext, of: Value) -> Value:
    import shapely

    from ..regions import Pattern, as_pattern, as_pieces
    from .geometry import rosette as repeat

    center = _center(node.center, ctx)
    dihedral = node.symmetry == "dihedral"
    copies = node.order * (2 if dihedral else 1)
    ctx.check_vertices(int(shapely.get_num_coordinates(of.geometry)) * copies, "order")
    geom = repeat(of.geometry, center, node.order, dihedral, node.axis, node.fold)
    if geom.is_empty:
        ctx.fail("nothing of `of` lies in the folded wedge: move it or turn `axis`", "of")
    return as_pattern(geom) if isinstance(of, Pattern) else as_pieces(geom, ctx.tolerance)


class Annuli(NodeModel):
    """Concentric bands about `center` between successive `radii`; band i is `fills[i]`
    repeated at order `orders[i]`. Pattern fills are cut as holes; paper fills stay paper and
    the rest of their band is cut away. A paper ring `rim` wide separates the bands."""

    kind: Literal["annuli"]
    center: Point | None = Field(None, description="Centre of the bands (default: the sheet's).")
    radii: list[NonNegativeLength] = Field(
        min_length=2, description="Band boundaries from the inside out; the first may be 0."
    )
    fills: list[Operand] = Field(  # noqa: F821
        min_length=1, description="One node per band, drawn where one of its copies goes."
    )
    orders: list[int] = Field(min_length=1, description="The symmetry order of each band.")
    symmetry: Symmetry | list[Symmetry] = "dihedral"
    axis: Angle = Field(90.0, description="Direction of a mirror line of every band, degrees.")
    fold: bool = Field(False, description="Use only each fill's part in one wedge.")
    rim: NonNegativeLength = Field(1.0, description="Width of the paper ring between bands.")
    min_hole: NonNegativeLength | None = Field(
        None, description="Holes narrower than this are left as paper (default: the rim width)."
    )

    @model_validator(mode="after")
    def _bands_agree(self) -> Annuli:
        n = len(self.fills)
        if len(self.radii) != n + 1:
            raise ValueError(
                f"{n} fills need {n + 1} radii (band boundaries), got {len(self.radii)}"
            )
        if len(self.orders) != n:
            raise ValueError(f"{n} fills need {n} orders, got {len(self.orders)}")
        if any(o < 1 for o in self.orders):
            raise ValueError("every order must be at least 1")
        if isinstance(self.symmetry, list) and len(self.symmetry) != n:
            raise ValueError(f"{n} fills need one symmetry or {n}, got {len(self.symmetry)}")
        if any(b <= a for a, b in zip(self.radii, self.radii[1:], strict=False)):
            raise ValueError("radii must increase from the inside out")
        return self


@node_kind(Annuli, operands=("fills",))
def annuli(node: Annuli, ctx: EvalContext, fills: list[Value]) -> Value:
    import math

    import shapely

    from ..lattice import wide_enough
    from ..regions import NotOnePiece, Pattern, as_region, overlay, overlay_all, polygons_of
    from .geometry import annulus, rosette

    center = _center(node.center, ctx)
    kinds = node.symmetry if isinstance(node.symmetry, list) else [node.symmetry] * len(fills)
    r, rim = node.radii, node.rim
    min_hole = rim if node.min_hole is None else node.min_hole
    # Circles whose vertices every band's group maps onto themselves (see symmetry.geometry).
    multiple = math.lcm(*node.orders) * 2
    disc = annulus(center, 0.0, r[-1], ctx.tolerance, multiple, node.axis)
    holes = []
    for i, fill in enumerate(fills):
        copies = node.orders[i] * (2 if kinds[i] == "dihedral" else 1)
        ctx.check_vertices(int(shapely.get_num_coordinates(fill.geometry)) * copies, "orders", i)
        inner = r[i] + rim / 2 if r[i] > 0 else 0.0
        outer = r[i + 1] - (rim if i == len(fills) - 1 else rim / 2)
        if outer <= inner:
            ctx.fail(f"band {i} is narrower than its rims: widen it or make `rim` smaller", "radii")
        band = annulus(center, inner, outer, ctx.tolerance, multiple, node.axis)
        rep = rosette(
            fill.geometry, center, node.orders[i], kinds[i] == "dihedral", node.axis, node.fold
        )
        if isinstance(fill, Pattern):
            cut = overlay("intersection", rep, band)
        else:
            cut = overlay("difference", band, rep)
        holes.extend(wide_enough(polygons_of(cut), min_hole))
    paper = overlay("difference", disc, overlay_all(holes))
    try:
        return as_region(paper, ctx.tolerance)
    except NotOnePiece as exc:
        ctx.invalid(
            f"the annuli fall apart: {exc}. Paper motifs in a band must touch its rims or each "
            "other; hole motifs must not cut a band's paper in two"
        )
