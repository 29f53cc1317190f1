"""Enforcing connectivity (Section 3.2): colour pixels in until the paper is one 4-connected piece.

Strategies:

- `paper`: Section 3.2 as written. Take the smallest component; run Dijkstra (scikit-image's
  MCP, pixel costs as weights) from it until another component is reached; thicken the path in
  its oriented box (thicken.py); repeat. Each search is bounded to a window around the component,
  doubled until the answer is provably the whole-image answer: every pixel on the window's inner
  border (away from the image edge) costs more to reach than the path found, so no path leaving
  the window can be as cheap, and every pixel the answer depends on is settled identically.
- `literal`: the same loop with every search swept over the whole image (the benchmark baseline).
- `fast` (default): the same greedy loop in C, over one shared distance field (connect_fast.py).

The cost of a pixel is its source intensity (positive designs: darker is cheaper). Pixels that
are not `free` (outside the foreground) are never added.
"""

from __future__ import annotations

import heapq
import sys
from dataclasses import dataclass

import numpy as np

from . import StepError
from .labels import label4
from .thicken import CROSS, thicken_path

STRATEGIES = ("fast", "paper", "literal")


@dataclass(frozen=True)
class Connection:
    """The connected paper mask and what it cost."""

    paper: np.ndarray
    darkness: int
    components: int
    merges: int


class NotConnectable(StepError):
    """Some component cannot reach any other through free pixels."""


def drop_specks(paper: np.ndarray, below: int) -> np.ndarray:
    """Paper without its 4-connected components of fewer than `below` pixels."""
    return _labelled_without_specks(paper, below)[0] != 0


def _labelled_without_specks(paper: np.ndarray, below: int) -> tuple[np.ndarray, int]:
    """The 4-connected components of `paper` of at least `below` pixels, labelled 1..n as
    label4 labels what is left (in the order of their first pixels, row by row): the
    survivors of one labelling, renumbered in their order, instead of a second labelling."""
    labels, n = label4(paper)
    if below <= 0 or n == 0:
        return labels, n
    keep = np.bincount(labels.ravel(), minlength=n + 1) >= below
    keep[0] = False
    renumber = np.where(keep, np.cumsum(keep), 0).astype(labels.dtype)
    return renumber[labels], int(keep.sum())


def connect_components(
    paper: np.ndarray,
    cost: np.ndarray,
    free: np.ndarray | None = None,
    strategy: str = "fast",
    drop_specks_below: int = 0,
) -> Connection:
    """Add pixels to boolean mask `paper` until it is one 4-connected piece (Section 3.2).

    `cost` holds integer source intensities 0..255 (what adding a pixel costs); `free` marks
    pixels that may be added (default: all).
    """
    if strategy not in STRATEGIES:
        raise ValueError(f"unknown strategy {strategy!r}")
    labels, n = _labelled_without_specks(np.asarray(paper, dtype=bool), drop_specks_below)
    if n == 0:
        raise StepError("no paper is left after thresholding: every pixel is outside the intervals")
    paper = labels != 0
    cost = np.asarray(cost, dtype=np.int64)
    free = (np.ones(paper.shape, bool) if free is None else np.asarray(free, bool)) & ~paper
    labels = labels.astype(np.int32)
    if n <= 1:
        return Connection(paper, 0, n, 0)
    if strategy == "fast" and _fast_kernel():
        from .connect_fast import greedy_connect

        flat_free = np.ascontiguousarray(free).ravel().copy()
        darkness, merges, stuck = greedy_connect(
            labels, np.ascontiguousarray(cost, dtype=np.int32).ravel(), flat_free, n
        )
        if stuck:
            _stuck(labels, stuck)
        return Connection(labels != 0, int(darkness), n, int(merges))
    return _greedy(labels, n, cost, free, window=strategy != "literal")


def _fast_kernel() -> bool:
    """Whether the compiled kernel is there; if not, say once that `paper` stands in."""
    from .connect_fast import kernel, stale

    global _WARNED
    if kernel() is not None:
        return True
    if not _WARNED:
        _WARNED = True
        why = (
            "was built from an older source (run `pip install -e .` again)"
            if stale()
            else "was not built (no C compiler when the package was installed)"
        )
        print(
            f"papercut: warning: the compiled connectivity kernel {why}; images are connected "
            "with strategy: paper, slower and slightly different. Reinstall with a C compiler "
            "to get the default.",
            file=sys.stderr,
        )
    return False


_WARNED = False


def warnings_printed() -> int:
    """How many warnings this module has printed to stderr in this process (the missing
    kernel's, at most one), so that a build's summary can count them."""
    return int(_WARNED)


def _stuck(labels: np.ndarray, label: int) -> None:
    rows, cols = np.nonzero(labels == label)
    raise NotConnectable(
        f"a piece of {rows.size} pixels at rows {rows.min()}..{rows.max()}, columns "
        f"{cols.min()}..{cols.max()} cannot be joined to the rest inside the foreground; "
        "widen the foreground or drop specks (connect: {drop_specks_below: ...})"
    )


def _greedy(
    labels: np.ndarray, n: int, cost: np.ndarray, free: np.ndarray, window: bool
) -> Connection:
    """The paper's loop over labelled components; `window` bounds each search (exactly)."""
    from scipy import ndimage

    sizes = np.bincount(labels.ravel(), minlength=n + 1).astype(np.int64)
    boxes = np.zeros((n + 1, 4), np.int64)
    for label, sl in enumerate(ndimage.find_objects(labels), start=1):
        boxes[label] = (sl[0].start, sl[0].stop, sl[1].start, sl[1].stop)
    heap = [(int(sizes[label]), label) for label in range(1, n + 1)]
    heapq.heapify(heap)
    alive, merges, darkness = n, 0, 0
    h, w = labels.shape
    while alive > 1:
        size, a = heapq.heappop(heap)
        if sizes[a] != size:
            continue
        path = cheapest_path(labels, a, boxes[a], cost, free, window)
        if path is None:
            _stuck(labels, a)
        added = thicken_path(path, cost, free)
        merges += 1
        darkness += int(cost[added[:, 0], added[:, 1]].sum())
        labels[added[:, 0], added[:, 1]] = a
        free[added[:, 0], added[:, 1]] = False
        boxes[a] = _union_box(boxes[a], added)
        touched = {a}
        for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1)):
            r = np.clip(added[:, 0] + dr, 0, h - 1)
            c = np.clip(added[:, 1] + dc, 0, w - 1)
            touched.update(int(x) for x in np.unique(labels[r, c]) if x)
        root = max(touched, key=lambda label: (sizes[label], -label))
        total = int(sizes[list(touched)].sum()) + len(added)
        for label in sorted(touched - {root}):
            r0, r1, c0, c1 = boxes[label]
            sub = labels[r0:r1, c0:c1]
            sub[sub == label] = root
            boxes[root] = _union_box(boxes[root], np.array([[r0, c0], [r1 - 1, c1 - 1]]))
            sizes[label] = 0
        sizes[root] = total
        alive -= len(touched) - 1
        heapq.heappush(heap, (total, root))
    return Connection(labels != 0, darkness, n, merges)


def _union_box(box: np.ndarray, pts: np.ndarray) -> np.ndarray:
    return np.array(
        [
            min(box[0], pts[:, 0].min()),
            max(box[1], pts[:, 0].max() + 1),
            min(box[2], pts[:, 1].min()),
            max(box[3], pts[:, 1].max() + 1),
        ]
    )


def cheapest_path(
    labels: np.ndarray, a: int, box: np.ndarray, cost: np.ndarray, free: np.ndarray, window: bool
) -> np.ndarray | None:
    """The darkest path (n x 2, row/col) of free pixels from component `a` to another one.

    The target is the reachable free pixel next to another component with the lowest
    cumulative cost, ties to the first in row-major order; None when there is none.
    """
    from skimage.graph import MCP

    h, w = labels.shape
    margin = 16 if window else max(h, w)
    while True:
        r0, r1 = max(box[0] - margin, 0), min(box[1] + margin, h)
        c0, c1 = max(box[2] - margin, 0), min(box[3] + margin, w)
        whole = (r0, r1, c0, c1) == (0, h, 0, w)
        lab = labels[r0:r1, c0:c1]
        own = lab == a
        weights = np.where(own, 0.0, np.where(free[r0:r1, c0:c1], cost[r0:r1, c0:c1], np.inf))
        mcp = MCP(weights, fully_connected=False)
        reach, _ = mcp.find_costs(np.argwhere(own))
        targets = _next_to_others(labels, a, r0, r1, c0, c1) & free[r0:r1, c0:c1]
        best = reach[targets].min() if targets.any() else np.inf
        border = _inner_border(r0, r1, c0, c1, h, w)
        rim = reach[border].min() if border.any() else np.inf
        if np.isfinite(best) and (whole or best < rim):
            rows, cols = np.nonzero(targets & (reach == best))
            end = (int(rows[0]), int(cols[0]))
            path = np.array(mcp.traceback(end))
            path = path[~own[path[:, 0], path[:, 1]]]
            return path + np.array([r0, c0])
        if whole:
            return None
        margin *= 2


def _next_to_others(labels: np.ndarray, a: int, r0: int, r1: int, c0: int, c1: int) -> np.ndarray:
    """Pixels of the window 4-adjacent to a component other than `a` (seen one pixel beyond)."""
    from scipy import ndimage

    h, w = labels.shape
    e0, e1, f0, f1 = max(r0 - 1, 0), min(r1 + 1, h), max(c0 - 1, 0), min(c1 + 1, w)
    lab = labels[e0:e1, f0:f1]
    other = (lab != 0) & (lab != a)
    near = ndimage.binary_dilation(other, structure=CROSS)
    return near[r0 - e0 : r0 - e0 + (r1 - r0), c0 - f0 : c0 - f0 + (c1 - c0)]


def _inner_border(r0: int, r1: int, c0: int, c1: int, h: int, w: int) -> np.ndarray:
    """The window's outermost pixels on the sides where the image goes on beyond it."""
    border = np.zeros((r1 - r0, c1 - c0), bool)
    if r0 > 0:
        border[0] = True
    if r1 < h:
        border[-1] = True
    if c0 > 0:
        border[:, 0] = True
    if c1 < w:
        border[:, -1] = True
    return border
