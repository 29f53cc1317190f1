"""Spacer frames: the sheet's usable area with the front layer's window cut out, one for each
gap between two layers, so the stack can be built from card alone."""

from __future__ import annotations

from typing import Any


class NoWindow(Exception):
    """The front layer has no hole to frame."""


def window_of(front: Any):
    """The front layer's window: its largest hole (a polygon)."""
    from shapely.geometry import Polygon

    rings = [Polygon(r) for r in front.interiors]
    if not rings:
        raise NoWindow("the front layer has no window (no hole) for the spacers to frame")
    return max(rings, key=lambda p: (p.area, p.bounds))


def spacer_paper(sheet: tuple[float, float, float], front: Any, holes: Any = None):
    """The paper of a spacer frame: the sheet inside its margin minus the front layer's window
    (and the registration holes, when given)."""
    from shapely.geometry import box

    from ..regions import overlay

    w, h, m = sheet
    paper = overlay("difference", box(m, m, w - m, h - m), window_of(front))
    return paper if holes is None else overlay("difference", paper, holes)
