"""Named references -> a node graph: every node by its data path, its operands, no cycles.

A node is identified by where it is written: `("nodes", "disc")` for a named node,
`("design", "a")` for one written inline (`("layers", 0, "design")` for a layer's design). A
reference by name points at the named node, so a
node used twice is one node (the graph is a DAG) and is evaluated once.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from .errors import ErrorCollector, did_you_mean
from .source import PositionMap

Loc = tuple


@dataclass(frozen=True)
class Graph:
    nodes: dict[Loc, Any]  # loc -> node model
    operands: dict[Loc, dict[str, Loc | list[Loc]]]  # loc -> field -> operand loc(s)
    root: Loc
    order: tuple[Loc, ...]  # operands before the nodes that use them
    roots: tuple[Loc, ...] = ()  # a layered scene's layer designs, front to back (root: the first)


def _operand_fields(node: Any) -> tuple[str, ...]:
    from .registry import KINDS

    return KINDS[node.kind].operands


def resolve(
    scene: Any, positions: PositionMap, max_depth: int = 64, max_nodes: int = 10_000
) -> Graph:
    """Check every reference and the absence of cycles; SceneError lists every problem."""
    errors = ErrorCollector()
    names = set(scene.nodes)
    nodes: dict[Loc, Any] = {}
    operands: dict[Loc, dict] = {}

    def ref(value: Any, loc: Loc) -> Loc | None:
        if isinstance(value, str):
            if value not in names:
                errors.add(
                    positions.lookup(loc), f"no node named '{value}'{did_you_mean(value, names)}"
                )
                return None
            return ("nodes", value)
        visit(value, loc)
        return loc

    def visit(node: Any, loc: Loc) -> None:
        nodes[loc] = node
        if len(nodes) > max_nodes:
            errors.add(positions.lookup(loc), f"the scene has more than {max_nodes} nodes")
            errors.raise_if_any()
        fields: dict = {}
        for name in _operand_fields(node):
            value = getattr(node, name)
            if value is None:
                continue
            if isinstance(value, (list, tuple)):
                fields[name] = [
                    r for i, v in enumerate(value) if (r := ref(v, loc + (name, i))) is not None
                ]
            else:
                r = ref(value, loc + (name,))
                if r is not None:
                    fields[name] = r
        operands[loc] = fields

    for name in sorted(scene.nodes):
        visit(scene.nodes[name], ("nodes", name))
    layers = getattr(scene, "layers", None)
    if layers:
        found = [ref(lay.design, ("layers", i, "design")) for i, lay in enumerate(layers)]
        roots = tuple(r for r in found if r is not None)
    else:
        roots = tuple(r for r in [ref(scene.design, ("design",))] if r is not None)
    root = roots[0] if roots else None

    order: list[Loc] = []
    state: dict[Loc, int] = {}  # 1 on the stack, 2 done

    def kids(loc: Loc) -> list[Loc]:
        return operand_locs(operands, loc)

    def dfs(loc: Loc, stack: list[Loc]) -> None:
        if state.get(loc) == 2:
            return
        if state.get(loc) == 1:
            cycle = stack[stack.index(loc) :] + [loc]
            shown = " -> ".join(c[1] for c in cycle if c[0] == "nodes" and len(c) == 2)
            errors.add(positions.lookup(loc), f"cycle: {shown}")
            return
        if len(stack) >= max_depth:
            errors.add(positions.lookup(loc), f"nodes nest more than {max_depth} deep")
            return
        state[loc] = 1
        stack.append(loc)
        for k in kids(loc):
            dfs(k, stack)
        stack.pop()
        state[loc] = 2
        order.append(loc)

    for r in roots:
        dfs(r, [])
    for loc in sorted(nodes, key=repr):
        dfs(loc, [])
    errors.raise_if_any()
    reachable = reachable_from(roots, operands)
    order_ = tuple(loc for loc in order if loc in reachable)
    return Graph(nodes, operands, root, order_, roots if layers else ())


def operand_locs(operands: dict[Loc, dict], loc: Loc) -> list[Loc]:
    """The nodes `loc` takes as operands, in field order."""
    out: list[Loc] = []
    for v in operands[loc].values():
        out.extend(v if isinstance(v, list) else [v])
    return out


def reachable_from(roots, operands: dict[Loc, dict]) -> set[Loc]:
    """Every node the `roots` use, directly or through other nodes (the roots included)."""
    seen = set(roots)
    todo = list(roots)
    while todo:
        for k in operand_locs(operands, todo.pop()):
            if k not in seen:
                seen.add(k)
                todo.append(k)
    return seen
