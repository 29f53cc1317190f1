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
    took the tips of shallow corners for loops once the repaired design was on the precision
    grid. At 0.3 px its repair pushes holes apart and nothing else, as before."""
    result = run_cli("build", str(SCENES / "flower_positive.yaml"), "-o", str(tmp_path), "--no-cache")
    assert result.returncode == 0, result.stderr
    report = json.loads((tmp_path / "flower_positive.json").read_text())["manufacturability"]
    assert report["violations"] == []
    widened = [r for r in report["repairs"] if r.startswith("widened")]
    assert widened == [], widened
    assert report["repairs"] and all(r.startswith("pushed two holes") for r in report["repairs"])
