"""The image leaf's steps in the paper's order, from node fields to geometry in mm.

Section 3.1: foreground, blur, value, layers; then polarity; Section 3.2: connectivity,
two closes, vectorisation. Between connecting and closing, the raster is fitted to the scene's
material (not in the paper, which cut by hand): strips and bridges thinner than min_bridge or
min_strip are widened, and the closes are at least min_hole wide, so a one-pixel path of
Section 3.2 becomes a bridge a blade can leave. Each failure is a StepError at its field.
"""

from __future__ import annotations

import re
from contextlib import contextmanager
from typing import TYPE_CHECKING, Any

import numpy as np

from . import StepError
from .cleanup import close_twice, widen_thin
from .connect import connect_components
from .coords import point_px, polygon_mask, rect_mask
from .edges import canny, difference_of_gaussians
from .source import read_image, read_mask
from .threshold import (
    Layer,
    blur,
    feather_weight,
    feathered_threshold,
    multilayer_threshold,
    threshold,
    value,
)
from .vectorize import Placement, boundary_edges, vectorize

if TYPE_CHECKING:
    from ..context import EvalContext


def pixels(size: float | str, pixel_mm: float) -> float:
    """A PixelsOrLength field in pixels: `2px` as written, a length in mm divided by the pixel size."""
    if isinstance(size, str):
        return float(re.match(r"\s*([-+0-9.eE]+)", size).group(1))
    return float(size) / pixel_mm


def area_pixels(area: float | str, pixel_mm: float) -> int:
    """An Area field as a count of pixels (mm² by default)."""
    if isinstance(area, str):
        number = float(re.match(r"\s*([0-9.]+)", area).group(1))
        return int(np.ceil(number)) if area.endswith("px") else int(np.ceil(number / pixel_mm**2))
    return int(np.ceil(float(area) / pixel_mm**2))


@contextmanager
def at(*loc: object):
    """Prefix the loc of a StepError raised inside with the field it belongs to."""
    try:
        yield
    except StepError as exc:
        raise StepError(str(exc), *loc, *exc.loc) from exc


def foreground(fg: Any, rgb: np.ndarray, ctx: EvalContext, pixel_mm: float) -> np.ndarray | None:
    """The foreground mask from the node's `foreground` hint, or None (the whole image)."""
    from .foreground import grabcut, scissors

    if fg is None:
        return None
    shape = rgb.shape[:2]
    if fg.kind == "mask":
        return read_mask(ctx.path(fg.src, "foreground", "src"), shape, ctx.limits.max_pixels)
    if fg.kind == "grabcut":
        rect = None
        if fg.rect is not None:
            rect_mask(fg.rect, shape, "rect")
            rect = (*point_px(fg.rect[0:2], shape), *point_px(fg.rect[2:4], shape))
        strokes = {
            name: [
                [_inside(point_px(p, shape), shape, name, i, j) for j, p in enumerate(s)]
                for i, s in enumerate(getattr(fg, name))
            ]
            for name in ("paper", "background")
        }
        width = max(pixels(fg.stroke, pixel_mm), 1.0)
        mask = grabcut(rgb, rect, strokes["paper"], strokes["background"], width, fg.iterations)
    else:
        anchors = [
            _inside(point_px(p, shape), shape, "anchors", i) for i, p in enumerate(fg.anchors)
        ]
        mask = scissors(rgb, anchors)
    if not mask.any():
        raise StepError("the foreground is empty")
    return mask


def _inside(pt: tuple[float, float], shape: tuple[int, int], *loc: object) -> tuple[float, float]:
    if not (0 <= pt[0] <= shape[1] and 0 <= pt[1] <= shape[0]):
        raise StepError(
            f"the point [{pt[0]:g}, {pt[1]:g}] px is outside the {shape[1]} x {shape[0]} image",
            *loc,
        )
    return pt


def layer(
    spec: Any,
    values: np.ndarray,
    original: np.ndarray,
    pixel_mm: float,
    up: int = 1,
    fg: np.ndarray | None = None,
) -> Layer:
    """One layer of the node as a Layer: its paper pixels, its region and its merge.

    `up` is the node's upsample: the images are that many times the photograph's size, its
    region is drawn on the photograph's pixels, and its px lengths are the photograph's.
    `fg` is the foreground, if any. A layer's paper outside its region and outside the
    foreground is unspecified (the merge takes its region's, and the paper is cleared outside
    the foreground after it), which lets the difference of Gaussians blur only around them."""
    shape = values.shape
    region = None
    if spec.rect is not None:
        region = _repeat(rect_mask(spec.rect, _photo(shape, up), "rect"), up)
    elif spec.polygon is not None:
        region = _repeat(polygon_mask(spec.polygon, _photo(shape, up), "polygon"), up)

    def px(size: float | str) -> float:
        return pixels(size, pixel_mm * up) * up

    if spec.kind == "threshold":
        paper = threshold(values, *spec.interval, "interval")
        band = None if spec.feather is None else px(spec.feather)
        weight = feather_weight(region, band) if region is not None else None
        if weight is not None:
            paper = feathered_threshold(values, *spec.interval, weight, spec.merge)
    elif spec.kind == "canny":
        paper = canny(original, spec.low, spec.high, px(spec.width))
    else:
        sigma = max(px(spec.sigma), 0.3)
        # only its paper inside its region and the foreground counts: blur around those
        keep = fg if region is None else region if fg is None else region & fg
        paper = difference_of_gaussians(
            original, sigma, spec.k, spec.threshold, px(spec.width), keep=keep
        )
    return Layer(paper, region, spec.merge)


def _photo(shape: tuple[int, ...], up: int) -> tuple[int, int]:
    return shape[0] // up, shape[1] // up


def _repeat(mask: np.ndarray, up: int) -> np.ndarray:
    """A mask on the photograph's pixels on the upsampled ones (each pixel `up` x `up`)."""
    return mask if up == 1 else np.repeat(np.repeat(mask, up, axis=0), up, axis=1)


def upsampled(rgb: np.ndarray, fg: np.ndarray | None, up: int):
    """The photograph at `up` times its size (bicubic), and its foreground, its edge blurred
    by a pixel of the photograph so that the foreground's stairs do not become the outline's."""
    import cv2

    h, w = rgb.shape[:2]
    big = cv2.resize(rgb, (w * up, h * up), interpolation=cv2.INTER_CUBIC)
    if fg is None:
        return big, None
    soft = cv2.resize(fg.astype(np.float32), (w * up, h * up), interpolation=cv2.INTER_LINEAR)
    soft = cv2.GaussianBlur(soft, (0, 0), float(up), borderType=cv2.BORDER_REPLICATE)
    return big, soft >= 0.5


def run_image(node: Any, ctx: EvalContext):
    """Every step of Section 3 for an `image` node; shapely geometry in mm on the sheet."""
    from .node import image_problems

    rgb = read_image(ctx.path(node.src, "src"), ctx.limits.max_pixels)
    h, w = rgb.shape[:2]
    # the pre-check's rules (regions inside the image, kernels no larger than it), again
    # here for a caller that skipped it: the work below grows with the kernels
    material = getattr(ctx, "material", None)
    for message, loc in image_problems(node, (w, h), material, ctx.limits.max_pixels):
        raise StepError(message, *loc)
    pixel_mm = node.width / w if node.width is not None else node.height / h
    with at("foreground"):
        fg = foreground(node.foreground, rgb, ctx, pixel_mm)
    up = node.upsample
    if up > 1:
        rgb, fg = upsampled(rgb, fg, up)
        h, w = rgb.shape[:2]

    def px(size: float | str) -> float:  # px lengths are the photograph's pixels
        return pixels(size, pixel_mm) * up

    specks = area_pixels(node.connect.drop_specks_below, pixel_mm) * up * up
    pixel_mm /= up
    with at("blur"):
        values = value(blur(rgb, px(node.blur), keep=fg), node.value)
    original = value(rgb, node.value)
    if fg is not None:
        # Outside the foreground the image is white: no paper, and no path may cross it.
        values = np.where(fg, values, 255.0)
        original = np.where(fg, original, 255.0)
    layers = []
    for i, spec in enumerate(node.layers):
        with at("layers", i):
            layers.append(layer(spec, values, original, pixel_mm, up, fg))
    with at():
        paper = multilayer_threshold(layers, (h, w))
    free = fg if fg is not None else np.ones((h, w), bool)
    level = np.clip(np.rint(values), 0, 255).astype(np.int64)
    if node.polarity == "negative":
        paper = ~paper
        level = 255 - level
    paper &= free
    limits = ctx.limits
    with at("connect"):
        outline_within(paper, limits.max_vertices, "the thresholded paper", BEFORE)
        parts_within(paper, limits.max_image_components, "the thresholded paper", BEFORE, pieces=True)
        connected = connect_components(paper, level, free, node.connect.strategy, specks)
    # Fit the raster to the material: bridges and strips no thinner than the blade can leave,
    # holes and slits no narrower than it can cut (the close).
    width = max(getattr(material, "min_bridge", 0.0), getattr(material, "min_strip", 0.0))
    hole = getattr(material, "min_hole", 0.0)
    widened = widen_thin(connected.paper, width / pixel_mm + 1 if width > 0 else 0, free)
    with at("close"):
        blade = int(np.ceil(hole / pixel_mm)) + 2 if hole > 0 else 0
        size = max(int(round(px(node.close))), blade)
        cleaned = close_twice(widened, size, free)
    tolerance = node.tolerance if node.tolerance is not None else ctx.tolerance
    place = Placement(node.at[0], node.at[1], pixel_mm, h)
    with at("close"):
        outline_within(cleaned, limits.max_vertices, "the cleaned paper", AFTER)
        parts_within(cleaned, limits.max_image_holes, "the cleaned paper", AFTER, pieces=False)
    return vectorize(cleaned, place, tolerance, px(node.smoothing))


BEFORE = "blur the photograph (`blur`), widen the layers' intervals, or use fewer pixels"
AFTER = "raise `close` or the material's min_hole, or use fewer pixels"


def parts_within(paper: np.ndarray, limit: int, of: str, advice: str, pieces: bool) -> None:
    """StepError if `paper` has more than `limit` holes, or pieces and holes together with
    `pieces`, counted by OpenCV's labelling in one pass. 4-connected: half-and-half noise
    percolates 8-connected (one piece of paper and one hole), not 4-connected."""
    import cv2

    mask = np.ascontiguousarray(paper, dtype=np.uint8)
    count = cv2.connectedComponents(1 - mask, connectivity=4)[0] - 1
    if pieces:
        count += cv2.connectedComponents(mask, connectivity=4)[0] - 1
    what = "pieces and holes" if pieces else "holes"
    if count > limit:
        raise StepError(
            f"{of} has {count} {what}, over the limit of {limit}: the picture is too busy to cut "
            f"at this size; {advice}"
        )


def outline_within(paper: np.ndarray, limit: int, what: str, advice: str) -> None:
    """StepError if the outline of `paper` (its pixel edges between paper and hole) is over
    `limit`: found in one pass over the pixels, before the connection or the tracing whose
    time and memory it bounds (a mask of noise has an edge a pixel)."""
    edges = boundary_edges(paper)
    if edges > limit:
        raise StepError(
            f"{what}'s outline is {edges} pixel edges, over the limit of {limit}: the picture is "
            f"too busy to cut at this size; {advice}"
        )
