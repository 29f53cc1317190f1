"""Isohedral tilings: all 81 types, their parameters and edge shapes, lattice and holes."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
import tactile
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler import registry
from papercut_compiler.context import EvalContext, Sheet
from papercut_compiler.errors import DesignError, SceneError
from papercut_compiler.regions import Pattern, Pieces, Region, as_pattern, as_region
from papercut_compiler.source import PositionMap
from papercut_compiler.tiling import edges
from papercut_compiler.tiling import isohedral as ih
from papercut_compiler.tiling import node as leaf


def ready(*models) -> None:
    """Resolve the `Operand` annotation of these models (until the lead lists them in the table)."""
    node_union, operand = registry.node_types()
    for m in models:
        if not m.__pydantic_complete__:
            m.model_rebuild(_types_namespace={"Operand": operand, "Node": node_union})


ready(leaf.Tiling)


def ctx() -> EvalContext:
    return EvalContext(Sheet(120.0, 100.0, 5.0), 0.05, Path("."), PositionMap("t.yaml"))


def node(**fields) -> leaf.Tiling:
    return leaf.Tiling.model_validate({"kind": "tiling", **fields})


DISC = as_region(shapely.Point(50, 50).buffer(14, quad_segs=16))


def test_the_81_types_are_tactiles():
    assert len(leaf.IH_TYPES) == 81
    assert [int(t[2:]) for t in leaf.IH_TYPES] == list(tactile.tiling_types)


@pytest.mark.parametrize("name", leaf.IH_TYPES)
def test_every_type_builds_one_piece_lattice(name):
    value = leaf.tiling(node(type=name, cell=5, line=0.6), ctx(), clip=DISC)
    assert isinstance(value, Region)
    assert len(value.polygon.interiors) >= 6
    # The lattice and its holes make up the clip exactly.
    holes = sum(shapely.Polygon(r).area for r in value.polygon.interiors)
    assert value.polygon.area + holes == pytest.approx(DISC.polygon.area, rel=1e-6)


@pytest.mark.parametrize("number", ih.TYPES)
def test_tiles_cover_the_box_without_overlap(number):
    t = ih.make_tiling(number, None)
    scale = ih.scale_for(t, 10.0)
    outline = ih.prototile(t, None, scale, 0.05)
    cells = ih.tiles(t, outline, ih.placement(scale, 17.0, (50.0, 40.0)), (0, 0, 100, 80))
    union = shapely.union_all(cells, grid_size=1e-6)
    assert shapely.box(0, 0, 100, 80).difference(union).area < 1e-3
    assert sum(c.area for c in cells) == pytest.approx(union.area, abs=1e-3)
    assert np.mean([c.area for c in cells]) == pytest.approx(100.0, rel=1e-6)


CURVES = {"J": [[0.3, 0.2], [0.6, -0.15]], "U": [[0.25, 0.3]], "S": [[0.2, 0.2]], "I": []}


@pytest.mark.parametrize("number", [1, 4, 12, 13, 18, 23, 41, 46, 64, 73, 84, 90])
def test_curved_edges_still_tile(number):
    t = ih.make_tiling(number, None)
    curves = [CURVES[letter] for letter in ih.edge_shapes(t)]
    scale = ih.scale_for(t, 10.0)
    outline = ih.prototile(t, curves, scale, 0.02)
    assert len(outline) > 4 * t.num_vertices  # the edges really are curved
    cells = ih.tiles(t, outline, ih.placement(scale, 0.0, (40.0, 40.0)), (0, 0, 80, 80))
    union = shapely.union_all(cells, grid_size=1e-6)
    assert shapely.box(0, 0, 80, 80).difference(union).area < 1e-2
    assert sum(c.area for c in cells) == pytest.approx(union.area, abs=1e-2)


@given(st.lists(st.tuples(st.floats(0, 1), st.floats(-0.5, 0.5)), min_size=1, max_size=3))
def test_u_and_s_edges_keep_their_symmetry(control):
    u = edges.edge_curve("U", control, 10.0, 0.01)
    assert np.allclose(u[::-1] * [-1, 1] + [1, 0], u, atol=1e-9)
    s = edges.edge_curve("S", control, 10.0, 0.01)
    assert np.allclose(s[::-1] * [-1, -1] + [1, 0], s, atol=1e-9)


@settings(max_examples=20, deadline=None)
@given(st.lists(st.floats(-0.06, 0.06), min_size=4, max_size=4))
def test_changed_parameters_still_tile(delta):
    base = ih.make_tiling(1, None).parameters
    t = ih.make_tiling(1, [p + d for p, d in zip(base, delta, strict=True)])
    scale = ih.scale_for(t, 8.0)
    outline = ih.prototile(t, None, scale, 0.05)
    cells = ih.tiles(t, outline, ih.placement(scale, 5.0, (30.0, 30.0)), (0, 0, 60, 60))
    union = shapely.union_all(cells, grid_size=1e-6)
    assert shapely.box(0, 0, 60, 60).difference(union).area < 1e-3
    assert sum(c.area for c in cells) == pytest.approx(union.area, abs=1e-3)


def test_wrong_parameter_count_names_the_count():
    with pytest.raises(SceneError, match="IH41 takes 2 tiling-vertex parameters, got 3"):
        leaf.tiling(node(type="IH41", params=[0.1, 0.2, 0.3]), ctx(), clip=DISC)
    with pytest.raises(SceneError, match="IH10 takes 0 tiling-vertex parameters, got 1"):
        leaf.tiling(node(type="IH10", params=[0.1]), ctx(), clip=DISC)


def test_edges_are_checked_against_their_symmetry():
    with pytest.raises(SceneError, match="I edge"):
        leaf.tiling(node(type="IH14", edges=[[], [[0.3, 0.2]]]), ctx(), clip=DISC)
    with pytest.raises(SceneError, match=r"2 edge shapes \(J, I\)"):
        leaf.tiling(node(type="IH14", edges=[[]]), ctx(), clip=DISC)
    with pytest.raises(SceneError, match="crosses itself or its neighbours"):
        leaf.tiling(node(type="IH41", edges=[[[0.5, 3.0]], [[0.5, -3.0]]]), ctx(), clip=DISC)


def test_type_or_preset_is_required():
    with pytest.raises(ValueError, match="type"):
        node(cell=5)


def test_holes_are_the_tiles_shrunk_inside_the_border():
    value = leaf.tiling(
        node(type="IH41", cell=6, line=1.0, border=2.0, as_="holes"), ctx(), clip=DISC
    )
    assert isinstance(value, Pattern)
    for hole in value.geometry.geoms:
        assert DISC.polygon.contains(hole)
        assert hole.distance(DISC.polygon.exterior) >= 2.0 - 1e-3
    # neighbouring holes stay a line width apart
    holes = list(value.geometry.geoms)
    gaps = [a.distance(b) for i, a in enumerate(holes) for b in holes[i + 1 :]]
    assert min(gaps) == pytest.approx(1.0, abs=1e-3)


def test_lattice_without_clip_fills_the_sheet_inside_its_margin():
    value = leaf.tiling(node(type="IH77", cell=12, line=1.5), ctx())
    assert isinstance(value, Region)
    assert value.fill().bounds == pytest.approx((5.0, 5.0, 115.0, 95.0))


def test_a_tile_around_a_hole_of_the_clip_is_reported():
    ring = as_region(shapely.Point(50, 50).buffer(30).difference(shapely.Point(50, 50).buffer(1.0)))
    with pytest.raises(DesignError, match="not one piece.*surrounds a hole"):
        leaf.tiling(node(type="IH41", cell=25, line=1.0, offset=[10, 10]), ctx(), clip=ring)


def test_a_pattern_clip_gives_a_lattice_in_each_hole():
    two = as_pattern(shapely.Point(30, 50).buffer(12).union(shapely.Point(80, 50).buffer(12)))
    value = leaf.tiling(node(type="IH01", cell=4, line=0.5), ctx(), clip=two)
    assert isinstance(value, Pieces) and value.pieces == 2


@pytest.mark.parametrize("preset", leaf.PRESET_NAMES)
def test_presets_are_one_piece(preset):
    assert isinstance(leaf.tiling(node(preset=preset, cell=6, line=0.8), ctx(), clip=DISC), Region)


def test_preset_fields_can_be_overridden():
    a = leaf.tiling(node(preset="ice-ray", cell=6), ctx(), clip=DISC)
    b = leaf.tiling(node(preset="ice-ray", cell=6, rotation=40), ctx(), clip=DISC)
    assert a.polygon.wkb != b.polygon.wkb


def test_same_scene_same_bytes():
    fields = {"type": "IH23", "cell": 5, "rotation": 33, "offset": [1.5, -2], "edges": None}
    a = leaf.tiling(node(**fields), ctx(), clip=DISC)
    b = leaf.tiling(node(**fields), ctx(), clip=DISC)
    assert a.polygon.wkb == b.polygon.wkb


def test_rotation_and_offset_move_the_tiling():
    plain = leaf.tiling(node(type="IH41", cell=6, as_="holes"), ctx(), clip=DISC)
    turned = leaf.tiling(node(type="IH41", cell=6, rotation=90, as_="holes"), ctx(), clip=DISC)
    moved = leaf.tiling(node(type="IH41", cell=6, offset=[0.7, 0], as_="holes"), ctx(), clip=DISC)
    assert plain.geometry.symmetric_difference(moved.geometry).area > 1.0
    # IH41 at its defaults is a square lattice: a quarter turn about the centre maps it to itself.
    assert plain.geometry.symmetric_difference(turned.geometry).area < 1e-2


def test_a_waisted_cell_shrinks_into_separate_holes():
    from papercut_compiler.lattice import cell_holes, lattice

    hourglass = shapely.Polygon([(0, 0), (10, 0), (5.5, 5), (10, 10), (0, 10), (4.5, 5)])
    frame = shapely.box(-5, -5, 15, 15)
    holes = cell_holes([hourglass], frame, 1.5, 1.0, 0.5)
    assert [h.geom_type for h in holes] == ["Polygon", "Polygon"]
    assert len(as_region(lattice(frame, holes)).polygon.interiors) == 2


@settings(max_examples=40, deadline=None)
@given(st.sampled_from([1, 4, 7, 23, 41, 46, 84]), st.data())
def test_any_parameters_either_tile_or_are_refused(number, data):
    n = ih.make_tiling(number, None).num_parameters
    params = data.draw(st.lists(st.floats(-1.0, 2.0), min_size=n, max_size=n))
    try:
        t = ih.make_tiling(number, params)
        scale = ih.scale_for(t, 8.0)
        outline = ih.prototile(t, None, scale, 0.05)
    except ih.TilingProblem:
        return
    cells = ih.tiles(t, outline, ih.placement(scale, 0.0, (20.0, 20.0)), (0, 0, 40, 40))
    union = shapely.union_all(cells, grid_size=1e-6)
    assert shapely.box(0, 0, 40, 40).difference(union).area < 1e-3
    assert sum(c.area for c in cells) == pytest.approx(union.area, abs=1e-2)


def test_type_names_are_normalised_or_refused_helpfully():
    assert node(type="ih41").type == "IH41"
    assert node(type=7).type == "IH07"
    with pytest.raises(ValueError, match="nearest are IH18 and IH20"):
        node(type="IH19")
    with pytest.raises(ValueError, match="not an isohedral type"):
        node(type="hexagons")
