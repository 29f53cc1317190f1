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


CROSSING = (
    "POLYGON ((205.6947 147.3891, 205.9727 147.5377, 206.2164 147.7377, 206.4164 147.9815, "
    "206.5651 148.2595, 206.6566 148.5612, 206.6875 148.875, 206.6566 149.1887, 206.5651 "
    "149.4904, 206.4164 149.7685, 206.2164 150.0122, 205.9727 150.2122, 205.6947 150.3608, "
    "205.42 150.4441, 205.42 151.3764, 205.4427 151.3833, 205.7356 151.5399, 205.9924 "
    "151.7506, 206.2031 152.0074, 206.3597 152.3003, 206.4561 152.6182, 206.4887 152.9488, "
    "206.4561 153.2793, 206.4286 153.37, 207.4817 153.37, 207.4816 153.3698, 207.4524 "
    "153.074, 207.4816 152.7782, 207.5678 152.4937, 207.708 152.2316, 207.8965 152.0018, "
    "208.1263 151.8132, 208.3884 151.6731, 208.6729 151.5868, 208.9687 151.5577, 209.2645 "
    "151.5868, 209.549 151.6731, 209.8111 151.8132, 210.0409 152.0018, 210.2294 152.2316, "
    "210.3696 152.4937, 210.4558 152.7782, 210.485 153.074, 210.4558 153.3698, 210.4557 "
    "153.37, 211.42 153.37, 211.42 149.9358, 211.324 149.7562, 211.2336 149.458, 211.203 "
    "149.1478, 211.2336 148.8377, 211.324 148.5395, 211.42 148.3599, 211.42 147.37, 205.6317 "
    "147.37, 205.6947 147.3891), (208.4378 147.4971, 208.7167 147.4125, 209.0067 147.384, "
    "209.2967 147.4125, 209.5755 147.4971, 209.8325 147.6345, 210.0578 147.8193, 210.2426 "
    "148.0446, 210.38 148.3016, 210.4646 148.5804, 210.4931 148.8704, 210.4646 149.1604, "
    "210.38 149.4393, 210.2426 149.6963, 210.0578 149.9215, 209.8325 150.1064, 209.5755 "
    "150.2437, 209.2967 150.3283, 209.0067 150.3569, 208.7167 150.3283, 208.4378 150.2437, "
    "208.1809 150.1064, 207.9556 149.9215, 207.7707 149.6963, 207.6334 149.4393, 207.5488 "
    "149.1604, 207.5202 148.8704, 207.5488 148.5804, 207.6334 148.3016, 207.7707 148.0446, "
    "207.9556 147.8193, 208.1809 147.6345, 208.4378 147.4971))"
)
"""A 6 mm window of bench/manufacture.py's large design, around a neck whose buffer by 2r
GEOS makes crossing itself: clipping the sides to it raised "side location conflict"."""


def test_a_part_whose_buffer_crosses_itself_is_measured():
    region = as_region(shapely.from_wkt(CROSSING))
    found = rules.bridges(region.polygon, Material(min_bridge=1.28), SHEET, "error", "shapely")
    assert found and all(0 < v.width < 1.28 for v in found)
