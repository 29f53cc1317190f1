"""The design with each violation marked in red: a PDF (vector) or a PNG, for people who look.

Page one is the sheet at full size, paper in grey, every violation circled in red with its
number and its thin part filled red; the list of violations follows on the next pages. A design
that falls apart gets the same layout with each piece in its own colour (`pieces_pdf`).
"""

from __future__ import annotations

import io
import math

import numpy as np
import shapely

from ..context import Sheet
from ..errors import escape_controls
from ..regions import Region, polygons_of
from .violation import Violation

MM = 72 / 25.4  # PDF points per millimetre
RED = (0.85, 0.05, 0.05)
BLUE = (0.1, 0.3, 0.9)  # the bridges a `bridge` node placed
PAPER = (0.82, 0.82, 0.82)
LINES_PER_PAGE = 55
MAX_LISTED = 500  # pieces numbered and listed; a photograph that falls apart can make thousands

PIECE_COLOURS = (
    (0.12, 0.47, 0.71),  # blue
    (1.00, 0.50, 0.05),  # orange
    (0.17, 0.63, 0.17),  # green
    (0.58, 0.40, 0.74),  # purple
    (0.09, 0.75, 0.81),  # cyan
    (0.89, 0.47, 0.76),  # pink
    (0.55, 0.34, 0.29),  # brown
    (0.74, 0.74, 0.13),  # olive
)
"""Distinct colours for the pieces of a design that falls apart: none is the paper's red (nor
the violations' red), nor grey."""


def piece_colour(k: int) -> tuple[float, float, float]:
    """The colour (RGB, 0..1) of the k-th piece (0-based): the palette, then hues a golden
    angle apart at alternating lightness, so that neighbours in the order differ."""
    if k < len(PIECE_COLOURS):
        return PIECE_COLOURS[k]
    import colorsys

    j = k - len(PIECE_COLOURS)
    hue = (0.61 + j * 0.381966) % 1.0
    return colorsys.hls_to_rgb(hue, 0.38 if j % 2 else 0.55, 0.75)


def piece_hex(k: int) -> str:
    """`piece_colour(k)` as #rrggbb, for SVG and HTML."""
    return "#" + "".join(f"{round(c * 255):02x}" for c in piece_colour(k))


def mark_radius(v: Violation) -> float:
    """Big enough to find on the sheet; the thin part itself is filled red."""
    return min(max(1.0, 2 * v.limit), 10.0)


def _legend(v: Violation, k: int) -> str:
    where = f"  [{v.position}]" if v.position is not None else ""
    return f"{k}. {v.severity}: {v.rule}: {v.text()}{where}"


def markup_pdf(
    region: Region, violations: list[Violation], sheet: Sheet, title: str = "", bridges=()
) -> bytes:
    """A PDF: the sheet with the violations marked (and the bridges a `bridge` node placed,
    in blue: report entries with from_mm, to_mm, width_mm), then their list. Byte-stable."""
    from reportlab.pdfgen.canvas import Canvas

    size = (sheet.width * MM, sheet.height * MM)
    buf = io.BytesIO()
    c = Canvas(buf, pagesize=size, invariant=1, pageCompression=1)
    c.setTitle(escape_controls(title) or "manufacturability")
    c.setFillColorRGB(*PAPER)
    c.setStrokeColorRGB(0, 0, 0)
    c.setLineWidth(0.3)
    c.rect(0, 0, *size, stroke=1, fill=0)
    path = c.beginPath()
    for ring in shapely.get_rings(np.array(polygons_of(region.polygon))):
        xy = np.asarray(ring.coords) * MM
        path.moveTo(*xy[0])
        for x, y in xy[1:]:
            path.lineTo(x, y)
        path.close()
    c.drawPath(path, stroke=1, fill=1, fillMode=0)  # 0: even-odd, so holes stay open
    c.setStrokeColorRGB(*BLUE)
    for b in bridges:
        c.setLineWidth(b["width_mm"] * MM)
        (ax, ay), (bx, by) = b["from_mm"], b["to_mm"]
        c.line(ax * MM, ay * MM, bx * MM, by * MM)
    c.setStrokeColorRGB(*RED)
    c.setFillColorRGB(*RED)
    for k, v in enumerate(violations, 1):
        if v.geometry is not None and v.geometry.geom_type in ("Polygon", "MultiPolygon"):
            if v.rule != "web":
                for p in polygons_of(v.geometry):
                    _fill_polygon(c, p)
        x, y = v.location
        rad = mark_radius(v)
        c.setLineWidth(0.8)
        c.circle(x * MM, y * MM, rad * MM, stroke=1, fill=0)
        c.setFont("Helvetica-Bold", 7)
        c.drawString((x + rad * 0.75) * MM, (y + rad * 0.75) * MM, str(k))
    c.showPage()
    lines = [_legend(v, k) for k, v in enumerate(violations, 1)] or ["no violations"]
    # the list pages keep the sheet's size, so the file prints on one paper size
    for start in range(0, len(lines), LINES_PER_PAGE):
        text = c.beginText(10 * MM, size[1] - 12 * MM)
        text.setFont("Helvetica", min(8, size[1] / (LINES_PER_PAGE + 6)))
        text.setFillColorRGB(0, 0, 0)
        for line in lines[start : start + LINES_PER_PAGE]:
            text.textLine(line)
        c.drawText(text)
        c.showPage()
    c.save()
    return buf.getvalue()


def pieces_page(diagnostics, sheet: Sheet, title: str, said=None) -> bytes | None:
    """The markup of a design that falls apart, from its DesignError's diagnostics: the
    `pieces_pdf` of the first that carries pieces, its message as `said` gives it (a layer's
    names its layer); None when none carries pieces."""
    apart = next((d for d in diagnostics if d.pieces), None)
    if apart is None:
        return None
    return pieces_pdf(apart.pieces, sheet, (said(apart) if said else apart).format(), title)


def pieces_pdf(pieces, sheet: Sheet, message: str, title: str = "") -> bytes:
    """A PDF of a design that falls apart: the sheet with each piece (shapely polygons, as a
    DesignError's diagnostic carries them) in its own colour and numbered, then `message` (the
    error, `file:line:col: error: ...`) and the list of pieces. Byte-stable (invariant)."""
    from reportlab.lib.utils import simpleSplit
    from reportlab.pdfgen.canvas import Canvas

    size = (sheet.width * MM, sheet.height * MM)
    buf = io.BytesIO()
    c = Canvas(buf, pagesize=size, invariant=1, pageCompression=1)
    c.setTitle(escape_controls(title) or "falls apart")
    c.setStrokeColorRGB(0, 0, 0)
    c.setLineWidth(0.3)
    c.rect(0, 0, *size, stroke=1, fill=0)
    polygons = [p for g in pieces for p in polygons_of(g)]
    for k, polygon in enumerate(polygons):
        c.setFillColorRGB(*piece_colour(k))
        _fill_polygon(c, polygon, stroke=1)
    c.setFillColorRGB(0, 0, 0)
    c.setFont("Helvetica-Bold", 7)
    for k, polygon in enumerate(polygons[:MAX_LISTED], 1):
        point = polygon.representative_point()
        c.drawCentredString(point.x * MM, point.y * MM - 2.5, str(k))
    c.showPage()
    width = size[0] - 20 * MM
    font = min(8, size[1] / (LINES_PER_PAGE + 6))
    lines = simpleSplit(message, "Helvetica", font, width) + [""]
    lines += [
        f"{k}. {_area(p)} mm² at x {p.bounds[0]:.1f}..{p.bounds[2]:.1f} mm, "
        f"y {p.bounds[1]:.1f}..{p.bounds[3]:.1f} mm"
        for k, p in enumerate(polygons[:MAX_LISTED], 1)
    ]
    if len(polygons) > MAX_LISTED:
        lines.append(f"... and {len(polygons) - MAX_LISTED} more pieces")
    for start in range(0, len(lines), LINES_PER_PAGE):
        text = c.beginText(10 * MM, size[1] - 12 * MM)
        text.setFont("Helvetica", font)
        for line in lines[start : start + LINES_PER_PAGE]:
            text.textLine(line)
        c.drawText(text)
        if start == 0:  # a swatch of each piece's colour beside its line
            top = size[1] - 12 * MM - (lines.index("") + 1) * font * 1.2
            for k in range(min(len(polygons), LINES_PER_PAGE - lines.index("") - 1)):
                c.setFillColorRGB(*piece_colour(k))
                y = top - k * font * 1.2
                c.rect(4 * MM, y - 0.2 * font, 4 * MM, 0.9 * font, stroke=0, fill=1)
        c.showPage()
    c.save()
    return buf.getvalue()


def _area(polygon) -> str:
    return f"{polygon.area:.3g}"


def _fill_polygon(c, polygon, stroke: int = 0) -> None:
    path = c.beginPath()
    for ring in (polygon.exterior, *polygon.interiors):
        xy = np.asarray(ring.coords) * MM
        path.moveTo(*xy[0])
        for x, y in xy[1:]:
            path.lineTo(x, y)
        path.close()
    c.drawPath(path, stroke=stroke, fill=1, fillMode=0)


def markup_png(
    region: Region, violations: list[Violation], sheet: Sheet, max_pixels: int = 3000
) -> bytes:
    """A PNG of the sheet (longest side `max_pixels`) with the violations circled and numbered."""
    import cv2

    scale = min(20.0, max_pixels / max(sheet.width, sheet.height))  # pixels per mm
    w, h = int(math.ceil(sheet.width * scale)), int(math.ceil(sheet.height * scale))
    image = np.full((h, w, 3), 255, np.uint8)

    def px(xy: np.ndarray) -> np.ndarray:
        return np.round(np.column_stack([xy[:, 0] * scale, h - xy[:, 1] * scale]) * 16).astype(
            np.int32
        )

    rings = [
        px(np.asarray(r.coords)) for r in shapely.get_rings(np.array(polygons_of(region.polygon)))
    ]
    paper = np.zeros((h, w), np.uint8)
    for ring in rings:  # even-odd by XOR, so holes inside holes come out right
        layer = np.zeros((h, w), np.uint8)
        cv2.fillPoly(layer, [ring], 1, lineType=cv2.LINE_8, shift=4)
        paper ^= layer
    image[paper.astype(bool)] = (200, 200, 200)
    cv2.polylines(image, rings, True, (0, 0, 0), 1, cv2.LINE_AA, shift=4)
    red = (20, 20, 215)  # BGR
    for k, v in enumerate(violations, 1):
        if v.geometry is not None and v.rule != "web" and v.geometry.geom_type.endswith("Polygon"):
            for p in polygons_of(v.geometry):
                cv2.fillPoly(image, [px(np.asarray(p.exterior.coords))], red, cv2.LINE_AA, shift=4)
        x, y = v.location
        centre = (int(round(x * scale)), int(round(h - y * scale)))
        rad = max(6, int(round(mark_radius(v) * scale)))
        cv2.circle(image, centre, rad, red, 2, cv2.LINE_AA)
        at = (centre[0] + int(rad * 0.75), centre[1] - int(rad * 0.75))
        cv2.putText(image, str(k), at, cv2.FONT_HERSHEY_SIMPLEX, 0.5, red, 1, cv2.LINE_AA)
    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return data.tobytes()
