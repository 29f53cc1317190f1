"""SVG for laser cutters and viewers: sheet-sized in mm, one closed path per cut, in cut order,
no fill, a hairline stroke. SVG's y axis points down, so y is flipped about the sheet."""

from __future__ import annotations

from xml.sax.saxutils import escape

import numpy as np

from . import Job
from .paths import format_pairs


def path_data(points: np.ndarray, height: float, closed: bool) -> str:
    pts = np.column_stack([points[:, 0], height - points[:, 1]])
    pts = np.round(pts, 4) + 0.0  # + 0.0 turns -0.0 into 0.0
    d = "M%.4f %.4f" % tuple(pts[0])
    if len(pts) > 1:
        d += format_pairs(pts[1:], "L%.4f %.4f")
    return d + ("Z" if closed else "")


def _stroke(job: Job) -> tuple[str, float]:
    """The laser profile's cut colour and hairline width (the scene's machine, or laser-svg)."""
    from ..devices.settings import Machine

    machine = job.machine if job.machine is not None else Machine()
    profile = machine.settings("svg").profile
    return profile.stroke_color, profile.stroke_width


def emit(job: Job) -> bytes:
    width, height = job.sheet
    color, stroke = _stroke(job)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:g}mm" height="{height:g}mm" '
        f'viewBox="0 0 {width:g} {height:g}">',
        f"<title>{escape(job.name)}</title>",
        f'<g id="cut" fill="none" stroke="{color}" stroke-width="{stroke:g}">',
    ]
    for i, cut in enumerate(job.plan.cuts):
        lines.append(
            f'<path id="cut{i + 1}" data-role="{cut.role}" d="{path_data(cut.points, height, cut.closed)}"/>'
        )
    lines += ["</g>", "</svg>", ""]
    return "\n".join(lines).encode("utf-8")
