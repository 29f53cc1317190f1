"""`bend_many` (every copy on a stroke bent in one pass) makes each copy `bend` makes alone, to
the byte, on tight strokes with jitter, mirrored copies, offsets and folds, of motifs in one
part, in two, and with a hole (seeded, bounded)."""

from __future__ import annotations

import numpy as np
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.motifs import placement as P
from papercut_compiler.motifs.library import builtin_motif
from papercut_compiler.motifs.stroke import strokes_from_path

TOL = 0.05
PATHS = [
    "M 0 0 L 4 0 L 4 10 L 0 10 Z M 6 0 L 10 0 L 10 10 L 6 10 Z",  # two bars: two parts
    "M 0 0 L 10 0 L 10 10 L 0 10 Z M 3 3 L 3 7 L 7 7 L 7 3 Z",  # a frame: a part with a hole
]
"""User motifs (motif_path) of the shapes no built-in one has."""
MOTIFS = [
    "crescent",
    "sawtooth",
    "water",
    "fire",
    "cloud",
    "petal",
    "willow_leaf",
    "dot",
    "band",
    "brush",
]


@settings(derandomize=True, max_examples=40, deadline=None)
@given(
    r1=st.floats(2.0, 8.0),
    r2=st.floats(1.5, 6.0),
    motif=st.sampled_from(MOTIFS + PATHS),
    size=st.floats(2.0, 16.0),  # up to twice the bends' radii: folds on the inside
    spacing=st.floats(1.0, 8.0),
    offset=st.sampled_from([0.0, -1.5, 2.0]),
    angle=st.sampled_from([0.0, 90.0, -37.5]),
    jitter=st.booleans(),
    alternate=st.booleans(),
    seed=st.integers(0, 1000),
)
def test_bend_many_makes_what_bend_makes(
    r1, r2, motif, size, spacing, offset, angle, jitter, alternate, seed
):
    stroke = f"M {100 - r1} 100 A {r1} {r1} 0 1 1 {100 + r1} 100 A {r2} {r2} 0 1 0 {100 + r1 + 2 * r2} 100"
    (line,) = strokes_from_path(stroke, TOL)
    shape = P.motif_from_path(motif, size, TOL) if motif in PATHS else builtin_motif(motif)
    p = P.Placement(
        size=size,
        spacing=spacing,
        offset=offset,
        angle=angle,
        alternate=alternate,
        size_jitter=0.3 if jitter else 0.0,
        angle_jitter=40.0 if jitter else 0.0,
        spacing_jitter=0.5 if jitter else 0.0,
    )
    placed = P.poses(line, shape, p, np.random.default_rng(seed))
    fine = line.refined(max(size / 8, TOL))
    drawing = shape.simplify(TOL / 2 / size)
    together = P.bend_many(fine, drawing, placed, p, TOL)
    assert len(together) == len(placed)
    for got, pose in zip(together, placed, strict=True):
        assert shapely.to_wkb(got) == shapely.to_wkb(P.bend(fine, drawing, pose, p, TOL))


def test_a_two_part_motif_folded_on_a_tight_bend_is_placed():
    """Regression (found by the test above): two bars turned across a 2 mm bend fold over;
    the union of a copy's folded parts failed in GEOS ("side location conflict") and the node
    was refused. Each part is now made valid before the union."""
    (line,) = strokes_from_path("M 98 100 A 2 2 0 1 1 102 100 A 2 2 0 1 0 106 100", TOL)
    shape = P.motif_from_path(PATHS[0], 2.0, TOL)
    p = P.Placement(size=2.0, spacing=1.0, angle=90.0)
    geom = P.motifs_along([line], shape, p, 0, TOL)
    assert geom.is_valid and geom.area > 0
