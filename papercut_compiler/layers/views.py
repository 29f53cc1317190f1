"""Each layer of a layered scene seen as a scene of its own, so that it is checked exactly as a
design is: its design the root, its material the scene's with its own keys, the messages about
"the design" placed at the layer's `design:` and every message starting with the layer's name.
"""

from __future__ import annotations

import dataclasses
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

from ..errors import DesignError, Diagnostic, SceneError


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


class LayerErrors:
    """Every layer's errors, collected so that all of them are reported at once, each naming
    its layer: scene errors first (a layer that cannot be read), then the design errors."""

    def __init__(self) -> None:
        self.scene: list[Diagnostic] = []
        self.design: list[Diagnostic] = []

    def run(self, view: LayerView, work: Callable[[], Any], on_design_error=None) -> Any:
        """work(), or None after its SceneError or DesignError is collected for `view`
        (`on_design_error(exc)` is called first with the DesignError)."""
        try:
            return work()
        except SceneError as exc:
            self.scene.extend(view.said(d) for d in exc.diagnostics)
        except DesignError as exc:
            if on_design_error is not None:
                on_design_error(exc)
            self.design.extend(view.said(d) for d in exc.diagnostics)
        return None

    def raise_if_any(self, said: list[Diagnostic] = ()) -> None:
        """SceneError with every error when a layer had a scene error, else DesignError with
        `said` (the layers' notes and warnings) and the design errors when there are any."""
        if self.scene:
            raise SceneError(self.scene + self.design)
        if self.design:
            raise DesignError(list(said) + self.design)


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


def layer_name(layer: Any) -> str | None:
    if layer.name is not None:
        return layer.name
    return layer.design if isinstance(layer.design, str) else None


def layer_views(loaded: Any, graph: Any, allow_dirs=(), limits: Any = None) -> list[LayerView]:
    """One view per layer, front to back; a layer whose design is a `depth` node is one view
    per band of the photograph (layers/depth.py), named after it: portrait-1, portrait-2, ..."""
    from ..context import Limits
    from ..pipeline import LoadedScene
    from ..resolve import Graph, reachable_from

    scene = loaded.scene
    limits = limits or Limits()
    views: list[LayerView] = []
    for i, (layer, root) in enumerate(zip(scene.layers, graph.roots, strict=True)):
        material = layer.material.limits(scene.material)
        own = scene.model_copy(update={"design": layer.design, "material": material})
        positions = LayerPositions(loaded.positions, i)
        gap = scene.stack.spacing if layer.spacer is None else layer.spacer
        name = layer_name(layer)
        node = graph.nodes[root]
        if node.kind == "depth":
            parts = _depth_graphs(graph, root, node, scene, loaded, allow_dirs, limits, positions)
        else:
            reach = reachable_from([root], graph.operands)
            order = tuple(loc for loc in graph.order if loc in reach)
            parts = [Graph(graph.nodes, graph.operands, root, order)]
        for j, sub in enumerate(parts):
            views.append(
                LayerView(
                    len(views),
                    name if len(parts) == 1 else f"{name or 'depth'}-{j + 1}",
                    LoadedScene(loaded.path, loaded.display, own, positions),
                    sub,
                    layer.material.color.lower(),
                    layer.material.opacity,
                    gap,
                )
            )
    return views


def _depth_graphs(graph, root, node, scene, loaded, allow_dirs, limits, positions) -> list:
    """A graph per band of a depth node: its root a node of its own, the band's image node
    (at a data path below the depth node's, where messages fall back to the depth node)."""
    from ..context import FileProblem
    from ..resolve import Graph
    from .depth import bands

    image = scene.nodes[node.of]
    try:
        made = bands(node, image, loaded.path.parent, allow_dirs, limits)
    except (FileProblem, ValueError) as exc:
        raise SceneError([Diagnostic(positions.lookup(root + ("of",)), f"depth: {exc}")]) from None
    out = []
    for j, band in enumerate(made):
        loc = root + ("band", j + 1)
        nodes = {**graph.nodes, loc: band}
        operands = {**graph.operands, loc: {}}
        out.append(Graph(nodes, operands, loc, (loc,)))
    return out

