"""One build of a scene for the preview: everything the page shows, whatever the outcome.

A build for files stops at the first stage that fails; the preview goes on as far as it can so
that there is something to look at: the pieces of a design that falls apart, the design with
its violations when it cannot be cut, the design with its cut plan when it is fine. Scene
errors (exit 2) leave no drawing of their own: the page keeps the last good one.
"""

from __future__ import annotations

import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from ..context import Sheet
from ..errors import DesignError, Diagnostic, PapercutError, Position, SceneError

OK, INVALID, ERROR, BUG = "ok", "invalid", "error", "bug"
"""The outcomes, as the CLI's exit codes 0, 1, 2, 3 mean them."""


@dataclass
class Snapshot:
    """What one build of the scene found. `region` is the design to draw (valid, or failing
    manufacturability), `pieces` the polygons of a design that falls apart; `plan` the cuts
    of `region` when it could be planned."""

    scene: Path
    status: str
    sheet: Sheet | None = None
    name: str = ""
    region: Any = None
    plan: Any = None
    pieces: tuple = ()
    violations: list = field(default_factory=list)
    diagnostics: list[Diagnostic] = field(default_factory=list)
    inputs: tuple[Path, ...] = ()
    seconds: float = 0.0
    layers: tuple = ()  # a layered scene's (label, colour, Region) per layer, front to back
    lightbox: bytes | None = None  # and the PNG of its stack lit from behind and from the front

    @property
    def drawable(self) -> bool:
        """True when this build has a picture of its own (else the last good one is shown)."""
        return self.region is not None or bool(self.pieces)


def build_snapshot(scene: Path, display: str, cache=None, allow_dirs=(), warn=()) -> Snapshot:
    """Build `scene` (named `display` in messages) as far as it goes, through `cache`."""
    start = time.perf_counter()
    snap = Snapshot(scene, OK)
    try:
        _build(snap, display, cache, tuple(allow_dirs), tuple(warn))
    except SceneError as exc:
        snap.status = ERROR
        snap.diagnostics = list(exc.diagnostics)
    except DesignError as exc:
        snap.status = INVALID
        snap.diagnostics = list(exc.diagnostics)
        snap.pieces = next((d.pieces for d in exc.diagnostics if d.pieces), ())
    except PapercutError as exc:  # pragma: no cover - every user error is one of the two
        snap.status = ERROR
        snap.diagnostics = list(exc.diagnostics)
    snap.seconds = time.perf_counter() - start
    return snap


def _build(snap: Snapshot, display: str, cache, allow_dirs, warn) -> None:
    from ..keys import node_keys
    from ..pipeline import _checked_design, check_scene, evaluate_scene

    loaded, graph = check_scene(display, None, allow_dirs)
    scene = loaded.scene
    snap.name = scene.name
    snap.sheet = Sheet(scene.sheet.width, scene.sheet.height, scene.sheet.margin)
    if cache is not None:
        cache.computed.clear()  # the preview builds for hours; only this build's are of use
    if getattr(scene, "layers", None):
        return _build_layered(snap, loaded, graph, cache, allow_dirs, warn)
    keys = node_keys(graph, scene) if cache is not None else None
    root, values, inputs = evaluate_scene(loaded, graph, allow_dirs, None, cache, keys=keys)
    snap.inputs = _input_files(inputs, loaded.path.parent, allow_dirs)

    def all_values():
        return evaluate_scene(loaded, graph, allow_dirs, None, cache, everything=True, keys=keys)[1]

    root_key = keys[graph.root] if keys else None
    try:
        region, notes, _ = _checked_design(
            loaded, keys, root_key, root, values, all_values, cache, warn, inputs
        )
    except DesignError as exc:
        snap.region, snap.violations = _violations(loaded, root, all_values, warn)
        try:  # the figures of what would be cut
            snap.plan = _plan(snap.region, scene, loaded.positions)
        except SceneError:
            pass
        raise DesignError(exc.diagnostics) from None
    snap.region = region
    snap.diagnostics = list(notes)
    if any(d.severity == "warning" for d in notes):  # warnings are circled too
        _, snap.violations = _violations(loaded, root, all_values, warn)
    snap.plan = _plan(region, scene, loaded.positions)


LIGHTBOX_DPI = 50.0
"""The live light box's resolution at most (the scene's `preview_dpi` is for the files)."""


def _build_layered(snap: Snapshot, loaded, graph, cache, allow_dirs, warn) -> None:
    """A layered scene: every layer checked (an error names its layer; a layer that falls
    apart shows its pieces), then each layer's paper and the light box of the whole stack."""
    from ..layers.build import check_layers, stack_of
    from ..layers.lightbox import render_lightbox

    scene = loaded.scene
    result = check_layers(loaded, graph, allow_dirs, None, cache, warn)
    design = result.design()
    snap.inputs = _input_files(design.inputs, loaded.path.parent, allow_dirs)
    snap.region = result.regions[0]
    snap.diagnostics = list(result.diagnostics)
    snap.layers = tuple(
        (view.label, view.color, region) for view, region in zip(result.views, result.regions, strict=True)
    )
    snap.lightbox = render_lightbox(stack_of(loaded, result), min(scene.stack.preview_dpi, LIGHTBOX_DPI))
    snap.plan = _plan(result.regions[0], scene, loaded.positions)


def _violations(loaded, root, all_values, warn):
    """(region, violations) of the manufacturability stage, each violation at its node. The
    cached stage keeps no violation's geometry, so a design with any is measured again here,
    for the places to circle."""
    from ..manufacture.stage import manufacturability
    from ..pipeline import effective_material

    s = loaded.scene.sheet
    sheet = Sheet(s.width, s.height, s.margin)
    m = manufacturability(root, effective_material(loaded.scene, warn), sheet)
    if m.violations:
        m = m.attributed(all_values(), loaded.positions)
    return m.region, list(m.violations)


def _plan(region, scene, positions):
    """The cut plan of the design on its sheet; a design over the cutter's area is a scene
    error at `machine`, as in a build. A design split onto several sheets is planned whole."""
    from ..plan import CutAreaError, plan_cuts, plan_paths, rings_of

    sheet = (scene.sheet.width, scene.sheet.height)
    if scene.machine.split:
        return plan_paths(rings_of(region), sheet, scene.machine.settings())
    try:
        return plan_cuts(region, sheet, scene.machine)
    except CutAreaError as exc:
        raise SceneError([Diagnostic(positions.lookup(("machine",)), str(exc))]) from None


def _input_files(inputs: dict, base: Path, allow_dirs) -> tuple[Path, ...]:
    """The files a build read, from the names it recorded: relative to the scene's folder,
    or (outside it) a file name found in one of `allow_dirs`."""
    found = []
    for name in sorted(inputs):
        candidates = [base / name, *(Path(d) / name for d in allow_dirs)]
        found.append(next((c for c in candidates if c.exists()), candidates[0]))
    return tuple(found)


def internal_error(scene: Path, display: str, exc: BaseException) -> Snapshot:
    """A snapshot for a bug in the compiler: said plainly, at the scene's first line."""
    message = f"internal error ({type(exc).__name__}: {exc}); this is a bug in papercut_compiler"
    return Snapshot(scene, BUG, diagnostics=[Diagnostic(Position(display, 1, 1), message)])


def summary(snap: Snapshot, display: str) -> str:
    """One line for the terminal after each build."""
    took = f"({snap.seconds:.2f} s)"
    if snap.status == OK and snap.layers:
        return f"{display}: ok, {len(snap.layers)} layers {took}"
    if snap.status == OK:
        holes = len(snap.region.polygon.interiors) if snap.region is not None else 0
        return f"{display}: ok, {holes} holes {took}"
    if snap.pieces:
        n = sum(len(getattr(g, "geoms", [g])) for g in snap.pieces)
        return f"{display}: invalid: falls apart into {n} pieces {took}"
    words = {INVALID: "invalid design", ERROR: "scene errors", BUG: "internal error"}
    return f"{display}: {words.get(snap.status, snap.status)} {took}"
