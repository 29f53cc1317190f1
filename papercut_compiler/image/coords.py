"""Places in an image: [x, y] from its top-left corner, in pixels or as percentages of its size.

A coordinate is a number of pixels (`120`, `"120px"`) or a percentage (`"40%"`), so a scene
can name a region without knowing the image's resolution.
"""

from __future__ import annotations

# numpy is imported inside the functions: the schema imports this module, and `papercut check`
# must not pay for numpy
import math
import re
from collections.abc import Sequence
from typing import TYPE_CHECKING

from ..errors import quote
from . import StepError

if TYPE_CHECKING:
    import numpy as np

COORD_PATTERN = r"^\s*[-+]?(?:\d+(?:\.\d*)?|\.\d+)\s*(?:px|%)?\s*$"
_COORD_RE = re.compile(r"^\s*([-+]?(?:\d+(?:\.\d*)?|\.\d+))\s*(px|%)?\s*$")


def parse_coord(value: object) -> float | str:
    """Validate a coordinate; numbers stay numbers (pixels), strings are checked."""
    if isinstance(value, bool):
        raise ValueError("expected pixels (120 or 120px) or a percentage (40%), got a boolean")
    if isinstance(value, (int, float)):
        return _finite(value)
    if isinstance(value, str) and (m := _COORD_RE.match(value)):
        _finite(m.group(1))
        return value.strip()
    raise ValueError(
        f"{quote(value)} is not an image coordinate; write pixels (120 or 120px) or a percentage (40%)"
    )


MAX_COORD = 1e9
"""The largest image coordinate, in pixels or percent: far beyond any image's size."""


def _finite(number: float | int | str) -> float:
    """A coordinate's number as a float, refused when it is not finite or beyond MAX_COORD
    (a 400-digit integer overflows a float)."""
    try:
        result = float(number)
    except OverflowError:
        result = math.inf
    if not abs(result) <= MAX_COORD:
        raise ValueError(f"an image coordinate is at most {MAX_COORD:.0e} in size")
    return result


def to_pixels(value: float | str, extent: int) -> float:
    """A coordinate in pixels, given the image's extent along its axis."""
    if isinstance(value, (int, float)):
        return float(value)
    number, unit = _COORD_RE.match(value).groups()
    return float(number) * extent / 100.0 if unit == "%" else float(number)


def point_px(point: Sequence[float | str], shape: tuple[int, int]) -> tuple[float, float]:
    """[x, y] in pixels (x along columns, y down along rows)."""
    return to_pixels(point[0], shape[1]), to_pixels(point[1], shape[0])


def _inside(points: np.ndarray, shape: tuple[int, int]) -> bool:
    import numpy as np

    h, w = shape
    eps = 1e-6
    return bool(
        np.all(
            (points[:, 0] >= -eps)
            & (points[:, 0] <= w + eps)
            & (points[:, 1] >= -eps)
            & (points[:, 1] <= h + eps)
        )
    )


def rect_mask(rect: Sequence[float | str], shape: tuple[int, int], *loc: object) -> np.ndarray:
    """Pixels whose centres lie in [x0, y0, x1, y1]; StepError if it leaves the image or is empty."""
    import numpy as np

    x0, y0 = point_px(rect[0:2], shape)
    x1, y1 = point_px(rect[2:4], shape)
    if not _inside(np.array([[x0, y0], [x1, y1]]), shape):
        raise StepError(
            f"the rectangle [{x0:g}, {y0:g}, {x1:g}, {y1:g}] px leaves the {shape[1]} x {shape[0]} image",
            *loc,
        )
    if x1 <= x0 or y1 <= y0:
        raise StepError(
            "the rectangle is empty: write [x0, y0, x1, y1] with x0 < x1 and y0 < y1", *loc
        )
    rows = (np.arange(shape[0]) + 0.5)[:, None]
    cols = (np.arange(shape[1]) + 0.5)[None, :]
    return (rows >= y0) & (rows < y1) & (cols >= x0) & (cols < x1)


def polygon_mask(
    points: Sequence[Sequence[float | str]], shape: tuple[int, int], *loc: object
) -> np.ndarray:
    """Pixels whose centres lie inside the polygon; StepError if it leaves the image."""
    import numpy as np

    pts = np.array([point_px(p, shape) for p in points], dtype=np.float64)
    if not _inside(pts, shape):
        raise StepError(f"the polygon leaves the {shape[1]} x {shape[0]} image", *loc)
    mask = polygon_pixels(pts[:, 0] - 0.5, pts[:, 1] - 0.5, shape)
    if not mask.any():
        raise StepError("the polygon covers no pixel", *loc)
    return mask


PASS_FLOATS = 1 << 18
"""How many floats each array of a pass of `polygon_pixels` holds (2 MB): its memory is
bounded whatever the polygon."""

GROUP_PAIRS = 1 << 20
"""How many (edge, row) pairs `polygon_pixels` lists at a time (a polygon of many long edges
has up to vertices x rows of them)."""


def polygon_pixels(xs: np.ndarray, ys: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    """The pixels (x = column, y = row, at integer coordinates) inside or on the closed polygon
    of vertices `xs`, `ys`: the same pixels as skimage.draw.polygon (O'Rourke's crossing test
    with its edge and vertex cases), by the same arithmetic, but evaluated only for the edges
    that straddle each row instead of for every edge at every pixel of the bounding box (a
    polygon around most of a photograph: 10 vertices, 50 ms in skimage, 3 ms here).

    A pixel (c, r) is drawn when it is a vertex (within 1e-12), or when the edges that straddle
    row r upwards cross it right of c an odd number of times, or those that straddle it
    downwards cross it left of c an odd number of times (odd one way and even the other is a
    point on an edge)."""
    import math

    import numpy as np

    h, w = shape
    xs = np.ascontiguousarray(xs, np.float64)
    ys = np.ascontiguousarray(ys, np.float64)
    mask = np.zeros((h, w), bool)
    r0, r1 = int(max(0, ys.min())), min(h - 1, int(math.ceil(ys.max())))
    c0, c1 = int(max(0, xs.min())), min(w - 1, int(math.ceil(xs.max())))
    if r1 < r0 or c1 < c0:
        return mask
    # edge k runs from vertex k - 1 (x1, y1 in skimage's loop) to vertex k (x0, y0); it
    # straddles row r upwards when lo <= r < hi, downwards when lo < r <= hi
    xa, ya, xb, yb = xs, ys, np.roll(xs, 1), np.roll(ys, 1)
    lo, hi = np.minimum(ya, yb), np.maximum(ya, yb)
    first = np.maximum(np.ceil(lo), r0)
    last = np.minimum(np.floor(hi), r1)
    counts = np.where(lo < hi, np.maximum(last - first + 1, 0), 0).astype(np.int64)
    cols = np.arange(c0, c1 + 1, dtype=np.float64)
    crossings = np.zeros((r1 - r0 + 1, len(cols)), np.uint8)  # parity: bit 0 right, 1 left
    ends = np.cumsum(counts)
    step = max(1, PASS_FLOATS // len(cols))  # (edge, row) pairs a pass
    k0 = 0
    while k0 < len(xs):  # the edges in groups of about GROUP_PAIRS (edge, row) pairs
        k1 = max(k0 + 1, int(np.searchsorted(ends, ends[k0] - counts[k0] + GROUP_PAIRS, "right")))
        n = counts[k0:k1]
        edges = np.repeat(np.arange(k0, min(k1, len(xs))), n)
        rows = np.arange(len(edges)) - np.repeat(np.cumsum(n) - n, n) + first[edges].astype(np.int64)
        order = np.argsort(rows, kind="stable")  # each row's pairs together, for reduceat
        edges, rows = edges[order], rows[order]
        for s in range(0, len(edges), step):
            k, r = edges[s : s + step], rows[s : s + step]
            heads = np.flatnonzero(np.r_[True, r[1:] != r[:-1]])
            y0, y1 = ya[k] - r, yb[k] - r
            x0, x1 = xa[k][:, None] - cols, xb[k][:, None] - cols
            q = (x0 * y1[:, None] - x1 * y0[:, None]) / (y1 - y0)[:, None]
            right = ((y0 > 0) != (y1 > 0))[:, None] & (q > 0)
            left = ((y0 < 0) != (y1 < 0))[:, None] & (q < 0)
            bits = right.view(np.uint8) | (left.view(np.uint8) << 1)
            crossings[r[heads] - r0] ^= np.bitwise_xor.reduceat(bits, heads, axis=0)
        k0 = k1
    mask[r0 : r1 + 1, c0 : c1 + 1] = crossings != 0
    for x, y in zip(xs.tolist(), ys.tolist(), strict=True):
        c, r = round(x), round(y)
        if r0 <= r <= r1 and c0 <= c <= c1 and abs(x - c) < 1e-12 and abs(y - r) < 1e-12:
            mask[r, c] = True
    return mask
