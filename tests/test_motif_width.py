"""A motif's `min_width` holds after bending, for the motifs as joined (issue 13).

Each bent copy opened on its own measured clean, yet where copies overlap along a tight curve
their union left notches, slits and webs narrower than the width: the crescents of the repro
below came out with a 0.64 mm slit under `min_width: 0.8mm`. The width rule now applies to the
union; the manufacturability check, with every limit at `min_width`, finds nothing there, on the
repro and on a seeded family of tight strokes.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, assume, given, settings
from hypothesis import strategies as st
from shapely.geometry import box

from papercut_compiler.context import EvalContext, Sheet
from papercut_compiler.errors import SceneError
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.motifs import node as leaf
from papercut_compiler.motifs.library import builtin_motif
from papercut_compiler.motifs.placement import (
    Placement,
    bend,
    blunt,
    merge_overlapping,
    poses,
)
from papercut_compiler.motifs.stroke import strokes_from_path
from papercut_compiler.pipeline import check_scene, evaluate_scene
from papercut_compiler.regions import NotOnePiece, as_region
from papercut_compiler.source import PositionMap

TOL = 0.05
SHEET = Sheet(200.0, 200.0, 5.0)
CRESCENTS = "M 54.9 60 A 5.1 5.1 0 1 1 65.1 60 A 2.55 2.55 0 1 0 70.2 60"
REPRO = f"""\
version: 1
name: s
sheet: {{width: 140mm, height: 120mm, margin: 5mm}}
material: {{min_bridge: 0.3mm, min_hole: 0.8mm, min_web: 0.3mm, min_strip: 0.3mm}}
nodes:
  m: {{kind: motifs, motif: crescent, size: 13.7mm, spacing: 2.9mm, min_width: 0.8mm,
      as: holes, stroke: "{CRESCENTS}"}}
design: {{kind: intersect, a: {{kind: rectangle, size: [130, 110]}}, b: m}}
"""


def _material(width: float) -> Material:
    return Material(min_hole=width, min_strip=width, min_web=width, min_bridge=width)


def _holes(**fields):
    node = leaf.Motifs.model_validate({"kind": "motifs", **fields})
    ctx = EvalContext(SHEET, TOL, Path("."), PositionMap("t.yaml"))
    return leaf.motifs(node, ctx).holes_geometry


def _per_copy(width: float):
    """The crescents as before: each bent copy opened by the width, then the copies merged."""
    (stroke,) = strokes_from_path(CRESCENTS, TOL)
    motif = builtin_motif("crescent")
    p = Placement(size=13.7, spacing=2.9, min_width=width)
    placed = poses(stroke, motif, p, np.random.default_rng(0))
    fine = stroke.refined(max(p.size / 8, TOL))
    parts = [blunt(bend(fine, motif.simplify(TOL / 2 / 13.7), q, p, TOL), width, TOL) for q in placed]
    return merge_overlapping([g for part in parts for g in shapely.get_parts(part)])


def test_the_crescents_of_the_repro_keep_their_width_where_they_overlap(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(REPRO)
    loaded, graph = check_scene(scene)
    region, values, _ = evaluate_scene(loaded, graph)
    holes = values[("nodes", "m")].holes_geometry
    assert len(holes.geoms) == 1  # the overlapping crescents are one hole, not split by the rule
    found = check_manufacturable(region, loaded.scene.material, SHEET, tolerance=TOL)
    assert found == []
    # the stricter limits: no slit, strip, web or neck under the width anywhere
    assert check_manufacturable(region, _material(0.8), SHEET, tolerance=TOL) == []


def test_opening_each_copy_alone_leaves_the_slit_the_check_finds():
    """What the test above guards against: the check does find the old result's slit."""
    paper = box(10, 10, 130, 110).difference(_per_copy(0.8))
    found = check_manufacturable(as_region(paper, TOL), _material(0.8), SHEET, tolerance=TOL)
    assert any(v.rule == "hole" and v.width < 0.8 for v in found)


ARCS = st.tuples(
    st.floats(2.0, 8.0),  # radius of the first half turn
    st.floats(1.5, 6.0),  # radius of the second, the other way
)


@settings(
    derandomize=True,
    max_examples=30,
    deadline=None,
    suppress_health_check=[HealthCheck.filter_too_much, HealthCheck.too_slow],
)
@given(
    arcs=ARCS,
    motif=st.sampled_from(["crescent", "sawtooth", "water", "fire", "cloud", "petal", "willow_leaf"]),
    size=st.floats(3.0, 14.0),
    spacing=st.floats(1.5, 6.0),
    width=st.sampled_from([0.5, 0.6, 0.8, 1.0, 1.2]),
)
def test_tight_strokes_leave_nothing_narrower_than_min_width(arcs, motif, size, spacing, width):
    r1, r2 = arcs
    stroke = f"M {100 - r1} 100 A {r1} {r1} 0 1 1 {100 + r1} 100 A {r2} {r2} 0 1 0 {100 + r1 + 2 * r2} 100"
    fields = {"stroke": stroke, "motif": motif, "size": size, "spacing": spacing}
    backing = box(40, 40, 170, 160)
    try:
        as_region(backing.difference(_holes(**fields)), TOL)
    except NotOnePiece:
        assume(False)  # the copies enclose paper whatever the width: not this rule's business
    try:
        holes = _holes(**fields, min_width=width)
    except SceneError as exc:
        assert "narrower everywhere than min_width" in str(exc)
        return
    paper = as_region(backing.difference(holes), TOL)  # still one piece
    found = check_manufacturable(paper, _material(width), SHEET, tolerance=TOL)
    assert found == [], [v.message for v in found]


@settings(derandomize=True, max_examples=15, deadline=None)
@given(
    arcs=ARCS,
    motif=st.sampled_from(["crescent", "sawtooth", "water", "fire", "cloud", "petal", "willow_leaf"]),
    size=st.floats(3.0, 14.0),
    spacing=st.floats(1.5, 6.0),
    width=st.sampled_from([0.5, 0.8, 1.2]),
)
def test_tight_strokes_of_paper_motifs_keep_min_width(arcs, motif, size, spacing, width):
    """The same as paper: each piece the copies make has no strip, neck or gap under the width."""
    r1, r2 = arcs
    stroke = f"M {100 - r1} 100 A {r1} {r1} 0 1 1 {100 + r1} 100 A {r2} {r2} 0 1 0 {100 + r1 + 2 * r2} 100"
    node = leaf.Motifs.model_validate(
        {"kind": "motifs", "as": "paper", "stroke": stroke, "motif": motif, "size": size,
         "spacing": spacing, "min_width": width}
    )
    try:
        pieces = leaf.motifs(node, EvalContext(SHEET, TOL, Path("."), PositionMap("t.yaml")))
    except SceneError as exc:
        assert "narrower everywhere than min_width" in str(exc)
        return
    for piece in shapely.get_parts(pieces.geometry):
        found = check_manufacturable(as_region(piece, TOL), _material(width), SHEET, tolerance=TOL)
        assert found == [], [v.message for v in found]


def test_a_width_that_leaves_no_motif_says_so():
    with pytest.raises(SceneError, match="each is narrower everywhere than min_width 3 mm"):
        _holes(stroke="M 0 0 L 50 0", motif="willow_leaf", size=4, spacing=6, min_width=3)


def test_the_rule_on_the_union_is_deterministic():
    fields = {"stroke": CRESCENTS, "motif": "crescent", "size": 13.7, "spacing": 2.9}
    a = _holes(**fields, min_width=0.8)
    b = _holes(**fields, min_width=0.8)
    assert shapely.to_wkb(a) == shapely.to_wkb(b)

