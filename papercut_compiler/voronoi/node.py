"""The `voronoi` leaf (Figure 7 d): the Voronoi diagram of seeded sites in a region, as a
lattice of thickened edges (paper) or its cells shrunk to holes (`as: holes`)."""

from __future__ import annotations

from typing import TYPE_CHECKING, Literal

from pydantic import Field

from ..registry import node_kind, node_precheck
from ..schema.base import (
    LatticeBorder,
    LatticeLine,
    LatticeMinHole,
    LatticeRim,
    NodeModel,
    PositiveLength,
)

if TYPE_CHECKING:
    from ..context import EvalContext
    from ..errors import Diagnostic
    from ..precheck import PrecheckContext
    from ..regions import Value


class Voronoi(NodeModel):
    """A Voronoi lattice: sites inside `clip`, `spacing` apart on average, from `seed`."""

    kind: Literal["voronoi"]
    sites: Literal["blue-noise", "random"] = Field(
        "blue-noise",
        description="blue-noise: Poisson-disk sites, no two closer than `spacing`. "
        "random: uniform sites, `count` of them.",
    )
    spacing: PositiveLength = Field(
        8.0, description="Blue noise: the least distance between sites."
    )
    count: int | None = Field(
        None, ge=1, description="Random: how many sites (default: the area over spacing^2)."
    )
    relax: int = Field(0, ge=0, le=100, description="Lloyd relaxation steps (0: none).")
    seed: int = Field(0, ge=0, description="Same seed, same sites, same output.")
    line: LatticeLine = 1.0
    border: LatticeBorder = None
    min_hole: LatticeMinHole = None
    rim: LatticeRim = True
    clip: Operand | None = Field(  # noqa: F821
        None, description="The area to fill (default: the sheet inside its margin)."
    )
    as_: Literal["paper", "holes"] = Field(
        "paper",
        alias="as",
        description="paper: the lattice of thickened edges. holes: the cells, shrunk, as holes.",
    )


def _site_estimate(node: Voronoi, area: float) -> int:
    """The vertices the build expects of this many sites (12 a cell), before making them."""
    expected = int(area / node.spacing**2) + 1
    count = node.count if node.count is not None else expected
    return max(count, 2 * expected) * 12


@node_precheck(Voronoi)
def _voronoi_check(node: Voronoi, pctx: PrecheckContext) -> list[Diagnostic]:
    field = "spacing" if node.count is None else "count"
    if node.clip is None and pctx.sheet is not None:
        s = pctx.sheet
        area = max(0.0, s.width - 2 * s.margin) * max(0.0, s.height - 2 * s.margin)
        return pctx.vertices(_site_estimate(node, area), field)
    if node.count is not None:  # the clip's area is known once it is evaluated
        return pctx.vertices(node.count * 12, field)
    return []


@node_kind(Voronoi, operands=("clip",))
def voronoi(node: Voronoi, ctx: EvalContext, clip: Value | None = None) -> Value:
    import numpy as np

    from ..lattice import cell_holes, clip_area, finish
    from . import sites as vd

    area = clip_area(clip, ctx)
    expected = int(area.area / node.spacing**2) + 1
    count = node.count if node.count is not None else expected
    ctx.check_vertices(
        _site_estimate(node, area.area), "spacing" if node.count is None else "count"
    )
    rng = np.random.default_rng(node.seed)
    if node.sites == "random":
        sites = vd.uniform_sites(area, count, rng)
    else:
        sites = vd.poisson_disk_sites(area, node.spacing, rng)
    if len(sites) < 2:
        ctx.fail("fewer than two sites fit in the clip: make `spacing` smaller", "spacing")
    sites = vd.lloyd(sites, area, node.relax)
    cells = vd.voronoi_cells(sites, area)
    line = node.line
    border = line if node.border is None else node.border
    min_hole = line if node.min_hole is None else node.min_hole
    holes = cell_holes(cells, area, line, border, min_hole, node.rim)
    return finish(node, ctx, clip, area, holes, "Voronoi cell")
