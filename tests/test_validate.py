"""Schema errors as a user meets them (one clear message per mistake, at its place), model
defaults that serialize cleanly, and `papercut check` seeing the files a scene names."""

from __future__ import annotations

import shutil
import subprocess
import sys
import textwrap
import typing
import warnings
from pathlib import Path

import pytest
from conftest import ROOT, SCENES
from pydantic import BaseModel, TypeAdapter
from pydantic_core import PydanticUndefined

from papercut_compiler.errors import SceneError
from papercut_compiler.source import PositionMap, read_yaml
from papercut_compiler.validate import validate_scene

HEAD = "version: 1\nname: t\nsheet: {width: 200mm, height: 200mm}\nnodes:\n"


def errors(nodes: str, design: str = "disc") -> list[str]:
    """`line:col: message` of every error of a scene with these nodes (and a disc)."""
    text = HEAD + textwrap.indent(textwrap.dedent(nodes).rstrip("\n") + "\n", "  ")
    text += "  disc: {kind: circle, radius: 30}\n" + f"design: {design}\n"
    data, positions = read_yaml(text, "s.yaml")
    with pytest.raises(SceneError) as err:
        validate_scene(data, positions)
    return [f"{d.position.line}:{d.position.col}: {d.message}" for d in err.value.diagnostics]


IMAGE = "{kind: image, src: a.png, at: [0, 0], width: 10, "


def test_misspelt_kinds_inside_a_node_say_what_they_are_and_suggest():
    assert errors(f"p: {IMAGE}foreground: {{kind: grabcutt}}}}") == [
        "5:74: unknown foreground kind 'grabcutt' (did you mean 'grabcut'?); one of: grabcut, mask, scissors"
    ]
    assert errors(f"p: {IMAGE}layers: [{{kind: treshold, interval: [0, 9]}}]}}") == [
        "5:71: unknown layer kind 'treshold' (did you mean 'threshold'?); one of: canny, dog, threshold"
    ]
    assert errors(f"p: {IMAGE}foreground: {{rect: [1, 2, 3, 4]}}}}") == [
        "5:67: a foreground needs a 'kind': one of grabcut, mask, scissors"
    ]
    # node kinds keep their own message, inline or named
    assert errors("c: {kind: circl, radius: 3}") == [
        "5:13: unknown node kind 'circl' (did you mean 'circle'?)"
    ]
    assert errors("t: {kind: rotate, angle: 3, of: {kind: circl, radius: 3}}") == [
        "5:42: unknown node kind 'circl' (did you mean 'circle'?)"
    ]
    # and keys of nested models get their did-you-mean too
    assert errors(f"p: {IMAGE}connect: {{stratgy: fast}}}}") == [
        "5:65: unknown key 'stratgy' (did you mean 'strategy'?)"
    ]


def test_a_value_no_branch_of_a_union_takes_is_one_error():
    assert errors("m: {kind: mirror, of: disc, axis: z}") == [
        "5:37: axis: 'z' is not allowed here; expected 'x', 'y' or an angle in degrees (30 or 30deg)"
    ]
    assert errors("s: {kind: scale, of: disc, factor: twice}") == [
        "5:38: factor: 'twice' is not allowed here; expected a number or a list of 2 numbers"
    ]
    assert errors(
        "a: {kind: annuli, radii: [0, 9], fills: [disc], orders: [2], symmetry: cyclc}"
    ) == [
        "5:74: symmetry: 'cyclc' is not allowed here; expected 'cyclic', 'dihedral' or a list of "
        "them (did you mean 'cyclic'?)"
    ]
    assert errors("u: {kind: union, a: disc, b: 3}") == [
        "5:32: b: expected a node name or a node (a mapping with a kind), got 3"
    ]


def test_where_one_branch_took_the_value_only_its_error_is_said():
    assert errors("s: {kind: scale, of: disc, factor: [1, x]}") == [
        "5:42: factor: input should be a valid number, unable to parse string as a number"
    ]
    assert errors(
        "a: {kind: annuli, radii: [0, 9], fills: [disc], orders: [2], symmetry: [cyclic, foo]}"
    ) == ["5:83: 'foo' is not allowed here; expected 'cyclic' or 'dihedral'"]
    assert errors("t: {kind: rotate, angle: 3, of: {kind: mirror, of: disc, axis: zz}}") == [
        "5:66: axis: 'zz' is not allowed here; expected 'x', 'y' or an angle in degrees (30 or 30deg)"
    ]


def test_a_field_named_like_its_kind_is_positioned_right():
    assert errors("w: {kind: text, text: hi, valign: midle}") == [
        "5:37: 'midle' is not allowed here; expected 'baseline', 'bottom', 'middle' or 'top' "
        "(did you mean 'middle'?)"
    ]
    assert errors("p: {kind: points, points: [[0, 0], [1, 0], [1]]}") == [
        "5:46: points[2]: expected 2 values, got 1"
    ]
    assert errors("bad name: {kind: circle, radius: 3}") == [
        "5:3: 'bad name' is not a node name: start with a letter or _, then letters, digits, _ or -"
    ]


# ---- defaults --------------------------------------------------------------------------------


def _models() -> set[type]:
    from papercut_compiler.registry import KINDS
    from papercut_compiler.schema.scene import scene_model

    seen: set[type] = set()

    def visit(tp):
        if isinstance(tp, type) and issubclass(tp, BaseModel):
            if tp not in seen:
                seen.add(tp)
                for f in tp.model_fields.values():
                    visit(f.annotation)
            return
        if hasattr(tp, "__value__") and not isinstance(tp, type):
            visit(tp.__value__)
        for arg in typing.get_args(tp):
            visit(arg)

    visit(scene_model())
    for kind in KINDS.values():
        visit(kind.model)
    return seen


def test_every_default_is_what_validation_would_make_of_it():
    """A default whose type is not the field's (0 for `float | str`) makes pydantic warn each
    time the model is dumped (the node cache does, every build)."""
    models = _models()
    assert len(models) > 30
    checked = 0
    for model in sorted(models, key=lambda m: m.__name__):
        for name, f in model.model_fields.items():
            if f.default in (PydanticUndefined, None) and f.default_factory is None:
                continue
            default = f.default if f.default_factory is None else f.default_factory()
            tp = typing.Annotated[(f.annotation, *f.metadata)] if f.metadata else f.annotation
            adapter = TypeAdapter(tp)
            adapter.dump_python(default, warnings="error")
            value = adapter.validate_python(default)
            assert value == default and type(value) is type(default), (
                model.__name__,
                name,
                default,
            )
            checked += 1
    assert checked > 100


IMAGE_SCENE = textwrap.dedent(
    """\
    version: 1
    name: photo
    sheet: {width: 200mm, height: 200mm}
    material: {min_bridge: 0.3mm, min_hole: 0.3mm, min_strip: 0.2mm, min_web: 0.3mm, repair: true}
    nodes:
      photo: {kind: image, src: coffee.png, at: [20, 20], width: 160mm}
    design: photo
    """
)


def _image_scene(tmp_path: Path) -> Path:
    shutil.copy(SCENES / "images" / "coffee.png", tmp_path / "coffee.png")
    scene = tmp_path / "photo.yaml"
    scene.write_text(IMAGE_SCENE)
    return scene


def test_an_image_node_dumps_without_warnings(tmp_path):
    from papercut_compiler.keys import node_keys
    from papercut_compiler.pipeline import check_scene

    loaded, graph = check_scene(_image_scene(tmp_path))
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        node_keys(graph, loaded.scene)  # the node cache's key: model_dump of every node
        for node in graph.nodes.values():
            node.model_dump(mode="json", by_alias=True)
            node.model_dump()


@pytest.mark.slow
def test_building_an_image_scene_emits_no_warnings(tmp_path):
    from papercut_compiler.cache import NodeCache
    from papercut_compiler.errors import DesignError
    from papercut_compiler.pipeline import compile_scene

    scene = _image_scene(tmp_path)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        for _ in range(2):  # cold, then through the cache
            try:
                compile_scene(scene, cache=NodeCache(tmp_path / "cache"))
            except DesignError:
                pass  # whether the photo can be cut is not the point here


# ---- files -----------------------------------------------------------------------------------


FILES = textwrap.dedent(
    """\
    version: 1
    name: files
    sheet: {width: 200mm, height: 200mm}
    nodes:
      photo: {kind: image, src: IMAGE, at: [20, 20], width: 100mm}
      word: {kind: text, text: Hi, font: Vera-Bold}
    design: photo
    """
)


def _files_scene(tmp_path: Path, src: str) -> Path:
    (tmp_path / "scene").mkdir(exist_ok=True)
    scene = tmp_path / "scene" / "files.yaml"
    scene.write_text(FILES.replace("IMAGE", src))
    return scene


def test_check_uses_the_builds_rule_for_files(tmp_path):
    from PIL import Image

    from papercut_compiler.context import EvalContext, Sheet
    from papercut_compiler.pipeline import check_scene

    Image.new("RGB", (4, 4)).save(tmp_path / "outside.png")  # check reads an image's header
    (tmp_path / "scene" / "adir").mkdir(parents=True)
    for src in ("nothere.png", "adir", "../outside.png", "/etc/hostname.png"):
        scene = _files_scene(tmp_path, src)
        with pytest.raises(SceneError) as err:
            check_scene(scene)
        (d,) = err.value.diagnostics
        assert (d.position.line, d.position.col) == (5, 29)
        ctx = EvalContext(Sheet(200, 200, 10), 0.02, scene.parent, PositionMap(str(scene)))
        with pytest.raises(SceneError) as built:  # what evaluating the node says
            ctx.path(src, "src")
        assert built.value.diagnostics[0].message == d.message, src
    # a folder the build may read from (--allow-dir) is one check may look into
    scene = _files_scene(tmp_path, "../outside.png")
    check_scene(scene, allow_dirs=(tmp_path,))


def test_check_looks_at_files_without_loading_the_heavy_libraries(tmp_path):
    scene = _files_scene(tmp_path, "nothere.png")
    code = textwrap.dedent(
        f"""\
        import sys
        from papercut_compiler.errors import SceneError
        from papercut_compiler.pipeline import check_scene
        try:
            check_scene({str(scene)!r})
        except SceneError as exc:
            assert "does not exist" in str(exc)
        else:
            raise SystemExit("no error")
        heavy = sorted(m for m in ("numpy", "shapely", "skimage", "cv2", "PIL") if m in sys.modules)
        assert not heavy, heavy
        """
    )
    result = subprocess.run([sys.executable, "-c", code], cwd=ROOT, capture_output=True, text=True)
    assert result.returncode == 0, result.stderr


def test_what_each_model_says_it_reads():
    from papercut_compiler.image.node import Image, MaskForeground
    from papercut_compiler.motifs.node import Motifs
    from papercut_compiler.registry import node_types
    from papercut_compiler.text.node import Text
    from papercut_compiler.validate import scene_files

    node_types()
    assert Image.file_fields == ("src",) and MaskForeground.file_fields == ("src",)
    assert Motifs.file_fields == ("motif_file",)
    assert Text.model_validate({"kind": "text", "text": "a"}).named_files() == {}  # Vera, bundled
    assert Text.model_validate({"kind": "text", "text": "a", "font": "f/x.otf"}).named_files() == {
        "font": "f/x.otf"
    }
    data, positions = read_yaml((SCENES / "portrait.yaml").read_text(), "portrait.yaml")
    validate_scene(data, positions)
    assert scene_files(data) == [
        (("nodes", "photo", "src"), "images/astronaut.png")
    ]
