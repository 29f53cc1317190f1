"""YAML text -> plain data + a tree of positions beside it.

Plain data is built by hand, from PyYAML's event stream with the safe loader's scanner and
resolver, so that:
- characters YAML refuses (control characters, say) are each named at their own line and
  column before any parsing, instead of PyYAML's two-line message at 1:1;
- the node tree is composed without recursion and bounded while it is composed: a node past
  the nesting depth or the node count is refused there (the file's size is bounded before it
  is read, pipeline._read_scene), and an alias inside the node it names is an error, not an
  endless structure;
- duplicate keys are rejected (PyYAML accepts them silently), tags other than the standard
  ones are refused (no Python objects, ever), a tag that does not fit its value (`!!int ten`,
  `!!seq 3`) is an error at the value, and numbers are finite and of a sane size;
- alias expansion is bounded (a "billion laughs" scene is a scene error, not an exhausted
  machine).
"""

from __future__ import annotations

import bisect
import gc
import math
import re
from dataclasses import dataclass, field

import yaml

from .errors import Diagnostic, ErrorCollector, Position, SceneError, char_name, quote, split_lines

_YAML = "tag:yaml.org,2002:"
_STANDARD_TAGS = {
    _YAML + t for t in ("str", "int", "float", "bool", "null", "map", "seq", "timestamp", "binary")
}
_SCALAR_TAGS = _STANDARD_TAGS - {_YAML + "map", _YAML + "seq"}

_NOT_ALLOWED = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\u2028\u2029\ud800-\udfff\ufffe\uffff]")
"""Characters a scene may not contain: what YAML 1.1 refuses (C0 and C1 controls, DEL,
surrogates, U+FFFE, U+FFFF), and the line breaks besides CR and LF (U+0085, U+2028, U+2029),
so that lines are counted one way by the parser, the messages and the editor. Written as the
characters refused rather than the complement of those allowed: the same set, but `re`
compiles a negated class spanning the whole of Unicode in tens of milliseconds."""

MAX_CHARACTER_ERRORS = 20
"""Characters named one by one before the rest are counted in one message."""

MAX_INTEGER = 10**18
"""Integers larger than this are refused: no count, seed or length of a scene is near it."""

_TAG_WORDS = {
    "int": "a whole number",
    "float": "a number",
    "bool": "true or false",
    "timestamp": "a date such as 2024-05-01 (or a date and time)",
    "binary": "base64 data",
    "null": "null",
    "str": "a string",
}


def _pos(path: str, mark: yaml.Mark) -> Position:
    return Position(path, mark.line + 1, mark.column + 1)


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


def _refuse(position: Position, message: str) -> SceneError:
    return SceneError([Diagnostic(position, message)])


# ---- characters ----------------------------------------------------------------------------


def character_errors(text: str, path: str) -> list[Diagnostic]:
    """A diagnostic at each character of `text` that a scene may not contain."""
    found = []
    for m in _NOT_ALLOWED.finditer(text):
        found.append(m)
        if len(found) > MAX_CHARACTER_ERRORS:
            break
    if not found:
        return []
    starts = [0] + [m.end() for m in re.finditer(r"\r\n|\r|\n", text)]

    def where(i: int) -> Position:
        line = bisect.bisect_right(starts, i)
        return Position(path, line, i - starts[line - 1] + 1)

    out = []
    for m in found[:MAX_CHARACTER_ERRORS]:
        ch = m.group()
        if ch in "\x85\u2028\u2029":
            why = "is not allowed in a scene: only LF or CR LF end a line"
        elif ord(ch) < 0x20 or 0x7F <= ord(ch) <= 0x9F:
            why = (
                "is a control character, not allowed in a scene "
                f"(in a double-quoted string, write {quote(ch)[1:-1]})"
            )
        else:
            why = "is not a character YAML allows"
        out.append(Diagnostic(where(m.start()), f"{char_name(ch)} {why}"))
    if len(found) > MAX_CHARACTER_ERRORS:
        rest = len(_NOT_ALLOWED.findall(text, found[-1].start()))
        out.append(
            Diagnostic(where(found[-1].start()), f"... and {rest} more characters not allowed here")
        )
    return out


# ---- composing: events -> nodes, without recursion, bounded as it goes ----------------------


class _Composer:
    """yaml.compose's work, as a loop over the parser's events: the nesting depth and the node
    count are checked at each node, and a recursive alias is refused."""

    def __init__(self, text: str, path: str, max_nodes: int, max_depth: int, loader=None):
        # libyaml's parser when PyYAML has it: same events and marks, ten times faster
        self.loader = (loader or getattr(yaml, "CSafeLoader", yaml.SafeLoader))(text)
        self.path = path
        self.max_nodes = max_nodes
        self.max_depth = max_depth
        self.count = 0
        self.anchors: dict[str, yaml.Node] = {}
        self.open: dict[str, yaml.Mark] = {}  # anchors of the nodes being composed

    def compose(self) -> yaml.Node | None:
        try:
            return self._document()
        finally:
            self.loader.dispose()

    def _document(self) -> yaml.Node | None:
        loader = self.loader
        loader.get_event()  # stream start
        if loader.check_event(yaml.StreamEndEvent):
            return None
        loader.get_event()  # document start
        root = self._node()
        loader.get_event()  # document end
        if not loader.check_event(yaml.StreamEndEvent):
            event = loader.peek_event()
            raise _refuse(
                _pos(self.path, event.start_mark),
                "a second YAML document starts here; a scene file holds one",
            )
        return root

    def _anchor(self, event) -> None:
        name = event.anchor
        if name in self.anchors or name in self.open:
            first = self.anchors[name].start_mark if name in self.anchors else self.open[name]
            raise _refuse(
                _pos(self.path, event.start_mark),
                f"the anchor &{quote(name)[1:-1]} is defined twice (first at line {first.line + 1})",
            )

    def _node(self) -> yaml.Node:
        """The next node, its children composed iteratively (a stack of open collections,
        each [node, pending mapping key, is a sequence]). This loop is what a hostile scene
        costs before it is refused, so it does little per event: tags are resolved when the
        node is built (resolve_tag)."""
        stack: list[list] = []
        get_event = self.loader.get_event
        scalar, alias, seq_start = yaml.ScalarEvent, yaml.AliasEvent, yaml.SequenceStartEvent
        ends = (yaml.SequenceEndEvent, yaml.MappingEndEvent)
        max_nodes, max_depth = self.max_nodes, self.max_depth
        while True:
            event = get_event()
            kind = type(event)
            if kind in ends:
                node = stack.pop()[0]  # attached to its parent when it began
                if node.anchor is not None:
                    del self.open[node.anchor]
                    self.anchors[node.anchor] = node
                if not stack:
                    return node
                continue
            self.count += 1
            if self.count > max_nodes:
                raise _refuse(
                    _pos(self.path, event.start_mark),
                    f"the scene has more than {max_nodes} YAML nodes; refusing to load it",
                )
            if kind is alias:
                node = self._alias(event)
            else:
                if len(stack) >= max_depth:
                    raise _refuse(
                        _pos(self.path, event.start_mark),
                        f"the scene nests deeper than {max_depth} levels; refusing to load it",
                    )
                anchor = event.anchor
                if anchor is not None:
                    self._anchor(event)
                if kind is scalar:
                    node = yaml.ScalarNode(
                        event.tag, event.value, event.start_mark, None, style=event.style
                    )
                    node.implicit = event.implicit
                    if anchor is not None:
                        self.anchors[anchor] = node
                else:
                    cls = yaml.SequenceNode if kind is seq_start else yaml.MappingNode
                    node = cls(event.tag, [], event.start_mark, None)
                    node.implicit = event.implicit
                    node.anchor = anchor
                    if anchor is not None:
                        self.open[anchor] = event.start_mark
                    if stack:
                        _attach(stack[-1], node)
                    stack.append([node, None, cls is yaml.SequenceNode])
                    continue
            if not stack:
                return node
            _attach(stack[-1], node)

    def _alias(self, event) -> yaml.Node:
        name = event.anchor
        shown = quote(name)[1:-1]
        if name in self.open:
            raise _refuse(
                _pos(self.path, event.start_mark),
                f"the alias *{shown} is inside the node it names (a recursive alias)",
            )
        if name not in self.anchors:
            raise _refuse(
                _pos(self.path, event.start_mark),
                f"the alias *{shown} names no anchor &{shown} written before it",
            )
        return self.anchors[name]


def _attach(top: list, node: yaml.Node) -> None:
    """Add `node` to the open collection `top` (a mapping takes a key, then its value)."""
    if top[2]:
        top[0].value.append(node)
    elif top[1] is None:
        top[1] = node
    else:
        top[0].value.append((top[1], node))
        top[1] = None


_RESOLVER = yaml.resolver.Resolver()


def resolve_tag(node: yaml.Node) -> str:
    """The node's tag: as written, or resolved from its value (`3` is an int) as PyYAML's
    composer would; kept on the node, which aliases share."""
    tag = node.tag
    if tag is None or tag == "!":
        value = node.value if isinstance(node, yaml.ScalarNode) else None
        tag = node.tag = _RESOLVER.resolve(type(node), value, node.implicit)
    return tag


# ---- building: nodes -> plain data and positions, without recursion --------------------------


@dataclass
class _Frame:
    items: object  # an iterator over (key node, value node) pairs or (index, node)
    loc: tuple
    container: object
    depth: int
    mapping: bool
    first_seen: dict = field(default_factory=dict)


_SKIP = object()


class _Builder:
    def __init__(self, path: str, max_nodes: int, max_depth: int, errors: ErrorCollector):
        self.path = path
        self.max_nodes = max_nodes
        self.max_depth = max_depth
        self.count = 0
        self.errors = errors
        self.positions = PositionMap(path)
        self.constructor = yaml.constructor.SafeConstructor()

    def build(self, root: yaml.Node) -> object:
        stack: list[_Frame] = []
        data = self._open(root, (), 1, stack)
        while stack:
            frame = stack[-1]
            item = next(frame.items, None)  # type: ignore[call-overload]
            if item is None:
                stack.pop()
            elif frame.mapping:
                key_node, value_node = item
                key = self._key(key_node, frame)
                if key is not _SKIP:
                    loc = frame.loc + (key,)
                    frame.container[key] = self._open(value_node, loc, frame.depth + 1, stack)  # type: ignore[index]
            else:
                i, node = item
                value = self._open(node, frame.loc + (i,), frame.depth + 1, stack)
                frame.container.append(value)  # type: ignore[attr-defined]
        return data

    def _open(self, node: yaml.Node, loc: tuple, depth: int, stack: list[_Frame]) -> object:
        """The value of `node`: a scalar's, or an empty collection that a new frame fills."""
        where = _pos(self.path, node.start_mark)
        self.count += 1
        if self.count > self.max_nodes:
            raise _refuse(
                where,
                f"the scene expands to more than {self.max_nodes} YAML nodes "
                "(aliases are expanded); refusing to load it",
            )
        if depth > self.max_depth:
            raise _refuse(
                where,
                f"the scene nests deeper than {self.max_depth} levels (aliases are expanded); "
                "refusing to load it",
            )
        self.positions.values[loc] = where
        tag = resolve_tag(node)
        if tag not in _STANDARD_TAGS:
            self.errors.add(where, f"YAML tag {quote(tag, 80)} is not allowed in a scene")
            return None
        if isinstance(node, yaml.MappingNode):
            if tag != _YAML + "map":
                return self._misfit(node, where, "a mapping")
            out: dict = {}
            stack.append(_Frame(iter(node.value), loc, out, depth, True))
            return out
        if isinstance(node, yaml.SequenceNode):
            if tag != _YAML + "seq":
                return self._misfit(node, where, "a list")
            items: list = []
            stack.append(_Frame(iter(enumerate(node.value)), loc, items, depth, False))
            return items
        if tag not in _SCALAR_TAGS:
            return self._misfit(node, where, "a single value")
        return self._scalar(node, where)

    def _misfit(self, node: yaml.Node, where: Position, what: str) -> None:
        self.errors.add(where, f"the tag !!{node.tag.removeprefix(_YAML)} does not fit {what}")
        return None

    def _scalar(self, node: yaml.ScalarNode, where: Position) -> object:
        tag = node.tag.removeprefix(_YAML)
        try:
            value = self.constructor.construct_object(node, deep=True)
        except (yaml.YAMLError, ValueError, KeyError, AttributeError, TypeError, OverflowError):
            value = _SKIP
        if value is _SKIP or (tag == "int" and not isinstance(value, int)):
            if tag == "int" and re.fullmatch(r"[-+]?[0-9_]{19,}", node.value.strip()):
                self.errors.add(where, _too_large(node.value))
            else:
                self.errors.add(
                    where, f"!!{tag} needs {_TAG_WORDS.get(tag, tag)}, not {quote(node.value)}"
                )
            return None
        if isinstance(value, float) and not math.isfinite(value):
            self.errors.add(where, f"{quote(node.value)}: a number in a scene must be finite")
            return None
        if isinstance(value, int) and not isinstance(value, bool) and abs(value) > MAX_INTEGER:
            self.errors.add(where, _too_large(node.value))
            return None
        return value

    def _key(self, key_node: yaml.Node, frame: _Frame) -> object:
        """The key of a mapping entry (a name), or _SKIP after an error."""
        where = _pos(self.path, key_node.start_mark)
        if resolve_tag(key_node) == _YAML + "merge":
            self.errors.add(where, "YAML merge keys ('<<') are not supported in a scene")
            return _SKIP
        if not isinstance(key_node, yaml.ScalarNode):
            self.errors.add(where, "a mapping key must be a plain name")
            return _SKIP
        if resolve_tag(key_node) not in _SCALAR_TAGS:
            self.errors.add(where, f"YAML tag {quote(key_node.tag, 80)} is not allowed in a scene")
            return _SKIP
        key = key_node.value
        if key in frame.first_seen:
            self.errors.add(
                where,
                f"duplicate key {quote(key)} (first given at line {frame.first_seen[key].line})",
            )
            return _SKIP
        frame.first_seen[key] = where
        self.positions.keys[frame.loc + (key,)] = where
        return key


def _too_large(written: str) -> str:
    return f"the number {quote(written.strip(), 30)} is too large (at most 1e18 in size)"


# ---- the whole ------------------------------------------------------------------------------


def _tab_at(text: str, mark) -> bool:
    """Whether the YAML error's mark sits on a tab (libyaml marks the character itself)."""
    lines = split_lines(text)
    if not 0 <= mark.line < len(lines):
        return False
    line = lines[mark.line]
    indent = line[: len(line) - len(line.lstrip())]
    return line[mark.column : mark.column + 1] == "\t" or "\t" in indent


def _yaml_error(exc: yaml.YAMLError, text: str, path: str) -> SceneError:
    """One positioned, one-line diagnostic for PyYAML's error."""
    if isinstance(exc, yaml.MarkedYAMLError):
        mark = exc.problem_mark or exc.context_mark
        where = _pos(path, mark) if mark else Position(path, 1, 1)
        count, width = last_line(text)
        if count and where.line > count:  # libyaml's end of a file without a last newline
            where = Position(path, count, width + 1)
        problem = exc.problem or "not valid YAML"
        if exc.context:
            problem = (
                f"{exc.context}: {problem}"
                if "while" not in exc.context
                else f"{problem} ({exc.context})"
            )
        if mark and _tab_at(text, mark):
            problem += "; it is a tab: YAML indents with spaces only"
        return _refuse(where, f"invalid YAML: {problem}")
    first = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return _refuse(Position(path, 1, 1), f"invalid YAML: {first}")


def read_yaml(
    text: str, path: str, max_nodes: int = 200_000, max_depth: int = 200
) -> tuple[object, PositionMap]:
    """Parse scene text into plain data and positions; SceneError lists every problem."""
    bad = character_errors(text, path)
    if bad:
        raise SceneError(bad)
    # the cyclic garbage collector would walk the growing trees again and again (half the
    # time of a large scene); nothing made here is garbage before it is done
    collecting = gc.isenabled()
    gc.disable()
    try:
        try:
            try:
                node = _Composer(text, path, max_nodes, max_depth).compose()
            except yaml.YAMLError as exc:
                if "maximum nesting depth" not in str(getattr(exc, "problem", "")):
                    raise
                # the libyaml of PyYAML 6.0.5 scans a flow ahead and stops at its own bound
                # (1,000 levels) before the events reach ours: Python's parser finds the
                # first node past our limit and says so there
                node = _Composer(text, path, max_nodes, max_depth, yaml.SafeLoader).compose()
        except yaml.YAMLError as exc:
            raise _yaml_error(exc, text, path) from None
        if node is None:
            raise _refuse(Position(path, 1, 1), "the scene file is empty")
        errors = ErrorCollector()
        builder = _Builder(path, max_nodes, max_depth, errors)
        data = builder.build(node)
    finally:
        if collecting:
            gc.enable()
    errors.raise_if_any()
    _inside(builder.positions, text)
    return data, builder.positions


def _inside(positions: PositionMap, text: str) -> None:
    """Positions past the text's end (libyaml marks a node at the end of a file without a last
    newline on the line after it) moved to the end of its last line, as an editor shows it."""
    count, width = last_line(text)
    if not count:
        return
    last = Position(positions.path, count, width + 1)
    for table in (positions.values, positions.keys):
        for loc, pos in table.items():
            if pos.line > count:
                table[loc] = last


def last_line(text: str) -> tuple[int, int]:
    """The number of lines of `text` as `split_lines` counts them, and the length of the last
    one, found by counting the line breaks instead of splitting the text (it is done on every
    read, and an editor reads on every edit)."""
    breaks = text.count("\n") + text.count("\r") - text.count("\r\n")
    body = text
    for end in ("\r\n", "\n", "\r"):
        if body.endswith(end):
            body = body[: -len(end)]
            breaks -= 1
            break
    if not text:
        return 0, 0
    start = max(body.rfind("\n"), body.rfind("\r")) + 1
    return breaks + 1, len(body) - start
