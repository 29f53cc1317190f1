"""The image steps' shortcuts give exactly what the library calls they replace gave.

Each shortcut is compared, pixel for pixel, with the call it stands in for, on seeded random
inputs (bounded: a few hundred small cases) and on the example photographs: a difference in a
single pixel would change a scene's cut."""

from __future__ import annotations

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from skimage import data, draw

from papercut_compiler.image.coords import polygon_mask, polygon_pixels
from papercut_compiler.image.threshold import value


def _skimage_polygon(xs: np.ndarray, ys: np.ndarray, shape: tuple[int, int]) -> np.ndarray:
    rr, cc = draw.polygon(ys, xs, shape)
    mask = np.zeros(shape, bool)
    mask[rr, cc] = True
    return mask


@st.composite
def polygons(draw_: st.DrawFn):
    """A small image and a polygon on it whose vertices fall on the awkward places: on pixel
    centres (vertices and edges through them), on pixel corners, at percentages of the size
    (inexact binary fractions), anywhere, and a little outside."""
    h = draw_(st.integers(1, 30))
    w = draw_(st.integers(1, 30))
    n = draw_(st.integers(3, 10))
    kind = draw_(st.sampled_from(["centres", "corners", "percent", "anywhere"]))
    if kind == "centres":
        xs = draw_(st.lists(st.integers(-1, w), min_size=n, max_size=n))
        ys = draw_(st.lists(st.integers(-1, h), min_size=n, max_size=n))
        return (h, w), np.array(xs, float), np.array(ys, float)
    if kind == "corners":
        xs = draw_(st.lists(st.integers(0, w), min_size=n, max_size=n))
        ys = draw_(st.lists(st.integers(0, h), min_size=n, max_size=n))
        return (h, w), np.array(xs, float) - 0.5, np.array(ys, float) - 0.5
    if kind == "percent":
        xs = draw_(st.lists(st.integers(0, 100), min_size=n, max_size=n))
        ys = draw_(st.lists(st.integers(0, 100), min_size=n, max_size=n))
        return (h, w), np.array(xs) * w / 100 - 0.5, np.array(ys) * h / 100 - 0.5
    coord = st.floats(-1.5, 31.5, allow_nan=False)
    xs = draw_(st.lists(coord, min_size=n, max_size=n))
    ys = draw_(st.lists(coord, min_size=n, max_size=n))
    return (h, w), np.array(xs), np.array(ys)


@settings(derandomize=True, max_examples=400, deadline=None)
@given(polygons())
def test_polygon_pixels_are_skimages(case):
    shape, xs, ys = case
    assert np.array_equal(polygon_pixels(xs, ys, shape), _skimage_polygon(xs, ys, shape))


def test_polygon_pixels_in_small_groups_and_passes(monkeypatch):
    """The same pixels when the (edge, row) pairs are taken a few at a time: groups of edges
    and passes of pairs split rows between them, and their crossings still add up."""
    from papercut_compiler.image import coords

    rng = np.random.default_rng(11)
    shape = (37, 41)
    xs, ys = rng.uniform(-0.5, 40.5, 25), rng.uniform(-0.5, 36.5, 25)
    want = _skimage_polygon(xs, ys, shape)
    monkeypatch.setattr(coords, "GROUP_PAIRS", 7)
    monkeypatch.setattr(coords, "PASS_FLOATS", 90)
    assert np.array_equal(polygon_pixels(xs, ys, shape), want) and want.any()


def test_polygon_pixels_on_a_photograph_sized_polygon():
    """The edges scene's polygon around the cup, at the coffee photograph's size, and a long
    zigzag whose edges each cross every row (the pairs are taken in several chunks)."""
    shape = (400, 600)
    cup = [(30, 0), (76, 0), (92, 30), (95, 62), (85, 92), (60, 100), (30, 100), (14, 85),
           (11, 60), (18, 35)]
    pct = [[f"{x}%", f"{y}%"] for x, y in cup]
    xs = np.array([x * 600 / 100 for x, _ in cup]) - 0.5
    ys = np.array([y * 400 / 100 for _, y in cup]) - 0.5
    assert np.array_equal(polygon_mask(pct, shape), _skimage_polygon(xs, ys, shape))
    rng = np.random.default_rng(7)
    zx = np.sort(rng.uniform(0, 599, 60))
    zy = np.where(np.arange(60) % 2 == 0, 0.25, 398.75)
    zs = polygon_pixels(zx, zy, shape)
    assert np.array_equal(zs, _skimage_polygon(zx, zy, shape)) and zs.any()


def test_value_min_and_max_are_numpys_reductions():
    """The channel min and max by two elementwise passes: the reduction's numbers, on the
    photographs and on blurred (float) pixels."""
    rng = np.random.default_rng(3)
    for rgb in (data.astronaut(), data.coffee(), data.chelsea()):
        floats = rgb.astype(np.float32) + rng.uniform(-0.5, 0.5, rgb.shape).astype(np.float32)
        for image in (rgb, floats):
            for mode, reduce in (("max", np.max), ("min", np.min)):
                got = value(image, mode)
                assert got.dtype == np.float32
                assert np.array_equal(got, reduce(image, axis=2).astype(np.float32))


def _photos():
    """The skimage photographs and the flower scenes' one, at their sizes and at sizes whose
    widths are no multiple of a vector's lanes."""
    import cv2

    from papercut_compiler.image.source import read_image

    dahlia = read_image(ROOT / "scenes" / "images" / "dahlia.jpg", 10**9)
    out = [data.astronaut(), data.coffee(), data.chelsea(), dahlia]
    out.append(cv2.resize(dahlia, (1280, 854), interpolation=cv2.INTER_CUBIC))
    out.append(cv2.resize(data.coffee(), (1021, 767), interpolation=cv2.INTER_AREA))
    return out


ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent


@st.composite
def windows(draw_: st.DrawFn):
    """A photograph, a foreground (an ellipse anywhere on it, or two), and blur settings."""
    photo = draw_(st.integers(0, 5))
    blobs = draw_(st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1), st.floats(0.02, 0.5),
                                     st.floats(0.02, 0.5)), min_size=1, max_size=2))
    sigma = draw_(st.sampled_from([0.3, 0.8, 1.0, 1.5, 2.0, 3.0, 3.5, 6.0, 12.0]))
    k = draw_(st.sampled_from([1.6, 2.0, 4.0]))
    width = draw_(st.sampled_from([1.0, 2.0, 3.0, 5.0]))
    return photo, blobs, sigma, k, width


@settings(derandomize=True, max_examples=60, deadline=None)
@given(windows())
def test_blurs_in_the_foregrounds_window_are_the_whole_images(case):
    """Blurring (three channels) and the difference of Gaussians (one) only in the window
    around the foreground give, at every foreground pixel, the whole image's floats and
    lines: the foreground scenes' values and DoG layers are unchanged by the shortcut."""
    from papercut_compiler.image.edges import difference_of_gaussians
    from papercut_compiler.image.threshold import blur

    photo, blobs, sigma, k, width = case
    rgb = _PHOTOS[photo]
    h, w = rgb.shape[:2]
    yy, xx = np.mgrid[0:h, 0:w]
    fg = np.zeros((h, w), bool)
    for cx, cy, rx, ry in blobs:
        fg |= ((xx - cx * w) / (rx * w)) ** 2 + ((yy - cy * h) / (ry * h)) ** 2 <= 1
    if not fg.any():
        fg[h // 2, w // 2] = True
    assert np.array_equal(blur(rgb, sigma, keep=fg)[fg], blur(rgb, sigma)[fg])
    one = value(rgb, "min")
    whole = difference_of_gaussians(one, sigma, k, 3.0, width)
    assert np.array_equal(difference_of_gaussians(one, sigma, k, 3.0, width, keep=fg)[fg], whole[fg])


def test_blurs_around_nothing_keep_nothing():
    """A layer's region that misses the foreground: no window, no lines, the image as it is."""
    from papercut_compiler.image.edges import difference_of_gaussians
    from papercut_compiler.image.threshold import blur

    rgb = data.coffee()
    none = np.zeros(rgb.shape[:2], bool)
    assert not difference_of_gaussians(value(rgb), 2.0, keep=none).any()
    assert np.array_equal(blur(rgb, 2.0, keep=none), rgb.astype(np.float32))


_PHOTOS = _photos()


@settings(derandomize=True, max_examples=80, deadline=None)
@given(st.integers(1, 60), st.integers(1, 60), st.floats(0.2, 0.8), st.integers(0, 12),
       st.integers(0, 2**32 - 1))
def test_specks_dropped_from_one_labelling_label_as_a_second_would(h, w, p, below, seed):
    """Dropping the small components and renumbering the survivors gives the labels (and the
    count) that labelling the remaining paper again gives: the connectivity step's components
    and their order are unchanged."""
    from scipy import ndimage

    from papercut_compiler.image.connect import _labelled_without_specks, drop_specks
    from papercut_compiler.image.thicken import CROSS

    paper = np.random.default_rng(seed).random((h, w)) < p
    labels, n = _labelled_without_specks(paper, below)
    sizes = np.bincount(ndimage.label(paper, structure=CROSS)[0].ravel())
    kept = np.isin(ndimage.label(paper, structure=CROSS)[0], np.flatnonzero(sizes >= below))
    kept &= paper
    again, m = ndimage.label(kept, structure=CROSS)
    assert n == m and np.array_equal(labels, again)
    assert np.array_equal(drop_specks(paper, below), kept)


@settings(derandomize=True, max_examples=60, deadline=None)
@given(st.integers(8, 60), st.integers(8, 60), st.sampled_from([2, 3, 5]), st.integers(0, 2**32 - 1))
def test_close_twice_keeps_the_components_that_hold_paper(h, w, size, seed):
    """The closes' result keeps exactly the 4-connected components of the closed paper that
    hold some of the original paper (what np.isin of their labels kept)."""
    import cv2
    from scipy import ndimage

    from papercut_compiler.image.cleanup import close_twice
    from papercut_compiler.image.thicken import CROSS

    rng = np.random.default_rng(seed)
    noise = cv2.GaussianBlur(rng.random((h, w)).astype(np.float32), (0, 0), 1.5)
    paper = noise < np.quantile(noise, 0.3)
    allowed = rng.random((h, w)) < 0.9
    kernel = cv2.getStructuringElement(cv2.MORPH_ELLIPSE, (size, size))
    out = paper.astype(np.uint8)
    for _ in range(2):
        out = cv2.morphologyEx(out, cv2.MORPH_CLOSE, kernel, borderType=cv2.BORDER_REPLICATE)
    closed = ((out > 0) & allowed) | paper
    labels, _ = ndimage.label(closed, structure=CROSS)
    held = np.unique(labels[paper])
    assert np.array_equal(close_twice(paper, size, allowed), np.isin(labels, held[held > 0]))


@settings(derandomize=True, max_examples=120, deadline=None)
@given(st.integers(1, 90), st.integers(1, 90), st.floats(0.1, 0.9), st.booleans(),
       st.integers(0, 2**32 - 1))
def test_label4_labels_as_scipy_does(h, w, p, smooth, seed):
    """OpenCV's labels are scipy.ndimage.label's with the 4-connected cross: the same
    numbers, in the same order (the connectivity step's order of components rests on it)."""
    import cv2
    from scipy import ndimage

    from papercut_compiler.image.labels import label4
    from papercut_compiler.image.thicken import CROSS

    noise = np.random.default_rng(seed).random((h, w)).astype(np.float32)
    if smooth:
        noise = cv2.GaussianBlur(noise, (0, 0), 1.5)
    mask = noise < np.quantile(noise, p)
    want, n = ndimage.label(mask, structure=CROSS)
    got, m = label4(mask)
    assert m == n and got.dtype == np.int32 and np.array_equal(got, want)
    assert np.array_equal(CROSS, ndimage.generate_binary_structure(2, 1))


def test_label4_on_photograph_sized_masks():
    """At the flower scenes' size, where OpenCV labels in parallel stripes."""
    from scipy import ndimage

    from papercut_compiler.image.labels import label4
    from papercut_compiler.image.thicken import CROSS

    for photo in _PHOTOS:
        for level in (60, 128, 200):
            mask = value(photo, "min") < level
            want, n = ndimage.label(mask, structure=CROSS)
            got, m = label4(mask)
            assert m == n and np.array_equal(got, want)
    assert label4(np.zeros((0, 5), bool))[1] == 0 and label4(np.zeros((3, 4), bool))[1] == 0


@settings(derandomize=True, max_examples=120, deadline=None)
@given(st.integers(1, 300), st.floats(0.05, 8.0), st.integers(0, 2**32 - 1))
def test_correlate_nearest_is_scipys_correlate1d(n, sigma, seed):
    """The outline smoothing's Gaussian, as vectorize builds it, on rings of points: the same
    floats as scipy.ndimage.correlate1d with mode nearest, short rings included."""
    from scipy import ndimage

    from papercut_compiler.image.smooth1d import correlate_nearest

    radius = int(4.0 * sigma + 0.5)
    x = np.arange(-radius, radius + 1)
    w = np.exp(-0.5 * (x / sigma) ** 2)
    w /= w.sum()
    pts = np.random.default_rng(seed).uniform(-2000, 2000, (n, 2))
    assert np.array_equal(correlate_nearest(pts, w), ndimage.correlate1d(pts, w, axis=0, mode="nearest"))


def test_an_image_scene_builds_without_scipy(tmp_path):
    """An image scene's build (GrabCut, blur, DoG, connect, closes, trace with smoothing)
    imports no scipy: scipy.ndimage alone is about 0.3 s of CPU a cold build would pay."""
    import subprocess
    import sys

    code = (
        "import sys\n"
        "from pathlib import Path\n"
        "from papercut_compiler.pipeline import compile_scene\n"
        f"compile_scene(Path({str(ROOT / 'scenes' / 'edges.yaml')!r}))\n"
        "print(sorted(m for m in sys.modules if m == 'scipy' or m.startswith('scipy.'))[:5])\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "[]", out.stdout
