"""The scene's `layers:` and `stack:` sections: a shadow box, front to back.

A layered scene writes `layers:` instead of `design:`; each layer is a design (a node name or a
node written inline) with its own material (the scene's, with the keys the layer sets), the
gap behind it, and a name for its messages and files.
"""

from __future__ import annotations

import re
from typing import Any, Literal

from pydantic import ConfigDict, Field, create_model, field_validator

from ..errors import quote
from ..manufacture.settings import Material
from ..schema.base import NodeModel, NonNegativeLength, PositiveLength

COLOR_PATTERN = r"^#[0-9a-fA-F]{6}$"
DEFAULT_COLOR = "#f4efe6"
"""An off-white card: the paper of most shadow boxes."""

MAX_LAYERS = 32
"""The most sheets a stack may have, its depth helpers' bands counted (each is a design to
check and a set of files; a real shadow box has a handful)."""

STACK_OUTPUTS: tuple[str, ...] = ("glb", "3mf", "lightbox")
"""Outputs of the whole stack of a layered scene (layers/lightbox.py, layers/model3d.py)."""
STACK_SUFFIXES = {"glb": ".glb", "3mf": ".3mf", "lightbox": ".lightbox.png"}


class LayerMaterial(Material):
    """A layer's paper: the scene's material limits, overridden by the keys written here, and
    the colour of the card (for the previews and the PDF pages)."""

    model_config = ConfigDict(extra="forbid", frozen=True, allow_inf_nan=False)

    color: str = Field(
        DEFAULT_COLOR,
        description="The card's colour, #rrggbb.",
        json_schema_extra={"pattern": COLOR_PATTERN},
    )
    opacity: float = Field(
        0.85, ge=0, le=1, description="How much of the light one sheet of this card stops (0..1)."
    )

    @field_validator("color")
    @classmethod
    def _hex(cls, value: str) -> str:
        if not re.fullmatch(COLOR_PATTERN, value):
            raise ValueError(f"{quote(value)} is not a colour: write #rrggbb, like #1b1b1b")
        return value.lower()

    def limits(self, scene_material: Material) -> Material:
        """The scene's material with the limits this layer sets put over it."""
        own = {k: getattr(self, k) for k in self.model_fields_set if k in Material.model_fields}
        return scene_material.model_copy(update=own) if own else scene_material


class StackSettings(NodeModel):
    """How the layers are stacked: the gaps, the card, the light, how they are lined up."""

    spacing: NonNegativeLength = Field(
        3.0, description="The gap between two layers (mm), unless a layer sets its `spacer`."
    )
    paper_thickness: PositiveLength = Field(0.3, description="The card's thickness (mm).")
    light: Literal["back", "front"] = Field(
        "back", description="back: a light box behind the stack. front: a shadow box lit from the front."
    )
    registration: Literal["holes", "marks", "none"] = Field(
        "holes",
        description="holes: the same round pin holes cut in every layer; marks: the same "
        "cross-shaped marks; none.",
    )
    registration_size: PositiveLength = Field(
        3.0, le=50, description="The registration holes' diameter, or the marks' span (mm)."
    )
    spacers: bool = Field(
        False, description="Also write spacer frames: the sheet with the front layer's window."
    )
    preview_dpi: float = Field(
        100.0, gt=0, le=600, description="Resolution of the light-box preview (dots per inch)."
    )


_LAYER: Any = None


def layer_model(operand: Any) -> type[NodeModel]:
    """The model of one entry of `layers:`, its `design` an operand like the scene's."""
    global _LAYER
    if _LAYER is None:
        _LAYER = create_model(
            "Layer",
            __base__=NodeModel,
            __doc__="One layer of a shadow box: a design cut from its own sheet.",
            design=(operand, Field(description="The layer's design: a node name or a node.")),
            material=(
                LayerMaterial,
                Field(default_factory=LayerMaterial, description="This layer's card and limits."),
            ),
            spacer=(
                NonNegativeLength | None,
                Field(None, description="The gap behind this layer (mm); default stack.spacing."),
            ),
            name=(
                str | None,
                Field(
                    None,
                    pattern=r"^[A-Za-z_][A-Za-z0-9_-]*$",
                    description="The layer's name in messages (default: its design's name).",
                ),
            ),
        )
    return _LAYER
