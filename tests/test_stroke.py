"""Strokes: arc length, tangents and normals, SVG path data and Catmull-Rom splines."""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.motifs.stroke import (
    Stroke,
    catmull_rom,
    stroke_from_points,
    strokes_from_path,
)


def test_circle_from_arcs_has_the_right_length_and_normals():
    (ring,) = strokes_from_path("M 30 0 A 30 30 0 1 1 -30 0 A 30 30 0 1 1 30 0 Z", 0.01)
    assert ring.closed
    assert ring.length == pytest.approx(2 * math.pi * 30, rel=1e-3)
    u = np.linspace(0, ring.length, 37)
    pts, tang, norm = ring.frame(u)
    assert np.allclose(np.hypot(*pts.T), 30, atol=0.02)
    assert np.allclose(np.hypot(*tang.T), 1) and np.allclose(np.hypot(*norm.T), 1)
    assert np.allclose(np.sum(tang * norm, axis=1), 0, atol=1e-9)
    # the normal is radial (in or out, by the direction of travel) and the same all round
    radial = np.sum(norm * pts / 30, axis=1)
    assert np.allclose(np.abs(radial), 1, atol=1e-3) and np.ptp(np.sign(radial)) == 0


def test_normal_is_the_tangent_turned_left():
    (line,) = strokes_from_path("M 0 0 L 10 0", 0.05)
    _, tang, norm = line.frame(np.array([5.0]))
    assert np.allclose(tang, [[1, 0]]) and np.allclose(norm, [[0, 1]])


def test_subpaths_are_separate_strokes_and_z_closes():
    strokes = strokes_from_path("M 0 0 L 10 0 M 0 5 L 10 5 L 10 15 Z", 0.05)
    assert [s.closed for s in strokes] == [False, True]
    assert strokes[1].length == pytest.approx(10 + 10 + math.hypot(10, 10))


def test_curves_are_flattened_within_tolerance():
    (c,) = strokes_from_path("M 0 0 C 0 40 60 40 60 0", 0.02)
    from svgelements import Path

    exact = Path("M 0 0 C 0 40 60 40 60 0")
    t = np.linspace(0, 1, 400)
    truth = np.asarray(list(exact.segments())[1].npoint(t))
    import shapely

    line = shapely.LineString(c.points)
    assert max(line.distance(shapely.Point(p)) for p in truth) <= 0.02 + 1e-9


def test_catmull_rom_passes_through_its_points():
    pts = [[0, 0], [10, 8], [25, -3], [40, 6]]
    curve = catmull_rom(pts, closed=False, tolerance=0.01)
    for p in pts:
        assert np.min(np.hypot(*(curve - p).T)) < 1e-9


def test_open_stroke_continues_straight_past_its_ends():
    s = stroke_from_points([[0, 0], [10, 0]], smooth=False, closed=False, tolerance=0.05)
    pts, _, _ = s.frame(np.array([-3.0, 13.0]))
    assert np.allclose(pts, [[-3, 0], [13, 0]])


def test_refined_keeps_the_shape_and_shortens_segments():
    s = stroke_from_points([[0, 0], [10, 0], [10, 10]], smooth=False, closed=False, tolerance=0.05)
    r = s.refined(0.5)
    assert r.length == pytest.approx(s.length)
    assert np.max(np.diff(r.s)) <= 0.5 + 1e-12


def _refined_one_by_one(s: Stroke, max_step: float) -> Stroke:
    """Stroke.refined as it was written, one segment at a time (the reference)."""
    seg = np.hypot(*np.diff(s.points, axis=0).T)
    parts = [s.points[:1]]
    for i, n in enumerate(np.maximum(1, np.ceil(seg / max_step)).astype(int)):
        f = np.arange(1, n + 1)[:, None] / n
        parts.append(s.points[i] + f * (s.points[i + 1] - s.points[i]))
    return Stroke(np.concatenate(parts), s.closed)


@pytest.mark.parametrize("seed", range(6))
def test_refined_in_bulk_is_the_one_by_one_floats(seed):
    rng = np.random.default_rng(seed)
    for k in range(30):
        pts = rng.random((int(rng.integers(2, 40)), 2)) * 100 * rng.random()
        s = Stroke(pts, closed=bool(k % 2))
        for step in (0.01, 0.3, 5.0, 1e3):
            got, want = s.refined(step), _refined_one_by_one(s, step)
            assert got.points.tobytes() == want.points.tobytes() and got.closed == want.closed


def test_a_stroke_needs_two_points():
    with pytest.raises(ValueError):
        Stroke(np.array([[1.0, 1.0], [1.0, 1.0]]))


coords = st.floats(-100, 100, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(coords, coords), min_size=2, max_size=8), st.floats(0, 1))
def test_frame_lies_on_the_polyline_at_its_arc_length(points, f):
    pts = np.array(points)
    keep = np.concatenate([[True], np.hypot(*np.diff(pts, axis=0).T) > 1e-3])
    if keep.sum() < 2:
        return
    s = Stroke(pts[keep])
    u = f * s.length
    (p,), (t,), (n,) = s.frame(np.array([u]))
    # the point is at distance u along the polyline: walk it
    i = max(np.searchsorted(s.s, u, side="right") - 1, 0)
    i = min(i, len(s.s) - 2)
    d = s.points[i + 1] - s.points[i]
    expect = s.points[i] + (u - s.s[i]) / np.hypot(*d) * d
    assert np.allclose(p, expect, atol=1e-6)
    assert math.isclose(np.hypot(*t), 1, rel_tol=1e-9) and abs(float(t @ n)) < 1e-9
    assert np.allclose(s.map(np.array([u]), np.array([0.0])), [p])
