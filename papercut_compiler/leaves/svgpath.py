"""SVG path data (`d`): lines, curves and arcs, parsed by svgelements, flattened within tolerance.

Subpaths combine by the fill rule (nonzero by default, as in SVG; or evenodd), so a path with
an inner subpath drawn the other way is a shape with a hole. Coordinates are scene millimetres
with y up unless `y: down` (as drawn in an SVG editor), then scaled and moved by `at`.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field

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


def _flatten_segment(seg, tolerance: float, out: list, depth_limit: int = 16) -> None:
    """Append points of `seg` after its start, subdividing until each chord is within tolerance."""
    import numpy as np

    def point(t):
        p = seg.point(t)
        return (float(p[0]), float(p[1]))

    def recurse(t0, p0, t1, p1, depth):
        tm = (t0 + t1) / 2
        pm = point(tm)
        # deviation of the curve's midpoint (and quarter points) from the chord
        chord = np.subtract(p1, p0)
        length = float(np.hypot(*chord))

        def dev(p):
            if length == 0:
                return float(np.hypot(p[0] - p0[0], p[1] - p0[1]))
            return abs(chord[0] * (p[1] - p0[1]) - chord[1] * (p[0] - p0[0])) / length

        q1, q3 = point((t0 + tm) / 2), point((tm + t1) / 2)
        if depth < depth_limit and max(dev(pm), dev(q1), dev(q3)) > tolerance:
            recurse(t0, p0, tm, pm, depth + 1)
            recurse(tm, pm, t1, p1, depth + 1)
        else:
            out.append(p1)

    p0 = point(0.0)
    # start from a few pieces so that S-shaped curves whose midpoint lies on the chord are seen
    ts = [0.0, 0.25, 0.5, 0.75, 1.0]
    pts = [p0] + [point(t) for t in ts[1:]]
    for i in range(4):
        recurse(ts[i], pts[i], ts[i + 1], pts[i + 1], 0)


def flatten_path(path, tolerance: float) -> list[list[tuple[float, float]]]:
    """Subpaths of an svgelements Path as closed point lists (open subpaths are closed)."""
    from svgelements import Close, Line, Move

    rings: list[list[tuple[float, float]]] = []
    current: list[tuple[float, float]] = []
    for seg in path:
        if isinstance(seg, Move):
            if len(current) >= 3:
                rings.append(current)
            current = [(float(seg.end[0]), float(seg.end[1]))]
        elif isinstance(seg, Close):
            if len(current) >= 3:
                rings.append(current)
            current = []
        elif isinstance(seg, Line):
            current.append((float(seg.end[0]), float(seg.end[1])))
        else:
            if not current:
                current = [(float(seg.start[0]), float(seg.start[1]))]
            _flatten_segment(seg, tolerance, current)
    if len(current) >= 3:
        rings.append(current)
    return rings


def fill_rings(rings: list, rule: str):
    """The area the rings enclose under the SVG fill rule, as shapely geometry."""
    import shapely
    from shapely.geometry import LinearRing, Polygon

    from ..regions import GRID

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
        winding = sum(inside) if rule == "nonzero" else len(inside) % 2
        if winding != 0:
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
    rings = flatten_path(parsed, ctx.tolerance / node.scale)
    if not rings:
        ctx.fail("the path data draws no closed area", "d")
    ctx.check_vertices(sum(len(r) for r in rings), "d")
    shape = fill_rings(rings, node.fill_rule)
    if shape.is_empty:
        ctx.fail("the path data encloses no area", "d")
    sy = -node.scale if node.y == "down" else node.scale
    shape = affinity.scale(shape, node.scale, sy, origin=(0, 0))
    return affinity.translate(shape, *node.at)
