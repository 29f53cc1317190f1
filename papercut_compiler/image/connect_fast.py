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
are new sources: a decrease-only Dijkstra from them keeps D exact. Dial's bucket queue serves
every search; ties may resolve differently from scikit-image's MCP.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .cells import FAR, cheapest_crossing, enlist, find, sweep
from .thicken_kernel import neighbour, thicken_kernel


@njit(cache=True)
def _push(heap, n, key):
    if n == heap.shape[0]:
        bigger = np.empty(heap.shape[0] * 2, np.int64)
        bigger[:n] = heap[:n]
        heap = bigger
    i = n
    while i > 0:
        parent = (i - 1) >> 1
        if heap[parent] <= key:
            break
        heap[i] = heap[parent]
        i = parent
    heap[i] = key
    return heap, n + 1


@njit(cache=True)
def _pop(heap, n):
    top = heap[0]
    n -= 1
    last = heap[n]
    i = 0
    while True:
        child = 2 * i + 1
        if child >= n:
            break
        if child + 1 < n and heap[child + 1] < heap[child]:
            child += 1
        if heap[child] >= last:
            break
        heap[i] = heap[child]
        i = child
    if n > 0:
        heap[i] = last
    return top, n


@njit(cache=True)
def greedy_connect(lab, cost, free, n):
    """Merge components of label image `lab` (1..n, 0 = not paper) until one is left.

    `cost` (int32, flat, 0..255) is what a pixel costs to add, `free` (bool, flat) which pixels
    may be added. `lab` and `free` are updated in place. Returns (darkness added, merges done,
    the label of a component that cannot reach any other, or 0).
    """
    h, w = lab.shape
    labf = lab.ravel()
    npx = h * w
    parent = np.arange(n + 1)
    size = np.zeros(n + 1, np.int64)
    dist = np.full(npx, FAR, np.int32)
    cell = np.zeros(npx, np.int32)
    pred = np.full(npx, -1, np.int32)
    step = np.full(npx, -1, np.int16)
    for i in range(npx):
        label = labf[i]
        if label > 0:
            size[label] += 1
            dist[i] = 0
            cell[i] = label
        elif free[i]:
            step[i] = cost[i]
    sources = np.empty(npx, np.int64)
    nsources = 0
    for i in range(npx):
        if labf[i] > 0:
            for k in range(4):
                q = neighbour(i, k, w, h)
                if q >= 0 and step[q] >= 0:
                    sources[nsources] = i
                    nsources += 1
                    break
    changed = np.empty(1024, np.int64)
    changed, nchanged = sweep(sources, nsources, step, w, h, dist, cell, pred, changed, None)
    members = np.empty((npx // 4 + 1024, 2), np.int64)
    nmembers = 0
    first = np.full(n + 1, -1, np.int64)
    last = np.full(n + 1, -1, np.int64)
    nfront = 0
    for i in range(npx):
        if dist[i] >= FAR:
            continue
        for k in range(4):
            q = neighbour(i, k, w, h)
            if q >= 0 and dist[q] < FAR and cell[q] != cell[i]:
                sources[nfront] = i
                nfront += 1
                break
    members, nmembers = enlist(
        sources, nfront, -1, parent, members, nmembers, first, last, cell, dist, w, h
    )
    comps = np.empty(n + 16, np.int64)
    ncomps = 0
    alive = 0
    for label in range(1, n + 1):
        if size[label] > 0:
            comps, ncomps = _push(comps, ncomps, (size[label] << 32) | label)
            alive += 1
    mark = np.zeros(npx, np.int32)
    path = np.empty(1 << 10, np.int64)
    darkness = 0
    merges = 0
    it = 0
    while alive > 1 and ncomps > 0:
        key, ncomps = _pop(comps, ncomps)
        a = key & 0xFFFFFFFF
        if parent[a] != a or size[a] != key >> 32:
            continue
        it += 1
        u, v = cheapest_crossing(a, parent, members, first, last, cell, dist, w, h)
        if u < 0:
            return darkness, merges, a
        npath = 0
        for end in (u, v):
            p = end
            while labf[p] == 0:
                if npath == path.shape[0]:
                    bigger = np.empty(path.shape[0] * 2, np.int64)
                    bigger[:npath] = path[:npath]
                    path = bigger
                path[npath] = p
                npath += 1
                p = pred[p]
        other = find(parent, cell[v])
        added, dark = thicken_kernel(labf, cost, free, path, npath, a, w, h, mark, it)
        darkness += dark
        merges += 1
        size[a] += added.shape[0]
        # Join a, the cell across, and every component the added pixels touch.
        joined = 0
        for i in range(-1, added.shape[0]):
            for k in range(4 if i >= 0 else 1):
                if i < 0:
                    rb = other
                else:
                    q = neighbour(added[i], k, w, h)
                    if q < 0 or labf[q] == 0:
                        continue
                    rb = find(parent, labf[q])
                ra = find(parent, a)
                if ra == rb:
                    continue
                if size[ra] < size[rb]:
                    ra, rb = rb, ra
                parent[rb] = ra
                size[ra] += size[rb]
                alive -= 1
                joined += 1
                if first[rb] >= 0:  # ra's cell takes over rb's member list
                    if first[ra] < 0:
                        first[ra] = first[rb]
                    else:
                        members[last[ra], 1] = first[rb]
                    last[ra] = last[rb]
                    first[rb] = -1
                    last[rb] = -1
        root = find(parent, a)
        nmoved = 0
        for i in range(added.shape[0]):
            p = added[i]
            if dist[p] >= FAR or find(parent, cell[p]) != root:
                sources[nmoved] = p
                nmoved += 1
            dist[p] = 0
            cell[p] = root
            pred[p] = -1
        members, nmembers = enlist(
            sources, nmoved, root, parent, members, nmembers, first, last, cell, dist, w, h
        )
        for i in range(added.shape[0]):
            step[added[i]] = -1
        changed, nchanged = sweep(
            added, added.shape[0], step, w, h, dist, cell, pred, changed, parent
        )
        members, nmembers = enlist(
            changed, nchanged, root, parent, members, nmembers, first, last, cell, dist, w, h
        )
        comps, ncomps = _push(comps, ncomps, (size[root] << 32) | root)
    return darkness, merges, 0
