"""A Snapshot as the JSON the page reads: status, the report's figures, every problem with its
`file:line:col`, and the SVG to show (the snapshot's own, or the last good one, marked stale)."""

from __future__ import annotations

from typing import Any

from .snapshot import Snapshot


def figures(snap: Snapshot) -> dict[str, Any]:
    """The report's figures of what was drawn: pieces, holes, paper area, and from the cut plan
    the cuts, blade-down length (every pass, overcuts included), travel and estimated time."""
    from ..regions import polygons_of

    out: dict[str, Any] = {}
    if snap.pieces:
        polygons = [p for g in snap.pieces for p in polygons_of(g)]
        out["pieces"] = len(polygons)
        out["holes"] = sum(len(p.interiors) for p in polygons)
        out["paper_area_mm2"] = round(sum(p.area for p in polygons), 3)
    elif snap.region is not None:
        poly = snap.region.polygon
        out["pieces"] = 1
        out["holes"] = len(poly.interiors)
        out["paper_area_mm2"] = round(poly.area, 3)
    if snap.plan is not None:
        notes = snap.plan.notes
        for key in ("cuts", "blade_down_mm", "travel_mm", "estimated_time", "profile"):
            if key in notes:
                out[key] = notes[key]
    if snap.layers:  # the figures above are the front layer's
        out["layers"] = len(snap.layers)
    if snap.sheet is not None:
        out["sheet_mm"] = [snap.sheet.width, snap.sheet.height, snap.sheet.margin]
    return out


def problems(snap: Snapshot) -> list[dict[str, Any]]:
    """Every diagnostic, errors first, each with its position and, for a violation, the number
    of its circle in the drawing, or for a design that falls apart, its pieces' colours."""
    from ..manufacture.markup import piece_hex
    from ..regions import polygons_of

    circles = {}
    for k, v in enumerate(snap.violations, 1):
        circles.setdefault((v.severity, v.text()), k)
    rank = {"error": 0, "warning": 1, "note": 2}
    out = []
    for d in sorted(snap.diagnostics, key=lambda d: (rank.get(d.severity, 3), d.position, d.message)):
        p = d.position
        item: dict[str, Any] = {
            "severity": d.severity,
            "position": str(p),
            "file": p.path,
            "line": p.line,
            "col": p.col,
            "message": d.message,
            "notes": list(d.notes),
            "violation": circles.get((d.severity, d.message)),
        }
        if d.pieces:
            n = len([q for g in d.pieces for q in polygons_of(g)])
            item["pieces"] = [piece_hex(k) for k in range(n)]
        out.append(item)
    return out


def payload(snap: Snapshot, display: str, version: int, svg: str, stale: bool) -> dict[str, Any]:
    """The page's state: `svg` is the drawing to show; `stale` says it is the last good one
    (this build has none of its own), which the page greys."""
    return {
        "version": version,
        "scene": display,
        "name": snap.name,
        "status": snap.status,
        "stale": stale,
        "seconds": round(snap.seconds, 3),
        "figures": figures(snap),
        "problems": problems(snap),
        "svg": svg,
    }
