"""Benchmark: 500 motifs along one stroke (time, vertices), bent vs rigid, and per motif kind.

Run: python bench/motifs.py. The baseline is rigid placement (motifs only turned to the
tangent, not bent), so the ratio is the cost of skeletal-stroke bending.
"""

from __future__ import annotations

import time

import shapely

from papercut_compiler.motifs.library import BUILTIN, builtin_motif
from papercut_compiler.motifs.placement import Placement, motif_length, motifs_along
from papercut_compiler.motifs.stroke import Stroke, strokes_from_path

STROKE = "M 10 100 C 200 300 400 -100 600 100 S 1000 300 1190 100"
TOLERANCE = 0.05
SIZE = 6.0


def stroke_for(name: str, count: int) -> Stroke:
    """The benchmark stroke, scaled so `count` motifs 6 mm tall stand apart (pitch 1.25 x length)."""
    (base,) = strokes_from_path(STROKE, TOLERANCE)
    need = count * 1.25 * 1.2 * motif_length(builtin_motif(name)) * SIZE
    return Stroke(base.points * max(1.0, need / base.length))


def run(name: str, deform: bool, count: int = 500) -> tuple[float, int, int]:
    strokes = [stroke_for(name, count)]
    p = Placement(size=SIZE, count=count, deform=deform, size_jitter=0.2, angle_jitter=10)
    builtin_motif(name)  # drawn once per process: not part of the placement cost
    t0 = time.perf_counter()
    geom = motifs_along(strokes, builtin_motif(name), p, seed=1, tolerance=TOLERANCE)
    dt = time.perf_counter() - t0
    return dt, len(shapely.get_coordinates(geom)), len(shapely.get_parts(geom))


def main() -> None:
    print(
        f"500 motifs {SIZE:g} mm tall (size jitter 0.2) along one S-curved stroke, tolerance {TOLERANCE} mm"
    )
    print(
        f"{'motif':<12} {'stroke mm':>9} {'bent s':>7} {'rigid s':>7} {'ratio':>6} "
        f"{'vertices':>9} {'per motif':>9} {'holes':>6}"
    )
    for name in sorted(BUILTIN):
        bent, verts, parts = run(name, True)
        rigid, _, _ = run(name, False)
        raw = len(shapely.get_coordinates(builtin_motif(name)))
        length = stroke_for(name, 500).length
        print(
            f"{name:<12} {length:9.0f} {bent:7.3f} {rigid:7.3f} {bent / rigid:6.2f} {verts:9d} "
            f"{verts / 500:9.0f} {parts:6d}   (library drawing: {raw} vertices)"
        )


if __name__ == "__main__":
    main()
