"""Building blocks of every node model: the base class, lengths, angles, points, operands.

Operand fields are annotated with the forward reference `Operand` (a node name, or a node
written inline); `registry.build_node_union` resolves it once every node kind is known.
"""

from __future__ import annotations

from typing import Annotated, ClassVar, Literal

from pydantic import BaseModel, BeforeValidator, ConfigDict, Field, WithJsonSchema

from ..units import ANGLE_PATTERN, LENGTH_PATTERN, parse_angle, parse_length

Length = Annotated[
    float,
    BeforeValidator(parse_length),
    WithJsonSchema(
        {
            "anyOf": [{"type": "number"}, {"type": "string", "pattern": LENGTH_PATTERN}],
            "description": "A length: a number (mm) or a string with a unit: 12mm, 1cm, 0.5in, 10pt.",
        }
    ),
]
Angle = Annotated[
    float,
    BeforeValidator(parse_angle),
    WithJsonSchema(
        {
            "anyOf": [{"type": "number"}, {"type": "string", "pattern": ANGLE_PATTERN}],
            "description": "An angle in degrees: 30 or 30deg.",
        }
    ),
]
PositiveLength = Annotated[Length, Field(gt=0)]
NonNegativeLength = Annotated[Length, Field(ge=0)]
Point = tuple[Length, Length]

# The fields by which a lattice leaf (tiling, voronoi) turns its cells into paper (lattice.py)
LatticeLine = Annotated[PositiveLength, Field(description="Width of the paper along each edge.")]
LatticeBorder = Annotated[
    NonNegativeLength | None,
    Field(description="Paper rim kept along the clip's boundary (default: the line width)."),
]
LatticeMinHole = Annotated[
    NonNegativeLength | None,
    Field(description="Holes narrower than this are left as paper (default: the line width)."),
]
LatticeRim = Annotated[
    bool,
    Field(
        description=(
            "Keep the clip's outline as the rim: a sliver of a cell that the clip's edge leaves "
            "joins its neighbour instead of staying paper (false: slivers stay paper)."
        )
    ),
]
"""A point [x, y] on the sheet, in mm (y up, origin at the lower left)."""


class NodeModel(BaseModel):
    """Base of every node kind: frozen, unknown keys rejected, `kind` is the tag."""

    model_config = ConfigDict(
        extra="forbid", frozen=True, populate_by_name=True, defer_build=True, allow_inf_nan=False
    )

    file_fields: ClassVar[tuple[str, ...]] = ()
    """The fields that name a file to read, relative to the scene's folder. `papercut check`
    sees that each one is there (and inside the allowed folders) without evaluating anything;
    a model's nested models (a mask foreground) declare their own."""

    def named_files(self) -> dict[str, str]:
        """Field -> file name of the files this model reads: by default the `file_fields`
        that are set. A model whose field is not always a file (a font name) narrows it."""
        return {f: v for f in self.file_fields if isinstance(v := getattr(self, f), str)}


class ShapeRole(NodeModel):
    """Mixin for leaves that can be paper (a shape) or holes (a pattern to cut from paper)."""

    as_: Literal["paper", "holes"] = Field(
        "paper",
        alias="as",
        description="paper: the shape is paper. holes: the shape is a hole to cut from paper.",
    )
