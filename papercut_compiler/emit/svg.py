"""SVG for laser cutters and viewers: sheet-sized in mm, one closed path per cut, in cut order,
no fill, a hairline stroke. SVG's y axis points down, so y is flipped about the sheet. Smooth runs
of a cut are cubic Béziers (C), corners and straight runs lines (L) (curves.py)."""

from __future__ import annotations

import re

import numpy as np

from ..curves import TOLERANCE, fit_paths
from ..errors import escape_char
from . import Job
from .paths import fit_text, job_settings

_NOT_XML = re.compile("[\x00-\x08\x0b\x0c\x0e-\x1f\x7f-\x9f\ud800-\udfff\ufffe\uffff]")
"""Characters XML 1.0 does not allow (C0 controls, even as &#...;, lone surrogates, U+FFFE,
U+FFFF), and the C1 controls and DEL it allows but a terminal showing the file may act on.
Written as the set itself, not as the complement of what is allowed: a negated class over
all of Unicode takes milliseconds to compile at import."""


def _escape(text: str) -> str:
    """&, < and > as entities, as xml.sax.saxutils.escape does (that module imports
    urllib.request, http.client and email: milliseconds of every build that writes SVG)."""
    return text.replace("&", "&amp;").replace(">", "&gt;").replace("<", "&lt;")


def xml_text(text: str) -> str:
    """Scene text as XML character data: markup characters escaped, and each character XML
    cannot hold written the way error messages write it (\\x1b), so the file stays
    well-formed whatever the scene says."""
    return _escape(_NOT_XML.sub(lambda m: escape_char(m.group()), text))


def path_data(points: np.ndarray, height: float, closed: bool, tolerance: float = TOLERANCE) -> str:
    """The `d` of one cut: smooth runs as cubics (C), corners and straight runs as lines (L)."""
    return path_datas([points], [closed], height, tolerance)[0]


def path_datas(paths, closed, height: float, tolerance: float = TOLERANCE) -> list[str]:
    """The `d` of every cut, fitted together (curves.fit_paths)."""
    return _datas(fit_paths(paths, closed, tolerance), height)


def _datas(fitted, height: float) -> list[str]:
    """The `d` of each fitted cut (curves.Fit), y flipped about the sheet's `height`, to
    0.0001 mm."""

    def points(xy):
        return np.rint(np.column_stack([xy[:, 0], height - xy[:, 1]]) * 10000.0).astype(np.int64)

    if not len(fitted):
        return []
    text = fit_text(fitted, points, 4, lead=("M", "L", "C"), close="Z", sep="\n")
    return text.decode("ascii").split("\n")


def _stroke(job: Job) -> tuple[str, float]:
    """The laser profile's cut colour and hairline width (the scene's machine, or laser-svg)."""
    profile = job_settings(job, "svg").profile
    return profile.stroke_color, profile.stroke_width


def emit(job: Job) -> bytes:
    width, height = job.sheet
    color, stroke = _stroke(job)
    lines = [
        '<?xml version="1.0" encoding="UTF-8"?>',
        f'<svg xmlns="http://www.w3.org/2000/svg" width="{width:g}mm" height="{height:g}mm" '
        f'viewBox="0 0 {width:g} {height:g}">',
        f"<title>{xml_text(job.name)}</title>",
        f'<g id="cut" fill="none" stroke="{color}" stroke-width="{stroke:g}">',
    ]
    cuts = job.plan.cuts
    datas = _datas(job.fitted, height) if job.fitted is not None else []
    for i, (cut, d) in enumerate(zip(cuts, datas, strict=True)):
        lines.append(f'<path id="cut{i + 1}" data-role="{cut.role}" d="{d}"/>')
    lines += ["</g>", "</svg>", ""]
    return "\n".join(lines).encode("utf-8")
