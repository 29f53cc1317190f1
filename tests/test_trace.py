"""The tracer (image/vectorize.py): the marching-squares outline from OpenCV's border following,
then smoothing and simplifying that keep every pixel centre on its side and the pieces apart."""

from __future__ import annotations

import numpy as np
import pytest
import shapely
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from skimage import data, measure

from papercut_compiler.image.connect import connect_components
from papercut_compiler.image.thicken import CROSS
from papercut_compiler.image.vectorize import Placement, inside, rings_px, trace, vectorize


def _point_sets(rings: list[np.ndarray]) -> set[frozenset]:
    return {frozenset(map(tuple, np.rint(r * 2).astype(int).tolist())) for r in rings}


def _skimage_rings(paper: np.ndarray) -> list[np.ndarray]:
    padded = np.pad(paper.astype(float), 1)
    return [
        c[:-1][:, ::-1] - 1.0 for c in measure.find_contours(padded, 0.5, fully_connected="low")
    ]


def _masks(seed: int, count: int):
    rng = np.random.default_rng(seed)
    for _ in range(count):
        h, w = rng.integers(1, 24, 2)
        yield rng.random((h, w)) < rng.random()


@pytest.mark.parametrize("seed", range(4))
def test_the_rings_are_marching_squares_at_half_a_pixel(seed):
    for paper in _masks(seed, 60):
        rings = trace(paper)
        ours = [rings.xy[a:b] for a, b in zip(rings.offsets[:-1], rings.offsets[1:], strict=True)]
        assert _point_sets(ours) == _point_sets(_skimage_rings(paper))
        for ring in ours:
            # in order along the ring: every step half a pixel edge to the next
            step = np.hypot(*np.diff(np.vstack([ring, ring[:1]]), axis=0).T)
            assert np.all(np.isclose(step, 1.0) | np.isclose(step, np.sqrt(0.5)))


def _pieces(paper: np.ndarray) -> int:
    return ndimage.label(paper, structure=CROSS)[1]


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    seed=st.integers(0, 2**32 - 1),
    h=st.integers(1, 40),
    w=st.integers(1, 40),
    density=st.floats(0.05, 0.95),
    smoothing=st.sampled_from([0.0, 1.0, 3.0]),
)
def test_random_masks_trace_valid_and_pixel_exact(seed, h, w, density, smoothing):
    paper = np.random.default_rng(seed).random((h, w)) < density
    place = Placement(3.0, -2.0, 0.4, h)
    shape = vectorize(paper, place, tolerance=0.05, smoothing=smoothing)
    if not paper.any():
        assert shape.is_empty
        return
    assert shape.is_valid
    assert len(shapely.get_parts(shape)) == _pieces(paper)  # a piece per 4-connected piece
    # every paper pixel centre inside, every other outside: no bias either way
    assert (inside(rings_px(shape, place), paper.shape) == paper).all()


def test_pieces_are_apart_and_holes_inside_their_outline():
    rng = np.random.default_rng(5)
    paper = ndimage.binary_opening(rng.random((120, 160)) < 0.55)
    place = Placement(0.0, 0.0, 1.0, 120)
    shape = vectorize(paper, place, tolerance=0.05, smoothing=2.0)
    parts = shapely.get_parts(shape)
    assert shape.is_valid and len(parts) == _pieces(paper) > 10
    # pieces meet nowhere: the raw outline's pieces are 0.707 px apart, each point moved less
    # than 0.354 px
    tree = shapely.STRtree(parts)
    a, b = tree.query(parts, predicate="dwithin", distance=1e-3)
    assert (a == b).all()


@pytest.fixture(scope="module")
def camera_1024():
    camera = data.camera()
    return np.repeat(np.repeat(camera, 2, axis=0), 2, axis=1)


@pytest.mark.parametrize("photo", ["camera", "coins", "moon"])
def test_real_photos_connected_trace_to_one_valid_polygon(photo):
    value = getattr(data, photo)()
    value = value if value.ndim == 2 else value[..., 0]
    paper = value < np.median(value)
    connected = connect_components(paper, value.astype(np.int64)).paper
    place = Placement(0.0, 0.0, 0.3, value.shape[0])
    shape = vectorize(connected, place, tolerance=0.02, smoothing=1.0)
    assert shape.geom_type == "Polygon" and shape.is_valid and len(shape.interiors) > 0
    assert (inside(rings_px(shape, place), connected.shape) == connected).all()


def test_smoothing_removes_the_staircase_on_the_upscaled_camera(camera_1024):
    paper = camera_1024 < 100
    place = Placement(0.0, 0.0, 1.0, paper.shape[0])
    smooth = vectorize(paper, place, tolerance=0.1, smoothing=1.0)
    raw = vectorize(paper, place, tolerance=0.1, smoothing=0.0)
    for shape in (smooth, raw):
        assert shape.is_valid and (inside(rings_px(shape, place), paper.shape) == paper).all()

    def axis_aligned(shape):
        parts = shapely.get_parts(shape)
        xy = shapely.get_coordinates(parts[np.argmax(shapely.area(parts))].exterior)
        seg = np.diff(xy, axis=0)
        return np.mean((np.abs(seg[:, 0]) < 1e-9) | (np.abs(seg[:, 1]) < 1e-9))

    assert axis_aligned(raw) > 0.3 and axis_aligned(smooth) < 0.05


def test_the_trace_is_deterministic(camera_1024):
    paper = camera_1024 < 100
    place = Placement(1.0, 2.0, 0.25, paper.shape[0])
    a = vectorize(paper, place, tolerance=0.02)
    b = vectorize(paper.copy(), place, tolerance=0.02)
    assert shapely.to_wkb(a) == shapely.to_wkb(b)


def test_smoothing_in_batches_changes_nothing(camera_1024, monkeypatch):
    import papercut_compiler.image.vectorize as v

    paper = camera_1024 < 100
    place = Placement(0.0, 0.0, 1.0, paper.shape[0])
    whole = vectorize(paper, place, tolerance=0.1)
    monkeypatch.setattr(v, "CHUNK", 1000)
    assert shapely.to_wkb(vectorize(paper, place, tolerance=0.1)) == shapely.to_wkb(whole)


def test_a_huge_smoothing_is_bounded_and_stays_exact(camera_1024):
    paper = camera_1024[:256, :256] < 100
    place = Placement(0.0, 0.0, 1.0, paper.shape[0])
    shape = vectorize(paper, place, tolerance=0.1, smoothing=5000.0)
    assert shape.is_valid and (inside(rings_px(shape, place), paper.shape) == paper).all()


def test_dots_and_pinholes_of_a_few_pixels_come_out_round():
    """A lone pixel is a lozenge and a 2x2 blob an octagon in the raw outline; their edges'
    midpoints let the smoothing round them, so the curve fit makes them a few cubics, not
    four or eight lines with sharp corners. A pinhole in paper the same."""
    from papercut_compiler.curves import CORNER_ANGLE, fit_paths

    paper = np.zeros((24, 24), dtype=bool)
    paper[3, 3] = True
    paper[8:10, 3:5] = True
    paper[14:21, 12:21] = True
    paper[17, 16] = False  # a pinhole
    place = Placement(0.0, 0.0, 1.0, paper.shape[0])
    shape = vectorize(paper, place, tolerance=0.05, smoothing=1.0)
    assert shape.is_valid and (inside(rings_px(shape, place), paper.shape) == paper).all()
    rings = [shapely.get_coordinates(r)[:-1] for r in shapely.get_rings(shapely.get_parts(shape))]
    small = [r for r in rings if np.ptp(r, axis=0).max() < 3]
    assert len(small) == 3
    for ring in small:
        d = np.diff(np.vstack([ring, ring[:2]]), axis=0)
        a = np.arctan2(d[:, 1], d[:, 0])
        turn = np.abs((np.diff(a) + np.pi) % (2 * np.pi) - np.pi)
        assert turn.max() < CORNER_ANGLE
        f = fit_paths([ring], [True], 0.05)
        assert f.cubic.all() and f.segments <= 4


def test_a_mask_of_specks_is_not_rounded_beyond_twice_its_outline():
    """Rounding the small rings could make a noise mask's outline four times as long; then
    they stay as they are (and still exact)."""
    paper = np.zeros((40, 40), dtype=bool)
    paper[::2, ::2] = True  # lone pixels only
    place = Placement(0.0, 0.0, 1.0, paper.shape[0])
    shape = vectorize(paper, place, tolerance=0.05, smoothing=1.0)
    assert shapely.get_num_coordinates(shape) == 400 * 5  # lozenges, closed
    assert (inside(rings_px(shape, place), paper.shape) == paper).all()
    # the same specks beside an outline longer than they would grow are rounded
    some = np.zeros((40, 400), dtype=bool)
    some[::2, :40:2] = True
    some[2:38, 60:398] = True
    some[2:34, 61:398:2] = False  # a comb: a long outline
    place = Placement(0.0, 0.0, 1.0, some.shape[0])
    rounded = vectorize(some, place, tolerance=0.05, smoothing=1.0)
    assert (inside(rings_px(rounded, place), some.shape) == some).all()
    parts = shapely.get_parts(rounded)
    dots = parts[shapely.bounds(parts)[:, 2] < 40]
    assert len(dots) == 400 and (shapely.get_num_coordinates(dots) == 17).all()


def test_the_connected_camera_traced_and_fitted_keeps_its_pixels(camera_1024):
    """The curves the PDF gets of the one-piece 1024² camera (bench/trace.py's hardest mask) at
    a 0.2 px tolerance, fitted at twice it as the emitters do, rasterised at the pixel centres:
    IoU at least 0.995 against the mask (potrace's is 0.9924; 0.99498 with the smoothing's bound
    at 0.3 px instead of vectorize.MAX_SHIFT's 0.25), and fewer segments than the outline has
    vertices by far."""
    from papercut_compiler.curves import fit_paths

    paper = camera_1024 < 100
    connected = connect_components(paper, camera_1024.astype(np.int64)).paper
    place = Placement(0.0, 0.0, 1.0, connected.shape[0])
    shape = vectorize(connected, place, tolerance=0.2, smoothing=1.0)
    assert shape.geom_type == "Polygon" and shape.is_valid
    rings = [r[:-1] for r in map(shapely.get_coordinates, shapely.get_rings(shape))]
    fitted = fit_paths(rings, [True] * len(rings), 0.4)
    curves = []
    for p in range(len(fitted)):
        s = fitted.sample(p, 16)
        curves.append(np.column_stack([s[:, 0] - 0.5, place.rows - s[:, 1] - 0.5]))
    got = inside(curves, connected.shape)
    iou = (got & connected).sum() / (got | connected).sum()
    assert iou >= 0.995, iou
    assert fitted.segments < sum(map(len, rings)) / 3
