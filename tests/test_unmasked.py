"""unmasked.py gives np.unique's and np.median's values without importing numpy.ma."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from papercut_compiler.unmasked import median, sorted_unique, unique_rows


@pytest.mark.parametrize("seed", range(20))
def test_same_values_as_numpy(seed: int) -> None:
    rng = np.random.default_rng(seed)
    n = int(rng.integers(0, 40))
    ints = rng.integers(-5, 6, n)
    got = sorted_unique(ints)
    assert got.dtype == np.unique(ints).dtype and np.array_equal(got, np.unique(ints))
    rows = rng.integers(0, 3, (n, int(rng.integers(1, 4))))
    assert np.array_equal(unique_rows(rows), np.unique(rows, axis=0))
    floats = rng.choice([0.0, 0.5, 1.25, 3.0], (n, 2))
    assert np.array_equal(unique_rows(floats), np.unique(floats, axis=0))
    sizes = rng.normal(size=n + 1) * 10.0 ** float(rng.integers(-3, 4))
    assert median(sizes) == float(np.median(sizes))


def test_numpy_ma_stays_unloaded() -> None:
    code = (
        "import sys, numpy as np\n"
        "from papercut_compiler.unmasked import median, sorted_unique, unique_rows\n"
        "sorted_unique(np.arange(5) % 3); unique_rows(np.ones((3, 2))); median(np.arange(4.0))\n"
        "print('numpy.ma' in sys.modules)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == "False"
