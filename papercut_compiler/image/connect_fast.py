"""The default connectivity strategy: the paper's greedy loop (Section 3.2), compiled.

The same steps as `connect.greedy_paper`: merge the smallest component with its cheapest
neighbour through a Dijkstra search from the component, then thicken the path in its oriented
box (Figure 5). The differences are only of implementation: the search floods the component
itself at zero cost from one seed pixel, stops at the first pixel of another component, needs
no window (it only ever touches the pixels it settles), and components merge in a union-find.
Ties between equal-cost paths may resolve differently from scikit-image's MCP.
"""

from __future__ import annotations

import numpy as np
from numba import njit

_SHIFT = 27
_MASK = (1 << _SHIFT) - 1
_EPS = 1e-9


@njit(cache=True)
def _push(heap, n, key):
    if n == heap.shape[0]:
        bigger = np.empty(heap.shape[0] * 2, np.int64)
        bigger[:n] = heap[:n]
        heap = bigger
    i = n
    heap[i] = key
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
def _find(parent, x):
    root = x
    while parent[root] != root:
        root = parent[root]
    while parent[x] != root:
        nxt = parent[x]
        parent[x] = root
        x = nxt
    return root


@njit(cache=True)
def _thicken(labf, cost, free, path, npath, a, w, h, mark, stamp):
    """Add the path and the box pixels of Figure 5(c) to component `a`; return (count, darkness)."""
    mr = 0.0
    mc = 0.0
    for i in range(npath):
        mr += path[i] // w
        mc += path[i] % w
    mr /= npath
    mc /= npath
    srr = 0.0
    src = 0.0
    scc = 0.0
    lightest = 0
    for i in range(npath):
        dr = path[i] // w - mr
        dc = path[i] % w - mc
        srr += dr * dr
        src += dr * dc
        scc += dc * dc
        if cost[path[i]] > lightest:
            lightest = cost[path[i]]
    srr /= npath
    src /= npath
    scc /= npath
    if abs(src) < 1e-12:
        u0, u1 = 1.0, 0.0
    else:
        lam = 0.5 * (srr + scc) + np.sqrt(0.25 * (srr - scc) ** 2 + src * src)
        u0, u1 = src, lam - srr
        norm = np.sqrt(u0 * u0 + u1 * u1)
        u0 /= norm
        u1 /= norm
    v0, v1 = -u1, u0
    lo_u = 1e300
    hi_u = -1e300
    lo_v = 1e300
    hi_v = -1e300
    for i in range(npath):
        dr = path[i] // w - mr
        dc = path[i] % w - mc
        tu = dr * u0 + dc * u1
        tv = dr * v0 + dc * v1
        lo_u = min(lo_u, tu)
        hi_u = max(hi_u, tu)
        lo_v = min(lo_v, tv)
        hi_v = max(hi_v, tv)
    lo_u -= 0.5 + _EPS
    hi_u += 0.5 + _EPS
    lo_v -= 0.5 + _EPS
    hi_v += 0.5 + _EPS
    r0 = h
    r1 = -1
    c0 = w
    c1 = -1
    for tu in (lo_u, hi_u):
        for tv in (lo_v, hi_v):
            rr = mr + tu * u0 + tv * v0
            cc = mc + tu * u1 + tv * v1
            r0 = min(r0, int(np.floor(rr)))
            r1 = max(r1, int(np.ceil(rr)))
            c0 = min(c0, int(np.floor(cc)))
            c1 = max(c1, int(np.ceil(cc)))
    r0 = max(r0, 0)
    c0 = max(c0, 0)
    r1 = min(r1, h - 1)
    c1 = min(c1, w - 1)
    for r in range(r0, r1 + 1):
        for c in range(c0, c1 + 1):
            q = r * w + c
            if labf[q] != 0 or not free[q] or cost[q] > lightest:
                continue
            tu = (r - mr) * u0 + (c - mc) * u1
            tv = (r - mr) * v0 + (c - mc) * v1
            if lo_u <= tu <= hi_u and lo_v <= tv <= hi_v:
                mark[q] = stamp
    queue = np.empty(npath + (r1 - r0 + 1) * (c1 - c0 + 1), np.int64)
    count = 0
    darkness = 0
    for i in range(npath):
        q = path[i]
        if labf[q] == 0:
            labf[q] = a
            free[q] = False
            queue[count] = q
            count += 1
            darkness += cost[q]
    head = 0
    while head < count:
        p = queue[head]
        head += 1
        r = p // w
        c = p - r * w
        for k in range(4):
            if k == 0:
                if r == 0:
                    continue
                q = p - w
            elif k == 1:
                if r == h - 1:
                    continue
                q = p + w
            elif k == 2:
                if c == 0:
                    continue
                q = p - 1
            else:
                if c == w - 1:
                    continue
                q = p + 1
            if mark[q] == stamp and labf[q] == 0:
                labf[q] = a
                free[q] = False
                queue[count] = q
                count += 1
                darkness += cost[q]
    return queue[:count], darkness


@njit(cache=True)
def _flood(labf, free, parent, a, s, w, h, stamp, it, dist, pred, bfs, heap):
    """Settle component `a` at cost 0 by a breadth-first flood; its boundary pixels seed the heap."""
    stamp[s] = it
    dist[s] = 0
    pred[s] = -1
    bfs[0] = s
    count = 1
    head = 0
    nheap = 0
    while head < count:
        p = bfs[head]
        head += 1
        r = p // w
        c = p - r * w
        edge = False
        for k in range(4):
            if k == 0:
                if r == 0:
                    continue
                q = p - w
            elif k == 1:
                if r == h - 1:
                    continue
                q = p + w
            elif k == 2:
                if c == 0:
                    continue
                q = p - 1
            else:
                if c == w - 1:
                    continue
                q = p + 1
            if labf[q] != 0:
                if stamp[q] != it:
                    stamp[q] = it
                    dist[q] = 0
                    pred[q] = -1
                    bfs[count] = q
                    count += 1
            elif free[q]:
                edge = True
        if edge:
            heap, nheap = _push(heap, nheap, p)
    return nheap


@njit(cache=True)
def greedy_connect(lab, cost, free, n):
    """Merge components of label image `lab` (1..n, 0 = not paper) until one is left.

    `cost` (int64, flat) is what a pixel costs to add, `free` (bool, flat) which pixels may be
    added. `lab` and `free` are updated in place. Returns (darkness added, merges done, the
    label of a component that cannot be reached or 0).
    """
    h, w = lab.shape
    labf = lab.ravel()
    npx = h * w
    parent = np.arange(n + 1)
    size = np.zeros(n + 1, np.int64)
    seed = np.full(n + 1, -1, np.int64)
    for i in range(npx):
        label = labf[i]
        if label > 0:
            size[label] += 1
            if seed[label] < 0:
                seed[label] = i
    comps = np.empty(n + 16, np.int64)
    ncomps = 0
    alive = 0
    for label in range(1, n + 1):
        if size[label] > 0:
            comps, ncomps = _push(comps, ncomps, (size[label] << 32) | label)
            alive += 1
    dist = np.zeros(npx, np.int64)
    stamp = np.zeros(npx, np.int32)
    mark = np.zeros(npx, np.int32)
    pred = np.zeros(npx, np.int32)
    bfs = np.zeros(npx, np.int32)
    heap = np.empty(max(npx, 1 << 12), np.int64)
    path = np.empty(1 << 10, np.int64)
    darkness = 0
    it = 0
    while alive > 1 and ncomps > 0:
        key, ncomps = _pop(comps, ncomps)
        a = key & 0xFFFFFFFF
        if parent[a] != a or size[a] != key >> 32:
            continue
        it += 1
        nheap = _flood(labf, free, parent, a, seed[a], w, h, stamp, it, dist, pred, bfs, heap)
        target = -1
        while nheap > 0:
            key, nheap = _pop(heap, nheap)
            d = key >> _SHIFT
            p = key & _MASK
            if d != dist[p]:
                continue
            lp = labf[p]
            if lp != 0 and _find(parent, lp) != a:
                target = p
                break
            r = p // w
            c = p - r * w
            for k in range(4):
                if k == 0:
                    if r == 0:
                        continue
                    q = p - w
                elif k == 1:
                    if r == h - 1:
                        continue
                    q = p + w
                elif k == 2:
                    if c == 0:
                        continue
                    q = p - 1
                else:
                    if c == w - 1:
                        continue
                    q = p + 1
                if labf[q] != 0:
                    step = 0
                elif free[q]:
                    step = cost[q]
                else:
                    continue
                nd = d + step
                if stamp[q] != it or nd < dist[q]:
                    stamp[q] = it
                    dist[q] = nd
                    pred[q] = p
                    heap, nheap = _push(heap, nheap, (nd << _SHIFT) | q)
        if target < 0:
            return darkness, it, a
        npath = 0
        p = pred[target]
        while labf[p] == 0:
            if npath == path.shape[0]:
                bigger = np.empty(path.shape[0] * 2, np.int64)
                bigger[:npath] = path[:npath]
                path = bigger
            path[npath] = p
            npath += 1
            p = pred[p]
        added, dark = _thicken(labf, cost, free, path, npath, a, w, h, mark, it)
        darkness += dark
        size[a] += added.shape[0]
        for i in range(added.shape[0]):
            p = added[i]
            r = p // w
            c = p - r * w
            for k in range(4):
                if k == 0:
                    if r == 0:
                        continue
                    q = p - w
                elif k == 1:
                    if r == h - 1:
                        continue
                    q = p + w
                elif k == 2:
                    if c == 0:
                        continue
                    q = p - 1
                else:
                    if c == w - 1:
                        continue
                    q = p + 1
                if labf[q] == 0:
                    continue
                ra = _find(parent, a)
                rb = _find(parent, labf[q])
                if ra != rb:
                    if size[ra] < size[rb]:
                        ra, rb = rb, ra
                    parent[rb] = ra
                    size[ra] += size[rb]
                    alive -= 1
        root = _find(parent, a)
        comps, ncomps = _push(comps, ncomps, (size[root] << 32) | root)
    return darkness, it, 0
