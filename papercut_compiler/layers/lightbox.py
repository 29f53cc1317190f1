"""The light-box preview of a layered scene: the stack lit from behind, beside it lit from the front.

Both views are composited in linear light from each layer's paper rasterised as a coverage mask
(supersampled, so edges are antialiased), then written as sRGB.

- Lit from behind (left): a warm panel behind the last layer. Paper is a diffuser: where a layer
  has paper, it glows with the light that reaches its back, which is the view behind it blurred
  and shifted by the gap to the sheet behind (a soft shadow of the layers behind), dimmed by its
  opacity and tinted by its colour. Where it has a hole, the view behind shows through sharply.
  So each overlap of paper is darker, as in a real light box.
- Lit from the front (right): each pixel shows the colour of its front-most paper (or the back
  of the box), darkened by the soft shadows of the layers in front of it, each shifted and
  blurred in proportion to its distance.

The view of the stack's own light (`Stack.light`: "back" for a light box, "front" for a shadow
box lit from the room) is on the left, the other beside it.

Deterministic: the same stack gives the same bytes (no metadata in the PNG, fixed compression).
"""

from __future__ import annotations

import functools
import math
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from shapely.geometry.base import BaseGeometry

    from .stack import Stack

MAX_PANEL_PIXELS = 2_500_000
"""Pixels of one view at most: a larger `dpi` is lowered to fit (before any raster is made)."""
MAX_STACK_PIXELS = 24_000_000
"""Mask pixels of all layers together at most (each a float32): a stack of many layers is
drawn at a lower resolution, so its masks stay under 100 MB."""
MAX_SHADOW_CASTERS = 6
"""In the front-lit view a surface takes the shadows of this many sheets in front of it at
most, the nearest (farther ones are blurred to a faint shade; this bounds the work)."""
SUPERSAMPLE = 3
"""Each mask is drawn at this many times the resolution, then averaged down (antialiasing)."""
SPARSE = 8
"""A surface of the front-lit view seen in under 1 / SPARSE of the pixels is lit pixel by pixel
where it is seen, not over the whole image (the same products, fewer of them)."""
SUBPIXEL_BITS = 4
"""Fractional bits of the polygon coordinates given to OpenCV's fill."""

PANEL = (1.0, 0.93, 0.80)
"""The light box's panel, linear RGB: a warm white."""
BOX_BACK = "#efe9dc"
"""The back of the box in the front-lit view, behind every layer."""
CANVAS = "#2e2e2e"
"""Around and between the two views."""
SHADOW_DIRECTION = (0.35, 0.5)
"""Shadow offset per mm of depth, in mm (right, down): the light comes from the upper left."""
BLUR_PER_MM = 0.6
"""Gaussian sigma of a shadow per mm of depth between the caster and the surface, in mm."""
EXPOSURE_TARGET = 0.5
"""The lit-from-behind view is exposed as a camera would for a light box: the brightest tenth of
the paper (pixels that do not see the panel straight) at this share of the panel's light or
above, the holes straight through left white. The tone curve is 1 - exp(-g x)."""
EXPOSURE_RANGE = (2.0, 40.0)
"""Bounds of that gain g: a stack of nearly opaque paper is not lit up as if it were clear."""
TINT_DEPTH = 0.6
"""How much a paper's lightness dims the light through it (its colour is kept): 1 would make
light through a dark paper as dark as the paper looks, 0 would keep only its hue."""
FRONT_SHADOW = 0.55
"""The share of the front light a layer's shadow takes from the surfaces behind it."""
FRONT_LIGHT = 0.92
"""Front-lit brightness of an unshadowed surface (1 would clip white paper)."""


def linear_rgb(color: str) -> tuple[float, float, float]:
    """'#rrggbb' -> linear RGB in 0..1 (the sRGB transfer undone)."""
    h = color.lstrip("#")
    out = []
    for k in range(3):
        c = int(h[2 * k : 2 * k + 2], 16) / 255.0
        out.append(c / 12.92 if c <= 0.04045 else ((c + 0.055) / 1.055) ** 2.4)
    return out[0], out[1], out[2]


def _srgb8(linear: np.ndarray) -> np.ndarray:
    """Linear RGB floats -> sRGB bytes (float32 through `_srgb_table`, the same bytes as the
    formula of `_srgb8_formula` and a few times faster)."""
    import numpy as np

    table = _srgb_table() if linear.dtype == np.float32 else None
    if table is None:
        return _srgb8_formula(linear)
    base, step = table
    c = np.clip(linear, np.float32(0), np.float32(1))
    at = (c * np.float32(SRGB_BINS)).astype(np.int32)  # exact: SRGB_BINS is a power of two
    out = base[at]
    out += c >= step[at]
    return out


def _srgb8_formula(linear: np.ndarray) -> np.ndarray:
    """Linear RGB floats -> sRGB bytes, by the sRGB transfer function."""
    import numpy as np

    c = np.clip(linear, 0.0, 1.0)
    s = np.where(c <= 0.0031308, c * 12.92, 1.055 * np.power(c, 1 / 2.4) - 0.055)
    return np.round(s * 255.0).astype(np.uint8)


SRGB_BINS = 4096
"""Float32 shares 0..1 are split into this many equal bins for `_srgb_table` (a power of two, so
a share's bin is exact; narrower than the closest two steps of the sRGB bytes, 1 / 3294)."""


@functools.cache
def _srgb_table() -> tuple[np.ndarray, np.ndarray] | None:
    """For each bin of SRGB_BINS (and 1.0 last): the byte `_srgb8_formula` gives its first
    float32, and the least float32 of the bin where the byte is one more (inf when none),
    found by bisection on the floats' bit patterns (ordered as the floats are, for floats >= 0).
    The formula is monotonic, so a share's byte is the first plus whether it reaches that
    float. None (the formula is used) if some bin held two steps, which it cannot."""
    import numpy as np

    first = np.arange(SRGB_BINS + 1, dtype=np.float32) / np.float32(SRGB_BINS)
    lo = first.view(np.int32).copy()
    hi = np.append(lo[1:] - 1, lo[-1])  # the last float32 of each bin
    base = _srgb8_formula(first)
    top = _srgb8_formula(hi.view(np.float32))
    if np.any(top.astype(int) - base > 1):
        return None
    steps = top > base
    a, b = lo.copy(), hi.copy()  # the byte is base at a; at b it is base + 1 where the bin steps
    while np.any(b - a > 1):
        mid = a + (b - a) // 2
        up = _srgb8_formula(mid.view(np.float32)) > base
        a = np.where(up, a, mid)
        b = np.where(up, mid, b)
    step = np.where(steps, b.view(np.float32), np.float32(np.inf)).astype(np.float32)
    return base, step


def panel_scale(stack: Stack, dpi: float) -> float:
    """Pixels per mm of each view: `dpi` / 25.4, lowered so one view has at most
    MAX_PANEL_PIXELS pixels and all the layers' masks MAX_STACK_PIXELS."""
    if not (math.isfinite(dpi) and dpi > 0):
        raise ValueError(f"dpi must be a positive number, not {dpi!r}")
    if not (stack.sheet_w > 0 and stack.sheet_h > 0):
        raise ValueError("the sheet must have a positive size")
    scale = dpi / 25.4
    pixels = min(MAX_PANEL_PIXELS, MAX_STACK_PIXELS / max(1, len(stack.layers)))
    most = math.sqrt(pixels / (stack.sheet_w * stack.sheet_h))
    return min(scale, most)


def coverage(paper: BaseGeometry, size: tuple[int, int], scale: float, sheet_h: float) -> np.ndarray:
    """The share of each pixel that `paper` covers (float32, rows top to bottom): the polygon
    rings filled even-odd at SUPERSAMPLE times the resolution, then averaged down."""
    return _Coverage(size, scale, sheet_h).mask(paper)


class _Coverage:
    """Draws coverage masks of one size, reusing one supersampled canvas (a fresh one per mask
    cost its page faults each time) and turning bytes into shares through a table."""

    def __init__(self, size: tuple[int, int], scale: float, sheet_h: float) -> None:
        import numpy as np

        self.size = size
        self.fine = SUPERSAMPLE * scale
        self.sheet_h = sheet_h
        w, h = size
        self.big = np.zeros((h * SUPERSAMPLE, w * SUPERSAMPLE), np.uint8)
        self.used = False
        # the same float32 product as `byte.astype(float32) * float32(1 / 255)`, once per byte
        self.share = (np.arange(256, dtype=np.float32) * np.float32(1 / 255)).reshape(1, 256)

    def mask(self, paper: BaseGeometry) -> np.ndarray:
        import cv2
        import numpy as np

        from ..regions import polygons_of

        one = 1 << SUBPIXEL_BITS
        rings = []
        for poly in polygons_of(paper):
            for ring in (poly.exterior, *poly.interiors):
                xy = np.asarray(ring.coords, dtype=np.float64)[:, :2]
                px = np.empty_like(xy)
                px[:, 0] = xy[:, 0] * self.fine - 0.5  # pixel centres at integer coordinates
                px[:, 1] = (self.sheet_h - xy[:, 1]) * self.fine - 0.5
                rings.append(np.round(px * one).astype(np.int32))
        if self.used:
            self.big.fill(0)
        if rings:
            cv2.fillPoly(self.big, rings, 255, cv2.LINE_8, SUBPIXEL_BITS)
            self.used = True
        small = cv2.resize(self.big, self.size, interpolation=cv2.INTER_AREA)
        return cv2.LUT(small, self.share)


def masks_of(stack: Stack, size: tuple[int, int], scale: float) -> list[np.ndarray]:
    """Each layer's coverage mask; layers of the same paper (the spacer frames, each the same
    shape) share one array, drawn once."""
    draw = _Coverage(size, scale, stack.sheet_h)
    drawn: dict[bytes, np.ndarray] = {}
    out = []
    for layer in stack.layers:
        key = layer.paper.wkb
        if key not in drawn:
            drawn[key] = draw.mask(layer.paper)
        out.append(drawn[key])
    return out


def _soft(mask: np.ndarray, depth_mm: float, scale: float) -> np.ndarray:
    """`mask` as seen `depth_mm` further back: shifted along SHADOW_DIRECTION and blurred
    (edges extend the border, so the sheet's own edge casts no shadow from outside it)."""
    import cv2
    import numpy as np

    if depth_mm <= 0:
        return mask
    dx, dy = (d * depth_mm * scale for d in SHADOW_DIRECTION)
    shift = np.float32([[1, 0, dx], [0, 1, dy]])
    h, w = mask.shape[:2]
    moved = cv2.warpAffine(mask, shift, (w, h), flags=cv2.INTER_LINEAR, borderMode=cv2.BORDER_REPLICATE)
    sigma = BLUR_PER_MM * depth_mm * scale
    if sigma < 0.3:
        return moved
    if sigma > 4:  # a large blur is cheaper at a lower resolution
        f = sigma / 2
        sw, sh = max(1, round(w / f)), max(1, round(h / f))
        low = cv2.resize(moved, (sw, sh), interpolation=cv2.INTER_AREA)
        low = cv2.GaussianBlur(low, (0, 0), sigmaX=sigma * sw / w, sigmaY=sigma * sh / h,
                               borderType=cv2.BORDER_REPLICATE)
        return cv2.resize(low, (w, h), interpolation=cv2.INTER_LINEAR)
    return cv2.GaussianBlur(moved, (0, 0), sigmaX=sigma, borderType=cv2.BORDER_REPLICATE)


def _gaps(stack: Stack) -> list[float]:
    """For each layer, the distance from its back face to the front face of the first sheet
    behind it that it does not touch (a spacer frame glued to its back is skipped: the light
    through the frame's window comes from further back); for the last layers, to the panel: the
    mean of those distances, or 5 mm when there are none."""
    layers = stack.layers
    gaps: list[float | None] = []
    for k, layer in enumerate(layers):
        back = layer.z + layer.thickness
        ahead = [other.z - back for other in layers[k + 1 :] if other.z - back > 1e-6]
        gaps.append(min(ahead) if ahead else None)
    known = [g for g in gaps if g is not None]
    panel = sum(known) / len(known) if known else 5.0
    return [panel if g is None else g for g in gaps]


def backlit(stack: Stack, masks: list[np.ndarray], scale: float) -> np.ndarray:
    """The stack lit from behind, linear RGB (rows, cols, 3)."""
    import numpy as np

    h, w = masks[0].shape if masks else (1, 1)
    view = np.empty((h, w, 3), np.float32)
    view[:] = np.tile(np.asarray(PANEL, np.float32), (w, 1))  # row by row: faster than a 3-vector
    for layer, mask, gap in reversed(list(zip(stack.layers, masks, _gaps(stack), strict=True))):
        lit = _soft(view, gap, scale)
        if lit is view:
            lit = view.copy()
        # lit * glow, each row as one run of w * 3 values (broadcasting the 3 channels is slow)
        rows = lit.reshape(h, w * 3)
        np.multiply(rows, np.tile(_glow(layer.color, layer.opacity), w), out=rows)
        _blend(view, lit, mask)
    paper = np.zeros((h, w), np.float32)
    for mask in masks:
        np.maximum(paper, mask, out=paper)
    return _expose(view, paper)


def _blend(view: np.ndarray, lit: np.ndarray, mask: np.ndarray) -> None:
    """view = mask * lit + (1 - mask) * view, in place, with the float32 rounding of that
    formula: where the mask is 1 it gives lit exactly, where it is 0 the view exactly, so only
    the pixels of a paper's edge are computed (a sheet has few)."""
    import cv2
    import numpy as np

    cv2.copyTo(lit, (mask == 1).view(np.uint8), view)
    edge = np.flatnonzero((mask > 0) & (mask < 1))
    if edge.size:
        m = mask.reshape(-1)[edge][:, None]
        flat = view.reshape(-1, 3)
        flat[edge] = m * lit.reshape(-1, 3)[edge] + (1 - m) * flat[edge]


def _glow(color: str, opacity: float) -> np.ndarray:
    """What share of each channel of the light behind it a paper passes (its colour, dimmed by
    its lightness to the power TINT_DEPTH, times 1 - opacity)."""
    import numpy as np

    c = np.asarray(linear_rgb(color), np.float32)
    top = float(c.max())
    tint = c / np.float32(top ** (1 - TINT_DEPTH)) if top > 0 else c
    return np.float32(1 - opacity) * tint


def _expose(view: np.ndarray, paper: np.ndarray) -> np.ndarray:
    """The lit-from-behind view's tone curve, its gain set from the light through the paper
    (`paper`: the share of each pixel covered by some layer; see EXPOSURE_TARGET). Computed in
    `view`'s own array, which it returns."""
    import numpy as np

    luminance = view @ np.asarray([0.2126, 0.7152, 0.0722], np.float32)
    lit = luminance[paper > 0.5]
    gain = EXPOSURE_RANGE[0]
    if lit.size:
        bright = float(np.percentile(lit, 90))
        if bright > 0:
            gain = -math.log(1 - EXPOSURE_TARGET) / bright
    g = np.float32(min(max(gain, EXPOSURE_RANGE[0]), EXPOSURE_RANGE[1]))
    # (1 - exp(-g view)) / (1 - exp(-g)), each step in place
    np.multiply(view, -g, out=view)
    np.exp(view, out=view)
    np.subtract(np.float32(1), view, out=view)
    np.divide(view, 1 - np.exp(-g), out=view)
    return view


def frontlit(stack: Stack, masks: list[np.ndarray], scale: float) -> np.ndarray:
    """The stack lit from the front, linear RGB (rows, cols, 3)."""
    import numpy as np

    h, w = masks[0].shape if masks else (1, 1)
    layers = stack.layers
    back_z = (layers[-1].z + layers[-1].thickness + _gaps(stack)[-1]) if layers else 0.0
    surfaces = [(layer.z, layer.color, mask) for layer, mask in zip(layers, masks, strict=True)]
    surfaces.append((back_z, BOX_BACK, np.ones((h, w), np.float32)))
    shade = _Shades(layers, masks, [z for z, _, _ in surfaces], scale)
    planes = np.zeros((3, h, w), np.float32)  # the view, a plane per channel
    seen = np.ones((h, w), np.float32)  # the share of each pixel not yet covered by paper in front
    share = np.empty((h, w), np.float32)
    light = np.empty((h, w), np.float32)
    part = np.empty((h, w), np.float32)  # one buffer for the products below, not one each
    for j, (z, color, mask) in enumerate(surfaces):
        np.multiply(seen, mask, out=share)
        casters = range(max(0, j - MAX_SHADOW_CASTERS), j)
        seen_in = np.count_nonzero(share)
        if not seen_in:  # hidden behind the paper in front
            shade.skip(casters, z)
            continue
        color_ = [np.float32(c) for c in linear_rgb(color)]
        seen_at = np.flatnonzero(share) if seen_in < share.size // SPARSE else None
        if seen_at is not None:  # a surface seen in few pixels (a spacer behind the front frame)
            got = share.reshape(-1)[seen_at]
            light_at = np.full(got.shape, FRONT_LIGHT, np.float32)
            for k in casters:
                np.multiply(light_at, shade.factor(k, z).reshape(-1)[seen_at], out=light_at)
            np.multiply(got, light_at, out=got)
            for plane, c in zip(planes, color_, strict=True):
                plane.reshape(-1)[seen_at] += got * c
        else:
            light.fill(FRONT_LIGHT)
            for k in casters:
                np.multiply(light, shade.factor(k, z), out=light)
            np.multiply(share, light, out=share)
            for plane, c in zip(planes, color_, strict=True):
                plane += np.multiply(share, c, out=part)
        seen *= np.subtract(np.float32(1), mask, out=part)
    return np.stack(planes, axis=-1)


class _Shades:
    """The share of the front light that each caster leaves on a surface behind it,
    1 - FRONT_SHADOW * its shadow there; the same paper at the same depth (the spacer frames,
    one shape at a regular spacing) is blurred once and kept until its last use."""

    def __init__(self, layers, masks: list[np.ndarray], zs: list[float], scale: float) -> None:
        self.layers, self.masks, self.scale = layers, masks, scale
        self.same = [next(i for i in range(k + 1) if masks[i] is masks[k]) for k in range(len(masks))]
        self.left: dict[tuple[int, float], int] = {}
        for j, z in enumerate(zs):
            for k in range(max(0, j - MAX_SHADOW_CASTERS), j):
                key = self._key(k, z)
                self.left[key] = self.left.get(key, 0) + 1
        self.kept: dict[tuple[int, float], np.ndarray] = {}

    def _key(self, k: int, z: float) -> tuple[int, float]:
        front = self.layers[k]
        return self.same[k], z - (front.z + front.thickness)

    def factor(self, k: int, z: float) -> np.ndarray:
        """1 - FRONT_SHADOW * the shadow of caster `k` on the surface at depth `z`."""
        import numpy as np

        key = self._key(k, z)
        self.left[key] -= 1
        got = self.kept.pop(key, None) if self.left[key] == 0 else self.kept.get(key)
        if got is None:
            shadow = _soft(self.masks[k], key[1], self.scale)
            got = shadow if shadow is not self.masks[k] else np.empty_like(shadow)
            np.multiply(shadow, np.float32(FRONT_SHADOW), out=got)
            np.subtract(np.float32(1), got, out=got)
            if self.left[key] > 0 and len(self.kept) < MAX_SHADOW_CASTERS:
                self.kept[key] = got
        return got

    def skip(self, casters: range, z: float) -> None:
        """The surface at depth `z` is hidden: its uses of the casters' shadows are not made."""
        for k in casters:
            key = self._key(k, z)
            self.left[key] -= 1
            if self.left[key] == 0:
                self.kept.pop(key, None)


def render_lightbox(stack: Stack, dpi: float) -> bytes:
    """A PNG of the stack lit from behind beside the stack lit from the front (the view of
    `stack.light` on the left), each the sheet's size at `dpi` (lowered as panel_scale says)."""
    import cv2
    import numpy as np

    if not stack.layers:
        raise ValueError("a stack needs at least one layer")
    scale = panel_scale(stack, dpi)
    w = max(1, round(stack.sheet_w * scale))
    h = max(1, round(stack.sheet_h * scale))
    masks = masks_of(stack, (w, h), scale)
    views = [_srgb8(backlit(stack, masks, scale)), _srgb8(frontlit(stack, masks, scale))]
    if stack.light == "front":
        views.reverse()
    pad = max(4, round(min(w, h) * 0.04))
    width = 2 * w + 3 * pad
    canvas = np.empty((h + 2 * pad, width, 3), np.uint8)
    # one row of the colour copied to every row (numpy broadcasts a 3-vector slowly)
    canvas[:] = np.tile(_srgb8(np.asarray(linear_rgb(CANVAS), np.float32)), (width, 1))
    canvas[pad : pad + h, pad : pad + w] = views[0]
    canvas[pad : pad + h, 2 * pad + w : 2 * pad + 2 * w] = views[1]
    canvas = cv2.cvtColor(canvas, cv2.COLOR_RGB2BGR)  # OpenCV's channel order
    ok, data = cv2.imencode(".png", canvas, [cv2.IMWRITE_PNG_COMPRESSION, 6])
    if not ok:  # pragma: no cover - OpenCV refuses only an empty image
        raise RuntimeError("OpenCV could not encode the light-box PNG")
    return data.tobytes()
