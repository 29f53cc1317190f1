"""GPGL job files read back by a small GPGL reader of our own (Silhouette/Graphtec dialect)."""

from __future__ import annotations

import numpy as np
import pytest
from shapely.geometry import Point, box

from papercut_compiler.devices.knife import knife_passes
from papercut_compiler.devices.settings import Machine
from papercut_compiler.emit import Job
from papercut_compiler.emit.gpgl import emit
from papercut_compiler.plan import plan_cuts
from papercut_compiler.regions import as_region

ETX = b"\x03"


def read_gpgl(data: bytes, units_per_mm: float, sheet_height: float) -> dict:
    """Parse ETX-terminated GPGL: set-up fields, and M/D strokes back in sheet mm (y up)."""
    assert data.endswith(ETX), "every GPGL command ends with ETX"
    state = {"init": False, "strokes": [], "setup": {}, "after_last_cut": []}
    pen = None
    for raw in data.split(ETX)[:-1]:
        cmd = raw.decode("ascii")
        if cmd == "\x1b\x04":
            state["init"] = True
            continue
        op, args = cmd[0], cmd[1:]
        if op in "MD":
            feed, across = (int(v) for v in args.split(","))
            xy = (across / units_per_mm, sheet_height - feed / units_per_mm)
            if op == "M":
                pen = [xy]
                state["strokes"].append(pen)
            else:
                assert pen is not None, "D before any M"
                pen.append(xy)
            state["after_last_cut"] = []
        elif op in "\\Z" or cmd[:2] in ("FX", "FC", "FN", "FE", "TB") or op in "!JL":
            key = cmd[:2] if cmd[:2] in ("FX", "FC", "FN", "FE", "TB") else op
            state["setup"].setdefault(key, args if key == op else cmd[2:])
            state["after_last_cut"].append(cmd)
        else:
            raise AssertionError(f"unknown GPGL command {cmd!r}")
    state["strokes"] = [st for st in state["strokes"] if len(st) > 1]  # a bare M is a move
    return state


def region():
    paper = box(10, 10, 110, 70).difference(Point(40, 40).buffer(10, quad_segs=4))
    return as_region(paper.difference(box(70, 30, 90, 50)))


@pytest.mark.parametrize(
    "machine",
    [
        Machine(profile="silhouette-gpgl"),
        Machine(profile="silhouette-gpgl", passes=2, reverse_passes=True, speed=3, force=20),
    ],
)
def test_gpgl_reads_back_as_the_plan(machine):
    sheet = (120.0, 80.0)
    r = region()
    plan = plan_cuts(r, sheet, machine)
    data = emit(Job("t", r, plan, sheet, machine))
    got = read_gpgl(data, 20, sheet[1])
    s = machine.settings("gpgl")
    want = [p for cut in plan.cuts for p in knife_passes(cut, s)]
    assert got["init"]
    assert len(got["strokes"]) == len(want)
    for g, w in zip(got["strokes"], want, strict=True):
        assert np.allclose(np.array(g), w, atol=0.5 / 20 + 1e-9)
    setup = got["setup"]
    assert setup["FX"] == f"{s.force:g},1" and setup["!"] == f"{s.speed:g},1"
    assert setup["FC"] == "18,1"  # firmware blade offset 0.9 mm at 20 units/mm
    assert setup["Z"] == "1600,2400"  # cut area: bottom (feed), right (across)
    # The trailer ends the job with a move home, so the last cut is executed.
    assert "M0,0" in data.decode().split("\x03")[-8:]


def test_no_software_corner_loops_when_the_firmware_does_them():
    machine = Machine(profile="silhouette-gpgl", overcut=0)
    sheet = (120.0, 80.0)
    r = region()
    plan = plan_cuts(r, sheet, machine)
    got = read_gpgl(emit(Job("t", r, plan, sheet, machine)), 20, sheet[1])
    for stroke, cut in zip(got["strokes"], plan.cuts, strict=True):
        assert len(stroke) == len(cut.points) + 1
        assert np.allclose(stroke[0], cut.points[0], atol=0.03)


def test_gpgl_rejects_a_design_beyond_the_mat():
    from papercut_compiler.plan import CutAreaError

    big = as_region(box(10, 10, 320, 100))
    with pytest.raises(CutAreaError, match=r"width 330 mm exceeds it by 25.2 mm"):
        plan_cuts(big, (330, 200), Machine(profile="silhouette-gpgl"))


@pytest.mark.parametrize(
    "machine",
    [
        Machine(profile="silhouette-gpgl"),
        Machine(profile="silhouette-gpgl", passes=2, reverse_passes=True, speed=3, force=20),
    ],
)
def test_the_bulk_writer_writes_the_command_list(machine):
    """emit writes the points in bulk (emit/numtext.py); commands() formats them one by one."""
    from papercut_compiler.emit.gpgl import commands

    r = region()
    sheet = (120.0, 80.0)
    j = Job("t", r, plan_cuts(r, sheet, machine), sheet, machine)
    assert emit(j) == b"".join(c.encode("latin-1") + ETX for c in commands(j))


def test_a_job_without_cuts_is_its_set_up_and_trailer():
    from papercut_compiler.cutplan import CutPlan
    from papercut_compiler.emit.gpgl import commands

    m = Machine(profile="silhouette-gpgl")
    j = Job("none", region(), CutPlan((120.0, 80.0), ()), (120.0, 80.0), m)
    assert emit(j) == b"".join(c.encode("latin-1") + ETX for c in commands(j))
    assert b"\x03D" not in emit(j)  # nothing cut
