"""A symmetric 1-D filter along the first axis, as scipy.ndimage.correlate1d computes it.

The outline's smoothing (vectorize._filter) needs one correlation with a Gaussian kernel;
scipy.ndimage costs about 0.3 s of CPU to import, more than most of an image scene's steps
together, so this is numpy with the same arithmetic: for a kernel w of odd length 2r + 1 that
is symmetric, scipy starts each output at x[i] * w[r] and adds (x[i - k] + x[i + k]) * w[r - k]
for k = r down to 1, past the ends repeating the edge values (mode "nearest");
tests/test_image_exact.py compares the two.
"""

from __future__ import annotations

import numpy as np


def correlate_nearest(x: np.ndarray, w: np.ndarray) -> np.ndarray:
    """scipy.ndimage.correlate1d(x, w, axis=0, mode="nearest") for float64 `x` and a
    symmetric float64 kernel `w` of odd length (ValueError otherwise)."""
    x = np.asarray(x, np.float64)
    w = np.asarray(w, np.float64)
    r = len(w) // 2
    if len(w) % 2 != 1 or not np.array_equal(w, w[::-1]):
        raise ValueError("correlate_nearest wants a symmetric kernel of odd length")
    n = len(x)
    if n == 0 or r == 0:
        return x * w[r] if n else x.copy()
    # nearest: the edge values repeated r times at each end
    padded = np.concatenate([np.repeat(x[:1], r, axis=0), x, np.repeat(x[-1:], r, axis=0)])
    out = x * w[r]
    for k in range(r, 0, -1):
        out += (padded[r - k : r - k + n] + padded[r + k : r + k + n]) * w[r - k]
    return out
