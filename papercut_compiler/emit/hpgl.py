"""HP-GL job file: `IN;SP1;[VS;FS;]PU x,y;PD x,y,...;...;PU0,0;SP0;`, holes before the outline.

Writes the plan's cuts in the plan's order (inner first, travel-minimised); units, axes and
line endings come from the device profile. One PD holds at most PD_POINTS points, so that a
sender can split the stream on command boundaries into blocks smaller than a device buffer.
"""

from __future__ import annotations

from . import Job
from .paths import device_paths, device_points, framed, job_settings, point_commands

PD_POINTS = 16


def _frame(job: Job):
    """The settings, and the commands before and after the cuts: initialise, select the pen
    (and its speed and force when the profile writes them); lift home, put the pen away."""
    s = job_settings(job, "hpgl")
    head = ["IN", "SP1"] + ([f"VS{s.speed:g}", f"FS{s.force:g}"] if s.write_speed else [])
    return s, head, ["PU0,0", "SP0"]


def commands(job: Job) -> list[str]:
    """The HP-GL commands of the job, without terminators' line endings."""
    s, head, tail = _frame(job)
    out = list(head)
    points, offsets = device_paths(job, s)
    join = ",".join
    for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist(), strict=True):
        out.append("PU" + points[a])
        out.extend(
            "PD" + join(points[i : min(i + PD_POINTS, b)]) for i in range(a + 1, b, PD_POINTS)
        )
    return out + tail


def emit(job: Job) -> bytes:
    """The job as HP-GL bytes (ASCII): `commands` each followed by its terminator, the points
    written in bulk."""
    s, head, tail = _frame(job)
    end = ";" + s.profile.line_ending
    dev, offsets = device_points(job, s)
    e = end.encode("ascii")
    body = point_commands(dev, offsets, PD_POINTS, [b"PU", e + b"PU", e + b"PD"])
    return framed(head, body, tail, end, "ascii")
