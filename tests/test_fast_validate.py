"""The scene validated kind by kind (schema/fast.py) gives what the Scene model gives: equal
models and equal dumps for every valid scene, nothing for a scene the Scene model refuses
(whose errors are the Scene model's, whatever was built before), and the same outputs."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest
from conftest import ROOT
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.schema import fast
from papercut_compiler.schema.scene import scene_model
from papercut_compiler.source import read_yaml

SCENE_FILES = sorted(
    p.relative_to(ROOT).as_posix()
    for folder in ("scenes", "tests/scenes")
    for p in (ROOT / folder).rglob("*.yaml")
)


@pytest.fixture(autouse=True, scope="module")
def _copies():
    """The copies under test built as if no real model were built yet. A copy built once its
    model is built is that model's own validator (pydantic-core reuses a built model's
    validator wherever a schema names its class): the Scene model, built by the first
    comparison here or by an earlier test, would then be compared with itself."""
    from papercut_compiler.layers.model import layer_model
    from papercut_compiler.registry import KINDS, node_types

    node_types()
    models = [scene_model(), layer_model(None), *(k.model for k in KINDS.values())]
    built = [m for m in models if m.__dict__.get("__pydantic_complete__")]
    kept = dict(fast._FAST)
    fast._FAST.clear()
    try:
        for m in built:
            type.__setattr__(m, "__pydantic_complete__", False)
        fast.warm()
    finally:
        for m in built:
            type.__setattr__(m, "__pydantic_complete__", True)
    yield
    fast._FAST.clear()
    fast._FAST.update(kept)


def test_the_copies_under_test_validate_kind_by_kind(monkeypatch):
    """(So that the comparisons below compare the copies with the Scene model.)"""
    used = []
    real = fast._built
    monkeypatch.setattr(fast, "_built", lambda key: used.append(key) or real(key))
    scene_model().model_rebuild()  # built: the copies must not become it
    data = {
        "version": 1,
        "name": "x",
        "sheet": {"width": 10, "height": 10},
        "design": {"kind": "translate", "by": [1, 0], "of": {"kind": "circle", "radius": 2}},
    }
    assert fast.validate(data) is not None
    assert ("kind", "translate") in used and ("kind", "circle") in used


def _data(path: str):
    from papercut_compiler.errors import SceneError

    text = (ROOT / path).read_text(encoding="utf-8")
    try:
        return read_yaml(text, path)[0]
    except SceneError:
        return None  # not YAML a scene may be (tests/scenes/errors)


def _full(data):
    """The Scene model's answer: the model, or None when it refuses the data."""
    from pydantic import ValidationError

    try:
        return scene_model().model_validate(data)
    except ValidationError:
        return None


def _same(data) -> None:
    full = _full(data)
    got = fast.validate(data)
    if full is None:
        assert got is None
        return
    assert got is not None
    assert type(got) is type(full) and got == full
    assert got.model_fields_set == full.model_fields_set
    assert repr(got) == repr(full)
    dumped = full.model_dump(mode="json", by_alias=True)
    assert fast._built("scene")[1].to_python(full, mode="json", by_alias=True) == dumped
    assert fast.dump(got) == dumped


@pytest.mark.parametrize("path", SCENE_FILES)
def test_every_scene_validates_as_the_scene_model_validates_it(path):
    data = _data(path)
    if data is not None:
        _same(data)


def test_every_example_scene_is_taken_by_the_fast_path():
    for path in SCENE_FILES:
        if path.startswith("scenes/"):
            assert fast.validate(_data(path)) is not None, path


def test_each_node_alone_validates_as_its_model_validates_it():
    from pydantic import ValidationError

    from papercut_compiler.registry import KINDS

    for path in SCENE_FILES:
        data = _data(path)
        nodes = data.get("nodes") if isinstance(data, dict) else None
        for name, node in (nodes if isinstance(nodes, dict) else {}).items():
            if not isinstance(node, dict) or not isinstance(node.get("kind"), str) or node["kind"] not in KINDS:
                continue
            kind = KINDS[node["kind"]]
            stub = {k: "_" if k in kind.operands and isinstance(v, dict) else v for k, v in node.items()}
            try:
                want = kind.model.model_validate(stub)
            except ValidationError:
                want = None
            got = fast.validate_node(kind.name, stub)
            assert got == want, (path, name)
            if got is not None:
                assert fast.dump_node(got) == want.model_dump(mode="json", by_alias=True)


# ---- random scenes: valid ones equal, invalid ones refused ----------------------------------

LENGTHS = st.one_of(
    st.integers(1, 80), st.floats(0.5, 80, allow_nan=False), st.sampled_from(["12mm", "1.5cm", "0.5in", "10pt"])
)
POINT = st.tuples(st.integers(0, 150), st.integers(0, 150)).map(list)
JUNK = st.sampled_from([None, -3, 0, "x", "12 mm", [1, 2, 3], {"kind": "circle"}, True, 1e400, "nan", [], {}])


def _leaf():
    role = st.sampled_from([{}, {"as": "holes"}, {"as": "paper"}])
    circle = st.fixed_dictionaries({"kind": st.just("circle"), "center": POINT, "radius": LENGTHS})
    rect = st.fixed_dictionaries(
        {"kind": st.just("rectangle"), "center": POINT, "size": st.tuples(LENGTHS, LENGTHS).map(list)},
        optional={"corner_radius": st.integers(0, 5)},
    )
    star = st.fixed_dictionaries(
        {"kind": st.just("star"), "center": POINT, "radius": LENGTHS, "points": st.integers(3, 9)},
        optional={"ratio": st.floats(0.1, 0.9)},
    )
    polygon = st.fixed_dictionaries(
        {"kind": st.just("polygon"), "center": POINT, "radius": LENGTHS, "sides": st.integers(3, 9)}
    )
    return st.tuples(st.one_of(circle, rect, star, polygon), role).map(lambda p: {**p[0], **p[1]})


def _tree(names: list[str]):
    leaf = _leaf() | st.sampled_from(names)

    def grow(inner):
        binary = st.fixed_dictionaries(
            {"kind": st.sampled_from(["union", "over", "under", "intersect", "difference", "within"]),
             "a": inner, "b": inner}
        )
        xor = st.fixed_dictionaries(
            {"kind": st.just("xor"), "a": inner, "b": inner}, optional={"width": LENGTHS}
        )
        group = st.fixed_dictionaries({"kind": st.just("group"), "of": st.lists(inner, min_size=1, max_size=3)})
        moved = st.fixed_dictionaries(
            {"kind": st.just("translate"), "of": inner, "by": POINT}
        ) | st.fixed_dictionaries({"kind": st.just("rotate"), "of": inner, "angle": st.integers(-90, 90)})
        return binary | xor | group | moved

    return st.recursive(leaf, grow, max_leaves=6)


@st.composite
def scenes(draw):
    names = draw(st.lists(st.sampled_from(["a", "b", "c", "d"]), min_size=1, max_size=3, unique=True))
    tree = _tree(names)
    data = {
        "version": 1,
        "name": "random",
        "sheet": {"width": draw(LENGTHS), "height": draw(LENGTHS)},
        "nodes": {name: draw(tree.filter(lambda v: isinstance(v, dict))) for name in names},
        "design": draw(tree),
    }
    if draw(st.booleans()):
        data["outputs"] = draw(st.lists(st.sampled_from(["pdf", "svg", "hpgl", "dxf"]), min_size=1))
    if draw(st.booleans()):
        data["material"] = {"min_bridge": draw(LENGTHS)}
    if draw(st.booleans()):
        data["tolerance"] = draw(st.sampled_from([0.01, "0.05mm", 0.1]))
    return data


def _spoil(data, path: list, value):
    """`data` with the value at the end of `path` (keys into mappings, indices into lists,
    each taken modulo what is there) replaced by `value`."""
    out = json.loads(json.dumps(data))
    here = out
    for step in path[:-1]:
        if isinstance(here, dict) and here:
            here = here[sorted(here)[step % len(here)]]
        elif isinstance(here, list) and here:
            here = here[step % len(here)]
    if isinstance(here, dict) and here:
        here[sorted(here)[path[-1] % len(here)]] = value
    elif isinstance(here, list) and here:
        here[path[-1] % len(here)] = value
    return out


@settings(derandomize=True, max_examples=150, deadline=None)
@given(scenes())
def test_random_valid_scenes_validate_as_the_scene_model_validates_them(data):
    assert _full(data) is not None
    _same(data)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(scenes(), st.lists(st.integers(0, 7), min_size=1, max_size=6), JUNK)
def test_random_spoilt_scenes_are_refused_as_the_scene_model_refuses_them(data, path, junk):
    _same(_spoil(data, path, junk))


def test_nodes_nested_deeper_than_the_fast_path_takes_are_the_scene_models():
    node: object = {"kind": "circle", "radius": 5}
    for _ in range(fast.MAX_DEPTH + 5):
        node = {"kind": "translate", "of": node, "by": [1, 0]}
    data = {"version": 1, "name": "deep", "sheet": {"width": 100, "height": 100}, "design": node}
    from papercut_compiler.source import PositionMap
    from papercut_compiler.validate import validate_scene

    assert validate_scene(data, PositionMap("deep.yaml")) == _full(data)


# ---- the Scene model, built after the fast path, says what it said --------------------------

ERRORS_OF = textwrap.dedent(
    """\
    import json, re, sys
    from pathlib import Path
    from papercut_compiler.errors import SceneError
    from papercut_compiler.pipeline import check_scene, compile_scene

    if sys.argv[1] == "fast-first":
        from papercut_compiler.cache import open_cache
        from papercut_compiler.schema import fast

        for path in sorted(Path("scenes").rglob("*.yaml")):
            check_scene(path)
        compile_scene("scenes/figure10/a.yaml", cache=open_cache(sys.argv[2], 10**8))
        fast.warm()
    out = []
    for path in sorted(Path("tests/scenes/errors").glob("*.yaml")):
        try:
            check_scene(path)
        except SceneError as exc:
            out.append([str(path), [str(d) for d in exc.diagnostics]])
    from papercut_compiler.schema.scene import scene_model

    schema = re.sub(r":[0-9]+|0x[0-9a-f]+", "N", repr(scene_model().__pydantic_core_schema__))
    print(json.dumps({"errors": out, "schema": schema}))
    """
)


def test_the_scene_models_errors_are_the_same_after_the_fast_path(tmp_path):
    """In one process every example scene is checked (fast path) and one is built through the
    cache (the keys dump the scene), then every error scene is checked; in another, only the
    error scenes are: the diagnostics and the Scene model's schema are the same."""

    def run(*args):
        out = subprocess.run(
            [sys.executable, "-c", ERRORS_OF, *args], cwd=ROOT, capture_output=True, text=True
        )
        assert out.returncode == 0, out.stderr
        return json.loads(out.stdout.strip().splitlines()[-1])

    fresh, after = run("fresh"), run("fast-first", str(tmp_path / "cache"))
    assert len(fresh["errors"]) >= 15
    assert after["errors"] == fresh["errors"]
    assert after["schema"] == fresh["schema"]


LEAN = textwrap.dedent(
    """\
    import sys
    from papercut_compiler.cache import open_cache
    from papercut_compiler.pipeline import compile_scene
    from papercut_compiler.registry import KINDS
    from papercut_compiler.schema.scene import scene_model

    from papercut_compiler.schema import fast

    compile_scene("scenes/figure10/a.yaml", cache=open_cache(sys.argv[1], 10**8))
    built = [k for k, v in KINDS.items() if v.model.__pydantic_complete__]
    node = {"kind": "circle", "radius": 5}
    for _ in range(fast.MAX_DEPTH + 5):
        node = {"kind": "translate", "of": node, "by": [1, 0]}
    deep = {"version": 1, "name": "deep", "sheet": {"width": 100, "height": 100}, "design": node}
    print(scene_model().__pydantic_complete__, built, fast.validate(deep))
    """
)


def test_a_valid_scene_builds_neither_the_scene_model_nor_its_kinds(tmp_path):
    """... and nodes nested deeper than MAX_DEPTH are left to the Scene model. (Once a model
    is built, pydantic-core reuses its validator in the copies: the Scene model's answer.)"""
    out = subprocess.run(
        [sys.executable, "-c", LEAN, str(tmp_path / "cache")], cwd=ROOT, capture_output=True, text=True
    )
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip().splitlines()[-1] == "False [] None"


@pytest.mark.parametrize("scene", ["scenes/figure10/a.yaml", "scenes/xor.yaml"])
def test_the_outputs_are_the_same_by_either_path(scene, monkeypatch):
    from papercut_compiler.pipeline import compile_scene

    fast_files = compile_scene(ROOT / scene).files
    monkeypatch.setattr(fast, "validate", lambda data: None)
    assert compile_scene(ROOT / scene).files == fast_files


_CIRCLE = {"kind": "circle", "radius": 2}
ODD = {
    "a date": {"kind": "circle", "radius": __import__("datetime").date(2020, 1, 1)},
    "bytes as a node name": {"kind": "translate", "by": [1, 0], "of": b"a"},
    "bytes as a kind": {"kind": b"circle", "radius": 2},
    "a large int": {"kind": "circle", "radius": 10**400},
    "a bool as an operand": {"kind": "translate", "by": [1, 0], "of": True},
    "the field name of an alias": {"kind": "circle", "radius": 2, "as_": "holes"},
    "the alias and the field name": {"kind": "circle", "radius": 2, "as": "paper", "as_": "holes"},
    "a tuple of operands": {"kind": "group", "of": (_CIRCLE, "a")},
    "a set of operands": {"kind": "group", "of": frozenset(["a"])},
    "a mapping of operands": {"kind": "group", "of": {"0": _CIRCLE}},
    "a name for a list": {"kind": "group", "of": "a"},
    "a list for one operand": {"kind": "translate", "by": [1, 0], "of": [_CIRCLE]},
    "an extra key": {"kind": "circle", "radius": 2, "zzz": 1},
    "an unknown kind inline": {"kind": "translate", "by": [1, 0], "of": {"kind": "circel"}},
}


@pytest.mark.parametrize("what", sorted(ODD))
def test_odd_values_are_the_scene_models_or_left_to_it(what):
    """YAML's other types (dates, binary, large ints) and values pydantic coerces: the fast
    path gives the Scene model's instance, or nothing (the Scene model decides), never an
    instance the Scene model would not give."""
    base = {"version": 1, "name": "odd", "sheet": {"width": 10, "height": 10}}
    for data in (
        {**base, "nodes": {"a": _CIRCLE}, "design": ODD[what]},
        {**base, "nodes": {"a": _CIRCLE}, "layers": [{"design": ODD[what]}]},
    ):
        full, got = _full(data), fast.validate(data)
        if got is not None:
            assert full is not None and type(got) is type(full) and got == full
            assert got.model_fields_set == full.model_fields_set and repr(got) == repr(full)
