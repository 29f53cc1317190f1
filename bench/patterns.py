"""Benchmark: a 2,000-cell isohedral tiling (and a 2,000-site Voronoi lattice) clipped to a
complex shape, as lattice paper. Baseline: thickening the edges literally (union of every tile
outline, buffered) instead of shrinking the tiles into holes.

Run: python bench/patterns.py
"""

from __future__ import annotations

import math
import time

import numpy as np
import shapely

from papercut_compiler.lattice import cell_holes, lattice
from papercut_compiler.regions import GRID, as_region
from papercut_compiler.tiling import isohedral as ih
from papercut_compiler.voronoi import sites as vd

LINE, BORDER, TOL = 0.8, 1.5, 0.05


def complex_shape() -> shapely.Polygon:
    """A nine-lobed wavy flower, 2,000 outline vertices, with a star and four discs cut out."""
    t = np.linspace(0, 2 * math.pi, 2000, endpoint=False)
    r = 90 * (1 + 0.12 * np.sin(9 * t) + 0.03 * np.sin(31 * t))
    flower = shapely.Polygon(np.column_stack([100 + r * np.cos(t), 100 + r * np.sin(t)]))
    k = np.arange(10)
    rs = np.where(k % 2 == 0, 24, 10)
    star = shapely.Polygon(
        np.column_stack([100 + rs * np.cos(k * math.pi / 5), 100 + rs * np.sin(k * math.pi / 5)])
    )
    discs = [
        shapely.Point(100 + 52 * math.cos(a), 100 + 52 * math.sin(a)).buffer(9)
        for a in (0.4, 2.0, 3.6, 5.2)
    ]
    return shapely.difference(flower, shapely.union_all([star, *discs]), grid_size=GRID)


def tiling_cells(area, count: int):
    t = ih.make_tiling(7, [0.45, 0.32])
    cell = math.sqrt(area.area / count)
    scale = ih.scale_for(t, cell)
    outline = ih.prototile(t, None, scale, TOL)
    return ih.tiles(t, outline, ih.placement(scale, 12.0, (100.0, 100.0)), area.bounds)


def baseline(area, cells):
    """Thicken the edges literally: union the outlines, buffer, clip, add the rim."""
    edges = shapely.union_all(shapely.boundary(cells), grid_size=GRID)
    strips = shapely.intersection(
        shapely.buffer(edges, LINE / 2, join_style="mitre"), area, grid_size=GRID
    )
    rim = shapely.difference(
        area, shapely.buffer(area, -BORDER, join_style="mitre"), grid_size=GRID
    )
    return shapely.union(strips, rim, grid_size=GRID)


def timed(fn, *args):
    t0 = time.perf_counter()
    out = fn(*args)
    return out, time.perf_counter() - t0


def run(name: str, area, make_cells) -> None:
    cells, t_cells = timed(make_cells)
    holes, t_holes = timed(cell_holes, cells, area, LINE, BORDER, LINE)
    paper, t_lattice = timed(lattice, area, holes)
    region, t_check = timed(as_region, paper)
    ours = t_cells + t_holes + t_lattice + t_check
    base, t_base = timed(baseline, area, cells)
    t_base += t_cells
    base_check = shapely.get_num_geometries(base)
    diff = shapely.symmetric_difference(region.polygon, base, grid_size=GRID).area
    print(
        f"{name}: {len(cells)} cells near the clip, {len(holes)} holes, "
        f"{shapely.get_num_coordinates(region.polygon)} vertices, one piece"
    )
    print(
        f"  cells {t_cells:.3f} s, holes {t_holes:.3f} s, lattice {t_lattice:.3f} s, "
        f"check {t_check:.3f} s: total {ours:.3f} s"
    )
    print(
        f"  baseline (union of outlines, buffered): {t_base:.3f} s, {base_check} part(s); "
        f"ratio baseline/ours {t_base / ours:.1f}x; areas differ by {diff:.2f} mm^2 "
        f"({diff / region.polygon.area:.2%}, mitre corners and dropped slivers)"
    )


def main() -> None:
    area = complex_shape()
    print(
        f"clip: {shapely.get_num_coordinates(area)} vertices, {len(area.interiors)} holes, "
        f"{area.area:.0f} mm^2"
    )
    run("IH07 tiling (2,000 cells)", area, lambda: tiling_cells(area, 2000))

    def voronoi():
        sites = vd.uniform_sites(area, 2000, np.random.default_rng(1))
        return vd.voronoi_cells(vd.lloyd(sites, area, 2), area)

    run("Voronoi (2,000 sites, 2 Lloyd steps)", area, voronoi)


if __name__ == "__main__":
    main()
