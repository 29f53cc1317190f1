"""Motifs along strokes: the built-in library, placement on the stroke, bending, seeds, the leaf."""

from __future__ import annotations

import math
import typing
from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from pydantic import ValidationError

from papercut_compiler.context import EvalContext, Sheet
from papercut_compiler.errors import SceneError
from papercut_compiler.motifs import node as leaf
from papercut_compiler.motifs.library import BUILTIN, builtin_motif
from papercut_compiler.motifs.placement import (
    Placement,
    bend,
    centres,
    motif_from_path,
    motif_from_svg,
    motifs_along,
    poses,
)
from papercut_compiler.motifs.stroke import stroke_from_points, strokes_from_path
from papercut_compiler.regions import Pattern, Pieces, polygons_of
from papercut_compiler.source import PositionMap

TOL = 0.02
CIRCLE = "M 40 0 A 40 40 0 1 1 -40 0 A 40 40 0 1 1 40 0 Z"


def ctx(base: Path = Path(".")) -> EvalContext:
    return EvalContext(Sheet(200.0, 200.0, 5.0), 0.05, base, PositionMap("t.yaml"))


def evaluate(base: Path = Path("."), **fields):
    node = leaf.Motifs.model_validate({"kind": "motifs", **fields})
    return leaf.motifs(node, ctx(base))


@pytest.mark.parametrize("name", sorted(BUILTIN))
def test_builtin_motifs_are_clean_shapes_in_the_unit_frame(name):
    m = builtin_motif(name)
    assert m.is_valid and m.geom_type == "Polygon" and m.area > 0.05
    x0, y0, x1, y1 = m.bounds
    assert y1 - y0 == pytest.approx(1.0)
    assert (x0 + x1) / 2 == pytest.approx(0, abs=1e-9) and (y0 + y1) / 2 == pytest.approx(
        0, abs=1e-9
    )


def test_schema_names_every_builtin_motif():
    assert set(typing.get_args(leaf.MotifName)) == set(BUILTIN)


def test_motif_centres_follow_a_circular_stroke_with_offset():
    (ring,) = strokes_from_path(CIRCLE, TOL)
    p = Placement(size=4.0, count=12, offset=5.0)
    dot = builtin_motif("dot")
    placed = poses(ring, dot, p, np.random.default_rng(0))
    s = np.array([q.s for q in placed])
    assert np.allclose(np.diff(s), ring.length / 12)
    pts, _, n = ring.frame(s)
    radii = []
    for q, at, normal in zip(placed, pts, n, strict=True):
        c = bend(ring, dot, q, p, TOL).centroid
        assert np.hypot(c.x - (at + 5 * normal)[0], c.y - (at + 5 * normal)[1]) < 0.05
        radii.append(math.hypot(c.x, c.y))
    # sweep-flag 1 arcs run anticlockwise in y-up coordinates: the left normal points in
    assert np.allclose(radii, 35, atol=0.05)


def test_rigid_motifs_are_turned_to_the_tangent():
    (wave,) = strokes_from_path("M 0 0 C 30 30 60 -30 90 0", TOL)
    tooth = builtin_motif("sawtooth")
    p = Placement(size=10.0, spacing=12.0, deform=False)
    tip_local = np.array([0.03, 0.5]) / (tooth.bounds[3] - tooth.bounds[1])
    for q in poses(wave, tooth, p, np.random.default_rng(0)):
        g = bend(wave, tooth, q, p, TOL)
        (at,), (t,), (n,) = wave.frame(np.array([q.s]))
        tip = at + 10 * tip_local[0] * t + 10 * tip_local[1] * n
        verts = shapely.get_coordinates(g)
        assert np.min(np.hypot(*(verts - tip).T)) < 1e-6


def test_bent_band_on_a_circle_is_an_annular_sector():
    (ring,) = strokes_from_path(CIRCLE, TOL)
    band = builtin_motif("band")
    p = Placement(size=6.0, stretch=5.0, count=4)
    g = motifs_along([ring], band, p, 0, TOL)
    r = np.hypot(*shapely.get_coordinates(g).T)
    assert r.min() == pytest.approx(37, abs=TOL) and r.max() == pytest.approx(43, abs=TOL)
    # an annular sector of the band's length on the centre line has the band's area
    assert g.area == pytest.approx(4 * 6 * 30, rel=2e-3)


def test_fit_stretch_lays_one_motif_along_the_whole_stroke():
    (line,) = strokes_from_path("M 0 0 L 50 0", TOL)
    g = motifs_along([line], builtin_motif("band"), Placement(size=4.0, fit="stretch"), 0, TOL)
    assert g.bounds == pytest.approx((0, -2, 50, 2))


def test_alternate_mirrors_every_other_motif_across_the_stroke():
    (line,) = strokes_from_path("M 0 0 L 100 0", TOL)
    p = Placement(size=8.0, spacing=10.0, offset=3.0, alternate=True)
    petal = builtin_motif("petal")
    ys = [
        bend(line, petal, q, p, TOL).centroid.y
        for q in poses(line, petal, p, np.random.default_rng(0))
    ]
    assert all((y > 0) == (i % 2 == 0) for i, y in enumerate(ys))


def test_same_seed_gives_the_same_bytes_and_another_seed_does_not():
    strokes = strokes_from_path("M 0 0 C 40 40 80 -40 120 0", TOL)
    p = Placement(size=8.0, spacing=9.0, size_jitter=0.3, angle_jitter=20, spacing_jitter=0.2)
    a = motifs_along(strokes, builtin_motif("fire"), p, 7, TOL)
    b = motifs_along(strokes, builtin_motif("fire"), p, 7, TOL)
    c = motifs_along(strokes, builtin_motif("fire"), p, 8, TOL)
    assert shapely.to_wkb(a) == shapely.to_wkb(b)
    assert shapely.to_wkb(a) != shapely.to_wkb(c)


@settings(max_examples=50, deadline=None)
@given(
    st.floats(0, 0.9),
    st.floats(0, 180),
    st.integers(0, 2**32 - 1),
)
def test_jitter_stays_within_its_bounds(size_jitter, angle_jitter, seed):
    (line,) = strokes_from_path("M 0 0 L 200 0", TOL)
    p = Placement(
        size=5.0, spacing=6.0, angle=10.0, size_jitter=size_jitter, angle_jitter=angle_jitter
    )
    for q in poses(line, builtin_motif("petal"), p, np.random.default_rng(seed)):
        assert 5.0 * (1 - size_jitter) - 1e-9 <= q.sy <= 5.0 * (1 + size_jitter) + 1e-9
        assert abs(q.angle - 10.0) <= angle_jitter + 1e-9


@settings(max_examples=100, deadline=None)
@given(st.floats(1, 500), st.floats(0.1, 50), st.floats(0.1, 50))
def test_open_rows_are_centred_evenly_spaced_and_on_the_stroke(length, item, spacing):
    c = centres(length, False, item, spacing, None)
    assert c[0] == pytest.approx(length - c[-1])
    if len(c) > 1:
        assert np.allclose(np.diff(c), spacing)
        assert c[0] >= item / 2 - 1e-6
    assert len(c) == math.floor(max(length - item, 0) / spacing + 1e-9) + 1


@settings(max_examples=60, deadline=None)
@given(st.floats(1, 500), st.integers(1, 200))
def test_closed_rings_close_evenly(length, count):
    c = centres(length, True, 1.0, None, count)
    gaps = np.diff(np.concatenate([c, [c[0] + length]]))
    assert np.allclose(gaps, length / count)


def test_user_motif_from_path_data_keeps_its_hole():
    m = motif_from_path("M 0 0 L 10 0 L 10 10 L 0 10 Z M 3 3 L 7 3 L 7 7 L 3 7 Z", 8.0, 0.05)
    (poly,) = polygons_of(m)
    assert len(poly.interiors) == 1 and m.area == pytest.approx(0.84)
    assert m.bounds == pytest.approx((-0.5, -0.5, 0.5, 0.5))


def test_user_motif_from_an_svg_file_is_flipped_to_y_up(tmp_path):
    svg = tmp_path / "m.svg"
    svg.write_text(
        '<svg xmlns="http://www.w3.org/2000/svg" viewBox="0 0 20 20">'
        '<path d="M 10 0 L 20 20 L 0 20 Z"/><circle cx="10" cy="22" r="2"/></svg>'
    )
    m = motif_from_svg(str(svg), 8.0, 0.05)
    assert m.bounds[3] - m.bounds[1] == pytest.approx(1.0)
    # the triangle's apex is at the top of the SVG (y = 0, y down): at the top of the frame
    top = shapely.get_coordinates(m)[np.argmax(shapely.get_coordinates(m)[:, 1])]
    assert top[1] == pytest.approx(0.5) and top[0] == pytest.approx(0.0, abs=1e-9)


def test_leaf_gives_holes_by_default_and_paper_on_request():
    holes = evaluate(stroke="M 20 100 L 180 100", motif="petal", size=10, count=8)
    assert isinstance(holes, Pattern) and len(holes.geometry.geoms) == 8
    paper = evaluate(
        stroke="M 20 100 L 180 100", motif="petal", size=10, count=8, **{"as": "paper"}
    )
    assert isinstance(paper, Pieces) and paper.pieces == 8


def test_leaf_points_at_and_scale_transform_the_stroke():
    v = evaluate(
        points=[[0, 0], [10, 0]],
        smooth=False,
        motif="band",
        fit="stretch",
        size=2,
        scale=3,
        at=[50, 60],
    )
    assert v.geometry.bounds == pytest.approx((50, 59, 80, 61))


def test_leaf_same_seed_same_bytes():
    fields = dict(
        stroke="M 20 20 C 80 180 120 20 180 180",
        motif="crescent",
        size=9,
        spacing=5,
        size_jitter=0.4,
        angle_jitter=15,
        seed=3,
    )
    assert shapely.to_wkb(evaluate(**fields).geometry) == shapely.to_wkb(
        evaluate(**fields).geometry
    )


def test_leaf_reads_a_motif_file_relative_to_the_scene(tmp_path):
    (tmp_path / "leaf.svg").write_text(
        '<svg xmlns="http://www.w3.org/2000/svg"><ellipse cx="5" cy="5" rx="2" ry="5"/></svg>'
    )
    v = evaluate(tmp_path, stroke="M 20 100 L 180 100", motif_file="leaf.svg", size=10, count=5)
    assert len(v.geometry.geoms) == 5
    with pytest.raises(SceneError, match="does not exist"):
        evaluate(tmp_path, stroke="M 20 100 L 180 100", motif_file="nope.svg")


@pytest.mark.parametrize(
    "fields",
    [
        dict(stroke="M 0 0 L 1 1", points=[[0, 0], [1, 1]]),
        dict(points=[[0, 0], [1, 1]], motif="petal", motif_path="M 0 0 L 1 0 L 1 1 Z"),
        dict(points=[[0, 0], [1, 1]], spacing=3, count=2),
        dict(points=[[0, 0], [1, 1]], motif="moon"),
        dict(points=[[0, 0], [1, 1]], size_jitter=2),
    ],
)
def test_leaf_rejects_contradictory_or_unknown_fields(fields):
    with pytest.raises(ValidationError):
        leaf.Motifs.model_validate({"kind": "motifs", **fields})


def test_leaf_reports_bad_path_data_as_a_scene_error():
    with pytest.raises(SceneError, match="stroke"):
        evaluate(stroke="M 0 0 L 10 Q")


def test_a_500_motif_stroke_is_one_pattern_of_500_holes():
    (wave,) = strokes_from_path("M 0 0 C 300 200 600 -200 900 0", 0.05)
    s = stroke_from_points([[0, 0], [900, 0]], smooth=False, closed=False, tolerance=0.05)
    assert wave.length > s.length
    g = motifs_along([wave], builtin_motif("crescent"), Placement(size=6.0, count=500), 0, 0.05)
    assert len(polygons_of(g)) == 500


def test_min_width_rounds_sharp_tips_so_every_part_is_that_wide():
    (line,) = strokes_from_path("M 0 0 L 60 0", TOL)
    sharp = motifs_along(
        [line], builtin_motif("sawtooth"), Placement(size=10.0, spacing=6.0), 0, TOL
    )
    blunt = motifs_along(
        [line], builtin_motif("sawtooth"), Placement(size=10.0, spacing=6.0, min_width=1.0), 0, TOL
    )
    assert len(polygons_of(blunt)) == len(polygons_of(sharp))
    # opening by a disc 1 mm wide leaves the blunted teeth as they are, not the sharp ones
    r = 0.5 - TOL
    opened = blunt.buffer(-r, quad_segs=32).buffer(r, quad_segs=32)
    assert blunt.symmetric_difference(opened).area < 1e-3 * blunt.area
    opened_sharp = sharp.buffer(-r, quad_segs=32).buffer(r, quad_segs=32)
    assert sharp.symmetric_difference(opened_sharp).area > 0.01 * sharp.area


@settings(max_examples=25, deadline=None)
@given(
    st.sampled_from(sorted(BUILTIN)),
    st.floats(2, 20),
    st.floats(-45, 45),
    st.floats(-5, 5),
)
def test_bending_along_a_straight_stroke_is_rigid_placement(name, size, angle, offset):
    (line,) = strokes_from_path("M 10 20 L 110 70", TOL)
    m = builtin_motif(name)
    p = Placement(size=size, count=3, angle=angle, offset=offset)
    bent = motifs_along([line], m, p, 0, TOL)
    rigid = motifs_along([line], m, Placement(**{**p.__dict__, "deform": False}), 0, TOL)
    assert bent.symmetric_difference(rigid).area <= 1e-3 * rigid.area + 1e-6
