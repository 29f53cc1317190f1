"""PDF: one page the size of the sheet, the paper filled as a preview, the cuts stroked as
hairlines in the spot colour `CutContour` that print-and-cut workflows look for.

reportlab's invariant mode keeps the bytes reproducible. Path operators are written directly
(Canvas.addLiteral): building a path object point by point is too slow for 10^5+ vertices.
"""

from __future__ import annotations

import io

import numpy as np

from . import Job
from .paths import format_pairs

PT_PER_MM = 72.0 / 25.4
PAPER_CMYK = (0.0, 0.95, 0.85, 0.05)
"""The preview's paper colour: the red of Chinese paper-cuts."""


def path_operators(cuts, scale: float = PT_PER_MM) -> str:
    """PDF path construction operators (m, l, h) for closed cuts, in points."""
    parts = []
    for cut in cuts:
        pts = np.round(cut.points * scale, 3)
        parts.append("%.3f %.3f m\n" % tuple(pts[0]))
        if len(pts) > 1:
            parts.append(format_pairs(pts[1:], "%.3f %.3f l\n"))
        if cut.closed:
            parts.append("h\n")
    return "".join(parts)


def emit(job: Job) -> bytes:
    from reportlab import rl_config
    from reportlab.lib.colors import CMYKColor, CMYKColorSep
    from reportlab.pdfgen.canvas import Canvas

    # ASCII85 around the compressed streams is reportlab's pure-Python hot spot; binary is
    # valid PDF, a third smaller, and as reproducible
    rl_config.useA85 = 0
    width, height = job.sheet
    buf = io.BytesIO()
    canvas = Canvas(
        buf, pagesize=(width * PT_PER_MM, height * PT_PER_MM), invariant=1, pageCompression=1
    )
    canvas.setTitle(job.name)
    canvas.setAuthor("papercut_compiler")
    canvas.setCreator("papercut_compiler")
    canvas.setSubject(f"paper-cut design, {width:g} x {height:g} mm")
    canvas.setFillColor(CMYKColor(*PAPER_CMYK))
    canvas.setStrokeColor(CMYKColorSep(0, 1, 0, 0, spotName="CutContour", density=1))
    canvas.setLineWidth(0)  # a hairline: the thinnest line the device can show
    # one path, filled even-odd (holes are rings) and stroked: B*
    canvas.addLiteral(path_operators(job.plan.cuts) + "B*\n")
    canvas.showPage()
    canvas.save()
    return buf.getvalue()
