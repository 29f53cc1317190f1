"""plan.py's neighbour search (_neighbours), which gives 2-opt and Or-opt their candidate
moves: it is what sorting every other point by squared distance, then by index, gives, on
both of its paths (a sort of every pair for a few points, a grid for many) and on layouts that
stress the grid (lattices full of equal distances, far-apart crowds, equal points, a line).
Planning imports no scipy, and a plan full of equal distances is the same in every process."""

from __future__ import annotations

import os
import subprocess
import sys
from contextlib import contextmanager
from pathlib import Path

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler import plan

ROOT = Path(__file__).resolve().parent.parent


def _brute(P: np.ndarray, k: int) -> list[list[int]]:
    """Every other point sorted by squared distance (computed as _neighbours does), then index."""
    out = []
    for i in range(len(P)):
        d = P - P[i]
        d2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        d2[i] = np.inf
        out.append(np.lexsort((np.arange(len(P)), d2))[: min(k, len(P) - 1)].tolist())
    return out


def _points(layout: str, n: int, seed: int) -> np.ndarray:
    rng = np.random.default_rng(seed)
    if layout == "uniform":
        return rng.random((n, 2)) * 100
    if layout == "lattice":  # equal distances everywhere, the k-th often tied
        side = int(np.ceil(np.sqrt(n)))
        return np.array([[i % side, i // side] for i in range(n)], dtype=float) * 2.5
    if layout == "crowds":  # dense spots far apart: cells far larger than a crowd
        return rng.random((n, 2)) + 500 * rng.integers(0, 3, (n, 2))
    if layout == "equal":  # few distinct points, each many times
        return np.round(rng.random((n, 2)) * 3)
    if layout == "line":  # no height: one row of cells
        return np.column_stack([rng.random(n) * 100, np.full(n, 5.0)])
    a, r = rng.random(n) * 2 * np.pi, 140 * np.sqrt(rng.random(n))  # a disc, as tilings are clipped
    return np.column_stack([150 + r * np.cos(a), 150 + r * np.sin(a)])


LAYOUTS = ["uniform", "lattice", "crowds", "equal", "line", "disc"]


@contextmanager
def _brute_up_to(n: int):
    """plan._BRUTE_N (the size up to which every pair is sorted) set to n, then put back."""
    old = plan._BRUTE_N
    plan._BRUTE_N = n
    try:
        yield
    finally:
        plan._BRUTE_N = old


@settings(derandomize=True, max_examples=60, deadline=None)
@given(
    st.integers(0, 10_000),
    st.integers(1, 700),
    st.sampled_from(LAYOUTS),
    st.sampled_from([6, 8]),
    st.booleans(),
)
def test_neighbours_are_the_nearest_ties_by_index(seed, n, layout, k, grid):
    P = _points(layout, n, seed)
    with _brute_up_to(1 if grid else 10**9):  # the grid for every n, or the sort for every n
        got = plan._neighbours(P, k)
    assert got.shape == (n, min(k, max(n - 1, 0)))
    assert got.tolist() == _brute(P, k)


@pytest.mark.parametrize("layout", LAYOUTS)
def test_neighbours_of_thousands_on_the_grid(layout):
    # the sizes where the grid is used by default; the lattice and the disc as tilings make them
    P = _points(layout, 2500, 7)
    assert len(P) > plan._BRUTE_N
    assert plan._neighbours(P, 8).tolist() == _brute(P, 8)
    with _brute_up_to(10**9):  # and the sort gives the same
        assert plan._neighbours(P, 6).tolist() == _brute(P, 6)


def test_a_block_with_a_crowd_is_searched_again(monkeypatch):
    # 600 equal points, a crowd of 600 in 0.01 mm and a scatter: the crowds' blocks are over
    # _CROWDED, the equal points take the first k of their own, the other crowd a finer grid
    rng = np.random.default_rng(3)
    P = np.vstack([np.full((600, 2), 50.0), 20 + rng.random((600, 2)) / 100, rng.random((900, 2)) * 100])
    monkeypatch.setattr(plan, "_CROWDED", 200)
    assert plan._neighbours(P, 8).tolist() == _brute(P, 8)


def _sampled(P: np.ndarray, got: np.ndarray, k: int, rows: np.ndarray) -> None:
    for i in rows.tolist():
        d = P - P[i]
        d2 = d[:, 0] * d[:, 0] + d[:, 1] * d[:, 1]
        d2[i] = np.inf
        assert got[i].tolist() == np.lexsort((np.arange(len(P)), d2))[:k].tolist(), i


def test_lonely_points_beside_a_crowd():
    # 30,000 points in a 2 mm square and 2,500 over a metre: on the first grid over 2,048
    # lonely points have no other point in their strips (fewer candidates than k); they are
    # searched on coarser grids, the crowd on finer ones
    rng = np.random.default_rng(11)
    P = np.vstack([rng.random((30_000, 2)) * 2, 100 + rng.random((2500, 2)) * 1000])
    got = plan._neighbours(P, 8)
    _sampled(P, got, 8, np.r_[rng.choice(30_000, 100, replace=False), 30_000 + np.arange(2500)[::10]])


def test_crowds_within_crowds():
    # crowds of 300 points 1, 0.1, ... 1e-6 mm wide at one corner, and a scatter
    rng = np.random.default_rng(12)
    P = np.vstack([100 + rng.random((300, 2)) * 10.0**-e for e in range(7)] + [rng.random((300, 2)) * 500])
    assert plan._neighbours(P, 8).tolist() == _brute(P, 8)


PLAN_A_LATTICE = """
import hashlib, sys
import numpy as np
from papercut_compiler.devices.settings import Machine
from papercut_compiler.plan import plan_paths
# a 30 x 30 lattice of equal square holes in an outline: every distance has its equals
sq = np.array([[0, 0], [0, 2], [2, 2], [2, 0]], float)
rings = [np.array([[0, 0], [160, 0], [160, 160], [0, 160]], float)]
rings += [sq + [5 + 5 * i, 5 + 5 * j] for j in range(30) for i in range(30)]
plan = plan_paths(rings, (170.0, 170.0), Machine().settings())
h = hashlib.sha256()
for c in plan.cuts:
    h.update(np.ascontiguousarray(c.points).tobytes())
print(len(plan.cuts), h.hexdigest(), round(plan.travel, 6))
"""


def _run(code: str, seed: str) -> str:
    env = {**os.environ, "PYTHONPATH": str(ROOT), "PYTHONHASHSEED": seed}
    done = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, env=env, cwd=ROOT, check=True
    )
    return done.stdout.strip()


def test_a_plan_with_ties_is_the_same_in_every_process():
    runs = {_run(PLAN_A_LATTICE, seed) for seed in ("0", "1", "12345")}
    assert len(runs) == 1, runs
    assert runs.pop().split()[0] == "901"


IMPORTS_OF_A_BUILD = """
import sys, tempfile
import numpy as np
from papercut_compiler.cli import main
from papercut_compiler.devices.settings import Machine
from papercut_compiler.plan import plan_paths
# papercut build, as the command line runs it (the batch imports what builds need first)
with tempfile.TemporaryDirectory() as out:
    assert main(['build', 'scenes/operators.yaml', '--no-cache', '-q', '-o', out]) == 0
# and a plan of more cuts than the sort takes, so that the grid runs too
rng = np.random.default_rng(1)
rings = [np.array([[0, 0], [100, 0], [100, 100], [0, 100]], float)]
rings += [rng.random(2) * 90 + np.array([[0, 0], [0, 2], [2, 2], [2, 0]]) for _ in range(400)]
plan_paths(rings, (110.0, 110.0), Machine().settings())
print(sorted(m for m in sys.modules if m == 'scipy' or m.startswith('scipy.')))
"""


def test_building_and_planning_import_no_scipy():
    assert _run(IMPORTS_OF_A_BUILD, "0") == "[]"
