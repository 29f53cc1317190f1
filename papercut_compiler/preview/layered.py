"""A layered scene's drawing in the preview: every layer's sheet side by side, front to back,
each its paper in its own colour with its label, and below them the light box of the whole
stack (layers/lightbox.py: lit from behind and from the front) as an embedded PNG.

Coordinates are millimetres: sheet k sits at x = k * (width + GAP), its y flipped (SVG's y
points down); the light box spans the row's width below the labels.
"""

from __future__ import annotations

import base64
import struct
from xml.sax.saxutils import escape

from .snapshot import Snapshot

GAP_SHARE = 0.08
"""The space between two sheets, as a share of the sheet's width."""


def _png_size(png: bytes) -> tuple[int, int]:
    """(width, height) in pixels from a PNG's IHDR."""
    return struct.unpack(">II", png[16:24])


def draw_layers(snap: Snapshot) -> str:
    """The SVG of a layered snapshot (Snapshot.layers is not empty)."""
    from ..regions import polygons_of
    from .drawing import polygon_data

    sheet = snap.sheet
    w, h = sheet.width, sheet.height
    gap = GAP_SHARE * w
    font = max(w, h) / 28
    n = len(snap.layers)
    row_w = n * w + (n - 1) * gap
    label_h = 2.2 * font
    box_h = 0.0
    if snap.lightbox:
        px_w, px_h = _png_size(snap.lightbox)
        box_h = row_w * px_h / px_w
    total_h = h + label_h + (gap + box_h if box_h else 0.0)
    hair = 'vector-effect="non-scaling-stroke"'
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="design layered" viewBox="0 0 {row_w:g} {total_h:g}" '
        f'width="{row_w:g}mm" height="{total_h:g}mm" data-status="{snap.status}" data-layers="{n}">',
        f"<title>{escape(snap.name or snap.scene.name)}</title>",
    ]
    for k, (label, color, region) in enumerate(snap.layers):
        x0 = k * (w + gap)
        out.append(f'<g class="layer" data-layer="{k + 1}" transform="translate({x0:g} 0)">')
        out.append(
            f'<rect class="sheet" x="0" y="0" width="{w:g}" height="{h:g}" fill="#fff" '
            f'stroke="#777" stroke-width="1" {hair}/>'
        )
        data = "".join(polygon_data(p, h) for p in polygons_of(region.polygon))
        out.append(
            f'<path class="paper" fill="{escape(color)}" fill-rule="evenodd" stroke="#555" '
            f'stroke-width="0.5" {hair} d="{data}"/>'
        )
        out.append(
            f'<text class="layer-label" x="{w / 2:g}" y="{h + 1.5 * font:.3f}" text-anchor="middle" '
            f'fill="#333" font-family="sans-serif" font-size="{font:.3f}">{escape(label)}</text>'
        )
        out.append("</g>")
    if box_h:
        href = "data:image/png;base64," + base64.b64encode(snap.lightbox).decode("ascii")
        out.append(
            f'<image class="lightbox" x="0" y="{h + label_h + gap:.3f}" width="{row_w:g}" '
            f'height="{box_h:.3f}" href="{href}"><title>the stack lit from behind and from the '
            "front (the scene's light on the left)</title></image>"
        )
    out.append("</svg>")
    return "\n".join(out) + "\n"
