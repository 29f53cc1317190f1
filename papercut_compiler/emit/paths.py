"""Shared by the vector emitters: cut rings as formatted coordinate text, fast."""

from __future__ import annotations

import numpy as np


def format_pairs(points: np.ndarray, template: str) -> str:
    """`template` (two %-fields) applied to every row of `points`, joined: one C-level format."""
    flat = points.ravel().tolist()
    return (template * len(points)) % tuple(flat)
