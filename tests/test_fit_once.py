"""The cuts of one plan are fitted to curves once per tolerance, however many Jobs write them:
a shadow box writes each layer as its own PDF and SVG and as a page of the combined PDF."""

from __future__ import annotations

import shapely

from papercut_compiler import curves
from papercut_compiler.devices.settings import Machine
from papercut_compiler.emit import Job, pdf
from papercut_compiler.plan import plan_cuts
from papercut_compiler.regions import as_region


def _plan():
    region = as_region(shapely.box(10, 10, 90, 70).difference(shapely.Point(50, 40).buffer(15)))
    return region, plan_cuts(region, (100.0, 80.0), Machine())


def test_jobs_of_one_plan_share_its_fit_and_write_the_same_bytes(monkeypatch):
    region, plan = _plan()
    calls = []
    real = curves.fit_paths
    monkeypatch.setattr(curves, "fit_paths", lambda *a: calls.append(a[2]) or real(*a))
    a = Job("a", region, plan, (100.0, 80.0), Machine(), curve_tolerance=0.04)
    b = Job("a", region, plan, (100.0, 80.0), Machine(), curve_tolerance=0.04)
    assert pdf.emit(a) == pdf.emit(b)
    assert a.fitted is b.fitted and calls == [0.04]
    c = Job("a", region, plan, (100.0, 80.0), Machine(), curve_tolerance=0.08)
    assert c.fitted is not a.fitted and calls == [0.04, 0.08]
    # another plan of the same region is fitted afresh, to the same curves
    _, again = _plan()
    d = Job("a", region, again, (100.0, 80.0), Machine(), curve_tolerance=0.04)
    assert pdf.emit(d) == pdf.emit(a) and len(calls) == 3
