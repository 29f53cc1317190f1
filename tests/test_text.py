"""Text: glyph outlines from a font, their topology, size, spacing, alignment, and the leaf."""

from __future__ import annotations

from pathlib import Path

import pytest
import shapely
from fontTools.ttLib import TTFont
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.context import EvalContext, Sheet
from papercut_compiler.errors import SceneError
from papercut_compiler.regions import Pattern, Pieces, Region, polygons_of
from papercut_compiler.source import PositionMap
from papercut_compiler.text import node as leaf
from papercut_compiler.text.glyphs import BUNDLED, Layout, bundled_font, text_outline

VERA = bundled_font("Vera")


def outline(text: str, tolerance: float = 0.02, **layout):
    return text_outline(text, VERA, Layout(**{"size": 20.0, "at": (0.0, 0.0), **layout}), tolerance)


def topology(geom) -> list[int]:
    """Holes per piece, pieces left to right."""
    return [len(p.interiors) for p in sorted(polygons_of(geom), key=lambda p: p.bounds[0])]


def test_bundled_fonts_exist():
    assert set(leaf.BUNDLED_NAMES) == set(BUNDLED)
    for name in BUNDLED:
        assert bundled_font(name).is_file()


@pytest.mark.parametrize(
    "text, holes",
    [("O", [1]), ("A", [1]), ("B", [2]), ("8", [2]), ("i", [0, 0]), ("H", [0]), ("%", [1, 1, 0])],
)
def test_glyph_topology(text, holes):
    got = topology(outline(text))
    assert sorted(got) == sorted(holes)


def test_a_word_is_one_piece_per_letter():
    assert topology(outline("WATER")) == [0, 1, 0, 0, 1]


def test_size_is_the_em():
    font = TTFont(str(VERA))
    cap = font["OS/2"].sCapHeight if hasattr(font["OS/2"], "sCapHeight") else None
    h = outline("H", size=30.0, valign="baseline")
    _, y0, _, y1 = h.bounds
    assert y0 == pytest.approx(0, abs=1e-6)
    em = font["head"].unitsPerEm
    glyph_top = font["glyf"]["H"].yMax
    assert y1 == pytest.approx(30.0 * glyph_top / em, abs=1e-3)
    if cap:
        assert y1 == pytest.approx(30.0 * cap / em, abs=0.05)


def test_letter_spacing_adds_between_letters():
    a = outline("IIII", align="left")
    b = outline("IIII", align="left", letter_spacing=2.0)
    assert (b.bounds[2] - b.bounds[0]) - (a.bounds[2] - a.bounds[0]) == pytest.approx(
        3 * 2.0, abs=1e-3
    )


def test_kerning_tightens_av():
    tight = outline("AV", kerning=True, align="left")
    loose = outline("AV", kerning=False, align="left")
    assert tight.bounds[2] < loose.bounds[2] - 0.1


@pytest.mark.parametrize(
    "align, valign", [("left", "bottom"), ("center", "middle"), ("right", "top")]
)
def test_alignment_puts_the_anchor_where_asked(align, valign):
    g = outline("Hello", at=(50.0, 40.0), align=align, valign=valign)
    x0, y0, x1, y1 = g.bounds
    y = {"bottom": y0, "middle": (y0 + y1) / 2, "top": y1}[valign]
    assert y == pytest.approx(40.0, abs=1e-6)
    font = TTFont(str(VERA))
    scale = 20.0 / font["head"].unitsPerEm
    if align == "left":  # the pen starts at the anchor; the ink after H's left side bearing
        assert x0 == pytest.approx(50.0 + font["hmtx"]["H"][1] * scale, abs=1e-3)
    if align == "right":  # the pen ends at the anchor; the ink before o's right side bearing
        adv, lsb = font["hmtx"]["o"]
        rsb = adv - lsb - (font["glyf"]["o"].xMax - font["glyf"]["o"].xMin)
        assert x1 == pytest.approx(50.0 - rsb * scale, abs=1e-3)
    if align == "center":
        assert (x0 + x1) / 2 == pytest.approx(50.0, abs=1.0)


def test_lines_stack_by_line_spacing():
    one = outline("H", valign="baseline")
    two = outline("H\nH", valign="baseline", line_spacing=1.5)
    assert two.bounds[1] == pytest.approx(one.bounds[1] - 1.5 * 20.0, abs=1e-6)
    assert len(polygons_of(two)) == 2


@settings(max_examples=12, deadline=None)
@given(st.sampled_from(["O", "S", "g", "@"]), st.floats(0.01, 0.5))
def test_flattening_stays_within_tolerance(char, tolerance):
    fine = outline(char, tolerance=0.001)
    coarse = outline(char, tolerance=tolerance)
    assert shapely.hausdorff_distance(fine.boundary, coarse.boundary) <= tolerance + 0.002


def ctx(base: Path = Path(".")) -> EvalContext:
    return EvalContext(Sheet(200.0, 100.0, 5.0), 0.05, base, PositionMap("t.yaml"))


def evaluate(base: Path = Path("."), **fields):
    node = leaf.Text.model_validate({"kind": "text", **fields})
    return leaf.text(node, ctx(base))


def test_leaf_o_is_one_region_and_i_is_pieces():
    o = evaluate(text="O", size=30)
    assert isinstance(o, Region) and len(o.polygon.interiors) == 1
    i = evaluate(text="i", size=30)
    assert isinstance(i, Pieces) and i.pieces == 2
    holes = evaluate(text="B", size=30, **{"as": "holes"})
    assert isinstance(holes, Pattern)


def test_leaf_defaults_to_the_sheet_centre():
    g = evaluate(text="X", size=30).geometry
    x0, y0, x1, y1 = g.bounds
    assert ((x0 + x1) / 2, (y0 + y1) / 2) == pytest.approx((100.0, 50.0), abs=0.5)


def test_leaf_reads_a_font_file_relative_to_the_scene(tmp_path):
    (tmp_path / "f.ttf").write_bytes(bundled_font("Vera-Bold").read_bytes())
    bold = evaluate(tmp_path, text="I", size=30, font="f.ttf").geometry
    regular = evaluate(tmp_path, text="I", size=30).geometry
    assert bold.area > regular.area * 1.2


@pytest.mark.parametrize(
    "fields, match",
    [
        (dict(text="hi", font="Verra"), "did you mean 'Vera'"),
        (dict(text="hi", font="missing.ttf"), "does not exist"),
        (dict(text="福"), "no glyph"),
        (dict(text="   "), "no visible glyphs"),
    ],
)
def test_leaf_errors_are_scene_errors(fields, match):
    with pytest.raises(SceneError, match=match):
        evaluate(**fields)


def test_leaf_rejects_a_file_that_is_not_a_font(tmp_path):
    (tmp_path / "bad.ttf").write_bytes(b"not a font at all")
    with pytest.raises(SceneError, match="cannot read the font"):
        evaluate(tmp_path, text="A", font="bad.ttf")


@settings(max_examples=20, deadline=None)
@given(st.floats(0.5, 50))
def test_cubic_outlines_are_flattened_within_tolerance(tolerance):
    """CFF (OpenType) glyphs are cubic: the pen must flatten them too."""
    import numpy as np

    from papercut_compiler.text.glyphs import FlattenPen

    pen = FlattenPen(None, tolerance)
    p0, p1, p2, p3 = (0, 0), (0, 800), (1000, 800), (1000, 0)
    pen.moveTo(p0)
    pen.curveTo(p1, p2, p3)
    pen.closePath()
    (ring,) = pen.contours
    t = np.linspace(0, 1, 2001)[:, None]
    a, b, c, d = (np.array(p, float) for p in (p0, p1, p2, p3))
    exact = (1 - t) ** 3 * a + 3 * (1 - t) ** 2 * t * b + 3 * (1 - t) * t**2 * c + t**3 * d
    line = shapely.LineString(ring)
    assert max(line.distance(shapely.Point(q)) for q in exact[::20]) <= tolerance
    # and not needlessly fine: within 4x of the fewest uniform steps that could do
    assert len(ring) <= 4 * np.sqrt(3 * 1600 / (4 * tolerance)) + 4
