"""The tables: node kinds (leaves, operators, transforms) and output formats.

Adding a node kind is one new module plus one line in NODE_MODULES. A node module defines its
pydantic model (the AST node, tagged by `kind`) and registers its evaluation function:

    class Circle(ShapeRole):
        kind: Literal["circle"]
        ...

    @node_kind(Circle)
    def circle(node: Circle, ctx: EvalContext) -> BaseGeometry | Value: ...

    @node_kind(Over, operands=("a", "b"))
    def over(node: Over, ctx: EvalContext, a: Value, b: Value) -> Value: ...

A node module may also register a pre-check, run by `papercut check` and before any build
(precheck.py): what is wrong with the node that needs no geometry, and the work it would do:

    @node_precheck(Circle)
    def _circle_work(node: Circle, pctx: PrecheckContext) -> list[Diagnostic]: ...

Operand fields hold a node name or an inline node (or a list of them); the evaluator passes
their values as keyword arguments of the same names. A leaf may return raw shapely geometry:
it then becomes paper or holes by the node's `as` field. Node modules import heavy libraries
(shapely, numpy, OpenCV) inside functions only, so that `papercut check` stays fast.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Callable
from dataclasses import dataclass
from typing import Annotated, Any, Union

NODE_MODULES: tuple[str, ...] = (
    "papercut_compiler.leaves.shapes",
    "papercut_compiler.leaves.svgpath",
    "papercut_compiler.image.node",
    "papercut_compiler.tiling.node",
    "papercut_compiler.voronoi.node",
    "papercut_compiler.motifs.node",
    "papercut_compiler.text.node",
    "papercut_compiler.operators",
    "papercut_compiler.transforms",
    "papercut_compiler.symmetry.node",
    "papercut_compiler.bridge.node",
    "papercut_compiler.layers.depth",
)
"""Every module that defines node kinds, in the order their kinds appear in the schema."""

EMITTERS: dict[str, tuple[str, str]] = {
    "pdf": ("papercut_compiler.emit.pdf", ".pdf"),
    "hpgl": ("papercut_compiler.emit.hpgl", ".plt"),
    "svg": ("papercut_compiler.emit.svg", ".svg"),
    "gpgl": ("papercut_compiler.emit.gpgl", ".gpgl"),
    "dxf": ("papercut_compiler.emit.dxf", ".dxf"),
    "png": ("papercut_compiler.emit.png", ".png"),
}
"""Output format name -> (module with `emit(job) -> bytes`, file suffix)."""


@dataclass(frozen=True)
class NodeKind:
    name: str
    model: type
    evaluate: Callable[..., Any]
    operands: tuple[str, ...]
    precheck: Callable[..., list] | None = None
    """`precheck(node, pctx) -> [Diagnostic]`: the node's errors found without geometry
    (precheck.py runs them all before anything is evaluated, in `check` and `build` alike)."""


KINDS: dict[str, NodeKind] = {}


def node_kind(model: type, operands: tuple[str, ...] = ()) -> Callable[[Callable], Callable]:
    """Register `fn` as the evaluation of node model `model` (its `kind` literal is the name)."""
    name = model.model_fields["kind"].annotation.__args__[0]

    def register(fn: Callable) -> Callable:
        if name in KINDS and KINDS[name].model is not model:
            raise RuntimeError(f"node kind '{name}' registered twice")
        old = KINDS.get(name)
        pre = old.precheck if old else _PRECHECKS.pop(name, None)
        KINDS[name] = NodeKind(name, model, fn, operands, pre)
        return fn

    return register


def node_precheck(model: type) -> Callable[[Callable], Callable]:
    """Register `fn(node, pctx) -> list[Diagnostic]` as the pre-check of node model `model`:
    what can be found wrong in the node's fields (and the files it names) without geometry,
    and the estimate of its work against the limits. It must import no numpy or shapely."""
    name = model.model_fields["kind"].annotation.__args__[0]

    def register(fn: Callable) -> Callable:
        old = KINDS.get(name)
        if old is None:
            _PRECHECKS[name] = fn
        else:
            KINDS[name] = NodeKind(name, model, old.evaluate, old.operands, fn)
        return fn

    return register


_PRECHECKS: dict[str, Callable] = {}
"""Pre-checks registered before their kind's evaluation function (applied when it comes)."""


_UNION: Any = None


def node_types() -> tuple[Any, Any]:
    """(Node, Operand): the discriminated union of every node kind, and `str | Node`."""
    global _UNION
    if _UNION is None:
        from pydantic import Field
        from typing_extensions import TypeAliasType

        for module in NODE_MODULES:
            importlib.import_module(module)
        # the order of NODE_MODULES, whatever imported a module first (a test, say)
        rank = {m: i for i, m in enumerate(NODE_MODULES)}
        kinds = sorted(KINDS.values(), key=lambda k: rank.get(k.evaluate.__module__, len(rank)))
        models = tuple(k.model for k in kinds)
        # named types: pydantic builds each once and refers to it, instead of rebuilding the
        # union of every kind at each of the dozens of operand fields
        node = TypeAliasType("Node", Annotated[Union[models], Field(discriminator="kind")])  # noqa: UP007
        operand = TypeAliasType("Operand", Union[str, node])  # noqa: UP007
        # Node models are built lazily (defer_build): the Scene model builds the union once,
        # and a model used on its own resolves `Operand` from its module, where it is put here.
        for m in {k.model.__module__ for k in kinds}:
            module = sys.modules[m]
            module.Operand, module.Node = operand, node
        _UNION = (node, operand)
    return _UNION
