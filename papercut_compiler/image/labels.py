"""4-connected components of a mask, labelled as scipy.ndimage.label labels them.

OpenCV's labelling gives the same labels (1..n in the order of each component's first pixel,
row by row; tests/test_image_exact.py compares them) in less time, and cv2 is imported by the
image steps already: scipy.ndimage alone costs about 0.3 s of CPU to import, more than most of
an image scene's steps together.
"""

from __future__ import annotations

import numpy as np


def label4(mask: np.ndarray) -> tuple[np.ndarray, int]:
    """The 4-connected components of boolean `mask`: int32 labels (0 off the mask) and count."""
    import cv2

    mask = np.ascontiguousarray(mask, dtype=bool)
    if mask.size == 0:
        return np.zeros(mask.shape, np.int32), 0
    count, labels = cv2.connectedComponents(mask.view(np.uint8), connectivity=4, ltype=cv2.CV_32S)
    return labels, int(count) - 1
