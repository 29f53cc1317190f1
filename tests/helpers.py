"""Set-ups that several test files share: writing a scene, the small shadow box the layered
tests build, and the bridge tests' raster piece count and width check (conftest.py holds the
paths, the CLI runner and the system tools)."""

from __future__ import annotations

import textwrap
from pathlib import Path

import numpy as np
import shapely

STACK_HEAD = """\
version: 1
name: test stack
sheet: {width: 120mm, height: 100mm, margin: 5mm}
"""

STACK_NODES = """\
nodes:
  frame: {kind: frame, border: 8}
  panel: {kind: rectangle, center: [60, 50], size: [110, 90]}
  window: {kind: rectangle, center: [60, 50], size: [90, 70], corner_radius: 5}
  front: {kind: difference, a: panel, b: window}
  hill: {kind: ellipse, center: [60, 15], radii: [54, 25]}
  hills: {kind: union, a: frame, b: {kind: intersect, a: panel, b: hill}}
  bar: {kind: rectangle, center: [60, 50], size: [110, 3]}
  moon: {kind: union, a: frame, b: bar}
  disc: {kind: circle, radius: 20, center: [60, 55]}
"""

STACK_LAYERS = """\
layers:
  - {design: front, material: {color: "#1b1b1b"}}
  - {design: hills}
  - {design: moon, spacer: 5mm}
  - {design: {kind: union, a: frame, b: {kind: union, a: disc, b: bar}}, name: back}
"""
"""Four layers (a window frame, hills, a bar, a disc on a bar), each one piece with paper at
the corners for the registration holes; the front one's window frames the spacers."""


def write_scene(folder: Path, text: str, name: str = "scene.yaml") -> Path:
    """`text` (dedented, so it may be written indented in a test) as folder/name."""
    path = folder / name
    path.write_text(textwrap.dedent(text))
    return path


def stack_scene(
    folder: Path, stack: str = "stack: {spacing: 3mm, spacers: true}\n", outputs: str = "[pdf, hpgl, svg]"
) -> Path:
    """The four-layer shadow box as folder/stack.yaml, with this `stack:` line and outputs."""
    text = STACK_HEAD + f"outputs: {outputs}\n" + STACK_NODES + STACK_LAYERS + stack
    return write_scene(folder, text, "stack.yaml")


def raster_pieces(geom, px_per_mm: float = 5.0) -> int:
    """Pieces of paper counted on a raster (4-connected), independently of shapely's topology:
    each pixel centre is tested inside the geometry, then the pixels are labelled."""
    from scipy import ndimage

    x0, y0, x1, y1 = geom.bounds
    xs = np.arange(x0, x1, 1 / px_per_mm) + 0.5 / px_per_mm
    ys = np.arange(y0, y1, 1 / px_per_mm) + 0.5 / px_per_mm
    gx, gy = np.meshgrid(xs, ys)
    inside = shapely.contains_xy(geom, gx, gy)
    _, count = ndimage.label(inside)
    return int(count)


def bridge_widths_ok(geom, width: float) -> bool:
    """No neck narrower than just under `width`, as the manufacturability code measures it."""
    from papercut_compiler.context import Sheet
    from papercut_compiler.manufacture.rules import check_manufacturable
    from papercut_compiler.manufacture.settings import Material
    from papercut_compiler.regions import as_region

    material = Material(min_bridge=0.98 * width, min_strip=0, min_hole=0, min_web=0)
    found = check_manufacturable(as_region(geom), material, Sheet(1000, 1000, 0))
    return not [v for v in found if v.rule == "bridge"]
