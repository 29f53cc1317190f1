"""Connected components of a graph given by its edges, in numpy.

What `scipy.sparse.csgraph.connected_components(..., directed=False)` gives (the count, and a
label for each node, the components numbered in the order of their lowest node), without
importing scipy, whose import costs about 0.4 s of CPU (a third of a small scene's cold
build). The places that group touching shapes (regions.union_parts, the motifs' clusters, the
bridges' candidate pairs) are on nearly every build's path; with this and the cut plan's own
neighbour search (plan._neighbours), a scene without a photograph imports no scipy.
"""

from __future__ import annotations

import numpy as np


def components(n: int, i, j) -> tuple[int, np.ndarray]:
    """(count, labels) of the graph on nodes 0..n-1 with the undirected edges (i[k], j[k]).

    Each node points to a lower node of its component, or to itself; every round hooks the
    higher of the two roots of each edge onto the lower and then shortens every path to its
    root, until both ends of every edge have one root: the lowest node of their component.
    """
    parent = np.arange(n, dtype=np.intp)
    a = np.asarray(i, dtype=np.intp).ravel()
    b = np.asarray(j, dtype=np.intp).ravel()
    if len(a) != len(b):
        raise ValueError(f"{len(a)} edge starts but {len(b)} ends")
    if len(a) and (min(a.min(), b.min()) < 0 or max(a.max(), b.max()) >= n):
        raise ValueError(f"an edge names a node outside 0..{n - 1}")
    while len(a):
        ra, rb = parent[a], parent[b]
        apart = ra != rb
        if not apart.any():
            break
        a, b, ra, rb = a[apart], b[apart], ra[apart], rb[apart]
        np.minimum.at(parent, np.maximum(ra, rb), np.minimum(ra, rb))
        while True:  # every node straight to its root
            up = parent[parent]
            if np.array_equal(up, parent):
                break
            parent = up
    roots, labels = np.unique(parent, return_inverse=True)
    return len(roots), labels.reshape(-1).astype(np.int32)
