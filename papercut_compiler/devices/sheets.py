"""A design larger than the device's cut area, split onto several sheets with registration marks.

Neighbouring sheets overlap by `overlap` mm; in each overlap strip two small square marks are
cut through the paper at the same design coordinates on both sheets, so that the sheets can be
pinned into register and glued. Each sheet is planned on its own (inner first, travel).
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..cutplan import CutPlan


def _tiles(size: float, limit: float, overlap: float) -> list[tuple[float, float]]:
    """(start, length) of each sheet along one axis: as few as fit, equal, overlapping."""
    if size <= limit:
        return [(0.0, size)]
    if limit <= overlap:
        raise ValueError(f"an overlap of {overlap:g} mm leaves nothing of a {limit:g} mm cut area")
    n = math.ceil((size - overlap) / (limit - overlap))
    length = (size + (n - 1) * overlap) / n
    return [(i * (length - overlap), length) for i in range(n)]


def _square(cx: float, cy: float, side: float) -> np.ndarray:
    h = side / 2
    return np.array([[cx - h, cy - h], [cx + h, cy - h], [cx + h, cy + h], [cx - h, cy + h]])


def _marks(paper, strips, side: float) -> list[np.ndarray]:
    """Two marks per overlap strip, where the paper is there to take them (design mm)."""
    from shapely.geometry import Polygon

    out = []
    for x0, y0, x1, y1 in strips:
        vertical = (x1 - x0) < (y1 - y0)
        found = []
        for t in np.linspace(0.1, 0.9, 17):
            cx = (x0 + x1) / 2 if vertical else x0 + t * (x1 - x0)
            cy = y0 + t * (y1 - y0) if vertical else (y0 + y1) / 2
            sq = _square(cx, cy, side)
            if paper.covers(Polygon(sq).buffer(side / 2)):
                found.append(sq)
        if found:
            out.extend([found[0], found[-1]] if len(found) > 1 else found)
    return out


def plan_sheets(
    region,
    sheet: tuple[float, float],
    machine=None,
    overlap: float | None = None,
    mark: float = 2.0,
) -> list[CutPlan]:
    """One CutPlan per sheet (a single plan when the design fits), each in its sheet's own
    coordinates; `plan.offset` is where that sheet's origin lies in the design."""
    import shapely
    from shapely.geometry import box

    from ..plan import plan_cuts, plan_paths, rings_of
    from ..regions import GRID
    from .settings import Machine

    machine = machine if machine is not None else Machine()
    overlap = machine.overlap if overlap is None else overlap
    settings = machine.settings()
    aw, ah = settings.profile.cut_area
    xs, ys = _tiles(sheet[0], aw, overlap), _tiles(sheet[1], ah, overlap)
    if len(xs) == len(ys) == 1:
        return [plan_cuts(region, sheet, machine)]
    geometry = getattr(region, "geometry", region)
    plans = []
    for j, (y0, th) in enumerate(ys):
        for i, (x0, tw) in enumerate(xs):
            strips = []
            if i > 0:
                strips.append((x0, y0, x0 + overlap, y0 + th))
            if i + 1 < len(xs):
                strips.append((x0 + tw - overlap, y0, x0 + tw, y0 + th))
            if j > 0:
                strips.append((x0, y0, x0 + tw, y0 + overlap))
            if j + 1 < len(ys):
                strips.append((x0, y0 + th - overlap, x0 + tw, y0 + th))
            paper = shapely.intersection(geometry, box(x0, y0, x0 + tw, y0 + th), grid_size=GRID)
            rings = [r - (x0, y0) for r in rings_of(paper)]
            marks = [m - (x0, y0) for m in _marks(paper, strips, mark)]
            plan = plan_paths(rings + marks, (tw, th), settings)
            cuts = tuple(
                replace(c, role="mark") if c.source >= len(rings) else c for c in plan.cuts
            )
            k = j * len(xs) + i
            notes = {
                **plan.notes,
                "sheet": f"{k + 1} of {len(xs) * len(ys)}",
                "sheet_offset_mm": [x0, y0],
                "marks": len(marks),
            }
            plans.append(replace(plan, cuts=cuts, notes=notes, sheet_index=k, offset=(x0, y0)))
    return plans
