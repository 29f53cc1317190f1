"""Spacer frames: the sheet's usable area with the front layer's window cut out, one for each
gap between two layers, so the stack can be built from card alone.

Every gap's frame has the same shape, so the frames are cut from one file per card thickness
with a count (`cut_groups`), as a person assembling the box works: load the card of one
thickness and run the same job as many times as there are gaps that thick. Five identical
files, one per gap, would only leave them to find out that the files are the same."""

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


def cut_groups(spacers: list[tuple[int, float, Any]]) -> list[tuple[float, Any, list[int]]]:
    """The spacer frames to cut: one per distinct (thickness, shape) among `spacers`' (layer in
    front, gap, Region), as (thickness, Region, the layers in front of the gaps it fills), in
    the order of their first gap."""
    groups: dict[tuple, tuple[float, Any, list[int]]] = {}
    for front, gap, region in spacers:
        key = (round(gap, 6), region.polygon.wkb)
        groups.setdefault(key, (gap, region, []))[2].append(front)
    return list(groups.values())
