"""The stack of a layered scene, as the previews (light box, 3D model) read it.

A `Stack` is what a built layered scene hands to `layers.lightbox` and `layers.model3d`: the
paper of every layer (front to back), its colour, where it sits in depth and how thick it is.
Geometry is shapely in sheet millimetres, y up with the origin at the sheet's lower left, the
convention of the whole project (regions.py); a renderer that draws with y down flips it.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    from shapely.geometry.base import BaseGeometry


@dataclass(frozen=True)
class StackLayer:
    """One sheet of the stack: its paper (what is left after cutting) and where it sits.

    `z` is the distance in mm from the front face of the stack to this sheet's front face,
    increasing backwards (the front layer has z = 0). `opacity` is how much of the light one
    thickness of this paper stops (0 clear, 1 opaque).
    """

    name: str
    paper: BaseGeometry
    color: str
    z: float
    thickness: float
    opacity: float = 0.85


@dataclass(frozen=True)
class Stack:
    """The layers front to back, the sheet they are cut from, and where the light comes from."""

    layers: tuple[StackLayer, ...]
    sheet_w: float
    sheet_h: float
    light: str = "back"
