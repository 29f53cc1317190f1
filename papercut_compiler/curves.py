"""Polylines to lines and cubic Béziers, within a tolerance both ways: for the PDF and the SVG.

The geometry of the compiler stays polygonal (shapely); only the vector emitters describe the
smooth runs of an outline as cubics, so that a circle is a handful of curves and not hundreds
of chords. A path is fitted in four steps:

1. **Corners.** A vertex whose turning angle exceeds `CORNER_ANGLE` splits the path, and the
   curves on either side take their own one-sided end tangents: the corner stays sharp.
2. **Straight edges.** An edge too long for a smooth curve through its neighbours to follow it
   within the tolerance (a rounded rectangle's side, a letter's stem) is straight; a run of
   straight edges becomes lines by Douglas-Peucker at the tolerance, and the curves meeting it
   leave along its direction (tangent continuity where the outline had it).
3. **Curves.** Every other run is fitted by Schneider's method (*An Algorithm for Automatically
   Fitting Digitized Curves*, Graphics Gems, 1990) to 16 points spaced evenly along it
   (`SAMPLE_CLASSES`: runs of a class are one dense array, whatever their number of vertices):
   chord-length parameters, least-squares handle lengths along fixed end tangents, Newton
   reparametrisation; each vertex then takes the parameter of its place between the samples,
   and a run whose fit fails the check is split at the vertex of largest error. A run that
   fits a straight line does.
4. **The check.** A fit is accepted only when (a) every original vertex is within `tolerance`
   of the curve, measured at its parameter (an upper bound of the true distance), and (b)
   every point of the curve is within `tolerance` of the polyline: the curve is sampled finely
   enough per edge that, with the bound `max|B''| h^2 / 8` on how far a cubic strays from the
   chord between samples `h` apart, the check is a bound and not just an estimate (at an
   edge's ends the curve is within (a)'s distance of the edge's vertices, so an edge short
   against the curve's bend costs nothing more).

Each segment covers at least one edge, so a fitted path never has more segments than the
polyline had edges. Corners and runs are found in numpy over every path at once; steps 2-4 run
in a compiled kernel (`_curvefit.c`, built at install by setup.py), run by run, or where it was
not built in numpy, one round per level of splitting over every run at once. The two give the
same bytes (tests/test_curves_kernel.py). Deterministic: no randomness, nothing depends on the
order of a dict or on the other paths in the batch.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass

import numpy as np

TOLERANCE = 0.01
"""How far (mm) a fitted curve may be from the polyline, both ways. A hundredth of a millimetre
is far below what a blade (a drag knife's offset is 0.25 mm or more) or a laser's kerf (about
0.1 mm) resolves. Writing the control points rounded (PDF: 0.001 pt, SVG: 0.0001 mm) moves the
curve by at most 0.00025 mm more: a Bézier is a convex combination of its control points."""

CORNER_ANGLE = math.radians(40.0)
"""A vertex turning by more than this (radians) is a corner: the path is split there and each
side keeps its own tangent. A smooth curve can round a turn of 40 degrees within `TOLERANCE`
only with a radius under 8 * 0.01 / 0.7^2 = 0.16 mm, so such a vertex looks sharp anyway, and a
regular octagon (45 degrees) keeps its corners; densely flattened curves turn far less per
vertex. Below the threshold nothing is rounded on trust: a vertex a curve cannot pass within the
tolerance fails the check and stays a vertex (a 12-gon stays a 12-gon, in lines)."""

STRAIGHT = 1.0
"""An edge is straight when a smooth curve through its ends, with the tangents its neighbours
imply, would stray more than `STRAIGHT * tolerance` from it (estimated as length x turn / 8)."""

SNAP_ANGLE = math.radians(15.0)
"""Where a curve meets a straight edge at a vertex that is not a corner, the curve leaves along
the edge (tangent continuity) unless its own end tangent differs by more than this."""

NEWTON_ROUNDS = 5
"""Reparametrise-and-refit rounds per fit (Schneider's iteration; see SAMPLE_CLASSES)."""

_EPS = 1e-9  # mm: points closer than this are one point
MIN_TOLERANCE = 1e-4
"""The finest fit (mm), the overlay grid: a finer tolerance is raised to it. A scene's own is
bounded well above it (precheck.MIN_TOLERANCE); this keeps a caller that passes 1e-20 from
splitting every run into single chords and exhausting memory in the distance tables."""


@dataclass(frozen=True, eq=False)
class Fit:
    """Fitted paths, batched. Path p starts at `starts[p]`; its segments are the rows
    `offsets[p]:offsets[p + 1]` of `cubic` and `ctrl`. A segment runs from the end of the one
    before (or the start) to `ctrl[s, 2]`; a cubic has control points `ctrl[s, 0]` and
    `ctrl[s, 1]`, a line stores the points a third and two thirds along it there, so every
    segment is also a valid cubic. A closed path's last segment ends at its start."""

    starts: np.ndarray  # (P, 2)
    closed: np.ndarray  # (P,) bool
    offsets: np.ndarray  # (P + 1,) int
    cubic: np.ndarray  # (S,) bool
    ctrl: np.ndarray  # (S, 3, 2)

    def __len__(self) -> int:
        return len(self.starts)

    @property
    def segments(self) -> int:
        return len(self.cubic)

    def bezier(self, p: int) -> np.ndarray:
        """Path p as an (S, 4, 2) array of cubics (lines as degenerate cubics)."""
        lo, hi = int(self.offsets[p]), int(self.offsets[p + 1])
        ends = self.ctrl[lo:hi, 2]
        begins = np.vstack([self.starts[p][None], ends[:-1]]) if hi > lo else ends
        return np.concatenate([begins[:, None], self.ctrl[lo:hi]], axis=1)

    def sample(self, p: int, per_segment: int = 64) -> np.ndarray:
        """Points along path p, `per_segment` + 1 per segment (the ends shared)."""
        b = self.bezier(p)
        if not len(b):
            return self.starts[p][None].copy()
        t = np.linspace(0.0, 1.0, per_segment + 1)[:-1, None]
        mt = 1.0 - t
        w = [mt**3, 3 * mt * mt * t, 3 * mt * t * t, t**3]
        pts = sum(w[k][None] * b[:, k][:, None] for k in range(4)).reshape(-1, 2)
        return np.vstack([pts, b[-1, 3][None]])


def fit(
    points: np.ndarray,
    closed: bool = True,
    tolerance: float = TOLERANCE,
    corner_angle: float = CORNER_ANGLE,
) -> Fit:
    """One polyline (N x 2, mm; a closed one does not repeat its first point) fitted."""
    return fit_paths([points], [closed], tolerance, corner_angle)


def fit_paths(
    paths: Sequence[np.ndarray],
    closed: Sequence[bool],
    tolerance: float = TOLERANCE,
    corner_angle: float = CORNER_ANGLE,
) -> Fit:
    """Every polyline fitted with lines and cubics (see the module docstring); each starts where
    its polyline does and keeps its direction."""
    tol = float(tolerance)
    if not tol > 0:
        raise ValueError(f"tolerance must be positive, not {tolerance!r}")
    tol = max(tol, MIN_TOLERANCE)
    seq = _sequences(paths, closed)
    return _assemble(seq, _fit_runs(seq, _runs(seq, tol, corner_angle), tol))


# --- the polylines as one array (points as complex numbers: x + iy) ----------------------


@dataclass(frozen=True, eq=False)
class _Seq:
    """Every path as an open sequence of vertices, concatenated; a closed path repeats its start
    at the end. Per vertex: the incoming and outgoing edge (-1 at an open end; round the start
    of a closed path); per edge, indexed by its first vertex: unit direction and length."""

    z: np.ndarray  # (M,) complex
    first: np.ndarray  # (P,) index of each path's first vertex
    count: np.ndarray  # (P,) vertices in each sequence
    closed: np.ndarray  # (P,)
    ein: np.ndarray  # (M,)
    eout: np.ndarray  # (M,)
    u: np.ndarray  # (M,) complex unit edge directions (0 at a sequence's last vertex)
    length: np.ndarray  # (M,)
    s: np.ndarray  # (M,) arc length from the sequence's start
    nm: np.ndarray  # (M,) int arc length from the batch's start, in nanometres
    zx: np.ndarray  # (M,) z and u as real arrays, x and y apart (contiguous), for the fit
    zy: np.ndarray
    ux: np.ndarray
    uy: np.ndarray


def _sequences(paths, closed) -> _Seq:
    pts = [np.asarray(p, dtype=float).reshape(-1, 2) for p in paths]
    closed = np.asarray(list(closed), dtype=bool)
    if len(closed) != len(pts):
        raise ValueError("one closed flag per path")
    npath = len(pts)
    n = np.array([len(p) for p in pts], dtype=np.int64)
    if npath and not n.all():
        raise ValueError("a path without points")
    raw = np.concatenate(pts) if npath else np.zeros((0, 2))
    if not np.isfinite(raw).all():
        raise ValueError("a path with a coordinate that is not a finite number")
    zr = np.ascontiguousarray(raw, dtype=float).view(complex).ravel()  # x + iy, no copy
    pid = np.repeat(np.arange(npath), n)
    # drop repeated points, and a closed path's repeated start
    keep = np.ones(len(zr), dtype=bool)
    keep[1:] = (pid[1:] != pid[:-1]) | (np.abs(np.diff(zr)) > _EPS)
    zr, pid = zr[keep], pid[keep]
    n = np.bincount(pid, minlength=npath)
    start = (np.cumsum(n) - n).astype(np.int64)
    tail = start + n - 1
    rep = closed & (n > 1)
    rep[rep] = np.abs(zr[tail[rep]] - zr[start[rep]]) <= _EPS
    n = n - rep
    closing = closed & (n > 1)
    count = n + closing
    first = (np.cumsum(count) - count).astype(np.int64)
    m = int(count.sum())
    spid = np.repeat(np.arange(npath), count)
    j = np.arange(m) - first[spid]
    z = zr[start[spid] + np.where(j < n[spid], j, 0)]
    last = j == count[spid] - 1
    e = np.zeros(m, dtype=complex)
    e[:-1] = np.diff(z)
    e[last] = 0.0
    length = np.abs(e)
    u = np.divide(e, length, out=np.zeros_like(e), where=length > 0)
    idx = np.arange(m)
    wrap = closing[spid]
    ein = np.where(j > 0, idx - 1, np.where(wrap, first[spid] + count[spid] - 2, -1))
    eout = np.where(~last, idx, np.where(wrap, first[spid], -1))
    # arc length from the sequence's start, summed in whole nanometres: exact, so a path's
    # parameters do not depend on the paths before it in the batch
    nm = _cumsum_int(length * 1e9)
    s = (nm - nm[first[spid]]) * 1e-9
    parts = [np.ascontiguousarray(v) for v in (z.real, z.imag, u.real, u.imag)]
    return _Seq(z, first, count, closed.copy(), ein, eout, u, length, s, nm, *parts)


# --- corners, straight edges, and the runs between them ---------------------------------


def _cumsum_int(v: np.ndarray) -> np.ndarray:
    """Exclusive cumulative sum of v rounded to integers (int64: exact, order-free)."""
    out = np.zeros(len(v), dtype=np.int64)
    np.cumsum(np.rint(v[:-1]).astype(np.int64), out=out[1:])
    return out


def _unit(v: np.ndarray) -> np.ndarray:
    n = np.abs(v)
    return np.divide(v, n, out=np.zeros_like(v), where=n > 0)


def _runs(seq: _Seq, tol: float, corner_angle: float):
    """The runs between breaks (corners, path ends, where straight edges begin and end): first
    and last vertex, straight or not, end tangents (unit, forward); and every vertex's central
    tangent, which splits use."""
    m = len(seq.z)
    has = (seq.ein >= 0) & (seq.eout >= 0)
    ei, eo = np.maximum(seq.ein, 0), np.maximum(seq.eout, 0)
    ui, uo = seq.u[ei], seq.u[eo]
    li, lo = seq.length[ei], seq.length[eo]
    turn = np.where(has, np.abs(np.angle(uo * np.conj(ui))), 0.0)
    corner = has & (turn > corner_angle)
    # the tangent at a vertex of the circle through it and its two neighbours
    tc = np.where(has, _unit(lo * ui + li * uo), np.where(seq.eout >= 0, uo, ui))

    spid = np.repeat(np.arange(len(seq.first)), seq.count)
    j = np.arange(m) - seq.first[spid]
    end = (j == 0) | (j == seq.count[spid] - 1)
    soft = np.where(corner, 0.0, turn)
    edge = np.flatnonzero(~(j == seq.count[spid] - 1))
    straight = np.zeros(m, dtype=bool)
    sag = seq.length[edge] * np.maximum(soft[edge], soft[edge + 1]) / 8.0
    straight[edge] = sag > STRAIGHT * tol
    s_in = straight[ei] & (seq.ein >= 0)
    s_out = straight[eo] & (seq.eout >= 0)
    brk = end | corner | (has & (s_in != s_out))
    bi = np.flatnonzero(brk)
    same = spid[bi[1:]] == spid[bi[:-1]]
    a, b = bi[:-1][same], bi[1:][same]
    # a smooth run turning more than one cubic can follow is cut into equal turns at once,
    # which saves the rounds of splitting that would find that out
    more = _presplit(seq, a, b, straight[a], soft, tol)
    if len(more):
        brk[more] = True
        bi = np.flatnonzero(brk)
        same = spid[bi[1:]] == spid[bi[:-1]]
        a, b = bi[:-1][same], bi[1:][same]

    # one-sided tangents: the three-point circle's tangent at the vertex inside the run,
    # reflected about the edge between (exact on a circle); a one-edge run takes the edge's
    def one_sided(w, e):
        t, ue = tc[w], seq.u[e]
        return _unit(ue * ue * np.conj(t))

    two = (b - a) >= 2
    own_a = np.where(two, one_sided(np.where(two, a + 1, a), a), seq.u[a])
    own_b = np.where(two, one_sided(np.where(two, b - 1, b), b - 1), seq.u[b - 1])
    # a run's end tangent: the central one where the path goes on smoothly (a closed path's
    # start), its own at a corner or an open end, a straight edge's where it meets one
    end_open = (seq.ein < 0) | (seq.eout < 0)
    line_a = s_in[a] & ~corner[a]
    line_b = s_out[b] & ~corner[b]
    dir_a, dir_b = seq.u[ei[a]], seq.u[eo[b]]
    ta = np.where(~corner[a] & ~end_open[a] & ~line_a, tc[a], own_a)
    tb = np.where(~corner[b] & ~end_open[b] & ~line_b, tc[b], own_b)
    cos_snap = math.cos(SNAP_ANGLE)
    ta = np.where(line_a & ((own_a * np.conj(dir_a)).real >= cos_snap), dir_a, ta)
    tb = np.where(line_b & ((own_b * np.conj(dir_b)).real >= cos_snap), dir_b, tb)
    return a, b, straight[a], ta, tb, tc


def _presplit(seq: _Seq, a, b, straight, turn, tol):
    """Vertices at which to cut smooth runs into pieces of equal turning, each no more than a
    cubic can follow within half the tolerance: a cubic through an arc of angle t and radius r
    strays about 1.8e-5 r t^6 from it (2.7e-4 r for a quarter circle)."""
    turns = _cumsum_int(np.r_[turn, 0.0] * 1e9)  # turns[v]: turning at the vertices before v
    total = (turns[b] - turns[a + 1]) * 1e-9  # at the vertices inside the run
    arc = seq.s[b] - seq.s[a]
    radius = arc / np.maximum(total, 1e-12)
    limit = np.minimum((0.5 * tol / (1.8e-5 * np.maximum(radius, 1e-12))) ** (1 / 6), 2.5)
    pieces = np.where(straight | (b - a < 4), 1, np.ceil(total / limit)).astype(np.int64)
    cut = np.flatnonzero(pieces > 1)
    if not len(cut):
        return np.zeros(0, dtype=np.int64)
    rid, g, off = _ranges(a[cut] + 1, b[cut] - 1)
    # the piece each interior vertex begins, by the turning before it
    done = turns[g] - turns[a[cut] + 1][rid]
    tot = turns[b[cut]] - turns[a[cut] + 1]
    piece = (done * pieces[cut][rid]) // np.maximum(tot[rid], 1)
    step = np.r_[False, (piece[1:] != piece[:-1]) & (rid[1:] == rid[:-1])]
    return g[step]


# --- fitting: the runs split until each fits ---------------------------------------------
#
# Two implementations of one arithmetic: the compiled kernel (`_curvefit.c`, built at install
# by setup.py), which fits each run depth-first, and the numpy rounds below, one round per
# level of splitting, where the kernel was not built. Both use real numbers only, the same
# operations in the same order (sums as the same tree, `_tree_sum`), and IEEE double without
# contraction, so they give the same bytes; tests/test_curves_kernel.py checks that.


KERNEL_ABI = 1
"""The version of _curvefit.c's arguments and results that this module calls (its `ABI`)."""


def kernel():
    """The compiled fitting kernel, or None when it was not built (no C compiler at install)
    or was built from an older source (its ABI is not KERNEL_ABI): numpy gives the same bytes."""
    try:
        from . import _curvefit
    except ImportError:
        return None
    return _curvefit if getattr(_curvefit, "ABI", None) == KERNEL_ABI else None


def _ranges(a: np.ndarray, b: np.ndarray):
    """For runs [a, b]: the run and the vertex of every vertex, run-major, and run offsets."""
    cnt = b - a + 1
    off = np.r_[0, np.cumsum(cnt)]
    rid = np.repeat(np.arange(len(a)), cnt)
    return rid, a[rid] + np.arange(off[-1]) - off[rid], off


def _hyp(x, y):
    """|(x, y)| as sqrt(x^2 + y^2): the same bits in numpy and in C (np.hypot and np.abs of a
    complex number may take SIMD paths of their own)."""
    return np.sqrt(x * x + y * y)


def _tree_sum(v: np.ndarray) -> np.ndarray:
    """The sum down the first axis (a power of two long) by pairs: ((v0 + v1) + (v2 + v3)) ...
    Fixed order, where numpy's own sum may take another."""
    while len(v) > 1:
        v = v[0::2] + v[1::2]
    return v[0]


def _seg_dist(px, py, ax, ay, bx, by, length):
    """Distance of points p to the segments from a along (bx, by) (length `length`)."""
    dx, dy = px - ax, py - ay
    t = np.divide(dx * bx + dy * by, length * length, out=np.zeros(len(px)), where=length > 0)
    t = np.clip(t, 0.0, 1.0)
    return _hyp(dx - t * bx, dy - t * by)


def _first_argmax(values, off):
    """Index (into values) of the first maximum of each block off[i]:off[i + 1] (non-empty)."""
    mx = np.maximum.reduceat(values, off[:-1])
    hit = np.flatnonzero(values == np.repeat(mx, np.diff(off)))
    blk = np.searchsorted(off, hit, side="right") - 1
    return hit[np.r_[True, blk[1:] != blk[:-1]]]


def _fit_runs(seq: _Seq, runs, tol: float):
    """Lines and cubics for every run, splitting until each fits: a list of (a, b, cubic,
    c1x, c1y, c2x, c2y) arrays, in no particular order."""
    a, b, straight, ta, tb, tc = runs
    tx = [np.ascontiguousarray(v, dtype=float) for v in (ta.real, ta.imag, tb.real, tb.imag)]
    tcx, tcy = np.ascontiguousarray(tc.real), np.ascontiguousarray(tc.imag)
    module = kernel()
    if module is not None and len(a):
        return [_fit_runs_c(module, seq, a, b, straight, *tx, tcx, tcy, tol)]
    return _fit_runs_np(seq, a, b, straight, *tx, tcx, tcy, tol)


def _fit_runs_c(module, seq: _Seq, a, b, straight, tax, tay, tbx, tby, tcx, tcy, tol):
    """The compiled kernel on every run (the same segments as `_fit_runs_np`)."""
    i64 = [np.ascontiguousarray(v, dtype=np.int64) for v in (a, b)]
    out = module.fit_runs(
        seq.zx, seq.zy, seq.ux, seq.uy, seq.length, seq.s, seq.nm, tcx, tcy,
        i64[0], i64[1], np.ascontiguousarray(straight, dtype=np.uint8),
        tax, tay, tbx, tby, float(tol),
        NEWTON_ROUNDS, SAMPLE_CLASSES[0], SAMPLE_CLASSES[-1], SPLIT_MARGIN,
    )  # fmt: skip
    sa, sb = (np.frombuffer(x, dtype=np.int64) for x in out[:2])
    cubic = np.frombuffer(out[2], dtype=np.uint8).astype(bool)
    return (sa, sb, cubic, *(np.frombuffer(x, dtype=float) for x in out[3:]))


def _fit_runs_np(seq: _Seq, a, b, straight, tax, tay, tbx, tby, tcx, tcy, tol):
    """The numpy rounds: every run that does not fit yet, split, one level per round."""
    zx, zy = seq.zx, seq.zy
    out = []
    while len(a):
        # a single edge is a line; so is any run within the tolerance of its chord
        rid, g, off = _ranges(a, b)
        abx, aby = zx[b] - zx[a], zy[b] - zy[a]
        dev = _seg_dist(
            zx[g], zy[g], zx[a][rid], zy[a][rid], abx[rid], aby[rid], _hyp(abx, aby)[rid]
        )
        line = np.maximum.reduceat(dev, off[:-1]) <= tol
        nil = np.zeros(int(line.sum()))
        out.append((a[line], b[line], np.zeros(len(nil), dtype=bool), nil, nil, nil, nil))
        split_at = np.zeros(len(a), dtype=np.int64)
        # straight runs that are not one line: split at the farthest vertex (Douglas-Peucker)
        dp = ~line & straight
        if dp.any():
            split_at[dp] = g[_first_argmax(dev, off)[dp]]
        smooth = np.flatnonzero(~line & ~straight)
        if len(smooth):
            s = smooth
            ok, c1x, c1y, c2x, c2y, worst = _fit_cubics(
                seq, a[s], b[s], tax[s], tay[s], tbx[s], tby[s], tol
            )
            good = s[ok]
            out.append(
                (a[good], b[good], np.ones(len(good), dtype=bool), c1x[ok], c1y[ok], c2x[ok], c2y[ok])
            )
            split_at[s[~ok]] = worst[~ok]
        again = np.flatnonzero(split_at > 0)
        k = split_at[again]
        a, b = np.r_[a[again], k], np.r_[k, b[again]]
        tax, tay = np.r_[tax[again], tcx[k]], np.r_[tay[again], tcy[k]]
        tbx, tby = np.r_[tcx[k], tbx[again]], np.r_[tcy[k], tby[again]]
        straight = np.r_[straight[again], straight[again]]
    return out


SAMPLE_CLASSES = (16,)
"""How many points a run's least-squares fit follows: the run's polyline sampled evenly by arc
length, the smallest class at least its number of edges (the largest for longer runs). Every run
of a class has the same number, so a batch of them is one dense array; the fit is then checked
against every vertex and edge of the run. One or two classes, powers of two up to 64 (their sums
are taken as a tree, `_tree_sum`; 64 is the compiled kernel's limit). One class of 16 samples
and 5 Newton rounds, where there were 8 or 16 and 3, fit closer: fewer segments at the same IoU
on the camera masks of bench/trace.py."""


def _samples(seq: _Seq, a, b, k: int):
    """k points on each run's polyline, evenly spaced by arc length (ends exact), as x and y
    (k, runs), and their chord-length parameters. Arc length in whole nanometres (seq.nm): a
    run's samples do not depend on the paths before it in the batch."""
    nm = seq.nm
    span = nm[b] - nm[a]
    j = np.arange(k, dtype=np.int64)
    target = nm[a][None, :] + (j[:, None] * span[None, :]) // (k - 1)
    e = np.searchsorted(nm, target, side="right") - 1
    e = np.clip(e, a[None, :], (b - 1)[None, :])
    d = (target - nm[e]) * 1e-9
    px = seq.zx[e] + d * seq.ux[e]
    py = seq.zy[e] + d * seq.uy[e]
    px[0], py[0] = seq.zx[a], seq.zy[a]
    px[-1], py[-1] = seq.zx[b], seq.zy[b]
    u = np.broadcast_to((j / (k - 1))[:, None], px.shape).copy()
    return px, py, u


def _handles(px, py, p0x, p0y, p3x, p3y, tax, tay, tbx, tby, u, arc):
    """Least-squares control points along the end tangents (Schneider), per run (a column of
    the (k, runs) arrays px, py at parameters `u`); where the system is singular or the
    handles come out negative or huge, a third of the chord."""
    mt = 1.0 - u
    b1 = 3.0 * mt * mt * u
    b2 = 3.0 * mt * u * u
    e0 = mt * mt * mt + b1  # the weight of p0 in B(u) with both handles at their ends
    e3 = b2 + u * u * u
    s11, s22, s12 = _tree_sum(b1 * b1), _tree_sum(b2 * b2), _tree_sum(b1 * b2)
    # residual sums: sum (pts - p0 e0 - p3 e3) * b_k
    rx = px - p0x * e0 - p3x * e3
    ry = py - p0y * e0 - p3y * e3
    r1x, r1y = _tree_sum(rx * b1), _tree_sum(ry * b1)
    r2x, r2y = _tree_sum(rx * b2), _tree_sum(ry * b2)
    c12 = -(tax * tbx + tay * tby) * s12  # tangent at the end points backwards: -tb
    x1 = r1x * tax + r1y * tay
    x2 = -(r2x * tbx + r2y * tby)
    det = s11 * s22 - c12 * c12
    good = np.abs(det) > 1e-12 * s11 * s22
    safe = np.where(good, det, 1.0)
    al1 = (x1 * s22 - x2 * c12) / safe
    al2 = (s11 * x2 - c12 * x1) / safe
    span = _hyp(p3x - p0x, p3y - p0y)
    bad = ~good | (al1 < 1e-6 * span) | (al2 < 1e-6 * span) | (al1 > arc) | (al2 > arc)
    al1 = np.where(bad, span / 3.0, al1)
    al2 = np.where(bad, span / 3.0, al2)
    return p0x + al1 * tax, p0y + al1 * tay, p3x - al2 * tbx, p3y - al2 * tby


def _power(p0, c1, c2, p3):
    """Power-basis coefficients of the cubics (one coordinate): B(u) = k0 + k1 u + k2 u^2 + k3 u^3."""
    return p0, 3.0 * (c1 - p0), 3.0 * (c2 - 2.0 * c1 + p0), p3 - p0 + 3.0 * (c1 - c2)


def _newton(kx, ky, px, py, u):
    """One Newton step of each sample's parameter towards the nearest point of its run's curve
    (power coefficients kx, ky per run), on (k, runs) arrays."""
    q, q1, q2 = [], [], []
    for (a0, a1, a2, a3), pp in ((kx, px), (ky, py)):
        q.append(((a3 * u + a2) * u + a1) * u + a0 - pp)
        q1.append((3.0 * a3 * u + 2.0 * a2) * u + a1)
        q2.append(6.0 * a3 * u + 2.0 * a2)
    num = q[0] * q1[0] + q[1] * q1[1]
    den = (q1[0] * q1[0] + q[0] * q2[0]) + (q1[1] * q1[1] + q[1] * q2[1])
    step = np.divide(num, den, out=np.zeros_like(u), where=den > 0)
    return np.clip(u - step, 0.0, 1.0)


def _fit_samples(seq: _Seq, a, b, tax, tay, tbx, tby, k: int):
    """Schneider's fit of every run to k samples of it, Newton-reparametrised: (c1x, c1y, c2x,
    c2y, and the samples' final parameters (k, runs))."""
    p0x, p0y, p3x, p3y = seq.zx[a], seq.zy[a], seq.zx[b], seq.zy[b]
    arc = seq.s[b] - seq.s[a]
    px, py, u = _samples(seq, a, b, k)
    c = _handles(px, py, p0x, p0y, p3x, p3y, tax, tay, tbx, tby, u, arc)
    for _ in range(NEWTON_ROUNDS):
        kx = _power(p0x, c[0], c[2], p3x)
        ky = _power(p0y, c[1], c[3], p3y)
        un = _newton(kx, ky, px, py, u)
        un[0], un[-1] = 0.0, 1.0
        # a run whose parameters would fall out of order keeps its old ones
        back = (np.diff(un, axis=0) < 0).any(axis=0)
        u = np.where(back, u, un)
        c = _handles(px, py, p0x, p0y, p3x, p3y, tax, tay, tbx, tby, u, arc)
    return (*c, u)


def _fit_cubics(seq: _Seq, a, b, tax, tay, tbx, tby, tol):
    """Fit each run [a, b] with end tangents ta, tb and check it both ways: (accepted, c1x,
    c1y, c2x, c2y, and the vertex to split at where not accepted)."""
    zx, zy, nm = seq.zx, seq.zy, seq.nm
    nrun = len(a)
    edges = b - a
    cls = np.searchsorted(np.array(SAMPLE_CLASSES), np.minimum(edges, SAMPLE_CLASSES[-1]))
    c1x, c1y, c2x, c2y = (np.zeros(nrun) for _ in range(4))
    rid, g, off = _ranges(a, b)
    uv = np.zeros(len(g))
    for c, k in enumerate(SAMPLE_CLASSES):
        sel = np.flatnonzero(cls == c)
        if not len(sel):
            continue
        *cs, us = _fit_samples(seq, a[sel], b[sel], tax[sel], tay[sel], tbx[sel], tby[sel], k)
        c1x[sel], c1y[sel], c2x[sel], c2y[sel] = cs
        # each vertex's parameter: its sample-space position's, interpolated
        row = np.full(nrun, -1, dtype=np.int64)
        row[sel] = np.arange(len(sel))
        at = np.flatnonzero(row[rid] >= 0)
        r = row[rid[at]]
        ra = a[sel][r]
        x = (nm[g[at]] - nm[ra]) * ((k - 1) / (nm[b[sel]] - nm[a[sel]]))[r]
        j = np.clip(np.floor(x).astype(np.int64), 0, k - 2)
        lo = us[j, r]
        uv[at] = lo + (x - j) * (us[j + 1, r] - lo)
    kx = _power(zx[a], c1x, c2x, zx[b])
    ky = _power(zy[a], c1y, c2y, zy[b])
    uv[off[:-1]] = 0.0
    uv[off[1:] - 1] = 1.0

    def at_u(kk, r, uu):
        return ((kk[3][r] * uu + kk[2][r]) * uu + kk[1][r]) * uu + kk[0][r]

    # (a) every vertex near the curve, at its parameter
    err_v = _hyp(at_u(kx, rid, uv) - zx[g], at_u(ky, rid, uv) - zy[g])
    ok = np.maximum.reduceat(err_v, off[:-1]) <= tol
    # (b) the curve near the polyline: between the parameters of an edge's two vertices, the
    # curve against that edge, at samples close enough that it cannot stray between them by
    # more than a tenth of the tolerance (|B''| is largest at an end: B'' is linear). The
    # curve at the edge's ends is within err_v of the edge's vertices, so only the samples
    # between them are measured.
    inner = np.flatnonzero(np.diff(rid) == 0)  # vertex positions that begin an edge
    err_e = np.zeros(len(inner))
    cand = np.flatnonzero(ok[rid[inner]])
    if len(cand):
        acc = np.maximum(
            _hyp(2.0 * kx[2], 2.0 * ky[2]),
            _hyp(6.0 * kx[3] + 2.0 * kx[2], 6.0 * ky[3] + 2.0 * ky[2]),
        )
        at = inner[cand]
        e_rid, e_g = rid[at], g[at]
        u0, u1 = uv[at], uv[at + 1]
        h = np.sqrt(0.8 * tol / np.maximum(acc, 1e-300))[e_rid]
        n = np.clip(np.ceil(np.abs(u1 - u0) / h), 1, 64).astype(np.int64)
        gap = (u1 - u0) / n
        slack = acc[e_rid] * gap * gap / 8.0
        bound = np.maximum(err_v[at], err_v[at + 1]) + slack
        more = np.flatnonzero(n > 1)
        if len(more):
            m = n[more] - 1  # the samples strictly inside
            sid = np.repeat(more, m)
            step = np.arange(int(m.sum())) - np.repeat(np.cumsum(m) - m, m) + 1
            us = u0[sid] + step * gap[sid]
            r = e_rid[sid]
            eg = e_g[sid]
            length = seq.length[eg]
            ds = _seg_dist(
                at_u(kx, r, us), at_u(ky, r, us), zx[eg], zy[eg],
                length * seq.ux[eg], length * seq.uy[eg], length,
            )  # fmt: skip
            worst = np.zeros(len(cand))
            worst[more] = np.maximum.reduceat(ds, np.cumsum(m) - m)
            bound = np.maximum(bound, worst + slack)
        err_e[cand] = bound
        worst_e = np.zeros(nrun)
        head = np.flatnonzero(np.r_[True, e_rid[1:] != e_rid[:-1]])
        worst_e[e_rid[head]] = np.maximum.reduceat(bound, head)
        ok &= worst_e <= tol
    split = np.zeros(nrun, dtype=np.int64)
    bad = np.flatnonzero(~ok)
    if len(bad):
        split[bad] = _split_vertex(rid, g, off, inner, a, b, err_v, err_e, bad)
    return ok, c1x, c1y, c2x, c2y, split


SPLIT_MARGIN = 8
"""A run that does not fit is split at its vertex of largest error, but not within
1 / SPLIT_MARGIN of its edges from either end (at least 2, so that there is a vertex to split at:
8 against 4 gave a few fewer segments in bench/trace.py)."""


def _split_vertex(rid, g, off, inner, a, b, err_v, err_e, runs):
    """For each of `runs`, the interior vertex of largest error (its own, or of the curve along
    either of its edges), not within 1 / SPLIT_MARGIN of the run's edges from either end, so that
    splits stay balanced."""
    score = err_v.copy()
    score[inner] = np.maximum(score[inner], err_e)
    score[inner + 1] = np.maximum(score[inner + 1], err_e)
    sub, pos, sub_off = _ranges(off[runs], off[runs + 1] - 1)
    n_e = (b - a)[runs]
    lo = np.maximum(a[runs] + n_e // SPLIT_MARGIN, a[runs] + 1)[sub]
    hi = np.minimum(b[runs] - n_e // SPLIT_MARGIN, b[runs] - 1)[sub]
    gs = g[pos]
    score = np.where((gs >= lo) & (gs <= hi), score[pos], -1.0)
    return gs[_first_argmax(score, sub_off)]


def _assemble(seq: _Seq, out) -> Fit:
    npath = len(seq.first)
    cols = [np.concatenate([o[i] for o in out]) for i in range(7)] if out else None
    if cols is None:
        cols = [np.zeros(0, dtype=np.int64)] * 2 + [np.zeros(0, dtype=bool)] + [np.zeros(0)] * 4
    order = np.argsort(cols[0], kind="stable")
    a, b, cubic, c1x, c1y, c2x, c2y = (c[order] for c in cols)
    ax, ay, bx, by = seq.zx[a], seq.zy[a], seq.zx[b], seq.zy[b]
    ctrl = np.empty((len(a), 3, 2))
    # a line stores the points a third and two thirds along it
    ctrl[:, 0, 0] = np.where(cubic, c1x, ax + (bx - ax) / 3.0)
    ctrl[:, 0, 1] = np.where(cubic, c1y, ay + (by - ay) / 3.0)
    ctrl[:, 1, 0] = np.where(cubic, c2x, ax + 2.0 * (bx - ax) / 3.0)
    ctrl[:, 1, 1] = np.where(cubic, c2y, ay + 2.0 * (by - ay) / 3.0)
    ctrl[:, 2, 0], ctrl[:, 2, 1] = bx, by
    path_of = np.searchsorted(seq.first, a, side="right") - 1
    offsets = np.r_[0, np.cumsum(np.bincount(path_of, minlength=npath))].astype(np.int64)
    starts = np.column_stack([seq.zx[seq.first], seq.zy[seq.first]])
    return Fit(starts, seq.closed, offsets, cubic, ctrl)
