"""Backbone benchmark: a large synthetic design (thousands of holes, 100k+ vertices) through
several operators, timed per stage, with the drawing-API PDF writer as the emit baseline.

    python bench/backbone.py [--holes 4000]
"""

from __future__ import annotations

import argparse
import io
import math
import tempfile
import time
from pathlib import Path


def scene_text(holes: int) -> str:
    side = math.ceil(math.sqrt(holes))
    pitch = 6.0
    size = side * pitch + 20
    rows = []
    for i in range(holes):
        x, y = 20 + (i % side) * pitch, 20 + (i // side) * pitch
        shape = "circle" if (i // side + i) % 3 else "star"
        extra = "radius: 2.2" if shape == "circle" else "radius: 2.4, points: 5"
        rows.append(f"      - {{kind: {shape}, center: [{x:.1f}, {y:.1f}], {extra}, as: holes}}")
    c = size / 2 + 5
    return "\n".join(
        [
            "version: 1",
            "name: bench",
            f"sheet: {{width: {size + 20:.0f}, height: {size + 20:.0f}, margin: 5}}",
            "tolerance: 0.005",
            "nodes:",
            f"  panel: {{kind: rectangle, center: [{c}, {c}], size: [{size}, {size}], corner_radius: 10}}",
            "  holes:",
            "    kind: group",
            "    of:",
            *rows,
            "  lattice: {kind: intersect, a: panel, b: holes}",
            f"  medallion: {{kind: circle, center: [{c}, {c}], radius: {size / 4:.1f}}}",
            f"  window: {{kind: star, center: [{c}, {c}], radius: {size / 5:.1f}, points: 12, as: holes}}",
            "  pierced: {kind: intersect, a: medallion, b: window}",
            "  over: {kind: over, a: pierced, b: lattice}",
            f"  frame: {{kind: frame, center: [{c}, {c}], size: [{size + 8}, {size + 8}], border: 6}}",
            "  framed: {kind: union, a: over, b: frame}",
            "design: {kind: without, a: framed, b: medallion}",
            "",
        ]
    )


def timed(label: str, fn, rows: list):
    t = time.perf_counter()
    result = fn()
    rows.append((label, time.perf_counter() - t))
    return result


def pdf_via_drawing_api(job) -> bytes:
    """The baseline: reportlab's path object, one lineTo per vertex."""
    from reportlab.lib.colors import CMYKColorSep
    from reportlab.pdfgen.canvas import Canvas

    from papercut_compiler.emit.pdf import PT_PER_MM

    buf = io.BytesIO()
    c = Canvas(buf, pagesize=(job.sheet[0] * PT_PER_MM, job.sheet[1] * PT_PER_MM), invariant=1)
    c.setStrokeColor(CMYKColorSep(0, 1, 0, 0, spotName="CutContour", density=1))
    path = c.beginPath()
    for cut in job.plan.cuts:
        pts = cut.points * PT_PER_MM
        path.moveTo(*pts[0])
        for x, y in pts[1:]:
            path.lineTo(x, y)
        path.close()
    c.drawPath(path, stroke=1, fill=1, fillMode=1)
    c.showPage()
    c.save()
    return buf.getvalue()


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--holes", type=int, default=4000)
    args = ap.parse_args()

    from papercut_compiler.curves import TOLERANCE, fit_paths
    from papercut_compiler.emit import Job, hpgl, pdf, svg
    from papercut_compiler.evaluate import evaluate
    from papercut_compiler.pipeline import EvalContext, Sheet, check_scene
    from papercut_compiler.plan import plan_cuts

    rows: list = []
    with tempfile.TemporaryDirectory() as d:
        path = Path(d) / "bench.yaml"
        path.write_text(scene_text(args.holes))
        loaded, graph = timed("parse + validate + resolve", lambda: check_scene(path), rows)
        s = loaded.scene
        ctx = EvalContext(Sheet(s.sheet.width, s.sheet.height, s.sheet.margin), s.tolerance, path.parent, loaded.positions)
        values = timed("evaluate (5 operators)", lambda: evaluate(graph, ctx), rows)
    region = values[graph.root]
    import shapely

    vertices = int(shapely.get_num_coordinates(region.polygon))
    sheet = (s.sheet.width, s.sheet.height)
    plan = timed("plan", lambda: plan_cuts(region, sheet, s.machine), rows)
    job = Job(s.name, region, plan, sheet, s.machine)
    cuts = plan.cuts
    t = time.perf_counter()
    fitted = fit_paths([c.points for c in cuts], [c.closed for c in cuts])  # the job fits once, in its first emitter (the PDF below)
    fit_secs = time.perf_counter() - t
    data = timed("emit pdf (path operators)", lambda: pdf.emit(job), rows)
    base = timed("emit pdf (drawing API, baseline)", lambda: pdf_via_drawing_api(job), rows)
    timed("emit hpgl", lambda: hpgl.emit(job), rows)
    timed("emit svg", lambda: svg.emit(job), rows)

    print(f"design: {len(region.polygon.interiors)} holes, {vertices} vertices, pdf {len(data) / 1e6:.2f} MB")
    for label, secs in rows:
        print(f"  {label:36s} {secs * 1000:9.1f} ms")
    fast = dict(rows)["emit pdf (path operators)"]
    slow = dict(rows)["emit pdf (drawing API, baseline)"]
    print(
        f"pdf writer (curves fitted) speed-up over the drawing API (polylines, no fitting): "
        f"{slow / fast:.1f}x ({len(data) / 1e6:.2f} MB against {len(base) / 1e6:.2f} MB)"
    )
    edges = sum(len(c.points) - (not c.closed) for c in cuts)
    cubics = int(fitted.cubic.sum())
    print(
        f"curves: {edges} polyline segments -> {fitted.segments} ({fitted.segments - cubics} lines, "
        f"{cubics} cubics) within {TOLERANCE:g} mm, fitted in {fit_secs * 1000:.1f} ms"
    )


if __name__ == "__main__":
    main()
