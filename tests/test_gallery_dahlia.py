"""The dahlia of Figure 6 (issue 13): its petals distinct, not blobs.

Two image options make it: `value: min` (for an orange flower, its blue channel, where the
shading between petals shows; the maximum, its red, is nearly flat over them), and `upsample`
(the photograph read at a multiple of its resolution, so that gaps two or three of its pixels
wide survive the closes that a blade's width makes four of its pixels wide). Each is checked
on a small constructed image, and the two scenes against the old ones' counts of petals.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pytest
import shapely
from conftest import SCENES
from PIL import Image

from papercut_compiler.errors import SceneError
from papercut_compiler.image.threshold import value
from papercut_compiler.pipeline import check_scene, evaluate_scene


def test_value_min_is_the_darkest_channel():
    rgb = np.array([[[250, 160, 90], [10, 200, 30]]], dtype=np.uint8)
    assert value(rgb, "min").tolist() == [[90.0, 10.0]]
    assert value(rgb, "max").tolist() == [[250.0, 200.0]]


def _slotted(tmp_path, upsample: int, extra: str = ""):
    """A 60 x 60 px grey square (paper) on white, with a light slot 3 px (1.1 mm) wide in it; 0.375 mm
    pixels and min_hole 0.6 mm, as the dahlia has, so the blade's close is 4 px wide."""
    img = np.full((60, 60, 3), 255, np.uint8)
    img[10:50, 10:50] = 60
    img[14:46, 29:32] = 200  # the slot, inside the square
    Image.fromarray(img).save(tmp_path / "slot.png")
    scene = tmp_path / f"slot{upsample}.yaml"
    scene.write_text(
        textwrap.dedent(f"""\
        version: 1
        name: slot
        sheet: {{width: 40mm, height: 40mm, margin: 2mm}}
        material: {{min_bridge: 0.5mm, min_hole: 0.6mm}}
        nodes:
          photo:
            kind: image
            src: slot.png
            at: [5, 5]
            width: 22.5mm
            close: 1px
            upsample: {upsample}
            layers: [{{kind: threshold, interval: [0, 127]}}]
            {extra}
        design: photo
        """)
    )
    loaded, graph = check_scene(scene)
    return evaluate_scene(loaded, graph)[0]


def test_upsampling_keeps_a_gap_the_blades_close_fills(tmp_path):
    """A 1.1 mm slot, wider than min_hole, is filled at the photograph's resolution (the close
    is 4 of its pixels, 1.5 mm) and kept at three times it (7 pixels of 0.125 mm)."""
    flat = _slotted(tmp_path, 1)
    fine = _slotted(tmp_path, 3)
    assert len(flat.polygon.interiors) == 0  # the slot closed
    (slot,) = fine.polygon.interiors
    x0, y0, x1, y1 = shapely.Polygon(slot).bounds
    assert 0.8 < x1 - x0 < 1.4 and 10 < y1 - y0 < 12.5  # the slot's 1.1 x 12 mm, on the sheet
    # the paper is the square, 10..50 px of the 60 px image: 8.75..23.75 mm on the sheet
    assert fine.polygon.exterior.bounds == pytest.approx((8.75, 8.75, 23.75, 23.75), abs=0.3)


def test_px_lengths_are_the_photographs_pixels_when_upsampled(tmp_path):
    """`smoothing: 1px` and a 2 px blur mean the same millimetres at any upsample: the traced
    square's area agrees within a pixel's strip along its outline."""
    a = _slotted(tmp_path, 1, "blur: 2px")
    b = _slotted(tmp_path, 2, "blur: 2px")
    outline = 4 * 15.0  # mm around the 15 mm square
    assert abs(a.polygon.area - b.polygon.area) < 0.375 * outline


def test_upsample_over_the_pixel_limit_is_refused_at_its_field(tmp_path):
    img = np.zeros((2100, 2100, 3), np.uint8)
    Image.fromarray(img).save(tmp_path / "big.png")
    scene = tmp_path / "big.yaml"
    scene.write_text(
        "version: 1\nname: big\nsheet: {width: 100mm, height: 100mm}\nnodes:\n"
        "  photo: {kind: image, src: big.png, at: [0, 0], width: 90mm, upsample: 4}\n"
        "design: photo\n"
    )
    with pytest.raises(SceneError) as err:
        check_scene(scene)
    (d,) = err.value.diagnostics
    assert "upsample: 4 x makes 8400 x 8400" in d.message and d.position.line == 5


@pytest.fixture(scope="module")
def dahlias():
    out = {}
    for name in ("flower_positive", "flower_negative"):
        loaded, graph = check_scene(SCENES / f"{name}.yaml")
        out[name] = evaluate_scene(loaded, graph)[0]
    return out


def test_the_dahlia_shows_its_petals(dahlias):
    """The old scenes (value max, no upsample) cut 17 holes in the positive, one of them
    3,232 mm² of the flower's 8,254 (the lit petals as one blob), and 43 in the negative, the
    largest 495 mm². The photograph has some 150 petals; now the positive cuts the lit rims of
    the petals, and the negative their shaded cups, in many more and smaller holes."""
    pos = dahlias["flower_positive"].polygon
    neg = dahlias["flower_negative"].polygon
    assert len(pos.interiors) >= 45
    assert len(neg.interiors) >= 55
    for poly in (pos, neg):
        flower = shapely.Polygon(poly.exterior).area
        assert max(shapely.Polygon(r).area for r in poly.interiors) < flower / 15


def test_a_web_whose_side_meets_the_other_hole_at_a_point_is_placed():
    """A variant of the negative dahlia (DoG threshold 1) crashed the repair: two holes whose
    side met the other's band only at a point, which line_merge dropped. Here a triangle's tip
    lies on the band's edge."""
    from shapely.geometry import box

    from papercut_compiler.manufacture.rules import _web_place

    b, limit, d = box(0, 0, 1, 1), 0.5, 0.2
    y = 1 + (d + 0.01 * limit)
    a = shapely.Polygon([(0.5, y), (1.0, y + 1), (0.0, y + 1)])
    assert shapely.intersection(a.exterior, shapely.buffer(b, d + 0.01 * limit, quad_segs=4)).geom_type == "Point"
    at, bbox = _web_place(a, b, d, limit)
    assert at == pytest.approx((0.5, 1.1025)) and bbox == pytest.approx((0.5, 1.0, 0.5, y))
