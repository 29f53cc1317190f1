"""The example scenes of Figures 8, 9 and 15: they compile to one piece, the same bytes twice."""

from __future__ import annotations

from pathlib import Path

import pytest

from papercut_compiler import registry

SCENES = Path(__file__).resolve().parent.parent / "scenes"
MINE = ("papercut_compiler.leaves.motif", "papercut_compiler.leaves.text")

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
