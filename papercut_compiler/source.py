"""YAML text -> plain data + a tree of positions beside it.

The PyYAML node tree is composed once with the safe loader; plain data is built from it by hand
so that duplicate keys are rejected (PyYAML accepts them silently), tags other than the
standard ones are refused (no Python objects, ever), and alias expansion is bounded (a
"billion laughs" scene is a scene error, not an exhausted machine).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import yaml

from .errors import Diagnostic, ErrorCollector, Position, SceneError

_STANDARD_TAGS = {
    "tag:yaml.org,2002:" + t
    for t in ("str", "int", "float", "bool", "null", "map", "seq", "timestamp", "binary")
}


@dataclass
class PositionMap:
    """Data path (tuple of keys and indices) -> position of its value, and of its key."""

    path: str
    values: dict[tuple, Position] = field(default_factory=dict)
    keys: dict[tuple, Position] = field(default_factory=dict)

    def lookup(self, loc: tuple, *, key: bool = False) -> Position:
        """The position of `loc`, or of its nearest ancestor that has one."""
        loc = tuple(loc)
        while True:
            if key and loc in self.keys:
                return self.keys[loc]
            if loc in self.values:
                return self.values[loc]
            if not loc:
                return Position(self.path, 1, 1)
            loc = loc[:-1]


def _pos(path: str, mark: yaml.Mark) -> Position:
    return Position(path, mark.line + 1, mark.column + 1)


class _Builder:
    def __init__(self, path: str, max_nodes: int, errors: ErrorCollector):
        self.path = path
        self.max_nodes = max_nodes
        self.count = 0
        self.errors = errors
        self.positions = PositionMap(path)
        self.constructor = yaml.constructor.SafeConstructor()

    def build(self, node: yaml.Node, loc: tuple) -> object:
        self.count += 1
        if self.count > self.max_nodes:
            raise SceneError(
                [
                    Diagnostic(
                        _pos(self.path, node.start_mark),
                        f"the scene expands to more than {self.max_nodes} YAML nodes "
                        "(aliases are expanded); refusing to load it",
                    )
                ]
            )
        self.positions.values[loc] = _pos(self.path, node.start_mark)
        if node.tag not in _STANDARD_TAGS:
            self.errors.add(
                _pos(self.path, node.start_mark), f"YAML tag '{node.tag}' is not allowed in a scene"
            )
            return None
        if isinstance(node, yaml.MappingNode):
            return self._mapping(node, loc)
        if isinstance(node, yaml.SequenceNode):
            return [self.build(item, loc + (i,)) for i, item in enumerate(node.value)]
        try:
            return self.constructor.construct_object(node, deep=True)
        except yaml.YAMLError as exc:
            self.errors.add(_pos(self.path, node.start_mark), f"bad YAML value: {exc}")
            return None

    def _mapping(self, node: yaml.MappingNode, loc: tuple) -> dict:
        out: dict = {}
        first_seen: dict = {}
        for key_node, value_node in node.value:
            if key_node.tag == "tag:yaml.org,2002:merge":
                self.errors.add(
                    _pos(self.path, key_node.start_mark),
                    "YAML merge keys ('<<') are not supported in a scene",
                )
                continue
            if not isinstance(key_node, yaml.ScalarNode):
                self.errors.add(
                    _pos(self.path, key_node.start_mark), "a mapping key must be a plain name"
                )
                continue
            key = key_node.value
            kpos = _pos(self.path, key_node.start_mark)
            if key in first_seen:
                self.errors.add(
                    kpos, f"duplicate key '{key}' (first given at line {first_seen[key].line})"
                )
                continue
            first_seen[key] = kpos
            self.positions.keys[loc + (key,)] = kpos
            out[key] = self.build(value_node, loc + (key,))
        return out


def _tab_at(text: str, mark) -> bool:
    """Whether the YAML error's mark sits on a tab (libyaml marks the character itself)."""
    lines = text.splitlines()
    if not 0 <= mark.line < len(lines):
        return False
    line = lines[mark.line]
    indent = line[: len(line) - len(line.lstrip())]
    return line[mark.column : mark.column + 1] == "\t" or "\t" in indent


def read_yaml(text: str, path: str, max_nodes: int = 200_000) -> tuple[object, PositionMap]:
    """Parse scene text into plain data and positions; SceneError lists every problem."""
    errors = ErrorCollector()
    try:
        # libyaml's parser when PyYAML has it: same nodes and marks, ten times faster
        loader = getattr(yaml, "CSafeLoader", yaml.SafeLoader)
        node = yaml.compose(text, Loader=loader)
    except yaml.MarkedYAMLError as exc:
        mark = exc.problem_mark or exc.context_mark
        where = _pos(path, mark) if mark else Position(path, 1, 1)
        problem = exc.problem or str(exc)
        if exc.context:
            problem = (
                f"{exc.context}: {problem}"
                if "while" not in exc.context
                else f"{problem} ({exc.context})"
            )
        if mark and _tab_at(text, mark):
            problem += "; it is a tab: YAML indents with spaces only"
        raise SceneError([Diagnostic(where, f"invalid YAML: {problem}")]) from None
    except yaml.YAMLError as exc:
        raise SceneError([Diagnostic(Position(path, 1, 1), f"invalid YAML: {exc}")]) from None
    if node is None:
        raise SceneError([Diagnostic(Position(path, 1, 1), "the scene file is empty")])
    builder = _Builder(path, max_nodes, errors)
    data = builder.build(node, ())
    errors.raise_if_any()
    return data, builder.positions
