"""The top of a scene file: version, name, sheet, material, machine, outputs, nodes, and the
design, or the layers of a shadow box (layers/model.py) and how they stack."""

from __future__ import annotations

from typing import Annotated, Any, Literal

from pydantic import Field, StringConstraints, create_model

from ..devices.settings import Machine
from ..manufacture.settings import Material
from .base import NodeModel, NonNegativeLength, PositiveLength

NodeName = Annotated[str, StringConstraints(pattern=r"^[A-Za-z_][A-Za-z0-9_-]*$")]


class Sheet(NodeModel):
    """The sheet of paper the design is cut from."""

    width: PositiveLength
    height: PositiveLength
    margin: NonNegativeLength = Field(
        10.0, description="Border kept free of cuts; patterns are backed by the sheet inside it."
    )


_SCENE: Any = None


def scene_model() -> type[NodeModel]:
    """The Scene model, built once every node kind and output format is known."""
    global _SCENE
    if _SCENE is None:
        from ..layers.model import MAX_LAYERS, STACK_OUTPUTS, StackSettings, layer_model
        from ..registry import EMITTERS, node_types

        node, operand = node_types()
        output = Literal[tuple(EMITTERS) + STACK_OUTPUTS]  # type: ignore[valid-type]
        _SCENE = create_model(
            "Scene",
            __base__=NodeModel,
            __doc__="A paper-cut scene: named nodes and the root design made from them.",
            version=(Literal[1], Field(description="Scene language version.")),
            name=(str, Field(min_length=1, description="The design's name, shown in outputs.")),
            description=(str, ""),
            sheet=(Sheet, ...),
            material=(Material, Field(default_factory=Material)),
            machine=(Machine, Field(default_factory=Machine)),
            outputs=(
                list[output],
                Field(
                    default_factory=lambda: ["pdf", "hpgl", "svg"],
                    description="Output formats to write.",
                ),
            ),
            tolerance=(
                PositiveLength,
                Field(0.02, description="Chord tolerance for flattening curves (mm)."),
            ),
            nodes=(
                dict[NodeName, node],
                Field(default_factory=dict, description="Named nodes, referenced by name."),
            ),
            design=(
                operand | None,
                Field(None, description="The root design: a node name or a node."),
            ),
            layers=(
                list[layer_model(operand)] | None,
                Field(
                    None,
                    min_length=1,
                    max_length=MAX_LAYERS,
                    description="A shadow box instead of `design`: the layers, front to back.",
                ),
            ),
            stack=(
                StackSettings,
                Field(default_factory=StackSettings, description="How the layers stack."),
            ),
        )
    return _SCENE


def json_schema() -> dict:
    """The JSON Schema of the scene language (2020-12 dialect)."""
    schema = scene_model().model_json_schema(by_alias=True)
    return {
        "$schema": "https://json-schema.org/draft/2020-12/schema",
        "$id": "https://papercut-compiler.invalid/schemas/scene.schema.json",
        **schema,
    }
