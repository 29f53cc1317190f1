"""Cost cells: every pixel's distance to the nearest paper and which component that is.

A multi-source Dijkstra from all paper, with pixel costs 0..255 summed along a path, splits the
free pixels into cells, one per component (a Voronoi diagram measured in path cost). The
cheapest path from component A to any other crosses from A's cell into another at some pair of
neighbours (u, v) and costs dist[u] + dist[v]; so the cheapest crossing is the cheapest path
(connect_fast.py). Each cell keeps a list of its frontier pixels, where crossings are sought.
"""

from __future__ import annotations

import numpy as np
from numba import njit

from .thicken_kernel import neighbour

BUCKETS = 256
"""One more than the largest pixel cost: every queued key lies within that of the current one."""
FAR = np.int32(2**31 - 1)
"""Not reached. Path sums stay far below it: 255 per pixel on paths of millions of pixels."""


@njit(cache=True)
def find(parent, x):
    root = x
    while parent[root] != root:
        root = parent[root]
    while parent[x] != root:
        nxt = parent[x]
        parent[x] = root
        x = nxt
    return root


@njit(cache=True)
def _grow(pool):
    bigger = np.empty((pool.shape[0] * 2, 2), np.int64)
    bigger[: pool.shape[0]] = pool
    return bigger


@njit(cache=True)
def sweep(sources, nsources, step, w, h, dist, cell, pred, changed, parent):
    """Decrease-only Dijkstra from `sources` (at distance 0 in their cells): every pixel that
    gets closer (step cost >= 0) moves to its source's cell. Given the union-find `parent`, the
    pixels that changed cell are listed in `changed` (None compiles the branch away).
    Returns (changed, count).

    The queue is Dial's: a ring of 256 stacks (keys lie within 255 of the current one), held
    in one 256-row array whose rows grow together; a binary heap over millions of pixels is
    several times slower, as is a ring of linked chunks.
    """
    stacks = np.empty((BUCKETS, 16), np.int32)
    count = np.zeros(BUCKETS, np.int64)
    live = 0
    nchanged = 0
    current = 0
    i = 0
    while True:
        if i < nsources:  # the sources first, at distance 0, without queueing them
            p = sources[i]
            i += 1
        else:
            if live == 0:
                break
            b = current & (BUCKETS - 1)
            if count[b] == 0:
                current += 1
                continue
            count[b] -= 1
            live -= 1
            p = stacks[b, count[b]]
            if dist[p] != current:
                continue
        for k in range(4):
            q = neighbour(p, k, w, h)
            if q < 0 or step[q] < 0:
                continue
            nd = dist[p] + step[q]
            if nd < dist[q] and nd < FAR:
                if parent is not None:
                    if dist[q] >= FAR or find(parent, cell[q]) != find(parent, cell[p]):
                        if nchanged == changed.shape[0]:
                            changed = _longer(changed)
                        changed[nchanged] = q
                        nchanged += 1
                dist[q] = nd
                cell[q] = cell[p]
                pred[q] = p
                b = nd & (BUCKETS - 1)
                if count[b] == stacks.shape[1]:
                    stacks = _wider(stacks)
                stacks[b, count[b]] = q
                count[b] += 1
                live += 1
    return changed, nchanged


@njit(cache=True)
def _wider(stacks):
    bigger = np.empty((stacks.shape[0], 2 * stacks.shape[1]), stacks.dtype)
    bigger[:, : stacks.shape[1]] = stacks
    return bigger


@njit(cache=True)
def _longer(items):
    bigger = np.empty(2 * items.shape[0], items.dtype)
    bigger[: items.shape[0]] = items
    return bigger


@njit(cache=True)
def enlist(items, nitems, root, parent, members, nmembers, first, last, cell, dist, w, h):
    """List items[:nitems] as frontier members of cell `root` (or, with root < 0, of their own
    cells); with root >= 0 the items have just joined it, so their neighbours in other cells
    now border it and are listed in theirs. Lists are chains of (pixel, next) in `members`."""
    for i in range(nitems):
        p = items[i]
        for k in range(-1, 4 if root >= 0 else 0):
            if k < 0:
                q = p
                label = root if root >= 0 else cell[p]
            else:
                q = neighbour(p, k, w, h)
                if q < 0 or dist[q] >= FAR:
                    continue
                label = find(parent, cell[q])
                if label == root:
                    continue
            if nmembers == members.shape[0]:
                members = _grow(members)
            members[nmembers, 0] = q
            members[nmembers, 1] = -1
            if first[label] < 0:
                first[label] = nmembers
            else:
                members[last[label], 1] = nmembers
            last[label] = nmembers
            nmembers += 1
    return members, nmembers


@njit(cache=True)
def cheapest_crossing(a, parent, members, first, last, cell, dist, w, h):
    """The cheapest (u, v): u in a's cell, v a neighbour in another. Members that have left the
    cell or no longer border another are dropped from its list (lists hold only frontiers)."""
    best = FAR
    bu = -1
    bv = -1
    prev = -1
    e = first[a]
    while e >= 0:
        u = members[e, 0]
        nxt = members[e, 1]
        border = False
        if find(parent, cell[u]) == a:
            for k in range(4):
                v = neighbour(u, k, w, h)
                if v < 0 or dist[v] >= FAR or find(parent, cell[v]) == a:
                    continue
                border = True
                c = dist[u] + dist[v]
                if c < best:
                    best = c
                    bu = u
                    bv = v
        if border:
            prev = e
        elif prev < 0:
            first[a] = nxt
        else:
            members[prev, 1] = nxt
        if nxt < 0:
            last[a] = prev
        e = nxt
    return bu, bv
