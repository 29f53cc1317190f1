"""CutPlan: the ordered closed cuts for one sheet that every job format writes from.

Points are in millimetres on the sheet (y up, origin lower left); each emitter converts to its
device's units and axes. Emitters write only what the plan says: no reordering of their own.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np


@dataclass(frozen=True, eq=False)
class Cut:
    """One cut: a polyline in mm. Closed cuts do not repeat their first point at the end."""

    points: np.ndarray
    closed: bool = True
    role: str = "hole"  # "hole", "outline", "island", "mark"
    depth: int = 0  # containment depth: the outline is 0, a hole in it 1, an island in that 2

    @property
    def length(self) -> float:
        pts = np.vstack([self.points, self.points[:1]]) if self.closed else self.points
        return float(np.hypot(*np.diff(pts, axis=0).T).sum())


@dataclass(frozen=True, eq=False)
class CutPlan:
    """Cuts in the order they are made, inner first; `travel` is pen-up distance in mm."""

    sheet: tuple[float, float]
    cuts: tuple[Cut, ...]
    travel: float = 0.0
    notes: dict = field(default_factory=dict)

    @property
    def cut_length(self) -> float:
        return float(sum(c.length for c in self.cuts))
