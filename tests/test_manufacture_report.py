"""Reporting: each violation names the scene node that made it (file:line:col), prints like an
error, goes into the report as plain data, and is marked in red on a PDF page or a PNG."""

from __future__ import annotations

import io
import json
import shutil
import subprocess
import textwrap

import numpy as np
import pytest
import shapely
from shapely.geometry import Point, box

from papercut_compiler.context import Sheet
from papercut_compiler.errors import Position
from papercut_compiler.manufacture.markup import markup_pdf, markup_png
from papercut_compiler.manufacture.provenance import attribute
from papercut_compiler.manufacture.rules import check_manufacturable
from papercut_compiler.manufacture.settings import Material
from papercut_compiler.regions import as_pattern, as_region

SHEET = Sheet(100, 80, 5)


def design_and_nodes():
    """A card with a big window and two petals: one petal too close to the window."""
    card = as_region(box(10, 10, 90, 70))
    window = as_pattern(box(20, 20, 50, 60))
    petal_ok = as_pattern(Point(75, 50).buffer(5))
    petal_close = as_pattern(Point(55.2, 30).buffer(5))  # 0.2 mm from the window
    holes = as_pattern(
        shapely.union_all([window.geometry, petal_ok.geometry, petal_close.geometry])
    )
    design = as_region(card.polygon.difference(holes.geometry))
    values = {
        ("design",): design,
        ("nodes", "card"): card,
        ("nodes", "window"): window,
        ("nodes", "petals"): as_pattern(
            shapely.union_all([petal_ok.geometry, petal_close.geometry])
        ),
        ("nodes", "petals", "of", 0): petal_ok,
        ("nodes", "petals", "of", 1): petal_close,
    }
    positions = {loc: Position("card.yaml", 3 + k, 3) for k, loc in enumerate(sorted(values))}
    return design, values, positions


def test_attribute_names_the_most_specific_node():
    design, values, positions = design_and_nodes()
    (v,) = check_manufacturable(design, Material(), SHEET)
    assert v.rule == "web" and v.width == pytest.approx(0.2, abs=0.01)
    (v,) = attribute([v], values, positions)
    assert v.node == ("nodes", "petals", "of", 1)
    assert v.position == positions[("nodes", "petals", "of", 1)]


def test_diagnostic_prints_like_other_errors():
    design, values, positions = design_and_nodes()
    (v,) = attribute(check_manufacturable(design, Material(), SHEET), values, positions)
    text = v.diagnostic(Position("card.yaml", 1, 1)).format()
    line = positions[v.node].line
    assert text.startswith(
        f"card.yaml:{line}:3: error: two holes 0.20 mm apart (min_web 0.5 mm) at ("
    )
    assert "made by node nodes.petals.of.1" in text
    warn = Material(severity={"web": "warning"})
    (w,) = check_manufacturable(design, warn, SHEET)
    assert ": warning: " in w.diagnostic(Position("card.yaml", 1, 1)).format()


def test_report_entry_is_plain_json():
    design, values, positions = design_and_nodes()
    (v,) = attribute(check_manufacturable(design, Material(), SHEET), values, positions)
    entry = json.loads(json.dumps(v.to_json()))
    assert entry["rule"] == "web" and entry["kind"] == "holes" and entry["severity"] == "error"
    assert entry["width_mm"] == pytest.approx(0.2, abs=0.01) and entry["limit_mm"] == 0.5
    assert entry["node"] == "nodes.petals.of.1" and entry["position"].startswith("card.yaml:")
    assert 50 < entry["at_mm"][0] < 51


def test_attribute_without_values_keeps_violations():
    design, _, _ = design_and_nodes()
    found = check_manufacturable(design, Material(), SHEET)
    assert attribute(found, {}, {}) == found


def _red_pixels(png: bytes) -> np.ndarray:
    import cv2

    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_COLOR)
    b, g, r = image[..., 0].astype(int), image[..., 1].astype(int), image[..., 2].astype(int)
    return np.argwhere((r > 150) & (g < 90) & (b < 90))


def test_png_marks_each_violation_in_red_where_it_is():
    design, _, _ = design_and_nodes()
    found = check_manufacturable(design, Material(), SHEET)
    png = markup_png(design, found, SHEET, max_pixels=1000)
    assert png.startswith(b"\x89PNG")
    red = _red_pixels(png)
    scale = 1000 / 100
    rows, cols = red[:, 0], red[:, 1]
    x, y = cols.mean() / scale, (80 * scale - rows.mean()) / scale
    assert abs(x - found[0].location[0]) < 3 and abs(y - found[0].location[1]) < 3
    assert len(_red_pixels(markup_png(design, [], SHEET, max_pixels=1000))) == 0


def test_pdf_has_the_design_page_and_the_list():
    from pypdf import PdfReader

    design, values, positions = design_and_nodes()
    found = attribute(check_manufacturable(design, Material(), SHEET), values, positions)
    pdf = markup_pdf(design, found, SHEET, title="card")
    reader = PdfReader(io.BytesIO(pdf))
    assert len(reader.pages) == 2
    assert float(reader.pages[0].mediabox.width) == pytest.approx(100 * 72 / 25.4, abs=0.01)
    listing = reader.pages[1].extract_text()
    assert "two holes 0.20 mm apart" in listing and "card.yaml:" in listing
    assert markup_pdf(design, found, SHEET, title="card") == pdf  # byte-stable


@pytest.mark.skipif(shutil.which("pdftoppm") is None, reason="pdftoppm (poppler) is not installed")
def test_pdf_page_shows_red_marks(tmp_path):
    design, _, _ = design_and_nodes()
    pdf = tmp_path / "m.pdf"
    pdf.write_bytes(markup_pdf(design, check_manufacturable(design, Material(), SHEET), SHEET))
    subprocess.run(
        ["pdftoppm", "-r", "100", "-png", "-f", "1", "-l", "1", str(pdf), str(tmp_path / "p")],
        check=True,
    )
    (page,) = sorted(tmp_path.glob("p*.png"))
    red = _red_pixels(page.read_bytes())
    assert len(red) > 20
    scale = 100 / 25.4
    x = red[:, 1].mean() / scale
    assert abs(x - 50.1) < 4


def test_scene_material_section(tmp_path):
    from papercut_compiler.pipeline import load_scene

    scene = tmp_path / "s.yaml"
    scene.write_text(
        textwrap.dedent(
            """\
            version: 1
            name: s
            sheet: {width: 100mm, height: 80mm, margin: 5mm}
            material:
              min_bridge: 0.8mm
              min_strip: 0.3mm
              min_web: 1mm
              severity: {strip: warning, hole: off}
              repair: true
            nodes:
              card: {kind: rectangle, center: [50, 40], size: [60, 40]}
            design: card
            """
        )
    )
    m = load_scene(scene).scene.material
    assert (m.min_bridge, m.min_strip, m.min_web, m.repair) == (0.8, 0.3, 1.0, True)
    assert m.severity_of("strip") == "warning" and m.severity_of("hole") == "off"
    assert m.severity_of("bridge") == "error"


def test_stage_on_a_scene_names_the_node_and_repairs(tmp_path):
    from papercut_compiler.manufacture.stage import manufacturability
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    text = textwrap.dedent(
        """\
        version: 1
        name: neck
        sheet: {width: 100mm, height: 80mm, margin: 5mm}
        material: {min_bridge: 0.5mm}
        nodes:
          left: {kind: rectangle, center: [30, 40], size: [20, 20]}
          right: {kind: rectangle, center: [70, 40], size: [20, 20]}
          bar: {kind: rectangle, center: [50, 40], size: [22, 0.2]}
          pair: {kind: group, of: [left, right]}
        design: {kind: union, a: pair, b: bar}
        """
    )
    scene = tmp_path / "neck.yaml"
    scene.write_text(text)
    loaded, graph = check_scene(scene)
    region, values, _ = evaluate_scene(loaded, graph)
    s = loaded.scene.sheet
    sheet = Sheet(s.width, s.height, s.margin)
    m = manufacturability(region, loaded.scene.material, sheet, values, loaded.positions)
    assert m.has_errors and [v.rule for v in m.violations] == ["bridge"]
    (d,) = m.diagnostics(loaded.positions.lookup(("design",)))
    assert d.position.line == 8  # the bar
    assert d.format().startswith(f"{scene}:8:8: error: bridge 0.20 mm wide")
    fixed = manufacturability(region, Material(repair=True), sheet, values, loaded.positions)
    assert not fixed.has_errors and fixed.violations == []
    assert fixed.to_json()["repairs"][0].startswith("widened a 0.20 mm bridge to 0.60 mm")


NECK_SCENE = textwrap.dedent(
    """\
    version: 1
    name: neck
    sheet: {width: 100mm, height: 80mm, margin: 5mm}
    material: {min_bridge: 0.5mm, repair: true}
    nodes:
      left: {kind: rectangle, center: [30, 40], size: [20, 20]}
      right: {kind: rectangle, center: [70, 40], size: [20, 20]}
      bar: {kind: rectangle, center: [50, 40], size: [22, 0.2]}
      pair: {kind: group, of: [left, right]}
    design: {kind: union, a: pair, b: bar}
    """
)


def test_repairs_are_notes_at_the_node_that_made_the_part(tmp_path):
    from papercut_compiler.cache import NodeCache
    from papercut_compiler.pipeline import compile_scene

    scene = tmp_path / "neck.yaml"
    scene.write_text(NECK_SCENE)
    want = f"{scene}:8:8: note: repaired: widened a 0.20 mm bridge to 0.60 mm at (50.00, 40.00) mm"
    for cache in (None, NodeCache(tmp_path / "c"), NodeCache(tmp_path / "c")):  # cold, then a hit
        build = compile_scene(scene, cache=cache)
        (note,) = build.warnings
        assert note.severity == "note" and note.format().splitlines()[0] == want
        assert note.notes == ("made by node nodes.bar",)
        report = json.loads(build.files["neck.json"])["manufacturability"]
        assert report["repairs"] == [want.split("repaired: ")[1]]
    # a renamed node has the same content address: the cached repair follows it, positioned
    # afresh (its value starts a column later)
    cache = NodeCache(tmp_path / "c")
    scene.write_text(NECK_SCENE.replace("bar", "neck"))
    (note,) = compile_scene(scene, cache=cache).warnings
    assert cache.hits and str(note.position) == f"{scene}:8:9"
    assert note.notes == ("made by node nodes.neck",)
