"""Node names in a scene's text: where each is defined (its key under `nodes:`), where each is
referenced (an operand field that holds a name), and the kind of every node, named or inline.

Built from the YAML's positions (source.read_yaml), so it holds for a scene that fails the
schema; text that is not YAML has no index (the server keeps the last one that parsed).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..errors import SceneError
from ..source import PositionMap, read_yaml
from .tokens import Span, token_at, unquoted


def operand_fields() -> dict[str, tuple[str, ...]]:
    """Kind -> the fields that hold operands (names or inline nodes), from the registry."""
    from ..registry import KINDS, node_types

    node_types()
    return {name: k.operands for name, k in KINDS.items()}


def all_operand_fields() -> set[str]:
    return {f for fields in operand_fields().values() for f in fields}


@dataclass(frozen=True)
class Reference:
    name: str
    loc: tuple  # the data path of the field (or list item) that names the node
    span: Span


@dataclass
class SceneIndex:
    lines: list[str]
    positions: PositionMap
    definitions: dict[str, Span] = field(default_factory=dict)
    references: list[Reference] = field(default_factory=list)
    kinds: dict[tuple, str] = field(default_factory=dict)  # node loc -> its kind
    extents: dict[tuple, tuple[tuple[int, int], tuple[int, int]]] = field(default_factory=dict)

    def name_at(self, line: int, character: int) -> str | None:
        """The node name under the cursor: a definition or a reference."""
        for name, span in self.definitions.items():
            if span.contains(line, character):
                return name
        for ref in self.references:
            if ref.span.contains(line, character):
                return ref.name
        return None

    def spans_of(self, name: str) -> list[Span]:
        """The definition of `name` (first) and every reference to it."""
        out = [self.definitions[name]] if name in self.definitions else []
        return out + sorted(r.span for r in self.references if r.name == name)

    def node_at(self, line: int, character: int) -> tuple | None:
        """The innermost node whose text holds the cursor (a named node for its name)."""
        name = self.name_at(line, character)
        if name is not None:
            return ("nodes", name) if name in self.definitions else None
        here = (line, character)
        inside = [loc for loc, (a, b) in self.extents.items() if a <= here <= b]
        return max(inside, key=len) if inside else None


def index(text: str, path: str = "scene.yaml") -> SceneIndex | None:
    """The index of `text`, or None if it is not YAML."""
    try:
        data, positions = read_yaml(text, path)
    except SceneError:
        return None
    lines = text.splitlines()
    out = SceneIndex(lines, positions)
    if not isinstance(data, dict):
        return out
    nodes = data.get("nodes")
    fields = operand_fields()
    every = all_operand_fields()

    def span_of(loc: tuple, key: bool = False) -> Span:
        p = positions.keys[loc] if key else positions.values[loc]
        return unquoted(lines, token_at(lines, p.line - 1, p.col - 1))

    def operand(value: Any, loc: tuple) -> None:
        if isinstance(value, str):
            if loc in positions.values:
                out.references.append(Reference(value, loc, span_of(loc)))
        elif isinstance(value, dict):
            visit(value, loc)

    def visit(node: dict, loc: tuple) -> None:
        kind = node.get("kind")
        out.kinds[loc] = kind if isinstance(kind, str) else ""
        for f in fields.get(kind, every) if isinstance(kind, str) else every:
            value = node.get(f)
            if isinstance(value, list):
                for i, item in enumerate(value):
                    operand(item, loc + (f, i))
            elif value is not None:
                operand(value, loc + (f,))

    if isinstance(nodes, dict):
        for name, node in nodes.items():
            if ("nodes", name) in positions.keys:
                out.definitions[str(name)] = span_of(("nodes", name), key=True)
            if isinstance(node, dict):
                visit(node, ("nodes", name))
    if "design" in data:
        operand(data["design"], ("design",))
    layers = data.get("layers")
    for i, layer in enumerate(layers if isinstance(layers, list) else []):
        if isinstance(layer, dict) and "design" in layer:
            operand(layer["design"], ("layers", i, "design"))
    out.extents = _extents(out.kinds, positions, lines)
    return out


def _extents(kinds: dict, positions: PositionMap, lines: list[str]) -> dict:
    """Each node's text from its first character to the end of its last value's token."""
    ends: dict[tuple, tuple[int, int]] = {}
    for loc, p in positions.values.items():
        span = token_at(lines, p.line - 1, p.col - 1)
        end = (span.line, span.end)
        for n in range(len(loc) + 1):
            prefix = loc[:n]
            if prefix in kinds and end > ends.get(prefix, (-1, -1)):
                ends[prefix] = end
    out = {}
    for loc in kinds:
        p = positions.values.get(loc)
        if p is not None and loc in ends:
            out[loc] = ((p.line - 1, p.col - 1), ends[loc])
    return out
