"""What `--cache URL` names: a local folder, an S3-compatible bucket, or a read-only mirror.

A URL is checked here, before any build starts, so a mistake is one line and not a build that
silently runs without its cache. A URL that carries credentials (`s3://KEY:SECRET@bucket`) is
refused without being repeated: credentials come from the environment and config that
botocore reads (AWS_ACCESS_KEY_ID, AWS_PROFILE, ~/.aws, instance roles), so they never sit in
a command line, a CI log or a scene. The endpoint of a store that is not AWS comes from the
same place (AWS_ENDPOINT_URL, `endpoint_url` in ~/.aws/config, or fsspec's
FSSPEC_S3_ENDPOINT_URL). Plain `http://` is accepted only on the loopback: what a mirror
serves is used as built output, so it must come over a channel nobody can rewrite.
"""

from __future__ import annotations

import re
from pathlib import Path
from urllib.parse import urlsplit

from .local import DEFAULT_MAX_BYTES, NodeCache
from .remote import MODES, RemoteSpec, TieredCache

LOOPBACK = ("127.0.0.1", "localhost", "::1")
_BUCKET = re.compile(r"[a-z0-9][a-z0-9.\-]{1,61}[a-z0-9]")


class CacheUrlError(ValueError):
    """A `--cache` URL or option that cannot be used; the message is one line."""


def parse_cache(
    url: str, local: str | Path, mode: str | None = None, timeout: float = 5.0, run: str = ""
) -> tuple[Path, RemoteSpec | None]:
    """The local folder and the remote store (None for a plain folder) that `url` names.
    `local` is the local level in front of a remote store; `mode` is read, write or
    readwrite (None: readwrite, or read for a mirror)."""
    if mode is not None and mode not in MODES:
        raise CacheUrlError(f"--cache-mode is one of {', '.join(MODES)}")
    if not 0 < timeout <= 600:
        raise CacheUrlError("--cache-timeout is a number of seconds above 0 and at most 600")
    if "://" not in url:
        return Path(url), None
    scheme = url.split("://", 1)[0].lower()
    try:
        parts = urlsplit(url)
        host = parts.hostname
        parts.port  # noqa: B018 (raises ValueError for a port that is not 0..65535)
        if host is not None and (not host.isprintable() or any(c.isspace() for c in host)):
            raise ValueError(host)
    except ValueError:
        raise CacheUrlError("--cache: the URL cannot be read (a folder, s3://bucket/prefix or https://host/path)") from None
    if "@" in parts.netloc:
        raise CacheUrlError(
            "--cache: a URL with credentials in it is refused (not repeated here): give them "
            "through the environment or ~/.aws, as AWS_ACCESS_KEY_ID and AWS_SECRET_ACCESS_KEY"
        )
    if parts.query or parts.fragment:
        raise CacheUrlError("--cache: a URL with a query or fragment is refused (it may carry a token): name the bucket and prefix only")
    if scheme == "file":
        return Path(parts.path), None
    path = parts.path.strip("/")
    if scheme in ("s3", "s3a"):
        if not _BUCKET.fullmatch(parts.netloc):
            raise CacheUrlError("--cache: s3:// needs a bucket name (3 to 63 of a-z, 0-9, '.', '-'): s3://bucket/prefix")
        spec_url = f"s3://{parts.netloc}/{path}" if path else f"s3://{parts.netloc}"
        return Path(local), RemoteSpec(spec_url, mode or "readwrite", timeout, run)
    if scheme in ("https", "http"):
        if not host:
            raise CacheUrlError(f"--cache: {scheme}:// needs a host: {scheme}://host/path")
        if scheme == "http" and host not in LOOPBACK:
            raise CacheUrlError("--cache: plain http:// is refused except on the loopback (its entries are used as built output); use https://")
        if mode not in (None, "read"):
            raise CacheUrlError(f"--cache: an {scheme}:// mirror is read-only: use --cache-mode read (the default for it)")
        netloc = parts.netloc.lower()
        spec_url = f"{scheme}://{netloc}/{path}" if path else f"{scheme}://{netloc}"
        return Path(local), RemoteSpec(spec_url, "read", timeout, run)
    raise CacheUrlError(f"--cache: {scheme}:// is not a cache this reads: a folder, s3://bucket/prefix or https://host/path")


def open_cache(
    root: str | Path, max_bytes: int = DEFAULT_MAX_BYTES, remote: RemoteSpec | None = None
) -> NodeCache:
    """The node cache in the folder `root`, with the remote store `remote` behind it."""
    if remote is None:
        return NodeCache(Path(root), max_bytes)
    return TieredCache(Path(root), max_bytes, remote=remote)
