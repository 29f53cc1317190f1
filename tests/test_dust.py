"""Dust, the overlay helper and GEOS refusals: the geometry cases of issue 10, one test each.

Dust (regions.dust_width, regions.settle) is paper or a cut narrower than the scene's
tolerance: an artefact of the grid and of flattening, not of the design.
"""

from __future__ import annotations

import pytest
import shapely
from shapely import affinity
from shapely.geometry import Point, Polygon, box

from papercut_compiler.cli import main
from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.operators import combine, xor_geometry
from papercut_compiler.pipeline import evaluate_scene, load_scene
from papercut_compiler.regions import (
    DUST_FLOOR,
    NotOnePiece,
    Region,
    as_pieces,
    as_region,
    dust_width,
    overlay,
    settle,
)
from papercut_compiler.resolve import resolve
from papercut_compiler.transforms import remap

TOL = 0.02
HEAD = "version: 1\nname: r\n"


def _rotated(region, angle, about=(3.3, 1.7)):
    return remap(region, lambda g: affinity.rotate(g, angle, origin=about), TOL)


def _scene(tmp_path, text: str):
    path = tmp_path / "scene.yaml"
    path.write_text(HEAD + text)
    loaded = load_scene(path)
    return loaded, resolve(loaded.scene, loaded.positions)


def test_dust_is_the_tolerance_within_bounds():
    assert dust_width(0.02) == 0.02
    assert dust_width(None) == DUST_FLOOR
    assert dust_width(1e-9) == DUST_FLOOR and dust_width(5.0) == 0.05


def test_xor_of_rotated_cut_outs_does_not_fail(tmp_path):
    """The union on the grid gave a GeometryCollection with a stray LineString, and the next
    overlay raised "mixed-dimension input" (exit 3)."""
    loaded, graph = _scene(
        tmp_path,
        """sheet: {width: 100mm, height: 100mm, margin: 4mm}
nodes:
  bar: {kind: rectangle, center: [45.011, 39.086], size: [61.797, 5.379], angle: 153.427}
  A_cut: {kind: intersect, a: bar, b: {kind: circle, center: [46.836, 31.941], radius: 4.978, as: holes}}
  B_cut: {kind: intersect, a: bar, b: {kind: rectangle, center: [58.978, 29.12], size: [6.378, 6.484], angle: 136.423, as: holes}}
  A: {kind: rotate, of: A_cut, angle: -104.371, about: [53.191, 42.203]}
  B: {kind: rotate, of: B_cut, angle: -104.371, about: [53.191, 42.203]}
design: {kind: xor, a: A, b: B, thicken: a, width: 2.451}
""",
    )
    root = evaluate_scene(loaded, graph)[0]
    assert isinstance(root, Region) and root.polygon.area > 100


def test_every_overlay_result_is_polygonal():
    a = box(0, 0, 10, 10)
    b = shapely.union(box(5, 5, 15, 15), box(10, -5, 15, 5.5))  # shares an edge with a
    assert shapely.intersection(a, b).geom_type == "GeometryCollection"
    for op in ("union", "intersection", "difference", "xor"):
        assert overlay(op, a, b).geom_type in ("Polygon", "MultiPolygon"), op
    assert xor_geometry(a, b, "a", 1.0).geom_type in ("Polygon", "MultiPolygon")


def test_overlay_of_an_invalid_input_is_retried_on_valid_ones():
    bowtie = Polygon([(0, 0), (10, 10), (10, 0), (0, 10)])
    with pytest.raises(shapely.errors.GEOSException):
        shapely.intersection(bowtie, box(2, 2, 8, 8), grid_size=1e-4)
    result = overlay("intersection", bowtie, box(2, 2, 8, 8))
    assert result.geom_type in ("Polygon", "MultiPolygon") and result.area == pytest.approx(18, abs=0.01)


def test_difference_of_two_cut_outs_of_one_rotated_square_is_one_piece():
    """Both cut from one square and rotated alike: the old check counted a sliver along the
    shared edge as a second piece ("falls apart")."""
    square = box(0, 0, 20, 20)
    a = as_region(square.difference(Point(0, 11).buffer(3, quad_segs=4)), TOL)
    b = as_region(square.difference(Point(20, 11).buffer(3.5, quad_segs=4)), TOL)
    A, B = _rotated(a, 273.7), _rotated(b, 273.7)
    result = combine("difference", B.geometry, A.geometry)
    assert settle(result, TOL).count == 1
    half_disc = Point(0, 11).buffer(3, quad_segs=4).intersection(square).area
    assert as_region(result, TOL).polygon.area == pytest.approx(half_disc, rel=1e-4)


def test_difference_from_a_rotated_container_is_empty():
    """A inside B, sharing three edges, both rotated: A − B left a hairline that was written
    as a valid one-piece design; now it is empty, as it is unrotated."""
    for angle in (0.0, 7.3, 362.5):
        A, B = _rotated(as_region(box(0, 0, 12, 20), TOL), angle), _rotated(as_region(box(0, 0, 20, 20), TOL), angle)
        result = combine("difference", A.geometry, B.geometry)
        with pytest.raises(NotOnePiece, match="empty: no paper is left wider than 0.02 mm"):
            as_region(result, TOL)


def test_a_neck_narrower_than_dust_does_not_hold_paper_together():
    halves = shapely.union_all([box(0, 0, 10, 10), box(10.005, 0, 20, 10), box(9, 4, 11, 4.01)])
    assert len(shapely.get_parts(halves)) == 1
    with pytest.raises(NotOnePiece, match="falls apart into 2 pieces"):
        as_region(halves, TOL)
    assert as_pieces(halves, TOL).geometry.area == pytest.approx(halves.area)


def test_dust_holes_are_filled_and_dust_pieces_dropped():
    paper = box(0, 0, 10, 10).difference(box(4, 4, 6, 4.01))  # a hairline slot
    speck = box(20, 20, 20.01, 20.01)
    region = as_region(shapely.union(paper, speck), TOL)
    assert len(region.polygon.interiors) == 0 and region.polygon.area == pytest.approx(100)


SAWTOOTH = """sheet: {width: 200mm, height: 130mm, margin: 4mm}
material: {min_bridge: 0.8mm, min_hole: 0.8mm}
nodes:
  panel: {kind: rectangle, size: [190, 120]}
  saw: {kind: motifs, motif: sawtooth, size: 10mm, spacing: 6mm, min_width: 0.2mm,
        stroke: "M 25 80 C 60 110 90 50 120 80 S 160 100 175 85 M 30 35 A 70 40 0 0 0 170 35"}
design: {kind: intersect, a: panel, b: saw}
"""


def test_sawtooth_panel_is_checked_alike_fresh_and_cached(tmp_path):
    """`_classify` raised "unable to assign free hole to a shell" on the fresh value (whose
    grid GEOS kept), not on its coordinates read back without the grid: neither raises.
    The teeth keep a min_width (0.2 mm) under the material's 0.8 mm, so that there is
    something to report: at 0.8 mm the width rule leaves the panel clean."""
    loaded, graph = _scene(tmp_path, SAWTOOTH)
    root = evaluate_scene(loaded, graph)[0]
    assert shapely.get_precision(root.polygon) > 0
    material = Material(min_bridge=0.8, min_hole=0.8)
    sheet = Sheet(200, 130, 4)
    fresh = check_manufacturable(root, material, sheet, tolerance=TOL)
    plain = check_manufacturable(Region(shapely.from_wkb(shapely.to_wkb(root.polygon))), material, sheet, tolerance=TOL)
    assert fresh and plain
    assert {v.rule for v in fresh} <= {"hole", "strip", "bridge"} and fresh
    assert main(["check", "--design", "-q", str(tmp_path / "scene.yaml")]) == 1


def test_one_web_between_two_square_holes_is_reported_once():
    holes = [box(40, 45, 50, 55), box(50.3, 45, 60.3, 55)]
    paper = shapely.difference(box(10, 10, 90, 90), shapely.union_all(holes))
    found = check_manufacturable(as_region(paper, TOL), Material(min_web=0.5, min_strip=0.4), Sheet(100, 100, 4))
    assert [(v.rule, round(v.width, 3)) for v in found] == [("web", 0.3)]
    assert found[0].location == pytest.approx((50.15, 50.0))


def test_a_geos_refusal_in_a_leaf_is_a_positioned_design_error(tmp_path, monkeypatch):
    """The operators retry a refused overlay on cleaned inputs; a leaf's own geometry may still
    meet a GEOS refusal: it is an invalid design at that node (exit 1), never a crash."""
    import shapely.errors

    from papercut_compiler.errors import DesignError
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    scene = tmp_path / "s.yaml"
    scene.write_text(
        "version: 1\nname: s\nsheet: {width: 100mm, height: 100mm}\n"
        "nodes:\n  disc: {kind: circle, radius: 30}\ndesign: disc\n"
    )

    def refuse(*args, **kwargs):
        raise shapely.errors.GEOSException("TopologyException: unable to assign free hole to a shell")

    import dataclasses

    from papercut_compiler.registry import KINDS, node_types

    node_types()  # every kind registered
    monkeypatch.setitem(KINDS, "circle", dataclasses.replace(KINDS["circle"], evaluate=refuse))
    loaded, graph = check_scene(scene)
    with pytest.raises(DesignError) as info:
        evaluate_scene(loaded, graph)
    (d,) = info.value.diagnostics
    assert (d.position.line, d.position.col) == (5, 9)
    assert d.message.startswith("circle: the geometry engine refused this node (TopologyException")
