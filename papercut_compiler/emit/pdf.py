"""PDF: one page the size of the sheet, the paper filled as a preview, the cuts stroked as
hairlines in the spot colour `CutContour` that print-and-cut workflows look for. Smooth runs of
a cut are written as cubic Béziers, corners and straight runs as lines (curves.py).

reportlab's invariant mode keeps the bytes reproducible. Path operators are written directly
(Canvas.addLiteral): building a path object point by point is too slow for 10^5+ vertices.
"""

from __future__ import annotations

import io

import numpy as np

from ..curves import TOLERANCE, fit_paths
from ..errors import escape_controls
from . import Job
from .paths import fit_text

PT_PER_MM = 72.0 / 25.4
PAPER_CMYK = (0.0, 0.95, 0.85, 0.05)
"""The preview's paper colour: the red of Chinese paper-cuts."""


def path_operators(cuts, scale: float = PT_PER_MM, tolerance: float = TOLERANCE) -> str:
    """PDF path construction operators for the cuts, in points: smooth runs as cubics (c),
    corners and straight runs as lines (l), within `tolerance` mm of the polyline (curves.py);
    h closes a closed cut."""
    cuts = list(cuts)
    if not cuts:
        return ""
    return _operators(
        fit_paths([c.points for c in cuts], [c.closed for c in cuts], tolerance), scale
    )


def _operators(fitted, scale: float) -> str:
    """The operators of fitted cuts (curves.Fit), in points, to 0.001 pt."""

    def points(xy):
        return np.rint(xy * scale * 1000.0).astype(np.int64)

    text = fit_text(fitted, points, 3, trail=(" m\n", " l\n", " c\n"), close="h\n")
    return text.decode("ascii")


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
    # control characters written as escapes (\x1b): a PDF string may hold them, but a
    # viewer's title bar or a terminal running pdfinfo should not see them
    canvas.setTitle(escape_controls(job.name))
    canvas.setAuthor("papercut_compiler")
    canvas.setCreator("papercut_compiler")
    canvas.setSubject(f"paper-cut design, {width:g} x {height:g} mm")
    canvas.setFillColor(CMYKColor(*PAPER_CMYK))
    canvas.setStrokeColor(CMYKColorSep(0, 1, 0, 0, spotName="CutContour", density=1))
    canvas.setLineWidth(0)  # a hairline: the thinnest line the device can show
    # one path, filled even-odd (holes are rings) and stroked: B*
    ops = _operators(job.fitted, PT_PER_MM) if job.fitted is not None else ""
    canvas.addLiteral(ops + "B*\n")
    canvas.showPage()
    canvas.save()
    return buf.getvalue()
