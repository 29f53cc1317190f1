"""The `motifs` leaf: ornamental motifs placed along a stroke (Section 4, Figures 8 and 9).

The stroke is SVG path data (each subpath one stroke; y up unless `y: down`) or points joined
by a smooth spline. The motif is a built-in one, SVG path data, or an SVG file. By default the
motifs are holes (a Pattern, to cut out of a backing shape); `as: paper` gives paper, usually in
several pieces (Pieces) that an operator joins to something else.
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Literal

from pydantic import Field, model_validator

from ..registry import node_kind, node_precheck
from ..schema.base import Angle, Length, NonNegativeLength, Point, PositiveLength, ShapeRole

if TYPE_CHECKING:
    from ..context import EvalContext, Limits
    from ..errors import Diagnostic
    from ..precheck import PrecheckContext

MotifName = Literal[
    "crescent", "sawtooth", "water", "fire", "cloud", "petal", "willow_leaf", "dot", "band", "brush"
]
"""Built-in motifs (motifs/library.py): Figure 8's seven, and dot, band, brush."""

MAX_MOTIFS = 200_000


class Motifs(ShapeRole):
    """Motifs along a stroke, aligned to its tangent and bent to follow its curvature."""

    file_fields = ("motif_file",)

    kind: Literal["motifs"]
    as_: Literal["paper", "holes"] = Field(
        "holes",
        alias="as",
        description="holes (default): motifs are holes to cut from paper. paper: motifs are paper.",
    )
    stroke: str | None = Field(
        None, min_length=1, description="SVG path data; each subpath is a stroke."
    )
    points: list[Point] | None = Field(
        None, min_length=2, description="Points the stroke passes through."
    )
    smooth: bool = Field(
        True, description="Join `points` with a Catmull-Rom spline (else straight)."
    )
    closed: bool = Field(False, description="`points` form a closed loop.")
    at: Point = Field(
        (0.0, 0.0), description="Offset added to the stroke (path or points) after scaling (mm)."
    )
    scale: float = Field(1.0, gt=0, description="Millimetres per stroke unit.")
    y: Literal["up", "down"] = Field(
        "up", description="down: the stroke's y axis points down, as in SVG files."
    )
    motif: MotifName | None = Field(None, description="A built-in motif (default crescent).")
    motif_path: str | None = Field(
        None, min_length=1, description="A motif as SVG path data (y up)."
    )
    motif_file: str | None = Field(None, min_length=1, description="A motif from an SVG file.")
    size: PositiveLength = Field(8.0, description="Motif height across the stroke.")
    stretch: float = Field(1.0, gt=0, description="Extra scale of the motif along the stroke.")
    spacing: PositiveLength | None = Field(None, description="Distance between motif centres.")
    count: int | None = Field(None, ge=1, le=MAX_MOTIFS, description="Number of motifs per stroke.")
    density: float | None = Field(None, gt=0, description="Motifs per centimetre of stroke.")
    fit: Literal["spaced", "stretch"] = Field(
        "spaced",
        description="stretch: one motif stretched along the whole stroke (a skeletal stroke).",
    )
    offset: Length = Field(
        0.0, description="Shift of the motifs off the stroke, along its normal (left)."
    )
    angle: Angle = Field(0.0, description="Turn of every motif relative to the tangent.")
    alternate: bool = Field(False, description="Mirror every other motif across the stroke.")
    size_jitter: float = Field(0.0, ge=0, le=0.9, description="Random size change, as a fraction.")
    angle_jitter: Angle = Field(
        0.0, ge=0, le=180, description="Random turn, up to this many degrees."
    )
    spacing_jitter: float = Field(
        0.0, ge=0, le=1, description="Random shift, as a fraction of the spacing."
    )
    deform: bool = Field(True, description="Bend motifs along the stroke (else only turn them).")
    min_width: NonNegativeLength = Field(
        0.0,
        description="Round off tips, strips, notches and slits narrower than this, of the motifs "
        "as placed and joined where they overlap (set it to the material's min_hole for holes, "
        "min_strip for paper) so that the blade can cut them.",
    )
    seed: int = Field(0, description="Seed of the jitter.")

    @model_validator(mode="after")
    def _one_of_each(self) -> Motifs:
        if (self.stroke is None) == (self.points is None):
            raise ValueError("give the stroke as either `stroke` (path data) or `points`, not both")
        if sum(v is not None for v in (self.motif, self.motif_path, self.motif_file)) > 1:
            raise ValueError("give one of `motif`, `motif_path` and `motif_file`")
        if sum(v is not None for v in (self.spacing, self.count, self.density)) > 1:
            raise ValueError("give one of `spacing`, `count` and `density`")
        return self


def motif_problems(node: Motifs, limits: Limits, motif_file=None) -> list[tuple]:
    """(message, character offset in the field's string or None, field) of what is wrong with
    the node without geometry: the stroke and motif path data read strictly, the motifs it
    would place, an SVG motif file's size in segments. For the pre-check and the build."""
    import math

    from ..pathdata import (
        PathDataError,
        describe_problem,
        extent,
        is_flat,
        length_estimate,
        parse_path_data,
    )
    from ..precheck import MAX_LENGTH

    out: list[tuple] = []
    strokes, length = 1, None
    if node.stroke is not None:
        try:
            data = parse_path_data(node.stroke, limits.max_path_segments)
        except PathDataError as exc:
            msg = f"invalid SVG path data in the stroke {describe_problem(node.stroke, exc)}"
            out.append((msg, exc.offset, "stroke"))
        else:
            length = length_estimate(data) * node.scale
            strokes = sum(1 for sp in data.subpaths if sp.segments)
            reach = extent(data) * node.scale
            if length == 0:
                out.append(("the stroke path draws nothing", None, "stroke"))
    else:
        pts = node.points
        length = sum(math.dist(a, b) for a, b in zip(pts, pts[1:], strict=False)) * node.scale
        if node.closed:
            length += math.dist(pts[-1], pts[0]) * node.scale
        reach = max(abs(c) for p in pts for c in p) * node.scale
    if length is not None:
        reach += max(abs(node.at[0]), abs(node.at[1]))
        if reach > MAX_LENGTH:
            field = "stroke" if node.stroke is not None else "points"
            out.append(
                (
                    f"the stroke reaches {reach:g} mm, beyond the limit of {MAX_LENGTH:g} mm",
                    None,
                    field,
                )
            )
            return out
    spacing = 10.0 / node.density if node.density is not None else node.spacing
    if node.fit == "spaced" and length is not None:
        if spacing is not None and length / spacing > MAX_MOTIFS:
            out.append(
                (
                    _too_many(length / spacing),
                    None,
                    "spacing" if node.density is None else "density",
                )
            )
        elif node.count is not None and node.count * strokes > MAX_MOTIFS:
            out.append((_too_many(node.count * strokes), None, "count"))
    if node.motif_path is not None:
        try:
            data = parse_path_data(node.motif_path, limits.max_path_segments)
        except PathDataError as exc:
            msg = f"motif_path: invalid SVG path data {describe_problem(node.motif_path, exc)}"
            out.append((msg, exc.offset, "motif_path"))
        else:
            lines = all(s[0] == "L" for sp in data.subpaths for s in sp.segments)
            if lines and len({p[1] for p in data.points()}) == 1:
                out.append(("motif_path: the motif path has no height", None, "motif_path"))
            elif is_flat(data):
                out.append(("motif_path: the motif path encloses no area", None, "motif_path"))
    if motif_file is not None:
        problem = svg_file_problem(motif_file, limits.max_path_segments)
        if problem:
            out.append(
                (f"cannot read a motif from '{node.motif_file}': {problem}", None, "motif_file")
            )
    return out


def _too_many(total: float) -> str:
    return f"this spacing places about {total:.0f} motifs, over the limit of {MAX_MOTIFS}"


def svg_file_problem(path, max_segments: int) -> str | None:
    """Why an SVG motif file is refused before svgelements reads it: more path segments (in
    its `d` and `points` attributes, counted from the bytes) than `max_segments`, or not XML."""
    import re
    import xml.etree.ElementTree as ET

    from ..pathdata import segments_at_least

    try:
        data = Path(path).read_bytes()
    except OSError as exc:
        return f"it cannot be read ({exc.strerror or exc})"
    total = 0
    for m in re.finditer(rb"\b(d|points)\s*=\s*(?:\"([^\"]*)\"|'([^']*)')", data):
        value = (m.group(2) if m.group(2) is not None else m.group(3)).decode("latin-1")
        if m.group(1) == b"d":
            total += 1 + segments_at_least(value)
        else:
            total += len(value.replace(",", " ").split()) // 2
        if total > max_segments:
            return f"it has more than {max_segments} path segments, over the limit"
    try:
        ET.fromstring(data)  # one feed: expat re-reads a long token at every chunk of a stream
    except ET.ParseError as exc:
        return f"it is not an SVG file ({exc})"
    return None


@node_precheck(Motifs)
def _motif_check(node: Motifs, pctx: PrecheckContext) -> list[Diagnostic]:
    file = pctx.file(node.motif_file) if node.motif_file is not None else None
    out = []
    for msg, offset, field in motif_problems(node, pctx.limits, file):
        text = getattr(node, field)
        if offset is not None:
            out.append(pctx.error_in(msg, text, offset, field))
        else:
            out.append(pctx.error(msg, field))
    return out


def _strokes(node: Motifs, ctx: EvalContext) -> list:
    import numpy as np

    from .stroke import Stroke, stroke_from_points, strokes_from_path

    tol = ctx.tolerance / node.scale
    if node.points is not None:
        raw = [
            stroke_from_points(node.points, smooth=node.smooth, closed=node.closed, tolerance=tol)
        ]
    else:
        try:
            raw = strokes_from_path(node.stroke, tol)
        except (ValueError, IndexError) as e:
            ctx.fail(f"invalid SVG path data in the stroke: {e}", "stroke")
        if not raw:
            ctx.fail("the stroke path draws nothing", "stroke")
    flip = np.array([node.scale, -node.scale if node.y == "down" else node.scale])
    return [Stroke(s.points * flip + np.asarray(node.at), s.closed) for s in raw]


def _motif(node: Motifs, ctx: EvalContext):
    from .library import builtin_motif
    from .placement import motif_from_path, motif_from_svg

    if node.motif_path is not None:
        try:
            return motif_from_path(node.motif_path, node.size, ctx.tolerance)
        except (ValueError, IndexError) as e:
            ctx.fail(f"motif_path: {e}", "motif_path")
    if node.motif_file is not None:
        file = ctx.path(node.motif_file, "motif_file")
        problem = svg_file_problem(file, ctx.limits.max_path_segments)
        if problem:
            ctx.fail(f"cannot read a motif from '{node.motif_file}': {problem}", "motif_file")
        try:
            return motif_from_svg(str(file), node.size, ctx.tolerance)
        except Exception as e:  # svgelements raises many kinds on a malformed file
            ctx.fail(f"cannot read a motif from '{node.motif_file}': {e}", "motif_file")
    return builtin_motif(node.motif or "crescent")


@node_kind(Motifs)
def motifs(node: Motifs, ctx: EvalContext):
    import shapely

    from ..regions import as_pattern, as_pieces
    from .placement import Placement, motifs_along

    for msg, _, field in motif_problems(node, ctx.limits):
        ctx.fail(msg, field)
    strokes = _strokes(node, ctx)
    spacing = 10.0 / node.density if node.density is not None else node.spacing
    placement = Placement(
        size=node.size,
        stretch=node.stretch,
        spacing=spacing,
        count=node.count,
        fit=node.fit,
        offset=node.offset,
        angle=node.angle,
        alternate=node.alternate,
        size_jitter=node.size_jitter,
        angle_jitter=node.angle_jitter,
        spacing_jitter=node.spacing_jitter,
        deform=node.deform,
        min_width=node.min_width,
    )
    geom = motifs_along(strokes, _motif(node, ctx), placement, node.seed, ctx.tolerance)
    ctx.check_vertices(len(shapely.get_coordinates(geom)))
    if geom.is_empty and node.min_width > 0:
        ctx.fail(
            f"no motif is left: each is narrower everywhere than min_width {node.min_width:g} mm",
            "min_width",
        )
    if geom.is_empty:
        ctx.fail("no motif was placed: the stroke is empty")
    return as_pattern(geom) if node.as_ == "holes" else as_pieces(geom)
