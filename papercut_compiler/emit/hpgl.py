"""HP-GL job file: `IN;SP1;[VS;FS;]PU x,y;PD x,y,...;...;PU0,0;SP0;`, holes before the outline.

Writes the plan's cuts in the plan's order (inner first, travel-minimised); units, axes and
line endings come from the device profile. One PD holds at most PD_POINTS points, so that a
sender can split the stream on command boundaries into blocks smaller than a device buffer.
"""

from __future__ import annotations

from . import Job
from .paths import device_paths, device_points, point_commands

PD_POINTS = 16


def _machine(job: Job):
    from ..devices.settings import Machine

    return job.machine if job.machine is not None else Machine()


def commands(job: Job) -> list[str]:
    """The HP-GL commands of the job, without terminators' line endings."""
    s = _machine(job).settings("hpgl")
    out = ["IN", "SP1"]
    if s.write_speed:
        out += [f"VS{s.speed:g}", f"FS{s.force:g}"]
    points, offsets = device_paths(job, s)
    join = ",".join
    for a, b in zip(offsets[:-1].tolist(), offsets[1:].tolist(), strict=True):
        out.append("PU" + points[a])
        out.extend(
            "PD" + join(points[i : min(i + PD_POINTS, b)]) for i in range(a + 1, b, PD_POINTS)
        )
    out += ["PU0,0", "SP0"]
    return out


def emit(job: Job) -> bytes:
    """The job as HP-GL bytes (ASCII): `commands` each followed by its terminator, the points
    written in bulk."""
    s = _machine(job).settings("hpgl")
    end = ";" + s.profile.line_ending
    head = ["IN", "SP1"] + ([f"VS{s.speed:g}", f"FS{s.force:g}"] if s.write_speed else [])
    dev, offsets = device_points(job, s)
    e = end.encode("ascii")
    body = point_commands(dev, offsets, PD_POINTS, [b"PU", e + b"PU", e + b"PD"])
    tail = ("PU0,0" + end + "SP0" + end).encode("ascii")
    return "".join(c + end for c in head).encode("ascii") + body + (e if body else b"") + tail
