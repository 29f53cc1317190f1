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


def _segment(kind: str, v: list[float]) -> str:
    if kind == "C":
        return f"M 0 0 C {v[0]:.2f} {v[1]:.2f} {v[2]:.2f} {v[3]:.2f} {v[4]:.2f} {v[5]:.2f} Z"
    if kind == "Q":
        return f"M 0 0 Q {v[0]:.2f} {v[1]:.2f} {v[2]:.2f} {v[3]:.2f} Z"
    return f"M 0 0 A {abs(v[0]):.2f} {abs(v[1]):.2f} {v[4] * 1.8:.1f} 1 1 {v[2]:.2f} {v[3]:.2f} Z"


def test_the_pre_checks_estimate_is_about_what_the_flattener_makes():
    """pathdata.vertex_estimate, which refuses a path before it is flattened, against the
    vertices flatten_path makes. Regression: with the even-step flattener (since a1e2395) the
    estimate was up to 50x under, for arcs whose radii SVG scales up: `M 0 0 A 0.01 49 0 1 1
    -95 74` was estimated at 79 vertices and made 4,098."""
    import random

    from papercut_compiler.pathdata import parse_path_data, vertex_estimate

    rng = random.Random(1)
    ratios = []
    for tolerance in (0.01, 0.05, 0.2):
        for _ in range(150):
            d = _segment(rng.choice("CQA"), [rng.uniform(-100, 100) for _ in range(6)])
            made = sum(len(pts) for pts, _ in flatten_path(d, tolerance))
            ratios.append(made / vertex_estimate(parse_path_data(d, 100), tolerance))
    assert max(ratios) < 1.25  # about, not under
    assert sorted(ratios)[len(ratios) // 2] > 0.5  # nor far over
    d = "M 0 0 A 0.01 49 0 1 1 -95 74 Z"
    made = sum(len(pts) for pts, _ in flatten_path(d, 0.05))
    assert made > 4000 and vertex_estimate(parse_path_data(d, 100), 0.05) >= made


def test_a_path_of_long_thin_arcs_is_refused_by_check_before_it_is_flattened(tmp_path):
    """3,000 arcs whose ellipses SVG stretches to kilometres: papercut check said ok, and the
    build flattened 12 million vertices (750 MB, 8 s of CPU) before it refused them."""
    from papercut_compiler.errors import SceneError

    arcs = " ".join("A 0.01 49 0 1 1 55 224 A 0.01 49 0 1 1 150 150" for _ in range(1500))
    path = tmp_path / "arcs.yaml"
    path.write_text(
        "version: 1\nname: arcs\nsheet: {width: 300mm, height: 300mm, margin: 5mm}\n"
        f'design: {{kind: path, d: "M 150 150 {arcs} Z"}}\n'
    )
    with pytest.raises(SceneError) as info:
        check_scene(path)
    (d,) = info.value.diagnostics
    assert (d.position.line, d.position.col) == (4, 25)
    assert "over the limit of 5000000" in d.message and "would make about" in d.message
