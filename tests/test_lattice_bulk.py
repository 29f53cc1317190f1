"""lattice.cell_holes splits, erodes and measures the shared edges of every cell in a few bulk
shapely calls; here against the one-cell-at-a-time definition it replaced, hole for hole and
bit for bit, on the four windows of Figure 7 and a clipped tiling with and without a rim."""

from __future__ import annotations

import shutil
from pathlib import Path

import numpy as np
import pytest
import shapely

from papercut_compiler import lattice
from papercut_compiler.pipeline import check_scene, evaluate_scene
from papercut_compiler.regions import GRID, polygons_of

ROOT = Path(__file__).resolve().parent.parent


def _reference(cells, clip, line, border, min_hole, rim=False):
    """cell_holes as it was written first: one shapely call per cell and per neighbour."""
    cells = np.asarray(cells, dtype=object)
    inner = shapely.buffer(clip, -border, join_style="mitre") if border > 0 else clip
    if inner.is_empty or len(cells) == 0:
        return []
    shrunk = shapely.buffer(cells, -line / 2.0, join_style="mitre", mitre_limit=10.0)
    inside = shapely.contains_properly(inner, shrunk)
    crossing = ~inside & ~shapely.is_empty(shrunk) & shapely.intersects(inner, shrunk)
    per_cell = [[] for _ in range(len(cells))]
    for i in np.nonzero(inside)[0]:
        per_cell[i] = list(shapely.get_parts(shrunk[i]))
    clipped = shapely.intersection(shrunk[crossing], inner, grid_size=GRID)
    for i, g in zip(np.nonzero(crossing)[0], clipped, strict=True):
        per_cell[i] = polygons_of(g)
    if rim and min_hole > 0:
        ok = [any(not h.buffer(-min_hole / 2.0, quad_segs=2).is_empty for h in hs) for hs in per_cell]
        narrow = [i for i, h in enumerate(per_cell) if h and not ok[i]]
        if narrow:
            tree = shapely.STRtree(cells)
            into = {}
            for i in narrow:
                near = [int(j) for j in tree.query(cells[i], predicate="dwithin", distance=GRID * 10)]
                edges = [
                    (cells[i].boundary.intersection(cells[j].buffer(GRID * 10)).length, -j, j)
                    for j in near
                    if j != i and ok[j]
                ]
                if edges and max(edges)[0] > line:
                    into.setdefault(max(edges)[2], []).append(i)
            out = list(per_cell)
            for j, joined in sorted(into.items()):
                merged = shapely.union_all([cells[j], *(cells[i] for i in joined)], grid_size=GRID)
                out[j] = lattice._cell_hole(merged, inner, line)
                for i in joined:
                    out[i] = []
            per_cell = out
        per_cell = lattice._join_corners(cells, per_cell, inner, line, min_hole)
    return lattice.wide_enough([h for holes in per_cell for h in holes], min_hole)


def _calls(scene: Path, monkeypatch) -> list:
    """The arguments of every cell_holes call that evaluating `scene` makes."""
    calls = []
    real = lattice.cell_holes

    def spy(*args, **kwargs):
        calls.append((args, kwargs))
        return real(*args, **kwargs)

    monkeypatch.setattr(lattice, "cell_holes", spy)
    loaded, graph = check_scene(scene)
    evaluate_scene(loaded, graph)
    monkeypatch.setattr(lattice, "cell_holes", real)
    return calls


DISC = """version: 1
name: disc
sheet: {width: 120mm, height: 120mm, margin: 5mm}
nodes:
  disc: {kind: circle, radius: 50}
  holes: {kind: tiling, type: IH41, cell: 4mm, line: 1.2mm, border: 2mm, clip: disc, as: holes, rim: RIM}
design: holes
"""


@pytest.mark.parametrize("case", ["fig7", "disc-rim", "disc"])
def test_bulk_cell_holes_equal_one_by_one(case, tmp_path, monkeypatch):
    if case == "fig7":
        scene = tmp_path / "fig7_tilings.yaml"
        shutil.copy(ROOT / "scenes/fig7_tilings.yaml", scene)
    else:
        scene = tmp_path / "disc.yaml"
        scene.write_text(DISC.replace("RIM", str(case == "disc-rim").lower()), encoding="utf-8")
    calls = _calls(scene, monkeypatch)
    assert len(calls) == (4 if case == "fig7" else 1)
    for args, kwargs in calls:
        got, want = lattice.cell_holes(*args, **kwargs), _reference(*args, **kwargs)
        assert len(got) == len(want) > 0
        assert [shapely.to_wkb(h) for h in got] == [shapely.to_wkb(h) for h in want]
