"""Thickening a connecting path (Section 3.2, Figure 5).

The path's oriented bounding box has the eigenvectors of the covariance of its pixel positions
as axes (Barla et al., Section 2.1); every free pixel in the box whose cost is at most the
path's largest (lightest) cost becomes paper if it is 4-connected to the path through such
pixels. Pixel centres are projected on the axes and the box reaches half a pixel past the
outermost centres, so it covers the path's pixels whole.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .labels import label4

_EPS = 1e-9
CROSS = np.array([[False, True, False], [True, True, True], [False, True, False]])
"""4-connectivity: paper pixels that touch only at a corner are two pieces (scipy.ndimage's
generate_binary_structure(2, 1))."""


@dataclass(frozen=True)
class OrientedBox:
    """The box of Figure 5(b): centre, unit axes (rows of `axes`), extent along each axis."""

    centre: np.ndarray
    axes: np.ndarray
    lo: np.ndarray
    hi: np.ndarray

    def contains(self, rows: np.ndarray, cols: np.ndarray) -> np.ndarray:
        """Which pixel centres (row, col) lie in the box."""
        p = np.stack([rows, cols], axis=-1).astype(float) - self.centre
        t = p @ self.axes.T
        return np.all((t >= self.lo - _EPS) & (t <= self.hi + _EPS), axis=-1)


def oriented_box(path: np.ndarray) -> OrientedBox:
    """The oriented bounding box of path pixels `path` (n x 2 array of row, col)."""
    pts = np.asarray(path, dtype=float)
    centre = pts.mean(axis=0)
    cov = np.cov((pts - centre).T, bias=True) if len(pts) > 1 else np.zeros((2, 2))
    _, vecs = np.linalg.eigh(cov)
    axes = vecs.T
    t = (pts - centre) @ axes.T
    return OrientedBox(centre, axes, t.min(axis=0) - 0.5, t.max(axis=0) + 0.5)


def thicken_path(path: np.ndarray, cost: np.ndarray, free: np.ndarray) -> np.ndarray:
    """Pixels (n x 2, row/col) added for `path`: the path plus the box pixels kept in Figure 5(c).

    `cost` is the source intensity of each pixel (darker is cheaper), `free` marks pixels that
    may become paper (not yet paper, inside the foreground).
    """
    path = np.asarray(path, dtype=np.int64).reshape(-1, 2)
    box = oriented_box(path)
    ext = np.array(
        [
            [box.lo[0], box.lo[1]],
            [box.lo[0], box.hi[1]],
            [box.hi[0], box.lo[1]],
            [box.hi[0], box.hi[1]],
        ]
    )
    world = box.centre + ext @ box.axes
    h, w = cost.shape
    r0 = max(int(np.floor(world[:, 0].min())), 0)
    r1 = min(int(np.ceil(world[:, 0].max())) + 1, h)
    c0 = max(int(np.floor(world[:, 1].min())), 0)
    c1 = min(int(np.ceil(world[:, 1].max())) + 1, w)
    rows, cols = np.mgrid[r0:r1, c0:c1]
    lightest = cost[path[:, 0], path[:, 1]].max()
    black = box.contains(rows, cols) & free[r0:r1, c0:c1] & (cost[r0:r1, c0:c1] <= lightest)
    black[path[:, 0] - r0, path[:, 1] - c0] = True
    labels, _ = label4(black)
    keep = np.isin(labels, np.unique(labels[path[:, 0] - r0, path[:, 1] - c0]))
    kr, kc = np.nonzero(keep)
    return np.stack([kr + r0, kc + c0], axis=1)
