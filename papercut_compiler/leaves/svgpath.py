"""SVG path data (`d`): lines, curves and arcs, parsed by svgelements, flattened within tolerance.

Subpaths combine by the fill rule (nonzero by default, as in SVG; or evenodd), so a path with
an inner subpath drawn the other way is a shape with a hole. Coordinates are scene millimetres
with y up unless `y: down` (as drawn in an SVG editor), then scaled and moved by `at`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field

from ..pathdata import MAX_SPLITS
from ..registry import node_kind, node_precheck
from ..schema.base import Point, ShapeRole

if TYPE_CHECKING:
    from ..context import EvalContext
    from ..errors import Diagnostic
    from ..precheck import PrecheckContext


def _parse(d: str):
    """The svgelements Path for `d`, or the character offset where parsing fails."""
    from svgelements import Path

    try:
        return Path(d), None
    except (ValueError, IndexError):
        lo, hi = 0, len(d)
        while lo < hi:  # the longest prefix that still parses
            mid = (lo + hi + 1) // 2
            try:
                Path(d[:mid])
                lo = mid
            except (ValueError, IndexError):
                hi = mid - 1
        return None, lo


_MAX_SPLITS = MAX_SPLITS
"""A curve piece is sampled at most 4 * 2**11 + 1 times: enough for any sheet at 0.01 mm
(the pre-check's estimate counts with the same number)."""


def flatten_curve(fn, tolerance: float):
    """Sample t -> point on [0, 1] (`fn` takes an array of t, gives an (n, 2) array) at 4, 8,
    16, ... even steps until every chord's midpoint is within `tolerance` of the curve's."""
    import numpy as np

    n = 4
    for _ in range(_MAX_SPLITS):
        t = np.linspace(0.0, 1.0, n + 1)
        pts = fn(t)
        mids = fn((t[:-1] + t[1:]) / 2)
        err = np.hypot(*(mids - (pts[:-1] + pts[1:]) / 2).T)
        if err.max(initial=0.0) <= tolerance:
            return pts
        n *= 2
    return pts


def flatten_path(d: object, tolerance: float) -> list:
    """SVG path data (a string or an svgelements Path) as polylines: (points, closed) per
    subpath, the points an (n, 2) array without repeats in a row. Coordinates stay as written
    (an SVG's y down); the caller flips or scales them. A path leaf fills the subpaths (open
    ones closed, as SVG fills them); a motif's stroke follows them."""
    import numpy as np
    from svgelements import Close, Line, Move, Path

    path = d if isinstance(d, Path) else Path(str(d))
    subpaths: list = []
    current: list = []
    closed = False

    def finish() -> None:
        if current:
            pts = dedupe(np.concatenate(current))
            if len(pts) >= 2:
                subpaths.append((pts, closed))

    for seg in path.segments():
        if isinstance(seg, Move):
            finish()
            current, closed = [np.array([[seg.end.x, seg.end.y]], dtype=float)], False
        elif isinstance(seg, (Line, Close)):
            if seg.start is None or seg.end is None:
                continue
            if not current:
                current = [np.array([[seg.start.x, seg.start.y]], dtype=float)]
            current.append(np.array([[seg.end.x, seg.end.y]], dtype=float))
            closed = closed or isinstance(seg, Close)
        else:
            if not current:
                current = [np.array([[seg.start.x, seg.start.y]], dtype=float)]
            current.append(
                flatten_curve(lambda t, s=seg: np.asarray(s.npoint(t), float), tolerance)[1:]
            )
    finish()
    return subpaths


def dedupe(pts, eps: float = 1e-9):
    """`pts` (an (n, 2) array) without the points that repeat the one before them."""
    import numpy as np

    keep = np.ones(len(pts), bool)
    keep[1:] = np.hypot(*np.diff(pts, axis=0).T) > eps
    return pts[keep]


def fill_rings(rings: list, rule: str):
    """The area the rings (point lists or arrays) enclose under the SVG fill rule, as shapely
    geometry: for "evenodd" the area inside an odd number of them (the rings' interiors
    XORed in turn), for "nonzero" the faces of their arrangement whose winding number is not
    0. Path leaves, motifs drawn as paths and glyph outlines are filled here."""
    import shapely
    from shapely.geometry import LinearRing, Polygon

    from ..regions import GRID

    if rule == "evenodd":
        out = Polygon()
        for r in rings:
            if len(r) >= 3:
                out = shapely.symmetric_difference(out, shapely.make_valid(Polygon(r)))
        return out
    closed = [LinearRing(r) for r in rings if len(r) >= 3]
    if not closed:
        return Polygon()
    faces = shapely.polygonize(shapely.get_parts(shapely.union_all(closed)))
    subpaths = [shapely.make_valid(Polygon(r)) for r in closed]
    signs = [1 if r.is_ccw else -1 for r in closed]
    keep = []
    for face in shapely.get_parts(faces):
        p = face.representative_point()
        inside = [s for s, sub in zip(signs, subpaths, strict=True) if sub.contains(p)]
        if sum(inside) != 0:
            keep.append(face)
    return shapely.union_all(keep, grid_size=GRID)


class SvgPath(ShapeRole):
    """A shape from SVG path data: M/L/H/V/C/S/Q/T/A/Z, absolute or relative."""

    kind: Literal["path"]
    d: str = Field(min_length=1, description="SVG path data.")
    at: Point = Field((0.0, 0.0), description="Offset added after scaling (mm).")
    scale: float = Field(1.0, gt=0, description="Millimetres per path unit.")
    y: Literal["up", "down"] = Field(
        "up", description="down: the path's y axis points down, as in SVG files."
    )
    fill_rule: Literal["nonzero", "evenodd"] = "nonzero"


def path_problems(node: SvgPath, tolerance: float, max_segments: int, max_vertices: int):
    """(message, character offset or None, field) of what is wrong with the node's path data
    without geometry: the data read strictly, its segment count, the vertices flattening it
    would make, whether it closes or encloses anything. For the pre-check and the build."""
    from ..pathdata import (
        PathDataError,
        closed_rings,
        describe_problem,
        extent,
        is_flat,
        parse_path_data,
        vertex_estimate,
    )
    from ..precheck import MAX_LENGTH

    try:
        data = parse_path_data(node.d, max_segments)
    except PathDataError as exc:
        return [(f"invalid SVG path data {describe_problem(node.d, exc)}", exc.offset, "d")]
    reach = extent(data) * node.scale + max(abs(node.at[0]), abs(node.at[1]))
    if reach > MAX_LENGTH:
        return [
            (f"the path reaches {reach:g} mm, beyond the limit of {MAX_LENGTH:g} mm", None, "d")
        ]
    if not closed_rings(data):
        return [("the path data draws no closed area", None, "d")]
    if is_flat(data):
        return [("the path data encloses no area", None, "d")]
    count = vertex_estimate(data, tolerance / node.scale)
    if count > max_vertices:
        return [
            (
                f"this node would make about {count} vertices, over the limit of {max_vertices}",
                None,
                "d",
            )
        ]
    return []


@node_precheck(SvgPath)
def _path_check(node: SvgPath, pctx: PrecheckContext) -> list[Diagnostic]:
    limits = pctx.limits
    return [
        pctx.error_in(msg, node.d, offset, field) if offset is not None else pctx.error(msg, field)
        for msg, offset, field in path_problems(
            node, pctx.tolerance, limits.max_path_segments, limits.max_vertices
        )
    ]


@node_kind(SvgPath)
def path(node: SvgPath, ctx: EvalContext):
    from shapely import affinity

    limits = ctx.limits
    for msg, _, field in path_problems(
        node, ctx.tolerance, limits.max_path_segments, limits.max_vertices
    ):
        ctx.fail(msg, field)
    parsed, offset = _parse(node.d)
    if parsed is None:
        near = node.d[offset : offset + 12]
        ctx.fail(f"invalid SVG path data at character {offset + 1} (near '{near}')", "d")
    rings = [pts for pts, _ in flatten_path(parsed, ctx.tolerance / node.scale) if len(pts) >= 3]
    if not rings:
        ctx.fail("the path data draws no closed area", "d")
    ctx.check_vertices(sum(len(r) for r in rings), "d")
    shape = fill_rings(rings, node.fill_rule)
    if shape.is_empty:
        ctx.fail("the path data encloses no area", "d")
    sy = -node.scale if node.y == "down" else node.scale
    shape = affinity.scale(shape, node.scale, sy, origin=(0, 0))
    return affinity.translate(shape, *node.at)
