"""Bridges: a design that falls apart joined into one piece, checked by the manufacturability
code and by a raster piece count of our own; the node in scenes, its notes and errors."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest
import shapely
from conftest import need_tool, run_cli
from helpers import bridge_widths_ok, raster_pieces, write_scene
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import Point, box

from papercut_compiler.bridge.solve import Options, bridge_holes, plan_bridges
from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import as_region, polygons_of

WIDTH = 1.2
OPTIONS = Options(width=WIDTH, clearance=0.6)


def ring_with_island(cx, cy, outer, gap):
    """A sheet with a round hole and a round island inside it: two pieces."""
    sheet = box(cx - outer - 10, cy - outer - 10, cx + outer + 10, cy + outer + 10)
    return polygons_of(sheet.difference(Point(cx, cy).buffer(outer)).union(Point(cx, cy).buffer(outer - gap)))


def test_one_island_one_bridge_across_the_gap():
    pieces = ring_with_island(50, 50, 20, 3)
    plan = plan_bridges(pieces, OPTIONS)
    assert len(plan.bridges) == 1 and not plan.stranded
    b = plan.bridges[0]
    assert b.length == pytest.approx(3, abs=0.01)
    geom = plan.geometry()
    assert len(polygons_of(geom)) == 1 and raster_pieces(geom) == 1
    assert bridge_widths_ok(geom, WIDTH)
    # the whole design passes the default rules
    assert check_manufacturable(as_region(geom), Material(), Sheet(200, 200, 0)) == []


def test_the_bridge_is_a_rectangle_with_parallel_sides():
    plan = plan_bridges(ring_with_island(50, 50, 20, 3), OPTIONS)
    b = plan.bridges[0]
    # its paper is the width across everywhere along the gap
    d = np.subtract(b.b, b.a) / b.length
    n = np.array([-d[1], d[0]])
    for t in np.linspace(0.2, 0.8, 4):
        p = np.asarray(b.a) + t * b.length * d
        across = shapely.LineString([p - 2 * WIDTH * n, p + 2 * WIDTH * n]).intersection(b.polygon)
        assert across.length == pytest.approx(WIDTH, abs=1e-3)


def test_count_two_spreads_the_bridges_around_the_island():
    plan = plan_bridges(ring_with_island(50, 50, 20, 3), Options(width=WIDTH, clearance=0.6, count=2))
    assert len(plan.bridges) == 2
    a, b = (np.asarray(x.middle) for x in plan.bridges)
    assert np.hypot(*(a - b)) > 20  # on different sides of a 34 mm island


def test_angle_fixes_the_direction():
    plan = plan_bridges(ring_with_island(50, 50, 20, 3), Options(width=WIDTH, clearance=0.6, angle=90))
    assert len(plan.bridges) == 1
    assert plan.bridges[0].angle == pytest.approx(90, abs=1e-6)


def test_avoid_keeps_bridges_out_of_a_region():
    pieces = ring_with_island(50, 50, 20, 3)
    first = plan_bridges(pieces, OPTIONS).bridges[0]
    avoid = Point(first.middle).buffer(8)
    plan = plan_bridges(pieces, Options(width=WIDTH, clearance=0.6, avoid=avoid))
    assert len(plan.bridges) == 1 and not plan.bridges[0].polygon.intersects(avoid)


def test_an_island_narrower_than_the_bridge_is_stranded():
    # an island 1 mm across cannot hold a bridge 1.2 mm wide: the error names it
    sheet = box(0, 0, 40, 40).difference(box(10, 10, 30, 30))
    island = box(19.5, 19.5, 20.5, 20.5)
    plan = plan_bridges(polygons_of(sheet.union(island)), OPTIONS)
    assert len(plan.stranded) == 1
    assert "narrow" in plan.stranded[0].reason


def test_side_by_side_pieces_are_joined_in_a_chain():
    pieces = [box(10 * k, 0, 10 * k + 8, 8) for k in range(5)]
    plan = plan_bridges(pieces, OPTIONS)
    assert len(plan.bridges) == 4
    assert all(b.length == pytest.approx(2, abs=1e-6) for b in plan.bridges)
    assert raster_pieces(plan.geometry()) == 1


def test_nested_islands_each_get_a_bridge():
    sheet = box(0, 0, 100, 100)
    g = sheet.difference(Point(50, 50).buffer(40))
    g = g.union(Point(50, 50).buffer(36).difference(Point(50, 50).buffer(20)))
    g = g.union(Point(50, 50).buffer(16))
    plan = plan_bridges(polygons_of(g), OPTIONS)
    assert len(plan.bridges) == 2 and not plan.stranded
    assert raster_pieces(plan.geometry()) == 1


def test_bridged_holes_have_no_islands():
    from papercut_compiler.text.glyphs import Layout, bundled_font, text_outline

    glyphs = text_outline("BOA8", bundled_font("Vera-Bold"), Layout(size=20, at=(50, 50)), 0.02)
    holes, plan = bridge_holes(glyphs, Options(width=WIDTH, clearance=0.6, style="stencil"))
    assert len(plan.bridges) == 6  # B 2, O 1, A 1, 8 2: one per counter
    assert all(not p.interiors for p in polygons_of(holes))
    paper = box(20, 30, 80, 70).difference(holes)
    assert len(polygons_of(paper)) == 1 and raster_pieces(paper) == 1
    assert all(b.angle in (0.0, 90.0) for b in plan.bridges)


def test_stencil_gives_a_large_counter_a_second_bridge():
    from papercut_compiler.bridge.solve import hold_for
    from papercut_compiler.text.glyphs import Layout, bundled_font, text_outline

    def bridged(text: str, size: float, hold: float | None):
        glyphs = text_outline(text, bundled_font("Vera"), Layout(size=size, at=(0, 0)), 0.02)
        options = Options(width=size / 12, clearance=0.6, style="stencil", hold=hold)
        return bridge_holes(glyphs, options)

    hold = hold_for(0.5, 0.5)
    assert len(bridged("O", 24, hold)[1].bridges) == 1
    holes, plan = bridged("O", 48, hold)
    assert len(plan.bridges) == 2 and not plan.stranded
    a, b = plan.bridges
    assert a.angle == b.angle  # one orientation a glyph
    assert math.dist(a.middle, b.middle) > 0.6 * (holes.bounds[3] - holes.bounds[1])  # opposite
    paper = box(*np.add(holes.bounds, (-5, -5, 5, 5))).difference(holes)
    assert len(polygons_of(paper)) == 1 and raster_pieces(paper) == 1
    assert len(bridged("A", 48, hold)[1].bridges) == 1  # a small counter for the letter
    assert len(bridged("O", 48, None)[1].bridges) == 1  # without the rule: one a counter
    # a stiffer (thicker) card holds more with one bridge
    assert len(bridged("O", 48, hold_for(1.0, 0.5))[1].bridges) == 1


def test_a_long_thin_island_needs_two_bridges_in_the_stencil_style():
    from papercut_compiler.bridge.solve import hold_for, needs_two

    options = Options(width=1.0, clearance=0.6, style="stencil", hold=hold_for(0.5, 0.5))
    slot = box(0, 0, 60, 4)
    assert needs_two(slot, (30, 4), options)  # 240 mm² with a 30 mm lever on a 1 mm bridge
    assert not needs_two(box(0, 0, 8, 4), (4, 4), options)
    sheet = box(-10, -10, 70, 14).difference(box(-2, -2, 62, 6))
    plan = plan_bridges(polygons_of(sheet.union(slot)), options)
    assert len(plan.bridges) == 2 and not plan.stranded
    assert abs(plan.bridges[0].middle[0] - plan.bridges[1].middle[0]) > 30  # spread along it


def test_deterministic():
    pieces = ring_with_island(50, 50, 20, 3) + [box(1, 1, 5, 5)]
    a = plan_bridges(pieces, Options(width=WIDTH, clearance=0.6, count=2))
    b = plan_bridges(list(pieces), Options(width=WIDTH, clearance=0.6, count=2))
    assert [x.polygon.wkb for x in a.bridges] == [x.polygon.wkb for x in b.bridges]


@st.composite
def islands_in_holes(draw):
    """A sheet with 1 to 4 non-overlapping holes (circles or boxes), each holding an island
    (a smaller circle or box, anywhere inside it that leaves room for a bridge)."""
    count = draw(st.integers(1, 4))
    sheet = box(-10, -10, 130, 130)
    holes, islands = [], []
    for k in range(count):
        cx = 15 + 30 * (k % 2) * 2 + draw(st.floats(-3, 3))
        cy = 15 + 30 * (k // 2) * 2 + draw(st.floats(-3, 3))
        r = draw(st.floats(8, 13))
        gap = draw(st.floats(1.0, 5.0))
        ir = r - gap - draw(st.floats(0, max(0.0, r - gap - 3)))
        ox = draw(st.floats(-1, 1)) * (r - gap - ir)
        oy = draw(st.floats(-1, 1)) * (r - gap - ir)
        if draw(st.booleans()):
            holes.append(Point(cx, cy).buffer(r))
            islands.append(Point(cx + ox, cy + oy).buffer(ir))
        else:
            holes.append(box(cx - r, cy - r, cx + r, cy + r))
            islands.append(box(cx + ox - ir, cy + oy - ir, cx + ox + ir, cy + oy + ir))
    paper = shapely.union_all([sheet.difference(shapely.union_all(holes)), *islands])
    return polygons_of(paper), count


@settings(derandomize=True, max_examples=40, deadline=None)
@given(islands_in_holes())
def test_random_islands_in_random_holes_become_one_piece(case):
    pieces, islands = case
    assert len(pieces) == islands + 1
    plan = plan_bridges(pieces, OPTIONS)
    assert not plan.stranded
    assert len(plan.bridges) == islands
    geom = plan.geometry()
    assert len(polygons_of(geom)) == 1
    assert raster_pieces(geom) == 1
    assert bridge_widths_ok(geom, WIDTH)


@settings(derandomize=True, max_examples=25, deadline=None)
@given(islands_in_holes())
def test_random_islands_in_random_holes_take_stencil_bridges(case):
    from papercut_compiler.bridge.solve import hold_for

    pieces, islands = case
    options = Options(width=WIDTH, clearance=0.6, style="stencil", hold=hold_for(0.5, 0.5))
    plan = plan_bridges(pieces, options)
    assert not plan.stranded
    assert islands <= len(plan.bridges) <= 2 * islands  # a second only where one cannot hold
    geom = plan.geometry()
    assert len(polygons_of(geom)) == 1 and raster_pieces(geom) == 1
    assert bridge_widths_ok(geom, WIDTH)


def test_the_raster_oracle_counts_pieces():
    pieces = ring_with_island(50, 50, 20, 3)
    assert raster_pieces(shapely.union_all(pieces)) == 2
    assert raster_pieces(shapely.union_all([box(0, 0, 1, 1), box(1, 1, 2, 2)])) == 2  # a corner
    assert raster_pieces(box(0, 0, 3, 1)) == 1


SCENE = """\
version: 1
name: hello
sheet: {{width: 120mm, height: 60mm, margin: 5mm}}
nodes:
  panel: {{kind: rectangle, size: [100, 40], corner_radius: 4}}
  word: {{kind: text, text: HELLO, as: holes, size: 14mm}}
  card: {{kind: bridge, of: {{kind: intersect, a: panel, b: word}}{extra}}}
design: card
"""


def test_a_failing_intersect_wrapped_in_bridge_builds(tmp_path):
    path = write_scene(tmp_path, SCENE.format(extra=", width: 1.2mm"))
    out = tmp_path / "out"
    r = run_cli("build", str(path), "-o", str(out), "--no-cache", "--format", "png")
    assert r.returncode == 0, r.stderr
    assert "note: bridge 1.20 mm wide" in r.stderr
    assert r.stderr.count("note: bridge") == 1  # the O's counter
    report = json.loads((out / "scene.json").read_text())
    (b,) = report["bridges"]
    assert b["node"] == "nodes.card" and b["width_mm"] == 1.2
    assert report["pieces"] == 1


def test_bridge_notes_survive_the_cache(tmp_path):
    path = write_scene(tmp_path, SCENE.format(extra=""))
    cache = tmp_path / "cache"
    first = run_cli("build", str(path), "-o", str(tmp_path / "a"), "--cache", str(cache))
    second = run_cli("build", str(path), "-o", str(tmp_path / "b"), "--cache", str(cache))
    assert first.returncode == second.returncode == 0, first.stderr + second.stderr
    assert "note: bridge" in second.stderr
    assert (tmp_path / "a" / "scene.json").read_bytes() == (tmp_path / "b" / "scene.json").read_bytes()


def test_without_bridge_the_same_design_falls_apart(tmp_path):
    path = write_scene(tmp_path, SCENE.format(extra="").replace("design: card", "design: {kind: intersect, a: panel, b: word}"))
    r = run_cli("check", "--design", str(path))
    assert r.returncode == 1 and "falls apart into 2 pieces" in r.stderr


def test_an_island_too_narrow_is_named(tmp_path):
    path = write_scene(
        tmp_path,
        """\
        version: 1
        name: narrow
        sheet: {width: 60mm, height: 60mm, margin: 5mm}
        nodes:
          plate: {kind: rectangle, size: [40, 40]}
          hole: {kind: rectangle, size: [20, 20], as: holes}
          pin: {kind: rectangle, size: [1, 1]}
          cut: {kind: intersect, a: plate, b: hole}
          both: {kind: group, of: [cut, pin]}
        design: {kind: bridge, of: both, width: 1.2mm}
        """,
    )
    r = run_cli("check", "--design", str(path))
    assert r.returncode == 1, r.stderr
    assert "bridge: 1 island(s) cannot be joined: the island of 1 mm²" in r.stderr
    assert "too narrow to hold a bridge 1.2 mm wide" in r.stderr
    assert "Traceback" not in r.stderr


def test_stencil_text_is_cut_as_holes(tmp_path):
    path = write_scene(
        tmp_path,
        """\
        version: 1
        name: stencil
        sheet: {width: 140mm, height: 50mm, margin: 5mm}
        nodes:
          panel: {kind: rectangle, size: [130, 40]}
          word: {kind: text, text: BOAT, as: holes, size: 20mm, stencil: true}
        design: {kind: intersect, a: panel, b: word}
        """,
    )
    r = run_cli("check", "--design", str(path))
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("note: bridge") == 4  # B 2, O 1, A 1


def test_stencil_on_paper_text_is_a_scene_error(tmp_path):
    path = write_scene(
        tmp_path,
        """\
        version: 1
        name: s
        sheet: {width: 100mm, height: 50mm}
        nodes:
          word: {kind: text, text: O, stencil: true}
        design: {kind: over, a: {kind: rectangle, size: [80, 40]}, b: word}
        """,
    )
    r = run_cli("check", "--design", str(path))
    assert r.returncode == 2 and "stencil: true bridges the counters" in r.stderr
    assert ":5:" in r.stderr


def test_symmetric_bridges_keep_a_rosette_symmetric():
    from shapely import affinity

    sheet = Point(50, 50).buffer(45, quad_segs=24)  # a round sheet: the outline is symmetric too
    holes = [affinity.rotate(Point(50, 75).buffer(8), 360 * k / 6, origin=(50, 50)) for k in range(6)]
    seeds = [affinity.rotate(Point(50, 73).buffer(4), 360 * k / 6, origin=(50, 50)) for k in range(6)]
    paper = shapely.union_all([sheet.difference(shapely.union_all(holes)), *seeds])
    plan = plan_bridges(polygons_of(paper), Options(width=WIDTH, clearance=0.6, symmetric=True))
    assert plan.symmetry == "dihedral 6"
    assert not plan.stranded and len(plan.bridges) % 6 == 0
    bridges = shapely.union_all([b.polygon for b in plan.bridges])
    for angle in (60, 120):
        turned = affinity.rotate(bridges, angle, origin=(50, 50))
        assert turned.symmetric_difference(bridges).area < 1e-3 * bridges.area
    mirrored = affinity.scale(bridges, -1, 1, origin=(50, 50))
    assert mirrored.symmetric_difference(bridges).area < 1e-3 * bridges.area
    assert raster_pieces(plan.geometry()) == 1


def test_symmetric_bridges_on_a_round_design():
    """Regression: a round island in a round hole has every rotation; the finder took order 48
    and mirrors, whose 96 bridges around a 15 mm island crowd each other out, so the island was
    stranded (without `symmetric` it is bridged). A round design takes two opposite bridges."""
    from shapely import affinity

    sheet = Point(50, 50).buffer(40, quad_segs=32)
    paper = shapely.union_all([sheet.difference(Point(50, 50).buffer(20, quad_segs=32)), Point(50, 50).buffer(15, quad_segs=32)])
    plan = plan_bridges(polygons_of(paper), Options(width=1.5, clearance=0.6, symmetric=True))
    assert plan.symmetry == "round, cyclic 2"
    assert not plan.stranded and len(plan.bridges) == 2
    bridges = shapely.union_all([b.polygon for b in plan.bridges])
    turned = affinity.rotate(bridges, 180, origin=(50, 50))
    assert turned.symmetric_difference(bridges).area < 1e-3 * bridges.area
    assert raster_pieces(plan.geometry()) == 1
    three = plan_bridges(polygons_of(paper), Options(width=1.5, clearance=0.6, symmetric=True, count=3))
    assert three.symmetry == "round, cyclic 3" and not three.stranded and len(three.bridges) == 3


def test_symmetric_falls_back_to_a_subgroup_whose_bridges_stay_clear():
    """A 48-gon island in a 48-gon hole (dihedral 48, not round): 48 bridges 1.2 mm wide around
    the 12 mm island come within the 0.6 mm clearance of each other, so the planner keeps the
    largest subgroup whose bridges fit, and the bridges still have its symmetry."""
    from shapely import affinity

    def gon(r: float):
        return Point(50, 50).buffer(r, quad_segs=12)  # 48 sides

    paper = shapely.union_all([gon(40).difference(gon(14)), gon(12)])
    plan = plan_bridges(polygons_of(paper), Options(width=WIDTH, clearance=0.6, symmetric=True))
    assert plan.symmetry == "dihedral 24"
    assert not plan.stranded and len(plan.bridges) % 24 == 0
    bridges = shapely.union_all([b.polygon for b in plan.bridges])
    turned = affinity.rotate(bridges, 15, origin=(50, 50))
    assert turned.symmetric_difference(bridges).area < 1e-3 * bridges.area
    assert raster_pieces(plan.geometry()) == 1


def test_symmetric_round_scene_is_bridged(tmp_path):
    path = write_scene(
        tmp_path,
        """\
        version: 1
        name: round
        sheet: {width: 100mm, height: 100mm, margin: 5mm}
        nodes:
          disc: {kind: circle, radius: 40}
          hole: {kind: circle, radius: 20, as: holes}
          cut: {kind: intersect, a: disc, b: hole}
          loose: {kind: union, a: cut, b: {kind: circle, radius: 15}}
        design: {kind: bridge, of: loose, symmetric: true, width: 1.5mm}
        """,
    )
    r = run_cli("build", str(path), "-o", str(tmp_path / "out"))
    assert r.returncode == 0, r.stderr
    assert "symmetry (round, cyclic 2)" in r.stderr and r.stderr.count("note: bridge 1.50 mm wide") == 2


def test_symmetric_on_an_asymmetric_design_finds_none():
    pieces = ring_with_island(50, 50, 20, 3) + [box(1, 1, 5, 5)]
    plan = plan_bridges(pieces, Options(width=WIDTH, clearance=0.6, symmetric=True))
    assert plan.symmetry == "none" and not plan.stranded


def test_specks_are_dropped_when_asked(tmp_path):
    path = write_scene(
        tmp_path,
        """\
        version: 1
        name: specks
        sheet: {width: 60mm, height: 60mm, margin: 5mm}
        nodes:
          plate: {kind: rectangle, size: [40, 40]}
          hole: {kind: rectangle, size: [20, 20], as: holes}
          dust: {kind: rectangle, size: [0.1, 0.1]}
          cut: {kind: intersect, a: plate, b: hole}
          both: {kind: group, of: [cut, dust]}
        design: {kind: bridge, of: both, drop_specks_below: 0.05}
        """,
    )
    r = run_cli("check", "--design", str(path))
    assert r.returncode == 0, r.stderr
    assert "dropped 1 speck(s) smaller than 0.05 mm²" in r.stderr


def test_check_markup_draws_the_bridges_and_says_them(tmp_path):
    path = write_scene(tmp_path, SCENE.format(extra=""))
    marked = tmp_path / "marked.pdf"
    r = run_cli("check", "--design", "--markup", str(marked), str(path))
    assert r.returncode == 0, r.stderr
    assert r.stderr.count("note: bridge") == 1
    import subprocess

    import numpy as np
    from PIL import Image

    subprocess.run([need_tool("pdftoppm"), "-png", "-r", "300", "-f", "1", "-l", "1", str(marked), str(tmp_path / "page")], check=True)
    (png,) = tmp_path.glob("page*.png")
    rgb = np.asarray(Image.open(png).convert("RGB")).astype(int)
    blue = (rgb[..., 2] > 180) & (rgb[..., 0] < 80) & (rgb[..., 1] < 120)
    assert blue.sum() > 20  # the bridge, stroked in blue


def test_too_many_islands_are_refused_before_the_work(tmp_path, monkeypatch):
    from papercut_compiler.bridge import node
    from papercut_compiler.errors import SceneError
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    path = write_scene(tmp_path, SCENE.format(extra=""))
    monkeypatch.setattr(node, "MAX_ISLANDS", 0)
    with pytest.raises(SceneError, match="1 islands to join, over the limit of 0"):
        evaluate_scene(*check_scene(path))
