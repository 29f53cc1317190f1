"""Each step of Section 3.1 and the clean-up/vectorisation of 3.2, on real images."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import ndimage
from skimage import data

from papercut_compiler.image import StepError
from papercut_compiler.image.cleanup import close_twice
from papercut_compiler.image.coords import polygon_mask, rect_mask, to_pixels
from papercut_compiler.image.edges import canny, difference_of_gaussians
from papercut_compiler.image.foreground import grabcut, scissors
from papercut_compiler.image.source import read_image
from papercut_compiler.image.thicken import CROSS
from papercut_compiler.image.threshold import Layer, blur, multilayer_threshold, threshold, value
from papercut_compiler.image.vectorize import Placement, vectorize


@pytest.fixture(scope="module")
def astronaut():
    return data.astronaut()


@pytest.fixture(scope="module")
def camera():
    return data.camera()


def test_value_is_max_of_rgb_by_default_or_luminance(astronaut):
    v = value(astronaut)
    assert np.array_equal(v, astronaut.max(axis=2))
    lum = value(astronaut, "luminance")
    r, g, b = (astronaut[..., i].astype(float) for i in range(3))
    assert np.allclose(lum, 0.299 * r + 0.587 * g + 0.114 * b, atol=1e-3)
    assert (lum <= v + 1e-3).all()


def test_blur_removes_high_frequencies(camera):
    soft = blur(camera, 2.0)
    assert (
        np.abs(np.diff(soft, axis=1)).mean()
        < 0.5 * np.abs(np.diff(camera.astype(float), axis=1)).mean()
    )
    assert abs(soft.mean() - camera.mean()) < 1.0
    assert np.array_equal(blur(camera, 0), camera.astype(np.float32))


def test_threshold_interval_and_empty_interval(camera):
    paper = threshold(camera, 0, 60)
    assert paper.any() and (camera[paper] <= 60).all() and (camera[~paper] > 60).all()
    with pytest.raises(StepError, match="empty") as err:
        threshold(camera, 100, 50, "interval")
    assert err.value.loc == ("interval",)


def test_regions_in_pixels_and_percentages(camera):
    shape = camera.shape
    assert to_pixels("50%", 512) == 256 and to_pixels("12px", 512) == 12 and to_pixels(7, 512) == 7
    a = rect_mask(["25%", "0%", "50%", "100%"], shape)
    b = rect_mask([128, 0, 256, 512], shape)
    assert np.array_equal(a, b) and a.sum() == 128 * 512
    tri = polygon_mask([[0, 0], [512, 0], [0, 512]], shape)
    assert abs(tri.sum() - 512 * 512 / 2) < 600
    with pytest.raises(StepError, match="leaves") as err:
        rect_mask([0, 0, "120%", 10], shape, "layers", 1, "rect")
    assert err.value.loc == ("layers", 1, "rect")
    with pytest.raises(StepError, match="leaves"):
        polygon_mask([[0, 0], [600, 0], [0, 10]], shape)


def test_layers_merge_in_order_inside_their_regions(camera):
    shape = camera.shape
    dark = threshold(camera, 0, 60)
    mid = threshold(camera, 0, 140)
    top = rect_mask([0, 0, "100%", "50%"], shape)
    merged = multilayer_threshold([Layer(dark), Layer(mid, top, "or")], shape)
    assert np.array_equal(merged, dark | (mid & top))
    anded = multilayer_threshold([Layer(mid), Layer(dark, top, "and")], shape)
    assert np.array_equal(anded[top], (mid & dark)[top]) and np.array_equal(anded[~top], mid[~top])
    xored = multilayer_threshold([Layer(mid), Layer(dark, None, "xor")], shape)
    assert np.array_equal(xored, mid ^ dark)
    with pytest.raises(StepError, match="first layer"):
        multilayer_threshold([Layer(dark, None, "and")], shape)


def test_edge_layers_find_the_outlines(camera):
    edges = canny(camera.astype(float), 50, 150)
    assert 0.01 < edges.mean() < 0.2
    gy, gx = np.gradient(ndimage.gaussian_filter(camera.astype(float), 1.5))
    strong = np.hypot(gx, gy)
    assert strong[edges].mean() > 2 * strong.mean()  # edges sit where the image changes
    assert canny(camera.astype(float), 50, 150, width=3).sum() > 2 * edges.sum()
    dog = difference_of_gaussians(camera.astype(float), 1.0, 1.6, 2.0)
    assert 0.01 < dog.mean() < 0.4 and strong[dog].mean() > 2 * strong.mean()


def test_grabcut_rectangle_finds_the_astronaut(astronaut):
    fg = grabcut(astronaut, rect=(150, 20, 360, 330), iterations=3)
    assert fg[110, 220]  # her face
    assert not fg[5, 5] and not fg[500, 500]
    assert 0.05 < fg.mean() < 0.4


def test_grabcut_scribbles(astronaut):
    fg = grabcut(
        astronaut,
        paper=[[(200, 80), (240, 140)]],
        background=[[(20, 20), (20, 300)], [(480, 20), (480, 100)]],
        iterations=3,
    )
    assert fg[110, 220] and not fg[20, 20]


def test_grabcut_is_computed_once_for_the_same_photograph_and_hints(astronaut, monkeypatch):
    import cv2

    from papercut_compiler.image import foreground

    monkeypatch.setattr(foreground, "_GRABCUTS", {})
    calls = []
    real = cv2.grabCut
    monkeypatch.setattr(cv2, "grabCut", lambda *a: calls.append(1) or real(*a))
    rect = (150, 20, 360, 330)
    first = grabcut(astronaut, rect=rect, iterations=2)
    first[:] = False  # the caller's copy: changing it changes nothing kept
    again = grabcut(astronaut.copy(), rect=rect, iterations=2)
    assert len(calls) == 1
    monkeypatch.setattr(foreground, "_GRABCUTS", {})
    fresh = grabcut(astronaut, rect=rect, iterations=2)
    assert len(calls) == 2 and np.array_equal(again, fresh) and fresh.any()
    # another hint, or other pixels, is another GrabCut
    grabcut(astronaut, rect=(150, 20, 360, 331), iterations=2)
    grabcut(astronaut, rect=rect, iterations=3)
    other = astronaut.copy()
    other[0, 0] ^= 1
    grabcut(other, rect=rect, iterations=2)
    assert len(calls) == 5
    assert len(foreground._GRABCUTS) == 4


def test_intelligent_scissors_through_anchors(camera):
    rgb = np.dstack([camera] * 3)
    fg = scissors(rgb, [(230, 60), (340, 110), (330, 420), (170, 440), (150, 200)])
    assert fg[200, 250]  # the cameraman's coat
    assert not fg[30, 30] and 0.05 < fg.mean() < 0.6
    with pytest.raises(StepError, match="at least 3"):
        scissors(rgb, [(1, 1), (2, 2)])


def test_two_closes_fill_small_holes_and_keep_one_piece(camera):
    paper = np.zeros((60, 60), bool)
    paper[10:50, 10:50] = True
    paper[20, 20] = paper[30, 31] = paper[40, 40:42] = False  # pin holes
    paper[25:35, 5:10] = False
    closed = close_twice(paper, 3)
    assert closed[20, 20] and closed[30, 31] and closed[40, 41]
    assert ndimage.label(closed, structure=CROSS)[1] == 1 and not (paper & ~closed).any()
    allowed = np.ones_like(paper)
    allowed[30, 31] = False
    assert not close_twice(paper, 3, allowed)[30, 31]


def test_reading_images(tmp_path):
    from PIL import Image

    Image.fromarray(data.coffee()).save(tmp_path / "coffee.jpg", quality=90)
    rgb = read_image(tmp_path / "coffee.jpg", 10**7)
    assert rgb.shape == (400, 600, 3) and rgb.dtype == np.uint8
    with pytest.raises(StepError, match="over the limit") as err:
        read_image(tmp_path / "coffee.jpg", 1000)
    assert err.value.loc == ("src",)
    (tmp_path / "bad.png").write_bytes(b"not an image")
    with pytest.raises(StepError, match="cannot read"):
        read_image(tmp_path / "bad.png", 10**7)
    rgba = np.zeros((4, 4, 4), np.uint8)
    Image.fromarray(rgba, "RGBA").save(tmp_path / "clear.png")
    assert (read_image(tmp_path / "clear.png", 100) == 255).all()  # transparent reads as white


def test_reading_an_image_again_gives_a_copy_of_its_pixels(tmp_path):
    """A photograph read again comes from the memory of decoded images: the same pixels, a
    new array each time, its pixel limit checked again; a file rewritten is decoded anew."""
    from PIL import Image

    path = tmp_path / "coffee.png"
    Image.fromarray(data.coffee()).save(path)
    first = read_image(path, 10**7)
    second = read_image(path, 10**7)
    assert np.array_equal(first, second) and first is not second
    second[:] = 0  # a caller's change to its copy is not seen by the next read
    assert np.array_equal(read_image(path, 10**7), first)
    kept, first[:] = first.copy(), 1  # nor a change to the array the decoding returned
    assert np.array_equal(read_image(path, 10**7), kept)
    first = kept
    with pytest.raises(StepError, match="has 600 x 400 = 240000 pixels, over the limit of 1000"):
        read_image(path, 1000)
    Image.fromarray(255 - data.coffee()).save(path)
    assert np.array_equal(read_image(path, 10**7), 255 - first)


def _blended(rgba: np.ndarray) -> np.ndarray:
    """RGBA over white, in floats: what read_image returns for any image."""
    f = rgba.astype(np.float32)
    alpha = f[..., 3:4] / 255.0
    return np.clip(np.rint(f[..., :3] * alpha + 255.0 * (1.0 - alpha)), 0, 255).astype(np.uint8)


@pytest.mark.parametrize("mode", ["RGB", "L", "RGBA opaque", "RGBA", "P"])
def test_read_image_is_the_image_over_white(tmp_path, astronaut, mode):
    from PIL import Image

    rgba = np.dstack([astronaut, np.full(astronaut.shape[:2], 255, np.uint8)])
    if mode == "RGBA":
        rgba[..., 3] = (np.arange(rgba.shape[1]) % 256).astype(np.uint8)[None, :]
    image = Image.fromarray(rgba, "RGBA")
    image = image if mode.startswith("RGBA") else image.convert(mode)
    image.save(tmp_path / "x.png")
    with Image.open(tmp_path / "x.png") as im:
        expected = _blended(np.asarray(im.convert("RGBA")))
    got = read_image(tmp_path / "x.png", 10**7)
    assert got.dtype == np.uint8 and got.flags.c_contiguous
    assert np.array_equal(got, expected)


@pytest.mark.parametrize("mode", ["max", "min", "luminance"])
def test_value_of_bytes_is_the_value_of_their_floats(astronaut, mode):
    got = value(astronaut, mode)
    assert got.dtype == np.float32
    assert np.array_equal(got, value(astronaut.astype(np.float32), mode))


def test_vectorize_is_smooth_subpixel_and_in_mm():
    yy, xx = np.mgrid[0:80, 0:100]
    disc = (yy - 40) ** 2 + (xx - 50) ** 2 < 30**2
    disc[35:45, 45:55] = False
    place = Placement(10.0, 20.0, 0.5, 80)
    shape = vectorize(disc, place, tolerance=0.02)
    assert shape.geom_type == "Polygon" and len(shape.interiors) == 1
    x0, y0, x1, y1 = shape.bounds
    assert (
        abs((x0 + x1) / 2 - (10 + 50.5 * 0.5)) < 0.3
        and abs((y0 + y1) / 2 - (20 + (80 - 40.5) * 0.5)) < 0.3
    )
    assert abs(shape.area - disc.sum() * 0.25) < 0.02 * disc.sum() * 0.25
    ring = np.asarray(shape.exterior.coords)
    seg = np.diff(ring, axis=0)
    axis_aligned = np.mean((np.abs(seg[:, 0]) < 1e-9) | (np.abs(seg[:, 1]) < 1e-9))
    assert axis_aligned < 0.1  # no pixel staircase
    r = np.hypot(ring[:, 0] - (10 + 50.5 * 0.5), ring[:, 1] - (20 + 39.5 * 0.5))
    assert r.std() < 0.1  # a circle, not a staircase around one


def test_widen_thin_makes_bridges_the_blade_can_leave():
    from papercut_compiler.image.cleanup import widen_thin

    paper = np.zeros((40, 60), bool)
    paper[5:35, 5:20] = paper[5:35, 40:55] = True
    paper[20, 20:40] = True  # a one-pixel bridge of Section 3.2
    wide = widen_thin(paper, 5)
    assert not (paper & ~wide).any() and ndimage.label(wide, structure=CROSS)[1] == 1
    assert wide[18:23, 22:38].all()  # the bridge is now at least 5 px across
    assert not wide[5:15, 25:35].any()  # nothing grows far from it
    allowed = np.ones_like(paper)
    allowed[21:, :] = False
    assert not (widen_thin(paper, 5, allowed) & ~allowed & ~paper).any()


def test_reading_an_image_holds_no_copy_of_its_file(tmp_path):
    """The memory of decoded images is keyed by a digest of the file read a block at a time:
    a small image followed by 24 MB of other data (a decoder stops at the image's end) is
    read without the file's bytes in memory, once or twice."""
    import tracemalloc

    from PIL import Image

    path = tmp_path / "padded.png"
    Image.fromarray(data.coffee()[:40, :60]).save(path)
    with path.open("ab") as f:
        f.write(bytes(24_000_000))
    tracemalloc.start()
    try:
        for _ in range(2):  # decoded, then from the memory of decoded images
            rgb = read_image(path, 10**7)
        peak = tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()
    assert np.array_equal(rgb, data.coffee()[:40, :60])
    assert peak < 4_000_000
