"""A layered scene from checked layers to the bytes of its outputs.

Every layer is checked as a design is (pipeline.check_design on its own view: one piece, on
the sheet, manufacturable with its own material), and all layers' errors are reported at once,
each naming its layer. Then the stack's own steps: the registration holes cut in every layer,
the spacer frames, the stack's warnings, and the outputs: each layer's cut files
(`NAME.layer1.pdf`, ...), the spacers' (`NAME.spacer1.pdf`, ..., one per card thickness, cut
as many times as there are gaps that thick), one PDF with a page per file (`NAME.pdf`), the
previews of the whole stack and the report (`NAME.json`).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ..errors import DesignError, Diagnostic, SceneError
from .views import LayerErrors, LayerView, layer_views

SPACER_COLOR = "#c9bfae"
"""Spacer card in the previews: a grey board, so spacers read apart from the layers."""


@dataclass
class CheckedLayers:
    """Every layer checked and registered: the views, their checked designs, the regions to
    cut (with the registration holes), the spacer frames, and the stack's diagnostics."""

    views: list[LayerView]
    checked: list[Any]  # pipeline.CheckedDesign per layer
    regions: list[Any]  # regions.Region per layer, registration holes cut
    spacers: list[tuple[int, float, Any]] = field(default_factory=list)  # (layer in front, gap, Region) per gap
    registration: Any = None
    diagnostics: list[Diagnostic] = field(default_factory=list)

    def design(self):
        """The whole check as one CheckedDesign (the front layer's region; every layer's
        diagnostics): what `check --design` and the editor read."""
        from ..pipeline import CheckedDesign

        front = self.checked[0]
        values: dict = {}
        inputs: dict = {}
        for c in self.checked:
            values.update(c.values)
            inputs.update(c.inputs)
        return CheckedDesign(
            self.regions[0],
            values,
            dict(sorted(inputs.items())),
            self.diagnostics,
            front.report,
            front.keys,
            [b for c in self.checked for b in c.bridges],
        )


def check_layers(loaded, graph, allow_dirs=(), limits=None, cache=None, warn=()) -> CheckedLayers:
    """Check every layer, then the stack: SceneError or DesignError with every layer's errors."""
    from ..pipeline import check_design

    views = layer_views(loaded, graph, allow_dirs, limits)
    errors = LayerErrors()
    checked = [
        errors.run(v, lambda v=v: check_design(v.loaded, v.graph, allow_dirs, limits, cache, warn))
        for v in views
    ]
    errors.raise_if_any()
    diagnostics = [v.said(d) for v, c in zip(views, checked, strict=True) for d in c.diagnostics]
    result = CheckedLayers(views, checked, [c.region for c in checked], diagnostics=diagnostics)
    _register(loaded, result)
    _spacers(loaded, result)
    _stack_warnings(loaded, result)
    return result


def evaluate_layers(loaded, graph, allow_dirs=(), limits=None, cache=None, everything=False, notes=None):
    """pipeline.evaluate_scene for a layered scene: every layer evaluated (one piece, on the
    sheet), all their errors at once, each naming its layer; (the front layer's region, every
    layer's values, the files read)."""
    from ..pipeline import evaluate_scene

    regions, values, inputs = [], {}, {}
    errors = LayerErrors()
    for view in layer_views(loaded, graph, allow_dirs, limits):
        got = errors.run(
            view,
            lambda v=view: evaluate_scene(
                v.loaded, v.graph, allow_dirs, limits, cache, everything, None, notes
            ),
        )
        if got is not None:
            region, own, read = got
            regions.append(region)
            values.update(own)
            inputs.update(read)
    errors.raise_if_any()
    return regions[0], values, dict(sorted(inputs.items()))


def _sheet(scene) -> tuple[float, float, float]:
    return (scene.sheet.width, scene.sheet.height, scene.sheet.margin)


def _materials(result: CheckedLayers) -> list:
    from ..manufacture.settings import effective_material

    return [effective_material(v.loaded.scene) for v in result.views]


def _register(loaded, result: CheckedLayers) -> None:
    """Cut the same registration holes in every layer; SceneError at `stack.registration`
    when they cannot be kept clear of some layer's cuts."""
    from ..regions import NotOnePiece, as_region, cut_holes
    from .registration import NoRoom, place

    scene = loaded.scene
    stack = scene.stack
    if stack.registration == "none":
        return
    materials = _materials(result)
    where = loaded.positions.lookup(("stack", "registration"))
    small = [m for m in materials if stack.registration_size < m.min_hole]
    if small:
        raise SceneError(
            [
                Diagnostic(
                    loaded.positions.lookup(("stack", "registration_size")),
                    f"registration_size {stack.registration_size:g} mm is under min_hole "
                    f"{max(m.min_hole for m in small):g} mm: the blade cannot cut it",
                )
            ]
        )
    clear = [max(m.min_web, m.min_bridge) for m in materials]
    width = max(max(m.min_hole for m in materials), stack.registration_size / 4)
    papers = [r.polygon for r in result.regions]
    try:
        reg = place(
            stack.registration,
            stack.registration_size,
            width,
            _sheet(scene),
            papers,
            clear,
            scene.tolerance,
        )
    except NoRoom as exc:
        written = ("stack", "registration") in loaded.positions.values  # else at the layer
        problems = []
        for k, c, centers in exc.args[0]:
            at = ", ".join(f"({x:.1f}, {y:.1f})" for x, y in centers)
            problems.append(
                Diagnostic(
                    where if written else loaded.positions.lookup(("layers", k, "design")),
                    f"{result.views[k].label}: no room for the registration {stack.registration} "
                    f"near the corners of the sheet's usable area: this layer has no paper "
                    f"{c:g} mm clear of its cuts around {at} mm (give every layer paper at the "
                    "corners, a frame, or set registration: none)",
                )
            )
        raise SceneError(problems) from None
    regions = []
    for view, region in zip(result.views, result.regions, strict=True):
        try:
            regions.append(as_region(cut_holes(region.polygon, reg.shape), scene.tolerance))
        except NotOnePiece as exc:  # cannot happen for holes clear of every cut; said if it does
            raise DesignError([view.said(Diagnostic(where, f"the registration holes cut it apart: {exc}"))]) from None
    result.regions = regions
    result.registration = reg


def _spacers(loaded, result: CheckedLayers) -> None:
    from ..regions import NotOnePiece, as_region
    from .spacers import NoWindow, spacer_paper

    scene = loaded.scene
    if not scene.stack.spacers:
        return
    where = loaded.positions.lookup(("stack", "spacers"))
    holes = result.registration.shape if result.registration is not None else None
    try:
        paper = spacer_paper(_sheet(scene), result.checked[0].region.polygon, holes)
        region = as_region(paper, scene.tolerance)
    except NoWindow as exc:
        raise SceneError([Diagnostic(where, f"spacers: {exc}")]) from None
    except NotOnePiece as exc:
        raise DesignError(
            [Diagnostic(where, f"spacers: the frame around the front layer's window is not one piece: {exc}")]
        ) from None
    result.spacers = [(v.index, v.gap, region) for v in result.views[:-1] if v.gap > 0]


def _stack_warnings(loaded, result: CheckedLayers) -> None:
    from .checks import stack_findings

    materials = _materials(result)
    found = stack_findings(
        [r.polygon for r in result.regions], [m.min_hole for m in materials], loaded.scene.tolerance
    )
    for k, message in found:
        view = result.views[k]
        result.diagnostics.append(
            view.said(Diagnostic(view.loaded.positions.lookup(("design",)), message, "warning"))
        )


def stack_of(loaded, result: CheckedLayers):
    """The Stack the previews draw: the layers front to back at their depth, and the spacers
    (when the scene asks for them) in the gaps."""
    from .spacers import cut_groups
    from .stack import Stack, StackLayer

    scene = loaded.scene
    t = scene.stack.paper_thickness
    file_of = {i: k for k, (_, _, fronts) in enumerate(cut_groups(result.spacers), 1) for i in fronts}
    behind = {i: (gap, spacer) for i, gap, spacer in result.spacers}
    out = []
    z = 0.0
    for view, region in zip(result.views, result.regions, strict=True):
        out.append(StackLayer(view.name or view.stem, region.polygon, view.color, z, t, view.opacity))
        z += t
        if view.index in behind:  # named after its file, NAME.spacerK.*, and its place
            gap, spacer = behind[view.index]
            name = f"spacer{file_of[view.index]} (layers {view.index + 1}-{view.index + 2})"
            out.append(StackLayer(name, spacer.polygon, SPACER_COLOR, z, gap, 1.0))
        z += view.gap
    return Stack(tuple(out), scene.sheet.width, scene.sheet.height, scene.stack.light)


def depths(result: CheckedLayers, thickness: float) -> list[float]:
    """Each layer's z (mm from the front face)."""
    out, z = [], 0.0
    for view in result.views:
        out.append(round(z, 6))
        z += thickness + view.gap
    return out


def compile_layered(loaded, graph, allow_dirs=(), limits=None, formats=None, cache=None, warn=()):
    """pipeline.compile_scene for a layered scene: a Build whose region is the front layer's."""
    from ..emit import Job, curve_tolerance
    from ..emit.report import report, sha256
    from ..pipeline import Build, emit_design
    from .model import STACK_SUFFIXES
    from .pdf import combined_pdf
    from .spacers import cut_groups

    result = check_layers(loaded, graph, allow_dirs, limits, cache, warn)
    scene = loaded.scene
    formats = list(formats or scene.outputs)
    stem = loaded.path.stem
    sheet = (scene.sheet.width, scene.sheet.height)
    files: dict[str, bytes] = {}
    pages: list[tuple[str, str, Any]] = []
    entries: list[dict] = []
    z = depths(result, scene.stack.paper_thickness)
    for view, checked, region in zip(result.views, result.checked, result.regions, strict=True):
        own, jobs = emit_design(view.loaded, region, f"{stem}.{view.stem}", formats)
        files.update(own)
        plan = jobs[0].plan
        pages.append((view.label, view.color, jobs[0]))  # its curves as its own PDF fitted them
        poly = region.polygon
        entry = {
            "layer": view.index + 1,
            "name": view.name,
            "color": view.color,
            "z_mm": z[view.index],
            "gap_mm": round(view.gap, 6),
            "holes": len(poly.interiors),
            "paper_area_mm2": round(poly.area, 3),
            "outline_length_mm": round(plan.cut_length, 3),
            "cuts": len(plan.cuts),
            "bounds_mm": [round(v, 3) for v in poly.bounds],
            "outputs": sorted(own),
            "plan": dict(sorted(plan.notes.items())),
            "manufacturability": checked.report,
        }
        if checked.bridges:
            entry["bridges"] = checked.bridges
        entries.append(entry)
    spacer_entries = []
    for k, (gap, region, fronts) in enumerate(cut_groups(result.spacers), 1):
        own, jobs = emit_design(loaded, region, f"{stem}.spacer{k}", formats)
        files.update(own)
        between = [[i + 1, i + 2] for i in fronts]
        where = ", ".join(f"{a}-{b}" for a, b in between)
        label = f"spacer {k}: cut {len(fronts)} from {gap:g} mm card (between layers {where})"
        pages.append((label, SPACER_COLOR, jobs[0]))
        spacer_entries.append(
            {
                "spacer": k,
                "thickness_mm": round(gap, 6),
                "count": len(fronts),
                "between_layers": between,
                "outputs": sorted(own),
            }
        )
    if "pdf" in formats:
        files[stem + ".pdf"] = combined_pdf(scene.name, pages, sheet)
    wanted = [f for f in formats if f in STACK_SUFFIXES]
    if wanted or "png" in formats:
        stack = stack_of(loaded, result)
        for fmt in wanted:
            files[stem + STACK_SUFFIXES[fmt]] = _stack_output(fmt, stack, scene.stack.preview_dpi)
        if "png" in formats:  # the scene's preview: the stack in its light box
            files[stem + ".png"] = files.get(stem + ".lightbox.png") or _stack_output(
                "lightbox", stack, scene.stack.preview_dpi
            )
    design = result.design()
    inputs = {loaded.path.name: sha256(loaded.path.read_bytes()), **design.inputs}
    fit = curve_tolerance(scene.tolerance)
    front = Job(scene.name, result.regions[0], pages[0][2].plan, sheet, scene.machine, curve_tolerance=fit)
    extra: dict[str, Any] = {
        "plan": dict(sorted(front.plan.notes.items())),
        "manufacturability": design.report,
        "stack": {
            "spacing_mm": scene.stack.spacing,
            "paper_thickness_mm": scene.stack.paper_thickness,
            "light": scene.stack.light,
            "registration": _registration_json(result.registration),
        },
        "layers": entries,
    }
    if spacer_entries:
        extra["spacers"] = spacer_entries
    files[stem + ".json"] = report(front, inputs, files, extra)
    return Build(loaded, design.region, front.plan, design.values, files, inputs, design.diagnostics)


def _registration_json(reg) -> Any:
    if reg is None:
        return None
    return {
        "kind": reg.kind,
        "size_mm": reg.size,
        "centers_mm": [[round(x, 4), round(y, 4)] for x, y in reg.centers],
    }


def _stack_output(fmt: str, stack, dpi: float) -> bytes:
    """A preview of the whole stack (the availability of its module is checked with the scene)."""
    if fmt == "lightbox":
        from .lightbox import render_lightbox

        return render_lightbox(stack, dpi)
    from . import model3d

    return model3d.write_glb(stack) if fmt == "glb" else model3d.write_3mf(stack)
