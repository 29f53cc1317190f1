"""A content-addressed cache of node values on disk, shareable between builds and machines.

Entries are keyed by `keys.node_keys`; each holds the value's geometry as WKB after a one-line
JSON header naming its type and the files (with sha256) that it and its operands read, which
are checked before the entry is used. No pickle: a cache folder shared by CI runs cannot run
code. Writes go to a temporary file renamed into place, so concurrent builds and interrupted
writes never leave a torn entry; the folder is pruned to a size bound, oldest use first.
"""

from __future__ import annotations

import hashlib
import json
import os
import tempfile
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

DEFAULT_MAX_BYTES = 512 * 1024 * 1024
FORMAT = "v1"


def file_sha256(path: str, _memo: dict = {}) -> str | None:  # noqa: B006 (a per-process memo)
    """The sha256 of a file, memoised by (path, size, mtime); None if it is gone."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    key = (path, st.st_size, st.st_mtime_ns)
    if key not in _memo:
        h = hashlib.sha256()
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
        _memo[key] = h.hexdigest()
    return _memo[key]


@dataclass
class NodeCache:
    root: Path
    max_bytes: int = DEFAULT_MAX_BYTES
    hits: int = 0
    misses: int = 0
    computed: list = field(default_factory=list)

    def _path(self, key: str) -> Path:
        return self.root / FORMAT / key[:2] / f"{key}.wkb"

    def get(self, key: str) -> tuple[Any, list, Any] | None:
        """(value, reads, extra) when an entry exists and every file it read is unchanged."""
        import shapely

        from .regions import Pattern, Pieces, Region

        path = self._path(key)
        try:
            data = path.read_bytes()
            head, _, body = data.partition(b"\n")
            meta = json.loads(head)
            reads = [tuple(r) for r in meta["reads"]]
            if any(file_sha256(p) != sha for p, sha in reads):
                return None
            geom = shapely.from_wkb(body)
            kind = {"region": Region, "pieces": Pieces, "pattern": Pattern}[meta["type"]]
        except (OSError, ValueError, KeyError, TypeError, shapely.errors.GEOSException):
            self.misses += 1
            return None
        try:
            os.utime(path)  # the last use, for pruning
        except OSError:
            pass
        self.hits += 1
        return kind(geom), reads, meta.get("extra")

    def put(self, key: str, value: Any, reads: list, extra: Any = None) -> None:
        """Store `value` (and JSON-able `extra`, e.g. a stage's report) under `key`."""
        import shapely

        from .regions import Pattern, Pieces

        kind = "pattern" if isinstance(value, Pattern) else "pieces" if isinstance(value, Pieces) else "region"
        head = json.dumps({"type": kind, "reads": sorted(set(reads)), "extra": extra}).encode()
        body = shapely.to_wkb(value.geometry, output_dimension=2)
        path = self._path(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=path.parent)
            with os.fdopen(fd, "wb") as fh:
                fh.write(head + b"\n" + body)
            os.replace(tmp, path)
        except OSError:
            return  # a cache that cannot be written is a slower build, not a failed one

    def prune(self) -> int:
        """Remove the least recently used entries beyond max_bytes; returns bytes freed."""
        entries = []
        for p in (self.root / FORMAT).glob("*/*"):
            try:
                st = p.stat()
            except OSError:
                continue
            if p.suffix == ".tmp" and st.st_mtime < _now() - 3600:
                _unlink(p)  # left by an interrupted write
                continue
            entries.append((st.st_mtime, st.st_size, p))
        total = sum(size for _, size, _ in entries)
        freed = 0
        for _, size, p in sorted(entries):
            if total - freed <= self.max_bytes:
                break
            if _unlink(p):
                freed += size
        return freed


def _now() -> float:
    import time

    return time.time()


def _unlink(p: Path) -> bool:
    try:
        p.unlink()
        return True
    except OSError:
        return False
