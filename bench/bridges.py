"""Bridges: 1,000 islands of a Voronoi lattice cut apart, joined into one piece.

    python bench/bridges.py [--count N]

A 320 mm square frame of paper 8 mm wide holds a seeded Voronoi lattice of N cells (default
1,000, two Lloyd steps), each cell shrunk by 1 mm: N islands in one hole, 2 mm apart (1 mm from the frame). They are
joined by `bridge` (vector, 1 mm bridges, the knife's clearance) and, as the baseline, by the
image pipeline's connect (Section 3.2, the C kernel: Dijkstra paths thickened, every pixel the
same cost) on the same design rasterised at 10 px/mm. Printed: time of each (the raster's
rasterisation not counted; wall and CPU time, as the machine may be shared), and the paper
each added, as ratios. Then the same lattice as islands each in its own hole of one sheet, and
six lines of stencil text (450 counters), bridged.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
import shapely
from PIL import Image, ImageDraw

from papercut_compiler.bridge.solve import Options, plan_bridges
from papercut_compiler.image.connect import connect_components
from papercut_compiler.regions import polygons_of
from papercut_compiler.voronoi.sites import lloyd, uniform_sites, voronoi_cells

SIZE = 320.0
BORDER = 8.0
PX_PER_MM = 10


def design(count: int) -> list:
    """The frame and the islands, largest first."""
    inner = shapely.box(BORDER, BORDER, SIZE - BORDER, SIZE - BORDER)
    sites = lloyd(uniform_sites(inner, count, np.random.default_rng(7)), inner, 2)
    cells = shapely.intersection(voronoi_cells(sites, inner), inner)
    islands = [c for c in shapely.buffer(cells, -1.0, quad_segs=2) if not c.is_empty]
    frame = shapely.box(0, 0, SIZE, SIZE).difference(inner)
    return polygons_of(shapely.MultiPolygon([frame, *[p for g in islands for p in polygons_of(g)]]))


def raster(pieces: list) -> np.ndarray:
    n = int(SIZE * PX_PER_MM)
    image = Image.new("1", (n, n), 0)
    draw = ImageDraw.Draw(image)

    def px(ring):
        return [(x * PX_PER_MM, (SIZE - y) * PX_PER_MM) for x, y in ring.coords]

    for p in pieces:
        draw.polygon(px(p.exterior), fill=1)
        for r in p.interiors:
            draw.polygon(px(r), fill=0)
    return np.asarray(image, dtype=bool)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=1000)
    args = parser.parse_args()
    pieces = design(args.count)
    print(f"{len(pieces) - 1} islands in a {SIZE:g} mm frame")
    options = Options(width=1.0, clearance=0.6)
    plan_bridges(design(20), options)  # imports and first calls out of the timing
    import papercut_compiler.manufacture.rules  # noqa: F401  (the exact test's, imported on first use)

    t, cpu = time.perf_counter(), time.process_time()
    plan = plan_bridges(pieces, options)
    joined = plan.geometry()
    vector_s, vector_cpu = time.perf_counter() - t, time.process_time() - cpu
    parts = len(polygons_of(joined))
    area = sum(b.area for b in plan.bridges)
    print(
        f"bridge: {vector_s:.3f} s ({vector_cpu:.3f} s of CPU), {len(plan.bridges)} bridges, {len(plan.stranded)} stranded, "
        f"{parts} piece(s), {area:.1f} mm² added"
    )
    paper = raster(pieces)
    cost = np.full(paper.shape, 128, dtype=np.int32)
    t, cpu = time.perf_counter(), time.process_time()
    result = connect_components(paper, cost, strategy="fast")
    raster_s, raster_cpu = time.perf_counter() - t, time.process_time() - cpu
    added = (int(result.paper.sum()) - int(paper.sum())) / PX_PER_MM**2
    print(
        f"raster connect at {PX_PER_MM} px/mm ({paper.shape[1]} x {paper.shape[0]} px): "
        f"{raster_s:.3f} s ({raster_cpu:.3f} s of CPU), {result.merges} merges, {added:.1f} mm² added"
    )
    print(
        f"ratios: raster / bridge CPU time {raster_cpu / vector_cpu:.2f} (wall {raster_s / vector_s:.2f}); "
        f"bridge / raster area {area / added:.2f}"
    )
    in_holes(args.count, options)
    stencil()


def in_holes(count: int, options: Options) -> None:
    """The same lattice as holes in one sheet (cells shrunk by 0.6 mm), each holding an island
    (shrunk by 2.6 mm): the sheet has a hole for every island, as letters cut as holes do."""
    inner = shapely.box(BORDER, BORDER, SIZE - BORDER, SIZE - BORDER)
    sites = lloyd(uniform_sites(inner, count, np.random.default_rng(7)), inner, 2)
    cells = shapely.intersection(voronoi_cells(sites, inner), inner)
    sheet = shapely.box(0, 0, SIZE, SIZE).difference(shapely.union_all(shapely.buffer(cells, -0.6, quad_segs=2)))
    pieces = polygons_of(shapely.union_all([sheet, *shapely.buffer(cells, -2.6, quad_segs=2)]))
    t, cpu = time.perf_counter(), time.process_time()
    plan = plan_bridges(pieces, options)
    plan.geometry()
    print(
        f"islands in holes: {len(pieces) - 1} islands, {len(plan.bridges)} bridges, {len(plan.stranded)} "
        f"stranded (too small to hold one) in {time.perf_counter() - t:.3f} s ({time.process_time() - cpu:.3f} s of CPU)"
    )


def stencil() -> None:
    """Six lines of 10 mm stencil text (Vera) cut as holes: 450 counters bridged."""
    from papercut_compiler.bridge.solve import bridge_holes, hold_for
    from papercut_compiler.text.glyphs import Layout, bundled_font, text_outline

    font = bundled_font("Vera")
    line = "BOAD PQR ABDO 8 Bee dog pod " * 3
    glyphs = shapely.union_all([text_outline(line, font, Layout(size=10, at=(0, -14 * k)), 0.02) for k in range(6)])
    counters = sum(len(p.interiors) for p in polygons_of(glyphs))
    options = Options(width=10 / 12, clearance=0.6, style="stencil", hold=hold_for(0.5, 0.5))
    t, cpu = time.perf_counter(), time.process_time()
    _, plan = bridge_holes(glyphs, options)
    print(
        f"stencil text: {counters} counters, {len(plan.bridges)} bridges in {time.perf_counter() - t:.3f} s "
        f"({time.process_time() - cpu:.3f} s of CPU)"
    )


if __name__ == "__main__":
    main()
