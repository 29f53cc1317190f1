"""GPGL job file for Silhouette and Graphtec cutters: set-up, `M`/`D` moves, trailer.

Every command ends with the profile's terminator (ETX); coordinates are feed axis first with
the origin at the top left (the profile's axis order and origin). The firmware keeps one
command of look-ahead, so the trailer ends with a move that lets the last cut run (CUTTERS.md).
"""

from __future__ import annotations

from . import Job
from .paths import device_paths, device_points, framed, job_settings, point_commands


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


def _frame(job: Job):
    """The settings, and the profile's set-up and trailer commands with their values."""
    s = job_settings(job, "gpgl")
    values = _fields(s, job.sheet)
    p = s.profile
    return s, [c.format(**values) for c in p.setup], [c.format(**values) for c in p.trailer]


def commands(job: Job) -> list[str]:
    """The GPGL commands of the job, without terminators."""
    s, head, tail = _frame(job)
    out = list(head)
    points, offsets = device_paths(job, s)
    for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist(), strict=True):
        out.append("M" + points[a])
        out.extend(["D" + p for p in points[a + 1 : b]])
    return out + tail


def emit(job: Job) -> bytes:
    """The job as GPGL bytes: each of `commands` followed by the profile's terminator, the
    points written in bulk."""
    s, head, tail = _frame(job)
    end = s.profile.line_ending
    dev, offsets = device_points(job, s)
    e = end.encode("latin-1")
    # every point a command of its own: a "group" of one point after each path's start
    body = point_commands(dev, offsets, 1, [b"M", e + b"M", e + b"D"])
    return framed(head, body, tail, end, "latin-1")
