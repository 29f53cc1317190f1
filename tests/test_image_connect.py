"""Connectivity enforcement (Section 3.2): Figure 5, every strategy, random masks."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from scipy import ndimage
from skimage import data, transform

from papercut_compiler.image.connect import (
    NotConnectable,
    cheapest_path,
    connect_components,
    drop_specks,
)
from papercut_compiler.image.connect_fast import kernel
from papercut_compiler.image.thicken import CROSS, oriented_box, thicken_path

PINNED_CAMERA_60 = "2755b58f01de25ec94b01faa30020188de5a29cef187ecc54ef73b4f005600f5"


def pieces(mask: np.ndarray) -> int:
    return ndimage.label(mask, structure=CROSS)[1]


# Figure 5 in miniature: alpha (left column) and beta (right column) are joined by the path of
# red pixels in row 2..3; numbers are source intensities. The 1s at (4, 3) and (0, 5) are dark
# enough to add: (4, 3) is outside the path's box, (1, 4) is inside but cut off by a 9.
FIG5 = np.array(
    [
        [9, 9, 9, 9, 9, 1, 9],
        [9, 9, 9, 9, 1, 9, 9],
        [0, 9, 3, 2, 4, 1, 0],
        [0, 2, 1, 9, 9, 9, 0],
        [0, 9, 9, 1, 9, 9, 0],
    ]
)
ALPHA_BETA = np.zeros(FIG5.shape, bool)
ALPHA_BETA[2:5, 0] = True
ALPHA_BETA[2:5, 6] = True


def test_figure5_path_is_the_darkest():
    labels, _ = ndimage.label(ALPHA_BETA, structure=CROSS)
    free = ~ALPHA_BETA
    path = cheapest_path(labels, 1, np.array([2, 5, 0, 1]), FIG5, free, window=True)
    assert sorted(map(tuple, path)) == [(2, 2), (2, 3), (2, 4), (2, 5), (3, 1), (3, 2)]
    assert FIG5[path[:, 0], path[:, 1]].sum() == 2 + 1 + 3 + 2 + 4 + 1


def test_figure5_box_threshold_and_kept_pixels():
    path = np.array([(3, 1), (3, 2), (2, 2), (2, 3), (2, 4), (2, 5)])
    box = oriented_box(path)
    cov = np.cov(path.T.astype(float), bias=True)
    _, vecs = np.linalg.eigh(cov)
    assert np.allclose(
        np.abs(box.axes @ vecs), np.eye(2), atol=1e-9
    )  # the axes are the eigenvectors
    t = (path - path.mean(axis=0)) @ box.axes.T
    assert np.allclose(box.lo, t.min(axis=0) - 0.5) and np.allclose(box.hi, t.max(axis=0) + 0.5)
    added = {tuple(p) for p in thicken_path(path, FIG5, ~ALPHA_BETA)}
    lightest = FIG5[path[:, 0], path[:, 1]].max()
    assert lightest == 4
    assert {tuple(p) for p in path} <= added
    for r, c in added:  # everything added is in the box, no lighter than the path's lightest
        assert box.contains(np.array([r]), np.array([c]))[0]
        assert FIG5[r, c] <= lightest
    assert (4, 3) not in added and not box.contains(np.array([4]), np.array([3]))[0]
    assert (1, 4) in added  # dark, in the box, next to the path
    assert (0, 5) not in added  # dark but outside the box
    kept = np.zeros(FIG5.shape, bool)
    kept[tuple(np.array(sorted(added)).T)] = True
    assert pieces(kept) == 1  # the kept pixels are the path's own component


@pytest.mark.parametrize("strategy", ["fast", "paper", "literal"])
def test_figure5_every_strategy_makes_the_same_join(strategy):
    result = connect_components(ALPHA_BETA, FIG5, strategy=strategy)
    assert pieces(result.paper) == 1
    assert result.merges == 1
    added = result.paper & ~ALPHA_BETA
    assert result.darkness == FIG5[added].sum()
    assert added[2, 2:6].all() and added[3, 1:3].all() and not added[4, 3]


@pytest.fixture(scope="module")
def camera():
    img = transform.resize(data.camera(), (160, 160), anti_aliasing=True)
    return np.rint(img * 255).astype(np.int64)


@pytest.mark.parametrize("strategy", ["fast", "paper", "literal"])
def test_real_image_reaches_one_piece(camera, strategy):
    paper = camera < 70
    assert pieces(paper) > 10
    result = connect_components(paper, camera, strategy=strategy)
    assert pieces(result.paper) == 1
    assert (result.paper | paper).sum() == result.paper.sum()  # only adds
    added = result.paper & ~paper
    assert result.darkness == camera[added].sum()


def test_windowed_paper_is_exactly_the_literal_loop(camera):
    paper = camera < 70
    windowed = connect_components(paper, camera, strategy="paper")
    literal = connect_components(paper, camera, strategy="literal")
    assert np.array_equal(windowed.paper, literal.paper)
    assert windowed.darkness == literal.darkness


def test_fast_darkness_within_two_percent_of_paper(camera):
    paper = camera < 110
    fast = connect_components(paper, camera, strategy="fast")
    slow = connect_components(paper, camera, strategy="paper")
    assert abs(fast.darkness - slow.darkness) <= 0.02 * slow.darkness


def test_not_free_pixels_are_never_added_and_a_cut_off_piece_fails():
    paper = np.zeros((20, 20), bool)
    paper[2:5, 2:5] = paper[14:18, 14:18] = True
    free = np.ones_like(paper)
    free[:, 9:11] = False  # a wall across the foreground
    for strategy in ("fast", "paper"):
        with pytest.raises(NotConnectable, match="cannot be joined"):
            connect_components(paper, np.full(paper.shape, 50), free, strategy=strategy)
    free[10, 9:11] = True
    result = connect_components(paper, np.full(paper.shape, 50), free, strategy="fast")
    assert pieces(result.paper) == 1 and not (result.paper & ~free & ~paper).any()


def test_drop_specks():
    paper = np.zeros((10, 10), bool)
    paper[0:4, 0:4] = True
    paper[8, 8] = True
    assert pieces(drop_specks(paper, 2)) == 1 and drop_specks(paper, 2)[0:4, 0:4].all()
    result = connect_components(paper, np.full(paper.shape, 10), drop_specks_below=2)
    assert result.merges == 0 and not result.paper[8, 8]


@settings(max_examples=40, deadline=None)
@given(
    st.integers(0, 2**32 - 1),
    st.integers(6, 28),
    st.integers(6, 28),
    st.floats(0.05, 0.6),
    st.sampled_from(["fast", "paper"]),
)
def test_random_masks_always_end_in_one_piece(seed, h, w, density, strategy):
    rng = np.random.default_rng(seed)
    paper = rng.random((h, w)) < density
    cost = rng.integers(0, 256, (h, w))
    if not paper.any():
        paper[0, 0] = True
    result = connect_components(paper, cost, strategy=strategy)
    assert pieces(result.paper) == 1
    assert not (paper & ~result.paper).any()
    assert result.darkness == cost[result.paper & ~paper].sum()


@pytest.mark.parametrize("strategy", ["fast", "paper", "literal"])
def test_every_strategy_vectorises_to_one_region(camera, strategy):
    from papercut_compiler.image.vectorize import Placement, vectorize
    from papercut_compiler.regions import as_region

    result = connect_components(camera < 90, camera, strategy=strategy)
    shape = vectorize(result.paper, Placement(0.0, 0.0, 0.5, camera.shape[0]), tolerance=0.05)
    region = as_region(shape)  # raises unless exactly one piece
    assert region.polygon.is_valid and len(region.polygon.interiors) > 0


NO_KERNEL = pytest.mark.skipif(
    kernel() is None,
    reason="the C connectivity kernel was not built (no C compiler at install); "
    "`strategy: fast` falls back to `paper`, tested above",
)


@NO_KERNEL
def test_the_kernel_gives_the_same_pixels_on_every_machine():
    # Pinned: the C kernel's result on the full cameraman (the numba kernel it replaced gave
    # the same darkness and merges). A change here changes every image design's bytes.
    import hashlib

    value = data.camera()
    result = connect_components(value < 60, value)
    assert (result.darkness, result.merges, result.components) == (62124, 160, 161)
    digest = hashlib.sha256(np.packbits(result.paper).tobytes()).hexdigest()
    assert digest == PINNED_CAMERA_60


def test_without_the_compiled_kernel_the_paper_strategy_stands_in(camera, monkeypatch, capsys):
    from papercut_compiler.image import connect, connect_fast

    monkeypatch.setattr(connect_fast, "kernel", lambda: None)
    monkeypatch.setattr(connect, "_WARNED", False)
    assert connect.warnings_printed() == 0
    paper = camera < 70
    result = connect_components(paper, camera)
    assert "kernel was not built" in capsys.readouterr().err
    assert connect.warnings_printed() == 1  # what the build's summary counts (batch.py)
    paper_strategy = connect_components(paper, camera, strategy="paper")
    assert np.array_equal(result.paper, paper_strategy.paper)
    connect_components(paper, camera)
    assert capsys.readouterr().err == ""  # said once


@NO_KERNEL
def test_the_kernel_refuses_buffers_of_the_wrong_kind():
    from papercut_compiler.image.connect_fast import greedy_connect

    lab = np.zeros((4, 4), np.int32)
    with pytest.raises(ValueError, match="cost"):
        greedy_connect(lab, np.zeros(16, np.int64), np.ones(16, bool), 0)
    with pytest.raises(ValueError, match="free"):
        greedy_connect(lab, np.zeros(16, np.int32), np.ones(15, bool), 0)


def test_a_kernel_built_from_an_older_source_says_so(camera, monkeypatch, capsys):
    """A connectivity kernel without the ABI this module calls is not used, and the warning
    says to reinstall rather than that there was no compiler."""
    import sys
    import types

    from papercut_compiler import image
    from papercut_compiler.image import connect, connect_fast

    old = types.ModuleType("papercut_compiler.image._greedy")  # no ABI: built before it had one
    monkeypatch.setitem(sys.modules, "papercut_compiler.image._greedy", old)
    monkeypatch.setattr(image, "_greedy", old, raising=False)
    monkeypatch.setattr(connect, "_WARNED", False)
    assert connect_fast.kernel() is None and connect_fast.stale()
    paper = camera < 70
    result = connect_components(paper, camera)
    assert "built from an older source" in capsys.readouterr().err
    assert np.array_equal(result.paper, connect_components(paper, camera, strategy="paper").paper)
