"""`papercut check --design --markup FILE` for a layered scene: one PDF with every layer's
pages, in order, as a single design's markup has them (the sheet with the violations circled
in red and the bridges in blue, then their list; or, for a layer that falls apart, its pieces
each in its own colour). Written even when layers fail: that is when it is wanted."""

from __future__ import annotations

import io
from pathlib import Path

from ..errors import DesignError, Diagnostic, SceneError


def markup_layers(loaded, graph, allow_dirs=(), markup: str | None = None, warn=()) -> list[Diagnostic]:
    """Check every layer (evaluation, then manufacturability) and write their markup pages to
    `markup`; the notes and warnings of every layer, or DesignError/SceneError with all their
    errors, each naming its layer."""
    from ..context import Sheet
    from ..manufacture.markup import markup_pdf, pieces_pdf
    from ..manufacture.settings import effective_material
    from ..manufacture.stage import manufacturability
    from ..pipeline import evaluate_scene, write_outputs
    from .views import layer_views

    s = loaded.scene.sheet
    sheet = Sheet(s.width, s.height, s.margin)
    pages: list[bytes] = []
    said: list[Diagnostic] = []
    scene_errors: list[Diagnostic] = []
    design_errors: list[Diagnostic] = []
    for view in layer_views(loaded, graph, allow_dirs):
        title = f"{loaded.scene.name}: {view.label}"
        notes: list = []
        try:
            region, values, _ = evaluate_scene(view.loaded, view.graph, allow_dirs, notes=notes)
        except SceneError as exc:
            scene_errors.extend(view.said(d) for d in exc.diagnostics)
            continue
        except DesignError as exc:
            design_errors.extend(view.said(d) for d in exc.diagnostics)
            apart = [d for d in exc.diagnostics if d.pieces]
            if apart:
                pages.append(pieces_pdf(apart[0].pieces, sheet, view.said(apart[0]).format(), title))
            continue
        positions = view.loaded.positions
        said.extend(view.said(Diagnostic(positions.lookup(n), t, "note")) for n, t, _ in notes)
        bridges = [d for _, _, d in notes if isinstance(d, dict) and "from_mm" in d]
        material = effective_material(view.loaded.scene, warn)
        m = manufacturability(region, material, sheet, values, positions, view.loaded.scene.tolerance)
        if m.violations or m.changes:
            m = m.attributed(values, positions)
        found = [view.said(d) for d in m.diagnostics(positions.lookup(("design",)))]
        pages.append(markup_pdf(m.region, m.violations, sheet, title, bridges))
        if m.has_errors:
            design_errors.extend(d for d in found if d.severity == "error")
            said.extend(d for d in found if d.severity != "error")
        else:
            said.extend(found)
    if markup is not None and pages:
        target = Path(markup)
        write_outputs(target.parent, {target.name: _joined(pages)})
    if scene_errors:
        raise SceneError(scene_errors + design_errors)
    if design_errors:
        raise DesignError(said + design_errors)
    return said


def _joined(pages: list[bytes]) -> bytes:
    """The pages of several PDFs as one, in order (no dates or random IDs added)."""
    from pypdf import PdfReader, PdfWriter

    writer = PdfWriter()
    for data in pages:
        for page in PdfReader(io.BytesIO(data)).pages:
            writer.add_page(page)
    writer.add_metadata({"/Title": "manufacturability", "/Producer": "papercut_compiler"})
    out = io.BytesIO()
    writer.write(out)
    return out.getvalue()
