"""Isohedral tilings of the plane (Section 4; Grunbaum and Shephard's 81 types with free
parameters), through `tactile`, a Python port of Kaplan's Tactile.

A tiling is scaled so that one tile has area `cell`^2, rotated by `rotation` degrees and placed
with its origin at `origin`; `tiles` returns every tile that meets a box, as shapely polygons.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from tactile import EdgeShape, IsohedralTiling, tiling_types

from .edges import Control, edge_curve

TYPES: tuple[int, ...] = tuple(tiling_types)


class TilingProblem(ValueError):
    """A tiling that cannot be built as asked; the message says which field and why."""

    def __init__(self, message: str, field: str):
        super().__init__(message)
        self.field = field


def type_name(number: int) -> str:
    return f"IH{number:02d}"


def make_tiling(number: int, params: Sequence[float] | None) -> IsohedralTiling:
    """The tactile tiling of type IH`number` with these tiling-vertex parameters (or defaults)."""
    if number not in TYPES:
        raise TilingProblem(f"{type_name(number)} is not one of the 81 isohedral types", "type")
    from .node import param_count_problem

    tiling = IsohedralTiling(number)
    problem = param_count_problem(tiling, params)
    if problem:
        raise TilingProblem(problem, "params")
    if params is not None:
        tiling.parameters = [float(p) for p in params]
    return tiling


def edge_shapes(tiling: IsohedralTiling) -> list[str]:
    """The symmetry letter (J, U, S, I) of each of the tiling's edge shapes, by edge shape id."""
    return [EdgeShape(s).name for s in tiling.edge_shapes]


def scale_for(tiling: IsohedralTiling, cell: float) -> float:
    """The factor that gives one tile the area `cell`^2 (a period holds num_aspects tiles)."""
    from .node import collapse_problem

    problem = collapse_problem(tiling)
    if problem:
        raise TilingProblem(problem, "params")
    return cell / math.sqrt(period_area(tiling))


def period_area(tiling: IsohedralTiling) -> float:
    """The area of one tile in tiling coordinates: a period's area over its tiles."""
    t1, t2 = tiling.t1, tiling.t2
    return abs(t1.x * t2.y - t1.y * t2.x) / tiling.num_aspects


def prototile(
    tiling: IsohedralTiling, edges: Sequence[Control] | None, scale: float, tolerance: float
) -> np.ndarray:
    """The outline of the prototile in tiling coordinates, edges curved as `edges` say."""
    from .node import edge_count_problem, edge_shape_problem

    letters = edge_shapes(tiling)
    problem = edge_count_problem(tiling, edges)
    if problem:
        raise TilingProblem(problem, "edges")
    edges = list(edges) if edges is not None else [[] for _ in letters]
    for i, (letter, control) in enumerate(zip(letters, edges, strict=True)):
        problem = edge_shape_problem(letter, control)
        if problem:
            raise TilingProblem(
                f"edge shape {i} of {type_name(tiling.tiling_type)}: {problem}", "edges"
            )
    verts = tiling.vertices
    n = len(verts)
    longest = [0.0] * len(letters)
    for i, sid in enumerate(tiling.ttd.edge_shape_ids[:n]):
        p, q = verts[i], verts[(i + 1) % n]
        longest[sid] = max(longest[sid], math.hypot(q.x - p.x, q.y - p.y) * scale)
    curves = [
        edge_curve(letter, control, longest[i], tolerance)
        for i, (letter, control) in enumerate(zip(letters, edges, strict=True))
    ]
    outline = []
    for part in tiling.shapes:
        curve = curves[part.id]
        seq = curve[-2::-1] if part.rev else curve[1:]
        a, b, c, d, e, f = part.T
        outline.extend((a * x + b * y + c, d * x + e * y + f) for x, y in seq)
    ring = np.asarray(outline)
    tile = shapely.Polygon(ring)
    # A tile whose area is not the period's share overlaps its neighbours (or leaves gaps).
    if not tile.is_valid or abs(tile.area - period_area(tiling)) > 1e-6 * period_area(tiling):
        raise TilingProblem(
            f"with these parameters and edges the {type_name(tiling.tiling_type)} tile crosses "
            "itself or its neighbours; use smaller parameter changes or flatter edges",
            "params" if not any(edges) else "edges",
        )
    return ring


def placement(scale: float, rotation: float, origin: tuple[float, float]) -> np.ndarray:
    """The affine map [a, b, c, d, e, f] from tiling coordinates to the sheet."""
    r = math.radians(rotation)
    cr, sr = math.cos(r) * scale, math.sin(r) * scale
    return np.array([cr, -sr, origin[0], sr, cr, origin[1]])


def tiles(
    tiling: IsohedralTiling,
    outline: np.ndarray,
    world: np.ndarray,
    box: tuple[float, float, float, float],
) -> np.ndarray:
    """Every tile (shapely Polygons, ordered by lattice position and aspect) meeting `box`."""
    a, b, c, d, e, f = world
    t1, t2 = tiling.t1, tiling.t2
    # Sheet -> lattice coordinates (multiples of t1, t2), done directly rather than through
    # tactile's fill_region, which misses rows for some types (IH59) on a 0/0 slope.
    to_tiling = np.linalg.inv(np.array([[a, b], [d, e]]))
    to_lattice = np.linalg.inv(np.array([[t1.x, t2.x], [t1.y, t2.y]]))
    corners = np.array([[box[0], box[1]], [box[2], box[1]], [box[2], box[3]], [box[0], box[3]]])
    local = (corners - [c, f]) @ to_tiling.T
    reach = float(np.abs(outline).max()) * 2.0
    reach_ij = np.abs(to_lattice).sum(axis=1) * reach + 1.0
    ij = local @ to_lattice.T
    lo = np.floor(ij.min(axis=0) - reach_ij).astype(int)
    hi = np.ceil(ij.max(axis=0) + reach_ij).astype(int)
    count = (hi[0] - lo[0] + 1) * (hi[1] - lo[1] + 1) * tiling.num_aspects
    if count > 20_000_000:
        raise TilingProblem(f"the tiling would need {count} tiles; make `cell` larger", "cell")
    jj, ii = np.meshgrid(np.arange(lo[1], hi[1] + 1), np.arange(lo[0], hi[0] + 1), indexing="ij")
    shift = np.stack(
        [ii.ravel() * t1.x + jj.ravel() * t2.x, ii.ravel() * t1.y + jj.ravel() * t2.y], 1
    )
    aspects = np.asarray(tiling.aspects, dtype=float)  # (aspects, 6)
    m = np.repeat(aspects[None], len(shift), axis=0)  # (cells, aspects, 6)
    m[:, :, 2] += shift[:, 0:1]
    m[:, :, 5] += shift[:, 1:2]
    m = m.reshape(-1, 6)
    # Compose with the placement: world . m
    m = np.stack(
        [
            a * m[:, 0] + b * m[:, 3],
            a * m[:, 1] + b * m[:, 4],
            a * m[:, 2] + b * m[:, 5] + c,
            d * m[:, 0] + e * m[:, 3],
            d * m[:, 1] + e * m[:, 4],
            d * m[:, 2] + e * m[:, 5] + f,
        ],
        axis=1,
    )
    x, y = outline[:, 0], outline[:, 1]
    xs = m[:, 0:1] * x + m[:, 1:2] * y + m[:, 2:3]
    ys = m[:, 3:4] * x + m[:, 4:5] * y + m[:, 5:6]
    polys = shapely.polygons(np.stack([xs, ys], axis=-1))
    keep = shapely.intersects(polys, shapely.box(*box))
    return polys[keep]
