"""What only the stack shows: paper hidden behind the layers in front, and paper seen only
through a gap too narrow to read. Both are warnings at the layer (the stack can still be cut).
"""

from __future__ import annotations

from typing import Any


def stack_findings(papers: list, min_holes: list[float], tolerance: float) -> list[tuple[int, str]]:
    """(layer index, message) for each layer whose paper the layers in front hide entirely,
    and for each layer with parts of paper visible only through gaps narrower than its
    `min_hole` (each part seen from the front is narrower than that everywhere)."""
    from ..regions import dust_width, overlay, polygons_of

    dust = dust_width(tolerance)
    out: list[tuple[int, str]] = []
    front: Any = None
    for k, paper in enumerate(papers):
        if front is not None:
            visible = overlay("difference", paper, front)
            parts = [p for p in polygons_of(visible) if not p.buffer(-dust / 2).is_empty]
            if not parts:
                out.append(
                    (k, "its paper is hidden entirely by the layers in front of it (cutting it is wasted)")
                )
            else:
                narrow = [p for p in parts if p.buffer(-min_holes[k] / 2).is_empty]
                if narrow:
                    out.append((k, _narrow_message(narrow, min_holes[k])))
        front = paper if front is None else overlay("union", front, paper)
    return out


def _narrow_message(parts: list, min_hole: float) -> str:
    biggest = max(parts, key=lambda p: (p.area, p.bounds))
    x0, y0, x1, y1 = biggest.bounds
    n = len(parts)
    what = "a part of its paper is" if n == 1 else f"{n} parts of its paper are"
    return (
        f"{what} seen only through gaps narrower than min_hole {min_hole:g} mm, which would not "
        f"read (the largest {biggest.area:.3g} mm² at x {x0:.1f}..{x1:.1f}, y {y0:.1f}..{y1:.1f} mm)"
    )
