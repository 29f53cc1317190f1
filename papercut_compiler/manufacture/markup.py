"""The design with each violation marked in red: a PDF (vector) or a PNG, for people who look.

Page one is the sheet at full size, paper in grey, every violation circled in red with its
number and its thin part filled red; the list of violations follows on the next pages.
"""

from __future__ import annotations

import io
import math

import numpy as np
import shapely

from ..context import Sheet
from ..regions import Region, polygons_of
from .violation import Violation

MM = 72 / 25.4  # PDF points per millimetre
RED = (0.85, 0.05, 0.05)
PAPER = (0.82, 0.82, 0.82)
LINES_PER_PAGE = 55


def _mark_radius(v: Violation) -> float:
    """Big enough to find on the sheet; the thin part itself is filled red."""
    return min(max(1.0, 2 * v.limit), 10.0)


def _legend(v: Violation, k: int) -> str:
    where = f"  [{v.position}]" if v.position is not None else ""
    return f"{k}. {v.severity}: {v.rule}: {v.text()}{where}"


def markup_pdf(region: Region, violations: list[Violation], sheet: Sheet, title: str = "") -> bytes:
    """A PDF: the sheet with the violations marked, then their list. Byte-stable (invariant)."""
    from reportlab.pdfgen.canvas import Canvas

    size = (sheet.width * MM, sheet.height * MM)
    buf = io.BytesIO()
    c = Canvas(buf, pagesize=size, invariant=1, pageCompression=1)
    c.setTitle(title or "manufacturability")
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
    c.setStrokeColorRGB(*RED)
    c.setFillColorRGB(*RED)
    for k, v in enumerate(violations, 1):
        if v.geometry is not None and v.geometry.geom_type in ("Polygon", "MultiPolygon"):
            if v.rule != "web":
                for p in polygons_of(v.geometry):
                    _fill_polygon(c, p)
        x, y = v.location
        rad = _mark_radius(v)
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


def _fill_polygon(c, polygon) -> None:
    path = c.beginPath()
    for ring in (polygon.exterior, *polygon.interiors):
        xy = np.asarray(ring.coords) * MM
        path.moveTo(*xy[0])
        for x, y in xy[1:]:
            path.lineTo(x, y)
        path.close()
    c.drawPath(path, stroke=0, fill=1, fillMode=0)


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
        rad = max(6, int(round(_mark_radius(v) * scale)))
        cv2.circle(image, centre, rad, red, 2, cv2.LINE_AA)
        at = (centre[0] + int(rad * 0.75), centre[1] - int(rad * 0.75))
        cv2.putText(image, str(k), at, cv2.FONT_HERSHEY_SIMPLEX, 0.5, red, 1, cv2.LINE_AA)
    ok, data = cv2.imencode(".png", image)
    if not ok:
        raise RuntimeError("PNG encoding failed")
    return data.tobytes()
