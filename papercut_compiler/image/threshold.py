"""Multilayer thresholding (Section 3.1): value, blur, per-layer intervals merged in order.

A pixel's value is the maximum of its R, G, B (the paper's choice), its luminance, or the
minimum of its R, G, B. Each
layer marks the pixels of its region (the whole image by default) that it calls paper, and
merges into the result with AND, OR or XOR; a layer changes the pixels of its region only.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

from . import StepError

MERGES = ("or", "and", "xor")
_LUMA = np.array([0.299, 0.587, 0.114], dtype=np.float32)


def value(rgb: np.ndarray, mode: str = "max") -> np.ndarray:
    """The value (0..255, float32) of each pixel: `max` of R, G, B, Rec. 601 `luminance`, or
    `min` of R, G, B. For a warm subject (an orange flower) max is its red, nearly flat over
    it; min is its blue, where the shading between petals shows most."""
    # Two elementwise passes over the channels instead of numpy's reduction along the last
    # axis of length 3, which costs 20 times as much; a min or max is exact either way.
    if mode == "max":  # of the channels as they are: the same numbers, a third of the floats
        return np.maximum(np.maximum(rgb[..., 0], rgb[..., 1]), rgb[..., 2]).astype(np.float32)
    if mode == "min":
        return np.minimum(np.minimum(rgb[..., 0], rgb[..., 1]), rgb[..., 2]).astype(np.float32)
    if mode == "luminance":
        return rgb.astype(np.float32) @ _LUMA
    raise ValueError(f"unknown value mode {mode!r}")


def blur(image: np.ndarray, sigma: float, keep: np.ndarray | None = None) -> np.ndarray:
    """Gaussian blur with `sigma` in pixels, to remove high frequencies before thresholding.

    With `keep` (a mask: the foreground), only the window around it is blurred (`window`):
    the pixels of `keep` get the floats a blur of the whole image gives them, and the others
    are unspecified (the caller whitens them)."""
    import cv2

    if sigma <= 0:
        return image.astype(np.float32)
    if keep is not None:
        rows, cols = window(keep, gaussian_radius(sigma))
        out = image.astype(np.float32)
        if keep.any():
            out[rows, cols] = blur(image[rows, cols], sigma)
        return out
    return cv2.GaussianBlur(
        image.astype(np.float32), (0, 0), sigma, borderType=cv2.BORDER_REPLICATE
    )


def gaussian_radius(sigma: float) -> int:
    """How far cv2.GaussianBlur's kernel reaches on float images for `sigma` (its size is
    sigma * 8 + 1, rounded to an odd integer), a pixel more for safety."""
    return (int(round(sigma * 8 + 1)) | 1) // 2 + 1


WINDOW_ALIGN = 64
"""A window's first column is a multiple of this many pixels (see `window`)."""


def window(keep: np.ndarray, radius: int) -> tuple[slice, slice]:
    """The rows and columns of the image to filter so that a filter reaching `radius` pixels
    gives each pixel of `keep` the value it gets when the whole image is filtered.

    The window holds `keep`'s bounding box and `radius` more on each side (so each kept
    pixel's taps are all inside it, or beyond the image's edge where the window's edge is the
    image's). Its first column is a multiple of WINDOW_ALIGN and it runs to the image's right
    edge, so each column keeps its place among OpenCV's vector lanes and its tail of scalar
    columns: OpenCV's SIMD loops and their scalar tails can differ in the last bit, and a
    window cut anywhere else moves columns from one to the other (tests/test_image_exact.py
    compares the two on photographs)."""
    rows = np.flatnonzero(keep.any(axis=1))
    cols = np.flatnonzero(keep.any(axis=0))
    h, w = keep.shape
    if len(rows) == 0:
        return slice(0, 0), slice(0, 0)
    y0, y1 = max(int(rows[0]) - radius, 0), min(int(rows[-1]) + 1 + radius, h)
    x0 = max(int(cols[0]) - radius, 0) // WINDOW_ALIGN * WINDOW_ALIGN
    return slice(y0, y1), slice(x0, w)


def threshold(values: np.ndarray, lo: float, hi: float, *loc: object) -> np.ndarray:
    """Paper where the value lies in [lo, hi] (inclusive)."""
    if lo > hi:
        raise StepError(
            f"the interval [{lo:g}, {hi:g}] is empty: write [low, high] with low <= high", *loc
        )
    return (values >= lo) & (values <= hi)


def feather_weight(region: np.ndarray, band: float | None) -> np.ndarray | None:
    """How far each pixel of `region` is into it, 0 at its edge to 1 at `band` pixels in and
    beyond (smoothstep), or None for a hard edge. The image's own border is not an edge (a
    region that runs off the picture leaves no line there). `band` None: an eighth of the
    region's smaller side."""
    import cv2

    if band is None:
        ys, xs = np.flatnonzero(region.any(axis=1)), np.flatnonzero(region.any(axis=0))
        if len(xs) == 0:
            return None
        band = min(xs.max() - xs.min() + 1, ys.max() - ys.min() + 1) / 8
    if band <= 0:
        return None
    padded = np.pad(region, 1, mode="edge").astype(np.uint8)
    inside = cv2.distanceTransform(padded, cv2.DIST_L2, 5)[1:-1, 1:-1]
    t = np.clip(inside / band, 0.0, 1.0)
    return (t * t * (3 - 2 * t)).astype(np.float32)


def feathered_threshold(
    values: np.ndarray, lo: float, hi: float, weight: np.ndarray, merge: str
) -> np.ndarray:
    """`threshold` whose interval grows from no change (at weight 0) to [lo, hi] (at 1): empty
    for `or` and `xor`, everything for `and`. Where it meets the region's edge the layer
    changes nothing, so the merged picture is continuous across it."""
    if merge == "and":
        low, high = lo * weight, hi + (255.0 - hi) * (1 - weight)
    else:
        low, high = np.full_like(weight, lo), lo + (hi - lo) * weight
        high = np.where(weight > 0, high, lo - 1)  # at the edge itself: nothing
    return (values >= low) & (values <= high)


@dataclass(frozen=True)
class Layer:
    """One thresholded (or edge) layer: what it calls paper, where, and how it merges."""

    paper: np.ndarray
    region: np.ndarray | None = None
    merge: str = "or"


def multilayer_threshold(layers: Sequence[Layer], shape: tuple[int, int]) -> np.ndarray:
    """Merge the layers in order into one paper mask, starting from no paper."""
    result = np.zeros(shape, bool)
    for i, layer in enumerate(layers):
        if i == 0 and layer.merge != "or":
            raise StepError(
                f"the first layer has nothing to merge with by '{layer.merge}'; use or",
                "layers",
                0,
                "merge",
            )
        region = np.ones(shape, bool) if layer.region is None else layer.region
        mine = layer.paper & region
        if layer.merge == "or":
            result |= mine
        elif layer.merge == "and":
            result &= mine | ~region
        elif layer.merge == "xor":
            result ^= mine
        else:
            raise ValueError(f"unknown merge {layer.merge!r}")
    return result
