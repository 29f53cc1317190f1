"""The example scenes of Figures 8, 9 and 15: they compile to one piece, the same bytes twice."""

from __future__ import annotations

from pathlib import Path

import pytest

from papercut_compiler import registry

SCENES = Path(__file__).resolve().parent.parent / "scenes"
MINE = ("papercut_compiler.motifs.node", "papercut_compiler.text.node")

pytestmark = pytest.mark.skipif(
    not set(MINE) <= set(registry.NODE_MODULES),
    reason="the motifs and text kinds are not yet listed in registry.NODE_MODULES",
)


@pytest.mark.parametrize("name", ["fig8_motifs", "fig9_letters", "fig15_fu"])
def test_example_scene_compiles_to_one_piece_reproducibly(name):
    from papercut_compiler.pipeline import compile_scene

    path = SCENES / f"{name}.yaml"
    assert path.read_text().startswith(
        "# yaml-language-server: $schema=../schemas/scene.schema.json"
    )
    first = compile_scene(path, formats=["svg"])
    second = compile_scene(path, formats=["svg"])
    assert first.region.pieces == 1 and len(first.region.polygon.interiors) > 20
    assert first.files == second.files


@pytest.mark.parametrize("name", ["fig8_motifs", "fig9_letters", "fig15_fu"])
def test_example_scene_can_be_cut(name):
    from papercut_compiler.context import Sheet
    from papercut_compiler.manufacture.rules import check_manufacturable
    from papercut_compiler.pipeline import compile_scene

    build = compile_scene(SCENES / f"{name}.yaml", formats=["svg"])
    s = build.loaded.scene
    sheet = Sheet(s.sheet.width, s.sheet.height, s.sheet.margin)
    assert check_manufacturable(build.region, s.material, sheet) == []
