"""The Figure 7 and rosette scenes compile to one piece of paper, with the same bytes twice."""

from __future__ import annotations

from pathlib import Path

import pytest

from papercut_compiler.pipeline import compile_scene
from papercut_compiler.regions import Region

SCENES = Path(__file__).resolve().parent.parent / "scenes"


@pytest.mark.parametrize("name", ["fig7_tilings.yaml", "rosette.yaml"])
def test_scene_is_one_piece_and_reproducible(name, monkeypatch):
    monkeypatch.setenv("SOURCE_DATE_EPOCH", "0")
    first = compile_scene(SCENES / name, formats=["svg", "hpgl", "pdf"])
    assert isinstance(first.region, Region)
    assert len(first.region.polygon.interiors) > 100
    second = compile_scene(SCENES / name, formats=["svg", "hpgl", "pdf"])
    assert first.files == second.files


def test_modeline_points_at_the_schema():
    for name in ("fig7_tilings.yaml", "rosette.yaml"):
        first = (SCENES / name).read_text().splitlines()[0]
        assert first == "# yaml-language-server: $schema=../schemas/scene.schema.json"
