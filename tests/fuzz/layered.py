"""Mutations of layered scenes (`layers:` / `stack:`, the `depth` helper, spacers,
registration, the glb/3mf/lightbox outputs) and of bridges (`kind: bridge`, stencil text).

The bases are the layered and bridged example scenes and the small scenes in tests/fuzz/bases/;
each mutation edits the parsed data as mutate.py's value mutations do, and returns the data
and a line saying what it did. `make_layered_case` is `mutate.make_case` for these: a case is
still a pure function of (seed, index).
"""

from __future__ import annotations

import copy
import random
from collections.abc import Callable
from typing import Any

from .mutate import (
    BIG_INT,
    HUGE,
    ROOT,
    TEXT_MUTATIONS,
    UNIT_STRINGS,
    VALUE_MUTATIONS,
    WRONG_TYPES,
    Case,
    _base,
    _finite_dump,
    _get,
    _node_names,
    _node_places,
    apply,
    m_material,
    m_scale,
    v_rotate,
)

LAYERED_BASES = (
    "scenes/shadowbox_landscape.yaml", "scenes/depth_portrait.yaml", "scenes/bridges.yaml",
    "scenes/bridged_rosette.yaml", "scenes/papel_picado.yaml", "scenes/fig9_stencil.yaml",
    "tests/fuzz/bases/layered_three.yaml", "tests/fuzz/bases/layered_inline.yaml",
    "tests/fuzz/bases/bridge_islands.yaml", "tests/fuzz/bases/bridge_stencil.yaml",
    "tests/fuzz/bases/bridge_rosette.yaml",
)  # fmt: skip


BUILD_BASES = (  # the ones that build in a few seconds (the photograph's depth layers do not)
    "tests/fuzz/bases/layered_three.yaml", "tests/fuzz/bases/layered_inline.yaml",
    "tests/fuzz/bases/bridge_islands.yaml", "tests/fuzz/bases/bridge_stencil.yaml",
    "tests/fuzz/bases/bridge_rosette.yaml", "scenes/bridges.yaml",
)  # fmt: skip


COUNTS: tuple[Any, ...] = (0, 1, 2, 33, 64, 1000, 10**5, BIG_INT, -1, 2.5, float("nan"), "4", True)
LENGTHS: tuple[Any, ...] = (0, -1, 1e-9, 0.01, 1e6, 1e15, float("inf"), float("nan"), BIG_INT, "1e400mm", "3furlongs", "5mm")
OUTPUTS = ("pdf", "svg", "hpgl", "gpgl", "dxf", "png", "lightbox", "glb", "3mf", "stl", "GLB", "", "lightbox.png")
COLORS: tuple[Any, ...] = ("#fff", "#zzzzzz", "red", "", "#12345678", 255, None, "#1c2430\n", "#\u0661\u0662\u0663456")
GLYPHS = (
    "", " ", "O", "BOARD", "OOOOOOOO" * 40, "\u0301", "\U0001f600", "日本語", "\t", "A\u200bB",
    "8%@&B", "\u202eABC", "ÅØÆ", "\ufffd", "i" * 300, "O\nO", "\x00", "\ud7ff",
)  # fmt: skip


def _layers(data: Any) -> list | None:
    layers = data.get("layers") if isinstance(data, dict) else None
    return layers if isinstance(layers, list) else None


def _layer(rng: random.Random, data: Any) -> dict | None:
    layers = [x for x in _layers(data) or [] if isinstance(x, dict)]
    return rng.choice(layers) if layers else None


def _make_layered(rng: random.Random, data: Any) -> list:
    """The scene's layers, or layers made from its design (a single design becomes one to
    three layers, so the mutations reach a bridged scene's stack too)."""
    layers = _layers(data)
    if layers is not None:
        return layers
    design = data.pop("design", {"kind": "circle", "radius": 10})
    n = rng.choice((1, 2, 3))
    data["layers"] = [{"design": copy.deepcopy(design)} for _ in range(n)]
    data.setdefault("stack", {"spacing": "3mm"})
    return data["layers"]


def l_layers_type(rng: random.Random, data: Any) -> tuple[Any, str]:
    layers = _make_layered(rng, data)
    value = copy.deepcopy(rng.choice(WRONG_TYPES))
    if layers and rng.random() < 0.5:
        i = rng.randrange(len(layers))
        layers[i] = value
        return data, f"layer {i} = {value!r:.40}"
    if rng.random() < 0.5:
        data["stack"] = value
        return data, f"stack = {value!r:.40}"
    data["layers"] = value
    return data, f"layers = {value!r:.40}"


def l_count(rng: random.Random, data: Any) -> tuple[Any, str]:
    """Many layers: over MAX_LAYERS, far over it (a marker expanded in the text), or none."""
    layers = _make_layered(rng, data)
    n = rng.choice((0, 1, 31, 32, 33, 200, 5000, 10**5))
    if n >= 5000:
        data["layers"] = f"{HUGE}layers_{n}"
    else:
        data["layers"] = [copy.deepcopy(layers[i % len(layers)]) if layers else {"design": "x"} for i in range(n)]
    return data, f"{n} layers"


def l_empty(rng: random.Random, data: Any) -> tuple[Any, str]:
    layers = _make_layered(rng, data)
    value = rng.choice(({}, {"design": None}, {"design": ""}, {"design": {}}, {"material": {}}, {"design": []}))
    layers.insert(rng.randint(0, len(layers)), copy.deepcopy(value))
    return data, f"empty layer {value!r}"


def l_reference(rng: random.Random, data: Any) -> tuple[Any, str]:
    layers = _make_layered(rng, data)
    layer = _layer(rng, data)
    if layer is None:
        return data, "layer reference: no layer"
    names = _node_names(data)
    design = layer.get("design")
    new = rng.choice(("nothere", "design", "layers", "stack", (design.upper() if isinstance(design, str) else "X")))
    if names and rng.random() < 0.3:
        new = rng.choice(names) + "_"
    layer["design"] = new
    if rng.random() < 0.3 and names:  # a node that refers to a layer-only node, or to itself
        nodes = data["nodes"]
        name = rng.choice(names)
        nodes[name] = {"kind": "union", "a": name, "b": rng.choice(names)}
    return data, f"layer design = {new!r} ({len(layers)} layers)"


def l_both(rng: random.Random, data: Any) -> tuple[Any, str]:
    layers = _make_layered(rng, data)
    if rng.random() < 0.5:
        data["design"] = copy.deepcopy(layers[0]["design"]) if layers and isinstance(layers[0], dict) else "x"
        return data, "design and layers"
    del data["layers"]
    return data, "stack without layers"


def l_depth(rng: random.Random, data: Any) -> tuple[Any, str]:
    """A depth layer with absurd bands, or a depth node where only a layer may have one."""
    layers = _make_layered(rng, data)
    nodes = data.setdefault("nodes", {})
    if not isinstance(nodes, dict):
        return data, "depth: nodes not a mapping"
    image = next((n for n in sorted(nodes) if isinstance(nodes[n], dict) and nodes[n].get("kind") == "image"), None)
    if image is None or rng.random() < 0.3:
        image = "fz_photo"
        nodes[image] = {
            "kind": "image", "src": rng.choice(("images/astronaut.png", "images/missing.png", "images/LICENSES.md")),
            "at": [10, 10], "width": rng.choice((40, "30mm", 1e6, 0.01)), "value": "luminance",
        }  # fmt: skip
    depth: dict[str, Any] = {"kind": "depth", "of": image, "layers": rng.choice(COUNTS)}
    if rng.random() < 0.6:
        k = rng.choice((0, 1, 2, 3, 5, 40))
        depth["thresholds"] = rng.choice(([rng.randint(-10, 300) for _ in range(k)], [float("nan")] * k, "many", [[1]]))
    if rng.random() < 0.4:
        depth["order"] = rng.choice(("dark_front", "dark_back", "light_front", "", 1))
    if rng.random() < 0.4:
        depth["border"] = rng.choice(LENGTHS)
    if rng.random() < 0.1:
        depth["of"] = rng.choice(("nothere", "fz_depth", {"kind": "circle", "radius": 5}))
    nodes["fz_depth"] = depth
    where = rng.random()
    if where < 0.75 or not layers:
        layers.insert(rng.randint(0, len(layers)), {"design": "fz_depth"})
        return data, f"depth layer {depth!r:.100}"
    # a depth node used as an operand (refused) or inline as a layer's design
    if where < 0.9:
        data["nodes"]["fz_use"] = {"kind": "union", "a": "fz_depth", "b": {"kind": "circle", "radius": 5}}
        layers.append({"design": "fz_use"})
        return data, f"depth as an operand {depth!r:.80}"
    layers.append({"design": depth})
    return data, f"depth inline {depth!r:.80}"


def l_spacer(rng: random.Random, data: Any) -> tuple[Any, str]:
    _make_layered(rng, data)
    layer = _layer(rng, data)
    if layer is None:
        return data, "spacer: no layer"
    value = rng.choice(LENGTHS + UNIT_STRINGS[:6])
    layer["spacer"] = value
    if rng.random() < 0.5 and isinstance(data.get("stack"), dict):
        data["stack"]["spacers"] = rng.choice((True, False, "yes", 1, None))
    return data, f"spacer = {value!r:.40}"


def l_registration(rng: random.Random, data: Any) -> tuple[Any, str]:
    """Registration that cannot fit: a huge mark, a tiny or huge sheet, no frame to hold it."""
    _make_layered(rng, data)
    stack = data.get("stack")
    if not isinstance(stack, dict):
        stack = data["stack"] = {}
    stack["registration"] = rng.choice(("holes", "marks", "none", "pins", "", None, True))
    what = rng.random()
    if what < 0.5:
        stack["registration_size"] = rng.choice(LENGTHS + (200, 59.9, "60mm"))
        return data, f"registration {stack['registration']!r} size {stack['registration_size']!r:.40}"
    sheet = data.get("sheet")
    if not isinstance(sheet, dict):
        sheet = data["sheet"] = {}
    key = rng.choice(("width", "height", "margin"))
    sheet[key] = rng.choice((1, 3, 5, 0.1, 2000, 1e5, 1e9))
    return data, f"registration {stack['registration']!r}, sheet.{key} = {sheet[key]!r}"


def l_stack(rng: random.Random, data: Any) -> tuple[Any, str]:
    _make_layered(rng, data)
    stack = data.get("stack")
    if not isinstance(stack, dict):
        stack = data["stack"] = {}
    key = rng.choice(("spacing", "paper_thickness", "light", "preview_dpi", "spacers", "registration_size", "spacng", "depth"))
    value = rng.choice(LENGTHS + ("back", "front", "side", True, [1, 2], 1e5, 10**7, 0.001))
    stack[key] = value
    return data, f"stack.{key} = {value!r:.40}"


def l_outputs(rng: random.Random, data: Any) -> tuple[Any, str]:
    """The stack's outputs with tiny or huge sheets and preview resolutions."""
    k = rng.randint(0, 5)
    outputs = [rng.choice(OUTPUTS) for _ in range(k)]
    data["outputs"] = outputs if rng.random() < 0.9 else rng.choice(("glb", {"glb": 1}, [["glb"]]))
    what = rng.random()
    if what < 0.4:
        sheet = data.get("sheet")
        if not isinstance(sheet, dict):
            sheet = data["sheet"] = {}
        sheet[rng.choice(("width", "height"))] = rng.choice((0.5, 2, 1e4, 1e5, 1e7, "5000mm"))
    elif what < 0.7 and isinstance(data.get("stack"), dict):
        data["stack"]["preview_dpi"] = rng.choice((1, 0.01, 1200, 10**4, 10**6, float("nan"), -5))
    return data, f"outputs {data['outputs']!r:.60}"


def l_material(rng: random.Random, data: Any) -> tuple[Any, str]:
    _make_layered(rng, data)
    layer = _layer(rng, data)
    if layer is None:
        return data, "layer material: no layer"
    material = layer.get("material")
    if not isinstance(material, dict):
        material = layer["material"] = {}
    key = rng.choice(("color", "opacity", "min_bridge", "min_hole", "min_web", "repair", "colour", "thickness"))
    if key == "color":
        value = rng.choice(COLORS)
    elif key == "opacity":
        value = rng.choice((-1, 0, 1, 1.5, float("nan"), "50%", BIG_INT))
    else:
        value = rng.choice(LENGTHS + (True, "yes"))
    material[key] = value
    if rng.random() < 0.2:
        layer["name"] = rng.choice(("", "a\nb", "x" * 500, 5, None, "\x1b[31m", "layer 1 (front)"))
    return data, f"layer material.{key} = {value!r:.40}"


def _bridge_places(data: Any) -> list[tuple]:
    return [p for p in _node_places(data) if _get(data, p).get("kind") == "bridge"]


def b_field(rng: random.Random, data: Any) -> tuple[Any, str]:
    """A bridge node's fields set to odd values (a bridge is wrapped round the design if the
    scene has none)."""
    places = _bridge_places(data)
    if not places:
        return b_wrap(rng, data)
    node = _get(data, rng.choice(places))
    key = rng.choice(("count", "angle", "width", "style", "symmetric", "avoid", "drop_specks_below", "of", "wdth"))
    if key == "count":
        value = rng.choice(COUNTS)
    elif key == "angle":
        value = rng.choice((0, 90, 45, -720, 1e300, float("nan"), BIG_INT, "30deg", "north", [0, 90]))
    elif key in ("width", "drop_specks_below"):
        value = rng.choice(LENGTHS + ("1mm2", 1e4))
    elif key == "style":
        value = rng.choice(("shortest", "stencil", "STENCIL", "", "longest", 1, None))
    elif key == "symmetric":
        value = rng.choice((True, False, "true", 2, None))
    elif key == "avoid":
        names = _node_names(data)
        value = rng.choice(
            ("nothere", {"kind": "circle", "radius": 1e6}, {"kind": "rectangle", "size": [1000, 1000]},
             {"kind": "circle", "radius": 0}, rng.choice(names) if names else "x", [])
        )  # fmt: skip
    elif key == "of":
        value = rng.choice(("nothere", {"kind": "bridge", "of": {"kind": "circle", "radius": 5}}, {}, {"kind": "group", "of": []}))
    else:
        value = 1
    node[key] = copy.deepcopy(value)
    return data, f"bridge.{key} = {value!r:.60}"


def b_wrap(rng: random.Random, data: Any) -> tuple[Any, str]:
    """The design, a layer's design or a named node inside a bridge, with a few fields."""
    bridge: dict[str, Any] = {"kind": "bridge"}
    for key, values in (("count", (1, 2, 3, 50)), ("style", ("shortest", "stencil")), ("symmetric", (True, False)), ("angle", (0, 37, 90))):
        if rng.random() < 0.3:
            bridge[key] = rng.choice(values)
    layers = _layers(data)
    names = _node_names(data)
    if layers and rng.random() < 0.5:
        layer = rng.choice([x for x in layers if isinstance(x, dict)] or [{}])
        bridge["of"] = layer.get("design")
        layer["design"] = bridge
        return data, f"bridge round a layer {bridge!r:.80}"
    if names and rng.random() < 0.4:
        name = rng.choice(names)
        bridge["of"] = data["nodes"][name]
        data["nodes"][name] = bridge
        return data, f"bridge round node {name}"
    bridge["of"] = data.get("design", {"kind": "circle", "radius": 5})
    data["design"] = bridge
    return data, f"bridge round the design {bridge!r:.80}"


def b_stencil(rng: random.Random, data: Any) -> tuple[Any, str]:
    """Stencil text with odd glyphs, sizes and fonts, cut into the design or as a layer."""
    text: dict[str, Any] = {"kind": "text", "text": rng.choice(GLYPHS), "as": "holes", "stencil": rng.choice((True, True, "yes", 1))}
    if rng.random() < 0.6:
        text["size"] = rng.choice(("0.5mm", "2mm", "12mm", "300mm", 1e6, 0, -5, float("nan")))
    if rng.random() < 0.2:
        text["font"] = rng.choice(("nosuchfont", "DejaVu Sans", "../../etc/passwd", ""))
    panel = {"kind": "rectangle", "size": [rng.choice((60, 200, 1)), rng.choice((30, 80, 1))]}
    cut = {"kind": "intersect", "a": panel, "b": text}
    layers = _layers(data)
    if layers is not None and rng.random() < 0.5:
        layers.insert(rng.randint(0, len(layers)), {"design": cut})
        return data, f"stencil layer {text['text']!r:.40}"
    data.pop("layers", None)
    data.pop("stack", None)
    data["design"] = cut
    return data, f"stencil text {text['text']!r:.40} size {text.get('size')!r}"


LAYERED_MUTATIONS: tuple[Callable, ...] = (
    l_layers_type, l_count, l_empty, l_reference, l_reference, l_both, l_depth, l_depth,
    l_spacer, l_registration, l_registration, l_stack, l_outputs, l_outputs, l_material,
    b_field, b_field, b_field, b_wrap, b_stencil, b_stencil,
)  # fmt: skip


def lm_spacing(rng: random.Random, data: Any) -> tuple[Any, str]:
    """A mild stack change for builds: spacing, thickness, light, registration, spacers."""
    _make_layered(rng, data)
    stack = data.get("stack")
    if not isinstance(stack, dict):
        stack = data["stack"] = {}
    key = rng.choice(("spacing", "paper_thickness", "light", "registration", "spacers"))
    value = {
        "spacing": rng.choice((1, 2.5, 6)), "paper_thickness": rng.choice((0.2, 0.5, 1)),
        "light": rng.choice(("back", "front")), "registration": rng.choice(("holes", "marks", "none")),
        "spacers": rng.choice((True, False)),
    }[key]  # fmt: skip
    stack[key] = value
    if rng.random() < 0.5:
        data["outputs"] = rng.sample(["pdf", "svg", "lightbox", "glb", "3mf"], rng.randint(1, 4))
    return data, f"stack.{key} = {value!r}, outputs {data.get('outputs')}"


def lm_bridge(rng: random.Random, data: Any) -> tuple[Any, str]:
    places = _bridge_places(data)
    if not places:
        return b_wrap(rng, data)
    node = _get(data, rng.choice(places))
    key = rng.choice(("count", "style", "symmetric", "angle", "width"))
    value = {"count": rng.choice((1, 2, 3)), "style": rng.choice(("shortest", "stencil")),
             "symmetric": rng.choice((True, False)), "angle": rng.choice((0, 30, 90)),
             "width": rng.choice((0.8, 1.2, 2.0))}[key]  # fmt: skip
    node[key] = value
    return data, f"bridge.{key} = {value!r}"


LAYERED_MILD: tuple[Callable, ...] = (lm_spacing, lm_spacing, lm_bridge, lm_bridge, v_rotate, m_scale, m_material)


BUILD_HOSTILE: tuple[Callable, ...] = (l_registration, l_registration, l_outputs, l_outputs, l_spacer, l_depth, b_field, b_field, b_stencil, l_material)


def make_layered_case(seed: int, index: int, build: bool = False) -> Case:
    """The layered case (seed, index): a layered or bridged base, one to three layered or
    bridge mutations, sometimes a general value or text mutation on top."""
    rng = random.Random(f"{seed}:{index}:layered:{'build' if build else 'check'}")
    base = rng.choice(BUILD_BASES if build else LAYERED_BASES)
    text, parsed = _base(ROOT / base)
    data = copy.deepcopy(parsed)
    done: list[str] = []
    # builds: mostly mild changes (evaluation, outputs and the cache are exercised), and some
    # hostile ones that only evaluation can refuse (registration that cannot fit, a huge
    # sheet's glb, a depth node's bands)
    table = LAYERED_MILD if build and rng.random() < 0.6 else (BUILD_HOSTILE if build else LAYERED_MUTATIONS)
    for _ in range(rng.choice((1, 1, 2, 2, 3))):
        data, what = apply(rng.choice(table), rng, data)
        done.append(what[:120])
    if not build and rng.random() < 0.15:
        data, what = apply(rng.choice(VALUE_MUTATIONS), rng, data)
        done.append(what[:120])
    text = _finite_dump(data) or text  # the dump expands the HUGE placeholders, layers too
    if not build and rng.random() < 0.15:
        fn = rng.choice(TEXT_MUTATIONS)
        text, what = fn(rng, text)
        done.append(what[:120])
    label = f"{'lb' if build else 'lc'}{seed}_{index}.yaml"
    return Case(seed, index, base, text.encode("utf-8", "surrogatepass"), done, build, label)

