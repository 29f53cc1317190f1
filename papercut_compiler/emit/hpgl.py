"""HP-GL job file: `IN;SP1;[VS;FS;]PU x,y;PD x,y,...;...;PU0,0;SP0;`, holes before the outline.

Writes the plan's cuts in the plan's order (inner first, travel-minimised); units, axes and
line endings come from the device profile. One PD holds at most PD_POINTS points, so that a
sender can split the stream on command boundaries into blocks smaller than a device buffer.
"""

from __future__ import annotations

from . import Job

PD_POINTS = 16


def _machine(job: Job):
    from ..devices.settings import Machine

    return job.machine if job.machine is not None else Machine()


def commands(job: Job) -> list[str]:
    """The HP-GL commands of the job, without terminators' line endings."""
    from ..devices.knife import knife_passes, to_device

    s = _machine(job).settings("hpgl")
    out = ["IN", "SP1"]
    if s.write_speed:
        out += [f"VS{s.speed:g}", f"FS{s.force:g}"]
    for cut in job.plan.cuts:
        for path in knife_passes(cut, s):
            dev = to_device(path, s, job.sheet)
            out.append(f"PU{dev[0, 0]},{dev[0, 1]}")
            for i in range(1, len(dev), PD_POINTS):
                chunk = dev[i : i + PD_POINTS]
                out.append("PD" + ",".join(f"{x},{y}" for x, y in chunk))
    out += ["PU0,0", "SP0"]
    return out


def emit(job: Job) -> bytes:
    """The job as HP-GL bytes (ASCII)."""
    s = _machine(job).settings("hpgl")
    end = ";" + s.profile.line_ending
    return "".join(c + end for c in commands(job)).encode("ascii")
