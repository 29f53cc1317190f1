"""`np.unique` and `np.median` for plain arrays, without importing numpy.ma.

`np.unique(a)` and `np.unique(a, axis=0)` with no other option check `np.ma.is_masked(a)`,
and `np.median` checks `np.ma.isMaskedArray`, which imports numpy.ma on first use: about
8 ms of every fresh process that checks a design. These give the same values (sorted, same
dtype) for the plain arrays the rules pass.
"""

from __future__ import annotations

import numpy as np


def sorted_unique(values: np.ndarray) -> np.ndarray:
    """The distinct values of a 1-D array, sorted: `np.unique(values)`."""
    ordered = np.sort(np.asarray(values).ravel())
    keep = np.ones(len(ordered), dtype=bool)
    keep[1:] = ordered[1:] != ordered[:-1]
    return ordered[keep]


def unique_rows(rows: np.ndarray) -> np.ndarray:
    """The distinct rows of a 2-D array, ordered by their first column, then their second
    and so on: `np.unique(rows, axis=0)`."""
    rows = np.asarray(rows)
    ordered = rows[np.lexsort(rows.T[::-1])] if rows.shape[1] else rows
    keep = np.ones(len(ordered), dtype=bool)
    keep[1:] = np.any(ordered[1:] != ordered[:-1], axis=1)
    return ordered[keep]


def median(values: np.ndarray) -> float:
    """`float(np.median(values))` of a float array: the middle value, or the mean of the two
    middle ones (their sum halved, as np.median's mean does). Empty or NaN input goes to
    np.median itself."""
    a = np.asarray(values, dtype=np.float64).ravel()
    n = len(a)
    if n == 0 or np.isnan(a).any():
        return float(np.median(a))
    half = n // 2
    if n % 2:
        return float(np.partition(a, half)[half])
    part = np.partition(a, (half - 1, half))
    return float((part[half - 1] + part[half]) / 2)
