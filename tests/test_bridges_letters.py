"""Every letter and digit of the Vera faces and of DejaVu Sans cut as holes with stencil
bridges: one piece, no more bridges than counters, and no violation of the material's rules
that the bridges made. The baseline is the cut without bridges: its violations, and the places
where the glyph itself is narrower than a cut (a join of Vera Italic's b is 0.595 mm at 12 mm:
any bridge through the bowl makes it a slit the rule reports, which is the face's doing)."""

from __future__ import annotations

from pathlib import Path

import pytest
import shapely
from shapely.geometry import box

from papercut_compiler.bridge.solve import Options, bridge_holes, hold_for
from papercut_compiler.context import Sheet
from papercut_compiler.manufacture.measure import thin_parts
from papercut_compiler.manufacture.rules import CHECKS, check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import as_pieces, as_region, polygons_of
from papercut_compiler.text.glyphs import Layout, bundled_font, text_outline

CHARS = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789"
DEJAVU = Path("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf")
MATERIAL = Material()
SHEET = Sheet(1000, 1000, 0)
OPTIONS = Options(width=0.75, clearance=0.6, style="stencil", hold=hold_for(0.5, 0.5))  # this material's defaults


def faces():
    out = [pytest.param(bundled_font(n), id=n) for n in ("Vera", "Vera-Bold", "Vera-Italic", "Vera-BoldItalic")]
    skip = pytest.mark.skipif(not DEJAVU.is_file(), reason="DejaVu Sans is not installed (Debian package fonts-dejavu-core)")
    return [*out, pytest.param(DEJAVU, id="DejaVuSans", marks=skip)]


def baseline(paper, glyph):
    """Where the cut before bridging breaks a rule or the glyph is narrower than a cut."""
    found = []
    for rule in ("web", "strip", "hole", "bridge"):
        for p in polygons_of(as_pieces(paper).geometry):  # on the grid, as the design will be
            found.extend(shapely.Point(v.location) for v in CHECKS[rule](p, MATERIAL, SHEET, "error", "shapely"))
    found.extend(t.polygon for t in thin_parts(glyph, MATERIAL.min_hole / 2))
    return shapely.union_all(found).buffer(0.3)


@pytest.mark.parametrize("font", faces())
def test_every_letter_cut_as_holes_is_one_piece(font):
    problems = []
    for k, ch in enumerate(CHARS):
        glyph = text_outline(ch, font, Layout(size=12.0, at=(20.0 + 20 * k, 20.0)), 0.02)
        counters = sum(len(p.interiors) for p in polygons_of(glyph))
        holes, plan = bridge_holes(glyph, OPTIONS)
        x0, y0, x1, y1 = glyph.bounds
        frame = box(x0 - 3, y0 - 3, x1 + 3, y1 + 3)
        paper = frame.difference(holes)
        pieces = polygons_of(paper)
        if len(pieces) != 1 or plan.stranded or len(plan.bridges) > counters:
            problems.append(f"{ch}: {len(pieces)} pieces, {len(plan.bridges)} bridges, {counters} counters")
            continue
        before = baseline(frame.difference(glyph), glyph)
        for v in check_manufacturable(as_region(paper), MATERIAL, SHEET):
            if not before.contains(shapely.Point(v.location)):
                problems.append(f"{ch}: {v.text()}")
    assert problems == []
