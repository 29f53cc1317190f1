"""The `depth` helper: one photograph split into layers by intensity, a portrait in depth.

    photo: {kind: image, src: images/astronaut.png, at: [10.5, 10.5], width: 179mm, blur: 1.5px}
    portrait: {kind: depth, of: photo, layers: 4, order: dark_front, border: 8mm}
    layers:
      - {design: mat}
      - {design: portrait}          # four layers: portrait-1 (front) .. portrait-4

The multilayer thresholds of Section 3 become one layer each: layer j of n keeps the pixels
darker than its level t_j (by default 255 j / (n + 1); or `thresholds`), so a pixel is covered
by as many sheets as it is dark and the stack, lit from behind, gives back the photograph's
tones. `order: dark_front` puts the layer of the darkest pixels only at the front (the shapes
grow towards the back, and each layer shows around the ones in front); `dark_back` the other
way round. Each band is the image node with its `layers` replaced by that threshold and a ring
of paper `border` wide round the picture's edge, then connected by the image's own `connect`
step (the paper's Section 3.2), so each layer is one piece held by its ring.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Annotated, Any, Literal

from pydantic import Field, model_validator

from ..errors import Diagnostic
from ..registry import node_kind
from ..schema.base import NodeModel, PositiveLength

if TYPE_CHECKING:
    from ..context import EvalContext

Level = Annotated[float, Field(ge=0, le=255)]


class Depth(NodeModel):
    """One photograph as several layers of a shadow box, one intensity band each."""

    kind: Literal["depth"]
    of: str = Field(description="The name of an image node: the photograph and its settings.")
    layers: int = Field(ge=2, le=12, description="How many layers the photograph becomes.")
    order: Literal["dark_front", "dark_back"] = Field(
        "dark_front",
        description="dark_front: the layer of the darkest pixels only is the front one; "
        "dark_back: it is the back one.",
    )
    thresholds: list[Level] | None = Field(
        None, description="The level of each layer, darkest first (default: evenly spaced)."
    )
    border: PositiveLength = Field(
        6.0, description="The ring of paper round the picture that joins and holds each layer (mm)."
    )

    @model_validator(mode="after")
    def _levels(self):
        t = self.thresholds
        if t is not None:
            if len(t) != self.layers:
                raise ValueError(f"thresholds: give {self.layers} levels, one per layer (got {len(t)})")
            if any(b <= a for a, b in zip(t, t[1:], strict=False)):
                raise ValueError("thresholds: the levels must increase, darkest layer first")
        return self

    def levels(self) -> list[float]:
        """The level of each layer, darkest first."""
        if self.thresholds is not None:
            return list(self.thresholds)
        return [round(255 * (j + 1) / (self.layers + 1), 3) for j in range(self.layers)]


@node_kind(Depth)
def depth(node: Depth, ctx: EvalContext):
    # graph_problems refuses a depth node anywhere but as a layer's design, where the layer
    # views put its bands in its place: reaching it here is a bug
    raise RuntimeError("a depth node was evaluated as a node; it only expands into layers")


def depth_problems(scene: Any, graph: Any, positions: Any) -> list[Diagnostic]:
    """A depth node names an image node and stands only as a layer's design."""
    out: list[Diagnostic] = []
    for loc, node in sorted(graph.nodes.items(), key=lambda item: repr(item[0])):
        if node.kind != "depth":
            continue
        target = scene.nodes.get(node.of)
        if target is None:
            from ..errors import did_you_mean

            images = sorted(n for n, m in scene.nodes.items() if m.kind == "image")
            out.append(
                Diagnostic(
                    positions.lookup(loc + ("of",)),
                    f"depth: no node named '{node.of}'{did_you_mean(node.of, images)}",
                )
            )
        elif target.kind != "image":
            out.append(
                Diagnostic(
                    positions.lookup(loc + ("of",)),
                    f"depth: '{node.of}' is a {target.kind} node; a depth helper splits an image node",
                )
            )
    depth_locs = {loc for loc, n in graph.nodes.items() if n.kind == "depth"}
    if not depth_locs:
        return out
    from .model import MAX_LAYERS

    sheets = sum(graph.nodes[r].layers if r in depth_locs else 1 for r in graph.roots)
    if sheets > MAX_LAYERS:
        out.append(
            Diagnostic(
                positions.lookup(("layers",), key=True),
                f"the stack has {sheets} layers with its depth helpers' bands, over the limit of {MAX_LAYERS}",
            )
        )
    for loc in sorted(graph.operands, key=repr):
        for field, ref in sorted(graph.operands[loc].items()):
            refs = ref if isinstance(ref, list) else [ref]
            for i, r in enumerate(refs):
                if r in depth_locs:
                    where = loc + ((field, i) if isinstance(ref, list) else (field,))
                    out.append(
                        Diagnostic(
                            positions.lookup(where),
                            "a depth node makes several layers: write it as a layer's design "
                            "under layers:, not as an operand",
                        )
                    )
    if not graph.roots and graph.root in depth_locs:
        out.append(
            Diagnostic(
                positions.lookup(("design",)),
                "a depth node makes several layers: write it as a layer's design under layers:",
            )
        )
    return out


def bands(node: Depth, image: Any, base_dir, allowed_dirs, limits) -> list[Any]:
    """The image node of each layer, front to back: `image` with its layers replaced by the
    band's threshold and the ring of paper round the picture (percentages of its pixel size,
    which is read from the file's header)."""
    from ..context import find_file
    from ..image.node import ThresholdLayer, image_size

    path = find_file(image.src, base_dir, allowed_dirs, limits.max_file_bytes)
    size, why = image_size(path, limits.max_pixels)
    if size is None:
        raise ValueError(why)
    w_px, h_px = size
    width_mm = image.width if image.width is not None else image.height * w_px / h_px
    height_mm = image.height if image.height is not None else image.width * h_px / w_px
    bx = min(50.0, 100 * node.border / width_mm)
    by = min(50.0, 100 * node.border / height_mm)

    def pc(v: float) -> str:
        return f"{v:.6g}%"

    ring = [
        (0, 0, 100, by),
        (0, 100 - by, 100, 100),
        (0, 0, bx, 100),
        (100 - bx, 0, 100, 100),
    ]
    out = []
    for level in node.levels():
        layers = [ThresholdLayer(kind="threshold", interval=(0, level))]
        layers += [
            ThresholdLayer(
                kind="threshold",
                interval=(0, 255),
                rect=tuple(pc(v) for v in r),
                feather=0.0,
            )
            for r in ring
        ]
        out.append(image.model_copy(update={"layers": layers}))
    return out if node.order == "dark_front" else out[::-1]
