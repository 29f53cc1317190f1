"""Multilayer thresholding (Section 3.1): value, blur, per-layer intervals merged in order.

A pixel's value is the maximum of its R, G, B (the paper's choice) or its luminance. Each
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
    """The value (0..255, float32) of each pixel: `max` of R, G, B, or Rec. 601 `luminance`."""
    rgb = rgb.astype(np.float32)
    if mode == "max":
        return rgb.max(axis=2)
    if mode == "luminance":
        return rgb @ _LUMA
    raise ValueError(f"unknown value mode {mode!r}")


def blur(image: np.ndarray, sigma: float) -> np.ndarray:
    """Gaussian blur with `sigma` in pixels, to remove high frequencies before thresholding."""
    import cv2

    if sigma <= 0:
        return image.astype(np.float32)
    return cv2.GaussianBlur(
        image.astype(np.float32), (0, 0), sigma, borderType=cv2.BORDER_REPLICATE
    )


def threshold(values: np.ndarray, lo: float, hi: float, *loc: object) -> np.ndarray:
    """Paper where the value lies in [lo, hi] (inclusive)."""
    if lo > hi:
        raise StepError(
            f"the interval [{lo:g}, {hi:g}] is empty: write [low, high] with low <= high", *loc
        )
    return (values >= lo) & (values <= hi)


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
