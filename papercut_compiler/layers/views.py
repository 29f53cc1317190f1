"""Each layer of a layered scene seen as a scene of its own, so that it is checked exactly as a
design is: its design the root, its material the scene's with its own keys, the messages about
"the design" placed at the layer's `design:` and every message starting with the layer's name.
"""

from __future__ import annotations

import dataclasses
from dataclasses import dataclass
from typing import Any

from ..errors import Diagnostic, SceneError


@dataclass(frozen=True)
class LayerView:
    """Layer `index` (0 is the front) of a layered scene, as `pipeline` functions take a scene."""

    index: int
    name: str | None
    loaded: Any  # pipeline.LoadedScene: the scene with this layer's design and material
    graph: Any  # resolve.Graph rooted at this layer's design
    color: str
    opacity: float
    gap: float  # the gap behind this layer (mm)

    @property
    def label(self) -> str:
        """How messages name the layer: `layer 2 (trees)`, counted from 1 at the front."""
        return f"layer {self.index + 1}" + (f" ({self.name})" if self.name else "")

    @property
    def stem(self) -> str:
        return f"layer{self.index + 1}"

    def said(self, diagnostic: Diagnostic) -> Diagnostic:
        """A diagnostic about this layer, its message starting with the layer's label."""
        return dataclasses.replace(diagnostic, message=f"{self.label}: {diagnostic.message}")


class LayerPositions:
    """A scene's positions where `("design", ...)` is the layer's design: the pipeline places
    messages about the whole design at `("design",)`."""

    def __init__(self, base: Any, index: int) -> None:
        self.base = base
        self.prefix = ("layers", index)

    def lookup(self, loc: tuple, *, key: bool = False):
        loc = tuple(loc)
        if loc[:1] == ("design",):
            loc = self.prefix + loc
        return self.base.lookup(loc, key=key)

    def __getattr__(self, name: str) -> Any:
        return getattr(self.base, name)


def is_layered(scene: Any) -> bool:
    return bool(getattr(scene, "layers", None))


def shape_problems(scene: Any, positions: Any) -> list[Diagnostic]:
    """A scene has a `design` or `layers`, not both, nor neither; the stack's outputs belong to
    layered scenes."""
    from .model import STACK_OUTPUTS

    out: list[Diagnostic] = []
    if scene.design is None and not scene.layers:
        out.append(
            Diagnostic(positions.lookup(()), "the scene needs 'design' (or 'layers' for a shadow box)")
        )
    elif scene.design is not None and scene.layers:
        out.append(
            Diagnostic(
                positions.lookup(("layers",), key=True),
                "a scene has either 'design' or 'layers', not both",
            )
        )
    for i, fmt in enumerate(scene.outputs):
        if fmt in STACK_OUTPUTS and scene.layers and not _available(fmt):
            out.append(
                Diagnostic(
                    positions.lookup(("outputs", i)),
                    f"output '{fmt}' is not available: this installation has no "
                    f"papercut_compiler/layers/{_MODULES[fmt]}.py",
                )
            )
    if not scene.layers:
        for i, fmt in enumerate(scene.outputs):
            if fmt in STACK_OUTPUTS:
                out.append(
                    Diagnostic(
                        positions.lookup(("outputs", i)),
                        f"output '{fmt}' is made from the layers of a shadow box; this scene has no 'layers'",
                    )
                )
    names: dict[str, int] = {}
    for i, layer in enumerate(scene.layers or ()):
        if layer.name is not None and layer.name in names:
            out.append(
                Diagnostic(
                    positions.lookup(("layers", i, "name")),
                    f"layer name '{layer.name}' is used by layer {names[layer.name] + 1} too",
                )
            )
        names.setdefault(layer.name or "", i)
    return out


_MODULES = {"lightbox": "lightbox", "glb": "model3d", "3mf": "model3d"}


def _available(fmt: str) -> bool:
    """Whether the module that writes a stack output is installed (looked up, not imported)."""
    from importlib.util import find_spec

    return find_spec(f"papercut_compiler.layers.{_MODULES[fmt]}") is not None


def check_shape(scene: Any, positions: Any) -> None:
    problems = shape_problems(scene, positions)
    if problems:
        raise SceneError(problems)


def layer_name(layer: Any) -> str | None:
    if layer.name is not None:
        return layer.name
    return layer.design if isinstance(layer.design, str) else None


def layer_views(loaded: Any, graph: Any) -> list[LayerView]:
    """One view per layer, front to back."""
    from ..pipeline import LoadedScene
    from ..resolve import Graph

    scene = loaded.scene
    views = []
    for i, (layer, root) in enumerate(zip(scene.layers, graph.roots, strict=True)):
        material = layer.material.limits(scene.material)
        own = scene.model_copy(update={"design": layer.design, "material": material})
        reach = _reachable(graph, root)
        sub = Graph(
            graph.nodes, graph.operands, root, tuple(loc for loc in graph.order if loc in reach)
        )
        view_loaded = LoadedScene(loaded.path, loaded.display, own, LayerPositions(loaded.positions, i))
        gap = scene.stack.spacing if layer.spacer is None else layer.spacer
        views.append(
            LayerView(
                i,
                layer_name(layer),
                view_loaded,
                sub,
                layer.material.color.lower(),
                layer.material.opacity,
                gap,
            )
        )
    return views


def _reachable(graph: Any, root: tuple) -> set:
    seen = {root}
    todo = [root]
    while todo:
        for ref in graph.operands[todo.pop()].values():
            for r in ref if isinstance(ref, list) else [ref]:
                if r not in seen:
                    seen.add(r)
                    todo.append(r)
    return seen
