"""cutplan.cut_lengths, every cut's length from one array of segments, against Cut.length
one cut at a time: the same floats, bit for bit, for closed and open cuts of any size."""

from __future__ import annotations

import numpy as np
import pytest

from papercut_compiler.cutplan import Cut, CutPlan, cut_lengths


@pytest.mark.parametrize("seed", range(5))
def test_lengths_equal_one_by_one(seed):
    rng = np.random.default_rng(seed)
    cuts = [
        Cut(rng.random((int(rng.integers(0, 400)), 2)) * 100, closed=bool(rng.random() < 0.8))
        for _ in range(300)
    ]
    assert cut_lengths(cuts) == [c.length for c in cuts]
    plan = CutPlan(sheet=(100.0, 100.0), cuts=tuple(cuts))
    assert plan.cut_length == float(sum(c.length for c in cuts))


def test_degenerate_cuts_have_no_length():
    cuts = [Cut(np.zeros((0, 2))), Cut(np.ones((1, 2))), Cut(np.ones((1, 2)), closed=False)]
    square = Cut(np.array([[0.0, 0.0], [2.0, 0.0], [2.0, 2.0], [0.0, 2.0]]))
    assert cut_lengths([*cuts, square]) == [0.0, 0.0, 0.0, 8.0]
    assert cut_lengths([]) == []
