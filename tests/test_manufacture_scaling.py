"""The manufacturability rules on designs with many holes: offsets worked out ring by ring
(measure.buffer_rings, used above measure.RINGS rings) measure what one buffer of the whole
shape measures, and the local unions equal one union."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture import measure
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import as_region, overlapping_groups

SHEET = Sheet(120, 120, 2)


def lattice(n: int = 24, seed: int = 3):
    """A card with n x n holes on a 4 mm grid: round and square, jittered so that some webs
    are thinner than the limits, some holes too small, two pairs nearly touching."""
    rng = np.random.default_rng(seed)
    holes = []
    for i in range(n):
        for j in range(n):
            c = (6 + i * 4.0 + rng.uniform(-0.3, 0.3), 6 + j * 4.0 + rng.uniform(-0.3, 0.3))
            if (i + j) % 7 == 0:
                s = rng.uniform(0.2, 1.6)
                holes.append(box(c[0] - s, c[1] - s, c[0] + s, c[1] + s))
            else:
                holes.append(Point(c).buffer(rng.uniform(1.2, 1.9), quad_segs=8))
    card = box(2, 2, 4 * n + 8, 4 * n + 8)
    return as_region(card.difference(shapely.union_all(holes)))


@pytest.fixture(scope="module")
def design():
    region = lattice()
    assert len(region.polygon.interiors) > measure.RINGS  # the ring-by-ring path is taken
    return region


def _same_shape(a, b, tol: float) -> None:
    assert a.is_valid and b.is_valid
    assert abs(a.area - b.area) <= tol * max(b.area, 1.0)
    assert shapely.symmetric_difference(a, b).area <= tol * max(b.area, 1.0)
    assert len(measure.polygons_of(a)) == len(measure.polygons_of(b))
    ha = sum(len(p.interiors) for p in measure.polygons_of(a))
    hb = sum(len(p.interiors) for p in measure.polygons_of(b))
    assert ha == hb


@pytest.mark.parametrize("delta", [-0.25, -0.6, 0.25, 0.8])
def test_buffer_rings_is_the_buffer_of_the_whole(design, delta):
    poly = design.polygon
    ours = measure.buffer_rings(poly, delta, measure.QUAD_SEGS)
    whole = shapely.buffer(poly, delta, quad_segs=measure.QUAD_SEGS)
    _same_shape(ours, whole, 1e-6)
    # the precision grid of the design is kept, as GEOS's buffer keeps it
    assert shapely.get_precision(ours) == shapely.get_precision(poly)


@pytest.mark.parametrize("delta", [-0.3, 0.3])
def test_buffer_rings_of_many_separate_polygons(design, delta):
    # the cut area of the hole rule: every hole, and the outside, as separate polygons
    cut = measure.cut_area(design.polygon, 2.0)
    ours = measure.buffer_rings(cut, delta, measure.QUAD_SEGS)
    _same_shape(ours, shapely.buffer(cut, delta, quad_segs=measure.QUAD_SEGS), 1e-6)


def test_union_local_is_the_union():
    rng = np.random.default_rng(1)
    discs = [Point(rng.uniform(0, 50, 2)).buffer(rng.uniform(0.5, 3)) for _ in range(400)]
    ours = measure.union_local(discs)
    whole = shapely.union_all(discs)
    _same_shape(ours, whole, 1e-9)
    assert measure.union_local([]).is_empty


def test_overlapping_groups_number_by_first_part():
    # parts 0, 3 and 2 overlap in a chain (0 and 2 do not meet), 4 and 5 overlap
    xs = {0: 0.0, 3: 0.5, 2: 1.2, 1: 10.0, 4: 20.0, 5: 20.5, 6: 30.0}
    parts = np.array([box(xs[k], 0, xs[k] + 1, 1) for k in range(7)], dtype=object)
    assert overlapping_groups(parts).tolist() == [0, 1, 0, 0, 2, 2, 3]


def _found(region, material):
    return [
        (v.rule, v.kind, round(v.width, 4), round(v.location[0], 3), round(v.location[1], 3))
        for v in check_manufacturable(region, material, SHEET)
    ]


def test_rules_measure_the_same_ring_by_ring(design, monkeypatch):
    """Every violation of the lattice found with one GEOS buffer per offset is found ring by
    ring too: the same rule, kind, width and place.

    Ring by ring finds one more here (of 133): a corner's tip 0.18 mm wide whose band of
    contact (2 eps wide, measure.thin_parts) the coarse closing of the thin parts pinches
    in two, so it counts as a loop; the two closings differ by 5e-5 mm² there.
    """
    material = Material(min_bridge=0.5, min_hole=0.6, min_strip=0.4, min_web=0.5)
    monkeypatch.setattr(measure, "RINGS", 10**9)
    whole = _found(design, material)
    monkeypatch.setattr(measure, "RINGS", 0)
    rings = _found(design, material)
    assert len(whole) > 100, "the lattice is built to break the rules in many places"
    assert {v[0] for v in whole} >= {"web", "hole"}
    assert set(whole) <= set(rings)
    extra = sorted(set(rings) - set(whole))
    assert len(extra) <= 0.01 * len(whole), extra
    assert all(v[:2] == ("strip", "loop") for v in extra), extra


def test_small_designs_measure_the_same_ring_by_ring(monkeypatch):
    """The thin neck and a notched card, where the pieces of the erosion are few: the ring by
    ring path (forced) agrees with one buffer."""
    material = Material()
    neck = box(0, 0, 20, 20).union(box(20, 9.8, 24, 10.1)).union(box(24, 0, 44, 20))
    notched = (
        box(0, 0, 30, 30).difference(box(10, -1, 10.3, 12)).difference(Point(20, 20).buffer(0.2))
    )
    holed = box(0, 0, 30, 30).difference(box(5, 5, 10, 10)).difference(box(10.2, 5, 15, 10))
    for geom in (neck, notched, holed):
        region = as_region(geom)
        monkeypatch.setattr(measure, "RINGS", 10**9)
        whole = _found(region, material)
        monkeypatch.setattr(measure, "RINGS", 0)
        assert _found(region, material) == whole
        assert whole
