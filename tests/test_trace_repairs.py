"""What the tracer's curves cost the repair: a traced photograph is wide paper wherever its
pixels are, so its repair should only mend what the pixels hold (holes too close), not find
strips or necks that the smoothing made."""

from __future__ import annotations

import json

import pytest
from conftest import SCENES, run_cli


@pytest.mark.slow
def test_the_dahlia_is_repaired_without_strips_or_necks(tmp_path):
    """With the smoothing's bound at 0.25 px (45f5f7c) flower_positive's repair widened five
    "0.00 mm strips" and two necks next to them, on paper a millimetre wide: the strip rule
    took the tips of shallow corners for loops where, once the repaired design was on the
    precision grid, a crumb of it made a second contact (manufacture/measure.py CRUMB). Its
    repair should push holes apart and nothing else, as at 0.3 px."""
    result = run_cli("build", str(SCENES / "flower_positive.yaml"), "-o", str(tmp_path), "--no-cache")
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "flower_positive.json").read_text())["manufacturability"]
    assert report["violations"] == []
    widened = [r for r in report["repairs"] if r.startswith("widened")]
    assert widened == [], widened
    assert report["repairs"] and all(r.startswith("pushed two holes") for r in report["repairs"])


@pytest.mark.slow
def test_the_negative_dahlia_has_no_strips_of_nothing(tmp_path):
    """flower_negative's repair widened two "0.04 mm strips" on wide paper: corners' tips whose
    contact with the opened shape came out, on the precision grid, as the tip and a crumb of
    a few 1e-9 mm², counted as two places (a loop). Crumbs no longer count
    (manufacture/measure.py CRUMB); its real strips, 0.37-0.38 mm wide, are still widened."""
    result = run_cli("build", str(SCENES / "flower_negative.yaml"), "-o", str(tmp_path), "--no-cache")
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "flower_negative.json").read_text())["manufacturability"]
    strips = [r for r in report["repairs"] if r.startswith("widened") and " strip " in r]
    widths = sorted(float(r.split()[2]) for r in strips)
    assert widths and widths[0] >= 0.3, strips
