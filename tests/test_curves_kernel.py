"""The curve fit's compiled kernel (_curvefit.c) against its numpy fallback (curves.py): the same
bytes on the gallery's photographs, on random masks and on random rings, and a fit that still
works, within the tolerance, when the kernel was not built."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest
import shapely
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from shapely.geometry import box
from test_curves import assert_within, circle, design, fourier_rings, random_polygons

from papercut_compiler import curves
from papercut_compiler.curves import fit, fit_paths
from papercut_compiler.emit import pdf, svg
from papercut_compiler.image.vectorize import Placement, vectorize

IMAGES = Path(__file__).resolve().parent.parent / "scenes" / "images"
FIELDS = ("starts", "closed", "offsets", "cubic", "ctrl")

needs_kernel = pytest.mark.skipif(
    curves.kernel() is None,
    reason="the compiled curve-fit kernel was not built (no C compiler at install); "
    "the numpy fit stands in",
)


def _without_kernel(monkeypatch=None):
    """A context in which curves.kernel() is None, as on an install without a compiler."""
    mp = monkeypatch or pytest.MonkeyPatch()
    mp.setattr(curves, "kernel", lambda: None)
    return mp


def both(paths, closed, tol):
    """The fit with the kernel and with numpy alone."""
    compiled = fit_paths(paths, closed, tol)
    mp = _without_kernel()
    try:
        plain = fit_paths(paths, closed, tol)
    finally:
        mp.undo()
    return compiled, plain


def assert_same_bytes(compiled, plain):
    for name in FIELDS:
        a, b = getattr(compiled, name), getattr(plain, name)
        assert a.dtype == b.dtype and a.shape == b.shape, name
        assert a.tobytes() == b.tobytes(), name


def mask_rings(paper, pixel=0.3, tolerance=0.02):
    """The traced outline of a mask as closed polylines in mm, as the emitters receive it."""
    shape = vectorize(paper, Placement(0.0, 0.0, pixel, paper.shape[0]), tolerance, 1.0)
    rings = shapely.get_rings(shapely.get_parts(shape))
    xy, which = shapely.get_coordinates(rings, return_index=True)
    cut = np.flatnonzero(np.diff(which)) + 1
    return [c[:-1] for c in np.split(xy, cut)] if len(xy) else []


@needs_kernel
@pytest.mark.parametrize("name", sorted(p.name for p in IMAGES.glob("*") if p.suffix in {".png", ".jpg"}))
def test_the_kernel_gives_numpys_bytes_on_the_gallery_photographs(name):
    import cv2

    value = cv2.imread(str(IMAGES / name), cv2.IMREAD_GRAYSCALE)
    for level in (np.median(value), 100):
        paths = mask_rings(value < level)
        assert paths
        for tol in (curves.TOLERANCE, 0.06):
            compiled, plain = both(paths, [True] * len(paths), tol)
            assert compiled.cubic.any() and (~compiled.cubic).any()
            assert_same_bytes(compiled, plain)


@needs_kernel
@settings(derandomize=True, max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.integers(0, 2**32 - 1),
    st.integers(2, 60),
    st.integers(2, 60),
    st.floats(0.05, 0.95),
    st.sampled_from([0.001, 0.01, 0.05]),
)
def test_the_kernel_gives_numpys_bytes_on_random_masks(seed, h, w, density, tol):
    rng = np.random.default_rng(seed)
    paper = rng.random((h, w)) < density
    paths = mask_rings(paper)
    if not paths:
        return
    assert_same_bytes(*both(paths, [True] * len(paths), tol))


@needs_kernel
@settings(derandomize=True, max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(
    st.lists(st.one_of(fourier_rings(), random_polygons()), min_size=1, max_size=4),
    st.lists(st.booleans(), min_size=4, max_size=4),
    st.sampled_from([0.0005, 0.002, 0.01, 0.05]),
)
def test_the_kernel_gives_numpys_bytes_on_random_rings_open_and_closed(paths, closed, tol):
    assert_same_bytes(*both(paths, closed[: len(paths)], tol))


@needs_kernel
def test_the_kernel_gives_numpys_bytes_on_the_designs_cuts():
    from papercut_compiler.devices.settings import Machine
    from papercut_compiler.plan import plan_cuts

    region = design()
    cuts = plan_cuts(region, (200.0, 130.0), Machine()).cuts
    compiled, plain = both([c.points for c in cuts], [c.closed for c in cuts], curves.TOLERANCE)
    assert_same_bytes(compiled, plain)
    assert pdf._operators(compiled, pdf.PT_PER_MM) == pdf._operators(plain, pdf.PT_PER_MM)
    assert svg._datas(compiled, 130.0) == svg._datas(plain, 130.0)


@needs_kernel
def test_the_kernel_refuses_arrays_of_inconsistent_sizes():
    z = np.zeros(4)
    nm = np.zeros(4, dtype=np.int64)
    a, b = np.array([0], dtype=np.int64), np.array([3], dtype=np.int64)
    one, flag = np.zeros(1), np.zeros(1, dtype=np.uint8)
    module = curves.kernel()
    args = [z, z, z, z, z, z, nm, z, z, a, b, flag, one, one, one, one, 0.01, 3, 8, 16, 4]
    module.fit_runs(*args)  # consistent: fine
    with pytest.raises(ValueError):
        module.fit_runs(*[np.zeros(3), *args[1:]])
    with pytest.raises(ValueError):
        module.fit_runs(*args[:10], np.array([4], dtype=np.int64), *args[11:])
    # a run's first or last vertex with bytes over (9 or 15 for one int64) is refused too
    for extra in (1, 7):
        for at in (9, 10):
            longer = args[at].tobytes() + bytes(extra)
            with pytest.raises(ValueError):
                module.fit_runs(*args[:at], longer, *args[at + 1 :])
    with pytest.raises(ValueError):
        module.fit_runs(*args[:16], 0.0, *args[17:])
    # sample counts that are not powers of two, or beyond the kernel's arrays
    for ks in ((12, 16), (8, 128), (16, 8)):
        with pytest.raises(ValueError):
            module.fit_runs(*args[:18], *ks, 4)
    with pytest.raises(ValueError):  # a margin under 2 would leave no vertex to split at
        module.fit_runs(*args[:20], 1)


def test_without_the_kernel_the_numpy_fit_stands_in(monkeypatch):
    _without_kernel(monkeypatch)
    assert curves.kernel() is None
    pts = circle(256)
    f = fit(pts)
    assert f.cubic.all() and 3 <= f.segments <= 6
    assert_within(pts, True, f)
    big = circle(4000, r=60.0)
    f = fit(big)
    assert f.cubic.all() and f.segments <= 12
    assert_within(big, True, f)
    sq = np.array([[0, 0], [10, 0], [10, 10], [0, 10]], dtype=float)
    f = fit(sq)
    assert f.segments == 4 and not f.cubic.any()


@needs_kernel
@pytest.mark.parametrize("classes, rounds, margin", [((8, 16), 3, 4), ((4, 64), 0, 2), ((32,), 7, 16)])
def test_the_kernel_follows_the_fits_settings(monkeypatch, classes, rounds, margin):
    monkeypatch.setattr(curves, "SAMPLE_CLASSES", classes)
    monkeypatch.setattr(curves, "NEWTON_ROUNDS", rounds)
    monkeypatch.setattr(curves, "SPLIT_MARGIN", margin)
    paths = [circle(n, r=r) for n, r in ((9, 2.0), (40, 5.0), (700, 30.0))]
    paths.append(np.array(box(0, 0, 80, 40).buffer(3, quad_segs=32).exterior.coords)[:-1])
    closed = [True, True, False, True]
    compiled, plain = both(paths, closed, 0.002)
    assert_same_bytes(compiled, plain)
    # the settings were followed: the default ones fit otherwise
    monkeypatch.undo()
    assert compiled.ctrl.tobytes() != fit_paths(paths, closed, 0.002).ctrl.tobytes()


def test_a_kernel_built_from_an_older_source_is_not_used(monkeypatch):
    """A module whose ABI is not curves.KERNEL_ABI (built before its arguments changed, and not
    rebuilt since) is treated as absent: the numpy fit stands in instead of a TypeError, or
    worse, on every PDF."""
    import sys
    import types

    import papercut_compiler

    for abi in (None, curves.KERNEL_ABI + 1):
        old = types.ModuleType("papercut_compiler._curvefit")
        if abi is not None:
            old.ABI = abi
        monkeypatch.setitem(sys.modules, "papercut_compiler._curvefit", old)
        monkeypatch.setattr(papercut_compiler, "_curvefit", old, raising=False)
        assert curves.kernel() is None
        f = fit(circle(256))
        assert f.cubic.all()
