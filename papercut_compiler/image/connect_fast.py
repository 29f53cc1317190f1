"""The default connectivity strategy: the paper's greedy loop (Section 3.2), compiled, with
one shared distance field instead of one Dijkstra search per component.

As in the `paper` strategy, the smallest component is joined to another by the cheapest path
of pixels (costs 0..255, the sum over the path's pixels), which is then thickened in its
oriented box (Figure 5), until one piece is left. The cheapest path is found without a search
from the component: a multi-source Dijkstra from all paper gives each pixel its distance D to
the nearest paper and the component it belongs to (its cell, as in a Voronoi diagram). The
cheapest path from component A to any other crosses from A's cell to another cell at some
pair of neighbours (u, v), and costs D[u] + D[v]; the cheapest such crossing is therefore the
cheapest path, and its two halves follow the Dijkstra predecessors back to paper. Added pixels
are new sources: a decrease-only Dijkstra from them keeps D exact. Each cell keeps a list of
its frontier pixels, where crossings are sought. Dial's bucket queue serves every search;
ties may resolve differently from scikit-image's MCP.

The loop is C (`_greedy.c`, built at install by setup.py): it is ready on the first run,
where a JIT compiler would spend tens of seconds compiling it. If the package was installed
without a C compiler, `kernel()` is None and the caller falls back to the `paper` strategy.
"""

from __future__ import annotations

import numpy as np

KERNEL_ABI = 1
"""The version of _greedy.c's arguments and results that this module calls (its `ABI`)."""


def kernel():
    """The compiled module, or None when it was not built or was built from an older source
    (its ABI is not KERNEL_ABI)."""
    try:
        from . import _greedy
    except ImportError:
        return None
    return _greedy if getattr(_greedy, "ABI", None) == KERNEL_ABI else None


def stale() -> bool:
    """Whether a compiled module is there but was built from an older source."""
    try:
        from . import _greedy
    except ImportError:
        return False
    return getattr(_greedy, "ABI", None) != KERNEL_ABI


def greedy_connect(lab: np.ndarray, cost: np.ndarray, free: np.ndarray, n: int):
    """Merge components of label image `lab` (int32, 1..n, 0 = not paper) until one is left.

    `cost` (int32, flat, 0..255) is what a pixel costs to add, `free` (bool, flat) which pixels
    may be added. `lab` and `free` are updated in place. Returns (darkness added, merges done,
    the label of a component that cannot reach any other, or 0).
    """
    module = kernel()
    if module is None:
        raise ImportError("the compiled connectivity kernel papercut_compiler.image._greedy")
    h, w = lab.shape
    for name, arr, dtype in (
        ("lab", lab, np.int32),
        ("cost", cost, np.int32),
        ("free", free, bool),
    ):
        if arr.dtype != dtype or not arr.flags.c_contiguous or arr.size != h * w:
            raise ValueError(f"{name}: {h * w} C-contiguous {np.dtype(dtype).name} values wanted")
    return module.greedy_connect(lab.reshape(-1), cost, free.view(np.uint8), h, w, int(n))
