"""SVG path data read strictly, in plain Python: every token checked, the first bad one located.

svgelements (which the build flattens paths with) skips what it cannot read, so
`M 50 50 L 60 50 L 60 60 Z X 3` used to build with `X 3` silently dropped. This reader is run
first, by `papercut check` and by the build alike: it refuses bad data with the offset of the
offending token, and counts the segments before anything is flattened, so a path of a million
commands is refused before the work. It also gives what the pre-checks estimate from: every
segment in absolute coordinates, so that the work of flattening, the length of a stroke and
whether a path encloses any area can be known without geometry libraries.
"""

from __future__ import annotations

import math
import re
from dataclasses import dataclass, field

_NUMBER = re.compile(r"[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?")
_NUMBER_SEP = re.compile(r"([-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?)[\s,]*")
_SEP = re.compile(r"[\s,]*")
_ATOMIC = r"((?>[-+]?(?:\d+\.?\d*|\.\d+)(?:[eE][-+]?\d+)?))[\s,]*"  # no backtracking: 12 is not 1 2
_GROUPS: dict[int, re.Pattern[str]] = {}
"""k -> the pattern of k numbers in a row: a whole segment's numbers in one match (the fast
path; the slow one locates a problem). Compiled on first use: the four cost milliseconds,
which every scene would pay at import, path data or not."""


def _group(k: int) -> re.Pattern[str]:
    pattern = _GROUPS.get(k)
    if pattern is None:
        pattern = _GROUPS[k] = re.compile(_ATOMIC * k)
    return pattern


_COMMANDS = frozenset("MmLlHhVvCcSsQqTtAaZz")
_NO_LETTERS = str.maketrans("", "", "MmLlHhVvCcSsQqTtAa")
_ARGS = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2, "A": 7, "Z": 0}
_WHAT = {
    "M": "x y",
    "L": "x y",
    "H": "x",
    "V": "y",
    "C": "x1 y1 x2 y2 x y",
    "S": "x2 y2 x y",
    "Q": "x1 y1 x y",
    "T": "x y",
    "A": "rx ry angle large-arc sweep x y",
}
MAX_SEGMENTS = 50_000
"""The most segments a path (or a stroke, or a motif) may have: a scene error beyond it."""


class PathDataError(ValueError):
    """Path data that cannot be read; `offset` is the index of the offending character."""

    def __init__(self, message: str, offset: int):
        super().__init__(message)
        self.offset = offset


Point = tuple[float, float]


@dataclass
class Subpath:
    """One subpath: its start, its segments (kind, points with the start first), closed."""

    start: Point
    segments: list[tuple] = field(default_factory=list)
    closed: bool = False
    after_close: bool = False  # drawn on after a Z, from the last subpath's start


@dataclass
class PathData:
    subpaths: list[Subpath]
    count: int  # segments, moves included

    def points(self):
        """Every point of every segment, control points included."""
        for sp in self.subpaths:
            yield sp.start
            for seg in sp.segments:
                yield from seg[1]


def parse_path_data(d: str, max_segments: int = MAX_SEGMENTS) -> PathData:
    """The segments of `d` in absolute coordinates; PathDataError at the first bad token, or
    when there are more than `max_segments` segments (counted before they are all read)."""
    least = segments_at_least(d)
    if least > max_segments:
        raise PathDataError(
            f"the path has at least {least} segments, over the limit of {max_segments}", 0
        )
    n = len(d)
    pos = _SEP.match(d, 0).end()
    subpaths: list[Subpath] = []
    current: Subpath | None = None
    x = y = 0.0
    last_ctrl: Point | None = None  # reflected by S (cubic) and T (quadratic)
    last_kind = ""
    count = 0
    cmd = ""
    if pos >= n:
        raise PathDataError("the path data is empty", 0)
    while pos < n:
        ch = d[pos]
        if ch in _COMMANDS:
            cmd, cmd_at = ch, pos
            pos = _SEP.match(d, pos + 1).end()
            fresh = True
        elif not cmd:
            raise PathDataError(f"a path starts with a move (M or m), not {ch!r}", pos)
        else:
            fresh = False
            if cmd in "Zz":
                if _NUMBER.match(d, pos) is None:
                    raise PathDataError(f"{ch!r} is neither a command letter nor a number", pos)
                raise PathDataError("Z takes no numbers", pos)
        up = cmd.upper()
        if not subpaths and up != "M":
            raise PathDataError(f"a path starts with a move (M or m), not {cmd!r}", cmd_at)
        if up == "Z":
            if current is not None and not current.closed:
                count += 1
                current.closed = True
                x, y = current.start
            last_ctrl, last_kind = None, "Z"
            continue
        want = _ARGS[up]
        group_at = pos
        args: list[float] = []
        fast = _group(want).match(d, pos) if up != "A" else None
        if fast is not None:
            args = [float(v) for v in fast.groups()]
            if math.isfinite(sum(args)):
                pos = fast.end()
            else:
                args = []
        elif not fresh and _NUMBER.match(d, pos) is None:
            raise PathDataError(f"{ch!r} is neither a command letter nor a number", pos)
        while len(args) < want:
            if pos >= n or d[pos].upper() in _ARGS:
                got = "none" if not args else str(len(args))
                where = cmd_at if not args and fresh else group_at
                raise PathDataError(
                    f"{cmd} takes {want} number{'s' if want > 1 else ''} ({_WHAT[up]}), got {got}",
                    where,
                )
            if up == "A" and len(args) in (3, 4):  # the flags: one digit, maybe unseparated
                if d[pos] not in "01":
                    raise PathDataError(f"an arc flag is 0 or 1, not {d[pos]!r}", pos)
                args.append(float(d[pos]))
                pos = _SEP.match(d, pos + 1).end()
                continue
            m = _NUMBER_SEP.match(d, pos)
            if m is None:
                raise PathDataError(f"{d[pos]!r} is not a number", pos)
            value = float(m.group(1))
            if not math.isfinite(value):
                raise PathDataError(f"the number {m.group(1)!r} is too large", pos)
            args.append(value)
            pos = m.end()
        count += 1
        if count > max_segments:
            raise PathDataError(
                f"the path has more than {max_segments} segments, over the limit", group_at
            )
        rel = cmd.islower()
        ox, oy = (x, y) if rel else (0.0, 0.0)
        if up == "M":
            x, y = args[0] + ox, args[1] + oy
            if current is not None and current.closed is False and not current.segments:
                subpaths.pop()
            current = Subpath((x, y))
            subpaths.append(current)
            cmd = "l" if rel else "L"  # more pairs after a move are lines
            last_ctrl, last_kind = None, "M"
            continue
        if current is None or current.closed:  # drawing on after Z starts at the last start
            current = Subpath((x, y), after_close=True)
            subpaths.append(current)
        p0 = (x, y)
        if up == "L":
            p1 = (args[0] + ox, args[1] + oy)
            seg = ("L", (p0, p1))
        elif up == "H":
            p1 = (args[0] + ox, y)
            seg = ("L", (p0, p1))
        elif up == "V":
            p1 = (x, args[0] + oy)
            seg = ("L", (p0, p1))
        elif up == "C":
            c1, c2 = (args[0] + ox, args[1] + oy), (args[2] + ox, args[3] + oy)
            p1 = (args[4] + ox, args[5] + oy)
            seg, last = ("C", (p0, c1, c2, p1)), c2
        elif up == "S":
            c1 = _reflect(last_ctrl, p0) if last_kind in "CS" and last_ctrl else p0
            c2, p1 = (args[0] + ox, args[1] + oy), (args[2] + ox, args[3] + oy)
            seg, last = ("C", (p0, c1, c2, p1)), c2
        elif up == "Q":
            c1, p1 = (args[0] + ox, args[1] + oy), (args[2] + ox, args[3] + oy)
            seg, last = ("Q", (p0, c1, p1)), c1
        elif up == "T":
            c1 = _reflect(last_ctrl, p0) if last_kind in "QT" and last_ctrl else p0
            p1 = (args[0] + ox, args[1] + oy)
            seg, last = ("Q", (p0, c1, p1)), c1
        else:  # A
            p1 = (args[5] + ox, args[6] + oy)
            seg = ("A", (p0, p1), abs(args[0]), abs(args[1]), args[2])
        current.segments.append(seg)
        last_ctrl = last if up in "CSQT" else None
        last_kind = up
        x, y = p1
    return PathData(subpaths, count)


def segments_at_least(d: str) -> int:
    """A lower bound on the segments of path data, counted fast (before parsing it): every
    command letter but Z starts one; and every word between spaces and commas holds a number
    or a letter, while no segment takes more than 7 numbers."""
    letters = len(d) - len(d.translate(_NO_LETTERS))
    if len(d) < 10_000:
        return letters
    words = len(d.replace(",", " ").split())
    return max(letters, (words - letters - d.count("z") - d.count("Z")) // 7)


def _reflect(ctrl: Point, about: Point) -> Point:
    return (2 * about[0] - ctrl[0], 2 * about[1] - ctrl[1])


def describe_problem(d: str, exc: PathDataError) -> str:
    """`at character N (near '...'): why`, for a message about path data."""
    near = d[exc.offset : exc.offset + 12]
    return f"at character {exc.offset + 1} (near '{near}'): {exc}"


# ---- estimates from the segments, for limits checked before the work -------------------------


def _arc_chords(radius: float, sweep: float, tolerance: float) -> int:
    from .flatten import segments_for_arc

    return segments_for_arc(radius, sweep, tolerance, minimum=1)


MAX_SPLITS = 12
"""The build samples a curve at 4, 8, 16, ... even steps, at most 4 * 2**(MAX_SPLITS - 1)
(leaves/svgpath.flatten_curve)."""


def segment_points(seg: tuple, tolerance: float) -> int:
    """About how many points flattening one segment within `tolerance` gives: the chords its
    curvature needs, rounded up to the build's 4, 8, 16, ... even steps and at most its last."""
    kind = seg[0]
    if kind == "L":
        return 1
    if kind == "A":
        (p0, p1), rx, ry, angle = seg[1], seg[2], seg[3], seg[4]
        r = max(_arc_radius(p0, p1, rx, ry, angle), math.dist(p0, p1) / 2)
        chords = _arc_chords(r, 2 * math.pi, tolerance)
    else:
        pts = seg[1]
        second = [
            math.hypot(a[0] - 2 * b[0] + c[0], a[1] - 2 * b[1] + c[1])
            for a, b, c in zip(pts, pts[1:], pts[2:], strict=False)
        ]
        bound = max(second) * (0.25 if kind == "Q" else 0.75)
        chords = math.ceil(math.sqrt(bound / tolerance)) if bound > 0 else 1
    steps, most = 4, 4 * 2 ** (MAX_SPLITS - 1)
    while steps < min(chords, most):
        steps *= 2
    return steps


def _arc_radius(p0, p1, rx: float, ry: float, angle: float) -> float:
    """The larger radius of an arc's ellipse once radii too small to join its ends are scaled
    up, as SVG (and svgelements) scale them: an arc `A 0.01 49 ...` between ends 100 apart is
    drawn on an ellipse thousands of mm long, whose ends the even steps must sample finely."""
    if rx == 0 or ry == 0:
        return 0.0
    phi = math.radians(angle)
    dx, dy = (p0[0] - p1[0]) / 2, (p0[1] - p1[1]) / 2
    x = math.cos(phi) * dx + math.sin(phi) * dy
    y = -math.sin(phi) * dx + math.cos(phi) * dy
    scale = math.sqrt((x / rx) ** 2 + (y / ry) ** 2)
    return max(rx, ry) * max(1.0, scale)


def vertex_estimate(path: PathData, tolerance: float) -> int:
    """About how many vertices the build's flattening of `path` within `tolerance` makes."""
    return sum(1 + sum(segment_points(s, tolerance) for s in sp.segments) for sp in path.subpaths)


def length_estimate(path: PathData) -> float:
    """The length of the path's segments, curves measured along 16 chords each (within a few
    percent of the true length for the curves of a stroke)."""
    total = 0.0
    for sp in path.subpaths:
        for seg in sp.segments:
            total += _segment_length(seg)
        if sp.closed:
            end = sp.segments[-1][1][-1] if sp.segments else sp.start
            total += math.dist(end, sp.start)
    return total


def _segment_length(seg: tuple) -> float:
    kind, pts = seg[0], seg[1]
    if kind == "L":
        return math.dist(*pts)
    if kind == "A":
        p0, p1 = pts
        r = max(seg[2], seg[3], math.dist(p0, p1) / 2)
        return min(math.pi * r, 2 * math.pi * r)  # at most a half turn of the larger radius
    samples = [_bezier(pts, i / 16) for i in range(17)]
    return sum(math.dist(a, b) for a, b in zip(samples, samples[1:], strict=False))


def _bezier(pts, t: float) -> Point:
    while len(pts) > 1:
        pts = [
            (a[0] + (b[0] - a[0]) * t, a[1] + (b[1] - a[1]) * t)
            for a, b in zip(pts, pts[1:], strict=False)
        ]
    return pts[0]


def is_flat(path: PathData) -> bool:
    """Whether the path certainly encloses no area: only straight segments, and every point of
    each subpath on one line (a curve or an arc may bulge, so they are left to the build)."""
    for sp in path.subpaths:
        if any(s[0] != "L" for s in sp.segments):
            return False
        pts = [sp.start, *(s[1][1] for s in sp.segments)]
        far = max(pts, key=lambda p: math.dist(p, sp.start))
        dx, dy = far[0] - sp.start[0], far[1] - sp.start[1]
        norm = math.hypot(dx, dy)
        if norm == 0:
            continue
        scale = max(1.0, *(abs(c) for p in pts for c in p))
        for p in pts:
            if abs(dx * (p[1] - sp.start[1]) - dy * (p[0] - sp.start[0])) / norm > 1e-12 * scale:
                return False
    return True


def closed_rings(path: PathData) -> int:
    """How many subpaths the build's flattening closes into rings (3 points or more)."""
    n = 0
    for sp in path.subpaths:
        # after a Z the build starts a subpath at the first segment's end, unless it is a curve
        first = 0 if sp.after_close and sp.segments and sp.segments[0][0] == "L" else 1
        points = first + sum(1 if s[0] == "L" else 4 for s in sp.segments)
        n += points >= 3
    return n


def extent(path: PathData) -> float:
    """The largest absolute coordinate of any point of the path (control points included)."""
    return max((max(abs(p[0]), abs(p[1])) for p in path.points()), default=0.0)
