"""Foreground extraction (Section 3.1) as declarative hints instead of interactive tools.

- a mask image (white = foreground);
- GrabCut (OpenCV) from a rectangle, from foreground/background scribbles, or both (the
  paper used lazy snapping, a graph-cut method of the same family);
- intelligent scissors (OpenCV's IntelligentScissorsMB) through a closed loop of anchors.

Points are [x, y] image pixels from the top-left corner.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np

from . import StepError

Stroke = Sequence[tuple[float, float]]


def _draw(mask: np.ndarray, strokes: Sequence[Stroke], value: int, width: float) -> None:
    import cv2

    for stroke in strokes:
        pts = np.rint(np.asarray(stroke, dtype=np.float64) * 16).astype(np.int32)
        thickness = max(int(round(width)), 1)
        if len(pts) == 1:
            cv2.circle(
                mask, tuple(int(v) for v in pts[0]), max(thickness // 2, 1) * 16, value, -1, shift=4
            )
        else:
            cv2.polylines(mask, [pts], False, value, thickness, lineType=cv2.LINE_8, shift=4)


def grabcut(
    rgb: np.ndarray,
    rect: tuple[float, float, float, float] | None = None,
    paper: Sequence[Stroke] = (),
    background: Sequence[Stroke] = (),
    stroke_width: float = 5,
    iterations: int = 5,
) -> np.ndarray:
    """GrabCut foreground: inside `rect` [x0, y0, x1, y1] and/or marked by scribble strokes.

    GrabCut is seeded, so the same photograph and hints give the same mask: the last few are
    kept for the process, and two scenes of one batch that cut the same foreground out of one
    photograph (a design and its negative) pay for it once."""
    key = _grabcut_key(rgb, rect, paper, background, stroke_width, iterations)
    if key not in _GRABCUTS:
        _GRABCUTS[key] = _grabcut(rgb, rect, paper, background, stroke_width, iterations)
        while len(_GRABCUTS) > GRABCUTS_KEPT:
            del _GRABCUTS[next(iter(_GRABCUTS))]
    return _GRABCUTS[key].copy()


GRABCUTS_KEPT = 4
"""How many GrabCut masks a process keeps (a few MB each at the pixel limits' common sizes)."""

_GRABCUTS: dict[bytes, np.ndarray] = {}


def _grabcut_key(rgb: np.ndarray, *hints: object) -> bytes:
    """A digest of the photograph's pixels and of every hint GrabCut is given."""
    import hashlib

    h = hashlib.blake2b(digest_size=20)
    h.update(repr((rgb.shape, rgb.dtype.str, hints)).encode())
    h.update(np.ascontiguousarray(rgb).data)
    return h.digest()


def hint_mask(
    shape: tuple[int, int],
    rect: tuple[float, float, float, float] | None,
    paper: Sequence[Stroke],
    background: Sequence[Stroke],
    stroke_width: float,
) -> np.ndarray:
    """GrabCut's starting mask: outside `rect` certain background, inside it (or everywhere,
    without one) probable foreground; the strokes certain paper and certain background."""
    import cv2

    h, w = shape
    mask = np.full((h, w), cv2.GC_PR_BGD if rect is not None else cv2.GC_PR_FGD, np.uint8)
    if rect is not None:
        x0, y0, x1, y1 = (int(round(v)) for v in rect)
        mask[:] = cv2.GC_BGD
        mask[max(y0, 0) : min(y1, h), max(x0, 0) : min(x1, w)] = cv2.GC_PR_FGD
    _draw(mask, paper, cv2.GC_FGD, stroke_width)
    _draw(mask, background, cv2.GC_BGD, stroke_width)
    return mask


def _grabcut(
    rgb: np.ndarray,
    rect: tuple[float, float, float, float] | None,
    paper: Sequence[Stroke],
    background: Sequence[Stroke],
    stroke_width: float,
    iterations: int,
) -> np.ndarray:
    import cv2

    mask = hint_mask(rgb.shape[:2], rect, paper, background, stroke_width)
    fixed_fg = (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)
    fixed_bg = (mask == cv2.GC_BGD) | (mask == cv2.GC_PR_BGD)
    if not fixed_fg.any() or not fixed_bg.any():
        raise StepError(
            "GrabCut needs some background and some foreground: give a rect or both kinds of strokes"
        )
    cv2.setRNGSeed(0)
    bgd = np.zeros((1, 65), np.float64)
    fgd = np.zeros((1, 65), np.float64)
    bgr = np.ascontiguousarray(rgb[..., ::-1])
    cv2.grabCut(bgr, mask, None, bgd, fgd, iterations, cv2.GC_INIT_WITH_MASK)
    return (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD)


def scissors(rgb: np.ndarray, anchors: Sequence[tuple[float, float]]) -> np.ndarray:
    """The region enclosed by intelligent-scissors contours through `anchors`, closed back to the first."""
    import cv2

    if len(anchors) < 3:
        raise StepError(
            "intelligent scissors need at least 3 anchors to enclose a region", "anchors"
        )
    tool = cv2.segmentation.IntelligentScissorsMB()
    tool.setEdgeFeatureCannyParameters(32, 100)
    tool.setGradientMagnitudeMaxLimit(200)
    tool.applyImage(np.ascontiguousarray(rgb[..., ::-1]))
    pts = [tuple(int(round(v)) for v in a) for a in anchors]
    contour = []
    for start, end in zip(pts, pts[1:] + pts[:1], strict=True):
        tool.buildMap(start)
        contour.append(tool.getContour(end).reshape(-1, 2))
    mask = np.zeros(rgb.shape[:2], np.uint8)
    cv2.fillPoly(mask, [np.concatenate(contour).astype(np.int32)], 1)
    return mask.astype(bool)
