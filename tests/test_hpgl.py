"""HPGL job files: the exact subset, and read back by hp2xx into the plan's geometry."""

from __future__ import annotations

import re
import shutil
import subprocess

import numpy as np
import pytest
from shapely.geometry import Point, box

from papercut_compiler.devices.knife import knife_passes, to_device
from papercut_compiler.devices.settings import Machine
from papercut_compiler.emit import Job
from papercut_compiler.emit.hpgl import emit
from papercut_compiler.plan import plan_cuts
from papercut_compiler.regions import as_region


def design():
    paper = box(5, 5, 95, 65)
    for i in range(3):
        paper = paper.difference(Point(20 + 25 * i, 35).buffer(6, quad_segs=6))
    return as_region(paper.difference(box(40, 50, 60, 58)))


def job(machine: Machine, sheet=(100.0, 70.0)) -> Job:
    region = design()
    return Job("t", region, plan_cuts(region, sheet, machine), sheet, machine)


def test_exact_bytes_for_one_square():
    region = as_region(box(1, 2, 3, 4))
    m = Machine(overcut=0, blade_offset=0)
    data = emit(Job("sq", region, plan_cuts(region, (10, 10), m), (10, 10), m))
    # Entered at the corner nearest home, counterclockwise (the paper on the blade's left).
    assert data == b"IN;SP1;PU40,80;PD120,80,120,160,40,160,40,80;PU0,0;SP0;"


def test_speed_force_and_line_endings_from_profile():
    data = emit(job(Machine(profile="roland-camm1", speed=20, force=100))).decode()
    assert data.startswith("IN;\r\nSP1;\r\nVS20;\r\nFS100;\r\nPU")
    assert data.endswith("PU0,0;\r\nSP0;\r\n")


def test_coordinates_non_negative_and_in_the_cut_area():
    data = emit(job(Machine(blade_offset=0.5))).decode()
    nums = [int(v) for v in re.findall(r"-?\d+", data.replace("SP1", "").replace("SP0", ""))]
    assert min(nums) >= 0
    assert max(nums) <= 100 * 40


def _polylines_from_plan(j: Job) -> list[np.ndarray]:
    s = j.machine.settings("hpgl")
    return [to_device(p, s, j.sheet) for cut in j.plan.cuts for p in knife_passes(cut, s)]


def _dedupe(points: np.ndarray) -> np.ndarray:
    return points[np.r_[True, np.any(np.diff(points, axis=0) != 0, axis=1)]]


def _hp2xx_points(tmp_path, data: bytes) -> tuple[np.ndarray, int, str]:
    """hp2xx's flattened absolute PU/PD: the visited points in order, the pen-down count."""
    src = tmp_path / "job.plt"
    out = tmp_path / "flat.hpgl"
    src.write_bytes(data)
    proc = subprocess.run(
        ["hp2xx", "-t", "-m", "hpgl", "-f", str(out), str(src)],
        capture_output=True,
        text=True,
        timeout=60,
    )
    assert proc.returncode == 0, proc.stderr
    pts, downs = [], 0
    for cmd in out.read_text().split(";"):
        m = re.fullmatch(r"(PU|PD)(-?[\d.]+),(-?[\d.]+)", cmd.strip())
        if m:
            pts.append((float(m.group(2)), float(m.group(3))))
            downs += m.group(1) == "PD"
    return (_dedupe(np.array(pts)) if pts else np.zeros((0, 2))), downs, proc.stderr


@pytest.mark.skipif(shutil.which("hp2xx") is None, reason="hp2xx is not installed")
@pytest.mark.parametrize(
    "machine",
    [
        Machine(overcut=0, blade_offset=0),
        Machine(passes=2, reverse_passes=True),
        Machine(profile="roland-camm1", roller_weight=3, blade_offset=0.3),
    ],
)
def test_hp2xx_reads_back_the_plan(tmp_path, machine):
    j = job(machine)
    got, _, stderr = _hp2xx_points(tmp_path, emit(j))
    # FS (blade force) is a cutter command a plotter tool does not know; nothing else may be.
    ignored = set(re.findall(r"(\w\w): ignored", stderr))
    assert ignored <= {"FS"}, stderr
    want = _dedupe(np.vstack(_polylines_from_plan(j)))
    # hp2xx -t translates the drawing so its lower left corner is at 0, 0.
    assert got.shape == want.shape
    assert np.allclose(got + want.min(axis=0), want, atol=0.5)


@pytest.mark.skipif(shutil.which("hp2xx") is None, reason="hp2xx is not installed")
def test_holes_before_the_outline_in_hp2xx_output(tmp_path):
    j = job(Machine(overcut=0, blade_offset=0))
    got, _, _ = _hp2xx_points(tmp_path, emit(j))
    outline = to_device(j.plan.cuts[-1].points, j.machine.settings(), j.sheet)
    shift = outline.min(axis=0)  # the outline spans the whole drawing
    tail = got[-len(outline) - 1 :] + shift
    assert np.array_equal(tail[:-1], outline) and np.array_equal(tail[-1], outline[0])
    assert j.plan.cuts[-1].role == "outline"


@pytest.mark.skipif(shutil.which("hp2xx") is None, reason="hp2xx is not installed")
def test_hp2xx_complains_about_garbage(tmp_path):
    # The check above is meaningful: hp2xx exits 0 on garbage but says so on stderr.
    _, _, stderr = _hp2xx_points(tmp_path, b"IN;XQ12;PU0,0;")
    assert not re.search(r"HPGL command\(s\) ignored: 0\b", stderr)


@pytest.mark.parametrize(
    "machine",
    [
        Machine(),
        Machine(overcut=0, blade_offset=0),
        Machine(passes=3, reverse_passes=True),
        Machine(profile="roland-camm1", speed=20, force=100, blade_offset=0.3),
    ],
)
def test_the_bulk_writer_writes_the_command_list(machine):
    """emit writes the points in bulk (emit/numtext.py); commands() formats them one by one."""
    from papercut_compiler.emit.hpgl import commands

    j = job(machine)
    end = ";" + machine.settings("hpgl").profile.line_ending
    data = emit(j)
    assert data == "".join(c + end for c in commands(j)).encode("ascii")
    assert data.count(b"PU") == len(j.plan.cuts) * machine.passes + 1


def test_a_job_without_cuts():
    from papercut_compiler.cutplan import CutPlan

    m = Machine()
    empty = Job("none", as_region(box(1, 2, 3, 4)), CutPlan((10, 10), ()), (10, 10), m)
    assert emit(empty) == b"IN;SP1;PU0,0;SP0;"
