"""DXF job files read back strictly by ezdxf: closed polylines, in cut order, on layer CUT."""

from __future__ import annotations

import io

import ezdxf
import numpy as np
from shapely.geometry import Point, box

from papercut_compiler.devices.settings import Machine
from papercut_compiler.emit import Job
from papercut_compiler.emit.dxf import emit
from papercut_compiler.plan import plan_cuts
from papercut_compiler.regions import as_region


def job():
    r = as_region(
        box(10, 10, 110, 70).difference(Point(40, 40).buffer(10)).difference(box(70, 30, 90, 50))
    )
    m = Machine(profile="laser-dxf")
    return Job("t", r, plan_cuts(r, (120, 80), m), (120, 80), m)


def test_ezdxf_reads_it_strictly_with_the_plans_geometry(tmp_path):
    j = job()
    path = tmp_path / "t.dxf"
    path.write_bytes(emit(j))
    doc = ezdxf.readfile(path)  # raises DXFStructureError on a malformed file
    auditor = doc.audit()
    assert not auditor.has_errors and not auditor.has_fixes
    assert doc.units == ezdxf.units.MM
    entities = list(doc.modelspace())
    assert [e.dxftype() for e in entities] == ["LWPOLYLINE"] * len(j.plan.cuts)
    for e, cut in zip(entities, j.plan.cuts, strict=True):
        assert e.closed and e.dxf.layer == "CUT"
        assert np.allclose(np.array(list(e.get_points("xy"))), cut.points, atol=1e-6)
    assert doc.layers.get("CUT").rgb == (255, 0, 0)


def test_dxf_is_byte_identical_between_runs():
    assert emit(job()) == emit(job())


def test_dxf_parses_from_a_stream_too():
    doc = ezdxf.read(io.StringIO(emit(job()).decode()))
    assert len(doc.modelspace()) == 3


def test_dxf_bytes_do_not_follow_the_hash_seed():
    """ezdxf adds the CLASS entries of the types in use in a set's order: the emitter fixes
    the order, so processes with different hash seeds (seeds 1 and 4 gave different CLASSES
    orders) write the same file."""
    import hashlib
    import os
    import subprocess
    import sys

    code = "import hashlib, test_dxf; print(hashlib.sha256(test_dxf.emit(test_dxf.job())).hexdigest())"
    here = os.path.dirname(os.path.abspath(__file__))
    seen = set()
    for seed in ("1", "4", "7"):
        env = {**os.environ, "PYTHONHASHSEED": seed, "PYTHONPATH": os.pathsep.join([here, os.environ.get("PYTHONPATH", "")])}
        out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
        seen.add(out.stdout.strip())
    assert len(seen) == 1 and hashlib.sha256(emit(job())).hexdigest() in seen
