"""One cache entry as bytes: a line of JSON (the header) and the value's geometry as WKB.

The header names the value's type, its key, the sha256 of the body, the precision models of
the geometry and of its parts, and the files the value and its operands read, each relative
to the scene's folder with its sha256. The same bytes are stored in the local folder and in a
remote store, so an entry fetched from one is checked exactly as an entry found in the other.

The precision model matters: a GEOS geometry made by an overlay on the grid (`regions.GRID`)
carries that grid, WKB does not, and later operations (buffer, overlay) snap their results to
the grid of their input. A value that came back from the cache without its grid gave a
different answer downstream. So the header records it and `decode` restores it, and `encode`
refuses values whose round trip would not give back the same coordinates and precision models.

No pickle: a cache shared by CI runs cannot run code.
"""

from __future__ import annotations

import hashlib
import json
from typing import Any

FORMAT = "v2"  # v1 recorded absolute paths and lost the precision model


def sha(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def header(key: str, data: bytes) -> tuple[dict, bytes]:
    """The header and body of `data` if it is a whole entry stored under `key`; ValueError
    for a torn, truncated, corrupt or misplaced one (its body's hash or its key differ)."""
    head, newline, body = data.partition(b"\n")
    if not newline:
        raise ValueError("no header line")
    try:
        meta = json.loads(head)
    except (UnicodeDecodeError, json.JSONDecodeError) as exc:
        raise ValueError("the header is not JSON") from exc
    if not isinstance(meta, dict) or meta.get("key") != key or meta.get("body") != sha(body):
        raise ValueError("a torn or corrupt entry")
    return meta, body


def decode(key: str, data: bytes) -> tuple[Any, list, Any]:
    """(value, reads, extra) of a whole entry; ValueError (or KeyError, TypeError, a GEOS
    error) when it is not one."""
    import shapely

    from ..regions import Pattern, Pieces, Region

    meta, body = header(key, data)
    reads = [(str(r), str(h)) for r, h in meta["reads"]]
    geom = _restore(shapely.from_wkb(body), meta["precision"])
    kind = {"region": Region, "pieces": Pieces, "pattern": Pattern}[meta["type"]]
    return kind(geom), reads, meta.get("extra")


def reads_of(key: str, data: bytes) -> list[tuple[str, str]]:
    """The (relative path, sha256) pairs a whole entry's value was made from."""
    meta, _ = header(key, data)
    return [(str(r), str(h)) for r, h in meta["reads"]]


def encode(key: str, value: Any, reads: list, extra: Any = None) -> bytes | None:
    """The entry of `value` (and JSON-able `extra`, e.g. a stage's report) under `key`;
    None for a value the cache could not give back exactly."""
    import shapely

    from ..regions import Pattern, Pieces

    kind = "pattern" if isinstance(value, Pattern) else "pieces" if isinstance(value, Pieces) else "region"
    geom = value.geometry
    precision = precisions(geom)
    body = shapely.to_wkb(geom, output_dimension=2)
    try:  # the round trip gives back the same geometry, coordinates and precision models
        back = _restore(shapely.from_wkb(body), precision)
        if not (
            back.geom_type == geom.geom_type
            and not back.has_z
            and shapely.to_wkb(back, output_dimension=2) == body
            and precisions(back) == precision
        ):
            return None
    except (ValueError, shapely.errors.GEOSException):
        return None
    head = {
        "format": FORMAT,
        "key": key,
        "type": kind,
        "body": sha(body),
        "precision": precision,
        "reads": sorted(set(reads)),
        "extra": extra,
    }
    return json.dumps(head).encode() + b"\n" + body  # extra keeps its order


def precisions(geom: Any) -> dict:
    """The grid of the geometry and of each of its parts (0.0 where there is none)."""
    import shapely

    parts = shapely.get_parts(geom)
    return {
        "whole": float(shapely.get_precision(geom)),
        "parts": [float(p) for p in shapely.get_precision(parts)],
    }


def _restore(geom: Any, grids: dict) -> Any:
    """`geom` (from WKB, no precision model) with the precision models it was stored with.
    Rounding to the grid leaves the coordinates as they are: `encode` took only values whose
    coordinates were already on their grid."""
    import shapely

    whole, parts = grids["whole"], grids["parts"]
    if whole > 0:
        return shapely.set_precision(geom, whole, mode="pointwise")
    if not any(p > 0 for p in parts) or geom.geom_type not in ("MultiPolygon", "GeometryCollection"):
        return geom
    import numpy as np

    pieces = shapely.get_parts(geom)
    if len(pieces) != len(parts):
        raise ValueError("the parts' precision models do not match the geometry's parts")
    grids = np.asarray(parts, dtype=float)
    on = grids > 0  # each such part set to its grid, in one call; the others as they are
    pieces[on] = shapely.set_precision(pieces[on], grids[on], mode="pointwise")
    pieces = pieces.tolist()
    if geom.geom_type == "MultiPolygon":
        return shapely.MultiPolygon(pieces)
    return shapely.GeometryCollection(pieces)
