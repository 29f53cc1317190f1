"""The node cache: content-addressed values of scene nodes, kept between builds and machines.

`local.NodeCache` is a folder of entries (`entry` says what one holds); `remote.TieredCache`
puts a shared S3-compatible bucket or a read-only HTTPS mirror behind such a folder; `spec`
reads a `--cache` URL into one of the two. A cached build gives the same bytes as a cold one.

The names below are imported from their modules on first use: a build without a cache (and
every build hashes its inputs with `file_sha256`) does not load the remote store's code.
"""

from __future__ import annotations

import importlib
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from .entry import FORMAT
    from .entry import precisions as _precisions
    from .local import DEFAULT_MAX_BYTES, NodeCache, file_sha256
    from .remote import RemoteSpec, TieredCache
    from .spec import CacheUrlError, open_cache, parse_cache

_WHERE: dict[str, tuple[str, str]] = {
    "FORMAT": ("entry", "FORMAT"),
    "_precisions": ("entry", "precisions"),
    "DEFAULT_MAX_BYTES": ("local", "DEFAULT_MAX_BYTES"),
    "NodeCache": ("local", "NodeCache"),
    "file_sha256": ("local", "file_sha256"),
    "RemoteSpec": ("remote", "RemoteSpec"),
    "TieredCache": ("remote", "TieredCache"),
    "CacheUrlError": ("spec", "CacheUrlError"),
    "open_cache": ("spec", "open_cache"),
    "parse_cache": ("spec", "parse_cache"),
}
"""Each public name -> (its module in this package, its name there)."""

__all__ = [
    "DEFAULT_MAX_BYTES",
    "FORMAT",
    "CacheUrlError",
    "NodeCache",
    "RemoteSpec",
    "TieredCache",
    "_precisions",
    "file_sha256",
    "open_cache",
    "parse_cache",
]


def __getattr__(name: str) -> Any:
    where = _WHERE.get(name)
    if where is None:
        raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
    value = getattr(importlib.import_module(f"{__name__}.{where[0]}"), where[1])
    globals()[name] = value
    return value
