"""Text as paper: glyph outlines from a TrueType or OpenType font, read with fontTools.

Quadratic (TrueType) and cubic (CFF) outline pieces are flattened to the chord tolerance; a
glyph is the area inside an odd number of its contours, so the counters of O, A and B are holes.
The default fonts are the Bitstream Vera faces that reportlab ships (reportlab/fonts).
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path

import numpy as np
import shapely
import shapely.affinity
from fontTools.pens.basePen import BasePen
from fontTools.ttLib import TTFont
from shapely.geometry.base import BaseGeometry

from ..leaves.svgpath import fill_rings
from ..regions import GRID
from .node import BUNDLED_FILES as BUNDLED


def bundled_font(name: str) -> Path:
    """The file of a bundled font name (a key of BUNDLED)."""
    import reportlab

    return Path(reportlab.__file__).parent / "fonts" / BUNDLED[name]


class FlattenPen(BasePen):
    """A fontTools pen that records contours as polylines within `tolerance` font units."""

    def __init__(self, glyph_set, tolerance: float):
        super().__init__(glyph_set)
        self.tolerance = tolerance
        self.contours: list[np.ndarray] = []
        self._current: list[tuple[float, float]] = []

    def _moveTo(self, pt):
        self._flush()
        self._current = [pt]

    def _lineTo(self, pt):
        self._current.append(pt)

    def _qCurveToOne(self, p1, p2):
        p0 = np.asarray(self._getCurrentPoint(), float)
        a, b = np.asarray(p1, float), np.asarray(p2, float)
        # Uniform steps on a quadratic stray at most |p0 - 2 p1 + p2| / (4 n^2) from the curve.
        n = _steps(np.hypot(*(p0 - 2 * a + b)) / 4, self.tolerance)
        t = np.linspace(0, 1, n + 1)[1:, None]
        self._current.extend(map(tuple, (1 - t) ** 2 * p0 + 2 * (1 - t) * t * a + t**2 * b))

    def _curveToOne(self, p1, p2, p3):
        p0 = np.asarray(self._getCurrentPoint(), float)
        a, b, c = (np.asarray(p, float) for p in (p1, p2, p3))
        # A cubic's second derivative is at most 6 max|second differences|: stray <= 3m / (4 n^2).
        m = max(np.hypot(*(p0 - 2 * a + b)), np.hypot(*(a - 2 * b + c)))
        n = _steps(3 * m / 4, self.tolerance)
        t = np.linspace(0, 1, n + 1)[1:, None]
        pts = (1 - t) ** 3 * p0 + 3 * (1 - t) ** 2 * t * a + 3 * (1 - t) * t**2 * b + t**3 * c
        self._current.extend(map(tuple, pts))

    def _closePath(self):
        self._flush()

    def _endPath(self):
        self._flush()

    def _flush(self):
        if len(self._current) >= 3:
            self.contours.append(np.asarray(self._current, float))
        self._current = []


def _steps(bound: float, tolerance: float) -> int:
    return max(1, math.ceil(math.sqrt(bound / tolerance))) if bound > 0 else 1


@dataclass(frozen=True)
class Layout:
    """How a text block is set: em size in mm, anchor point, alignment, spacing."""

    size: float
    at: tuple[float, float]
    align: str = "center"
    valign: str = "middle"
    letter_spacing: float = 0.0
    line_spacing: float = 1.2
    kerning: bool = True


class MissingGlyph(ValueError):
    """The font has no glyph for a character of the text."""


def _kerning(font: TTFont) -> dict[tuple[str, str], int]:
    if "kern" not in font:
        return {}
    pairs: dict[tuple[str, str], int] = {}
    for table in font["kern"].kernTables:
        pairs.update(getattr(table, "kernTable", {}) or {})
    return pairs


def text_outline(text: str, font_file: Path, layout: Layout, tolerance: float) -> BaseGeometry:
    """The glyphs of `text` (lines split at newlines) as shapely geometry in sheet mm, y up."""
    font = TTFont(str(font_file), lazy=True)
    cmap = font.getBestCmap() or {}
    glyphs = font.getGlyphSet()
    hmtx = font["hmtx"]
    kern = _kerning(font) if layout.kerning else {}
    scale = layout.size / font["head"].unitsPerEm
    cache: dict[str, BaseGeometry] = {}

    def outline(name: str) -> BaseGeometry:
        if name not in cache:
            pen = FlattenPen(glyphs, tolerance / scale)
            glyphs[name].draw(pen)
            cache[name] = fill_rings(pen.contours, "evenodd")
        return cache[name]

    placed: list[BaseGeometry] = []
    for row, line in enumerate(text.split("\n")):
        x, prev, parts = 0.0, None, []
        for ch in line:
            name = cmap.get(ord(ch))
            if name is None:
                raise MissingGlyph(f"the font has no glyph for {ch!r} (U+{ord(ch):04X})")
            if prev is not None:
                x += kern.get((prev, name), 0) * scale + layout.letter_spacing
            g = outline(name)
            if not g.is_empty:
                g = shapely.affinity.scale(g, scale, scale, origin=(0, 0))
                parts.append(
                    shapely.affinity.translate(g, x, -row * layout.line_spacing * layout.size)
                )
            x += hmtx[name][0] * scale
            prev = name
        shift = {"left": 0.0, "center": -x / 2, "right": -x}[layout.align]
        placed.extend(shapely.affinity.translate(g, shift, 0) for g in parts)
    ink = shapely.union_all(placed, grid_size=GRID)
    if ink.is_empty:
        return ink
    _, y0, _, y1 = ink.bounds
    dy = {"baseline": 0.0, "bottom": -y0, "middle": -(y0 + y1) / 2, "top": -y1}[layout.valign]
    return shapely.affinity.translate(ink, layout.at[0], layout.at[1] + dy)
