"""The previews of a layered stack (issue #14): the 3D model and the light-box PNG.

The GLB and the 3MF are read back with trimesh, an independent reader: every layer is a closed
manifold of its paper's area times its thickness, at its depth, within its paper's bounds, in
its colour. The GLB also goes through the Khronos glTF validator (npm; skipped, saying why,
where npm is not there). The light-box PNG is decoded: holes are brighter than paper lit from
behind, each layer's colour shows where it is the front-most paper, and the bytes are the
same every time and carry no metadata.
"""

from __future__ import annotations

import io
import json
import math
import shutil
import struct
import subprocess
import sys
import xml.etree.ElementTree as ET
import zipfile

import numpy as np
import pytest
import shapely
from conftest import ROOT
from helpers import STACK_HEAD, STACK_NODES
from hypothesis import given, settings
from hypothesis import strategies as st
from shapely.geometry import MultiPolygon, Point, Polygon, box

from papercut_compiler.layers import lightbox, model3d
from papercut_compiler.layers.stack import Stack, StackLayer

trimesh = pytest.importorskip("trimesh", reason="trimesh is in the test extra: pip install -e '.[test]'")

W, H = 120.0, 90.0


def srgb_to_linear(color: str) -> np.ndarray:
    c = np.array([int(color[k : k + 2], 16) for k in (1, 3, 5)]) / 255.0
    return np.where(c <= 0.04045, c / 12.92, ((c + 0.055) / 1.055) ** 2.4)


def frame(margin: float) -> Polygon:
    return box(0, 0, W, H).difference(box(margin, margin, W - margin, H - margin))


def sample_stack() -> Stack:
    """Four layers, front to back: a frame with a round window, a ground with two towers (a
    hole in a hole's place is not possible in one polygon, so the towers have windows), a
    strip of hills from two pieces (a MultiPolygon), a full sky with a moon cut out. Thicknesses
    and spacings differ, so a wrong depth or thickness shows."""
    window = Point(W / 2, H / 2).buffer(35, 64)
    front = box(0, 0, W, H).difference(window)
    towers = [box(30, 10, 40, 55).difference(box(33, 40, 37, 48)), box(80, 10, 92, 60).difference(box(84, 45, 88, 52))]
    ground = shapely.union_all([frame(5), box(0, 0, W, 15), *towers])
    hills = MultiPolygon([Polygon([(0, 0), (60, 0), (60, 30), (30, 45), (0, 30)]), Polygon([(62, 0), (W, 0), (W, 38), (90, 50), (62, 33)])])
    sky = box(0, 0, W, H).difference(Point(72, 55).buffer(8, 64))
    layers = (
        StackLayer("frame", front, "#1b1b1b", z=0.0, thickness=0.3),
        StackLayer("ground", ground, "#1f6b3a", z=3.3, thickness=0.25, opacity=0.8),
        StackLayer("hills", hills, "#c8a040", z=6.55, thickness=0.4),
        StackLayer("sky", sky, "#2c3e9a", z=12.0, thickness=0.5, opacity=0.9),
    )
    return Stack(layers, W, H)


def glb_parts(data: bytes) -> tuple[dict, bytes]:
    """The JSON and BIN chunks of a GLB, checking its container as the spec lays it out."""
    magic, version, length = struct.unpack_from("<III", data, 0)
    assert (magic, version, length) == (0x46546C67, 2, len(data))
    json_len, json_type = struct.unpack_from("<II", data, 12)
    assert json_type == 0x4E4F534A and json_len % 4 == 0
    doc = json.loads(data[20 : 20 + json_len])
    rest = data[20 + json_len :]
    if not rest:
        return doc, b""
    bin_len, bin_type = struct.unpack_from("<II", rest, 0)
    assert bin_type == 0x004E4942 and bin_len % 4 == 0 and len(rest) == 8 + bin_len
    return doc, rest[8:]


def scene_meshes(scene) -> dict:
    """name -> mesh in the scene's frame (node transforms applied)."""
    out = {}
    for node in scene.graph.nodes_geometry:
        transform, name = scene.graph[node]
        out[node] = scene.geometry[name].copy().apply_transform(transform)
    return out


def check_layer(mesh, layer: StackLayer, z_range: tuple[float, float], unit: float) -> None:
    """`mesh` is a closed manifold of the layer's paper extruded over z_range (in `unit` per mm)."""
    assert mesh.is_watertight and mesh.is_winding_consistent and mesh.is_volume, layer.name
    assert mesh.volume == pytest.approx(layer.paper.area * layer.thickness * unit**3, rel=1e-5)
    x0, y0, x1, y1 = layer.paper.bounds
    lo, hi = mesh.bounds
    assert lo[:2] * (1 / unit) == pytest.approx([x0, y0], abs=1e-4)
    assert hi[:2] * (1 / unit) == pytest.approx([x1, y1], abs=1e-4)
    assert [lo[2] / unit, hi[2] / unit] == pytest.approx(list(z_range), abs=1e-4)
    assert (hi[2] - lo[2]) / unit == pytest.approx(layer.thickness, abs=1e-4)
    # the faces are the paper's: its area facing the viewer and facing away, and its outline
    # (every ring's length) times the thickness around the side
    normals, areas = mesh.face_normals, mesh.area_faces / unit**2
    assert areas[normals[:, 2] > 0.999].sum() == pytest.approx(layer.paper.area, rel=1e-5)
    assert areas[normals[:, 2] < -0.999].sum() == pytest.approx(layer.paper.area, rel=1e-5)
    side = areas[np.abs(normals[:, 2]) < 1e-3].sum()
    assert side == pytest.approx(layer.paper.boundary.length * layer.thickness, rel=1e-4)


# --- binary glTF -----------------------------------------------------------------------------


def test_glb_container_and_accessors():
    stack = sample_stack()
    data = model3d.write_glb(stack)
    doc, blob = glb_parts(data)
    assert doc["asset"]["version"] == "2.0"
    assert doc["buffers"] == [{"byteLength": len(blob)}]
    assert [n["name"] for n in doc["nodes"]] == [layer.name for layer in stack.layers]
    for view in doc["bufferViews"]:
        assert view["byteOffset"] % 4 == 0 and view["byteOffset"] + view["byteLength"] <= len(blob)
    for acc in doc["accessors"]:
        if acc["type"] == "VEC3":
            view = doc["bufferViews"][acc["bufferView"]]
            pos = np.frombuffer(blob, "<f4", acc["count"] * 3, view["byteOffset"]).reshape(-1, 3)
            assert acc["min"] == pos.min(axis=0).tolist() and acc["max"] == pos.max(axis=0).tolist()
    assert data == model3d.write_glb(stack)


def test_glb_layers_reload_as_closed_manifolds_at_their_depth():
    stack = sample_stack()
    scene = trimesh.load(io.BytesIO(model3d.write_glb(stack)), file_type="glb")
    meshes = scene_meshes(scene)
    assert sorted(meshes) == sorted(layer.name for layer in stack.layers)
    for layer in stack.layers:
        # glTF: metres, the viewer on +z, so the front face is at -z
        check_layer(meshes[layer.name], layer, (-(layer.z + layer.thickness), -layer.z), model3d.MM_TO_M)


def test_glb_materials_are_the_layer_colours():
    stack = sample_stack()
    doc, _ = glb_parts(model3d.write_glb(stack))
    by_mesh = {m["name"]: doc["materials"][m["primitives"][0]["material"]] for m in doc["meshes"]}
    for layer in stack.layers:
        factor = by_mesh[layer.name]["pbrMetallicRoughness"]["baseColorFactor"]
        assert factor[:3] == pytest.approx(srgb_to_linear(layer.color).tolist(), abs=1e-6)
        assert factor[3] == 1.0
    scene = trimesh.load(io.BytesIO(model3d.write_glb(stack)), file_type="glb")
    for layer in stack.layers:
        seen = np.asarray(scene.geometry[layer.name].visual.material.baseColorFactor[:3], float) / 255
        assert seen == pytest.approx(srgb_to_linear(layer.color), abs=1.5 / 255)


def test_glb_empty_layer_is_a_node_without_a_mesh():
    stack = sample_stack()
    empty = StackLayer("nothing", Polygon(), "#ffffff", z=20.0, thickness=0.3)
    stack = Stack((*stack.layers, empty), W, H)
    doc, _ = glb_parts(model3d.write_glb(stack))
    assert doc["nodes"][-1] == {"name": "nothing"}
    assert len(doc["meshes"]) == 4
    alone, blob = glb_parts(model3d.write_glb(Stack((empty,), W, H)))
    assert blob == b"" and "meshes" not in alone and "buffers" not in alone


@pytest.fixture(scope="session")
def gltf_validator(tmp_path_factory) -> list[str]:
    """The command that validates a GLB with the Khronos glTF validator (npm's gltf-validator),
    installed into a temporary folder; skips, saying why, without node and npm or a network."""
    node, npm = shutil.which("node"), shutil.which("npm")
    if node is None or npm is None:
        pytest.skip("the Khronos glTF validator needs node and npm (`npm install gltf-validator`); CI has no npm")
    where = tmp_path_factory.mktemp("gltf-validator")
    try:
        got = subprocess.run(
            [npm, "install", "--no-audit", "--no-fund", "--fetch-retries=1", "--fetch-timeout=20000",
             "--prefix", str(where), "gltf-validator@2.0.0-dev.3.10"],
            capture_output=True, text=True, timeout=120,
        )
    except subprocess.TimeoutExpired:
        pytest.skip("npm install gltf-validator took over 120 s (no network?)")
    if got.returncode != 0:
        pytest.skip(f"npm install gltf-validator failed (no network?): {got.stderr.strip()[-300:]}")
    script = where / "validate.js"
    script.write_text(
        "const fs = require('fs');\n"
        f"const validator = require({json.dumps(str(where / 'node_modules' / 'gltf-validator'))});\n"
        "const data = new Uint8Array(fs.readFileSync(process.argv[2]));\n"
        "validator.validateBytes(data, {maxIssues: 100})\n"
        "  .then((r) => console.log(JSON.stringify(r.issues)))\n"
        "  .catch((e) => { console.error(String(e)); process.exit(2); });\n"
    )
    return [node, str(script)]


def test_glb_passes_the_khronos_validator(gltf_validator, tmp_path):
    stacks = {"sample": sample_stack(), "one": Stack(sample_stack().layers[:1], W, H)}
    for name, stack in stacks.items():
        path = tmp_path / f"{name}.glb"
        path.write_bytes(model3d.write_glb(stack))
        got = subprocess.run([*gltf_validator, str(path)], capture_output=True, text=True, timeout=120)
        assert got.returncode == 0, got.stderr
        issues = json.loads(got.stdout)
        assert (issues["numErrors"], issues["numWarnings"], issues["numInfos"]) == (0, 0, 0), issues["messages"]


# --- 3MF --------------------------------------------------------------------------------------


def test_3mf_layers_reload_as_closed_manifolds_lying_on_the_bed():
    stack = sample_stack()
    scene = trimesh.load(io.BytesIO(model3d.write_3mf(stack)), file_type="3mf")
    meshes = scene_meshes(scene)
    assert sorted(meshes) == sorted(layer.name for layer in stack.layers)
    top = max(layer.z + layer.thickness for layer in stack.layers)
    for layer in stack.layers:
        # 3MF: millimetres, z up from the back layer's back face
        check_layer(meshes[layer.name], layer, (top - layer.z - layer.thickness, top - layer.z), 1.0)


def test_3mf_package_is_reproducible_and_coloured():
    stack = sample_stack()
    data = model3d.write_3mf(stack)
    assert data == model3d.write_3mf(stack)
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        assert archive.namelist() == ["[Content_Types].xml", "_rels/.rels", "3D/3dmodel.model"]
        assert {info.date_time for info in archive.infolist()} == {model3d.ZIP_DATE}
        model = ET.fromstring(archive.read("3D/3dmodel.model"))
    ns = {"m": "http://schemas.microsoft.com/3dmanufacturing/core/2015/02"}
    assert model.get("unit") == "millimeter"
    bases = model.findall("m:resources/m:basematerials/m:base", ns)
    colours = {}
    for obj in model.findall("m:resources/m:object", ns):
        assert obj.get("pid") == model.find("m:resources/m:basematerials", ns).get("id")
        colours[obj.get("name")] = bases[int(obj.get("pindex"))].get("displaycolor")
    assert colours == {layer.name: layer.color.upper() + "FF" for layer in stack.layers}
    items = [item.get("objectid") for item in model.findall("m:build/m:item", ns)]
    assert items == [obj.get("id") for obj in model.findall("m:resources/m:object", ns)]


def test_3mf_reads_in_lib3mf_strict_mode():
    """lib3mf, the 3MF Consortium's reference implementation, reads the package in strict mode
    without a warning: millimetres, every object a manifold oriented mesh in its layer's colour."""
    lib3mf = pytest.importorskip("lib3mf", reason="lib3mf is in the test extra: pip install -e '.[test]'")
    stack = sample_stack()
    wrapper = lib3mf.get_wrapper()
    model = wrapper.CreateModel()
    reader = model.QueryReader("3mf")
    reader.SetStrictModeActive(True)
    reader.ReadFromBuffer(bytearray(model3d.write_3mf(stack)))
    assert [reader.GetWarning(i) for i in range(reader.GetWarningCount())] == []
    assert model.GetUnit() == lib3mf.ModelUnit.MilliMeter
    groups = model.GetBaseMaterialGroups()
    assert groups.MoveNext()
    group = groups.GetCurrentBaseMaterialGroup()
    colours = {}
    objects = model.GetMeshObjects()
    while objects.MoveNext():
        obj = objects.GetCurrentMeshObject()
        assert obj.IsManifoldAndOriented(), obj.GetName()
        resource, prop, has = obj.GetObjectLevelProperty()
        assert has and resource == group.GetResourceID() and group.GetName(prop) == obj.GetName()
        c = group.GetDisplayColor(prop)
        colours[obj.GetName()] = "#%02x%02x%02x" % (c.Red, c.Green, c.Blue)
    assert colours == {layer.name: layer.color for layer in stack.layers}


def test_3mf_names_are_escaped():
    layer = StackLayer('a "quoted" <name> & \x1b', box(0, 0, 10, 10), "#ff0000", z=0.0, thickness=0.3)
    data = model3d.write_3mf(Stack((layer,), 10, 10))
    with zipfile.ZipFile(io.BytesIO(data)) as archive:
        model = ET.fromstring(archive.read("3D/3dmodel.model"))
    names = [e.get("name") for e in model.iter() if e.get("name") is not None]
    assert names == ['a "quoted" <name> & \\x1b'] * 2


# --- any paper ----------------------------------------------------------------------------------

_rect = st.tuples(st.floats(1, 60), st.floats(1, 60), st.floats(2, 30), st.floats(2, 30))


@settings(derandomize=True, max_examples=25, deadline=None)
@given(outer=_rect, holes=st.lists(_rect, max_size=4), z=st.floats(0, 50), thickness=st.floats(0.05, 2))
def test_any_paper_extrudes_to_its_area_times_thickness(outer, holes, z, thickness):
    x, y, w, h = outer
    paper = box(x, y, x + w, y + h)
    for hx, hy, hw, hh in holes:  # holes anywhere: some cut the paper in two, some miss it
        paper = paper.difference(box(hx, hy, hx + hw / 3, hy + hh / 3))
    if paper.is_empty:
        return
    layer = StackLayer("paper", paper, "#804020", z=z, thickness=thickness)
    mesh = model3d.layer_mesh(layer)
    assert set(np.unique(mesh.vertices[:, 2]).tolist()) == {z, z + thickness}
    scene = trimesh.load(io.BytesIO(model3d.write_glb(Stack((layer,), 100, 100))), file_type="glb")
    (got,) = scene_meshes(scene).values()
    check_layer(got, layer, (-(z + thickness), -z), model3d.MM_TO_M)


def test_thickness_must_be_positive():
    with pytest.raises(ValueError, match="thickness"):
        model3d.write_glb(Stack((StackLayer("flat", box(0, 0, 5, 5), "#000000", 0.0, 0.0),), 5, 5))


# --- the light box ----------------------------------------------------------------------------------


def decode(png: bytes) -> np.ndarray:
    import cv2

    image = cv2.imdecode(np.frombuffer(png, np.uint8), cv2.IMREAD_UNCHANGED)
    assert image is not None and image.ndim == 3 and image.shape[2] == 3
    return image[:, :, ::-1].astype(int)  # RGB


def views(stack: Stack, dpi: float) -> tuple[np.ndarray, np.ndarray, float]:
    """The lit-from-behind and lit-from-the-front views cut out of the PNG, and px per mm."""
    image = decode(lightbox.render_lightbox(stack, dpi))
    scale = lightbox.panel_scale(stack, dpi)
    w, h = round(stack.sheet_w * scale), round(stack.sheet_h * scale)
    pad = (image.shape[0] - h) // 2
    assert image.shape[:2] == (h + 2 * pad, 2 * w + 3 * pad)
    return image[pad : pad + h, pad : pad + w], image[pad : pad + h, 2 * pad + w : 2 * pad + 2 * w], scale


def at(view: np.ndarray, scale: float, x: float, y: float) -> np.ndarray:
    """The pixel of sheet point (x, y) mm (y up) in a view."""
    row = min(int((H - y) * scale), view.shape[0] - 1)
    return view[row, min(int(x * scale), view.shape[1] - 1)]


def test_lightbox_holes_are_brighter_than_paper():
    stack = sample_stack()
    back, _, scale = views(stack, 60)
    moon = at(back, scale, 72, 55)  # the moon cut out of the sky, in the window: the bare panel
    sky = at(back, scale, 45, 65)  # one sheet (the sky) between the panel and the eye
    tower = at(back, scale, 35, 30)  # the ground's tower, the sky and the hills behind it
    frame = at(back, scale, 3, 3)  # every layer's paper
    assert moon.sum() > sky.sum() > tower.sum() > frame.sum()
    assert moon.min() > 230
    window = at(back, scale, 35, 44)  # the tower's window: the hills and the sky behind it
    assert window.sum() > tower.sum()


def test_lightbox_front_view_shows_each_layers_colour():
    stack = sample_stack()
    _, front, scale = views(stack, 60)
    lit = lightbox.FRONT_LIGHT
    # the front layer's paper has no shadow on it: its colour times the front light
    expect = lightbox._srgb8(srgb_to_linear("#1b1b1b").astype(np.float32) * lit).astype(int)
    assert np.abs(at(front, scale, 3, 3) - expect).max() <= 1
    # further layers: their colour, darkened at most by the shadows in front of them
    for name, x, y in (("ground", 60, 12), ("hills", 45, 30), ("sky", 55, 70)):
        color = next(layer.color for layer in stack.layers if layer.name == name)
        full = lightbox._srgb8(srgb_to_linear(color).astype(np.float32) * lit).astype(int)
        got = at(front, scale, x, y)
        assert (got <= full + 1).all(), name
        assert np.argmax(got) == np.argmax(full), name  # the colour's hue shows
        assert got.sum() > 0.5 * full.sum(), name
    # the moon is a hole in the back layer: the back of the box
    box_back = lightbox._srgb8(srgb_to_linear(lightbox.BOX_BACK).astype(np.float32) * lit).astype(int)
    assert np.abs(at(front, scale, 72, 55) - box_back).max() <= 30


def test_lightbox_shadow_falls_down_and_right():
    stack = sample_stack()
    _, front, scale = views(stack, 100)
    # the sky just below-right of the window's rim is in the frame's shadow; above-left of the
    # window's centre line on the opposite rim it is not
    below_right = at(front, scale, W / 2 + 35 * 0.7 - 1.5, H / 2 - 35 * 0.7 + 1.5)
    above_left = at(front, scale, W / 2 - 35 * 0.7 + 1.5, H / 2 + 35 * 0.7 - 1.5)
    assert below_right.sum() < above_left.sum()


def test_lightbox_bytes_are_reproducible_without_metadata():
    stack = sample_stack()
    png = lightbox.render_lightbox(stack, 50)
    assert png == lightbox.render_lightbox(stack, 50)
    assert png[:8] == b"\x89PNG\r\n\x1a\n"
    chunks, pos = [], 8
    while pos < len(png):
        length, kind = struct.unpack_from(">I4s", png, pos)
        chunks.append(kind)
        pos += 12 + length
    assert set(chunks) == {b"IHDR", b"IDAT", b"IEND"}


def test_lightbox_size_is_bounded_before_rendering():
    stack = Stack((StackLayer("big", box(0, 0, 5000, 5000), "#ffffff", 0.0, 0.3),), 5000, 5000)
    scale = lightbox.panel_scale(stack, 10_000)
    assert round(5000 * scale) ** 2 <= lightbox.MAX_PANEL_PIXELS
    assert lightbox.panel_scale(sample_stack(), 100) == pytest.approx(100 / 25.4)
    for bad in (0, -5, float("nan"), float("inf")):
        with pytest.raises(ValueError, match="dpi"):
            lightbox.render_lightbox(sample_stack(), bad)


def test_coverage_is_the_papers_area():
    stack = sample_stack()
    scale = 4.0
    size = (round(W * scale), round(H * scale))
    for layer in stack.layers:
        mask = lightbox.coverage(layer.paper, size, scale, H)
        assert mask.sum() / scale**2 == pytest.approx(layer.paper.area, rel=0.01), layer.name


def test_previews_import_nothing_heavy():
    code = (
        "import sys\n"
        "import papercut_compiler.layers.lightbox, papercut_compiler.layers.model3d\n"
        "heavy = sorted(m for m in ('numpy', 'shapely', 'cv2', 'manifold3d', 'trimesh') if m in sys.modules)\n"
        "print(heavy)\n"
    )
    got = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, timeout=60)
    assert got.returncode == 0, got.stderr
    assert got.stdout.strip() == "[]"


def test_lightbox_spacer_glued_behind_a_layer_keeps_its_shadow():
    """A spacer frame touching a layer's back does not make the light behind that layer sharp:
    the light through the frame's window comes from the next sheet, one spacing back (with
    spacers the shadows had vanished: the gap to the spacer is 0)."""
    sheet = box(0, 0, W, H)
    front = StackLayer("front", sheet, "#ffffff", 0.0, 0.3)
    back = StackLayer("back", box(0, 0, W / 2, H), "#ffffff", 5.3, 0.3)
    spacer = StackLayer("spacer", frame(2), "#c9bfae", 0.3, 5.0, 1.0)
    plain, _, scale = views(Stack((front, back), W, H), 60)
    spaced, _, _ = views(Stack((front, spacer, back), W, H), 60)
    row = int(H / 2 * scale)
    cols = [int((W / 2 + d) * scale) for d in (-3, -1, 1, 3)]
    assert np.abs(plain[row, cols] - spaced[row, cols]).max() <= 3
    # and the edge of the back sheet is soft seen through the front one
    left, near_left, near_right, right = (plain[row, c].sum() for c in cols)
    assert left < near_left < near_right < right


# --- the live preview of a layered scene -----------------------------------------------------------

LAYERED = (
    STACK_HEAD.replace("name: test stack", "name: preview stack")
    + STACK_NODES
    + """\
layers:
  - {design: front, material: {color: "#1b1b1b"}}
  - {design: hills, material: {color: "#2f6d3f"}}
  - {design: {kind: union, a: frame, b: {kind: union, a: disc, b: bar}}, name: back, material: {color: "#f4e3b1"}}
stack: {spacing: 3mm, spacers: true}
"""
)


def test_preview_shows_the_layers_side_by_side_and_the_light_box(tmp_path):
    from papercut_compiler.preview.drawing import draw
    from papercut_compiler.preview.payload import figures
    from papercut_compiler.preview.snapshot import OK, build_snapshot, summary

    path = tmp_path / "stack.yaml"
    path.write_text(LAYERED)
    snap = build_snapshot(path, str(path))
    assert snap.status == OK, snap.diagnostics
    assert summary(snap, "stack.yaml").startswith("stack.yaml: ok, 3 layers (")
    assert [label for label, _, _ in snap.layers] == ["layer 1 (front)", "layer 2 (hills)", "layer 3 (back)"]
    assert figures(snap)["layers"] == 3
    svg = ET.fromstring(draw(snap))
    ns = {"s": "http://www.w3.org/2000/svg"}
    groups = svg.findall("s:g[@class='layer']", ns)
    assert [g.get("data-layer") for g in groups] == ["1", "2", "3"]
    fills = [g.find("s:path[@class='paper']", ns).get("fill") for g in groups]
    assert fills == ["#1b1b1b", "#2f6d3f", "#f4e3b1"]
    # each sheet is drawn at its own place along the row, the paper's rings as they are cut
    assert [g.get("transform") for g in groups] == [f"translate({k * 120 * 1.08:g} 0)" for k in range(3)]
    (image,) = svg.findall("s:image[@class='lightbox']", ns)
    href = image.get("href")
    assert href.startswith("data:image/png;base64,")
    import base64

    png = base64.b64decode(href.split(",", 1)[1])
    assert png == snap.lightbox
    picture = decode(png)
    assert float(image.get("width")) / float(image.get("height")) == pytest.approx(
        picture.shape[1] / picture.shape[0], rel=1e-3
    )


def test_preview_of_a_layer_that_falls_apart_names_it_and_shows_its_pieces(tmp_path):
    from papercut_compiler.preview.drawing import draw
    from papercut_compiler.preview.snapshot import INVALID, build_snapshot

    path = tmp_path / "stack.yaml"
    path.write_text(LAYERED.replace("b: {kind: union, a: disc, b: bar}}, name: back", "b: disc}, name: back"))
    snap = build_snapshot(path, str(path))
    assert snap.status == INVALID
    assert any(d.message.startswith("layer 3 (back): ") and "falls apart" in d.message for d in snap.diagnostics)
    assert snap.layers == () and len(snap.pieces) >= 1
    assert 'class="piece"' in draw(snap)


# --- bounds on the work --------------------------------------------------------------------------


def wobbly_disc(n: int, radius: float = 40.0) -> Polygon:
    """A disc whose outline has `n` vertices, each nudged in and out (no vertex is redundant)."""
    a = np.linspace(0, 2 * np.pi, n, endpoint=False)
    r = radius + 0.5 * np.sin(a * 97) + 0.05 * np.cos(a * 1013)
    return Polygon(np.column_stack([50 + r * np.cos(a), 50 + r * np.sin(a)]))


def test_model_over_its_vertex_budget_is_simplified_first(monkeypatch):
    monkeypatch.setattr(model3d, "MODEL_VERTICES", 3000)
    monkeypatch.setattr(model3d, "MODEL_RING_VERTICES", 800)
    paper = wobbly_disc(4000).difference(Point(50, 50).buffer(10, 64))
    layers = (StackLayer("long", paper, "#336699", 0.0, 0.3), StackLayer("plain", box(0, 0, 100, 100), "#ffffff", 3.3, 0.3))
    stack = Stack(layers, 100, 100)
    tolerance, papers = model3d.model_tolerance(stack)
    assert tolerance > 0
    total, longest = model3d._counts(papers)
    assert total <= 3000 and longest <= 800
    scene = trimesh.load(io.BytesIO(model3d.write_glb(stack)), file_type="glb")
    got = scene_meshes(scene)["long"]
    assert got.is_watertight and got.is_volume
    assert len(got.vertices) <= 2 * 3000
    # the simplified paper is within the tolerance of the paper: its volume within a band
    band = paper.boundary.length * tolerance
    assert abs(got.volume / model3d.MM_TO_M**3 - paper.area * 0.3) <= band * 0.3
    # a stack within the budget is not touched
    assert model3d.model_tolerance(sample_stack())[0] == 0.0


def test_lightbox_of_many_layers_is_drawn_smaller_and_renders():
    many = tuple(
        StackLayer(f"l{k}", frame(2 + 2 * k), "#%02x8040" % (20 * k), z=3.3 * k, thickness=0.3) for k in range(12)
    )
    stack = Stack(many, W, H)
    scale = lightbox.panel_scale(stack, 600)
    assert round(W * scale) * round(H * scale) * len(many) <= lightbox.MAX_STACK_PIXELS * 1.01
    back, front, scale = views(stack, 20)
    # the deepest frame shows in the front view (12 sheets in front cast at most 6 shadows on it)
    inner = at(front, scale, 2 + 2 * 11 + 1, H / 2)
    assert inner.sum() > 0
    with pytest.raises(ValueError, match="at least one layer"):
        lightbox.render_lightbox(Stack((), W, H), 50)


# --- through the pipeline ------------------------------------------------------------------------------


def test_a_layered_build_writes_models_that_match_its_report(tmp_path):
    """`outputs: [glb, 3mf, lightbox]` of a layered scene with spacers: every layer and spacer
    a closed mesh at the depth and of the area the build's report gives, the same bytes twice."""
    from papercut_compiler.pipeline import compile_scene

    path = tmp_path / "stack.yaml"
    path.write_text(LAYERED.replace("version: 1\n", "version: 1\noutputs: [glb, 3mf, lightbox]\n"))
    build = compile_scene(path)
    assert {"stack.glb", "stack.3mf", "stack.lightbox.png"} <= set(build.files)
    report = json.loads(build.files["stack.json"])
    t = report["stack"]["paper_thickness_mm"]
    meshes = scene_meshes(trimesh.load(io.BytesIO(build.files["stack.glb"]), file_type="glb"))
    names = [layer["name"] for layer in report["layers"]]
    gaps = {pair[0] - 1: s["thickness_mm"] for s in report["spacers"] for pair in s["between_layers"]}
    assert set(names) <= set(meshes) and len(meshes) == len(names) + len(gaps)
    for layer in report["layers"]:
        mesh = meshes[layer["name"]]
        assert mesh.is_watertight and mesh.is_volume
        lo, hi = mesh.bounds / model3d.MM_TO_M
        assert [lo[2], hi[2]] == pytest.approx([-(layer["z_mm"] + t), -layer["z_mm"]], abs=1e-4)
        assert mesh.volume / model3d.MM_TO_M**3 == pytest.approx(layer["paper_area_mm2"] * t, rel=1e-5)
        assert [lo[0], lo[1], hi[0], hi[1]] == pytest.approx(layer["bounds_mm"], abs=2e-3)
    files = {pair[0] - 1: s["spacer"] for s in report["spacers"] for pair in s["between_layers"]}
    wanted = {f"spacer{k} (layers {i + 1}-{i + 2})" for i, k in files.items()}  # its file and place
    assert set(meshes) - set(names) == wanted
    spacers = sorted((m for name, m in meshes.items() if name not in names), key=lambda m: -m.bounds[1][2])
    for spacer, front in zip(spacers, sorted(gaps), strict=True):
        assert spacer.is_watertight and spacer.is_volume
        lo, hi = spacer.bounds / model3d.MM_TO_M
        # glued to the back of the layer in front, as thick as the gap
        z = report["layers"][front]["z_mm"]
        assert [lo[2], hi[2]] == pytest.approx([-(z + t + gaps[front]), -(z + t)], abs=1e-4)
    decode(build.files["stack.lightbox.png"])
    again = compile_scene(path)
    for name in ("stack.glb", "stack.3mf", "stack.lightbox.png"):
        assert again.files[name] == build.files[name], name


def test_lightbox_of_a_stack_lit_from_the_front_shows_that_view_first():
    import dataclasses

    back_lit = sample_stack()
    front_lit = dataclasses.replace(back_lit, light="front")
    b_left, b_right, _ = views(back_lit, 40)
    f_left, f_right, _ = views(front_lit, 40)
    assert np.array_equal(f_left, b_right) and np.array_equal(f_right, b_left)


_layer = st.tuples(
    st.floats(0, 40), st.floats(0, 30), st.floats(5, 80), st.floats(5, 60),  # a box of paper
    st.floats(0, 1),  # opacity
    st.sampled_from(["#000000", "#ffffff", "#1b1b1b", "#c8a040", "#2c3e9a"]),
    st.floats(0, 8),  # gap behind (0: touching)
    st.floats(0.05, 3),  # thickness
)


@settings(derandomize=True, max_examples=15, deadline=None)
@given(specs=st.lists(_layer, min_size=1, max_size=5), light=st.sampled_from(["back", "front"]))
def test_any_stack_renders_a_light_box(specs, light):
    """Any stack (touching sheets, clear and opaque paper, sheets that miss each other, an empty
    one): the light box is drawn, the bare panel white where no sheet has paper, the same
    bytes twice."""
    layers, z = [], 0.0
    for k, (x, y, w, h, opacity, color, gap, thickness) in enumerate(specs):
        paper = box(x, y, min(W, x + w), min(H, y + h)) if k != 3 else Polygon()
        layers.append(StackLayer(f"l{k}", paper, color, z, thickness, opacity))
        z += thickness + gap
    stack = Stack(tuple(layers), W, H, light)
    png = lightbox.render_lightbox(stack, 20)
    assert png == lightbox.render_lightbox(stack, 20)
    back, front, scale = views(stack, 20)
    if light == "front":
        back, front = front, back
    covered = shapely.union_all([layer.paper for layer in layers])
    corner = (W - 0.5, H - 0.5)
    if not covered.buffer(2).contains(Point(corner)):
        assert at(back, scale, *corner).min() >= 240


def test_srgb_table_gives_the_formulas_bytes():
    """The sRGB bytes through the table are the transfer function's: at every step of the
    table and the float32 on either side of it, and on a dense sweep past both ends."""
    _, step = lightbox._srgb_table()
    edges = step[np.isfinite(step)]
    assert edges.size == 255  # one step per byte past 0
    near = np.concatenate([edges, np.nextafter(edges, np.float32(0)), np.nextafter(edges, np.float32(2))])
    sweep = np.linspace(-0.5, 1.5, 200_001, dtype=np.float32)
    for x in (near, sweep, np.float32([0.0, -0.0, 1.0, 0.0031308, 1e-30])):
        assert np.array_equal(lightbox._srgb8(x), lightbox._srgb8_formula(x))


def _backlit_by_formula(stack: Stack, masks: list, scale: float) -> np.ndarray:
    """The lit-from-behind view as its docstring states it, one whole-image formula a layer."""
    h, w = masks[0].shape
    view = np.empty((h, w, 3), np.float32)
    view[:] = lightbox.PANEL
    for layer, mask, gap in reversed(list(zip(stack.layers, masks, lightbox._gaps(stack), strict=True))):
        lit = lightbox._soft(view, gap, scale)
        m = mask[:, :, None]
        view = m * (lit * lightbox._glow(layer.color, layer.opacity)) + (1 - m) * view
    luminance = view @ np.asarray([0.2126, 0.7152, 0.0722], np.float32)
    bright = float(np.percentile(luminance[np.max(masks, axis=0) > 0.5], 90))
    gain = -math.log(1 - lightbox.EXPOSURE_TARGET) / bright
    g = np.float32(min(max(gain, lightbox.EXPOSURE_RANGE[0]), lightbox.EXPOSURE_RANGE[1]))
    return (1 - np.exp(-g * view)) / (1 - np.exp(-g))


def _frontlit_by_formula(stack: Stack, masks: list, scale: float) -> np.ndarray:
    h, w = masks[0].shape
    layers = stack.layers
    back_z = layers[-1].z + layers[-1].thickness + lightbox._gaps(stack)[-1]
    surfaces = [(layer.z, layer.color, mask) for layer, mask in zip(layers, masks, strict=True)]
    surfaces.append((back_z, lightbox.BOX_BACK, np.ones((h, w), np.float32)))
    view = np.zeros((h, w, 3), np.float32)
    seen = np.ones((h, w), np.float32)
    for j, (z, color, mask) in enumerate(surfaces):
        share = seen * mask
        if not share.any():
            continue
        light = np.full((h, w), lightbox.FRONT_LIGHT, np.float32)
        for k in range(max(0, j - lightbox.MAX_SHADOW_CASTERS), j):
            depth = z - (layers[k].z + layers[k].thickness)
            light *= 1 - lightbox.FRONT_SHADOW * lightbox._soft(masks[k], depth, scale)
        view += (share * light)[:, :, None] * np.asarray(lightbox.linear_rgb(color), np.float32)
        seen = seen * (1 - mask)
    return view


def test_views_are_their_formulas_exactly():
    """Both views equal, to the bit, the plain whole-image formulas they are computed faster
    than (edge pixels only, in place, shadows shared), on a stack with repeated spacer frames
    (the same paper at a regular spacing), a MultiPolygon and more layers than shadow casters."""
    base = sample_stack()
    spacer = frame(4)
    layers = []
    z = 0.0
    for k, layer in enumerate(base.layers * 2):
        layers.append(StackLayer(f"{layer.name}{k}", layer.paper, layer.color, z, 0.3, layer.opacity))
        layers.append(StackLayer(f"spacer{k}", spacer, "#c9bfae", z + 0.3, 2.0, 1.0))
        z += 2.3
    stack = Stack(tuple(layers), W, H)
    scale = lightbox.panel_scale(stack, 40)
    size = (round(W * scale), round(H * scale))
    masks = lightbox.masks_of(stack, size, scale)
    for layer, mask in zip(stack.layers, masks, strict=True):
        assert np.array_equal(mask, lightbox.coverage(layer.paper, size, scale, H))
    assert np.array_equal(lightbox.backlit(stack, masks, scale), _backlit_by_formula(stack, masks, scale))
    assert np.array_equal(lightbox.frontlit(stack, masks, scale), _frontlit_by_formula(stack, masks, scale))
