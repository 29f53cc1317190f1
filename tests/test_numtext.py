"""emit/numtext.py: numbers written in bulk are the bytes `%d` and `%.Nf` write one by one."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.emit.numtext import fixed_text, ints_text

TABLE = [b"", b",", b";\r\nPD", b"\x03M"]
EDGES = [0, 1, 9, 10, 99, 100, 999, 1000, 2**31 - 1, 2**31, 10**17, 10**18 - 1, 2**63 - 1]


def one_by_one(values, prefix, decimals=None) -> bytes:
    parts = []
    for v, p in zip(values, prefix, strict=True):
        number = "%d" % v if decimals is None else "%.*f" % (decimals, v / 10**decimals)
        parts.append(TABLE[p] + number.encode())
    return b"".join(parts)


values = st.lists(
    st.one_of(st.integers(-(10**7), 10**7), st.sampled_from(EDGES + [-e for e in EDGES[:-1]])),
    max_size=60,
)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(values, st.randoms(use_true_random=False))
def test_ints_are_written_as_percent_d(vals, rnd):
    prefix = [rnd.randrange(len(TABLE)) for _ in vals]
    got = ints_text(np.array(vals, dtype=np.int64), np.array(prefix, dtype=np.int64), TABLE)
    assert got == one_by_one(vals, prefix)


@settings(derandomize=True, max_examples=200, deadline=None)
@given(
    st.lists(st.integers(-(10**12), 10**12), max_size=60),
    st.integers(0, 5),
    st.randoms(use_true_random=False),
)
def test_fixed_point_is_written_as_percent_f(vals, decimals, rnd):
    # below 2**53 / 10**5 the float v / 10**decimals is the nearest to the decimal: %f of it
    # is that decimal; zero is the one value %f can write with a sign (-0.0), never here
    prefix = [rnd.randrange(len(TABLE)) for _ in vals]
    got = fixed_text(np.array(vals, dtype=np.int64), decimals, np.array(prefix), TABLE)
    assert got == one_by_one(vals, prefix, decimals)


def test_small_values_keep_their_leading_zero_and_decimals():
    got = fixed_text(np.array([0, 5, -5, 50, 1234, -100000]), 3, np.ones(6, dtype=int), TABLE)
    assert got == b",0.000,0.005,-0.005,0.050,1.234,-100.000"


def test_nothing_to_write_and_a_prefix_with_nul():
    assert ints_text(np.zeros(0, dtype=np.int64), np.zeros(0, dtype=np.int64), TABLE) == b""
    with pytest.raises(ValueError, match="NUL"):
        ints_text(np.array([1]), np.array([0]), [b"a\0"])
