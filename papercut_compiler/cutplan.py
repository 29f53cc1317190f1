"""CutPlan: the ordered closed cuts for one sheet that every job format writes from.

Points are in millimetres on the sheet (y up, origin lower left); each emitter converts to its
device's units and axes. Emitters write only what the plan says: no reordering of their own.
A knife emitter derives the tool's real path (overcut, corner loops, passes) from the cuts with
`devices.knife.knife_paths`; PDF and SVG draw `points` as they are.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Cut:
    """One cut: a polyline in mm. Closed cuts do not repeat their first point at the end.

    `points[0]` is where the tool goes down (the start vertex the planner chose) and the order
    of the points is the cutting direction.
    """

    points: np.ndarray
    closed: bool = True
    role: str = "hole"  # "hole", "outline", "island", "mark"
    depth: int = 0  # containment depth: the outline is 0, a hole in it 1, an island in that 2
    parent: int = -1  # index in the plan of the closed cut that encloses this one, or -1
    source: int = -1  # index of this path in the order the design gave it

    @property
    def length(self) -> float:
        pts = np.vstack([self.points, self.points[:1]]) if self.closed else self.points
        return float(np.hypot(*np.diff(pts, axis=0).T).sum())

    @property
    def end(self) -> np.ndarray:
        """Where the tool comes up (before overcut): the start again for a closed cut."""
        return self.points[0] if self.closed else self.points[-1]


@dataclass(frozen=True, eq=False)
class CutPlan:
    """Cuts in the order they are made, inner first; `travel` is pen-up distance in mm.

    `home` is the device origin on the sheet, where travel starts and ends. `notes` holds the
    figures for the report's `plan` (travel, `blade_down_mm`: every pass of every cut with its
    overcut, estimated time, profile).
    """

    sheet: tuple[float, float]
    cuts: tuple[Cut, ...]
    travel: float = 0.0
    notes: dict = field(default_factory=dict)
    home: tuple[float, float] = (0.0, 0.0)
    sheet_index: int = 0  # which sheet of a split design (0 when not split)
    offset: tuple[float, float] = (0.0, 0.0)  # where this sheet's origin is in the design (split)

    @property
    def cut_length(self) -> float:
        """The cuts' length (mm), each once, without passes or overcut: the report's
        `outline_length_mm`."""
        return float(sum(cut_lengths(self.cuts)))


def cut_lengths(cuts) -> list[float]:
    """`Cut.length` of every cut: the segment lengths of all of them in one array, each cut's
    summed over its own slice (the same numbers, added in the same order, as one by one)."""
    if not cuts:
        return []
    blocks = [part for c in cuts for part in ((c.points, c.points[:1]) if c.closed else (c.points,))]
    pts = np.concatenate(blocks)
    steps = np.hypot(*np.diff(pts, axis=0).T)
    sizes = [len(c.points) + (min(1, len(c.points)) if c.closed else 0) for c in cuts]
    ends = np.cumsum(sizes).tolist()
    return [float(steps[e - m : max(e - 1, e - m)].sum()) for e, m in zip(ends, sizes, strict=True)]
