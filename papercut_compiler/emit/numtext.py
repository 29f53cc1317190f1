"""Numbers to ASCII in bulk: a job file of a million points written by a handful of array
operations instead of a `%` format per point.

`ints_text` writes integers as `%d` does, each after a prefix chosen from a short table (the
commands and separators between them); `fixed_text` writes integers scaled by 10**-N as `%.Nf`
writes the decimal they stand for. Both return the bytes that formatting the values one by one
would (tests/test_numtext.py), except that `fixed_text` writes zero without a sign.

How: one row of characters per value, [prefix | sign | digits], NUL where a row is shorter
(the prefix's padding, the leading zeros, a missing sign); the rows read in order with the
NULs dropped are the text. A prefix therefore cannot hold NUL.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np


def _rows(v: np.ndarray, decimals: int, prefix, table: Sequence[bytes]) -> bytes:
    """The text of [prefix | sign | whole digits | point | decimals] per value (see above)."""
    v = np.asarray(v, dtype=np.int64).ravel()
    n = len(v)
    if not n:
        return b""
    for text in table:
        if b"\0" in text:
            raise ValueError("a prefix cannot hold NUL")
    neg = v < 0
    signed = bool(neg.any())
    a = np.abs(v)
    width = max(len(str(int(a.max()))), decimals + 1)
    pw = max((len(t) for t in table), default=0)
    cols = pw + signed + width + (decimals > 0)
    out = np.empty((n, cols), dtype=np.uint8)
    if pw:
        pad = np.zeros((len(table), pw), dtype=np.uint8)
        for k, text in enumerate(table):
            pad[k, : len(text)] = np.frombuffer(text, dtype=np.uint8)
        prefix = np.asarray(prefix, dtype=np.int64).ravel()
        for c in range(pw):
            out[:, c] = pad[:, c][prefix]
    if signed:
        out[:, pw] = np.where(neg, ord("-"), 0)
    # the digits from the last: column of the k-th digit from the right
    first = pw + signed
    place = [first + width - 1 - k for k in range(width)]
    if decimals > 0:
        out[:, first + width - decimals] = ord(".")
        place = [c + (k < decimals) for k, c in enumerate(place)]
    q = a.astype(np.int32) if width < 10 else a  # int32 division is the faster
    for k, c in enumerate(place):
        q10 = q // 10  # by a constant: numpy's fast path (q % 10 is not one)
        d = q - q10 * 10 + 48
        # leading zeros dropped, but never the one before the point
        out[:, c] = d if k <= decimals else np.where(q > 0, d, 0)
        q = q10
    flat = out.ravel()
    return flat[flat != 0].tobytes()


def ints_text(values: np.ndarray, prefix: np.ndarray, table: Sequence[bytes]) -> bytes:
    """Each integer of `values` written as `%d` after its prefix `table[prefix[i]]`."""
    return _rows(values, 0, prefix, table)


def fixed_text(
    scaled: np.ndarray, decimals: int, prefix: np.ndarray, table: Sequence[bytes]
) -> bytes:
    """Each `scaled[i] / 10**decimals` (integers) written as `%.{decimals}f` writes that
    decimal, after its prefix `table[prefix[i]]`; zero without a sign."""
    return _rows(scaled, decimals, prefix, table)
