"""The local level of the node cache: a folder of entries (see `entry`), one file per key.

Entries are keyed by `keys.node_keys`. On use the body's hash and the key in the header are
checked (a torn or corrupt entry is a miss, never a value) and each file the value read is
checked against the folder of the scene being built now, so one cache serves a checkout in
any folder. Writes go to a new temporary file (created exclusively, so a planted symlink is
never followed) renamed into place, so concurrent builds and interrupted writes never leave a
torn entry under a key; the folder is pruned to a size bound, oldest use first.

`remote.TieredCache` puts a shared store behind this folder; it keeps this class's interface.
"""

from __future__ import annotations

import hashlib
import os
import tempfile
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from .entry import FORMAT, decode, encode

DEFAULT_MAX_BYTES = 512 * 1024 * 1024


SETTLED_NS = 2_000_000_000
"""A file's hash is remembered by (path, size, mtime) only once its mtime is this much older
than the moment it is read: a file written again within one tick of the filesystem's clock
keeps its mtime (and its size, often), and a hash remembered before that write would be the
old content's, in a long-lived process (the editor's worker, watch) ever after."""


def file_sha256(path: str, _memo: dict = {}) -> str | None:  # noqa: B006 (a per-process memo)
    """The sha256 of a file, memoised by (path, size, mtime) once it has settled
    (SETTLED_NS); None if it is gone."""
    try:
        st = os.stat(path)
    except OSError:
        return None
    key = (path, st.st_size, st.st_mtime_ns)
    if key in _memo:
        return _memo[key]
    settled = time.time_ns() - st.st_mtime_ns > SETTLED_NS  # a later write gets a later mtime
    h = hashlib.sha256()
    try:
        with open(path, "rb") as fh:
            for block in iter(lambda: fh.read(1 << 20), b""):
                h.update(block)
    except OSError:
        return None
    if settled:
        _memo[key] = h.hexdigest()
    return h.hexdigest()


@dataclass
class NodeCache:
    root: Path
    max_bytes: int = DEFAULT_MAX_BYTES
    hits: int = 0
    misses: int = 0
    computed: list = field(default_factory=list)

    def _path(self, key: str) -> Path:
        return Path(self.root) / FORMAT / key[:2] / f"{key}.wkb"

    def get(self, key: str, base_dir: str | os.PathLike) -> tuple[Any, list, Any] | None:
        """(value, reads, extra) when an entry exists, is whole, and every file it read is
        unchanged in `base_dir` (the scene's folder; reads are relative to it)."""
        found = self._lookup(key, base_dir)
        if found is None:
            self.misses += 1
        else:
            self.hits += 1
        return found

    def put(self, key: str, value: Any, reads: list, extra: Any = None) -> None:
        """Store `value` (and JSON-able `extra`, e.g. a stage's report) under `key`; `reads`
        are (path relative to the scene's folder, sha256). A value the cache could not give
        back exactly is not stored."""
        data = encode(key, value, reads, extra)
        if data is not None:
            self._store(key, data)
            self._made(key, data)

    def _lookup(self, key: str, base_dir: str | os.PathLike) -> tuple[Any, list, Any] | None:
        path = self._path(key)
        try:
            data = path.read_bytes()
        except OSError:
            return None
        found = usable(key, data, base_dir)
        if found is not None:
            try:
                os.utime(path)  # the last use, for pruning
            except OSError:
                pass
            self._used(key, data)
        return found

    def _made(self, key: str, data: bytes) -> None:
        """Called with the bytes of each entry `put` stored (or tried to): nothing here; the
        tiered cache uploads them."""

    def _used(self, key: str, data: bytes) -> None:
        """Called with the bytes of each whole, fresh entry the folder served: nothing here;
        the tiered cache offers them to its remote."""

    def _store(self, key: str, data: bytes) -> bool:
        """Write a whole entry under `key` (atomically: a temporary file renamed into place);
        False when the folder cannot be written (a slower build, not a failed one)."""
        path = self._path(key)
        try:
            path.parent.mkdir(parents=True, exist_ok=True)
            fd, tmp = tempfile.mkstemp(prefix=".", suffix=".tmp", dir=path.parent)
            try:
                with os.fdopen(fd, "wb") as fh:
                    fh.write(data)
                os.replace(tmp, path)  # replaces a symlink at `path`, never writes through it
            except BaseException:
                _unlink(Path(tmp))
                raise
        except OSError:
            return False
        return True

    def prune(self) -> int:
        """Remove the entries of older formats, then the least recently used entries beyond
        max_bytes; returns bytes freed."""
        freed = 0
        for old in Path(self.root).glob("v*"):
            if old.name != FORMAT and old.name[1:].isdigit() and not old.is_symlink():
                for p in old.glob("*/*"):
                    try:
                        size = p.lstat().st_size
                    except OSError:
                        continue
                    if _unlink(p):
                        freed += size
        for p in (Path(self.root) / "remote-off").glob("*"):  # a remote's state, per run
            try:
                if p.lstat().st_mtime < _now() - 3600:
                    _unlink(p)
            except OSError:
                continue
        entries = []
        for p in (Path(self.root) / FORMAT).glob("*/*"):
            try:
                st = p.lstat()
            except OSError:
                continue
            if p.suffix == ".tmp" and st.st_mtime < _now() - 3600:
                _unlink(p)  # left by an interrupted write
                continue
            entries.append((st.st_mtime, st.st_size, p))
        total = sum(size for _, size, _ in entries)
        over = 0
        for _, size, p in sorted(entries):
            if total - over <= self.max_bytes:
                break
            if _unlink(p):
                over += size
        return freed + over


def usable(key: str, data: bytes, base_dir: str | os.PathLike) -> tuple[Any, list, Any] | None:
    """(value, reads, extra) of the entry `data` if it is whole, stored under `key`, and every
    file it read is unchanged in `base_dir`; None otherwise."""
    found = whole(key, data)
    return found if found is not None and fresh(found[1], base_dir) else None


def whole(key: str, data: bytes) -> tuple[Any, list, Any] | None:
    """(value, reads, extra) of the entry `data` if it is whole and stored under `key`; None
    when it is torn, corrupt or another key's."""
    import shapely

    try:
        return decode(key, data)
    except (ValueError, KeyError, TypeError, AttributeError, shapely.errors.GEOSException):
        return None


def fresh(reads: list, base_dir: str | os.PathLike) -> bool:
    """Every file an entry's value read is unchanged in `base_dir` (the scene's folder)."""
    return all(file_sha256(os.path.join(base_dir, r)) == h for r, h in reads)


def _now() -> float:
    import time

    return time.time()


def _unlink(p: Path) -> bool:
    try:
        p.unlink()
        return True
    except OSError:
        return False
