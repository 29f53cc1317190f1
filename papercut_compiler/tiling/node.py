"""The `tiling` leaf: one of the 81 isohedral tilings (Section 4), as a lattice of thickened
edges (paper) or as its tiles shrunk to holes (`as: holes`), clipped to another node."""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Literal

from pydantic import BeforeValidator, Field, WithJsonSchema, model_validator

from ..registry import node_kind, node_precheck
from ..schema.base import (
    Angle,
    LatticeBorder,
    LatticeLine,
    LatticeMinHole,
    LatticeRim,
    NodeModel,
    Point,
    PositiveLength,
)
from .presets import PRESETS

if TYPE_CHECKING:
    from ..context import EvalContext
    from ..errors import Diagnostic
    from ..precheck import PrecheckContext
    from ..regions import Value

IH_TYPES = (
    "IH01", "IH02", "IH03", "IH04", "IH05", "IH06", "IH07", "IH08", "IH09", "IH10", "IH11",
    "IH12", "IH13", "IH14", "IH15", "IH16", "IH17", "IH18", "IH20", "IH21", "IH22", "IH23",
    "IH24", "IH25", "IH26", "IH27", "IH28", "IH29", "IH30", "IH31", "IH32", "IH33", "IH34",
    "IH36", "IH37", "IH38", "IH39", "IH40", "IH41", "IH42", "IH43", "IH44", "IH45", "IH46",
    "IH47", "IH49", "IH50", "IH51", "IH52", "IH53", "IH54", "IH55", "IH56", "IH57", "IH58",
    "IH59", "IH61", "IH62", "IH64", "IH66", "IH67", "IH68", "IH69", "IH71", "IH72", "IH73",
    "IH74", "IH76", "IH77", "IH78", "IH79", "IH81", "IH82", "IH83", "IH84", "IH85", "IH86",
    "IH88", "IH90", "IH91", "IH93",
)  # fmt: skip
"""The 81 isohedral types with free parameters, as `tactile.tiling_types` numbers them."""

PRESET_NAMES = tuple(sorted(PRESETS))


def _ih_type(value: object) -> str:
    """`IH41`, `ih41` or 41 -> `IH41`; anything else is refused with the nearest types named."""
    text = f"IH{value:02d}" if isinstance(value, int) and not isinstance(value, bool) else value
    if not isinstance(text, str):
        raise ValueError("expected an isohedral type such as IH41")
    name = text.strip().upper()
    if name in IH_TYPES:
        return name
    digits = name[2:] if name.startswith("IH") else name
    if digits.isdigit():
        n = int(digits)
        near = sorted(IH_TYPES, key=lambda t: (abs(int(t[2:]) - n), t))[:2]
        skipped = ", ".join(str(k) for k in range(1, 94) if f"IH{k:02d}" not in IH_TYPES)
        raise ValueError(
            f"'{text}' is not one of the 81 isohedral types with free parameters (IH01 to IH93 "
            f"but {skipped}); the nearest are {near[0]} and {near[1]}"
        )
    raise ValueError(f"'{text}' is not an isohedral type; write IH01 to IH93, e.g. IH41")


IHType = Annotated[
    str,
    BeforeValidator(_ih_type),
    WithJsonSchema({"enum": list(IH_TYPES), "description": "Isohedral type, IH01 to IH93."}),
]


class Tiling(NodeModel):
    """An isohedral tiling: `type` (or a `preset`), scaled so one tile has area `cell`^2."""

    kind: Literal["tiling"]
    type: IHType | None = Field(None, description="Isohedral type, IH01 to IH93.")
    preset: Literal[PRESET_NAMES] | None = Field(
        None, description="A lattice from Chinese lattice-work; fields given here override it."
    )
    params: list[float] | None = Field(
        None, description="Tiling-vertex parameters (as many as the type has); default: Tactile's."
    )
    edges: list[list[tuple[float, float]]] | None = Field(
        None,
        description=(
            "Per edge shape, Bezier control points in the edge's frame, (0,0) to (1,0); [] is "
            "straight. U and S edges: the first half's points (the rest by symmetry); I: []."
        ),
    )
    cell: PositiveLength = Field(10.0, description="Tile size: each tile has area cell^2.")
    line: LatticeLine = 1.0
    border: LatticeBorder = None
    min_hole: LatticeMinHole = None
    rim: LatticeRim = True
    rotation: Angle = 0.0
    offset: Point = Field((0.0, 0.0), description="Shift of the tiling from the clip's centre.")
    clip: Operand | None = Field(  # noqa: F821
        None, description="The area to tile (default: the sheet inside its margin)."
    )
    as_: Literal["paper", "holes"] = Field(
        "paper",
        alias="as",
        description="paper: the lattice of thickened edges. holes: the tiles, shrunk, as holes.",
    )

    @model_validator(mode="after")
    def _type_or_preset(self) -> Tiling:
        if self.type is None and self.preset is None:
            raise ValueError("give a tiling `type` (IH01 to IH93) or a `preset`")
        return self


def _settings(node: Tiling) -> dict:
    given = {
        k: getattr(node, k) for k in ("type", "params", "edges") if getattr(node, k) is not None
    }
    out = {"params": None, "edges": None, "rotation": node.rotation}
    if node.preset is not None:
        out.update(PRESETS[node.preset])
        if "rotation" in node.model_fields_set:
            out["rotation"] = node.rotation
        if "type" in given and given["type"] != out["type"]:
            out["params"] = out["edges"] = None
    out.update(given)
    return out


def param_count_problem(tiling, params) -> str | None:
    """Why `params` do not fit a tactile tiling: the wrong count (its defaults named)."""
    if params is None:
        return None
    expected = tiling.num_parameters
    if len(params) == expected:
        return None
    defaults = ", ".join(f"{p:.3g}" for p in tiling.parameters)
    name = f"IH{tiling.tiling_type:02d}"
    return (
        f"{name} takes {expected} tiling-vertex parameter"
        f"{'' if expected == 1 else 's'}, got {len(params)}"
        + (f" (its defaults are [{defaults}])" if expected else "")
    )


def edge_count_problem(tiling, edges) -> str | None:
    """Why `edges` do not fit a tactile tiling: not one entry per edge shape."""
    from tactile import EdgeShape

    letters = [EdgeShape(s).name for s in tiling.edge_shapes]
    if edges is None or len(edges) == len(letters):
        return None
    return (
        f"IH{tiling.tiling_type:02d} has {len(letters)} edge shape"
        f"{'' if len(letters) == 1 else 's'} ({', '.join(letters)}); give {len(letters)} "
        f"entries in `edges` ([] for a straight edge), got {len(edges)}"
    )


def edge_shape_problem(shape: str, control) -> str | None:
    """Why these control points cannot shape an edge of this symmetry letter, or None."""
    if control and shape == "I":
        return "an I edge is symmetric both ways, so it must stay straight: give []"
    return None


def collapse_problem(tiling) -> str | None:
    """Why a tactile tiling's parameters cannot be scaled to a cell: its tiles have no area."""
    t1, t2 = tiling.t1, tiling.t2
    if abs(t1.x * t2.y - t1.y * t2.x) / tiling.num_aspects < 1e-9:
        return f"these parameters collapse the IH{tiling.tiling_type:02d} tiling to no area"
    return None


def _field(node: Tiling, field: str) -> str:
    """The field a problem of the tiling's settings is reported at: the preset's, if the
    preset set it rather than the node."""
    return field if field in node.model_fields_set or node.preset is None else "preset"


def _vertex_estimate(area: float, cell: float, per_tile: int) -> int:
    """The vertices of the tiles covering `area` (mm²): a fifth more tiles than fit, to count
    those the edge cuts, and 50 more for a small area, each with `per_tile` vertices."""
    return int(area / cell**2 * 1.2 + 50) * per_tile


@node_precheck(Tiling)
def _tiling_check(node: Tiling, pctx: PrecheckContext) -> list[Diagnostic]:
    from tactile import IsohedralTiling

    s = _settings(node)
    tiling = IsohedralTiling(int(s["type"][2:]))
    for field, problem in (
        ("params", param_count_problem(tiling, s["params"])),
        ("edges", edge_count_problem(tiling, s["edges"])),
    ):
        if problem:
            return [pctx.error(problem, _field(node, field))]
    from tactile import EdgeShape

    letters = [EdgeShape(e).name for e in tiling.edge_shapes]
    for i, (letter, control) in enumerate(zip(letters, s["edges"] or [], strict=False)):
        if problem := edge_shape_problem(letter, control):
            name = f"IH{tiling.tiling_type:02d}"
            return [pctx.error(f"edge shape {i} of {name}: {problem}", _field(node, "edges"))]
    if s["params"] is not None:
        tiling.parameters = [float(p) for p in s["params"]]
        if problem := collapse_problem(tiling):
            return [pctx.error(problem, _field(node, "params"))]
    if node.clip is not None or pctx.sheet is None:
        return []  # the clip's area is known once it is evaluated
    sheet = pctx.sheet
    area = max(0.0, sheet.width - 2 * sheet.margin) * max(0.0, sheet.height - 2 * sheet.margin)
    # the build's estimate, with the fewest vertices a tile has (curved edges have more)
    return pctx.vertices(_vertex_estimate(area, node.cell, len(tiling.vertices)), "cell")


@node_kind(Tiling, operands=("clip",))
def tiling(node: Tiling, ctx: EvalContext, clip: Value | None = None) -> Value:
    from ..lattice import cell_holes, clip_area, finish
    from . import isohedral as ih

    s = _settings(node)
    area = clip_area(clip, ctx)
    number = int(s["type"][2:])
    try:
        t = ih.make_tiling(number, s["params"])
        scale = ih.scale_for(t, node.cell)
        outline = ih.prototile(t, s["edges"], scale, ctx.tolerance)
    except ih.TilingProblem as exc:
        ctx.fail(str(exc), _field(node, exc.field))
    x0, y0, x1, y1 = area.bounds
    origin = ((x0 + x1) / 2 + node.offset[0], (y0 + y1) / 2 + node.offset[1])
    ctx.check_vertices(_vertex_estimate(area.area, node.cell, len(outline)), "cell")
    cells = ih.tiles(t, outline, ih.placement(scale, s["rotation"], origin), area.bounds)
    line = node.line
    border = line if node.border is None else node.border
    min_hole = line if node.min_hole is None else node.min_hole
    holes = cell_holes(cells, area, line, border, min_hole, node.rim)
    return finish(node, ctx, clip, area, holes, "tile")
