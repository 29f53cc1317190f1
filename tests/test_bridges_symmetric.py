"""The symmetric bridge planner's shortcuts give the answers of the plain way (seeded, bounded):
an orbit's slit tests left to its end, and the symmetry search's `dwithin` test of points."""

from __future__ import annotations

import random

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely import affinity
from shapely.geometry import Point

from papercut_compiler.bridge import solve
from papercut_compiler.bridge.paper import PaperIndex
from papercut_compiler.bridge.solve import Options, plan_bridges
from papercut_compiler.bridge.symmetry import _mirror, _rotation, apply, lands_on
from papercut_compiler.regions import polygons_of

SEEDS = [6, 7, 10, 14]
"""Designs of `rosette` for the plan test: orbits refused for their clearance (7), slits that
refuse bridges in cyclic (6, 10) and asymmetric (14) plans."""


def rosette(seed: int) -> tuple[list, Options]:
    """A round sheet with `order` holes about its centre, each holding a seed (maybe off its
    hole's mirror line, nearly touching its side), and an eye in the middle whose pupil has
    `order` bumps: orbits collide (a bridge between two bumps comes close to its mirror
    image) and bridges leave slits. Drawn from `seed`."""
    rng = random.Random(seed)
    order = rng.randint(3, 10)
    hole = rng.uniform(4.0, 9.0)
    seed_r = rng.uniform(0.35, 0.7) * hole
    at = rng.uniform(20.0, 30.0)
    shift = rng.uniform(-0.45, 0.45) * (hole - seed_r)
    side = rng.choice([0.0, 0.0, 0.9, 0.97]) * (hole - seed_r)
    eye = rng.uniform(10.0, 14.0)
    pupil = eye - rng.uniform(1.5, 4.0)
    bump = rng.uniform(0.5, 3.0)

    def turned(g, k: float):
        return affinity.rotate(g, 360 * k / order, origin=(50, 50))

    holes = [turned(Point(50, 50 + at).buffer(hole), k) for k in range(order)]
    seeds = [turned(Point(50 + side, 50 + at + shift).buffer(seed_r), k) for k in range(order)]
    bumps = [turned(Point(50, 50 + pupil - bump / 2).buffer(bump), k + 0.5) for k in range(order)]
    island = shapely.union_all([Point(50, 50).buffer(pupil - bump, quad_segs=24), *bumps])
    cut = shapely.union_all([*holes, Point(50, 50).buffer(eye, quad_segs=24)])
    sheet = Point(50, 50).buffer(45, quad_segs=24)
    paper = shapely.union_all([sheet.difference(cut), *seeds, island])
    options = Options(
        width=rng.choice([0.8, 1.2, 1.5, 2.5]),
        clearance=rng.choice([0.6, 1.0, 1.8]),
        symmetric=rng.random() < 0.7,
    )
    return polygons_of(paper), options


def _summary(plan) -> tuple:
    return (
        plan.symmetry,
        [shapely.to_wkb(b.polygon) for b in plan.bridges],
        sorted(plan.refused.items()),
        [(s.piece, s.reason) for s in plan.stranded],
    )


@pytest.mark.parametrize("seed", SEEDS)
def test_an_orbit_testing_its_slits_last_plans_as_testing_them_in_turn(seed):
    pieces, options = rosette(seed)
    fast = _summary(plan_bridges(pieces, options))
    build = solve._Builder._build

    def at_once(self, c, defer):  # every slit tested in its build, as before
        got = build(self, c, False)
        return got if isinstance(got, str) else (got[0], None)

    solve._Builder._build = at_once
    try:
        slow = _summary(plan_bridges(pieces, options))
    finally:
        solve._Builder._build = build
    assert fast == slow


@settings(derandomize=True, max_examples=30, deadline=None)
@given(st.integers(0, 10_000), st.data())
def test_points_land_on_the_outlines_as_their_nearest_distances_say(seed, data):
    index = PaperIndex(rosette(seed)[0])
    # maps of the design's group (the sheet's 96-gon and the rosette share order 2 at least),
    # nudged by up to a degree, and arbitrary ones
    step = data.draw(st.integers(0, 7)) * 45.0
    angle = step + data.draw(st.sampled_from([0.0, 1e-5, 1e-3, 0.05, 1.0, 17.0]))
    m = (_mirror if data.draw(st.booleans()) else _rotation)(angle, (50.0, 50.0))
    tolerance = data.draw(st.sampled_from([0.005, 0.05, 0.2]))
    pts = apply(m, np.concatenate([index.seg_a, (index.seg_a + index.seg_b) / 2]))
    for sample in (pts, pts[:7], pts[::13]):
        _, dist = index.seg_tree.query_nearest(
            shapely.points(sample), return_distance=True, all_matches=False
        )
        assert lands_on(index, sample, tolerance) == bool(np.max(dist) <= tolerance)
