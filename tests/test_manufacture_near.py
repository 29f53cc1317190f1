"""The bridge and strip rules measure only near their thin parts (manufacture/measure.py):
the edges put in R-trees are those of the rings near a part, a piece's zone keeps only the
holes near one, and the bridge rule stops after the erosion when it is one piece. Each of
those finds exactly what the whole measurement finds, to the bit; checked here against the
measurement with all three turned off, on random designs with necks, strips and fingers."""

from __future__ import annotations

from collections.abc import Iterator
from contextlib import contextmanager

import pytest
import shapely
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture import measure, rules
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.manufacture.stage import manufacturability
from papercut_compiler.regions import NotOnePiece, as_region

SHEET = Sheet(130, 100, 5)

hole = st.tuples(
    st.sampled_from(["disc", "slot", "square", "notch"]),
    st.floats(10, 50),  # x
    st.floats(10, 40),  # y
    st.floats(0.3, 3.0),  # size
)


def _shape(kind: str, x: float, y: float, size: float):
    if kind == "disc":
        return Point(x, y).buffer(size, quad_segs=6)
    if kind == "slot":  # long and narrow: a strip of paper beside another hole
        return box(x - 4 * size, y - size / 4, x + 4 * size, y + size / 4)
    if kind == "notch":  # cut in from the bottom edge: fingers of paper between two
        return box(x - size / 2, 0, x + size / 2, y / 2)
    return box(x - size, y - size, x + size, y + size)


def _design(holes: list):
    cuts = shapely.union_all([_shape(*h) for h in holes])
    try:
        return as_region(shapely.difference(box(8, 8, 52, 42), cuts), 0.02)
    except NotOnePiece:
        assume(False)  # the holes cut the paper apart: no design


@contextmanager
def everywhere() -> Iterator[None]:
    """The whole measurement: every edge, every hole in a zone, no early end for bridges."""
    segments, holes_near, thin_parts = measure.Segments, measure._holes_near, rules.thin_parts

    class AllEdges(segments):
        def __init__(self, geoms, band=None, near=None):
            super().__init__(geoms, band)

    def whole(*args, apart=False, **kwargs):
        return thin_parts(*args, **kwargs)

    measure.Segments = AllEdges
    measure._holes_near = lambda geom, parts: geom
    rules.thin_parts = whole
    try:
        yield
    finally:
        measure.Segments, measure._holes_near, rules.thin_parts = segments, holes_near, thin_parts


def _found(region, material):
    out = []
    for rule in ("bridge", "strip"):
        for v in rules.CHECKS[rule](region.polygon, material, SHEET, "error", measure.BACKEND):
            out.append((v, v.geometry.wkb))
    return out


MATERIALS = [
    Material(min_bridge=1.2, min_strip=0.9, min_hole=0.3),
    Material(min_bridge=0.6, min_strip=1.5, min_hole=0.3),
    Material(min_bridge=2.0, min_strip=2.0, min_hole=0.3),
]


lattice = st.lists(st.floats(1.0, 1.68), min_size=12, max_size=60).map(
    lambda radii: [
        ("disc", 11 + 3.4 * (k % 12), 11 + 3.4 * (k // 12), r) for k, r in enumerate(radii)
    ]
)
"""Discs on a 3.4 mm grid, their webs from 1.4 mm to 0.04 mm: the wide paper between four
of them is held by the webs, and the thin ones are bridges."""


@settings(derandomize=True, max_examples=30, deadline=None)
@given(st.lists(hole, min_size=4, max_size=30) | lattice, st.sampled_from(MATERIALS))
def test_measuring_near_the_parts_finds_what_measuring_everything_finds(holes, material):
    region = _design(holes)
    near = _found(region, material)
    with everywhere():
        whole = _found(region, material)
    assert near == whole


@pytest.mark.parametrize("material", MATERIALS)
def test_repair_is_the_same(material):
    holes = [h for j in range(9) for h in _grid_row(j)]
    region = _design(holes)
    repair = material.model_copy(update={"repair": True})
    near = manufacturability(region, repair, SHEET, None, None, 0.02)
    with everywhere():
        whole = manufacturability(region, repair, SHEET, None, None, 0.02)
    assert near.changes  # there was something to repair
    assert near.region.polygon.wkb == whole.region.polygon.wkb
    assert near.changes == whole.changes
    assert [v.to_json() for v in near.violations] == [v.to_json() for v in whole.violations]


def _grid_row(j: int) -> list:
    """A row of discs whose webs run from 0.5 mm to 0.12 mm."""
    return [("disc", 12 + 3.4 * i, 12 + 3.4 * j, 1.45 + 0.01 * (i + j)) for i in range(11)]


def test_a_neck_between_two_wide_parts_is_still_a_bridge():
    # two squares of paper joined by a 0.4 mm neck: the erosion is two pieces
    paper = shapely.union_all([box(0, 0, 10, 10), box(20, 0, 30, 10), box(10, 4.8, 20, 5.2)])
    region = as_region(paper, 0.02)
    found = rules.bridges(region.polygon, Material(min_bridge=1.0), SHEET, "error", "shapely")
    assert [v.kind for v in found] == ["neck"]
    assert found[0].width == pytest.approx(0.4, abs=1e-3)
