"""Emitters: one module per output format, each `emit(job: Job) -> bytes` (see registry.EMITTERS)."""

from __future__ import annotations

import weakref
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from ..cutplan import CutPlan
    from ..regions import Region


@dataclass(frozen=True, eq=False)
class Job:
    """Everything an emitter may write from: the checked design and its cut plan."""

    name: str
    region: Region
    plan: CutPlan
    sheet: tuple[float, float]
    machine: Any  # the scene's machine settings (devices.settings.Machine)
    extra: dict = field(default_factory=dict)
    curve_tolerance: float | None = None
    """How far (mm) the PDF's and SVG's curves may be from the cut polylines (None:
    curves.TOLERANCE); for a scene, `curve_tolerance(scene.tolerance)`."""

    @cached_property
    def fitted(self):
        """The cuts as lines and cubics (curves.Fit), fitted once for the PDF and the SVG; None
        when there are no cuts. Once per plan and tolerance, whatever the Job: a layer of a
        shadow box is written as its own PDF and SVG and as a page of the combined PDF."""
        from ..curves import TOLERANCE, fit_paths

        cuts = self.plan.cuts
        if not cuts:
            return None
        tolerance = TOLERANCE if self.curve_tolerance is None else self.curve_tolerance
        fits = _FITS.setdefault(self.plan, {})
        if tolerance not in fits:
            fits[tolerance] = fit_paths([c.points for c in cuts], [c.closed for c in cuts], tolerance)
        return fits[tolerance]


_FITS: weakref.WeakKeyDictionary = weakref.WeakKeyDictionary()
"""plan -> {tolerance: its fit}, for as long as the plan lives."""


def curve_tolerance(chord_tolerance: float) -> float:
    """The curve-fitting tolerance for outlines flattened to `chord_tolerance`: twice it. The
    chords lie up to one tolerance inside the curve they flatten, so a curve that follows the
    original shape is already that far from them; the second is the fit's own room. (At one
    tolerance, finely flattened circles stay chords.)"""
    return 2.0 * chord_tolerance
