"""Clean-up (Section 3.2): two rounds of morphological close fill the small holes that
thresholding and path-finding leave, without letting the paper fall apart."""

from __future__ import annotations

import numpy as np

from .labels import label4


def close_twice(paper: np.ndarray, size: int, allowed: np.ndarray | None = None) -> np.ndarray:
    """Two morphological closes with a `size` px disc, kept inside `allowed` (the foreground).

    Closing only adds pixels, so the original piece survives whole; anything the closes add
    that is not 4-connected to it is dropped.
    """
    import cv2

    if size <= 1 or not paper.any():
        return paper
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    out = paper.astype(np.uint8)
    for _ in range(2):
        out = cv2.morphologyEx(out, cv2.MORPH_CLOSE, kernel, borderType=cv2.BORDER_REPLICATE)
    closed = out > 0
    if allowed is not None:
        closed &= allowed
    closed |= paper
    labels, n = label4(closed)
    if n <= 1:
        return closed
    keep = np.zeros(n + 1, bool)  # the components that hold paper (a look-up, not a sort)
    keep[labels[paper]] = True
    keep[0] = False
    return keep[labels]


def widen_thin(paper: np.ndarray, width: float, allowed: np.ndarray | None = None) -> np.ndarray:
    """Paper whose bridges and strips narrower than `width` px are widened to it.

    The thin parts are what an opening by a `width` disc removes; each is dilated by that disc,
    so a one-pixel path of Section 3.2 becomes a bridge the blade can leave standing.
    """
    import cv2

    k = int(np.ceil(width))
    if k <= 1 or not paper.any():
        return paper
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (k, k))
    img = paper.astype(np.uint8)
    thin = (img > 0) & (
        cv2.morphologyEx(img, cv2.MORPH_OPEN, kernel, borderType=cv2.BORDER_REPLICATE) == 0
    )
    wide = paper | (cv2.dilate(thin.astype(np.uint8), kernel) > 0)
    return wide & allowed | paper if allowed is not None else wide
