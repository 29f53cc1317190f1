"""`papercut check --design --markup FILE` for a layered scene: one PDF with every layer's
pages, in order, as a single design's markup has them (the sheet with the violations circled
in red and the bridges in blue, then their list; or, for a layer that falls apart, its pieces
each in its own colour). Written even when layers fail: that is when it is wanted."""

from __future__ import annotations

import io
from pathlib import Path

from ..errors import DesignError, Diagnostic


def markup_layers(loaded, graph, allow_dirs=(), markup: str | None = None, warn=()) -> list[Diagnostic]:
    """Check every layer (evaluation, then manufacturability, as pipeline._manufacturable
    checks a design) and write their markup pages to `markup`; the notes and warnings of every
    layer, or DesignError/SceneError with all their errors, each naming its layer."""
    from ..context import Sheet
    from ..manufacture.markup import pieces_page
    from ..pipeline import _manufacturable, evaluate_scene, write_outputs
    from .views import LayerErrors, layer_views

    s = loaded.scene.sheet
    sheet = Sheet(s.width, s.height, s.margin)
    pages: list[bytes] = []
    said: list[Diagnostic] = []
    errors = LayerErrors()
    for view in layer_views(loaded, graph, allow_dirs):
        title = f"{loaded.scene.name}: {view.label}"
        notes: list = []

        def draw_pieces(exc: DesignError, view=view, title=title) -> None:
            page = pieces_page(exc.diagnostics, sheet, title, view.said)
            if page is not None:
                pages.append(page)

        evaluated = errors.run(
            view,
            lambda v=view, n=notes: evaluate_scene(v.loaded, v.graph, allow_dirs, notes=n),
            draw_pieces,
        )
        if evaluated is None:
            continue
        region, values, _ = evaluated
        positions = view.loaded.positions
        said.extend(view.said(Diagnostic(positions.lookup(n), t, "note")) for n, t, _ in notes)
        bridges = [d for _, _, d in notes if isinstance(d, dict) and "from_mm" in d]
        try:
            found = _manufacturable(
                view.loaded, region, values, lambda v=values: v, pages.append, warn, bridges, title
            )[1]
        except DesignError as exc:
            found = exc.diagnostics
        for d in found:
            (errors.design if d.severity == "error" else said).append(view.said(d))
    if markup is not None and pages:
        target = Path(markup)
        write_outputs(target.parent, {target.name: _joined(pages)})
    errors.raise_if_any(said)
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
