"""The one SVG path flattener and filler (leaves/svgpath.py), which path leaves, motifs drawn
as paths, strokes and glyph outlines share."""

from __future__ import annotations

import math

import numpy as np
import pytest
import shapely
from shapely.geometry import LineString

from papercut_compiler.leaves.svgpath import fill_rings, flatten_path
from papercut_compiler.pipeline import check_scene, evaluate_scene

OUTER = "M 10 10 L 90 10 L 90 90 L 10 90 Z"
INNER_SAME = "M 30 30 L 70 30 L 70 70 L 30 70 Z"  # drawn the same way round as OUTER
INNER_BACK = "M 30 30 L 30 70 L 70 70 L 70 30 Z"  # drawn the other way


def _rings(d: str) -> list:
    return [pts for pts, _ in flatten_path(d, 0.05)]


@pytest.mark.parametrize(
    ("inner", "rule", "area"),
    [
        (INNER_SAME, "nonzero", 80 * 80),  # winding 2 inside: filled
        (INNER_SAME, "evenodd", 80 * 80 - 40 * 40),  # two rings around: a hole
        (INNER_BACK, "nonzero", 80 * 80 - 40 * 40),  # winding 0 inside: a hole
        (INNER_BACK, "evenodd", 80 * 80 - 40 * 40),
    ],
)
def test_fill_rules(inner, rule, area):
    shape = fill_rings(_rings(OUTER + " " + inner), rule)
    assert shape.area == pytest.approx(area)
    assert len(shape.interiors) == (0 if area == 80 * 80 else 1)


def test_a_path_leaf_fills_by_its_rule(tmp_path):
    for rule, area in (("nonzero", 80 * 80), ("evenodd", 80 * 80 - 40 * 40)):
        path = tmp_path / f"{rule}.yaml"
        path.write_text(
            "version: 1\nname: p\nsheet: {width: 100mm, height: 100mm, margin: 5mm}\n"
            f"design: {{kind: path, d: '{OUTER} {INNER_SAME}', fill_rule: {rule}}}\n"
        )
        region, _, _ = evaluate_scene(*check_scene(path))
        assert region.polygon.area == pytest.approx(area), rule


@pytest.mark.parametrize("tolerance", [0.2, 0.05, 0.01])
def test_curves_and_arcs_are_flattened_within_tolerance(tolerance):
    r = 30.0
    d = f"M {r} 0 A {r} {r} 0 1 1 {-r} 0 A {r} {r} 0 1 1 {r} 0 Z"
    ((pts, closed),) = flatten_path(d, tolerance)
    assert closed
    assert np.allclose(np.hypot(*pts.T), r, atol=1e-9)  # the vertices lie on the circle
    chord = np.hypot(*np.diff(pts, axis=0).T).max()
    sagitta = r - math.sqrt(r * r - (chord / 2) ** 2)
    assert sagitta <= tolerance * 1.01  # each chord stays within the tolerance of the arc
    # an open cubic stays open, and its chords' midpoints stay within the tolerance
    ((pts, closed),) = flatten_path("M 0 0 C 0 50 50 50 50 0", tolerance)
    assert not closed and tuple(pts[0]) == (0, 0) and tuple(pts[-1]) == (50, 0)
    t = np.linspace(0, 1, 20001)[:, None]
    curve = 3 * (1 - t) ** 2 * t * [0, 50] + 3 * (1 - t) * t**2 * [50, 50] + t**3 * [50, 0]
    assert shapely.hausdorff_distance(LineString(curve), LineString(pts)) <= tolerance * 1.05
