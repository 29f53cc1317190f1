"""Layered scenes (shadow boxes): each layer checked as a design is and cut on its own sheet,
its messages naming it; the same registration holes in every layer; spacer frames; the stack's
warnings; per-layer files that the usual tools open; a cached build equal to a cold one."""

from __future__ import annotations

import json
import math
import re
import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, need_tool, run_cli
from helpers import STACK_HEAD, STACK_LAYERS, STACK_NODES, stack_scene, write_scene
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.errors import DesignError, SceneError


def _checked(path: Path):
    from papercut_compiler.layers.build import check_layers
    from papercut_compiler.pipeline import check_scene

    loaded, graph = check_scene(path)
    return check_layers(loaded, graph)


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    from papercut_compiler.pipeline import compile_scene

    tmp = tmp_path_factory.mktemp("stack")
    path = stack_scene(tmp)
    return path, compile_scene(path)


# ---- the layers and their files ---------------------------------------------------------------


def test_every_layer_is_one_piece_on_the_sheet(built):
    from shapely.geometry import Polygon, box

    from papercut_compiler.regions import as_region

    path, _ = built
    result = _checked(path)
    assert len(result.regions) == 4
    usable = box(5, 5, 115, 95)
    for region in result.regions:
        assert isinstance(region.polygon, Polygon) and region.polygon.is_valid
        as_region(region.polygon)  # one piece, or it raises
        assert usable.buffer(1e-6).covers(region.polygon)


def test_files_per_layer_and_spacer_and_one_combined_pdf(built):
    path, build = built
    names = set(build.files)
    for k in range(1, 5):
        assert {f"stack.layer{k}.pdf", f"stack.layer{k}.plt", f"stack.layer{k}.svg"} <= names
    # the gaps are 3, 3 and 5 mm: one spacer file per card thickness, with its count
    assert {n for n in names if ".spacer" in n} == {f"stack.spacer{k}.{e}" for k in (1, 2) for e in ("pdf", "plt", "svg")}
    report = json.loads(build.files["stack.json"])
    assert [(s["thickness_mm"], s["count"], s["between_layers"]) for s in report["spacers"]] == [
        (3.0, 2, [[1, 2], [2, 3]]),
        (5.0, 1, [[3, 4]]),
    ]
    assert build.files["stack.spacer1.plt"] == build.files["stack.spacer2.plt"]  # one shape
    assert "stack.pdf" in names and "stack.json" in names
    assert "stack.plt" not in names  # the cut files are the layers'


def test_the_report_lists_the_layers_and_every_output(built):
    _, build = built
    report = json.loads(build.files["stack.json"])
    layers = report["layers"]
    assert [e["layer"] for e in layers] == [1, 2, 3, 4]
    assert [e["name"] for e in layers] == ["front", "hills", "moon", "back"]
    assert layers[0]["color"] == "#1b1b1b"
    # z: each gap is 3 mm but the one behind 'moon' (5 mm); the card is 0.3 mm
    assert [e["z_mm"] for e in layers] == pytest.approx([0, 3.3, 6.6, 11.9])
    assert set(report["outputs"]) == set(build.files) - {"stack.json"}
    for e in layers:
        assert e["outputs"] and all(report["outputs"].get(n) for n in e["outputs"])
    assert len(report["stack"]["registration"]["centers_mm"]) == 4


def test_the_pdfs_pass_qpdf_and_the_combined_one_has_a_page_per_sheet(built, tmp_path):
    qpdf, pdfinfo = need_tool("qpdf"), need_tool("pdfinfo")
    _, build = built
    for name in ("stack.pdf", "stack.layer2.pdf", "stack.spacer1.pdf"):
        (tmp_path / name).write_bytes(build.files[name])
        check = subprocess.run([qpdf, "--check", str(tmp_path / name)], capture_output=True, text=True)
        assert check.returncode == 0, check.stdout + check.stderr
    info = subprocess.run([pdfinfo, str(tmp_path / "stack.pdf")], capture_output=True, text=True, check=True)
    assert re.search(r"^Pages:\s+6$", info.stdout, re.M), info.stdout  # 4 layers, 2 spacer files
    pdftotext = need_tool("pdftotext")
    words = subprocess.run([pdftotext, str(tmp_path / "stack.pdf"), "-"], capture_output=True, text=True, check=True)
    assert "spacer 1: cut 2 from 3 mm card (between layers 1-2, 2-3)" in words.stdout
    assert "spacer 2: cut 1 from 5 mm card (between layers 3-4)" in words.stdout


def test_the_combined_pdf_pages_show_each_layer(built, tmp_path):
    """Page 1 is the dark front layer's frame around a clear window; page 2 the pale hills."""
    pdftoppm = need_tool("pdftoppm")
    from skimage.io import imread

    _, build = built
    (tmp_path / "s.pdf").write_bytes(build.files["stack.pdf"])
    subprocess.run([pdftoppm, "-r", "30", "-png", str(tmp_path / "s.pdf"), str(tmp_path / "p")], check=True)
    first = imread(tmp_path / "p-1.png")[..., :3]
    h, w = first.shape[:2]
    assert first[int(h * 0.08), w // 2].max() < 60  # the black frame (8 mm border at the top)
    assert first[h // 2, w // 2].min() > 240  # the window: nothing there
    second = imread(tmp_path / "p-2.png")[..., :3]
    assert second[int(h * 0.9), w // 2].min() > 200 and second[int(h * 0.9), w // 2].max() < 250


def test_hp2xx_reads_a_layer_job(built, tmp_path):
    hp2xx = need_tool("hp2xx")
    _, build = built
    (tmp_path / "l.plt").write_bytes(build.files["stack.layer3.plt"])
    result = subprocess.run(
        [hp2xx, "-q", "-m", "png", "-d", "50", "-f", str(tmp_path / "h.png"), str(tmp_path / "l.plt")],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0 and "rror" not in result.stderr, result.stderr
    assert (tmp_path / "h.png").stat().st_size > 500


# ---- registration --------------------------------------------------------------------------


def _ring_centres(region, size):
    """The centres of the holes of `region` that are registration holes of diameter `size`."""
    from shapely.geometry import Polygon

    out = []
    for ring in region.polygon.interiors:
        p = Polygon(ring)
        x0, y0, x1, y1 = p.bounds
        if abs((x1 - x0) - size) < 0.05 and abs((y1 - y0) - size) < 0.05:
            out.append((round(p.centroid.x, 3), round(p.centroid.y, 3), round(p.area, 3)))
    return sorted(out)


@pytest.mark.parametrize("kind", ["holes", "marks"])
def test_the_registration_is_the_same_in_every_layer(tmp_path, kind):
    path = stack_scene(tmp_path, f"stack: {{registration: {kind}, spacers: true}}\n")
    result = _checked(path)
    first = _ring_centres(result.regions[0], 3.0)
    assert len(first) == 4
    for region in result.regions[1:] + [s for _, _, s in result.spacers]:
        assert _ring_centres(region, 3.0) == first
    xs = sorted({x for x, _, _ in first})
    ys = sorted({y for _, y, _ in first})
    # inside the margin, clear of the 8 mm frame's edge by min_web
    assert xs[0] > 5 and xs[1] < 115 and ys[0] > 5 and ys[1] < 95
    assert xs[0] + 1.5 + 0.5 <= 5 + 8 and ys[0] - 1.5 - 0.5 >= 5


def test_no_registration_leaves_the_layers_as_designed(tmp_path):
    path = stack_scene(tmp_path, "stack: {registration: none}\n")
    result = _checked(path)
    assert result.registration is None
    assert all(_ring_centres(r, 3.0) == [] for r in result.regions)


def test_registration_without_paper_at_the_corners_is_refused_at_the_layer(tmp_path):
    text = STACK_HEAD + STACK_NODES + "layers:\n  - {design: front}\n  - {design: disc, name: sun}\nstack: {registration: holes}\n"
    path = write_scene(tmp_path, text, "stack.yaml")
    from papercut_compiler.pipeline import compile_scene

    with pytest.raises(SceneError) as info:
        compile_scene(path)
    (d,) = info.value.diagnostics
    assert d.message.startswith("layer 2 (sun): no room for the registration holes")
    assert (d.position.line, d.position.col) == (text.splitlines().index("stack: {registration: holes}") + 1, 23)


def test_registration_by_default_without_paper_at_the_corners_is_refused_at_the_layer(tmp_path):
    # no `stack:` written: the message is at the layer's design, not at the scene's first line
    text = STACK_HEAD + STACK_NODES + "layers:\n  - {design: front}\n  - {design: disc, name: sun}\n"
    path = write_scene(tmp_path, text, "stack.yaml")
    from papercut_compiler.pipeline import compile_scene

    with pytest.raises(SceneError) as info:
        compile_scene(path)
    (d,) = info.value.diagnostics
    assert d.message.startswith("layer 2 (sun): no room for the registration holes")
    assert (d.position.line, d.position.col) == (text.splitlines().index("  - {design: disc, name: sun}") + 1, 14)


# ---- messages name the layer ---------------------------------------------------------------


def test_errors_of_every_layer_are_reported_at_once_naming_the_layer(tmp_path):
    text = (
        STACK_HEAD
        + STACK_NODES
        + "  apart: {kind: union, a: frame, b: disc}\n"
        + "  big: {kind: circle, radius: 70, center: [60, 50]}\n"
        + "layers:\n"
        + "  - {design: front}\n"
        + "  - {design: apart, name: trees}\n"
        + "  - {design: big}\n"
    )
    path = write_scene(tmp_path, text, "stack.yaml")
    from papercut_compiler.pipeline import compile_scene

    with pytest.raises(DesignError) as info:
        compile_scene(path)
    messages = [d.message for d in info.value.diagnostics]
    assert messages[0].startswith("layer 2 (trees): union: the result falls apart into 2 pieces")
    assert messages[1].startswith("layer 3 (big): the design reaches")
    lines = text.splitlines()
    # a node's error at the node, the layer's own at its `design:` value
    assert info.value.diagnostics[0].position.line == lines.index("  apart: {kind: union, a: frame, b: disc}") + 1
    third = info.value.diagnostics[1].position
    assert (third.line, third.col) == (lines.index("  - {design: big}") + 1, 14)


def test_a_layer_with_its_own_material_is_checked_with_it(tmp_path):
    """A 1.5 mm slit passes the scene's min_hole but not the layer's 2 mm."""
    slit = "  slit: {kind: difference, a: front, b: {kind: rectangle, center: [60, 9], size: [20, 1.5]}}\n"
    text = STACK_HEAD + STACK_NODES + slit + "layers:\n  - {design: front}\n  - {design: slit, material: {min_hole: 2mm}}\n"
    path = write_scene(tmp_path, text, "stack.yaml")
    from papercut_compiler.pipeline import compile_scene

    with pytest.raises(DesignError) as info:
        compile_scene(path)
    assert all(d.message.startswith("layer 2 (slit): ") for d in info.value.diagnostics)
    assert any("min_hole 2 mm" in d.message for d in info.value.diagnostics)
    ok = text.replace("material: {min_hole: 2mm}", "material: {min_hole: 1mm}")
    compile_scene(write_scene(tmp_path, ok, "ok.yaml"))


def test_design_and_layers_together_or_neither_is_a_scene_error(tmp_path):
    both = write_scene(tmp_path, STACK_HEAD + STACK_NODES + "design: front\n" + STACK_LAYERS, "both.yaml")
    result = run_cli("check", str(both))
    assert result.returncode == 2
    line = (STACK_HEAD + STACK_NODES + "design: front\n").count("\n") + 1
    assert f"both.yaml:{line}:1: error: a scene has either 'design' or 'layers', not both" in result.stderr
    neither = write_scene(tmp_path, STACK_HEAD + STACK_NODES, "neither.yaml")
    result = run_cli("check", str(neither))
    assert result.returncode == 2
    assert "error: the scene needs 'design' (or 'layers' for a shadow box)" in result.stderr


def test_unknown_references_in_layers_are_found_by_check(tmp_path):
    text = STACK_HEAD + STACK_NODES + "layers:\n  - {design: front}\n  - {design: hils}\n"
    result = run_cli("check", str(write_scene(tmp_path, text, "stack.yaml")))
    assert result.returncode == 2
    assert ":9:14: error: no node named 'hils' (did you mean 'hills'?)".replace(":9:", f":{text.count(chr(10))}:") in result.stderr


def test_stack_outputs_belong_to_layered_scenes(tmp_path):
    text = STACK_HEAD + "outputs: [pdf, lightbox]\n" + STACK_NODES + "design: front\n"
    result = run_cli("check", str(write_scene(tmp_path, text, "stack.yaml")))
    assert result.returncode == 2
    assert ":4:16: error: output 'lightbox' is made from the layers of a shadow box" in result.stderr


def test_check_of_a_layered_scene_imports_nothing_heavy(tmp_path):
    path = stack_scene(tmp_path)
    code = (
        "import sys\n"
        "from papercut_compiler.pipeline import check_scene\n"
        f"check_scene({str(path)!r})\n"
        "heavy = sorted(m for m in ('numpy', 'shapely', 'cv2', 'skimage', 'scipy') if m in sys.modules)\n"
        "print(heavy)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


# ---- the stack's warnings ------------------------------------------------------------------


def test_paper_hidden_entirely_behind_the_front_is_a_warning(tmp_path):
    text = STACK_HEAD + STACK_NODES + "layers:\n  - {design: hills}\n  - {design: frame, name: hidden}\n"
    result = _checked(write_scene(tmp_path, text, "stack.yaml"))
    warnings = [d for d in result.diagnostics if d.severity == "warning"]
    assert [d.message for d in warnings] == [
        "layer 2 (hidden): its paper is hidden entirely by the layers in front of it (cutting it is wasted)"
    ]
    assert warnings[0].position.line == text.count("\n")
    # the other way round, the hills show through the frame's window: no warning
    text = STACK_HEAD + STACK_NODES + "layers:\n  - {design: frame}\n  - {design: hills}\n"
    assert not [d for d in _checked(write_scene(tmp_path, text, "b.yaml")).diagnostics if d.severity == "warning"]


def test_paper_seen_only_through_a_narrow_gap_is_a_warning(tmp_path):
    """The hills behind reach 0.3 mm past the front hills' outline: a sliver that would not read."""
    text = (
        STACK_HEAD
        + STACK_NODES
        + "  hill2: {kind: ellipse, center: [60, 15], radii: [54.3, 25.3]}\n"
        + "  hills2: {kind: union, a: frame, b: {kind: intersect, a: panel, b: hill2}}\n"
        + "layers:\n  - {design: hills}\n  - {design: hills2, name: behind}\n"
    )
    result = _checked(write_scene(tmp_path, text, "stack.yaml"))
    warnings = [d for d in result.diagnostics if d.severity == "warning"]
    assert len(warnings) == 1
    assert warnings[0].message.startswith(
        "layer 2 (behind): a part of its paper is seen only through gaps narrower than min_hole 0.6 mm"
    )
    wide = text.replace("radii: [54.3, 25.3]", "radii: [54.3, 28]")
    result = _checked(write_scene(tmp_path, wide, "wide.yaml"))
    assert not [d for d in result.diagnostics if d.severity == "warning"]


# ---- spacers -------------------------------------------------------------------------------


def test_spacers_frame_the_front_layers_window(built):
    from shapely.geometry import Polygon

    path, _ = built
    result = _checked(path)
    window = max((Polygon(r) for r in result.regions[0].polygon.interiors), key=lambda p: p.area)
    assert [(front, gap) for front, gap, _ in result.spacers] == [(0, 3.0), (1, 3.0), (2, 5.0)]
    for _, _, spacer in result.spacers:
        inner = max((Polygon(r) for r in spacer.polygon.interiors), key=lambda p: p.area)
        assert inner.symmetric_difference(window).area < 1e-6
        assert spacer.polygon.exterior.bounds == (5.0, 5.0, 115.0, 95.0)


def test_spacers_need_a_window_in_the_front_layer(tmp_path):
    text = STACK_HEAD + STACK_NODES + "layers:\n  - {design: panel}\n  - {design: hills}\nstack: {spacers: true}\n"
    from papercut_compiler.pipeline import compile_scene

    with pytest.raises(SceneError) as info:
        compile_scene(write_scene(tmp_path, text, "stack.yaml"))
    (d,) = info.value.diagnostics
    assert d.message == "spacers: the front layer has no window (no hole) for the spacers to frame"
    assert d.position.line == text.count("\n")


# ---- the cache -----------------------------------------------------------------------------


def test_a_cached_build_equals_a_cold_one(tmp_path):
    from papercut_compiler.cache import NodeCache
    from papercut_compiler.pipeline import compile_scene

    path = stack_scene(tmp_path)
    cold = compile_scene(path).files
    cache = NodeCache(tmp_path / "cache")
    first = compile_scene(path, cache=cache).files
    warm = compile_scene(path, cache=NodeCache(tmp_path / "cache")).files
    assert first == cold
    assert warm == cold


def test_a_batch_build_lists_every_output_and_check_finds_them_current(tmp_path):
    path = stack_scene(tmp_path)
    out = tmp_path / "out"
    result = run_cli("build", str(path), "-o", str(out), "--no-cache")
    assert result.returncode == 0, result.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    (entry,) = manifest["scenes"].values()
    assert "stack.layer4.svg" in entry["outputs"] and "stack.spacer2.plt" in entry["outputs"]
    assert set(entry["outputs"]) == {p.name for p in out.iterdir()} - {"manifest.json"}
    check = run_cli("build", str(path), "-o", str(out), "--check", "--no-cache")
    assert check.returncode == 0, check.stderr
    (out / "stack.layer2.plt").unlink()
    check = run_cli("build", str(path), "-o", str(out), "--check", "--no-cache")
    assert check.returncode == 1 and "stack.layer2.plt" in check.stdout + check.stderr


# ---- the depth helper ----------------------------------------------------------------------

DEPTH = """\
version: 1
name: depth test
sheet: {width: 100mm, height: 100mm, margin: 5mm}
material: {min_bridge: 0.5mm, min_hole: 0.6mm, repair: true}
nodes:
  photo: {kind: image, src: camera.png, at: [5.5, 5.5], width: 89mm, blur: 2px, connect: {strategy: fast, drop_specks_below: 0.5mm2}}
  bands: {kind: depth, of: photo, layers: 3, order: ORDER, border: 5mm}
layers:
  - {design: bands}
"""


def _depth_scene(tmp_path: Path, order: str) -> Path:
    import shutil

    from conftest import SCENES

    shutil.copy(SCENES / "images" / "camera.png", tmp_path / "camera.png")
    return write_scene(tmp_path, DEPTH.replace("ORDER", order), f"{order}.yaml")


@pytest.mark.slow
def test_depth_splits_a_photograph_into_one_piece_layers_by_intensity(tmp_path):
    from papercut_compiler.regions import as_region

    front = _checked(_depth_scene(tmp_path, "dark_front"))
    assert [v.name for v in front.views] == ["bands-1", "bands-2", "bands-3"]
    areas = []
    for region in front.regions:
        as_region(region.polygon)
        areas.append(region.polygon.area)
    # dark_front: the front layer keeps only the darkest pixels, each layer behind more
    assert areas[0] < areas[1] < areas[2]
    # each layer is held by its ring round the picture: its outline is the picture's edge
    for region in front.regions:
        x0, y0, x1, y1 = region.polygon.bounds
        assert x0 == pytest.approx(5.5, abs=0.5) and x1 == pytest.approx(94.5, abs=0.5)
    back = _checked(_depth_scene(tmp_path, "dark_back"))
    assert [round(r.polygon.area, 3) for r in back.regions] == [round(a, 3) for a in areas[::-1]]


def test_depth_names_an_image_node_and_stands_as_a_layer(tmp_path):
    text = STACK_HEAD + STACK_NODES + "  d: {kind: depth, of: frame, layers: 3}\n  e: {kind: depth, of: phot, layers: 2}\n"
    text += "  u: {kind: union, a: frame, b: e}\nlayers:\n  - {design: d}\n  - {design: u}\n"
    path = write_scene(tmp_path, text, "stack.yaml")
    from papercut_compiler.pipeline import check_scene

    with pytest.raises(SceneError) as info:
        check_scene(path)
    got = sorted((d.position.line, d.message) for d in info.value.diagnostics)
    lines = text.splitlines()
    d_line = lines.index("  d: {kind: depth, of: frame, layers: 3}") + 1
    e_line = d_line + 1
    assert got == [
        (d_line, "depth: 'frame' is a frame node; a depth helper splits an image node"),
        (e_line, "depth: no node named 'phot'"),
        (e_line + 1, "a depth node makes several layers: write it as a layer's design under layers:, not as an operand"),
    ]


def test_depth_thresholds_are_one_per_layer_and_increase(tmp_path):
    text = STACK_HEAD + STACK_NODES + "  d: {kind: depth, of: frame, layers: 3, thresholds: [40, 30]}\nlayers:\n  - {design: d}\n"
    result = run_cli("check", str(write_scene(tmp_path, text, "stack.yaml")))
    assert result.returncode == 2
    assert "thresholds: give 3 levels, one per layer (got 2)" in result.stderr


# ---- the stack's previews, and the other ways into a layered scene ------------------------


def test_the_stack_previews_are_written_from_the_checked_layers(tmp_path):
    import io

    from PIL import Image

    from papercut_compiler.layers import lightbox, model3d
    from papercut_compiler.layers.build import stack_of
    from papercut_compiler.pipeline import check_scene, compile_scene

    path = stack_scene(tmp_path, outputs="[pdf, glb, 3mf, lightbox]")
    build = compile_scene(path)
    assert build.files["stack.glb"][:4] == b"glTF"
    assert build.files["stack.3mf"][:2] == b"PK"
    with Image.open(io.BytesIO(build.files["stack.lightbox.png"])) as im:
        assert im.format == "PNG" and im.width > im.height
    # the stack the previews draw: the registered layers and the spacers, at their depths, each
    # spacer named after its file (gaps of 3, 3 and 5 mm: two of spacer1, one of spacer2)
    loaded, graph = check_scene(path)
    stack = stack_of(loaded, _checked(path))
    assert [layer.name for layer in stack.layers] == [
        "front", "spacer1 (layers 1-2)", "hills", "spacer1 (layers 2-3)", "moon", "spacer2 (layers 3-4)", "back"
    ]
    assert [round(layer.z, 6) for layer in stack.layers] == [0, 0.3, 3.3, 3.6, 6.6, 6.9, 11.9]
    assert stack.layers[0].color == "#1b1b1b" and stack.light == "back"
    assert build.files["stack.glb"] == model3d.write_glb(stack)
    assert build.files["stack.lightbox.png"] == lightbox.render_lightbox(stack, 100.0)
    # asked for a png, a layered scene's preview is its light box (each layer has its own png)
    png = compile_scene(path, formats=["png"]).files
    assert png["stack.png"] == build.files["stack.lightbox.png"]
    assert {f"stack.layer{k}.png" for k in range(1, 5)} <= set(png)


def test_check_design_and_evaluate_see_every_layer(tmp_path):
    from papercut_compiler.pipeline import check_design, check_scene, evaluate_scene

    path = stack_scene(tmp_path)
    loaded, graph = check_scene(path)
    region, values, _ = evaluate_scene(loaded, graph)
    assert ("nodes", "hills") in values and ("nodes", "front") in values
    assert region.polygon.area == pytest.approx(110 * 90 - 90 * 70 + (4 - 3.14159) * 25, rel=1e-3)
    checked = check_design(loaded, graph)
    assert checked.region.polygon.area < region.polygon.area  # the registration holes are cut
    broken = path.read_text().replace("- {design: hills}", "- {design: {kind: union, a: frame, b: disc}}")
    loaded, graph = check_scene(write_scene(tmp_path, broken, "broken.yaml"))
    with pytest.raises(DesignError) as info:
        evaluate_scene(loaded, graph)
    assert info.value.diagnostics[0].message.startswith("layer 2: union: the result falls apart")


def test_markup_of_a_layered_scene_has_every_layers_pages(tmp_path):
    """Each layer's markup: its sheet and list of violations, or its pieces when it falls
    apart; every layer's errors are said, each naming its layer."""
    pdfinfo, pdftotext = need_tool("pdfinfo"), need_tool("pdftotext")
    good = stack_scene(tmp_path)
    markup = tmp_path / "m.pdf"
    result = run_cli("check", "--design", "--markup", str(markup), str(good))
    assert result.returncode == 0, result.stderr
    info = subprocess.run([pdfinfo, str(markup)], capture_output=True, text=True, check=True)
    assert re.search(r"^Pages:\s+8$", info.stdout, re.M)  # a sheet and a list per layer
    slit = "  slit: {kind: difference, a: front, b: {kind: rectangle, center: [60, 9], size: [20, 0.3]}}\n"
    apart = "  apart: {kind: union, a: frame, b: disc}\n"
    text = STACK_HEAD + STACK_NODES + slit + apart + "layers:\n  - {design: slit}\n  - {design: hills}\n  - {design: apart}\n"
    bad = write_scene(tmp_path, text, "bad.yaml")
    result = run_cli("check", "--design", "--markup", str(markup), str(bad))
    assert result.returncode == 1
    assert "error: layer 1 (slit): hole 0.30 mm wide is too small to cut" in result.stderr
    assert "error: layer 3 (apart): union: the result falls apart into 2 pieces" in result.stderr
    words = subprocess.run([pdftotext, str(markup), "-"], capture_output=True, text=True, check=True).stdout
    assert "hole 0.30 mm wide" in words and "layer 3 (apart): union: the result falls apart" in words
    info = subprocess.run([pdfinfo, str(markup)], capture_output=True, text=True, check=True)
    assert re.search(r"^Pages:\s+6$", info.stdout, re.M)  # two pages per layer, the pieces too


def test_a_cached_parallel_build_in_another_folder_equals_a_cold_one(tmp_path):
    import shutil

    cold, warm = tmp_path / "a", tmp_path / "b"
    for root in (cold, warm):
        (root / "scenes").mkdir(parents=True)
        stack_scene(root / "scenes")
        shutil.copy(root / "scenes" / "stack.yaml", root / "scenes" / "second.yaml")
    result = run_cli("build", "scenes", "-o", "out", "--no-cache", "-j", "1", cwd=cold)
    assert result.returncode == 0, result.stderr
    cache = str(tmp_path / "cache")
    for _ in range(2):  # filling the cache, then from it
        result = run_cli("build", "scenes", "-o", "out", "--cache", cache, "-j", "2", "--force", cwd=warm)
        assert result.returncode == 0, result.stderr
        for f in sorted((cold / "out").iterdir()):
            if f.name != "manifest.json":
                assert (warm / "out" / f.name).read_bytes() == f.read_bytes(), f.name
    shard = run_cli("build", "scenes", "-o", "shard", "--no-cache", "--shard", "1/2", cwd=warm)
    assert shard.returncode == 0, shard.stderr
    built = {p.name for p in (warm / "shard").iterdir()}
    assert len({n.split(".")[0] for n in built if n.endswith(".layer1.pdf")}) == 1


def test_the_editor_completes_and_finds_names_in_layers(tmp_path):
    from papercut_compiler.lsp.completion import complete
    from papercut_compiler.lsp.symbols import index

    text = STACK_HEAD + STACK_NODES + STACK_LAYERS
    found = index(text, str(tmp_path / "stack.yaml"))
    refs = {(r.name, r.loc) for r in found.references}
    assert ("hills", ("layers", 1, "design")) in refs
    assert ("disc", ("layers", 3, "design", "b", "a")) in refs
    lines = text.splitlines()
    i = lines.index("  - {design: hills}")
    col = lines[i].index("hills")
    names = [c.label for c in complete(lines, i, col, found)]
    assert names == sorted(names) and {"hills", "moon", "front"} <= set(names)


def test_the_number_of_layers_is_bounded_before_any_work(tmp_path):
    many = STACK_HEAD + STACK_NODES + "layers:\n" + "  - {design: front}\n" * 33
    result = run_cli("check", str(write_scene(tmp_path, many, "many.yaml")))
    assert result.returncode == 2 and "at most 32 items" in result.stderr, result.stderr
    photo = "  photo: {kind: image, src: p.png, at: [10, 10], width: 50mm}\n"
    bands = "  d: {kind: depth, of: photo, layers: 12}\n"
    deep = STACK_HEAD + STACK_NODES + photo + bands + "layers:\n" + "  - {design: d}\n" * 3
    from papercut_compiler.pipeline import check_scene

    with pytest.raises(SceneError) as info:
        check_scene(write_scene(tmp_path, deep, "deep.yaml"))
    messages = [d.message for d in info.value.diagnostics]
    assert "the stack has 36 layers with its depth helpers' bands, over the limit of 32" in messages


# ---- the stack's checks as properties ------------------------------------------------------

_SIDE = st.integers(5, 60)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(x0=_SIDE, y0=_SIDE, w=_SIDE, h=_SIDE, dx0=st.integers(-4, 4), dx1=st.integers(-4, 4), dy=st.integers(-4, 4))
def test_hidden_iff_the_front_covers_it(x0, y0, w, h, dx0, dx1, dy):
    """A back rectangle grown or shrunk from the front one by whole millimetres: hidden exactly
    when it lies inside the front one; otherwise seen through strips at least 1 mm wide, which
    read with min_hole 0.5 mm."""
    from shapely.geometry import box

    from papercut_compiler.layers.checks import stack_findings

    front = box(x0, y0, x0 + w, y0 + h)
    back = box(x0 - dx0, y0 - dy, x0 + w + dx1, y0 + h + dy)
    if back.area <= 0 or not back.is_valid or back.bounds[2] <= back.bounds[0]:
        return
    found = stack_findings([front, back], [0.5, 0.5], 0.02)
    hidden = front.covers(back)
    assert [k for k, m in found if "hidden entirely" in m] == ([1] if hidden else [])
    assert not [m for _, m in found if "narrower" in m]


@settings(derandomize=True, max_examples=40, deadline=None)
@given(strip=st.floats(0.05, 3.0), min_hole=st.floats(0.1, 3.0))
def test_a_strip_seen_beside_the_front_warns_iff_narrower_than_min_hole(strip, min_hole):
    from shapely.geometry import box

    from papercut_compiler.layers.checks import stack_findings

    if abs(strip - min_hole) < 0.01:  # the erosion's own flattening decides a tie
        return
    front = box(10, 10, 60, 60)
    back = box(10, 10, 60 + strip, 60)
    found = stack_findings([front, back], [min_hole, min_hole], 0.02)
    narrow = [m for k, m in found if k == 1 and "narrower than min_hole" in m]
    assert bool(narrow) == (strip < min_hole)


def test_format_picks_the_stacks_previews_too(tmp_path):
    path = stack_scene(tmp_path)
    result = run_cli("build", str(path), "-o", str(tmp_path / "out"), "--no-cache", "--format", "lightbox")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in (tmp_path / "out").iterdir()) == [
        "manifest.json", "stack.json", "stack.lightbox.png"
    ]
    result = run_cli("build", str(path), "-o", str(tmp_path / "o2"), "--format", "lightbx")
    assert result.returncode == 2 and "did you mean 'lightbox'?" in result.stderr


_ERODE_R = st.sampled_from([0.01, 0.1, 0.25, 0.3, 0.5, 1.0])


@settings(derandomize=True, max_examples=150, deadline=None)
@given(
    kind=st.sampled_from(["strip", "star", "disc"]),
    r=_ERODE_R,
    across=st.floats(1.5, 2.5),  # the shape's width in units of r: around where erosion empties it
    angle=st.floats(0, 90),
    seed=st.integers(0, 10_000),
)
def test_stack_findings_erosion_test_equals_the_buffer(kind, r, across, angle, seed):
    """The stack's warnings tell whether a part of paper erodes to nothing without GEOS's buffer
    where that is certain; the answer is always the buffer's, on shapes around the width where
    the erosion empties them."""
    import random

    import shapely
    from shapely.geometry import Point, Polygon, box

    from papercut_compiler.layers.checks import _Part

    rnd = random.Random(seed)
    width = across * r
    if kind == "strip":
        shape = box(0, 0, width, width * rnd.uniform(1, 20))
    elif kind == "disc":
        shape = Point(0, 0).buffer(width / 2, rnd.choice([4, 8, 16, 64]))
    else:
        n = rnd.randint(5, 30)
        pts = [
            (width * rnd.uniform(0.2, 1) * math.cos(2 * math.pi * i / n), width * rnd.uniform(0.2, 1) * math.sin(2 * math.pi * i / n))
            for i in range(n)
        ]
        shape = Polygon(pts)
        if not shape.is_valid:
            return
    shape = shapely.affinity.rotate(shape, angle)
    assert _Part(shape).eroded(r) == shape.buffer(-r).is_empty
