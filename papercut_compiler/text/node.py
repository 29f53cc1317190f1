"""The `text` leaf: glyph outlines from a font, as paper (default) or holes.

A word, or a letter such as "i", is several pieces of paper: as paper the leaf gives Pieces
(or a Region when the text is one piece, like "O"), and an operator (`over`, `union`, ...)
joins them to a shape that holds them. The counters of letters (O, A, B) are holes. Glyph
outlines are flattened to the scene's tolerance; kerning pairs come from the font's `kern` table.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field

from ..registry import node_kind, node_precheck
from ..schema.base import Length, Point, PositiveLength, ShapeRole

if TYPE_CHECKING:
    from pathlib import Path

    from ..context import EvalContext
    from ..errors import Diagnostic
    from ..precheck import PrecheckContext

BUNDLED_FILES = {
    "Vera": "Vera.ttf",
    "Vera-Bold": "VeraBd.ttf",
    "Vera-Italic": "VeraIt.ttf",
    "Vera-BoldItalic": "VeraBI.ttf",
}
"""Fonts that need no file: the Bitstream Vera faces reportlab bundles (reportlab/fonts)."""
BUNDLED_NAMES = tuple(BUNDLED_FILES)


class Text(ShapeRole):
    """Text set in a TrueType or OpenType font. As paper a word (or an "i") is several pieces:
    join them to a shape with an operator (over, union, ...). As holes, the counters of O, A, B
    would be islands that fall out: `stencil: true` bridges each to the paper around it, as
    stencil fonts do, so a word can be cut as holes."""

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
    stencil: bool = Field(
        False,
        description="With as: holes, bridge each counter (the inside of O, A, B) to the paper "
        "around it, vertically or horizontally across its thinnest stroke, as stencil fonts do; "
        "the bridges are a twelfth of the size wide (at least the bridge node's default).",
    )

    file_fields = ("font",)

    def named_files(self) -> dict[str, str]:
        return super().named_files() if is_font_file(self.font) else {}


def is_font_file(font: str) -> bool:
    """Whether a `font` names a file (beside the scene) rather than a bundled face."""
    return font not in BUNDLED_NAMES and (
        font.lower().endswith((".ttf", ".otf", ".ttc")) or "/" in font
    )


def unknown_font(node: Text, base_dir: Path) -> str:
    """The message for a `font` that is neither a bundled name nor a font file, with the
    nearest of the bundled names and the font files beside the scene."""
    from ..errors import did_you_mean

    try:
        beside = sorted(
            p.name for p in base_dir.iterdir() if p.suffix.lower() in (".ttf", ".otf", ".ttc")
        )
    except OSError:
        beside = []
    return (
        f"unknown font '{node.font}'{did_you_mean(node.font, (*BUNDLED_NAMES, *beside))}; "
        f"use one of {', '.join(BUNDLED_NAMES)} or a .ttf/.otf file"
    )


def bundled_font_file(name: str) -> Path:
    """The file of a bundled font, found without importing reportlab (check stays fast)."""
    import importlib.util
    from pathlib import Path

    spec = importlib.util.find_spec("reportlab")
    return Path(spec.origin).parent / "fonts" / BUNDLED_FILES[name]


def text_problems(node: Text, file: Path, max_letters: int) -> list[tuple[str, str]]:
    """(message, field) of what is wrong with the text in this font, read from the font's
    tables (fontTools, no outline drawn): too many letters, a file that is not a font, a
    character the font lacks, nothing to see. For the pre-check and the build."""
    letters = sum(1 for ch in node.text if ch != "\n")
    if letters > max_letters:
        return [(f"the text has {letters} letters, over the limit of {max_letters}", "text")]
    from fontTools.ttLib import TTFont

    try:
        with TTFont(str(file), lazy=True) as font:
            cmap = font.getBestCmap() or {}
            font["head"].unitsPerEm  # noqa: B018 -- a font without these tables cannot be set
            font["hmtx"]  # noqa: B018
            for ch in node.text:
                if ch != "\n" and ord(ch) not in cmap:
                    return [(f"the font has no glyph for {ch!r} (U+{ord(ch):04X})", "text")]
            if "glyf" in font:
                glyf = font["glyf"]
                names = {cmap[ord(ch)] for ch in node.text if ch != "\n"}
                if all(glyf[name].numberOfContours == 0 for name in names):
                    return [("the text has no visible glyphs", "text")]
    except Exception as e:  # fontTools raises many kinds on a file that is not a font
        return [(f"cannot read the font '{node.font}': {e}", "font")]
    return []


def _font_file(node: Text, ctx: EvalContext):
    if node.font in BUNDLED_NAMES:
        return bundled_font_file(node.font)
    if is_font_file(node.font):
        return ctx.path(node.font, "font")
    ctx.fail(unknown_font(node, ctx.base_dir), "font")


STENCIL_NEEDS_HOLES = "stencil: true bridges the counters of letters cut as holes; add as: holes"


@node_precheck(Text)
def _text_check(node: Text, pctx: PrecheckContext) -> list[Diagnostic]:
    if node.stencil and node.as_ != "holes":
        return [pctx.error(STENCIL_NEEDS_HOLES, "stencil")]
    if node.font in BUNDLED_NAMES:
        file = bundled_font_file(node.font)
    elif is_font_file(node.font):
        file = pctx.file(node.font)
        if file is None:
            return []  # the file checks report it
    else:
        return [pctx.error(unknown_font(node, pctx.base_dir), "font")]
    return [
        pctx.error(msg, field) for msg, field in text_problems(node, file, pctx.limits.max_letters)
    ]


@node_kind(Text)
def text(node: Text, ctx: EvalContext):
    import shapely

    from ..regions import as_pattern, as_pieces
    from .glyphs import Layout, MissingGlyph, text_outline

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
    for msg, field in text_problems(node, file, ctx.limits.max_letters):
        ctx.fail(msg, field)
    try:
        geom = text_outline(node.text, file, layout, ctx.tolerance)
    except MissingGlyph as e:
        ctx.fail(str(e), "text")
    except Exception as e:  # fontTools raises many kinds on a file that is not a font
        ctx.fail(f"cannot read the font '{node.font}': {e}", "font")
    ctx.check_vertices(len(shapely.get_coordinates(geom)))
    if geom.is_empty:
        ctx.fail("the text has no visible glyphs", "text")
    if node.stencil:
        if node.as_ != "holes":
            ctx.fail(STENCIL_NEEDS_HOLES, "stencil")
        from ..bridge.node import stencil_holes

        geom = stencil_holes(geom, ctx, node.size)
    return as_pattern(geom) if node.as_ == "holes" else as_pieces(geom)
