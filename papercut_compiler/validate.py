"""Plain data -> Scene model, with every pydantic error turned into a positioned message; and
the files a scene names, checked without reading them (`papercut check`)."""

from __future__ import annotations

import re
import types
from collections.abc import Iterator
from pathlib import Path
from typing import Annotated, Any, Union, get_args, get_origin

from .errors import Diagnostic, SceneError, did_you_mean, quote
from .source import PositionMap

_DATA, _TAG, _OTHER = "data", "tag", "other"


def _steps(loc: tuple, data: Any) -> list[str]:
    """What each step of a pydantic loc is, guided by the data: a key or index of the data,
    the `kind` tag a discriminated union put in when entering a mapping, or anything else
    (a union branch, a validator, a dict's `[key]`, a missing field), which is not data."""
    out: list[str] = []
    cur = data
    fresh = True  # just entered `cur`: a discriminated union's tag comes first
    for part in loc:
        if fresh and isinstance(cur, dict) and part == cur.get("kind"):
            out.append(_TAG)
            fresh = False
        elif isinstance(cur, dict) and part in cur:
            out.append(_DATA)
            cur, fresh = cur[part], True
        elif isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur):
            out.append(_DATA)
            cur, fresh = cur[part], True
        else:
            out.append(_OTHER)
    return out


def _clean_loc(loc: tuple, data: Any, missing: bool = False) -> tuple:
    """The data path of a pydantic loc: union branches, tags and validator steps dropped (the
    last step is kept for a `missing` error: it names the field that is missing)."""
    steps = _steps(loc, data)
    return tuple(
        p
        for i, (p, s) in enumerate(zip(loc, steps, strict=True))
        if s == _DATA or (missing and s == _OTHER and i == len(loc) - 1)
    )


def _walk(data: Any, loc: tuple) -> Any:
    for part in loc:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


# ---- the types of the scene language, found from a data path ---------------------------


def _alternatives(tp: Any) -> list:
    """The types `tp` stands for: unions flattened; Annotated, type aliases and None dropped."""
    out: list = []
    todo = [tp]
    while todo:
        t = todo.pop(0)
        if hasattr(t, "__value__") and not isinstance(t, type):  # a TypeAliasType
            todo.insert(0, t.__value__)
        elif get_origin(t) is Annotated:
            todo.insert(0, get_args(t)[0])
        elif get_origin(t) in (Union, types.UnionType):
            todo[0:0] = list(get_args(t))
        elif t is not type(None):
            out.append(t)
    return out


def _is_model(t: Any) -> bool:
    from pydantic import BaseModel

    return isinstance(t, type) and issubclass(t, BaseModel)


def _kind_tags(model: type) -> tuple:
    f = model.model_fields.get("kind")
    return get_args(f.annotation) if f is not None else ()


def _model_for(tp: Any, mapping: Any) -> type | None:
    """The model among the alternatives of `tp` that would validate `mapping`."""
    if not isinstance(mapping, dict):
        return None
    for t in _alternatives(tp):
        if _is_model(t) and (not _kind_tags(t) or mapping.get("kind") in _kind_tags(t)):
            return t
    return None


def _field_type(model: type, key: Any) -> Any:
    for name, f in model.model_fields.items():
        if key in (name, f.alias):
            return f.annotation
    return None


def _type_at(data: Any, loc: tuple) -> Any:
    """The declared type of the value at data path `loc` (None where the schema has none)."""
    from .schema.scene import scene_model

    tp: Any = scene_model()
    cur = data
    for step in loc:
        nxt = None
        for t in _alternatives(tp):
            origin, args = get_origin(t), get_args(t)
            if isinstance(cur, dict) and _is_model(t):
                model = _model_for(t, cur)
                nxt = _field_type(model, step) if model is not None else None
            elif isinstance(cur, dict) and origin is dict:
                nxt = args[1]
            elif isinstance(cur, list) and origin is list:
                nxt = args[0]
            elif isinstance(cur, list) and origin is tuple and isinstance(step, int):
                nxt = (
                    args[0]
                    if args[-1:] == (Ellipsis,)
                    else (args[step] if step < len(args) else None)
                )
            if nxt is not None:
                break
        if nxt is None:
            return None
        tp, cur = nxt, _walk(cur, (step,))
    return tp


def _union_tags(data: Any, loc: tuple) -> list[str]:
    """The `kind`s the discriminated union at `loc` takes, from the models it holds."""
    tp = _type_at(data, loc)
    if tp is None:
        return []
    return [tag for t in _alternatives(tp) if _is_model(t) for tag in _kind_tags(t)]


def _allowed_keys(data: Any, parent: tuple) -> list[str]:
    """The keys allowed in the mapping at `parent`, found from its type (and its `kind`)."""
    model = _model_for(_type_at(data, parent), _walk(data, parent))
    if model is None:
        return []
    return [f.alias or name for name, f in model.model_fields.items()]


def _is_node_place(data: Any, loc: tuple) -> bool:
    """Whether a node (or a node's name) belongs at `loc`: a named node, the design, or an
    operand of a node."""
    from .registry import KINDS

    if loc == ("design",) or (len(loc) == 2 and loc[0] == "nodes"):
        return True
    if len(loc) == 3 and loc[0] == "layers" and loc[2] == "design":  # a layer's design
        return True
    if loc and isinstance(loc[-1], int):
        loc = loc[:-1]
    if len(loc) < 2 or not isinstance(loc[-1], str):
        return False
    kind = _kind_of(_walk(data, loc[:-1]))
    return kind in KINDS and loc[-1] in KINDS[kind].operands


def _kind_of(node: Any) -> str | None:
    """The `kind` of a mapping when it is a string (a scene may write any value there)."""
    kind = node.get("kind") if isinstance(node, dict) else None
    return kind if isinstance(kind, str) else None


def _singular(word: str) -> str:
    if word.endswith("ies"):
        return word[:-3] + "y"
    if word.endswith("s") and not word.endswith("ss"):
        return word[:-1]
    return word


# ---- one message per error ---------------------------------------------------------------


def _field(loc: tuple) -> str | None:
    return next((p for p in reversed(loc) if isinstance(p, str)), None)


def _message(err: dict, data: Any) -> tuple[tuple, str, bool]:
    """(data path, message, position at the key?) for one pydantic error."""
    kind = err["type"]
    loc = _clean_loc(err["loc"], data, missing=kind == "missing")
    ctx = err.get("ctx") or {}
    if kind == "union_merged":
        return loc, _merged_message(err, loc, data), False
    if kind == "recursion_loop":  # pydantic's guard against deep nesting
        return (
            loc,
            "nodes are written inside each other too deeply here; name some under nodes:",
            False,
        )
    if "[key]" in err["loc"]:  # a mapping's key, not its value, is wrong
        return _key_message(err, loc)
    if kind == "extra_forbidden":
        key = loc[-1]
        hint = did_you_mean(key, _allowed_keys(data, loc[:-1]))
        where = _walk(data, loc[:-1])
        owner = f" in {_kind_of(where)}" if _kind_of(where) is not None else ""
        return loc, f"unknown key {quote(key)}{owner}{hint}", True
    if kind == "missing":
        where = _walk(data, loc[:-1])
        if isinstance(loc[-1], int) and isinstance(where, list):
            tp = _type_at(data, loc[:-1])
            sizes = [len(get_args(t)) for t in _alternatives(tp) if get_origin(t) is tuple]
            path = loc[:-1]  # the list, maybe an item of a list: points[2]
            indices = path[len(path) - _trailing_ints(path) :]
            field = (_field(path) or "the value") + "".join(f"[{i}]" for i in indices)
            want = f"{sizes[0]} values" if sizes else "more values"
            return loc[:-1], f"{field}: expected {want}, got {len(where)}", False
        if _kind_of(where) is not None:
            owner = where["kind"]
        else:
            owner = str(loc[-2]) if len(loc) >= 2 and isinstance(loc[-2], str) else "the scene"
        return loc[:-1], f"{owner} needs '{loc[-1]}'", False
    if kind == "union_tag_invalid":
        tag = ctx.get("tag")
        tags = re.findall(r"'([^']*)'", ctx.get("expected_tags", ""))
        written = _walk(data, loc + ("kind",))
        if not isinstance(written, str):
            what = "such as circle" if _is_node_place(data, loc) else f"({', '.join(sorted(tags))})"
            return loc + ("kind",), f"kind: expected a name {what}, got {quote(written)}", False
        if _is_node_place(data, loc):
            from .registry import KINDS

            return loc + ("kind",), f"unknown node kind {quote(tag)}{did_you_mean(tag, KINDS)}", False
        word = _sub_kind_word(loc)
        return (
            loc + ("kind",),
            f"unknown {word} kind {quote(tag)}{did_you_mean(tag, tags)}; one of: {', '.join(sorted(tags))}",
            False,
        )
    if kind == "union_tag_not_found":
        if _is_node_place(data, loc):
            return (
                loc,
                "a node needs a 'kind' (for example kind: circle), or write a node name",
                False,
            )
        tags = _union_tags(data, loc)
        choices = f": one of {', '.join(sorted(tags))}" if tags else ""
        return loc, f"a {_sub_kind_word(loc)} needs a 'kind'{choices}", False
    if kind == "literal_error":
        expected = ctx.get("expected", "")
        choices = re.findall(r"'([^']*)'", expected)
        got = err.get("input")
        return (
            loc,
            f"{quote(got)} is not allowed here; expected {expected}{did_you_mean(got, choices)}",
            False,
        )
    field = _field(loc)
    msg = _plain(err)
    return loc, f"{field}: {msg}" if field else msg, False


def _trailing_ints(loc: tuple) -> int:
    n = 0
    while n < len(loc) and isinstance(loc[-1 - n], int):
        n += 1
    return n


def _plain(err: dict) -> str:
    """pydantic's message, as a clause: no `Value error, ` prefix, lower case."""
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    return msg[0].lower() + msg[1:] if msg else msg


def _sub_kind_word(loc: tuple) -> str:
    """What a discriminated union nested in a node holds, by its field: a foreground, a layer."""
    field = _field(loc)
    if field is None:
        return "value"
    return _singular(field) if isinstance(loc[-1], int) else field


def _key_message(err: dict, loc: tuple) -> tuple[tuple, str, bool]:
    key = loc[-1] if loc else err.get("input")
    if loc[:1] == ("nodes",) and len(loc) == 2 and err["type"] == "string_pattern_mismatch":
        return (
            loc,
            f"{quote(key)} is not a node name: start with a letter or _, then letters, digits, _ or -",
            True,
        )
    if err["type"] == "literal_error":
        expected = (err.get("ctx") or {}).get("expected", "")
        choices = re.findall(r"'([^']*)'", expected)
        return (
            loc,
            f"{quote(key)} is not allowed here; expected {expected}{did_you_mean(key, choices)}",
            True,
        )
    owner = _field(loc[:-1])
    return loc, f"{owner + ': ' if owner else ''}key {quote(key)}: {_plain(err)}", True


# ---- unions: one error for a value no branch takes, else only the branch that took it -----

_VALIDATOR_WORDS = {
    "parse_angle": "an angle in degrees (30 or 30deg)",
    "parse_length": "a length (12mm, 1.5cm, 0.5in, 10pt)",
}
"""How a union branch that is a before-validator describes what it takes."""

_SCALARS = {
    "str": "a string",
    "float": "a number",
    "int": "a whole number",
    "bool": "true or false",
}


def _split_args(text: str) -> list[str]:
    """`a, b[c, d], e` -> ['a', 'b[c, d]', 'e']."""
    out, depth, start = [], 0, 0
    for i, ch in enumerate(text):
        if ch == "[":
            depth += 1
        elif ch == "]":
            depth -= 1
        elif ch == "," and depth == 0:
            out.append(text[start:i].strip())
            start = i + 1
    out.append(text[start:].strip())
    return [a for a in out if a]


def _describe(label: str, operand: bool, others: set[str]) -> list[str]:
    """What a union branch (pydantic's label for it) takes, as words: one item, or several
    (the values of a literal)."""
    m = re.fullmatch(r"([\w-]+)\[(.*)\]", label)
    if label in _SCALARS:
        return ["a node name" if operand and label == "str" else _SCALARS[label]]
    if m is None:
        return [label]
    head, inner = m.groups()
    if head == "literal":
        return [a if a.startswith("'") else f"'{a}'" for a in _split_args(inner)]
    if head in ("tagged-union", "union"):
        return ["a node (a mapping with a kind)" if operand else "a mapping with a kind"]
    if head.startswith("function-"):
        args = _split_args(inner)
        name = args[0].removesuffix("()") if args else ""
        if name in _VALIDATOR_WORDS:
            return [_VALIDATOR_WORDS[name]]
        return _describe(args[-1], operand, others) if len(args) > 1 else [label]
    if head == "list":
        if inner in others:
            return ["a list of them"]
        return ["a list of " + " or ".join(_describe(inner, operand, others))]
    if head == "tuple":
        args = _split_args(inner)
        if args and all(a == "float" for a in args):
            return [f"a list of {len(args)} numbers"]
        return [f"a list of {len(args)} values"]
    return [label]


def _either(items: list[str]) -> str:
    return items[0] if len(items) == 1 else ", ".join(items[:-1]) + " or " + items[-1]


def _merged_message(err: dict, loc: tuple, data: Any) -> str:
    labels = err["labels"]
    operand = _is_node_place(data, loc)
    got = err.get("input")
    field = _field(loc) or "value"
    items: list[str] = []
    for label in labels:
        for item in _describe(label, operand, set(labels) - {label}):
            if item not in items:
                items.append(item)
    if operand:
        return f"{field}: expected {_either(items)}, got {quote(got)}"
    choices = [i.strip("'") for i in items if i.startswith("'")]
    hint = did_you_mean(got, choices) if isinstance(got, str) and choices else ""
    shown = quote(got)
    return f"{field}: {shown} is not allowed here; expected {_either(items)}{hint}"


def _branch_at(err: dict, data: Any, start: int) -> int | None:
    """The first step at or after `start` that is not data (a union branch, maybe)."""
    steps = _steps(err["loc"], data)
    last = len(steps) - 1
    for i in range(start, len(steps)):
        if steps[i] == _OTHER and not (err["type"] == "missing" and i == last):
            return i
    return None


_DOOR_TYPES = {
    "string_type",
    "float_type",
    "float_parsing",
    "int_type",
    "int_parsing",
    "int_from_float",
    "bool_type",
    "bool_parsing",
    "list_type",
    "tuple_type",
    "dict_type",
    "model_type",
    "model_attributes_type",
    "literal_error",
    "is_instance_of",
}
"""Errors of a union branch that refused the value for what it is (its type, or not one of the
branch's values), rather than for something inside it."""


def _at_the_door(err: dict, k: int, data: Any) -> bool:
    """Whether the union branch at step `k` refused the value as a whole (so another branch
    may be what the user meant), rather than taking it and finding a problem inside."""
    steps = _steps(err["loc"], data)[k + 1 :]
    if any(s != _OTHER for s in steps):
        return False  # it looked inside the value
    if err["type"] in _DOOR_TYPES:
        return True
    labels = err["loc"][k:]
    before = ("function-before[", "function-plain[", "function-wrap[")
    return err["type"] == "value_error" and any(
        isinstance(label, str) and label.startswith(before) for label in labels
    )


def _rejects_kind(err: dict, k: int) -> bool:
    """Whether a union branch's error says the value's `kind` is not the branch's."""
    return err["loc"][k + 1 :] == ("kind",) and err["type"] in ("literal_error", "missing")


def _tag_error(group: list[dict], prefix: tuple, data: Any) -> dict:
    """The error a discriminated union gives for the mapping no branch's `kind` took."""
    value = _walk(data, _clean_loc(prefix, data))
    expected = [
        (e.get("ctx") or {}).get("expected", "") for e in group if e["type"] == "literal_error"
    ]
    if "kind" not in value:
        return {"type": "union_tag_not_found", "loc": prefix, "input": value, "msg": ""}
    return {
        "type": "union_tag_invalid",
        "loc": prefix,
        "input": value,
        "ctx": {"tag": value["kind"], "expected_tags": ", ".join(expected)},
        "msg": "",
    }


def _reduce_unions(errors: list[dict], data: Any, start: int = 0) -> list[dict]:
    """pydantic reports a value that fails a union once per branch. Where some branch took the
    value (its errors lie inside the value, or it is a discriminated union that read a mapping)
    keep only those; where none did, one error that lists what each branch takes."""
    out: list[dict] = []
    groups: dict[tuple, list[dict]] = {}
    for err in errors:
        k = _branch_at(err, data, start)
        if k is None:
            out.append(err)
        else:
            groups.setdefault(tuple(err["loc"][:k]), []).append(err)
    for prefix, group in groups.items():
        k = len(prefix)
        labels = list(dict.fromkeys(e["loc"][k] for e in group))
        if len(labels) > 1 and isinstance(_walk(data, _clean_loc(prefix, data)), dict):
            # a union of tagged models that pydantic did not build as a discriminated one
            # (it can happen when models were built on their own first): a branch whose `kind`
            # is not the mapping's did not take it
            wrong = {e["loc"][k] for e in group if _rejects_kind(e, k)}
            if wrong == set(labels):
                out.append(_tag_error(group, prefix, data))
                continue
            group = [e for e in group if e["loc"][k] not in wrong]
            labels = [label for label in labels if label not in wrong]
        if len(labels) == 1:  # not a union here: a validator step, or one branch
            out.extend(_reduce_unions(group, data, k + 1))
            continue
        took = [e for e in group if not _at_the_door(e, k, data)]
        if took:
            out.extend(_reduce_unions(took, data, k + 1))
        else:
            out.append(
                {
                    "type": "union_merged",
                    "loc": prefix,
                    "input": group[0].get("input"),
                    "labels": labels,
                    "msg": "",
                }
            )
    return out


def validate_scene(data: Any, positions: PositionMap) -> Any:
    """The Scene model for `data`; SceneError with every problem, each at its position."""
    from pydantic import ValidationError

    from .schema.scene import scene_model

    model = scene_model()
    if not isinstance(data, dict):
        raise SceneError(
            [
                Diagnostic(
                    positions.lookup(()),
                    "a scene is a mapping with keys such as version, sheet, nodes and design",
                )
            ]
        )
    try:
        return model.model_validate(data)
    except ValidationError as exc:
        diags = []
        seen = set()
        for err in _reduce_unions(exc.errors(), data):
            loc, message, at_key = _message(err, data)
            d = Diagnostic(positions.lookup(loc, key=at_key), message)
            if (d.position, d.message) not in seen:
                seen.add((d.position, d.message))
                diags.append(d)
        raise SceneError(diags) from None


# ---- files: what the nodes name, checked by the build's rule without reading a byte ----------


def _own_files(model: Any, loc: tuple, skip: tuple[str, ...] = ()) -> Iterator[tuple[tuple, str]]:
    """(data path, file name) of the files a model names, its nested models' included (but not
    those of the fields in `skip`: a node's operands are nodes of their own)."""
    from .schema.base import NodeModel

    for name, value in model.named_files().items():
        field = type(model).model_fields[name]
        yield loc + (field.alias or name,), value
    for name, field in type(model).model_fields.items():
        if name in skip:
            continue
        value = getattr(model, name)
        key = field.alias or name
        items = enumerate(value) if isinstance(value, (list, tuple)) else [(None, value)]
        for i, item in items:
            if isinstance(item, NodeModel):
                yield from _own_files(item, loc + ((key,) if i is None else (key, i)))


def _names_files(model: type, seen: set | None = None) -> bool:
    """Whether a model, or a model nested in its fields, may name a file."""
    from .schema.base import NodeModel

    seen = set() if seen is None else seen
    if model in seen:
        return False
    seen.add(model)
    if model.file_fields or model.named_files is not NodeModel.named_files:
        return True
    todo = [f.annotation for f in model.model_fields.values()]
    while todo:
        for t in _alternatives(todo.pop()):
            if _is_model(t) and issubclass(t, NodeModel) and t not in seen:
                if _is_node_kind(t):
                    continue  # an operand: a node of its own
                if _names_files(t, seen):
                    return True
            elif get_origin(t) in (list, tuple, dict):
                todo.extend(a for a in get_args(t) if a is not Ellipsis)
    return False


def _is_node_kind(model: type) -> bool:
    from .registry import KINDS

    tags = _kind_tags(model)
    return bool(tags) and tags[0] in KINDS and KINDS[tags[0]].model is model


def scene_files(data: Any) -> list[tuple[tuple, str]]:
    """(data path of the field, file name) of every file the nodes of scene data name, every
    node written in it (a named node, or one written inline), in the order written. Each node
    that may name a file is validated on its own (its operands stand in for nodes of their
    own), so this serves a scene that failed its schema too: a node that failed names none."""
    from pydantic import ValidationError

    from .registry import KINDS

    out: list[tuple[tuple, str]] = []

    def visit(node: Any, loc: tuple) -> None:
        if _kind_of(node) not in KINDS:
            return
        kind = KINDS[node["kind"]]
        if _names_files(kind.model):
            stub = {k: _stub(v) if k in kind.operands else v for k, v in node.items()}
            try:
                model = kind.model.model_validate(stub)
            except (ValidationError, TypeError, ValueError):
                pass
            else:
                out.extend(_own_files(model, loc, kind.operands))
        for name in kind.operands:
            value = node.get(name)
            if isinstance(value, list):
                for i, v in enumerate(value):
                    visit(v, loc + (name, i))
            else:
                visit(value, loc + (name,))

    if isinstance(data, dict):
        nodes = data.get("nodes")
        if isinstance(nodes, dict):
            for name, node in nodes.items():
                visit(node, ("nodes", name))
        visit(data.get("design"), ("design",))
        layers = data.get("layers")
        for i, layer in enumerate(layers if isinstance(layers, list) else []):
            if isinstance(layer, dict):
                visit(layer.get("design"), ("layers", i, "design"))
    return out


def _stub(operand: Any) -> Any:
    """An operand with each node written inline replaced by a name (they are checked alone)."""
    if isinstance(operand, list):
        return [_stub(v) for v in operand]
    return "_" if isinstance(operand, dict) else operand


def file_problems(
    files: list[tuple[tuple, str]],
    positions: PositionMap,
    base_dir: Path,
    allowed_dirs=(),
    max_bytes: int | None = None,
) -> list[Diagnostic]:
    """A diagnostic at each field whose file the build would refuse (missing, a folder,
    outside the allowed folders, too large): the build's own rule, context.find_file."""
    from .context import FileProblem, find_file

    out = []
    for loc, name in files:
        try:
            find_file(name, base_dir, allowed_dirs, max_bytes)
        except FileProblem as exc:
            out.append(Diagnostic(positions.lookup(loc), str(exc)))
    return out
