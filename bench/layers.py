"""The previews of a layered stack (issue #14): light box and 3D export, per layer and in all.

0. The gallery's 6-layer scene (scenes/shadowbox_landscape.yaml) through the pipeline: each
   layer's check (one piece, manufacturable), every layer and the stack's checks, the light box,
   GLB and 3MF from the checked stack, and the whole build.
1. A 6-layer landscape shadow box, 200 x 150 mm (a frame, trees, near and far hills, a sky with
   a moon and stars, a warm back sheet), built from shapely shapes as `Stack` objects: the time
   of each layer's light-box mask and 3D mesh, then of the whole light box (150 dpi), the GLB
   and the 3MF.
2. A 6-layer 300 x 300 mm stack with 100k outline vertices (each layer a border, a wavy edge of
   many points and rows of round holes): the time of its GLB (target: under 3 s) and 3MF.

Prints the figures; `python bench/layers.py [--out DIR]` also writes the files to look at.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

import shapely  # noqa: E402
from shapely.geometry import Point, Polygon, box  # noqa: E402

from papercut_compiler.layers import lightbox, model3d  # noqa: E402
from papercut_compiler.layers.stack import Stack, StackLayer  # noqa: E402

SCENE = Path(__file__).resolve().parents[1] / "scenes" / "shadowbox_landscape.yaml"
"""The gallery's 6-layer shadow box (shapes, a lattice tiling, motifs and bridges, spacers)."""


def build_scene() -> None:
    """Part 0: SCENE through the pipeline, timed per layer and per output."""
    from papercut_compiler.layers.build import check_layers, stack_of
    from papercut_compiler.layers.views import layer_views
    from papercut_compiler.pipeline import check_design, check_scene, compile_scene

    path = SCENE
    (loaded, graph), t_load = timed(check_scene, path)
    print(f"{path.name} through the pipeline, {len(loaded.scene.layers)} layers (load and check: {t_load})")
    for view in layer_views(loaded, graph):
        checked, t_layer = timed(check_design, view.loaded, view.graph)
        n = sum(len(r) for r in model3d.rings(checked.region.polygon))
        print(f"  {view.label:24} {n:6d} vertices  checked in {t_layer}")
    result, t_all = timed(check_layers, loaded, graph)
    print(f"  every layer and the stack's checks: {t_all}")
    stack = stack_of(loaded, result)
    print(f"  the stack: {len(stack.layers)} sheets with the spacers, {outline_vertices(stack):,} outline vertices")
    dpi = loaded.scene.stack.preview_dpi
    _, t_png = timed(lightbox.render_lightbox, stack, dpi)
    _, t_glb = timed(model3d.write_glb, stack)
    _, t_3mf = timed(model3d.write_3mf, stack)
    print(f"  light box {dpi:g} dpi: {t_png}; GLB: {t_glb}; 3MF: {t_3mf}")
    build, t_build = timed(compile_scene, path, (), None, ["pdf", "lightbox", "glb", "3mf"])
    print(f"  the whole build, pdf, light box, GLB and 3MF ({len(build.files)} files): {t_build}\n")


def _border(w: float, h: float, margin: float):
    return box(0, 0, w, h).difference(box(margin, margin, w - margin, h - margin))


def _hills(w: float, base: float, amp: float, waves: float, phase: float, n: int) -> Polygon:
    top = [
        (w * i / n, base + amp * math.sin(2 * math.pi * waves * i / n + phase)
         + 0.4 * amp * math.sin(2 * math.pi * 2.7 * waves * i / n))
        for i in range(n + 1)
    ]
    return Polygon([(0, 0), *top, (w, 0)])


def _tree(x: float, y: float, s: float):
    tiers = [
        Polygon([(x - s * (0.45 - 0.1 * k), y + s * (0.15 + 0.28 * k)),
                 (x + s * (0.45 - 0.1 * k), y + s * (0.15 + 0.28 * k)), (x, y + s * (0.6 + 0.3 * k))])
        for k in range(3)
    ]
    return shapely.union_all([*tiers, box(x - s * 0.06, y - 2, x + s * 0.06, y + s * 0.2)])


def landscape(w: float = 200.0, h: float = 150.0, spacing: float = 3.0, paper: float = 0.3) -> Stack:
    """The 6-layer landscape, front to back."""
    frame = box(0, 0, w, h).difference(box(14, 14, w - 14, h - 14).buffer(-8).buffer(8))
    trees = shapely.union_all([_border(w, h, 6), _hills(w, 20, 3, 1.5, 0.3, 400)]
                              + [_tree(x, 18 + 3 * math.sin(x), 26 + 3 * (x % 7)) for x in (22, 36, 49, 152, 168, 182)])
    near = shapely.union_all([_border(w, h, 6), _hills(w, 42, 9, 1.2, 1.0, 400)])
    far = shapely.union_all([_border(w, h, 6), _hills(w, 66, 13, 0.8, 2.2, 400)])
    stars = [Point(24 + (37 * k) % 150, 96 + (23 * k) % 40).buffer(1.0, 8) for k in range(14)]
    sky = box(0, 0, w, h).difference(shapely.union_all([Point(140, 108).buffer(15, 64), *stars]))
    back = box(0, 0, w, h)
    specs = [("frame", frame, "#1b1b1b"), ("trees", trees, "#1f3b2a"), ("near hills", near, "#3f6f4f"),
             ("far hills", far, "#8aa39a"), ("sky", sky, "#2c3e73"), ("back", back, "#f4e3b1")]
    layers = tuple(StackLayer(name, geom, color, z=k * (spacing + paper), thickness=paper)
                   for k, (name, geom, color) in enumerate(specs))
    return Stack(layers, w, h)


def dense(n_layers: int = 6, side: float = 300.0, vertices: int = 100_000) -> Stack:
    """A stack of `n_layers` side x side mm sheets with about `vertices` outline vertices in all:
    each a border, the paper below a wavy edge taking half its share, and a grid of 64-gon holes
    in that paper taking the other half (lower edges in front, as hills are)."""
    share = vertices // n_layers
    hole_n = 64
    holes = max(1, (share // 2) // hole_n)
    edge_n = round((share - 8 - holes * hole_n) * side / (side - 16))  # the border takes its ends
    layers = []
    for k in range(n_layers):
        base = side * (0.4 + 0.45 * (n_layers - 1 - k) / max(1, n_layers - 1))
        edge = _hills(side, base, 12, 3 + k, 0.7 * k, edge_n)
        top = base - 12 * 1.4 - 8  # holes stay below the lowest point of the edge
        width, height = side - 40, top - 20
        pitch = math.sqrt(width * height / holes)
        cols, rows = math.floor(width / pitch), math.ceil(holes / math.floor(width / pitch))
        pitch = min(width / cols, height / rows)
        cuts = [Point(20 + (i % cols + 0.5) * pitch, 20 + (i // cols + 0.5) * pitch).buffer(pitch * 0.3, hole_n // 4)
                for i in range(holes)]
        paper = shapely.union_all([_border(side, side, 8), edge]).difference(shapely.union_all(cuts))
        color = "#%02x%02x%02x" % (40 * k, 200 - 25 * k, 120)
        layers.append(StackLayer(f"layer {k + 1}", paper, color, z=3.3 * k, thickness=0.3))
    return Stack(tuple(layers), side, side)


def outline_vertices(stack: Stack) -> int:
    return sum(len(r) for layer in stack.layers for r in model3d.rings(layer.paper))


class Took:
    """Wall-clock and CPU seconds of one call (CPU: this process's, all threads; on a shared
    machine the wall clock also counts the waits for a core)."""

    def __init__(self, wall: float, cpu: float) -> None:
        self.wall, self.cpu = wall, cpu

    def __format__(self, spec: str) -> str:
        return f"{self.wall:{spec or '.3f'}} s wall, {self.cpu:{spec or '.3f'}} s CPU"


def timed(fn, *args):
    t, c = time.perf_counter(), time.process_time()
    out = fn(*args)
    return out, Took(time.perf_counter() - t, time.process_time() - c)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="write landscape.png, .glb, .3mf and dense.glb here")
    args = parser.parse_args()

    build_scene()

    stack = landscape()
    dpi = 150
    scale = lightbox.panel_scale(stack, dpi)
    size = (round(stack.sheet_w * scale), round(stack.sheet_h * scale))
    print(f"6-layer landscape {stack.sheet_w:g} x {stack.sheet_h:g} mm, {outline_vertices(stack)} outline vertices")
    print(f"load average {os.getloadavg()[0]:.1f} on {os.cpu_count()} cores")
    print(f"{'layer':12} {'vertices':>8} {'mask wall/CPU s':>16} {'mesh wall/CPU s':>16} {'triangles':>9}")
    for layer in stack.layers:
        _, t_mask = timed(lightbox.coverage, layer.paper, size, scale, stack.sheet_h)
        mesh, t_mesh = timed(model3d.layer_mesh, layer)
        n = sum(len(r) for r in model3d.rings(layer.paper))
        masks = f"{t_mask.wall:.3f}/{t_mask.cpu:.3f}"
        meshes = f"{t_mesh.wall:.3f}/{t_mesh.cpu:.3f}"
        print(f"{layer.name:12} {n:8d} {masks:>16} {meshes:>16} {len(mesh.triangles):9d}")
    png, t_png = timed(lightbox.render_lightbox, stack, dpi)
    glb, t_glb = timed(model3d.write_glb, stack)
    tmf, t_3mf = timed(model3d.write_3mf, stack)
    print(f"light box {dpi} dpi: {t_png} ({len(png):,} bytes)")
    print(f"GLB: {t_glb} ({len(glb):,} bytes)")
    print(f"3MF: {t_3mf} ({len(tmf):,} bytes)")

    big, t_build = timed(dense)
    print(f"\n6-layer 300 x 300 mm stack, {outline_vertices(big):,} outline vertices (shapes made in {t_build})")
    big_glb, t_big = timed(model3d.write_glb, big)
    big_3mf, t_big3 = timed(model3d.write_3mf, big)
    print(f"GLB: {t_big} ({len(big_glb):,} bytes; target under 3 s)")
    print(f"3MF: {t_big3} ({len(big_3mf):,} bytes)")

    if args.out:
        args.out.mkdir(parents=True, exist_ok=True)
        (args.out / "landscape.png").write_bytes(png)
        (args.out / "landscape.glb").write_bytes(glb)
        (args.out / "landscape.3mf").write_bytes(tmf)
        (args.out / "dense.glb").write_bytes(big_glb)
        print(f"wrote {args.out}/landscape.png, .glb, .3mf, dense.glb")


if __name__ == "__main__":
    main()
