"""The 3D model of a layered scene: each layer's paper extruded to its thickness at its depth.

Each layer becomes one closed manifold (manifold3d: a CrossSection from the paper's polygon
rings, filled even-odd, extruded), then one file holds them all, one mesh per layer, coloured
by a material of the layer's colour:

- `write_glb(stack)`: binary glTF 2.0, written here (a JSON chunk and a BIN chunk, each padded
  to 4 bytes; positions and indices in their own buffer views; POSITION accessors with min and
  max). glTF is in metres with y up and the viewer on +z: a vertex is the sheet's (x, y) in mm
  times 0.001, and z is minus the depth (the front layer nearest the viewer). The project's
  sheet frame is y up already (regions.py), so y is not flipped. No normals are written: glTF
  viewers shade a mesh without them flat, which is what a sheet of paper looks like.
- `write_3mf(stack)`: 3MF (a zip of [Content_Types].xml, _rels/.rels and 3D/3dmodel.model) in
  millimetres, z up from the back layer's back face (as it would lie on a printer's bed), each
  layer an object with a base material of its colour. Zip entries carry a fixed date, so the
  same stack gives the same bytes.

Both are the same proper rotation of the stack (no mirror), so triangles keep manifold3d's
counter-clockwise-outward winding.
"""

from __future__ import annotations

import json
import struct
from dataclasses import dataclass
from typing import TYPE_CHECKING

if TYPE_CHECKING:
    import numpy as np
    from shapely.geometry.base import BaseGeometry

    from .stack import Stack, StackLayer

MM_TO_M = 0.001
"""glTF's unit is the metre; the stack is in millimetres."""
ZIP_DATE = (1980, 1, 1, 0, 0, 0)
"""The date of every 3MF zip entry (the earliest a zip holds), so that bytes do not depend on
when the file was written."""

_GLB_MAGIC = 0x46546C67  # "glTF"
_CHUNK_JSON = 0x4E4F534A  # "JSON"
_CHUNK_BIN = 0x004E4942  # "BIN\0"
_FLOAT = 5126
_UINT32 = 5125
_ARRAY_BUFFER = 34962
_ELEMENT_ARRAY_BUFFER = 34963


@dataclass(frozen=True)
class LayerMesh:
    """One layer's closed mesh in the stack's frame: mm, x right, y up, z the depth backwards
    (the front face of the layer at z = layer.z). `triangles` wind counter-clockwise seen from
    outside in a right-handed frame with z towards the viewer, which is the frame the writers
    use (they negate z)."""

    name: str
    color: str
    vertices: np.ndarray  # (n, 3) float64
    triangles: np.ndarray  # (m, 3) uint32


def rings(paper: BaseGeometry) -> list[np.ndarray]:
    """Every ring (exterior and interiors) of the paper's polygons as (n, 2) float64 arrays,
    without the repeated closing point."""
    import numpy as np

    from ..regions import polygons_of

    out = []
    for poly in polygons_of(paper):
        for ring in (poly.exterior, *poly.interiors):
            xy = np.asarray(ring.coords, dtype=np.float64)[:-1, :2]
            if len(xy) >= 3:
                out.append(np.ascontiguousarray(xy))
    return out


MODEL_VERTICES = 120_000
"""Outline vertices of the whole model at most, and MODEL_RING_VERTICES of one ring: the
triangulation of one long ring grows with the square of its length (a 32k-vertex ring takes
1 s). A stack over either is simplified for the model (every layer with one tolerance, the
least of 0.01 mm times a power of 4 that fits) before anything is extruded; the cut files are
not affected."""
MODEL_RING_VERTICES = 25_000
FIRST_TOLERANCE = 0.01
"""The first simplification tolerance tried (mm)."""


def _counts(papers: list) -> tuple[int, int]:
    """(vertices of all rings, vertices of the longest ring) of the papers."""
    from ..regions import polygons_of

    total, longest = 0, 0
    for paper in papers:
        for poly in polygons_of(paper):
            for ring in (poly.exterior, *poly.interiors):
                n = len(ring.coords) - 1
                total += n
                longest = max(longest, n)
    return total, longest


def model_tolerance(stack: Stack) -> tuple[float, list]:
    """(tolerance, papers): the simplification the model needs (0.0 and the layers' own paper
    when the stack fits MODEL_VERTICES and MODEL_RING_VERTICES)."""
    import shapely

    papers = [layer.paper for layer in stack.layers]
    tolerance = 0.0
    while True:
        total, longest = _counts(papers)
        if total <= MODEL_VERTICES and longest <= MODEL_RING_VERTICES:
            return tolerance, papers
        tolerance = FIRST_TOLERANCE if tolerance == 0 else tolerance * 4
        papers = [
            shapely.make_valid(shapely.simplify(layer.paper, tolerance, preserve_topology=True))
            for layer in stack.layers
        ]
        if tolerance > 1e6:  # pragma: no cover - a polygon simplifies to a few vertices long before
            raise ValueError("the stack cannot be simplified to the model's vertex budget")


def layer_mesh(layer: StackLayer) -> LayerMesh:
    """The layer's paper extruded from its front face (z = layer.z) to its back face."""
    import manifold3d
    import numpy as np

    if not layer.thickness > 0:
        raise ValueError(f"layer {layer.name!r}: thickness must be positive, not {layer.thickness!r}")
    contours = rings(layer.paper)
    section = manifold3d.CrossSection(contours, manifold3d.FillRule.EvenOdd)
    solid = manifold3d.Manifold.extrude(section, layer.thickness)
    mesh = solid.to_mesh()
    verts = np.asarray(mesh.vert_properties, dtype=np.float64)[:, :3].copy()
    tris = np.asarray(mesh.tri_verts, dtype=np.uint32).reshape(-1, 3)
    # manifold's frame has z towards the viewer: the extrusion's top (z = thickness) is the
    # front face at depth layer.z, its bottom (z = 0) the back face. An extrusion has only these
    # two levels; each is set exactly (manifold's vertices are float32).
    front = verts[:, 2] > layer.thickness / 2
    verts[:, 2] = np.where(front, layer.z, layer.z + layer.thickness)
    return LayerMesh(layer.name, layer.color, verts, tris)


def stack_meshes(stack: Stack) -> list[LayerMesh]:
    """Every layer's mesh, front to back (simplified first when the stack is over the model's
    vertex budget: model_tolerance)."""
    import dataclasses

    tolerance, papers = model_tolerance(stack)
    layers = stack.layers
    if tolerance:
        layers = tuple(dataclasses.replace(layer, paper=p) for layer, p in zip(layers, papers, strict=True))
    return [layer_mesh(layer) for layer in layers]


def _linear_rgba(color: str) -> list[float]:
    """'#rrggbb' -> glTF's baseColorFactor (linear RGB, alpha 1), rounded to 6 places."""
    from .lightbox import linear_rgb

    return [*(round(c, 6) for c in linear_rgb(color)), 1.0]


def _pad(data: bytes, fill: bytes) -> bytes:
    return data + fill * (-len(data) % 4)


def write_glb(stack: Stack) -> bytes:
    """The stack as binary glTF 2.0: one node, mesh and material per layer (see the module)."""
    import numpy as np

    meshes = stack_meshes(stack)
    bin_parts: list[bytes] = []
    offset = 0
    views: list[dict] = []
    accessors: list[dict] = []
    gl_meshes: list[dict] = []
    materials: list[dict] = []
    nodes: list[dict] = []
    for mesh in meshes:
        node: dict = {"name": mesh.name}
        if len(mesh.triangles):
            pos = np.empty((len(mesh.vertices), 3), np.float32)
            pos[:, 0] = mesh.vertices[:, 0] * MM_TO_M
            pos[:, 1] = mesh.vertices[:, 1] * MM_TO_M
            pos[:, 2] = -mesh.vertices[:, 2] * MM_TO_M
            pos += np.float32(0.0)  # no -0.0 in the buffer
            idx = np.ascontiguousarray(mesh.triangles, dtype="<u4")
            for data, target in ((pos.astype("<f4").tobytes(), _ARRAY_BUFFER), (idx.tobytes(), _ELEMENT_ARRAY_BUFFER)):
                views.append({"buffer": 0, "byteOffset": offset, "byteLength": len(data), "target": target})
                padded = _pad(data, b"\0")
                bin_parts.append(padded)
                offset += len(padded)
            accessors.append({
                "bufferView": len(views) - 2, "componentType": _FLOAT, "count": len(pos), "type": "VEC3",
                "min": [float(v) for v in pos.min(axis=0)], "max": [float(v) for v in pos.max(axis=0)],
            })
            accessors.append({
                "bufferView": len(views) - 1, "componentType": _UINT32, "count": int(idx.size), "type": "SCALAR",
            })
            materials.append({
                "name": mesh.name,
                "pbrMetallicRoughness": {
                    "baseColorFactor": _linear_rgba(mesh.color), "metallicFactor": 0.0, "roughnessFactor": 0.9,
                },
            })
            gl_meshes.append({
                "name": mesh.name,
                "primitives": [{
                    "attributes": {"POSITION": len(accessors) - 2}, "indices": len(accessors) - 1,
                    "material": len(materials) - 1, "mode": 4,
                }],
            })
            node["mesh"] = len(gl_meshes) - 1
        nodes.append(node)
    doc: dict = {
        "asset": {"version": "2.0", "generator": "papercut_compiler layers.model3d"},
        "scene": 0,
        "scenes": [{"name": "stack", "nodes": list(range(len(nodes)))}],
        "nodes": nodes,
    }
    if gl_meshes:
        doc.update(meshes=gl_meshes, materials=materials, accessors=accessors, bufferViews=views,
                   buffers=[{"byteLength": offset}])
    json_chunk = _pad(json.dumps(doc, separators=(",", ":"), ensure_ascii=True).encode("ascii"), b" ")
    bin_chunk = b"".join(bin_parts)
    out = [struct.pack("<II", len(json_chunk), _CHUNK_JSON), json_chunk]
    if bin_chunk:
        out += [struct.pack("<II", len(bin_chunk), _CHUNK_BIN), bin_chunk]
    body = b"".join(out)
    return struct.pack("<III", _GLB_MAGIC, 2, 12 + len(body)) + body


_CONTENT_TYPES = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Types xmlns="http://schemas.openxmlformats.org/package/2006/content-types">'
    '<Default Extension="rels" ContentType="application/vnd.openxmlformats-package.relationships+xml"/>'
    '<Default Extension="model" ContentType="application/vnd.ms-package.3dmanufacturing-3dmodel+xml"/>'
    "</Types>\n"
)
_RELS = (
    '<?xml version="1.0" encoding="UTF-8"?>\n'
    '<Relationships xmlns="http://schemas.openxmlformats.org/package/2006/relationships">'
    '<Relationship Target="/3D/3dmodel.model" Id="rel0" '
    'Type="http://schemas.microsoft.com/3dmanufacturing/2013/01/3dmodel"/>'
    "</Relationships>\n"
)


def _vertices_xml(xyz: np.ndarray) -> str:
    """<vertex/> elements, coordinates to 5 places (rounded first, so no -0.00000)."""
    import numpy as np

    rounded = np.round(xyz, 5) + 0.0
    return ('<vertex x="%.5f" y="%.5f" z="%.5f"/>\n' * len(rounded)) % tuple(rounded.ravel().tolist())


def model_xml(stack: Stack) -> str:
    """The 3D/3dmodel.model part: a base material per layer, an object per layer, all built."""
    from ..emit.svg import xml_text

    meshes = [m for m in stack_meshes(stack) if len(m.triangles)]
    top = max((float(m.vertices[:, 2].max()) for m in meshes), default=0.0)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        '<model unit="millimeter" xml:lang="en-US" '
        'xmlns="http://schemas.microsoft.com/3dmanufacturing/core/2015/02">',
        "<resources>",
        '<basematerials id="1">',
    ]
    for mesh in meshes:
        attr = xml_text(mesh.name).replace('"', "&quot;")
        lines.append(f'<base name="{attr}" displaycolor="{mesh.color.upper()}FF"/>')
    lines.append("</basematerials>")
    for k, mesh in enumerate(meshes):
        attr = xml_text(mesh.name).replace('"', "&quot;")
        lines.append(f'<object id="{k + 2}" type="model" name="{attr}" pid="1" pindex="{k}"><mesh><vertices>')
        xyz = mesh.vertices.copy()
        xyz[:, 2] = top - xyz[:, 2]
        lines.append(_vertices_xml(xyz))
        lines.append("</vertices><triangles>")
        lines.append(('<triangle v1="%d" v2="%d" v3="%d"/>\n' * len(mesh.triangles)) % tuple(mesh.triangles.ravel().tolist()))
        lines.append("</triangles></mesh></object>")
    lines.append("</resources>")
    lines.append("<build>" + "".join(f'<item objectid="{k + 2}"/>' for k in range(len(meshes))) + "</build>")
    lines.append("</model>")
    return "\n".join(lines) + "\n"


def write_3mf(stack: Stack) -> bytes:
    """The stack as a 3MF package (see the module)."""
    import io
    import zipfile

    parts = [
        ("[Content_Types].xml", _CONTENT_TYPES),
        ("_rels/.rels", _RELS),
        ("3D/3dmodel.model", model_xml(stack)),
    ]
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as archive:
        for name, text in parts:
            info = zipfile.ZipInfo(name, date_time=ZIP_DATE)
            info.compress_type = zipfile.ZIP_DEFLATED
            info.external_attr = 0o644 << 16
            info.create_system = 3
            archive.writestr(info, text.encode("utf-8"), compresslevel=6)
    return buf.getvalue()
