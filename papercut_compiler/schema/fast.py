"""A valid scene validated kind by kind: only the node kinds it uses are built.

The Scene model's validator holds the discriminated union of every node kind; pydantic builds
it whole on the first validation (about 70 ms of every fresh process, though a scene uses a few
kinds). Here each model is validated by a validator of its own, built on first use: a copy
of the model's core schema in which every operand (`Operand`, a node name or a node) and every
node of the `nodes:` table is a function that picks its kind's validator by `kind`. The copy
makes instances of the real classes (its schema's `cls` is the real model), so what it returns
is what the Scene model returns, equal field by field (tests/test_fast_validate.py).

It only ever answers for a scene that is valid: anything it does not take (an error, a kind it
does not know, a value of a type it does not expect, nodes nested deeper than MAX_DEPTH) makes
`validate` return None, and the caller validates with the Scene model, whose errors are the
ones reported. The copies are schemas of subclasses made for the purpose: the real classes
are not built by this module, so the Scene model, when it is built, is built as before (its
schema and its errors are the same whatever was validated first: tested). Once a real model
is built (the Scene model after a scene that failed, a node model validated alone by a
pre-check), pydantic-core reuses its validator in a copy built after it (its schema names the
class): that copy is the model's own validator (batch.py builds the Scene model before the
copies), and a copy built before stays a copy.

The same copies serialize: `dump` writes a scene as `model_dump(mode="json", by_alias=True)`
does without building the Scene model's serializer (the cache keys dump every scene).
"""

from __future__ import annotations

import copy
import sys
from typing import Any

MAX_DEPTH = 64
"""The deepest nesting of inline nodes taken here (deeper: the Scene model, with its guard)."""

_DEPTH = [0]
_FAST: dict[Any, tuple[Any, Any]] = {}
"""model key -> (SchemaValidator, SchemaSerializer) of its copy."""


class _Refused(ValueError):
    """A value this module does not take: the Scene model decides."""


def _node(value: Any) -> Any:
    from ..registry import KINDS

    if type(value) is not dict:
        raise _Refused("not a mapping")
    kind = value.get("kind")
    if type(kind) is not str or kind not in KINDS:
        raise _Refused("not a known kind")
    if _DEPTH[0] >= MAX_DEPTH:
        raise _Refused("nested too deeply")
    _DEPTH[0] += 1
    try:
        return _built(("kind", kind))[0].validate_python(value)
    finally:
        _DEPTH[0] -= 1


def _operand(value: Any) -> Any:
    return value if type(value) is str else _node(value)


def _layer(value: Any) -> Any:
    return _built("layer")[0].validate_python(value)


def _dump_node(value: Any, info: Any) -> Any:
    from ..registry import KINDS

    kind = getattr(value, "kind", None)
    if type(kind) is not str or kind not in KINDS or type(value) is not KINDS[kind].model:
        raise TypeError(f"not a node: {type(value).__name__}")
    return _built(("kind", kind))[1].to_python(value, mode=info.mode, by_alias=info.by_alias)


def _dump_operand(value: Any, info: Any) -> Any:
    return value if type(value) is str else _dump_node(value, info)


def _dump_layer(value: Any, info: Any) -> Any:
    return _built("layer")[1].to_python(value, mode=info.mode, by_alias=info.by_alias)


def _lazy(validate, dump) -> type:
    """A type whose schema is `validate`, serialized by `dump(value, info)`."""

    class Lazy:
        @classmethod
        def __get_pydantic_core_schema__(cls, source: Any, handler: Any) -> Any:
            from pydantic_core import core_schema

            return core_schema.no_info_plain_validator_function(
                validate,
                serialization=core_schema.plain_serializer_function_ser_schema(
                    dump, info_arg=True
                ),
            )

    return Lazy


LazyNode = _lazy(_node, _dump_node)
LazyOperand = _lazy(_operand, _dump_operand)
LazyLayer = _lazy(_layer, _dump_layer)


def _operand_fields(model: type, names: tuple[str, ...]) -> dict[str, Any]:
    """Each operand field of a node model, annotated as written with `Operand` and `Node`
    read as their lazy forms."""
    out = {}
    for name in names:
        owner = next(c for c in model.__mro__ if name in c.__dict__.get("__annotations__", {}))
        written = owner.__dict__["__annotations__"][name]
        if not isinstance(written, str):
            raise TypeError(f"{model.__name__}.{name}: an operand's annotation is not text")
        space = dict(vars(sys.modules[owner.__module__]))
        out[name] = eval(written, space, {"Operand": LazyOperand, "Node": LazyNode})  # noqa: S307
    return out


def _retarget(schema: Any, shadow: type, model: type) -> Any:
    """`schema` with the model schemas of `shadow` making instances of `model`."""
    if isinstance(schema, dict):
        out = {k: _retarget(v, shadow, model) for k, v in schema.items()}
        if out.get("type") == "model" and out.get("cls") is shadow:
            out["cls"] = model
        return out
    if isinstance(schema, list):
        return [_retarget(v, shadow, model) for v in schema]
    return schema


def _config(schema: Any, shadow: type) -> Any:
    """The core config pydantic gave the model schema of `shadow`."""
    if isinstance(schema, dict):
        if schema.get("type") == "model" and schema.get("cls") is shadow:
            return schema.get("config")
        items = schema.values()
    elif isinstance(schema, list):
        items = schema
    else:
        return None
    for v in items:
        found = _config(v, shadow)
        if found is not None:
            return found
    return None


def _copy_of(model: type, fields: dict[str, Any]) -> tuple[Any, Any]:
    """(validator, serializer) of `model` with `fields` (name -> annotation) read anew."""
    from pydantic import create_model
    from pydantic_core import SchemaSerializer, SchemaValidator

    shadow = create_model(
        model.__name__,
        __base__=model,
        __module__=model.__module__,
        **{name: (tp, copy.copy(model.model_fields[name])) for name, tp in fields.items()},
    )
    # forced: a subclass of a model that is built already says it is built too
    shadow.model_rebuild(force=True)
    built = shadow.__dict__["__pydantic_core_schema__"]
    config = _config(built, shadow)
    if config is None:
        raise RuntimeError(f"no model schema of {model.__name__}'s copy")
    schema = _retarget(built, shadow, model)
    return SchemaValidator(schema, config), SchemaSerializer(schema, config)


def _built(key: Any) -> tuple[Any, Any]:
    found = _FAST.get(key)
    if found is None:
        found = _FAST[key] = _make(key)
    return found


def _make(key: Any) -> tuple[Any, Any]:
    from .scene import NodeName, scene_model

    if key == "scene":
        return _copy_of(
            scene_model(),
            {
                "nodes": dict[NodeName, LazyNode],
                "design": LazyOperand | None,
                "layers": list[LazyLayer] | None,
            },
        )
    if key == "layer":
        from ..layers.model import layer_model

        scene_model()
        return _copy_of(layer_model(None), {"design": LazyOperand})
    from ..registry import KINDS, node_types

    node_types()
    kind = KINDS[key[1]]
    return _copy_of(kind.model, _operand_fields(kind.model, kind.operands))


def validate(data: Any) -> Any:
    """The Scene model's instance for scene data, or None when this module does not take it
    (the data is not valid, or not in a form taken here: validate it with the Scene model)."""
    if type(data) is not dict:
        return None
    _DEPTH[0] = 0
    try:
        return _built("scene")[0].validate_python(data)
    except Exception:  # noqa: BLE001 - whatever it is, the Scene model says it
        return None


def validate_node(kind: str, data: Any) -> Any:
    """The model of one node of kind `kind` validated alone (its operands as written: names
    stand for other nodes), or None when it is not taken here."""
    from ..registry import KINDS

    if kind not in KINDS or type(data) is not dict or data.get("kind") != kind:
        return None
    _DEPTH[0] = 0
    try:
        return _built(("kind", kind))[0].validate_python(data)
    except Exception:  # noqa: BLE001 - whatever it is, the model says it
        return None


def dump(scene: Any) -> dict:
    """`scene.model_dump(mode="json", by_alias=True)`, by the copies (the Scene model's own
    serializer when it is built already)."""
    from .scene import scene_model

    model = scene_model()
    if model.__pydantic_complete__ or type(scene) is not model:
        return scene.model_dump(mode="json", by_alias=True)
    return _built("scene")[1].to_python(scene, mode="json", by_alias=True)


def dump_node(node: Any) -> dict:
    """`node.model_dump(mode="json", by_alias=True)`, by its kind's copy."""
    from ..registry import KINDS

    kind = KINDS.get(getattr(node, "kind", None))
    if kind is None or type(node) is not kind.model or kind.model.__pydantic_complete__:
        return node.model_dump(mode="json", by_alias=True)
    return _built(("kind", node.kind))[1].to_python(node, mode="json", by_alias=True)


def warm() -> None:
    """Build the copies of the scene, a layer and every node kind (before forking workers)."""
    from ..registry import KINDS, node_types

    node_types()
    _built("scene")
    _built("layer")
    for name in KINDS:
        _built(("kind", name))
