"""Backbone benchmark: a large synthetic design (thousands of holes, 100k+ vertices) through
several operators, timed per stage, with the drawing-API PDF writer as the emit baseline; then
the emitters alone on a million cut vertices (`--emit-vertices`), in vertices per second.

    python bench/backbone.py [--holes 4000] [--emit-vertices 1000000] [--emit-only]

The emit case is a panel with a grid of holes (circles flattened to 0.005 mm, five-pointed
stars, rounded squares: smooth runs, corners and straight edges) planned by `plan_cuts`; the
PDF's and the SVG's times include the curve fit (the fit is kept per plan across
jobs, so the bench clears it before each run), the HPGL's its knife passes and device units.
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


def emit_case(vertices: int, runs: int = 3) -> None:
    """The PDF, SVG and HPGL writers on about `vertices` cut vertices, median of `runs`."""
    import numpy as np
    import shapely

    from papercut_compiler.devices.settings import Machine
    from papercut_compiler.emit import _FITS, Job, hpgl, pdf, svg
    from papercut_compiler.plan import plan_cuts
    from papercut_compiler.regions import as_region

    per = 100  # about a hundred vertices a hole
    side = max(2, math.ceil(math.sqrt(vertices / per)))
    pitch = 5.0
    size = side * pitch + 20
    holes = []
    for i in range(side * side):
        x, y = 10 + pitch / 2 + (i % side) * pitch, 10 + pitch / 2 + (i // side) * pitch
        kind = i % 3
        if kind == 0:  # a circle flattened finely: one smooth run
            t = np.linspace(0, 2 * np.pi, 2 * per, endpoint=False)
            ring = np.column_stack([x + 1.8 * np.cos(t), y + 1.8 * np.sin(t)])
        elif kind == 1:  # a star, edges split: corners and straight runs
            a = np.linspace(0, 2 * np.pi, 11)[:-1] + np.pi / 2
            r = np.where(np.arange(10) % 2, 0.8, 2.0)
            tips = np.column_stack([x + r * np.cos(a), y + r * np.sin(a)])
            k = np.linspace(0, 1, 5, endpoint=False)[:, None, None]
            ring = (tips[None] * (1 - k) + np.roll(tips, -1, axis=0)[None] * k)
            ring = ring.transpose(1, 0, 2).reshape(-1, 2)
        else:  # a rounded square: arcs and lines
            ring = shapely.get_coordinates(
                shapely.box(x - 1.1, y - 1.1, x + 1.1, y + 1.1).buffer(0.7, quad_segs=12).exterior
            )[:-1]
        holes.append(ring)
    panel = shapely.Polygon([(5, 5), (size - 5, 5), (size - 5, size - 5), (5, size - 5)], holes)
    region = as_region(panel)
    sheet = (size, size)
    machine = Machine()
    plan = plan_cuts(region, sheet, machine)
    n = sum(len(c.points) for c in plan.cuts)
    print(f"emit: {len(plan.cuts)} cuts, {n} vertices")
    writers = {"pdf (fit + write)": pdf.emit, "svg (fit + write)": svg.emit, "hpgl": hpgl.emit}
    for label, emit in writers.items():
        times, cpu = [], []
        for _ in range(runs):
            _FITS.clear()  # the fit is kept per plan across Jobs; each run fits afresh
            job = Job("bench", region, plan, sheet, machine)
            t, c = time.perf_counter(), time.process_time()
            emit(job)
            times.append(time.perf_counter() - t)
            cpu.append(time.process_time() - c)
        secs, csecs = sorted(times)[len(times) // 2], sorted(cpu)[len(cpu) // 2]
        print(
            f"  {label:20s} {secs * 1000:8.1f} ms  {n / secs / 1e6:5.2f} M vertices/s  "
            f"(CPU {csecs * 1000:.0f} ms: {n / csecs / 1e6:.2f} M/s)"
        )
    _FITS.clear()
    job = Job("bench", region, plan, sheet, machine)
    t, c = time.perf_counter(), time.process_time()
    fitted = job.fitted
    fit_secs, fit_cpu = time.perf_counter() - t, time.process_time() - c
    print(
        f"  of which the fit     {fit_secs * 1000:8.1f} ms  (CPU {fit_cpu * 1000:.0f} ms; "
        f"{fitted.segments} segments, "
        f"{int(fitted.cubic.sum())} cubics)"
    )


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--holes", type=int, default=4000)
    ap.add_argument("--emit-vertices", type=int, default=1_000_000)
    ap.add_argument("--emit-only", action="store_true", help="only the 1M-vertex emit case")
    args = ap.parse_args()
    if args.emit_only:
        emit_case(args.emit_vertices)
        return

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
    if args.emit_vertices:
        emit_case(args.emit_vertices)


if __name__ == "__main__":
    main()
