"""Cut planning: nesting at any depth, inner first, travel, start vertices, cut area, estimate."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, Polygon, box

from papercut_compiler.cutplan import Cut
from papercut_compiler.devices.knife import tool_travel
from papercut_compiler.devices.settings import Machine
from papercut_compiler.plan import (
    CutAreaError,
    estimate_seconds,
    nesting,
    plan_cuts,
    plan_paths,
    travel_of,
)
from papercut_compiler.regions import as_region


def square(x, y, s):
    return np.array([[x, y], [x + s, y], [x + s, y + s], [x, y + s]], dtype=float)


def same_ring(a: np.ndarray, b: np.ndarray) -> bool:
    """Same closed ring up to start vertex and direction."""
    if len(a) != len(b):
        return False
    for cand in (b, b[::-1]):
        for k in range(len(b)):
            if np.allclose(np.roll(cand, -k, axis=0), a):
                return True
    return False


def test_nesting_islands_in_holes_in_outlines():
    rings = [
        square(30, 30, 10),  # island in the big hole
        square(0, 0, 100),  # outline A
        square(20, 20, 40),  # hole in A
        square(200, 0, 50),  # outline B
        square(210, 10, 10),  # hole in B
        square(33, 33, 2),  # hole in the island: depth 3
    ]
    parent, depth = nesting(rings)
    assert parent.tolist() == [2, -1, 1, -1, 3, 0]
    assert depth.tolist() == [2, 0, 1, 0, 1, 3]


def test_plan_orders_inner_first_at_any_depth():
    rings = [square(0, 0, 100), square(20, 20, 40), square(30, 30, 10), square(33, 33, 2)]
    plan = plan_paths(rings, (120, 120), Machine().settings())
    order = [c.source for c in plan.cuts]
    assert order == [3, 2, 1, 0]
    assert [c.role for c in plan.cuts] == ["hole", "island", "hole", "outline"]
    for k, c in enumerate(plan.cuts):
        assert c.parent == -1 or c.parent > k


def test_region_plan_holes_then_outline_every_ring_once():
    disc = Point(60, 50).buffer(40, quad_segs=16)
    holes = [Point(40 + 15 * i, 50 + 10 * (i % 2)).buffer(4, quad_segs=4) for i in range(4)]
    region = as_region(
        disc.difference(holes[0]).difference(holes[1]).difference(holes[2]).difference(holes[3])
    )
    plan = plan_cuts(region, (150, 100))
    assert [c.role for c in plan.cuts] == ["hole"] * 4 + ["outline"]
    rings = [np.asarray(r.coords)[:-1] for r in region.polygon.interiors]
    for c in plan.cuts[:4]:
        assert sum(same_ring(c.points, r) for r in rings) == 1
    assert same_ring(plan.cuts[-1].points, np.asarray(region.polygon.exterior.coords)[:-1])
    assert plan.travel == pytest.approx(
        tool_travel(list(plan.cuts), Machine().settings(), np.zeros(2))
    )


def test_start_vertex_is_the_nearest_one():
    # One hole whose given start is far from home: the plan enters at the corner nearest home.
    hole = np.roll(square(10, 10, 20), 2, axis=0)  # starts at (30, 30)
    plan = plan_paths([square(0, 0, 50), hole], (60, 60), Machine().settings())
    assert plan.cuts[0].points[0].tolist() == [10.0, 10.0]


def test_travel_beats_design_order_on_a_grid():
    rng = np.random.default_rng(1)
    rings = [square(0, 0, 210)]
    cells = [(i, j) for i in range(20) for j in range(20)]
    rng.shuffle(cells)
    rings += [
        np.roll(square(5 + 10 * i, 5 + 10 * j, 5), int(rng.integers(4)), axis=0) for i, j in cells
    ]
    plan = plan_paths(rings, (220, 220), Machine().settings())
    assert plan.travel < 0.2 * plan.notes["travel_design_order_mm"]
    design = plan_paths(rings, (220, 220), Machine(order="design").settings())
    assert [c.source for c in design.cuts] == list(range(1, len(rings))) + [0]


def test_roller_weight_moves_travel_off_the_roller_axis():
    rings = [square(0, 0, 300)] + [
        square(10 + 20 * i, 10 + 40 * j, 4) for i in range(14) for j in range(7)
    ]

    def roller_travel(plan):  # generic-hpgl rolls along x
        starts = np.array([c.points[0] for c in plan.cuts])
        hops = np.diff(np.vstack([[0, 0], starts, [0, 0]]), axis=0)
        return float(np.abs(hops[:, 0]).sum())

    flat = plan_paths(rings, (310, 310), Machine().settings())
    heavy = plan_paths(rings, (310, 310), Machine(roller_weight=5).settings())
    assert roller_travel(heavy) < roller_travel(flat)


def test_cut_area_error_says_by_how_much():
    region = as_region(box(10, 10, 690, 100))
    with pytest.raises(CutAreaError, match=r"width 700 mm exceeds it by 100 mm"):
        plan_cuts(region, (700, 200), Machine())
    with pytest.raises(CutAreaError, match="outside the 100 x 100 mm sheet"):
        plan_cuts(as_region(box(-5, 10, 50, 50)), (100, 100), Machine())


def test_estimate_in_notes():
    region = as_region(box(10, 10, 60, 40).difference(box(20, 20, 30, 30)))
    machine = Machine(passes=2, speed=5)
    plan = plan_cuts(region, (100, 80), machine)
    s = machine.settings()
    cut_mm = 2 * (plan.cut_length + 2 * s.overcut)
    assert plan.notes["blade_down_mm"] == pytest.approx(cut_mm, abs=1e-3)
    expected = estimate_seconds(cut_mm, plan.travel, 4, s)
    assert plan.notes["estimated_seconds"] == pytest.approx(expected, abs=0.05)
    assert plan.notes["speed_mm_s"] == 50.0


def test_upper_left_origin_starts_travel_there():
    region = as_region(box(10, 10, 60, 40))
    plan = plan_cuts(region, (100, 80), Machine(profile="silhouette-gpgl"))
    assert plan.home == (0.0, 80.0)
    assert plan.cuts[0].points[0].tolist() == [10.0, 40.0]


@st.composite
def nested_squares(draw):
    """Squares on a grid, some with a smaller square inside, shuffled, all in an outline."""
    n = draw(st.integers(1, 25))
    cells = draw(
        st.lists(
            st.tuples(st.integers(0, 9), st.integers(0, 9)), min_size=n, max_size=n, unique=True
        )
    )
    rings = [square(0, 0, 110)]
    for i, j in cells:
        rings.append(np.roll(square(5 + 10 * i, 5 + 10 * j, 8), draw(st.integers(0, 3)), axis=0))
        if draw(st.booleans()):
            rings.append(square(7 + 10 * i, 7 + 10 * j, 3))
    perm = draw(st.permutations(range(len(rings))))
    return [rings[k] for k in perm]


@settings(max_examples=40, deadline=None)
@given(nested_squares(), st.sampled_from([1.0, 3.0]), st.sampled_from([0.0, 1.0]))
def test_plan_is_a_permutation_inner_first(rings, weight, overcut):
    machine = Machine(roller_weight=weight, overcut=overcut)
    plan = plan_paths(rings, (120, 120), machine.settings())
    assert sorted(c.source for c in plan.cuts) == list(range(len(rings)))
    pos = {c.source: k for k, c in enumerate(plan.cuts)}
    parent, _ = nesting(rings)
    for i, p in enumerate(parent):
        if p >= 0:
            assert pos[i] < pos[int(p)]
    for c in plan.cuts:
        assert same_ring(c.points, rings[c.source])
    assert plan.cuts[-1].role == "outline"
    assert plan.travel == pytest.approx(
        tool_travel(list(plan.cuts), machine.settings(), np.zeros(2))
    )
    if overcut == 0:  # the knife comes up where it went down
        assert plan.travel == pytest.approx(travel_of(plan.cuts, np.zeros(2)))


def test_polygon_with_touching_holes_plans():
    outline = Polygon([(0, 0), (50, 0), (50, 50), (0, 50)])
    region = as_region(outline.difference(box(10, 10, 20, 20)).difference(box(20, 20, 30, 30)))
    plan = plan_cuts(region, (60, 60))
    assert [c.role for c in plan.cuts] == ["hole", "hole", "outline"]


def test_direction_chosen_so_the_overcut_ends_near_the_next_start():
    from papercut_compiler.devices.knife import _flip, exit_and_hops

    left, right = square(10, 10, 10), square(40, 10, 10)
    s = Machine(overcut=2, blade_offset=0).settings()
    plan = plan_paths([square(0, 0, 60), left, right], (70, 70), s)
    for k in range(2):
        cut, nxt = plan.cuts[k], plan.cuts[k + 1].points[0]
        chosen, _ = exit_and_hops(cut, s)
        other, _ = exit_and_hops(Cut(_flip(cut.points)), s)
        assert np.hypot(*(chosen - nxt)) <= np.hypot(*(other - nxt))
        assert np.hypot(*(chosen - cut.points[0])) == pytest.approx(2)


def test_passes_and_reversal_in_tool_travel():
    ring = square(10, 10, 10)
    cut = plan_paths([ring], (40, 40), Machine(overcut=1).settings()).cuts[0]
    home = np.zeros(2)
    start = cut.points[0]
    d0 = float(np.hypot(*start))
    two = Machine(overcut=1, passes=2).settings()
    from papercut_compiler.devices.knife import exit_and_hops

    end, hops = exit_and_hops(cut, two)
    assert hops == pytest.approx(1.0)  # back from the overcut's end to the start
    assert tool_travel([cut], two, home) == pytest.approx(d0 + 1.0 + float(np.hypot(*end)))
    back = Machine(overcut=1, passes=2, reverse_passes=True).settings()
    assert tool_travel([cut], back, home) == pytest.approx(2 * d0)  # pass 2 ends where 1 began
