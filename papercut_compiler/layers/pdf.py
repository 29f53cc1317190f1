"""The combined PDF of a layered scene: one page per cut file (the layers front to back, then
the spacer frames, one per card thickness, labelled with how many to cut), each filled with its card's colour and its cuts stroked as hairlines in the
`CutContour` spot colour, as the single-design PDF does (emit/pdf.py)."""

from __future__ import annotations

import io


def combined_pdf(name: str, pages: list[tuple[str, str, object]], sheet: tuple[float, float]) -> bytes:
    """`pages`: (label, colour #rrggbb, emit.Job) for each page, in order: the Job each layer's
    and spacer's own outputs were written from, so its curves are fitted once for both."""
    from reportlab import rl_config
    from reportlab.lib.colors import CMYKColorSep, HexColor
    from reportlab.pdfgen.canvas import Canvas

    from ..emit.pdf import PT_PER_MM, _operators
    from ..errors import escape_controls

    rl_config.useA85 = 0
    width, height = sheet
    buf = io.BytesIO()
    canvas = Canvas(
        buf, pagesize=(width * PT_PER_MM, height * PT_PER_MM), invariant=1, pageCompression=1
    )
    canvas.setTitle(escape_controls(name))
    canvas.setAuthor("papercut_compiler")
    canvas.setCreator("papercut_compiler")
    canvas.setSubject(f"layered paper-cut, {len(pages)} sheets of {width:g} x {height:g} mm")
    for label, color, job in pages:
        canvas.setFillColor(HexColor(color))
        canvas.setStrokeColor(CMYKColorSep(0, 1, 0, 0, spotName="CutContour", density=1))
        canvas.setLineWidth(0)
        ops = _operators(job.fitted, PT_PER_MM) if job.fitted is not None else ""
        canvas.addLiteral(ops + "B*\n")
        canvas.setFillColor(HexColor("#555555"))
        canvas.setFont("Helvetica", 7)
        canvas.drawString(2 * PT_PER_MM, 2 * PT_PER_MM, escape_controls(label))
        canvas.showPage()
    canvas.save()
    return buf.getvalue()
