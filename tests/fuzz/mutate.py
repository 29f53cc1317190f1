"""Mutations of the example scenes, at the YAML text level and at the value level.

A case is a pure function of (seed, index): `make_case(seed, index, build=...)` picks a base
scene and one to three mutations with `random.Random(f"{seed}:{index}")`, so a failure is
reproduced by its pair alone. Value mutations edit the parsed data and dump it back to YAML;
text mutations then edit the text (tags, aliases, nesting, control characters, truncation,
duplicate keys, tabs), and some edit the final bytes (invalid UTF-8, a cut inside a character).
"""

from __future__ import annotations

import copy
import functools
import random
import re
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import yaml

ROOT = Path(__file__).resolve().parents[2]
BASE_GLOBS = ("scenes/*.yaml", "scenes/figure10/*.yaml", "tests/scenes/*.yaml")

KINDS = (
    "circle", "rectangle", "ellipse", "polygon", "star", "path", "points", "frame", "text",
    "image", "tiling", "voronoi", "motifs", "rosette", "annuli", "group", "union", "intersect",
    "difference", "xor", "over", "under", "within", "without", "a", "b", "and", "translate",
    "rotate", "scale", "mirror", "threshold", "dog", "canny", "grabcut", "mask", "scissors",
    "offset", "nosuchkind",
)  # fmt: skip

BIG_INT = int("9" * 400)
NUMBERS: tuple[Any, ...] = (
    0, 0.0, -0.0, -1, -1e9, 1e15, 1e13, 1.7e308, 1e300, -1.7e308, 1e-20, 5e-324, 1e-9,
    float("nan"), float("inf"), float("-inf"), BIG_INT, -BIG_INT, 2**63, 2**64 + 1, 10**30,
)  # fmt: skip
UNIT_STRINGS = (
    "1e400mm", "5 mm", "-3cm", "10px", "50%", "mm", "1e15mm", "nanmm", "infmm", "-infmm",
    "0.0000001mm", "1.7e308in", "12pt", "3furlongs", "5mm mm", "%", "1e-20mm", "0mm", "-0mm",
    "9" * 400 + "mm", "1_000mm", "0x10mm", "½mm", "٣mm",
)  # fmt: skip
WRONG_TYPES: tuple[Any, ...] = (
    [1, 2], [], {}, {"a": 1}, True, False, None, "abc", "", "line\nbreak", "a\x01\x1b[31m",
    [[1, 2], [3]], [float("nan"), 1], ["circle"], {"kind": "circle"},
)  # fmt: skip
TOLERANCES: tuple[Any, ...] = (1e-20, 1e-9, 1e-6, 0, -1, 1e9, float("nan"), float("inf"), "1e-9mm")
SHEETS: tuple[Any, ...] = (1.7e308, 1e9, 1e6, 0.001, 0, -100, float("nan"), BIG_INT, "1e400mm")
MATERIAL_KEYS = ("min_bridge", "min_strip", "min_hole", "min_web")
MATERIAL_VALUES: tuple[Any, ...] = (10_000_000, 1e9, 1e-20, 0, -1, float("nan"), "1e6mm", BIG_INT)
ANGLES: tuple[Any, ...] = (90, 180, 45, 1e-9, 359.999999, -104.371, 1e300, float("nan"), BIG_INT)
TAGS = (
    "!!int", "!!float", "!!bool", "!!binary", "!!timestamp", "!!str", "!!null", "!!seq",
    "!!map", "!!set", "!!omap", "!!pairs", "!!merge", "!!value", "!foo", "!<tag:x,2000:y>",
    "!!python/object:os.system", "!!python/name:os.system", "!<tag:yaml.org,2002:int>",
)  # fmt: skip
CONTROL = [chr(c) for c in range(0x20) if c not in (0x0A,)] + [
    "\x7f", "\x85", "\u2028", "\u2029", "\ufeff", "\ufffe", "\uffff", "\u200b", "\u202e",
    "\U0001f600", "\u0301", "\ud800", "\udfff", "\x80", "\x9b", "\u00a0", "\u3000",
]  # fmt: skip
INDICATORS = list(":-{}[]'\"|>%@`#&*!?,")


@dataclass
class Case:
    """One generated scene: its bytes, where it came from and what was done to it."""

    seed: int
    index: int
    base: str  # the base scene, relative to the repository
    data: bytes
    mutations: list[str] = field(default_factory=list)
    build: bool = False
    label: str = ""  # a file name of its own (corpus cases)

    @property
    def name(self) -> str:
        return self.label or f"{'b' if self.build else 'c'}{self.seed}_{self.index}.yaml"


@functools.cache
def base_scenes() -> tuple[Path, ...]:
    """The example and test scenes the fuzzer starts from, in a fixed order."""
    found: list[Path] = []
    for pattern in BASE_GLOBS:
        found.extend(sorted(ROOT.glob(pattern)))
    return tuple(found)


@functools.cache
def _base(path: Path) -> tuple[str, Any]:
    text = path.read_text(encoding="utf-8")
    return text, yaml.load(text, Loader=getattr(yaml, "CSafeLoader", yaml.SafeLoader))


# -- the value level -------------------------------------------------------------------------


def _paths(data: Any, prefix: tuple = ()) -> list[tuple]:
    """Every place in the data: the key path of each mapping value and list item."""
    out = [prefix]
    if isinstance(data, dict):
        for k, v in data.items():
            out.extend(_paths(v, prefix + (k,)))
    elif isinstance(data, list):
        for i, v in enumerate(data):
            out.extend(_paths(v, prefix + (i,)))
    return out


def _get(data: Any, path: tuple) -> Any:
    for k in path:
        data = data[k]
    return data


def _set(data: Any, path: tuple, value: Any) -> Any:
    if not path:
        return value
    _get(data, path[:-1])[path[-1]] = value
    return data


def _node_names(data: Any) -> list[str]:
    nodes = data.get("nodes") if isinstance(data, dict) else None
    return sorted(str(k) for k in nodes) if isinstance(nodes, dict) else []


def _node_places(data: Any) -> list[tuple]:
    """Paths of the mappings with a `kind` (the nodes, named or inline)."""
    return [p for p in _paths(data) if isinstance(_get(data, p), dict) and "kind" in _get(data, p)]


def _leaf(rng: random.Random, data: Any, want: Callable[[Any], bool] = lambda v: True) -> tuple | None:
    places = [p for p in _paths(data) if p and want(_get(data, p))]
    return rng.choice(places) if places else None


def _is_number(v: Any) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def v_number(rng: random.Random, data: Any) -> tuple[Any, str]:
    p = _leaf(rng, data, lambda v: _is_number(v) or isinstance(v, str))
    if p is None:
        return data, "number: no leaf"
    value = rng.choice(NUMBERS + UNIT_STRINGS)
    return _set(data, p, value), f"number {p} = {value!r:.60}"


def v_scale(rng: random.Random, data: Any) -> tuple[Any, str]:
    p = _leaf(rng, data, _is_number)
    if p is None:
        return data, "scale: no number"
    k = rng.randint(-25, 25)
    old = _get(data, p)
    try:
        new = old * 10.0**k * rng.choice((1, -1))
    except OverflowError:
        new = float("inf")
    return _set(data, p, new), f"scale {p} by 1e{k}"


def v_wrong_type(rng: random.Random, data: Any) -> tuple[Any, str]:
    p = _leaf(rng, data)
    if p is None:
        return data, "type: empty"
    value = copy.deepcopy(rng.choice(WRONG_TYPES))
    return _set(data, p, value), f"type {p} = {value!r:.40}"


def v_empty(rng: random.Random, data: Any) -> tuple[Any, str]:
    p = _leaf(rng, data, lambda v: isinstance(v, (list, dict, str)))
    if p is None:
        return data, "empty: none"
    old = _get(data, p)
    return _set(data, p, type(old)()), f"empty {p}"


def v_delete(rng: random.Random, data: Any) -> tuple[Any, str]:
    p = _leaf(rng, data)
    if p is None:
        return data, "delete: none"
    parent = _get(data, p[:-1])
    del parent[p[-1]]
    return data, f"delete {p}"


def v_unknown_key(rng: random.Random, data: Any) -> tuple[Any, str]:
    places = [p for p in _paths(data) if isinstance(_get(data, p), dict)]
    p = rng.choice(places)
    key = rng.choice(("radious", "kind_", "extra", "", "0", "nodes", "a\x00b"))
    _get(data, p)[key] = rng.choice((1, "x", [1]))
    return data, f"unknown key {key!r} at {p}"


def v_reference(rng: random.Random, data: Any) -> tuple[Any, str]:
    names = _node_names(data)
    refs = [p for p in _paths(data) if p and isinstance(_get(data, p), str) and _get(data, p) in names]
    if not refs:
        return data, "reference: none"
    p = rng.choice(refs)
    choice = rng.random()
    if choice < 0.35 and len(p) >= 2 and p[0] == "nodes":
        new = p[1]  # the node names itself: a cycle
    elif choice < 0.5:
        new = rng.choice(("nothere", "", "design", "nodes", _get(data, p).upper()))
    else:
        new = rng.choice(names)
    return _set(data, p, new), f"reference {p} = {new!r}"


def v_kind(rng: random.Random, data: Any) -> tuple[Any, str]:
    places = _node_places(data)
    if not places:
        return data, "kind: no node"
    p = rng.choice(places)
    kind = rng.choice(KINDS)
    _get(data, p)["kind"] = kind
    return data, f"kind {p} = {kind}"


def v_tolerance(rng: random.Random, data: Any) -> tuple[Any, str]:
    value = rng.choice(TOLERANCES)
    data["tolerance"] = value
    return data, f"tolerance = {value!r}"


def v_sheet(rng: random.Random, data: Any) -> tuple[Any, str]:
    sheet = data.setdefault("sheet", {})
    if not isinstance(sheet, dict):
        return data, "sheet: not a mapping"
    key = rng.choice(("width", "height", "margin"))
    value = rng.choice(SHEETS)
    sheet[key] = value
    if rng.random() < 0.3:
        frame = {"kind": "frame", "border": 5}
        data["design"] = {"kind": "union", "a": data.get("design"), "b": frame}
    return data, f"sheet.{key} = {value!r:.40}"


def v_material(rng: random.Random, data: Any) -> tuple[Any, str]:
    material = data.get("material")
    if not isinstance(material, dict):
        material = data["material"] = {}
    key = rng.choice(MATERIAL_KEYS)
    value = rng.choice(MATERIAL_VALUES)
    material[key] = value
    if rng.random() < 0.5:
        material["repair"] = True
    return data, f"material.{key} = {value!r:.40}, repair {material.get('repair')}"


def v_rotate(rng: random.Random, data: Any) -> tuple[Any, str]:
    """Wrap the design or a named node in a rotation (an angle that rarely lines up)."""
    angle = rng.choice(ANGLES) if rng.random() < 0.3 else round(rng.uniform(-360, 360), 3)
    about = [round(rng.uniform(0, 200), 3), round(rng.uniform(0, 200), 3)]
    names = _node_names(data)
    if names and rng.random() < 0.6:
        name = rng.choice(names)
        data["nodes"][name] = {"kind": "rotate", "of": data["nodes"][name], "angle": angle, "about": about}
        return data, f"rotate node {name} by {angle!r}"
    data["design"] = {"kind": "rotate", "of": data.get("design"), "angle": angle, "about": about}
    return data, f"rotate design by {angle!r}"


def v_huge(rng: random.Random, data: Any) -> tuple[Any, str]:
    """A node far over a limit: long text, a path of many commands, many points or nodes. The
    data gets a marker that `_dump` replaces with the text (building and dumping the data
    itself would take seconds)."""
    n = rng.choice((10**4, 10**5, 2 * 10**5))
    what = rng.choice(("text", "path", "points", "nodes", "group"))
    if what == "nodes":
        nodes = data.get("nodes") if isinstance(data, dict) else None
        if not isinstance(nodes, dict):
            return data, "huge nodes: no nodes"
        nodes[f"{HUGE}nodes_{min(n, 20000)}"] = 1
    else:
        data["design"] = {"kind": "union", "a": data.get("design"), "b": f"{HUGE}{what}_{n}"}
    return data, f"huge {what} {n}"


HUGE = "__fuzz_huge_"


def _huge_text(what: str, n: int) -> str:
    if what == "text":
        return "{kind: text, text: " + "W" * n + ", size: 5mm}"
    if what == "path":
        return '{kind: path, d: "M 0 0 ' + "L 1 1 L 2 0 " * (n // 2) + 'Z"}'
    if what == "points":
        return "{kind: points, points: [" + ", ".join(f"[{i % 97}, {i * 7 % 89}]" for i in range(n // 10)) + "]}"
    circles = (f"{{kind: circle, center: [{i % 90}, 5], radius: 1}}" for i in range(n // 20))
    return "{kind: group, of: [" + ", ".join(circles) + "]}"


def _expand_huge(text: str) -> str:
    def nodes(m: re.Match) -> str:
        indent, n = m.group(1), int(m.group(2))
        return "\n".join(f"{indent}n{i}: {{kind: circle, center: [50, 50], radius: 1}}" for i in range(n))

    def layers(m: re.Match) -> str:
        return "[" + ", ".join("{design: {kind: circle, radius: 5}}" for _ in range(int(m.group(1)))) + "]"

    text = re.sub(rf"^( *){HUGE}nodes_(\d+): 1$", nodes, text, flags=re.M)
    text = re.sub(rf"'?{HUGE}layers_(\d+)'?", layers, text)  # layered.l_count's many layers
    return re.sub(rf"{HUGE}(text|path|points|group)_(\d+)", lambda m: _huge_text(m.group(1), int(m.group(2))), text)


VALUE_MUTATIONS: tuple[Callable, ...] = (
    v_number, v_number, v_scale, v_wrong_type, v_empty, v_delete, v_unknown_key, v_reference,
    v_reference, v_kind, v_tolerance, v_sheet, v_material, v_rotate, v_rotate, v_huge,
)  # fmt: skip


def m_scale(rng: random.Random, data: Any) -> tuple[Any, str]:
    """A number nudged: the scene stays buildable, the geometry moves."""
    p = _leaf(rng, data, lambda v: _is_number(v) and v != 0)
    if p is None:
        return data, "nudge: no number"
    factor = rng.choice((0.5, 0.9, 0.99, 1.01, 1.1, 1.5, 2.0))
    return _set(data, p, round(_get(data, p) * factor, 6)), f"nudge {p} by {factor}"


def m_tolerance(rng: random.Random, data: Any) -> tuple[Any, str]:
    value = rng.choice((0.005, 0.01, 0.05, 0.1, 0.3))
    data["tolerance"] = value
    return data, f"tolerance = {value}"


def m_material(rng: random.Random, data: Any) -> tuple[Any, str]:
    material = data.get("material")
    if not isinstance(material, dict):
        material = data["material"] = {}
    key = rng.choice(MATERIAL_KEYS)
    material[key] = rng.choice((0.2, 0.5, 0.8, 1.5, 3.0))
    material["repair"] = rng.random() < 0.5
    return data, f"material.{key} = {material[key]}, repair {material['repair']}"


MILD_MUTATIONS: tuple[Callable, ...] = (v_rotate, v_rotate, v_rotate, m_scale, m_scale, v_reference, m_tolerance, m_material)
"""For builds: scenes that still build (or fail as designs), so evaluation, the manufacturability
check and the cache are what is exercised."""


def _dump(data: Any) -> str:
    dumper = getattr(yaml, "CSafeDumper", yaml.SafeDumper)
    text = yaml.dump(data, Dumper=dumper, sort_keys=False, allow_unicode=True, default_flow_style=None, width=100)
    return _expand_huge(text) if HUGE in text else text


# -- the text level --------------------------------------------------------------------------

SCALAR = re.compile(r"(?:(?<=: )|(?<=- )|(?<=\[)|(?<=, ))(?=[^\s\[\]{},#&*!|>'\"])")


def _scalar_offsets(text: str) -> list[int]:
    return [m.start() for m in SCALAR.finditer(text)]


def _at(rng: random.Random, text: str) -> int:
    offsets = _scalar_offsets(text)
    return rng.choice(offsets) if offsets else rng.randint(0, len(text))


def t_tag(rng: random.Random, text: str) -> tuple[str, str]:
    i = _at(rng, text)
    tag = rng.choice(TAGS)
    return text[:i] + tag + " " + text[i:], f"tag {tag} at {i}"


def t_tag_value(rng: random.Random, text: str) -> tuple[str, str]:
    """A tag with a value its constructor rejects, as the issue lists."""
    i = _at(rng, text)
    j = i
    while j < len(text) and text[j] not in ",]}\n#":
        j += 1
    tag, value = rng.choice(
        (("!!int", "ten"), ("!!float", "ten"), ("!!bool", "maybe"), ("!!timestamp", "soon"),
         ("!!binary", "abc"), ("!!binary", "@@@"), ("!!int", "0x"), ("!!float", "1e400"),
         ("!!int", "9" * 400), ("!!timestamp", "2001-13-45"), ("!!null", "x"))
    )  # fmt: skip
    return text[:i] + f"{tag} {value}" + text[j:], f"tag {tag} {value} at {i}"


def t_alias(rng: random.Random, text: str) -> tuple[str, str]:
    offsets = _scalar_offsets(text)
    if len(offsets) < 2:
        return text, "alias: too few scalars"
    a, b = sorted(rng.sample(offsets, 2))
    kind = rng.random()
    if kind < 0.4:  # an anchor on one value, its alias replacing a later one
        j = b
        while j < len(text) and text[j] not in ",]}\n#":
            j += 1
        return text[:a] + "&x " + text[a:b] + "*x" + text[j:], f"alias {a}->{b}"
    if kind < 0.6:
        return text[:b] + "*undefined " + text[b:], f"undefined alias at {b}"
    if kind < 0.85:
        j = b
        while j < len(text) and text[j] not in ",]}\n#":
            j += 1
        rec = rng.choice(("&r [*r]", "&r {k: *r}", "&r [1, [*r]]"))
        return text[:b] + rec + text[j:], f"recursive alias {rec} at {b}"
    laughs = "&l0 [a, a]\n" + "".join(f"l{i}: &l{i} [*l{i - 1}, *l{i - 1}, *l{i - 1}]\n" for i in range(1, 12))
    return "laughs: " + laughs + text, "alias expansion 3^11"


def t_nesting(rng: random.Random, text: str) -> tuple[str, str]:
    n = rng.choice((65, 100, 1000, 10000, 50000))
    i = _at(rng, text)
    j = i
    while j < len(text) and text[j] not in ",]}\n#":
        j += 1
    style = rng.choice(("[", "{"))
    inner = "[" * n + "1" + "]" * n if style == "[" else "{a: " * n + "1" + "}" * n
    return text[:i] + inner + text[j:], f"nesting {style}x{n} at {i}"


def t_block_nesting(rng: random.Random, text: str) -> tuple[str, str]:
    n = rng.choice((70, 300, 1000))
    lines = "".join("  " * d + f"k{d}:\n" for d in range(n)) + "  " * n + "x\n"
    return text + "deep:\n" + "".join("  " + line for line in lines.splitlines(True)), f"block nesting {n}"


def t_control(rng: random.Random, text: str) -> tuple[str, str]:
    i = rng.randint(0, len(text))
    c = rng.choice(CONTROL)
    return text[:i] + c + text[i:], f"char U+{ord(c):04X} at {i}"


def t_truncate(rng: random.Random, text: str) -> tuple[str, str]:
    i = rng.randint(0, len(text))
    return text[:i], f"truncate at {i}"


def t_duplicate(rng: random.Random, text: str) -> tuple[str, str]:
    lines = text.splitlines(True)
    keyed = [i for i, line in enumerate(lines) if re.match(r"\s*[\w-]+:", line)]
    if not keyed:
        return text, "duplicate: no key"
    i = rng.choice(keyed)
    line = lines[i] if lines[i].endswith("\n") else lines[i] + "\n"
    lines.insert(i + 1, line)
    m = re.search(r"\{(\w+):", line)
    if m and rng.random() < 0.5:  # a duplicate inside a flow mapping
        lines[i] = line.replace("{", "{" + m.group(1) + ": 1, ", 1)
        del lines[i + 1]
    return "".join(lines), f"duplicate key at line {i + 1}"


def t_tab(rng: random.Random, text: str) -> tuple[str, str]:
    lines = text.splitlines(True)
    indented = [i for i, line in enumerate(lines) if line.startswith(" ")]
    if indented and rng.random() < 0.7:
        i = rng.choice(indented)
        lines[i] = "\t" + lines[i].lstrip(" ")
        return "".join(lines), f"tab indent at line {i + 1}"
    i = rng.randint(0, len(text))
    return text[:i] + "\t" + text[i:], f"tab at {i}"


def t_indicator(rng: random.Random, text: str) -> tuple[str, str]:
    i = rng.randint(0, len(text))
    c = rng.choice(INDICATORS)
    return text[:i] + c + text[i:], f"indicator {c!r} at {i}"


def t_lines(rng: random.Random, text: str) -> tuple[str, str]:
    lines = text.splitlines(True)
    if len(lines) < 2:
        return text, "lines: too short"
    i, j = rng.sample(range(len(lines)), 2)
    what = rng.choice(("swap", "delete", "copy"))
    if what == "swap":
        lines[i], lines[j] = lines[j], lines[i]
    elif what == "delete":
        del lines[i]
    else:
        lines.insert(j, lines[i])
    return "".join(lines), f"lines {what} {i + 1},{j + 1}"


def t_document(rng: random.Random, text: str) -> tuple[str, str]:
    choice = rng.choice(("%YAML 1.1\n---\n", "%YAML 2.0\n---\n", "%TAG !x! tag:x,1:\n---\n", "---\n", "--- !!map\n"))
    if rng.random() < 0.3:
        return text + rng.choice(("\n---\nsecond: 1\n", "\n...\n", "\n--- [1]\n")), "second document"
    if rng.random() < 0.15:
        return rng.choice(("", "# only a comment\n", "[]", "null", "1", "'x'", "---")), "no mapping"
    return choice + text, f"directive {choice!r}"


def t_newlines(rng: random.Random, text: str) -> tuple[str, str]:
    style = rng.choice(("\r\n", "\r", "\x85", "\u2028"))
    return text.replace("\n", style), f"newlines {style!r}"


TEXT_MUTATIONS: tuple[Callable, ...] = (
    t_tag, t_tag, t_tag_value, t_tag_value, t_alias, t_alias, t_nesting, t_block_nesting,
    t_control, t_control, t_control, t_truncate, t_truncate, t_duplicate, t_tab, t_indicator,
    t_lines, t_document, t_newlines,
)  # fmt: skip


def b_bytes(rng: random.Random, data: bytes) -> tuple[bytes, str]:
    """Byte-level edits: invalid UTF-8, a cut inside a character, a BOM of another encoding."""
    what = rng.choice(("invalid", "cut", "bom"))
    i = rng.randint(0, len(data))
    if what == "invalid":
        junk = rng.choice((b"\xff", b"\xc3", b"\xed\xa0\x80", b"\xf4\x90\x80\x80", b"\xc0\xaf", b"\x00\x00"))
        return data[:i] + junk + data[i:], f"bytes {junk!r} at {i}"
    if what == "cut":
        wide = [k for k in range(len(data)) if data[k] >= 0xC0]
        k = rng.choice(wide) + 1 if wide else i
        return data[:k], f"cut inside a character at {k}"
    bom = rng.choice((b"\xff\xfe", b"\xfe\xff", b"\xef\xbb\xbf", b"\x00\x00\xfe\xff"))
    return bom + data, f"BOM {bom!r}"


# -- cases -----------------------------------------------------------------------------------


def _finite_dump(data: Any) -> str:
    try:
        return _dump(data)
    except (yaml.YAMLError, RecursionError, ValueError):
        return ""


def apply(fn: Callable, rng: random.Random, data: Any) -> tuple[Any, str]:
    """fn(rng, data), or the data unchanged and why, when the mutation does not fit the data
    (a mutation may assume a shape the scene no longer has after the one before)."""
    try:
        return fn(rng, data)
    except (KeyError, IndexError, TypeError, AttributeError) as exc:
        return data, f"{fn.__name__}: skipped ({type(exc).__name__})"


def make_case(seed: int, index: int, build: bool = False) -> Case:
    """The case (seed, index). Build cases lean on value mutations, which reach evaluation;
    check cases mix both levels."""
    rng = random.Random(f"{seed}:{index}:{'build' if build else 'check'}")
    bases = base_scenes()
    base = rng.choice(bases)
    text, parsed = _base(base)
    done: list[str] = []
    p_value = 0.85 if build else 0.5
    n = rng.choice((1, 1, 1, 2, 2, 3))
    values = [rng.random() < p_value for _ in range(n)]
    if any(values):
        data = copy.deepcopy(parsed)
        table = MILD_MUTATIONS if build and rng.random() < 0.7 else VALUE_MUTATIONS
        for _ in range(sum(values)):
            data, what = apply(rng.choice(table), rng, data)
            done.append(what[:120])
        text = _finite_dump(data) or text
    for _ in range(n - sum(values)):
        fn = rng.choice(TEXT_MUTATIONS)
        text, what = fn(rng, text)
        done.append(what[:120])
    raw = text.encode("utf-8", "surrogatepass")
    if not build and rng.random() < 0.05:
        raw, what = b_bytes(rng, raw)
        done.append(what)
    return Case(seed, index, base.relative_to(ROOT).as_posix(), raw, done, build)

