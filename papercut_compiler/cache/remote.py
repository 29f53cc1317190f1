"""A node cache shared through object storage: an S3-compatible bucket, or a read-only HTTPS
mirror, behind the local folder.

`TieredCache` looks in its local folder first. On a local miss it fetches the entry from the
remote store, checks that the header names this key and that the body's sha256 is the one the
header records, decodes it, and only then writes it to the local folder and uses it (when the
files it read are unchanged in the scene's folder, as for a local entry). A remote entry that
fails those checks (a torn or truncated upload, a corrupt or misplaced object) is never used:
it is dropped, deleted from the remote when the mode allows writing, and the node is computed.
A computed value is written to the local folder and then uploaded under the same key.

A local hit is published too, when the mode allows writing and the remote has not got it: a
folder filled by builds without the remote (a laptop that then joins the bucket) gives its
entries to the other runners instead of keeping them. Each such key costs one existence check
(a HEAD, up to ten at once for a scene's keys), and, only when it is absent, the same single
PUT of the bytes just read and checked from the local folder. What the remote is known to hold
(fetched, uploaded, or found by a check) is remembered across runs in the local folder
(`remote-known/URL-HASH/`, an empty file a key), so a warm build asks nothing a second time:
a CI runner, whose entries all came from the bucket, never checks. If the bucket later loses
an entry (a lifecycle rule), the runner that remembers it just does not upload it again. A
check that is refused (403: credentials that may write but not read, or not list the bucket,
which then answers 403 for a missing key) counts as absent, so such a runner uploads its hits
again on each run. Read mode never checks nor uploads. A warm build looks up only the nodes
it needs (the root, when it is cached), so after a scene is built `share` offers the local
entries of all its nodes the same way: the operands' entries reach the remote too, for the
runner whose scene differs from this one in a single leaf.

Publishing relies on S3's atomic single PUT: an entry is uploaded whole in one PutObject
request (entries are far below s3fs's 100 MB multipart threshold), and S3 and its compatible
stores make an object visible only once its whole body has arrived, checked against the
request's content length and checksum. A reader therefore sees the old object or the new one,
never a part of one, and an upload that dies midway leaves no object at all. Two runners
racing on one key both write a whole entry; for a node that reads no file both are the same
bytes (the key is the content address of everything that shapes the value), and for one that
reads files the entry records their hashes, which every reader checks. A temporary key renamed
into place would cost a copy and a delete per entry and leave orphans when killed, for no
gain over that guarantee.

A remote that is slow, down or refuses us never fails a build: each request has the connect
and read timeouts of `RemoteSpec.timeout` and no retries, and the first failure prints one
warning line and switches the remote off for the rest of the run: in this process, and, via a
marker file in the local folder named by the run's token, in the other worker processes of the
same build. Credentials come from the usual chain of botocore (environment, ~/.aws, instance
roles), never from a scene or the URL, and are never printed: warnings name the bucket and the
kind of failure, not the exception's text (which may quote an endpoint URL).

fsspec and s3fs are imported only when a remote is first used, so `papercut check` stays fast.
"""

from __future__ import annotations

import hashlib
import os
import sys
from collections.abc import Iterable
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .entry import FORMAT, header
from .local import NodeCache, fresh, whole

MODES = ("read", "write", "readwrite")
ASKING = 10  # existence checks in flight at once (botocore's pool holds 10 connections)


@dataclass(frozen=True)
class RemoteSpec:
    """Where the shared store is and how it may be used; picklable, for worker processes."""

    url: str  # s3://bucket/prefix, https://host/path (no credentials, no query)
    mode: str = "readwrite"  # read, write or readwrite
    timeout: float = 5.0  # seconds, for connecting and for each read
    run: str = ""  # one build: its processes share the remote being switched off

    @property
    def scheme(self) -> str:
        return self.url.split("://", 1)[0]

    @property
    def reads(self) -> bool:
        return self.mode in ("read", "readwrite")

    @property
    def writes(self) -> bool:
        return self.mode in ("write", "readwrite") and self.scheme in ("s3", "s3a")


class RemoteStore:
    """The remote store's entries by key, through fsspec; every failure is a miss."""

    def __init__(self, spec: RemoteSpec, local_root: Path):
        self.spec = spec
        self.off = ""  # why the remote is off for this run ("" while it is on)
        self.read_only = not spec.writes
        self.marker = _marker(spec, local_root)
        self._fs: Any = None
        self._said: set[str] = set()
        self._known: set[str] = set()  # keys the remote holds or was checked for, this run
        # the keys it is known to hold, across runs (see the module's docstring)
        self._ledger = Path(local_root) / "remote-known" / hashlib.sha256(spec.url.encode()).hexdigest()[:16]
        self.requests = 0

    def _path(self, key: str) -> str:
        base = self.spec.url.split("://", 1)[1] if self.spec.scheme in ("s3", "s3a") else self.spec.url
        return f"{base.rstrip('/')}/{FORMAT}/{key[:2]}/{key}.wkb"

    def _client(self) -> Any:
        if self._fs is None:
            t = self.spec.timeout
            if self.spec.scheme in ("s3", "s3a"):
                import s3fs

                self._fs = s3fs.S3FileSystem(
                    skip_instance_cache=True,
                    max_concurrency=1,  # one GET per entry, not a HEAD for its size first
                    config_kwargs={
                        "connect_timeout": t,
                        "read_timeout": t,
                        "retries": {"max_attempts": 1, "mode": "standard"},
                    },
                )
                self._fs.retries = 1  # s3fs's own retry loop, on top of botocore's
            else:
                import aiohttp
                from fsspec.implementations.http import HTTPFileSystem

                timeout = aiohttp.ClientTimeout(total=4 * t, sock_connect=t, sock_read=t)
                self._fs = HTTPFileSystem(skip_instance_cache=True, client_kwargs={"timeout": timeout})
        return self._fs

    def _usable(self) -> bool:
        if self.off:
            return False
        if self.marker is not None and self.marker.exists():
            self.off = "another process of this build found it down"
            return False
        return True

    def fetch(self, key: str) -> bytes | None:
        """The bytes stored under `key`, or None (absent, denied, the remote off or failing).
        A denied read is a miss: a bucket answers 403 for a missing key to a reader who may
        not list it, and a public bucket's website does the same."""
        if not self.spec.reads or not self._usable():
            return None
        self.requests += 1
        try:
            data = self._client().cat_file(self._path(key))
        except FileNotFoundError as exc:
            if _code(exc) == "NoSuchBucket":  # every read would miss, and every write fail
                self._down(exc)
            return None
        except Exception as exc:  # noqa: BLE001 - a remote that fails is a slower build
            if _denied(exc):
                self._once("denied", f"the remote cache {self.spec.url} denied a read (access denied: a missing entry without permission to list the bucket, or credentials it does not accept); entries it denies are computed")
            else:
                self._down(exc)
            return None
        self._holds(key)
        return data

    def knows(self, key: str) -> bool:
        """Whether `key` needs no more asking: asked this run, or known from an earlier run to
        be held by the remote."""
        if key in self._known:
            return True
        if (self._ledger / key[:2] / key).exists():
            self._known.add(key)
            return True
        return False

    def _holds(self, key: str) -> None:
        """Remember, for later runs too, that the remote holds `key`."""
        self._known.add(key)
        try:
            (self._ledger / key[:2]).mkdir(parents=True, exist_ok=True)
            (self._ledger / key[:2] / key).touch()
        except OSError:
            pass  # a folder we cannot write: remembered for this run only

    def _forget(self, key: str) -> None:
        self._known.discard(key)
        try:
            (self._ledger / key[:2] / key).unlink()
        except OSError:
            pass

    def missing(self, keys: list[str]) -> list[str]:
        """Those of `keys` the remote has not got (or refuses to say), in order, asking about
        each key at most once per run and about up to `ASKING` keys at a time."""
        ask = [k for k in dict.fromkeys(keys) if not self.knows(k)]
        if self.read_only or not ask or not self._usable():
            return []
        import asyncio

        from fsspec.asyn import sync

        self._known.update(ask)
        self.requests += len(ask)
        fs = self._client()

        async def head(gate: asyncio.Semaphore, key: str) -> str | BaseException | None:
            bucket, _, name = self._path(key).partition("/")
            async with gate:
                try:
                    await fs._call_s3("head_object", Bucket=bucket, Key=name)
                except FileNotFoundError:
                    return key
                except Exception as exc:  # noqa: BLE001
                    return key if _denied(exc) else exc
            return None

        async def every() -> list:
            gate = asyncio.Semaphore(ASKING)
            return await asyncio.gather(*(head(gate, k) for k in ask))

        try:
            answers = sync(fs.loop, every)
        except Exception as exc:  # noqa: BLE001
            answers = [exc]
        failed = [a for a in answers if isinstance(a, BaseException)]
        if failed:
            self._down(failed[0])
            return []
        for key, answer in zip(ask, answers, strict=True):
            if answer is None:  # the remote has it
                self._holds(key)
        return [a for a in answers if isinstance(a, str)]

    def publish(self, key: str, data: bytes) -> bool:
        """Upload a whole entry under `key` in one PUT (see the module's docstring)."""
        if self.read_only or not self._usable():
            return False
        self.requests += 1
        try:
            self._client().pipe_file(self._path(key), data)
        except Exception as exc:  # noqa: BLE001
            if _denied(exc):
                self.read_only = True
                self._once("read-only", f"the remote cache {self.spec.url} refused a write (access denied); only reading it for the rest of this run")
            else:
                self._down(exc)
            return False
        self._holds(key)
        return True

    def drop(self, key: str) -> None:
        """Delete the entry under `key` (one that is not whole), when writing is allowed."""
        if self.read_only or not self._usable():
            return
        self.requests += 1
        self._forget(key)
        try:
            self._client().rm_file(self._path(key))
        except FileNotFoundError:
            pass
        except Exception as exc:  # noqa: BLE001
            if _denied(exc):
                self.read_only = True
            else:
                self._down(exc)

    def _down(self, exc: BaseException) -> None:
        """Switch the remote off for this run, saying so once for the whole build."""
        self.off = _reason(exc, self.spec.timeout)
        self._once("down", f"the remote cache {self.spec.url} failed ({self.off}); building without it for the rest of this run")

    def _once(self, kind: str, text: str) -> None:
        """Print `text` as a warning unless this process or another worker of this build (by
        the marker file of `kind`) said it already."""
        if kind in self._said:
            return
        self._said.add(kind)
        if self.marker is not None:
            mark = self.marker if kind == "down" else self.marker.with_name(f"{self.marker.name}.{kind}")
            try:
                mark.parent.mkdir(parents=True, exist_ok=True)
                os.close(os.open(mark, os.O_CREAT | os.O_EXCL | os.O_WRONLY, 0o644))
            except FileExistsError:
                return  # another worker of this build said it
            except OSError:
                _unmarked[0] += 1
        else:
            _unmarked[0] += 1
        _warn(text)


_unmarked = [0]
"""Warnings this process printed without a marker file (no run token, or an unwritable local
folder): `warnings_said` counts them with the markers."""


def _marker(spec: RemoteSpec, local_root: Path) -> Path | None:
    """The marker file of a run's remote (its warnings' other kinds add a suffix), or None
    without a run token."""
    if not spec.run:
        return None
    token = hashlib.sha256(f"{spec.url}\n{spec.run}".encode()).hexdigest()[:32]
    return Path(local_root) / "remote-off" / token


def warnings_said(spec: RemoteSpec, local_root: Path) -> int:
    """How many warning lines the remote printed in the run `spec.run`, by this process and
    by every worker of the run: each kind is said once and leaves its marker file, so the
    build's summary line can count lines printed in other processes."""
    mark = _marker(spec, local_root)
    found = 0
    if mark is not None and mark.parent.is_dir():
        found = sum(1 for p in mark.parent.iterdir() if p.name == mark.name or p.name.startswith(f"{mark.name}."))
    return found + _unmarked[0]


def _denied(exc: BaseException) -> bool:
    """A refusal (HTTP 403) rather than a failure: the store is up but will not do this."""
    return isinstance(exc, PermissionError) or getattr(exc, "status", None) == 403


def _reason(exc: BaseException, timeout: float) -> str:
    """The kind of failure, in words that quote nothing from the exception (no URLs)."""
    import asyncio
    import socket

    names = {type(c).__name__ for c in _chain(exc)}
    if _code(exc) == "NoSuchBucket":
        return "no such bucket"
    if "NoCredentialsError" in names:
        return "no credentials: set AWS_ACCESS_KEY_ID and AWS_SECRET_ACCESS_KEY, or AWS_PROFILE"
    if isinstance(exc, asyncio.TimeoutError | socket.timeout | TimeoutError) or any(
        "Timeout" in n for n in names
    ):
        return f"no answer within {timeout:g} s"
    if any("Connect" in n or "Connection" in n for n in names) or isinstance(exc, ConnectionError):
        return "cannot connect"
    if isinstance(exc, PermissionError):
        return "access denied"
    return type(exc).__name__


def _code(exc: BaseException) -> str:
    """The S3 error code (NoSuchKey, NoSuchBucket, ...) behind an exception, or ''."""
    for c in _chain(exc):
        response = getattr(c, "response", None)
        if isinstance(response, dict):
            return str(response.get("Error", {}).get("Code", ""))
    return ""


def _chain(exc: BaseException) -> list[BaseException]:
    seen: list[BaseException] = []
    while exc is not None and exc not in seen and len(seen) < 10:
        seen.append(exc)
        exc = exc.__cause__ or exc.__context__
    return seen


def _warn(text: str) -> None:
    print(f"papercut: warning: {text}", file=sys.stderr, flush=True)


_STORES: dict[tuple, RemoteStore] = {}


def store_for(spec: RemoteSpec, local_root: Path) -> RemoteStore:
    """One store (one client, one on/off state) per process, remote and local folder: a batch
    build makes a cache for each scene, and the remote stays off from one scene to the next."""
    key = (os.getpid(), spec, str(local_root))
    if key not in _STORES:
        _STORES[key] = RemoteStore(spec, local_root)
    return _STORES[key]


@dataclass
class TieredCache(NodeCache):
    """The local folder `root` in front of the remote store of `remote`."""

    remote: RemoteSpec | None = None
    fetched: int = 0  # entries the remote served
    dropped: int = 0  # remote entries that were not whole
    published: int = 0  # entries uploaded (computed here, or local hits the remote lacked)

    @property
    def store(self) -> RemoteStore | None:
        return store_for(self.remote, Path(self.root)) if self.remote is not None else None

    def _lookup(self, key: str, base_dir: str | os.PathLike) -> tuple[Any, list, Any] | None:
        found = super()._lookup(key, base_dir)
        store = self.store
        if found is not None or store is None:
            return found
        data = store.fetch(key)
        if data is None:
            return None
        found = whole(key, data)
        if found is None:
            self.dropped += 1
            store.drop(key)
            return None
        self._store(key, data)
        if not fresh(found[1], base_dir):
            return None  # made from other files than this folder's
        self.fetched += 1
        return found

    def _used(self, key: str, data: bytes) -> None:
        """A local hit is offered to the remote with the bytes read and checked here."""
        self._offer({key: data})

    def _made(self, key: str, data: bytes) -> None:
        """A computed entry is uploaded (it is new: the remote was looked in first)."""
        store = self.store
        if store is not None and store.publish(key, data):
            self.published += 1

    def share(self, keys: Iterable[str]) -> None:
        """Offer the whole local entries of `keys` (a built scene's nodes, most of which a warm
        build did not look up) to the remote; a key already asked about costs nothing."""
        store = self.store
        if store is None or store.read_only:
            return
        entries = {}
        for key in sorted(set(keys)):
            if store.knows(key):
                continue
            try:
                data = self._path(key).read_bytes()
                header(key, data)
            except (OSError, ValueError):
                continue  # not cached here, or not whole: nothing to give
            entries[key] = data
        self._offer(entries)

    def _offer(self, entries: dict[str, bytes]) -> None:
        """Upload those of the local `entries` (key -> bytes) the remote has not got, when the
        mode allows writing: one existence check per key per run (`RemoteStore.missing`)."""
        store = self.store
        if store is None or store.read_only:
            return
        for key in store.missing(list(entries)):
            if store.publish(key, entries[key]):
                self.published += 1
