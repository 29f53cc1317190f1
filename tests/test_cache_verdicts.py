"""A cached build gives the answer a cold one gives: the cases issue 10 found, one test each."""

from __future__ import annotations

import json
import shutil
import textwrap
from pathlib import Path

import pytest
from conftest import SCENES

from papercut_compiler.batch import BuildOptions, build_scenes
from papercut_compiler.cache import NodeCache
from papercut_compiler.context import Limits
from papercut_compiler.errors import PapercutError
from papercut_compiler.pipeline import compile_scene

LEAF = '<svg xmlns="http://www.w3.org/2000/svg"><ellipse cx="5" cy="5" rx="2" ry="5"/></svg>'

MOTIF_SCENE = textwrap.dedent("""\
    version: 1
    name: leaves
    sheet: {width: 200mm, height: 100mm, margin: 5mm}
    nodes:
      panel: {kind: rectangle, center: [100, 50], size: [180, 80]}
      leaves: {kind: motifs, stroke: "M 20 50 L 180 50", motif_file: motifs/leaf.svg, size: 10, count: 5}
    design: {kind: intersect, a: panel, b: leaves}
    """)


def _motif_scene(folder: Path) -> Path:
    (folder / "motifs").mkdir(parents=True)
    (folder / "motifs" / "leaf.svg").write_text(LEAF)
    scene = folder / "leaves.yaml"
    scene.write_text(MOTIF_SCENE)
    return scene


def test_a_hit_from_another_folder_records_what_a_cold_build_records(tmp_path):
    # CI runners sharing a cache: the same scene in two folders. The hit recorded the file as
    # `leaf.svg` (its name, the path being outside the new folder) and --check said it changed
    cache = tmp_path / "cache"
    first = _motif_scene(tmp_path / "a")
    second = _motif_scene(tmp_path / "b")
    compile_scene(first, cache=NodeCache(cache))
    warm = NodeCache(cache)
    hit = compile_scene(second, cache=warm)
    assert warm.hits and not warm.computed
    cold = compile_scene(second)
    assert hit.inputs == cold.inputs and "motifs/leaf.svg" in hit.inputs
    assert hit.files == cold.files

    options = BuildOptions(out=tmp_path / "out", cache_dir=cache)
    [built] = build_scenes([(second, Path())], options)
    assert built.status == "built", built.diagnostics
    [checked] = build_scenes([(second, Path())], BuildOptions(out=tmp_path / "out", check=True))
    assert checked.status == "up to date", checked.reason


def test_a_hit_checks_the_files_of_the_folder_being_built(tmp_path):
    cache = tmp_path / "cache"
    compile_scene(_motif_scene(tmp_path / "a"), cache=NodeCache(cache))
    second = _motif_scene(tmp_path / "b")
    (tmp_path / "b" / "motifs" / "leaf.svg").write_text(LEAF.replace('ry="5"', 'ry="4"'))
    warm = NodeCache(cache)
    edited = compile_scene(second, cache=warm)
    assert ("nodes", "leaves") in warm.computed  # b's own leaf.svg, not a's
    assert edited.files == compile_scene(second).files


def _xor_with_a_rotated_disc(folder: Path) -> Path:
    text = (SCENES / "xor.yaml").read_text()
    old = "  disc: {kind: circle, center: [50, 65], radius: 38}\n"
    assert old in text
    new = (
        "  round: {kind: circle, center: [50, 65], radius: 38}\n"
        "  disc: {kind: rotate, of: round, angle: 90, about: [50, 65]}\n"
    )
    scene = folder / "xor_rotated.yaml"
    scene.write_text(text.replace(old, new))
    return scene


def test_a_loaded_value_keeps_the_grid_it_was_made_on(tmp_path):
    # xor.yaml fills the cache with the disc and the star; the variant's xor then met operands
    # loaded without their precision model, and its curves moved in the fourth decimal
    cache = tmp_path / "cache"
    compile_scene(SCENES / "xor.yaml", cache=NodeCache(cache))
    variant = _xor_with_a_rotated_disc(tmp_path)
    warm = NodeCache(cache)
    cached = compile_scene(variant, cache=warm)
    assert warm.hits >= 2  # the circle and the star were loaded
    assert cached.files == compile_scene(variant).files


def test_a_recomputed_stage_still_repairs_a_cached_design(tmp_path):
    # portrait with a warm cache and the manufacturability stage recomputed (--warn web) skipped
    # both of its repairs and exited 0 with another paper area
    cache = tmp_path / "cache"
    compile_scene(SCENES / "portrait.yaml", cache=NodeCache(cache))
    warm = NodeCache(cache)
    cached = compile_scene(SCENES / "portrait.yaml", cache=warm, warn=("web",))
    assert warm.hits
    cold = compile_scene(SCENES / "portrait.yaml", warn=("web",))
    assert cached.files == cold.files
    assert b'"repairs": []' not in cold.files["portrait.json"]


SAWTOOTH = textwrap.dedent("""\
    version: 1
    name: saw
    sheet: {width: 200mm, height: 140mm, margin: 5mm}
    nodes:
      panel: {kind: rectangle, center: [100, 70], size: [180, 120]}
      teeth:
        kind: motifs
        motif: sawtooth
        size: 10mm
        spacing: 6mm
        min_width: 0.8mm
        stroke: "M 25 80 C 60 110 90 50 120 80 S 160 100 175 85 M 30 35 A 70 40 0 0 0 170 35"
    design: {kind: intersect, a: panel, b: teeth}
    """)


def _verdict(scene: Path, cache: NodeCache | None, **kw) -> tuple:
    """(exit code, what it said or made) of one build, as the command line would see it."""
    try:
        build = compile_scene(scene, cache=cache, **kw)
    except PapercutError as exc:
        return exc.exit_code, [d.format() for d in exc.diagnostics]
    except Exception as exc:  # noqa: BLE001 - an internal error is a verdict too (exit 3)
        return 3, type(exc).__name__
    return 0, build.files


def test_a_cached_build_gives_the_verdict_of_a_cold_one(tmp_path):
    # exited 3 cold and 1 warm: the warm build checked a design loaded without its grid
    scene = tmp_path / "saw.yaml"
    scene.write_text(SAWTOOTH)
    cold = _verdict(scene, None)
    cache = tmp_path / "cache"
    assert _verdict(scene, NodeCache(cache)) == cold
    assert _verdict(scene, NodeCache(cache)) == cold


def test_a_value_made_under_larger_limits_is_not_a_hit_under_smaller_ones(tmp_path):
    scene = tmp_path / "saw.yaml"
    scene.write_text(SAWTOOTH)
    small = Limits(max_vertices=500)
    cold = _verdict(scene, None, limits=small)
    assert cold[0] == 2 and "over the limit of 500" in cold[1][0]
    cache = tmp_path / "cache"
    _verdict(scene, NodeCache(cache))
    assert _verdict(scene, NodeCache(cache), limits=small) == cold


def _value(geometry_kind: str):
    import shapely

    from papercut_compiler.regions import as_pattern, as_region

    if geometry_kind == "region":
        return as_region(shapely.Point(10, 10).buffer(5).difference(shapely.box(8, 8, 9, 9)))
    if geometry_kind == "mixed":  # parts on the grid and parts without one, in one value
        from papercut_compiler.regions import GRID, Pattern

        on = shapely.set_precision(shapely.Point(10, 10).buffer(3), GRID, mode="pointwise")
        return Pattern(shapely.MultiPolygon([shapely.Point(30, 10).buffer(3), on, shapely.box(0, 0, 1, 1)]))
    return as_pattern(shapely.MultiPoint([(10, 10), (30, 10)]).buffer(3))


@pytest.mark.parametrize("geometry_kind", ["region", "pattern", "mixed"])
def test_an_entry_gives_back_the_geometry_and_its_precision(tmp_path, geometry_kind):
    import shapely

    from papercut_compiler.cache import _precisions
    from papercut_compiler.regions import GRID

    value = _value(geometry_kind)
    cache = NodeCache(tmp_path)
    cache.put("ab" * 32, value, [])
    loaded, reads, _ = cache.get("ab" * 32, tmp_path)
    assert reads == [] and type(loaded) is type(value)
    assert shapely.to_wkb(loaded.geometry) == shapely.to_wkb(value.geometry)
    assert _precisions(loaded.geometry) == _precisions(value.geometry)
    assert max(_precisions(value.geometry)["parts"]) > 0  # the case that mattered
    if geometry_kind == "mixed":
        assert _precisions(loaded.geometry)["parts"] == [0.0, GRID, 0.0]
    edges = (value.geometry.boundary.buffer(0.7, quad_segs=3), loaded.geometry.boundary.buffer(0.7, quad_segs=3))
    assert shapely.to_wkb(edges[0]) == shapely.to_wkb(edges[1])


def test_scenes_copied_elsewhere_share_the_cache(tmp_path):
    # the same scene under another name in another folder: every node is a hit
    cache = tmp_path / "cache"
    compile_scene(SCENES / "operators.yaml", cache=NodeCache(cache))
    copy = tmp_path / "elsewhere" / "ops.yaml"
    copy.parent.mkdir()
    shutil.copy(SCENES / "operators.yaml", copy)
    warm = NodeCache(cache)
    again = compile_scene(copy, cache=warm)
    assert not warm.computed
    assert again.files == compile_scene(copy).files


def test_entries_of_an_older_format_are_pruned(tmp_path):
    old = tmp_path / "v1" / "ab"
    old.mkdir(parents=True)
    (old / ("ab" * 32 + ".wkb")).write_bytes(b"x" * 100)
    assert NodeCache(tmp_path).prune() == 100
    assert not list((tmp_path / "v1").rglob("*.wkb"))


@pytest.mark.parametrize("name", ["operators.yaml", "fig7_tilings.yaml", "fig9_letters.yaml"])
def test_every_node_of_an_example_is_stored_and_given_back(tmp_path, name):
    # `put` skips a value whose round trip is not exact; none of these may be skipped
    import shapely

    from papercut_compiler.pipeline import check_scene, evaluate_scene

    loaded, graph = check_scene(SCENES / name)
    _, cold, _ = evaluate_scene(loaded, graph, cache=NodeCache(tmp_path), everything=True)
    warm = NodeCache(tmp_path)
    _, loaded_values, _ = evaluate_scene(loaded, graph, cache=warm, everything=True)
    assert warm.computed == [] and warm.hits == len(graph.order)
    for loc in graph.order:
        assert shapely.to_wkb(loaded_values[loc].geometry) == shapely.to_wkb(cold[loc].geometry), loc


@pytest.mark.parametrize("name", ["fig7_tilings.yaml", "xor.yaml"])
def test_a_build_that_finds_only_the_leaves_equals_a_cold_one(tmp_path, name):
    # two builds of the examples at once: one finds the leaves the other has stored and
    # computes the rest (fig7_tilings cut 6083.397 mm instead of 6083.398)
    from papercut_compiler.keys import node_keys
    from papercut_compiler.pipeline import check_scene

    scene = SCENES / name
    compile_scene(scene, cache=NodeCache(tmp_path))
    loaded, graph = check_scene(scene)
    keys = node_keys(graph, loaded.scene)
    leaves = {keys[loc] for loc in graph.order if not graph.operands[loc]}
    forgotten = [p for p in tmp_path.rglob("*.wkb") if p.stem not in leaves]
    for entry in forgotten:
        entry.unlink()
    partial = NodeCache(tmp_path)
    again = compile_scene(scene, cache=partial)
    assert partial.hits and len(partial.computed) == len(forgotten) - 1  # and the check
    assert again.files == compile_scene(scene).files


def test_a_bridge_over_a_loose_operand_keeps_its_operands_notes_when_cached(tmp_path):
    """scenes/bridges.yaml: the stencil text's bridges are notes of the text node, reached
    through an operand the bridge takes loosely (it falls apart). The loosened operand dropped
    its operands' notes, so a warm build's report listed 1 bridge where the cold one listed 12."""
    from papercut_compiler.cache import NodeCache
    from papercut_compiler.pipeline import compile_scene

    scene = SCENES / "bridges.yaml"
    cold = compile_scene(scene, formats=["svg"])
    cache = NodeCache(tmp_path / "cache")
    first = compile_scene(scene, formats=["svg"], cache=cache)
    warm = compile_scene(scene, formats=["svg"], cache=NodeCache(tmp_path / "cache"))
    assert len(json.loads(cold.files["bridges.json"])["bridges"]) == 12
    assert first.files == cold.files
    assert warm.files == cold.files
