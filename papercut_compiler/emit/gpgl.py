"""GPGL job file for Silhouette and Graphtec cutters: set-up, `M`/`D` moves, trailer.

Every command ends with the profile's terminator (ETX); coordinates are feed axis first with
the origin at the top left (the profile's axis order and origin). The firmware keeps one
command of look-ahead, so the trailer ends with a move that lets the last cut run (CUTTERS.md).
"""

from __future__ import annotations

from . import Job
from .paths import device_paths, device_points, point_commands


def _fields(s, sheet: tuple[float, float]) -> dict[str, int]:
    """Values for the profile's set-up placeholders, in device units where they are lengths."""
    p = s.profile
    upm = p.units_per_mm
    w, h = sheet
    return {
        "top": 0,
        "left": 0,
        "bottom": round(min(h, p.cut_area[1]) * upm),
        "right": round(min(w, p.cut_area[0]) * upm),
        "tool": p.tool,
        "force": round(s.force),
        "speed": round(s.speed),
        "offset": round(s.firmware_offset * upm),
    }


def commands(job: Job) -> list[str]:
    """The GPGL commands of the job, without terminators."""
    from ..devices.settings import Machine

    s = (job.machine if job.machine is not None else Machine()).settings("gpgl")
    values = _fields(s, job.sheet)
    out = [c.format(**values) for c in s.profile.setup]
    points, offsets = device_paths(job, s)
    for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist(), strict=True):
        out.append("M" + points[a])
        out.extend(["D" + p for p in points[a + 1 : b]])
    out.extend(c.format(**values) for c in s.profile.trailer)
    return out


def emit(job: Job) -> bytes:
    """The job as GPGL bytes: each of `commands` followed by the profile's terminator, the
    points written in bulk."""
    from ..devices.settings import Machine

    s = (job.machine if job.machine is not None else Machine()).settings("gpgl")
    end = s.profile.line_ending
    values = _fields(s, job.sheet)
    head = "".join(c.format(**values) + end for c in s.profile.setup).encode("latin-1")
    tail = "".join(c.format(**values) + end for c in s.profile.trailer).encode("latin-1")
    dev, offsets = device_points(job, s)
    e = end.encode("latin-1")
    # every point a command of its own: a "group" of one point after each path's start
    body = point_commands(dev, offsets, 1, [b"M", e + b"M", e + b"D"])
    return head + body + (e if body else b"") + tail
