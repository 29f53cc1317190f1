"""Figure 5 compiled: thicken a path in its oriented box (the same rule as thicken.py)."""

from __future__ import annotations

import numpy as np
from numba import njit

_EPS = 1e-9


@njit(cache=True, inline="always")
def neighbour(p, k, w, h):
    """The k-th 4-neighbour (up, down, left, right) of flat pixel p, or -1 beyond the image."""
    r = p // w
    c = p - r * w
    if k == 0:
        return p - w if r > 0 else -1
    if k == 1:
        return p + w if r < h - 1 else -1
    if k == 2:
        return p - 1 if c > 0 else -1
    return p + 1 if c < w - 1 else -1


@njit(cache=True)
def thicken_kernel(labf, cost, free, path, npath, a, w, h, mark, stamp):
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
        for k in range(4):
            q = neighbour(p, k, w, h)
            if q < 0:
                continue
            if mark[q] == stamp and labf[q] == 0:
                labf[q] = a
                free[q] = False
                queue[count] = q
                count += 1
                darkness += cost[q]
    return queue[:count], darkness
