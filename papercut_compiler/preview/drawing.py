"""A Snapshot as one SVG: the sheet and its margin, the paper in the PDF's red, the cuts in cut
order, the pieces of a design that falls apart (each its own colour), the violations circled,
and a hidden layer with the cut order and the travel moves for the page to switch on.

Coordinates are the sheet's millimetres with y flipped (SVG's y points down). Each element has
a class the page's CSS and the tests find it by: `cut`, `paper`, `piece`, `violation`,
`travel`, `order-number`.
"""

from __future__ import annotations

import colorsys
from xml.sax.saxutils import escape, quoteattr

import numpy as np

from ..emit.pdf import PAPER_CMYK
from .snapshot import Snapshot

MAX_NUMBERS = 2000  # cut numbers drawn; beyond that the gradient says the order better


def paper_hex() -> str:
    """The PDF preview's paper colour (CMYK) as the #rrggbb a screen shows."""
    c, m, y, k = PAPER_CMYK
    rgb = ((1 - c) * (1 - k), (1 - m) * (1 - k), (1 - y) * (1 - k))
    return "#" + "".join(f"{round(v * 255):02x}" for v in rgb)


def ring_data(points, height: float) -> str:
    """`M x,y x,y ... Z` of one closed ring (mm, y flipped about `height`)."""
    xy = np.asarray(points, dtype=float)[:, :2]
    if len(xy) > 1 and np.array_equal(xy[0], xy[-1]):
        xy = xy[:-1]
    flat = np.column_stack([xy[:, 0], height - xy[:, 1]]).round(3).ravel() + 0.0
    return "M" + ("%.3f,%.3f " * len(xy)) % tuple(flat) + "Z"


def polygon_data(polygon, height: float) -> str:
    """The rings of a polygon (outline and holes) as one path's data, to fill even-odd."""
    rings = [polygon.exterior, *polygon.interiors]
    return "".join(ring_data(r.coords, height) for r in rings)


def order_colour(k: int, n: int) -> str:
    """Blue for the first cut through green to yellow for the last (the outline, which must
    show on the red paper): a gradient along the order."""
    t = k / max(n - 1, 1)
    r, g, b = colorsys.hls_to_rgb(0.66 - 0.5 * t, 0.45 + 0.05 * t, 0.95)
    return f"#{round(r * 255):02x}{round(g * 255):02x}{round(b * 255):02x}"


def draw(snap: Snapshot) -> str:
    """The SVG of a snapshot that has a drawing of its own (Snapshot.drawable), or of its
    empty sheet."""
    from ..manufacture.markup import piece_hex
    from ..regions import polygons_of

    if snap.layers:  # a layered scene: its layers side by side and the light box
        from .layered import draw_layers

        return draw_layers(snap)
    sheet = snap.sheet
    w, h = (sheet.width, sheet.height) if sheet is not None else (210.0, 297.0)
    m = sheet.margin if sheet is not None else 0.0
    hair = 'vector-effect="non-scaling-stroke"'
    out = [
        f'<svg xmlns="http://www.w3.org/2000/svg" class="design" viewBox="0 0 {w:g} {h:g}" '
        f'width="{w:g}mm" height="{h:g}mm" data-status="{snap.status}">',
        f"<title>{escape(snap.name or snap.scene.name)}</title>",
        f'<rect class="sheet" x="0" y="0" width="{w:g}" height="{h:g}" fill="#fff" '
        f'stroke="#777" stroke-width="1" {hair}/>',
    ]
    if m > 0:
        out.append(
            f'<rect class="margin" x="{m:g}" y="{m:g}" width="{w - 2 * m:g}" height="{h - 2 * m:g}" '
            f'fill="none" stroke="#9ab" stroke-width="1" stroke-dasharray="4 3" {hair}/>'
        )
    if not snap.drawable:  # the first build failed: say so on the sheet rather than leave it blank
        out.append(
            f'<text class="nothing" x="{w / 2:g}" y="{h / 2:g}" text-anchor="middle" fill="#777" '
            f'font-family="sans-serif" font-size="{_font(w, h) * 2:.3f}">nothing built yet: '
            "see the problems</text>"
        )
    if snap.region is not None:
        data = "".join(polygon_data(p, h) for p in polygons_of(snap.region.polygon))
        out.append(f'<path class="paper" fill="{paper_hex()}" fill-rule="evenodd" d="{data}"/>')
    cuts = snap.plan.cuts if snap.plan is not None else ()
    if cuts:
        out.append('<g class="cuts" fill="none" stroke="#111" stroke-width="1">')
        for k, cut in enumerate(cuts):
            d = ring_data(cut.points, h) if cut.closed else _line_data(cut.points, h)
            out.append(
                f'<path class="cut" data-k="{k + 1}" data-role="{cut.role}" {hair} '
                f'style="--order:{order_colour(k, len(cuts))}" d="{d}"/>'
            )
        out.append("</g>")
    elif snap.region is not None:  # no plan (the cutter's area refused it): the outline
        data = "".join(polygon_data(p, h) for p in polygons_of(snap.region.polygon))
        out.append(f'<path class="cut" fill="none" stroke="#111" stroke-width="1" {hair} d="{data}"/>')
    if snap.pieces:
        out.append('<g class="pieces" stroke="#111" stroke-width="1">')
        polygons = [p for g in snap.pieces for p in polygons_of(g)]
        for k, polygon in enumerate(polygons):
            out.append(
                f'<path class="piece" data-piece="{k + 1}" fill="{piece_hex(k)}" fill-opacity="0.85" {hair} '
                f'fill-rule="evenodd" d="{polygon_data(polygon, h)}"><title>piece {k + 1}: '
                f"{polygon.area:.3g} mm²</title></path>"
            )
        out.append("</g>")
    if snap.violations:
        out.append(_violation_layer(snap.violations, w, h))
    if cuts:
        out.append(_order_layer(snap.plan, h, _font(w, h)))
    out.append("</svg>")
    return "\n".join(out) + "\n"


def _violation_layer(violations, w: float, h: float) -> str:
    """Each violation: its thin part filled (yellow for an error, light blue for a warning,
    both plain on the red paper), a black circle on a white halo, and its number."""
    from ..manufacture.markup import mark_radius
    from ..regions import polygons_of

    hair = 'vector-effect="non-scaling-stroke"'
    font = _font(w, h) * 1.4
    out = ['<g class="violations">']
    for k, v in enumerate(violations, 1):
        colour = "#ffd400" if v.severity == "error" else "#7fd3ff"
        x, y = v.location
        r = max(mark_radius(v), max(w, h) / 60)  # findable on the whole sheet
        position = str(v.position) if v.position is not None else ""
        out.append(
            f'<g class="violation" data-index="{k}" data-severity="{v.severity}" '
            f"data-position={quoteattr(position)}>"
            f"<title>{k}. {escape(v.severity)}: {escape(v.text())}</title>"
        )
        if v.geometry is not None and v.rule != "web" and v.geometry.geom_type.endswith("Polygon"):
            for p in polygons_of(v.geometry):
                out.append(f'<path class="thin" fill="{colour}" d="{polygon_data(p, h)}"/>')
        circle = f'cx="{x:.3f}" cy="{h - y:.3f}" r="{r:.3f}" {hair}'
        out.append(
            f'<circle {circle} fill="none" stroke="#fff" stroke-width="5"/>'
            f'<circle {circle} fill="{colour}" fill-opacity="0.15" stroke="#111" stroke-width="2"/>'
            f'<text x="{x + r * 0.8:.3f}" y="{h - y - r * 0.8:.3f}" fill="#111" stroke="#fff" '
            f'stroke-width="{font * 0.2:.3f}" paint-order="stroke" font-size="{font:.3f}" '
            f'font-family="sans-serif" font-weight="bold">{k}</text></g>'
        )
    out.append("</g>")
    return "\n".join(out)


def _font(w: float, h: float) -> float:
    return max(w, h) / 90


def _line_data(points, height: float) -> str:
    return ring_data(points, height)[:-1]


def _order_layer(plan, h: float, font: float) -> str:
    """Travel moves (dashed, home to the first cut, cut to cut, last cut home) and each
    cut's number at the point where the tool goes down. Hidden until the page shows it."""
    hx, hy = plan.home
    moves = []
    x, y = hx, hy
    for cut in plan.cuts:
        sx, sy = cut.points[0]
        moves.append(f"M{x:.3f},{h - y:.3f} {sx:.3f},{h - sy:.3f}")
        x, y = cut.end
    moves.append(f"M{x:.3f},{h - y:.3f} {hx:.3f},{h - hy:.3f}")
    out = [
        '<g class="order" display="none" pointer-events="none">',
        f'<path class="travel" fill="none" stroke="#1a56c4" stroke-width="1.2" '
        f'stroke-dasharray="5 4" vector-effect="non-scaling-stroke" d="{" ".join(moves)}"/>',
        f'<circle class="home" cx="{hx:.3f}" cy="{h - hy:.3f}" r="{font * 0.6:.3f}" fill="#1a56c4"/>',
        f'<g class="order-numbers" font-family="sans-serif" font-size="{font:.3f}" '
        f'fill="#0b2d6b" stroke="#fff" stroke-width="{font * 0.15:.3f}" paint-order="stroke">',
    ]
    for k, cut in enumerate(plan.cuts[:MAX_NUMBERS], 1):
        sx, sy = cut.points[0]
        out.append(f'<text class="order-number" x="{sx:.3f}" y="{h - sy:.3f}">{k}</text>')
    out += ["</g>", "</g>"]
    return "\n".join(out)
