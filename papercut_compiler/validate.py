"""Plain data -> Scene model, with every pydantic error turned into a positioned message."""

from __future__ import annotations

import re
from typing import Any

from .errors import Diagnostic, SceneError, did_you_mean
from .source import PositionMap

_INTERNAL_LOC = re.compile(r"^[\w-]+\[.*\]$")


def _clean_loc(loc: tuple, data: Any) -> tuple:
    """The data path of a pydantic loc: union branches, tags and validator steps dropped.

    Guided by the data: a step that names an existing key or index is kept; a step that is a
    union tag (the `kind` of the mapping we are in) or an internal step is dropped.
    """
    out: list = []
    cur = data
    for part in loc:
        if isinstance(cur, dict) and part in cur:
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, list) and isinstance(part, int) and 0 <= part < len(cur):
            out.append(part)
            cur = cur[part]
        elif isinstance(cur, dict) and cur.get("kind") == part:
            continue
        elif isinstance(part, str) and (_INTERNAL_LOC.match(part) or part == "str"):
            continue
        else:
            out.append(part)
            cur = None
    return tuple(out)


def _walk(data: Any, loc: tuple) -> Any:
    for part in loc:
        try:
            data = data[part]
        except (KeyError, IndexError, TypeError):
            return None
    return data


def _allowed_keys(data: Any, parent: tuple) -> list[str]:
    """The keys allowed in the mapping at `parent`, found from its `kind` or its place."""
    from .devices.settings import Machine
    from .manufacture.settings import Material
    from .registry import KINDS
    from .schema.scene import Sheet, scene_model

    mapping = _walk(data, parent)
    model = None
    if isinstance(mapping, dict) and mapping.get("kind") in KINDS:
        model = KINDS[mapping["kind"]].model
    elif parent == ():
        model = scene_model()
    elif len(parent) == 1:
        model = {"sheet": Sheet, "material": Material, "machine": Machine}.get(parent[0])
    if model is None:
        return []
    return [f.alias or name for name, f in model.model_fields.items()]


def _message(err: dict, data: Any) -> tuple[tuple, str, bool]:
    """(data path, message, position at the key?) for one pydantic error."""
    loc = _clean_loc(err["loc"], data)
    kind = err["type"]
    ctx = err.get("ctx") or {}
    if kind == "extra_forbidden":
        key = loc[-1]
        hint = did_you_mean(key, _allowed_keys(data, loc[:-1]))
        where = _walk(data, loc[:-1])
        owner = f" in {where['kind']}" if isinstance(where, dict) and "kind" in where else ""
        return loc, f"unknown key '{key}'{owner}{hint}", True
    if kind == "missing":
        where = _walk(data, loc[:-1])
        if isinstance(where, dict) and "kind" in where:
            owner = where["kind"]
        else:
            owner = str(loc[-2]) if len(loc) >= 2 and isinstance(loc[-2], str) else "the scene"
        return loc[:-1], f"{owner} needs '{loc[-1]}'", False
    if kind == "union_tag_invalid":
        from .registry import KINDS

        tag = ctx.get("tag")
        return loc + ("kind",), f"unknown node kind '{tag}'{did_you_mean(tag, KINDS)}", False
    if kind == "union_tag_not_found":
        return loc, "a node needs a 'kind' (for example kind: circle), or write a node name", False
    if kind == "literal_error":
        expected = ctx.get("expected", "")
        choices = re.findall(r"'([^']*)'", expected)
        got = err.get("input")
        return (
            loc,
            f"'{got}' is not allowed here; expected {expected}{did_you_mean(got, choices)}",
            False,
        )
    msg = err["msg"]
    if msg.startswith("Value error, "):
        msg = msg[len("Value error, ") :]
    msg = msg[0].lower() + msg[1:] if msg else msg
    field = next((p for p in reversed(loc) if isinstance(p, str)), None)
    return loc, f"{field}: {msg}" if field else msg, False


def _is_str_branch_noise(err: dict) -> bool:
    """An operand is `name | node`: when a node was written, the `str` branch's complaint is noise."""
    return (
        err["type"] == "string_type"
        and isinstance(err.get("input"), dict)
        and err["loc"][-1:] == ("str",)
    )


_OPERAND_TYPES = {"string_type", "model_attributes_type", "dict_type", "model_type", "union_tag_not_found"}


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
        errors = exc.errors()
        # an operand that is neither a name nor a mapping fails both branches of `name | node`:
        # say that once, in those words
        operand_locs = {
            _clean_loc(e["loc"], data)
            for e in errors
            if e["type"] == "string_type" and e["loc"][-1:] == ("str",) and not isinstance(e.get("input"), dict)
        }
        for err in errors:
            operand = _clean_loc(err["loc"], data) in operand_locs and err["type"] in _OPERAND_TYPES
            if operand and err["type"] != "string_type":
                continue
            if not operand and _is_str_branch_noise(err):
                continue
            loc, message, at_key = _message(err, data)
            if operand:
                got = err.get("input")
                field = next((p for p in reversed(loc) if isinstance(p, str)), "operand")
                message = f"{field}: expected a node name or a node (a mapping with a kind), got {got!r}"
            d = Diagnostic(positions.lookup(loc, key=at_key), message)
            if (d.position, d.message) not in seen:
                seen.add((d.position, d.message))
                diags.append(d)
        raise SceneError(diags) from None
