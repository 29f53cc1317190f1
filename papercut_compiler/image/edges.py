"""Edge layers (Section 3.1, Figure 4): outlines that thresholding loses, as paper lines.

Canny (OpenCV) gives one-pixel edges, widened to `width` pixels. The difference of Gaussians
follows Gooch et al. (Human facial illustrations): a line wherever the narrow blur is darker
than the wide one by more than `threshold`, which keeps the dark side of each edge.
"""

from __future__ import annotations

import numpy as np


def _widen(edges: np.ndarray, width: float) -> np.ndarray:
    import cv2

    k = max(int(round(width)), 1)
    if k <= 1:
        return edges
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    return cv2.dilate(edges.astype(np.uint8), kernel) > 0


def canny(values: np.ndarray, low: float = 50, high: float = 150, width: float = 1) -> np.ndarray:
    """Canny edges of the value image (hysteresis thresholds `low`, `high`), `width` px wide."""
    import cv2

    img = np.clip(np.rint(values), 0, 255).astype(np.uint8)
    return _widen(cv2.Canny(img, low, high, L2gradient=True) > 0, width)


def difference_of_gaussians(
    values: np.ndarray,
    sigma: float = 1.0,
    k: float = 1.6,
    threshold: float = 2.0,
    width: float = 1,
    keep: np.ndarray | None = None,
) -> np.ndarray:
    """Gooch-style DoG lines: G(sigma) - G(k sigma) below -threshold (in value units 0..255).

    With `keep` (a mask: the foreground), the blurs are made only in the window around it
    (threshold.window) and the lines are those of the whole image at the pixels of `keep`;
    elsewhere they are unspecified (the caller clears them)."""
    import cv2

    from .threshold import gaussian_radius, window

    if keep is not None:
        reach = gaussian_radius(max(sigma, k * sigma)) + max(int(round(width)), 1)
        rows, cols = window(keep, reach)
        out = np.zeros(values.shape, bool)
        if keep.any():
            part = values[rows, cols]
            out[rows, cols] = difference_of_gaussians(part, sigma, k, threshold, width)
        return out
    img = values.astype(np.float32)
    narrow = cv2.GaussianBlur(img, (0, 0), sigma, borderType=cv2.BORDER_REPLICATE)
    wide = cv2.GaussianBlur(img, (0, 0), k * sigma, borderType=cv2.BORDER_REPLICATE)
    return _widen((narrow - wide) < -threshold, width)
