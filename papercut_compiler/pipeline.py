"""compile_scene(): source -> schema -> resolve -> evaluate -> plan -> emit. One line a stage."""

from __future__ import annotations

import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .context import EvalContext, Limits, Sheet
from .errors import DesignError, Diagnostic, Position, SceneError
from .manufacture.settings import effective_material


@dataclass(frozen=True)
class LoadedScene:
    path: Path  # the scene file
    display: str  # how errors name it (as the user gave it)
    scene: Any  # the Scene model
    positions: Any  # source.PositionMap


@dataclass
class Build:
    """What a compiled scene produced: the checked design, its plan, and the files' bytes."""

    loaded: LoadedScene
    region: Any
    plan: Any
    values: dict
    files: dict[str, bytes] = field(default_factory=dict)
    inputs: dict[str, str] = field(default_factory=dict)
    warnings: list = field(default_factory=list)


def _read_scene(path: str | os.PathLike, limits: Limits, text: str | None = None):
    """(file, display name, plain data, positions) of a scene file, or of `text` as if it were
    that file; SceneError if it cannot be read, is over `limits.max_scene_bytes` (looked at
    before a byte is read, and the read is bounded too: a pipe or a device has no size to look
    at), or is not YAML."""
    from .source import read_yaml

    display = os.fspath(path)
    p = Path(path)

    def refuse(message: str, line: int = 1, col: int = 1) -> SceneError:
        return SceneError([Diagnostic(Position(display, line, col), message)])

    limit = limits.max_scene_bytes
    if text is not None:  # an editor's buffer
        if len(text) > limit or len(text.encode("utf-8", "surrogatepass")) > limit:
            raise refuse(f"the scene is over the limit of {limit} bytes; refusing to read it")
    else:
        text = _scene_text(p, limit, refuse)
    data, positions = read_yaml(text, display, limits.max_yaml_nodes, limits.max_yaml_depth)
    return p, display, data, positions


def _scene_text(p: Path, limit: int, refuse) -> str:
    """The text of scene file `p`, at most `limit` bytes of UTF-8; `refuse(message, line,
    col)` makes the SceneError otherwise."""
    try:
        size = p.stat().st_size
        if size > limit:
            raise refuse(f"the scene file is {size} bytes, over the limit of {limit}; refusing to read it")
        with p.open("rb") as fh:
            raw = fh.read(limit + 1)
    except OSError as exc:
        raise refuse(f"cannot read the scene: {exc.strerror or exc}") from None
    if len(raw) > limit:
        raise refuse(f"the scene file is over the limit of {limit} bytes; refusing to read it")
    try:
        return raw.decode("utf-8")
    except UnicodeDecodeError as exc:
        import re

        lines = re.split(r"\r\n|\r|\n", raw[: exc.start].decode("utf-8", "replace"))
        raise refuse(
            f"the scene is not UTF-8 text: byte 0x{raw[exc.start]:02x} ({exc.reason})",
            len(lines),
            len(lines[-1]) + 1,
        ) from None


def load_scene(path: str | os.PathLike, limits: Limits | None = None) -> LoadedScene:
    """Read and validate a scene file: SceneError with every problem, positioned."""
    from .validate import validate_scene

    p, display, data, positions = _read_scene(path, limits or Limits())
    return LoadedScene(p, display, validate_scene(data, positions), positions)


def check_scene(
    path: str | os.PathLike, limits: Limits | None = None, allow_dirs=(), text: str | None = None
):
    """Everything short of evaluation: YAML, schema, references, cycles, the files the nodes
    name (each there, a file, inside the scene's folder or `allow_dirs`), and every node's
    pre-check (precheck.py: what can be found wrong without geometry, and the work each node
    would do against the limits). Fast, for editors; `compile_scene` starts with it, so a
    build refuses the same scenes before any work. SceneError lists every problem found: a
    scene that failed its schema still gets the file checks and the pre-checks of its nodes.
    With `text`, that text is checked as if it were the file at `path` (an editor's unsaved
    buffer: its files resolve beside `path`)."""
    from .precheck import run_prechecks
    from .resolve import resolve
    from .validate import file_problems, scene_files, validate_scene

    limits = limits or Limits()
    p, display, data, positions = _read_scene(path, limits, text)

    def files(named):
        dirs = tuple(Path(d) for d in allow_dirs)
        return file_problems(named, positions, p.parent, dirs, limits.max_file_bytes)

    def prechecks(scene=None, nodes=None):
        return run_prechecks(data, positions, p, limits, allow_dirs, scene, nodes, text)

    try:
        scene = validate_scene(data, positions)
    except SceneError as exc:
        raise SceneError([*exc.diagnostics, *files(scene_files(data)), *prechecks()]) from None
    problems = files(scene_files(data))
    from .layers.views import shape_problems

    problems.extend(shape_problems(scene, positions))
    if scene.design is None and not scene.layers:
        raise SceneError([*problems, *prechecks(scene)])
    try:
        graph = resolve(scene, positions, limits.max_depth, limits.max_nodes)
    except SceneError as exc:
        raise SceneError([*exc.diagnostics, *problems, *prechecks(scene)]) from None
    problems.extend(prechecks(scene, graph.nodes))
    if any(node.kind == "depth" for node in graph.nodes.values()):
        from .layers.depth import depth_problems

        problems.extend(depth_problems(scene, graph, positions))
    if problems:
        raise SceneError(problems)
    return LoadedScene(p, display, scene, positions), graph


def _check_on_sheet(region, scene, positions) -> None:
    s = scene.sheet
    x0, y0, x1, y1 = region.polygon.bounds
    over = max(s.margin - x0, s.margin - y0, x1 - (s.width - s.margin), y1 - (s.height - s.margin))
    if over > 1e-6:
        raise DesignError(
            [
                Diagnostic(
                    positions.lookup(("design",)),
                    f"the design reaches {over:.2f} mm beyond the sheet's margin "
                    f"(design x {x0:.1f}..{x1:.1f}, y {y0:.1f}..{y1:.1f} mm; usable "
                    f"{s.margin:g}..{s.width - s.margin:g} x {s.margin:g}..{s.height - s.margin:g} mm)",
                )
            ]
        )


def evaluate_scene(
    loaded: LoadedScene,
    graph,
    allow_dirs=(),
    limits: Limits | None = None,
    cache=None,
    everything=False,
    keys: dict | None = None,
    notes: list | None = None,
):
    """The checked root Region, the nodes' values (with a cache, only those it had to evaluate,
    unless `everything`), and the inputs read. `keys` are the nodes' cache keys, when the
    caller has them already. `notes`, a list, gets the nodes' notes: (node, text, data).
    For a layered scene every layer is evaluated (each with its own keys) and the root is the
    front layer's; errors name their layers."""
    if graph.roots:
        from .layers.build import evaluate_layers

        return evaluate_layers(loaded, graph, allow_dirs, limits, cache, everything, notes)
    from .evaluate import evaluate
    from .keys import node_keys
    from .regions import NotOnePiece, Pattern, Region, as_region

    scene = loaded.scene
    ctx = EvalContext(
        sheet=Sheet(scene.sheet.width, scene.sheet.height, scene.sheet.margin),
        tolerance=scene.tolerance,
        base_dir=loaded.path.parent,
        positions=loaded.positions,
        allowed_dirs=tuple(Path(d) for d in allow_dirs),
        limits=limits or Limits(),
        material=effective_material(scene),
    )
    if cache is not None and keys is None:
        keys = node_keys(graph, scene, limits)
    values = evaluate(graph, ctx, cache, keys, everything)
    if hasattr(cache, "share"):  # a remote cache gets the entries a warm build did not look up
        cache.share(keys.values())
    if notes is not None:
        notes.extend(ctx.notes)
    root = values[graph.root]
    if not isinstance(root, Region):
        try:
            if isinstance(root, Pattern):
                from .operators import paper_of

                root = as_region(paper_of(root, ctx), ctx.tolerance)
            else:
                as_region(root.geometry, ctx.tolerance)
        except NotOnePiece as exc:
            raise DesignError(
                [
                    Diagnostic(
                        loaded.positions.lookup(("design",)),
                        f"the design is not one piece: {exc}",
                        pieces=exc.polygons,
                    )
                ]
            ) from None
    _check_on_sheet(root, scene, loaded.positions)
    return root, values, ctx.inputs


def check_manufacturable(
    loaded: LoadedScene, root, values, all_values=None, markup=None, warn=(), bridges=()
):
    """The manufacturability stage: repair if the scene asks, then every rule; DesignError on
    errors, each at the node that made that part. Returns (region, diagnostics, report
    section): the diagnostics are a note for each change repair made, then the warnings.

    `all_values()` gives every node's value when `values` lacks some (a cached build), so that
    a violation (or a repair) can still be traced to the node that made it. `markup`, a file
    path, gets a PDF page of the design with every violation marked in red (written even when
    it fails: that is when it is wanted), with the `bridges` (report entries) drawn in blue."""
    region, diagnostics, made, _ = _manufacturable(
        loaded, root, values, all_values, markup, warn, bridges
    )
    return region, diagnostics, made


def _manufacturable(loaded, root, values, all_values, markup, warn, bridges=(), title=None):
    """check_manufacturable, and the Manufacturability it found. `markup` may also be a
    function, given the markup page's bytes (a layered scene's markup joins its layers' pages);
    `title` is the page's (default: the scene's name)."""
    m, diagnostics = _measured(loaded, root, values, all_values, warn)
    if markup is not None:
        from .manufacture.markup import markup_pdf

        scene = loaded.scene
        sheet = Sheet(scene.sheet.width, scene.sheet.height, scene.sheet.margin)
        page = markup_pdf(m.region, m.violations, sheet, title or scene.name, bridges)
        if callable(markup):
            markup(page)
        else:
            target = Path(markup)
            write_outputs(target.parent, {target.name: page})
    if m.has_errors:
        raise DesignError(diagnostics)
    _check_on_sheet(m.region, loaded.scene, loaded.positions)  # repair may grow the outline
    return m.region, diagnostics, m.to_json(), m


def _measured(loaded, root, values, all_values, warn):
    """The manufacturability stage on `root`, each finding named by its node, and its
    diagnostics (repair's notes, then the violations)."""
    from .manufacture.stage import manufacturability

    scene = loaded.scene
    sheet = Sheet(scene.sheet.width, scene.sheet.height, scene.sheet.margin)
    material = effective_material(scene, warn)
    m = manufacturability(root, material, sheet, values, loaded.positions, scene.tolerance)
    if (m.violations or m.changes) and all_values is not None:
        m = m.attributed(all_values(), loaded.positions)
    return m, m.diagnostics(loaded.positions.lookup(("design",)))


def _checked_design(loaded, keys, root_key, region, values, all_values, cache, warn, reads):
    """check_manufacturable, through the cache: a design is not measured (nor repaired) again
    until it, its material, the files it was made from (`reads`: path from the scene's folder
    -> sha256; the design's key does not hold them) or the versions change. What the check
    found (repair's changes, violations, warnings) is kept with the node that made each part,
    positioned afresh at that node on every use (edits move source positions). Which node
    that is depends on the nodes' data paths too (provenance.attribute breaks ties by path),
    which the design's key does not hold: when any node's path or key differs from the
    build that measured it (a node renamed, added or removed), the findings are attributed
    again, as a cold check does, without being measured again."""
    if cache is None:
        return check_manufacturable(loaded, region, values, None, None, warn)
    from .keys import digest
    from .manufacture.stage import Manufacturability

    scene = loaded.scene
    key = digest(
        {
            "stage": "manufacturability",
            "format": 4,  # the extra holds the changes and violations, and the nodes' paths
            "design": root_key,
            "material": effective_material(scene, warn).model_dump(mode="json"),
        }
    )
    fallback = loaded.positions.lookup(("design",))
    hit = cache.get(key, loaded.path.parent)
    extra = hit[2] if hit is not None else None
    paths = digest(sorted([repr(loc), k] for loc, k in keys.items()))
    if isinstance(extra, dict) and {"repairs", "violations", "paths"} <= set(extra):
        same = extra["paths"] == paths
        m = Manufacturability(
            hit[0],
            [_cached_violation(v, same, loaded.positions) for v in extra["violations"]],
            [_cached_change(c, same, loaded.positions) for c in extra["repairs"]],
        )
        if not same and (m.violations or m.changes):
            m = m.attributed(all_values() if all_values is not None else values, loaded.positions)
        diagnostics = m.diagnostics(fallback)
    else:
        m, diagnostics = _measured(loaded, region, values, all_values, warn)
        found = {
            "repairs": [_change_entry(c) for c in m.changes],
            "violations": [_violation_entry(v) for v in m.violations],
            "paths": paths,
        }
        cache.put(key, m.region, sorted(dict(reads).items()), found)
    if m.has_errors:
        raise DesignError(diagnostics)
    _check_on_sheet(m.region, scene, loaded.positions)  # a repair may have grown the outline
    return m.region, diagnostics, m.to_json()


def _change_entry(c) -> dict:
    """A change repair made, for the cache: its fields and its node's data path."""
    return {
        "text": c.text,
        "at": list(c.location),
        "width": c.width,
        "limit": c.limit,
        "node": None if c.node is None else list(c.node),
    }


def _violation_entry(v) -> dict:
    """A violation, for the cache: every field of its report but the position."""
    return {
        "rule": v.rule,
        "width": v.width,
        "limit": v.limit,
        "at": list(v.location),
        "bbox": list(v.bbox),
        "severity": v.severity,
        "message": v.message,
        "kind": v.kind,
        "node": None if v.node is None else list(v.node),
    }


def _cached_node(entry: dict, same: bool, positions):
    """The node that made a cached finding's part, and its position: the one the measuring
    build named when every node has the same path and key (`same`), else none yet."""
    node = None if entry["node"] is None or not same else tuple(entry["node"])
    return node, None if node is None else positions.lookup(node)


def _cached_change(entry: dict, same: bool, positions):
    """A cached repair, at the node that made its part (see _cached_node)."""
    from .manufacture.repair import Change

    node, position = _cached_node(entry, same, positions)
    return Change(
        entry["text"], tuple(entry["at"]), entry["width"], entry["limit"], node, position
    )


def _cached_violation(entry: dict, same: bool, positions):
    """A cached violation, at the node that made its part (see _cached_node)."""
    from .manufacture.violation import Violation

    node, position = _cached_node(entry, same, positions)
    return Violation(
        entry["rule"],
        entry["width"],
        entry["limit"],
        tuple(entry["at"]),
        tuple(entry["bbox"]),
        entry["severity"],
        entry["message"],
        entry["kind"],
        node,
        position,
    )


@dataclass
class CheckedDesign:
    """A design evaluated and checked for manufacture: the region to cut (repaired if the
    scene asks), the nodes' values that were evaluated, the files read, the notes and warnings
    of the check, its report section, and the nodes' cache keys (None without a cache)."""

    region: Any
    values: dict
    inputs: dict
    diagnostics: list
    report: dict
    keys: dict | None
    bridges: list = field(default_factory=list)  # the bridges nodes placed, for the report


def check_design(
    loaded: LoadedScene,
    graph,
    allow_dirs=(),
    limits: Limits | None = None,
    cache=None,
    warn: tuple[str, ...] = (),
) -> CheckedDesign:
    """Evaluate the design and check it can be cut (`check --design`, a build, an editor),
    through the node cache when one is given. DesignError if it falls apart or fails a rule.
    For a layered scene, every layer is checked (layers/build.py) and the result is the front
    layer's region with every layer's diagnostics."""
    if graph.roots:
        from .layers.build import check_layers

        return check_layers(loaded, graph, allow_dirs, limits, cache, warn).design()
    keys = None
    if cache is not None:
        from .keys import node_keys

        keys = node_keys(graph, loaded.scene, limits)
    notes: list = []
    region, values, inputs = evaluate_scene(
        loaded, graph, allow_dirs, limits, cache, keys=keys, notes=notes
    )

    def all_values():
        _, every, _ = evaluate_scene(
            loaded, graph, allow_dirs, limits, cache, everything=True, keys=keys
        )
        return every

    root_key = keys[graph.root] if keys else None
    region, diagnostics, made = _checked_design(
        loaded, keys, root_key, region, values, all_values, cache, warn, inputs
    )
    said = [Diagnostic(loaded.positions.lookup(loc), text, "note") for loc, text, _ in notes]
    bridges = [
        {"node": ".".join(map(str, loc)), **data} for loc, _, data in notes if isinstance(data, dict)
    ]
    return CheckedDesign(region, values, inputs, said + diagnostics, made, keys, bridges)


def compile_scene(
    path: str | os.PathLike,
    allow_dirs=(),
    limits: Limits | None = None,
    formats=None,
    cache=None,
    warn: tuple[str, ...] = (),
) -> Build:
    """Compile one scene to the bytes of its outputs (nothing is written here)."""
    from .emit import Job
    from .emit.report import report, sha256

    loaded, graph = check_scene(path, limits, allow_dirs)
    scene = loaded.scene
    if graph.roots:  # a shadow box: every layer a design of its own
        from .layers.build import compile_layered

        return compile_layered(loaded, graph, allow_dirs, limits, formats, cache, warn)
    checked = check_design(loaded, graph, allow_dirs, limits, cache, warn)
    region, values, inputs = checked.region, checked.values, checked.inputs
    warnings, made = checked.diagnostics, checked.report
    sheet = (scene.sheet.width, scene.sheet.height)
    stem = loaded.path.stem
    files, jobs = emit_design(loaded, region, stem, formats or scene.outputs)
    plans = [j.plan for j in jobs]
    plan = plans[0]
    inputs = {loaded.path.name: sha256(loaded.path.read_bytes()), **inputs}
    extra = {"plan": dict(sorted(plan.notes.items())), "manufacturability": made}
    if checked.bridges:
        extra["bridges"] = checked.bridges
    if len(plans) > 1:
        extra["sheets"] = [dict(sorted(p.notes.items())) for p in plans]
    job = Job(scene.name, region, plan, sheet, scene.machine)
    files[stem + ".json"] = report(job, inputs, files, extra)
    return Build(loaded, region, plan, values, files, inputs, warnings)


def emit_design(loaded: LoadedScene, region, stem: str, formats) -> tuple[dict[str, bytes], list]:
    """The bytes of each format in `formats` that a cut job is written as, named `stem` +
    suffix, and the emit.Job of each sheet (its cut plan, on overlapping sheets when the
    machine splits it, and its fitted curves); SceneError at `machine:` when the sheet does
    not fit the cutter."""
    from .emit import Job, curve_tolerance
    from .plan import CutAreaError, plan_cuts
    from .registry import EMITTERS

    scene = loaded.scene
    sheet = (scene.sheet.width, scene.sheet.height)
    try:
        if scene.machine.split:  # a design larger than the cut area, on overlapping sheets
            from .devices.sheets import plan_sheets

            plans = plan_sheets(region, sheet, scene.machine)
        else:
            plans = [plan_cuts(region, sheet, scene.machine)]
    except CutAreaError as exc:
        raise SceneError([Diagnostic(loaded.positions.lookup(("machine",)), str(exc))]) from None
    files: dict[str, bytes] = {}
    jobs = []
    for plan in plans:
        job = Job(
            scene.name,
            region,
            plan,
            plan.sheet,
            scene.machine,
            curve_tolerance=curve_tolerance(scene.tolerance),
        )
        name = stem if len(plans) == 1 else f"{stem}-sheet{plan.sheet_index + 1}"
        for fmt in formats:
            if fmt in EMITTERS:
                module, suffix = EMITTERS[fmt]
                files[name + suffix] = _emitter(module)(job)
        jobs.append(job)
    return files, jobs


def _emitter(module: str):
    import importlib

    return importlib.import_module(module).emit


def write_outputs(out_dir: str | os.PathLike, files: dict[str, bytes]) -> list[Path]:
    """Write every file atomically: all to temporaries first, then renamed into place. Each
    temporary is created anew (O_EXCL: a symlink planted at its name is never followed) and
    the rename replaces whatever is at the final name, a symlink included, without writing
    through it. Temporaries that a killed build left behind are removed once they are an hour
    old (a younger one may be another build's, about to be renamed)."""
    import glob
    import tempfile
    import time

    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    temps: list[tuple[Path, Path]] = []
    try:
        for name, data in sorted(files.items()):
            fd, tmp = tempfile.mkstemp(prefix=f".{name}.", suffix=".tmp", dir=out)
            temps.append((Path(tmp), out / name))
            with os.fdopen(fd, "wb") as fh:
                os.fchmod(fh.fileno(), 0o644)
                fh.write(data)
                fh.flush()
                os.fsync(fh.fileno())
        for tmp, final in temps:
            os.replace(tmp, final)
    finally:
        for tmp, _ in temps:
            if tmp.exists():
                tmp.unlink()
    old = time.time() - 3600
    for name in files:
        for left in out.glob(f".{glob.escape(name)}.*.tmp"):
            try:
                if left.lstat().st_mtime < old:
                    left.unlink()
            except OSError:
                pass
    return [final for _, final in temps]
