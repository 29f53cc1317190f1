"""The `text` leaf: glyph outlines from a font, as paper (default) or holes.

A word, or a letter such as "i", is several pieces of paper: as paper the leaf gives Pieces
(or a Region when the text is one piece, like "O"), and an operator (`over`, `union`, ...)
joins them to a shape that holds them. The counters of letters (O, A, B) are holes. Glyph
outlines are flattened to the scene's tolerance; kerning pairs come from the font's `kern` table.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field

from ..registry import node_kind
from ..schema.base import Length, Point, PositiveLength, ShapeRole

if TYPE_CHECKING:
    from ..context import EvalContext

BUNDLED_NAMES = ("Vera", "Vera-Bold", "Vera-Italic", "Vera-BoldItalic")
"""Fonts that need no file: the Bitstream Vera faces reportlab bundles (patterns/text.py)."""


class Text(ShapeRole):
    """Text set in a TrueType or OpenType font. As paper a word (or an "i") is several pieces:
    join them to a shape with an operator (over, union, ...). As holes, the counters of O, A, B
    would be islands that fall out, so the design check refuses them: cut letters as paper."""

    kind: Literal["text"]
    text: str = Field(min_length=1, description="The text; a newline starts another line.")
    font: str = Field(
        "Vera",
        min_length=1,
        description="A bundled font (Vera, Vera-Bold, Vera-Italic, Vera-BoldItalic) or a .ttf/.otf file.",
    )
    size: PositiveLength = Field(20.0, description="The font size (the em), e.g. 72pt or 25mm.")
    at: Point | None = Field(None, description="The anchor point (default: the sheet's centre).")
    align: Literal["left", "center", "right"] = Field(
        "center", description="Which end of each line is at `at`."
    )
    valign: Literal["baseline", "bottom", "middle", "top"] = Field(
        "middle",
        description="baseline: the first line's baseline is at `at`; else the ink's bottom, middle or top.",
    )
    letter_spacing: Length = Field(
        0.0, description="Extra space between letters (negative: tighter)."
    )
    line_spacing: float = Field(1.2, gt=0, description="Distance between baselines, in font sizes.")
    kerning: bool = Field(True, description="Apply the font's kerning pairs.")

    file_fields = ("font",)

    def named_files(self) -> dict[str, str]:
        return super().named_files() if is_font_file(self.font) else {}


def is_font_file(font: str) -> bool:
    """Whether a `font` names a file (beside the scene) rather than a bundled face."""
    return font not in BUNDLED_NAMES and (
        font.lower().endswith((".ttf", ".otf", ".ttc")) or "/" in font
    )


def _font_file(node: Text, ctx: EvalContext):
    from ..patterns.text import bundled_font

    if node.font in BUNDLED_NAMES:
        return bundled_font(node.font)
    if is_font_file(node.font):
        return ctx.path(node.font, "font")
    from ..errors import did_you_mean

    ctx.fail(
        f"unknown font '{node.font}'{did_you_mean(node.font, BUNDLED_NAMES)}; "
        f"use one of {', '.join(BUNDLED_NAMES)} or a .ttf/.otf file",
        "font",
    )


@node_kind(Text)
def text(node: Text, ctx: EvalContext):
    import shapely

    from ..patterns.text import Layout, MissingGlyph, text_outline
    from ..regions import as_pattern, as_pieces

    at = node.at if node.at is not None else (ctx.sheet.width / 2, ctx.sheet.height / 2)
    layout = Layout(
        size=node.size,
        at=at,
        align=node.align,
        valign=node.valign,
        letter_spacing=node.letter_spacing,
        line_spacing=node.line_spacing,
        kerning=node.kerning,
    )
    file = _font_file(node, ctx)
    try:
        geom = text_outline(node.text, file, layout, ctx.tolerance)
    except MissingGlyph as e:
        ctx.fail(str(e), "text")
    except Exception as e:  # fontTools raises many kinds on a file that is not a font
        ctx.fail(f"cannot read the font '{node.font}': {e}", "font")
    ctx.check_vertices(len(shapely.get_coordinates(geom)))
    if geom.is_empty:
        ctx.fail("the text has no visible glyphs", "text")
    return as_pattern(geom) if node.as_ == "holes" else as_pieces(geom)
