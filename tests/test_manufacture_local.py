"""The hole rule and the strip rule measured tile by tile and remembered (manufacture/local.py,
manufacture/paper.py): a check that reuses tiles from an earlier design finds exactly what a
cold check finds, and repair makes exactly the same changes and the same region, to the byte."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture import local, paper
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.manufacture.stage import manufacturability
from papercut_compiler.regions import as_region

SHEET = Sheet(130, 100, 5)

hole = st.tuples(
    st.sampled_from(["disc", "slot", "square", "twin"]),
    st.floats(12, 108),  # x
    st.floats(12, 78),  # y
    st.floats(0.15, 2.5),  # size
)
edit = st.tuples(
    st.integers(0, 30), st.floats(-1.5, 1.5), st.floats(-1.5, 1.5), st.floats(0.5, 1.6)
)


@contextmanager
def tiles(side: float) -> Iterator[None]:
    """Tiles of `side` mm for both rules (small ones, so that a design of a few holes spans
    several)."""
    was = local.TILE, paper.TILE
    local.TILE = paper.TILE = side
    try:
        yield
    finally:
        local.TILE, paper.TILE = was


def _forget() -> None:
    local.clear()
    paper.clear()


def _shape(kind: str, x: float, y: float, size: float):
    if kind == "disc":
        return Point(x, y).buffer(size, quad_segs=6)
    if kind == "slot":  # long and narrow: a slit when thin
        return box(x - 4 * size, y - size / 4, x + 4 * size, y + size / 4)
    if kind == "twin":  # two slots with a strip of paper between them, thin when size is small
        gap = 0.2 + 0.2 * size
        return box(x - 1.5, y - 1.0, x + 1.5, y).union(box(x - 1.5, y + gap, x + 1.5, y + 1.0))
    return box(x - size, y - size, x + size, y + size)


def _design(holes: list):
    cuts = shapely.union_all([_shape(*h) for h in holes])
    return as_region(shapely.difference(box(8, 8, 112, 82), cuts), 0.02)


def _edited(holes: list, change) -> list:
    """The same holes with one moved and resized: a local edit."""
    k, dx, dy, scale = change
    k %= len(holes)
    kind, x, y, size = holes[k]
    return [*holes[:k], (kind, x + dx, y + dy, size * scale), *holes[k + 1 :]]


def _findings(region, material):
    found = check_manufacturable(region, material, SHEET, tolerance=0.02)
    return [(v, v.geometry.wkb if v.geometry is not None else None) for v in found]


def _repaired(region, material):
    m = manufacturability(
        region, material.model_copy(update={"repair": True}), SHEET, None, None, 0.02
    )
    return m.region.polygon.wkb, m.changes, [(v, v.geometry.wkb) for v in m.violations]


@settings(derandomize=True, max_examples=30, deadline=None)
@given(st.lists(hole, min_size=3, max_size=30), edit)
def test_reused_tiles_find_what_a_cold_check_finds(holes, change):
    # min_strip as wide as min_hole: the paper between holes is often too thin
    material = Material(min_hole=0.8, min_strip=0.8)
    before, after = _design(holes), _design(_edited(holes, change))
    with tiles(20.0):
        _forget()
        cold = _findings(after, material)
        cold_repair = _repaired(after, material)
        _forget()
        _findings(before, material)  # remembers the tiles the edit left as they were
        _repaired(before, material)
        assert _findings(after, material) == cold
        assert _repaired(after, material) == cold_repair


def test_tiles_are_reused():
    holes = [("disc", 15 + 9 * i, 15 + 7 * j, 0.2 + 0.03 * i) for i in range(10) for j in range(9)]
    region = _design(holes)
    material = Material(min_hole=0.8)
    with tiles(20.0):
        local.clear()
        first = _findings(region, material)
        assert len(first) > 50  # the small discs are too small to cut
        remembered = len(local._memo)
        assert remembered > 4  # several tiles
        moved = _design(_edited(holes, (0, 0.5, 0.0, 1.0)))
        _findings(moved, material)
        # only the tile of the moved hole is measured again (the frame did not change)
        assert len(local._memo) == remembered + 1


def test_a_hole_near_another_is_measured_with_it():
    # two holes 0.01 mm apart, in different tiles by their corners, are one cluster: the
    # slit between their corners is what one tile for the whole design finds too
    a, b = box(19.0, 40, 20.995, 42), box(21.005, 40, 23, 42.3)
    region = as_region(shapely.difference(box(8, 8, 112, 82), shapely.union_all([a, b])), 0.02)
    found = []
    for side in (20.0, 1000.0):
        with tiles(side):
            local.clear()
            found.append([v.to_json() for v in check_manufacturable(region, Material(), SHEET)])
    assert found[0] == found[1]
    assert any(v["rule"] == "web" for v in found[0])


def test_the_memory_holds_a_bounded_number_of_thin_parts(monkeypatch):
    # a lattice of discs too small to cut: every tile holds a thin part per disc
    holes = [("disc", 15 + 9 * i, 15 + 7 * j, 0.2 + 0.03 * i) for i in range(10) for j in range(9)]
    region, material = _design(holes), Material(min_hole=0.8)
    with tiles(20.0):
        local.clear()
        cold = _findings(region, material)
        most = max(len(p) for p in local._memo.values())
        monkeypatch.setattr(local, "KEEP_PARTS", most + 1)
        local.clear()
        for k in range(3):  # each edit leaves all but a tile or two as they were
            assert _findings(_design(_edited(holes, (k, 0.5, 0.0, 1.0))), material)
            held = sum(len(p) for p in local._memo.values())
            assert held == local._held[0] <= most + 1
        assert _findings(region, material) == cold
        monkeypatch.setattr(local, "KEEP_PARTS", most - 1)
        local.clear()
        assert _findings(region, material) == cold
        assert all(len(p) < most for p in local._memo.values())  # the largest tile not kept
