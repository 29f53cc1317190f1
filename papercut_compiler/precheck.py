"""Pre-checks: every scene error that needs no geometry, found before anything is evaluated.

Each node kind may register a pre-check (registry.node_precheck): a function of the node's
model and a PrecheckContext that returns diagnostics. It reads the node's fields, and at most
the header of a file it names (an image's size, a font's tables), and estimates the work the
node's evaluation would do (vertices, tiles, motifs, letters, pixels) against the limits, so
that a hostile scene is refused before the work rather than after it. It imports no numpy,
shapely or OpenCV. `papercut check` and `papercut build` both run every pre-check (through
pipeline.check_scene) and report all their problems at once.

A scene that failed its schema still gets the pre-checks of every node that is valid on its
own, and the file checks of those that are not: fixing a scene takes one round, not two.
"""

from __future__ import annotations

from collections.abc import Iterator
from dataclasses import dataclass, field, replace
from pathlib import Path
from typing import Annotated, Any, get_args, get_origin

from .context import FileProblem, Limits, Sheet, find_file
from .errors import Diagnostic, Position
from .source import PositionMap

MAX_LENGTH = 10_000.0
"""No length or coordinate may exceed 10 m (in mm): beyond it, doubles lose the overlay grid's
0.1 µm, and a sheet that size has no cutter."""

MIN_TOLERANCE = 0.001
"""The finest chord tolerance (mm), ten times the overlay grid: finer buys nothing a blade or a
laser can cut, and the work of flattening grows without bound as the tolerance falls."""

MAX_TOLERANCE = 10.0
"""The coarsest chord tolerance (mm)."""


@dataclass
class PrecheckContext:
    """What a pre-check may know: the scene's settings, where the node is, the limits."""

    sheet: Sheet | None  # None when the scene's own sheet failed its schema
    tolerance: float
    base_dir: Path
    limits: Limits
    positions: PositionMap
    allowed_dirs: tuple[Path, ...] = ()
    material: Any = None  # the scene's material (manufacture.settings.Material), if valid
    loc: tuple = ()
    source: Path | None = None  # the scene file, to place a column inside a string
    _lines: dict = field(default_factory=dict)  # shared by every view: the file's lines

    def at(self, loc: tuple) -> PrecheckContext:
        """The same context, positioned at the node whose data path is `loc`."""
        return replace(self, loc=tuple(loc))

    def position(self, *loc: object) -> Position:
        return self.positions.lookup(self.loc + loc)

    def error(self, message: str, *loc: object) -> Diagnostic:
        """A diagnostic at this node's field `loc`."""
        return Diagnostic(self.position(*loc), message)

    def error_in(self, message: str, text: str, offset: int, *loc: object) -> Diagnostic:
        """A diagnostic at character `offset` of the string `text`, the value of field `loc`:
        at that character in the file where the string is written on one line (plain or
        quoted, without escapes before it), else at the start of the value."""
        return Diagnostic(self.string_position(text, offset, *loc), message)

    def string_position(self, text: str, offset: int, *loc: object) -> Position:
        start = self.position(*loc)
        line = self._line(start.line)
        if line is None:
            return start
        col = start.col - 1
        body = col + 1 if line[col : col + 1] in ("'", '"') else col
        prefix = text[:offset]
        if "\n" in prefix or line[body : body + len(prefix)] != prefix:
            return start
        return Position(start.path, start.line, body + offset + 1)

    def _line(self, number: int) -> str | None:
        if "lines" not in self._lines:
            try:
                text = self.source.read_text(encoding="utf-8") if self.source else ""
            except (OSError, UnicodeDecodeError):
                text = ""
            self._lines["lines"] = text.splitlines()
        lines = self._lines["lines"]
        return lines[number - 1] if 0 < number <= len(lines) else None

    def file(self, relpath: str) -> Path | None:
        """The file a field names, or None when the build would refuse it (the file checks
        report that at the field already)."""
        try:
            return find_file(relpath, self.base_dir, self.allowed_dirs, self.limits.max_file_bytes)
        except FileProblem:
            return None

    def vertices(self, count: int, *loc: object) -> list[Diagnostic]:
        """An error when an estimate of the vertices a node makes is over the limit (an
        estimate from a curve flattened to flatten.MAX_SEGMENTS chords is a least count)."""
        from .flatten import MAX_SEGMENTS

        if count > self.limits.max_vertices:
            about = "more than" if count % MAX_SEGMENTS == 0 else "about"
            return [
                self.error(
                    f"this node would make {about} {count} vertices, over the limit of "
                    f"{self.limits.max_vertices}",
                    *loc,
                )
            ]
        return []


def run_prechecks(
    data: Any,
    positions: PositionMap,
    source: Path,
    limits: Limits,
    allow_dirs=(),
    scene: Any = None,
    nodes: dict | None = None,
    text: str | None = None,
) -> list[Diagnostic]:
    """Every pre-check's diagnostics, for scene data. `scene` is its validated model (None
    when it failed its schema); `nodes` its nodes by data path (else each node written in
    `data` is validated on its own, and a node that fails gets its file checks only). `text`
    is the scene's text, when it is not the file's (an editor's buffer)."""
    from .registry import KINDS

    base = source.parent
    sheet, tolerance, material, out = _settings(data, scene, positions)
    pctx = PrecheckContext(
        sheet,
        tolerance,
        base,
        limits,
        positions,
        tuple(Path(d) for d in allow_dirs),
        material,
        source=source,
        _lines={} if text is None else {"lines": text.splitlines()},
    )
    if nodes is None and scene is not None:
        nodes = _scene_nodes(scene, limits.max_nodes)
    elif nodes is None:
        found = _nodes_alone(data, limits.max_nodes)
        nodes, failed = found if found is not None else (None, {})
        out.extend(_failed_files(failed, pctx))
    if nodes is None:  # more nodes than the limit, which resolve reports: no work on them
        return out
    for loc, node in sorted(nodes.items(), key=lambda item: repr(item[0])):
        out.extend(_lengths(node, loc, positions))
        check = KINDS[node.kind].precheck
        if check is not None:
            out.extend(check(node, pctx.at(loc)))
    return out


def _settings(data: Any, scene: Any, positions: PositionMap):
    """(sheet, tolerance, material, diagnostics) of the scene: from its model, or from its
    data where the model failed (each part that validates on its own is used)."""
    out: list[Diagnostic] = []
    sheet_model = tolerance = material = None
    if scene is not None:
        sheet_model, tolerance, material = scene.sheet, scene.tolerance, scene.material
    elif isinstance(data, dict):
        sheet_model = _alone("sheet", data.get("sheet"))
        tolerance = _alone("tolerance", data.get("tolerance", 0.02))
        material = _alone("material", data.get("material", {}))
    sheet_problems = _lengths(sheet_model, ("sheet",), positions) if sheet_model else []
    out.extend(sheet_problems)
    if material is not None:
        out.extend(_lengths(material, ("material",), positions))
    if tolerance is not None and not MIN_TOLERANCE <= tolerance <= MAX_TOLERANCE:
        out.append(
            Diagnostic(
                positions.lookup(("tolerance",)),
                f"tolerance: {tolerance:g} mm is outside {MIN_TOLERANCE:g}..{MAX_TOLERANCE:g} mm",
            )
        )
        tolerance = min(max(tolerance, MIN_TOLERANCE), MAX_TOLERANCE)
    sheet = None
    if sheet_model is not None and not sheet_problems:
        sheet = Sheet(sheet_model.width, sheet_model.height, sheet_model.margin)
    return sheet, tolerance if tolerance is not None else 0.02, material, out


def _alone(name: str, value: Any) -> Any:
    """A top-level field of the scene validated on its own, or None if it fails."""
    from pydantic import ValidationError

    try:
        if name == "sheet":
            from .schema.scene import Sheet as SheetModel

            return SheetModel.model_validate(value)
        if name == "material":
            from .manufacture.settings import Material

            return Material.model_validate(value)
        from .units import parse_length

        length = parse_length(value)
        return length if length > 0 else None
    except (ValidationError, TypeError, ValueError):
        return None


def _scene_nodes(scene: Any, max_nodes: int) -> dict | None:
    """{loc: model} of every node of a validated scene, named or written inline (None when
    there are more than `max_nodes`)."""
    from .registry import KINDS

    out: dict = {}
    todo = [(m, ("nodes", name)) for name, m in scene.nodes.items()]
    todo.append((scene.design, ("design",)))
    todo.extend((lay.design, ("layers", i, "design")) for i, lay in enumerate(scene.layers or ()))
    while todo:
        node, loc = todo.pop()
        if node is None or isinstance(node, str):
            continue
        out[loc] = node
        if len(out) > max_nodes:
            return None
        for name in KINDS[node.kind].operands:
            value = getattr(node, name)
            if isinstance(value, (list, tuple)):
                todo.extend((v, loc + (name, i)) for i, v in enumerate(value))
            else:
                todo.append((value, loc + (name,)))
    return out


def _nodes_alone(data: Any, max_nodes: int) -> tuple[dict, dict] | None:
    """({loc: model} of the nodes written in `data` that validate on their own (operands
    standing in for nodes of their own), or once their unknown keys are dropped; {loc: raw
    mapping} of those that do not as written); None when there are more than `max_nodes`
    (nothing is validated then)."""
    from pydantic import ValidationError

    from .registry import KINDS, node_types

    node_types()
    todo: list[tuple[Any, tuple]] = []
    if isinstance(data, dict):
        named = data.get("nodes")
        if isinstance(named, dict):
            todo.extend((node, ("nodes", name)) for name, node in named.items())
        todo.append((data.get("design"), ("design",)))
        layers = data.get("layers")
        for i, layer in enumerate(layers if isinstance(layers, list) else []):
            if isinstance(layer, dict):
                todo.append((layer.get("design"), ("layers", i, "design")))
    found: list[tuple[Any, tuple]] = []
    while todo:  # without recursion: inline nodes may nest deep
        node, loc = todo.pop()
        if not isinstance(node, dict) or not isinstance(node.get("kind"), str):
            continue
        if node["kind"] not in KINDS:
            continue
        found.append((node, loc))
        if len(found) > max_nodes:
            return None
        for name in KINDS[node["kind"]].operands:
            value = node.get(name)
            for i, v in enumerate(value) if isinstance(value, list) else [(None, value)]:
                todo.append((v, loc + ((name,) if i is None else (name, i))))
    good: dict = {}
    bad: dict = {}
    for node, loc in found:
        kind = KINDS[node["kind"]]
        stub = {k: _stub(v) if k in kind.operands else v for k, v in node.items()}
        known = {f.alias or n for n, f in kind.model.model_fields.items()} | set(
            kind.model.model_fields
        )
        for attempt in (stub, {k: v for k, v in stub.items() if k in known}):
            try:  # a misspelt key is reported by the schema: the rest is checked without it
                good[loc] = kind.model.model_validate(attempt)
                break
            except (ValidationError, TypeError, ValueError):
                bad[loc] = node  # failed as written: validate.scene_files skips its files
    return good, bad


def _stub(operand: Any) -> Any:
    if isinstance(operand, list):
        return [_stub(v) for v in operand]
    return "_" if isinstance(operand, dict) else operand


def _failed_files(failed: dict, pctx: PrecheckContext) -> list[Diagnostic]:
    """The file checks of nodes that failed their schema: each file field that holds a string
    (as the node's model would read it) is checked by the build's rule."""
    from .registry import KINDS
    from .validate import file_problems

    named = []
    for loc, raw in sorted(failed.items(), key=lambda item: repr(item[0])):
        model = KINDS[raw["kind"]].model
        given = {f: raw[f] for f in model.file_fields if isinstance(raw.get(f), str)}
        if not given:
            continue
        try:
            files = model.model_construct(**given).named_files()
        except (AttributeError, TypeError, ValueError):
            continue
        named.extend((loc + (model.model_fields[f].alias or f,), v) for f, v in files.items())
    return file_problems(
        named, pctx.positions, pctx.base_dir, pctx.allowed_dirs, pctx.limits.max_file_bytes
    )


# ---- lengths: none beyond MAX_LENGTH -------------------------------------------------------


def _is_length(annotation: Any, metadata: list | tuple) -> bool:
    from pydantic.functional_validators import BeforeValidator

    from .units import parse_length

    marks = list(metadata)
    if get_origin(annotation) is Annotated:
        marks.extend(get_args(annotation)[1:])
    return any(isinstance(m, BeforeValidator) and m.func is parse_length for m in marks)


def _spec(annotation: Any, metadata: list | tuple = ()) -> Any:
    """Where the lengths are in values of a type, worked out once per type: "L" a length,
    "M" a model (its own plan), ("seq", spec) every item, ("tuple", [spec, ...]) each item,
    ("union", [spec, ...]) whichever fits the value; None: no length inside."""
    from .validate import _alternatives, _is_model

    if _is_length(annotation, metadata):
        return "L"
    specs: list = []
    for t in _alternatives(annotation):
        if _is_length(t, ()):
            specs.append("L")
        elif _is_model(t):
            specs.append("M")
        else:
            origin, args = get_origin(t), get_args(t)
            if origin is list or (origin is tuple and args[-1:] == (Ellipsis,)):
                inner = _spec(args[0])
                if inner is not None:
                    specs.append(("seq", inner))
            elif origin is tuple:
                inner = [_spec(a) for a in args]
                if any(x is not None for x in inner):
                    specs.append(("tuple", inner))
    if not specs:
        return None
    return specs[0] if len(specs) == 1 else ("union", specs)


_PLANS: dict[type, list] = {}


def _plan(cls: type) -> list:
    """(attribute, key in the data, spec) of the fields of a model class that hold lengths
    (a node's operands left out: they are nodes of their own)."""
    if cls not in _PLANS:
        from .registry import KINDS

        kind = cls.model_fields.get("kind")
        tags = get_args(kind.annotation) if kind is not None else ()
        operands = KINDS[tags[0]].operands if tags and tags[0] in KINDS else ()
        plan = []
        for name, f in cls.model_fields.items():
            if name in operands:
                continue
            spec = _spec(f.annotation, f.metadata)
            if spec is not None:
                plan.append((name, f.alias or name, spec))
        _PLANS[cls] = plan
    return _PLANS[cls]


def _walk_spec(spec: Any, value: Any, loc: tuple) -> Iterator[tuple[tuple, float]]:
    from pydantic import BaseModel

    if spec == "L":
        if isinstance(value, float):
            yield loc, value
    elif spec == "M":
        if isinstance(value, BaseModel):
            yield from _model_lengths(value, loc)
    elif spec[0] == "seq":
        if isinstance(value, (list, tuple)):
            for i, item in enumerate(value):
                yield from _walk_spec(spec[1], item, loc + (i,))
    elif spec[0] == "tuple":
        if isinstance(value, (list, tuple)):
            for i, (sub, item) in enumerate(zip(spec[1], value, strict=False)):
                if sub is not None:
                    yield from _walk_spec(sub, item, loc + (i,))
    else:  # a union: the branches that fit the value (at most one, for the scene's types)
        seen: set = set()
        for sub in spec[1]:
            for where, v in _walk_spec(sub, value, loc):
                if where not in seen:
                    seen.add(where)
                    yield where, v


def _model_lengths(model: Any, loc: tuple) -> Iterator[tuple[tuple, float]]:
    for name, key, spec in _plan(type(model)):
        yield from _walk_spec(spec, getattr(model, name), loc + (key,))


def _lengths(model: Any, loc: tuple, positions: PositionMap) -> list[Diagnostic]:
    """An error at each length of a model (and its nested models) beyond MAX_LENGTH."""
    out = []
    for where, value in _model_lengths(model, loc):
        if abs(value) > MAX_LENGTH:
            field = next((p for p in reversed(where) if isinstance(p, str)), "value")
            out.append(
                Diagnostic(
                    positions.lookup(where),
                    f"{field}: {value:g} mm is beyond the limit of {MAX_LENGTH:g} mm (10 m)",
                )
            )
    return out


# ---- pre-checks of kinds whose modules hold no checks of their own --------------------------


def _register() -> None:
    """Pre-checks of the scale transform and the annuli: arithmetic on their fields, with the
    messages their evaluation gives."""
    from .registry import node_precheck
    from .symmetry.node import Annuli
    from .transforms import Scale

    @node_precheck(Scale)
    def _scale_check(node: Scale, pctx: PrecheckContext) -> list[Diagnostic]:
        fx, fy = (node.factor, node.factor) if isinstance(node.factor, float) else node.factor
        if fx == 0 or fy == 0:
            return [pctx.error("a scale factor of 0 flattens the design to nothing", "factor")]
        return []

    @node_precheck(Annuli)
    def _annuli_check(node: Annuli, pctx: PrecheckContext) -> list[Diagnostic]:
        r, rim, last = node.radii, node.rim, len(node.radii) - 2
        for i in range(len(r) - 1):
            inner = r[i] + rim / 2 if r[i] > 0 else 0.0
            outer = r[i + 1] - (rim if i == last else rim / 2)
            if outer <= inner:
                message = f"band {i} is narrower than its rims: widen it or make `rim` smaller"
                return [pctx.error(message, "radii")]
        kinds = node.symmetry if isinstance(node.symmetry, list) else [node.symmetry] * len(r)
        for i, order in enumerate(node.orders):
            copies = order * (2 if kinds[i] == "dihedral" else 1)
            out = pctx.vertices(3 * copies, "orders", i)  # a fill has three vertices at least
            if out:
                return out
        return []


_register()
