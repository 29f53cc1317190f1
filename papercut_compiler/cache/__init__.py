"""The node cache: content-addressed values of scene nodes, kept between builds and machines.

`local.NodeCache` is a folder of entries (`entry` says what one holds); `remote.TieredCache`
puts a shared S3-compatible bucket or a read-only HTTPS mirror behind such a folder; `spec`
reads a `--cache` URL into one of the two. A cached build gives the same bytes as a cold one.
"""

from __future__ import annotations

from .entry import FORMAT
from .entry import precisions as _precisions
from .local import DEFAULT_MAX_BYTES, NodeCache, file_sha256
from .remote import RemoteSpec, TieredCache
from .spec import CacheUrlError, open_cache, parse_cache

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
