"""The manufacturability stage through the node cache: a design with violations, warnings or
repairs is measured once, and a cached check gives back exactly the diagnostics (and report)
of a cold one, at the nodes' current positions after an edit moved them."""

from __future__ import annotations

from pathlib import Path

import pytest

from papercut_compiler.cache import NodeCache
from papercut_compiler.errors import DesignError
from papercut_compiler.manufacture import stage
from papercut_compiler.pipeline import check_design, check_scene

ROOT = Path(__file__).resolve().parent
THIN = (ROOT / "scenes" / "thin_neck.yaml").read_text(encoding="utf-8")


def _outcome(scene: Path, cache=None, warn=()):
    """What a check of `scene` says: its diagnostics and report, or the error's diagnostics."""
    loaded, graph = check_scene(scene)
    try:
        checked = check_design(loaded, graph, cache=cache, warn=warn)
    except DesignError as exc:
        return "error", exc.diagnostics, None
    return "ok", checked.diagnostics, checked.report


@pytest.fixture
def counted(monkeypatch):
    """How many times the stage measured a design."""
    calls = []
    real = stage.manufacturability

    def measuring(*args, **kw):
        calls.append(1)
        return real(*args, **kw)

    monkeypatch.setattr(stage, "manufacturability", measuring)
    return calls


@pytest.mark.parametrize(
    "warn, verdict", [((), "error"), (("bridge", "hole"), "ok")], ids=["errors", "warnings"]
)
def test_a_design_with_findings_is_measured_once(tmp_path, counted, warn, verdict):
    scene = tmp_path / "thin.yaml"
    scene.write_text(THIN, encoding="utf-8")
    cache = tmp_path / "cache"
    first = _outcome(scene, NodeCache(cache), warn)
    assert first[0] == verdict and len(counted) == 1
    assert any("bridge" in d.message for d in first[1])
    again = _outcome(scene, NodeCache(cache), warn)
    assert len(counted) == 1  # from the cache
    assert again == first
    # an edit that moves every node two lines down: the findings follow their nodes
    scene.write_text(THIN.replace("version: 1\n", "version: 1\n# a\n# b\n"), encoding="utf-8")
    moved = _outcome(scene, NodeCache(cache), warn)
    assert len(counted) == 1
    cold = _outcome(scene, None, warn)
    assert moved == cold
    lines = sorted(d.position.line for d in first[1] if d.severity != "note")
    assert sorted(d.position.line for d in moved[1] if d.severity != "note") == [
        n + 2 for n in lines
    ]


def test_a_renamed_node_keeps_its_findings(tmp_path, counted):
    scene = tmp_path / "thin.yaml"
    scene.write_text(THIN, encoding="utf-8")
    cache = tmp_path / "cache"
    _outcome(scene, NodeCache(cache))
    renamed = THIN.replace("  neck:", "  waist:").replace("b: neck}", "b: waist}")
    scene.write_text(renamed, encoding="utf-8")
    cached = _outcome(scene, NodeCache(cache))
    assert len(counted) == 1
    assert cached == _outcome(scene)
    assert any("made by node nodes.waist" in d.notes for d in cached[1])


def test_a_rename_that_changes_the_cold_attribution(tmp_path, counted):
    # `nk`, a group of the neck alone, spans what the neck spans: provenance.attribute picks
    # between them by data path, neck before nk; renamed zneck, the cold check names nk
    grouped = THIN.replace(
        "  joined: {kind: union, a: both, b: neck}",
        "  nk: {kind: group, of: [neck]}\n  joined: {kind: union, a: both, b: nk}",
    )
    scene = tmp_path / "thin.yaml"
    scene.write_text(grouped, encoding="utf-8")
    cache = tmp_path / "cache"
    first = _outcome(scene, NodeCache(cache))
    assert any("made by node nodes.neck" in d.notes for d in first[1])
    renamed = grouped.replace("  neck:", "  zneck:").replace("of: [neck]", "of: [zneck]")
    scene.write_text(renamed, encoding="utf-8")
    cached = _outcome(scene, NodeCache(cache))
    assert len(counted) == 1  # attributed again, not measured again
    assert cached == _outcome(scene)
    assert any("made by node nodes.nk" in d.notes for d in cached[1])


def test_a_repaired_design_gives_back_its_notes(tmp_path, counted):
    # repair on: the neck widened and the hole filled, said as notes
    text = THIN.replace(
        "sheet: {width: 100mm, height: 60mm, margin: 5mm}",
        "sheet: {width: 100mm, height: 60mm, margin: 5mm}\nmaterial: {repair: true}",
    )
    scene = tmp_path / "repaired.yaml"
    scene.write_text(text, encoding="utf-8")
    cache = tmp_path / "cache"
    first = _outcome(scene, NodeCache(cache))
    assert first[0] == "ok" and any(d.severity == "note" for d in first[1])
    assert _outcome(scene, NodeCache(cache)) == first == _outcome(scene)
    assert len(counted) == 2  # the cached check measured nothing
