"""The node cache shared through object storage, against a real S3-compatible server on the
loopback (moto's server mode, started and stopped here on a free port): builds in different
folders share it and give the same bytes, a runner with an empty local folder is served
entirely from it, a torn upload is never used, a remote that stops, hangs or was never there
leaves a correct build and one warning, read mode writes nothing, and no credential is printed.
"""

from __future__ import annotations

import http.server
import logging
import shutil
import signal
import socket
import subprocess
import sys
import threading
from pathlib import Path

import pytest
from conftest import SCENES, copy_scenes, run_cli, tree

pytest.importorskip("s3fs", reason="s3fs is a dependency of the package (pip install -e .)")
moto_server = pytest.importorskip("moto.server", reason="moto[server] is in the test extra (pip install -e '.[test]')")

from papercut_compiler.cache import (  # noqa: E402
    CacheUrlError,
    NodeCache,
    RemoteSpec,
    TieredCache,
    parse_cache,
)
from papercut_compiler.pipeline import compile_scene  # noqa: E402

SECRET = "pc-test-secret-7f3a91"  # the secret key the tests' server is given; never printed
NAMES = (
    "xor.yaml",
    "fig11_xor.yaml",
    "operators.yaml",
    "fig9_letters.yaml",
    "fig7_tilings.yaml",
    *(f"figure10/{p.name}" for p in sorted((SCENES / "figure10").glob("*.yaml"))),
)
SMALL = ("xor.yaml", "operators.yaml", "fig11_xor.yaml")


def _free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return s.getsockname()[1]


class _S3:
    """A moto server on the loopback and a bucket in it."""

    def __init__(self, monkeypatch, tmp_path: Path, bucket: str = "papercut-ci"):
        logging.getLogger("werkzeug").setLevel(logging.ERROR)
        self.port = _free_port()
        self.endpoint = f"http://127.0.0.1:{self.port}"
        self.server = moto_server.ThreadedMotoServer(ip_address="127.0.0.1", port=self.port, verbose=False)
        self.server.start()
        self.running = True
        import urllib.request

        # moto keeps its buckets in the process: start from none
        urllib.request.urlopen(urllib.request.Request(f"{self.endpoint}/moto-api/reset", method="POST"), timeout=30)
        for name, value in {
            "AWS_ENDPOINT_URL": self.endpoint,
            "AWS_ACCESS_KEY_ID": "pc-test-key-id",
            "AWS_SECRET_ACCESS_KEY": SECRET,
            "AWS_DEFAULT_REGION": "us-east-1",
            "AWS_CONFIG_FILE": str(tmp_path / "no-aws-config"),
            "AWS_SHARED_CREDENTIALS_FILE": str(tmp_path / "no-aws-credentials"),
            "AWS_EC2_METADATA_DISABLED": "true",
        }.items():
            monkeypatch.setenv(name, value)
        import boto3

        self.client = boto3.client("s3")
        self.bucket = bucket
        self.client.create_bucket(Bucket=bucket)

    def keys(self) -> list[str]:
        found = self.client.list_objects_v2(Bucket=self.bucket).get("Contents", [])
        return sorted(o["Key"] for o in found)

    def stop(self) -> None:
        if self.running:
            self.server.stop()
            self.running = False


@pytest.fixture
def s3(monkeypatch, tmp_path):
    server = _S3(monkeypatch, tmp_path)
    yield server
    server.stop()






def _spec(s3: _S3, prefix: str = "ci", mode: str = "readwrite", timeout: float = 5.0, run: str = "") -> RemoteSpec:
    return RemoteSpec(f"s3://{s3.bucket}/{prefix}", mode, timeout, run)


def _said(result: subprocess.CompletedProcess) -> str:
    return result.stdout + result.stderr


def _warnings(text: str) -> list[str]:
    return [line for line in text.splitlines() if line.startswith("papercut: warning:")]


@pytest.fixture(scope="module")
def small_cold(tmp_path_factory) -> dict[str, bytes]:
    """The outputs of SMALL built with no cache at all (what every cached build must equal)."""
    root = tmp_path_factory.mktemp("cold")
    result = run_cli("build", *copy_scenes(root, SMALL), "-o", str(root / "out"), "-q", "--no-cache")
    assert result.returncode == 0, result.stderr[-3000:]
    return tree(root / "out")


# --- URLs -------------------------------------------------------------------------------


def test_urls_name_a_folder_a_bucket_or_a_mirror(tmp_path):
    assert parse_cache(str(tmp_path / "c"), "L") == (tmp_path / "c", None)
    local, spec = parse_cache("s3://my-bucket/ci/cache/", "L")
    assert local == Path("L") and spec.url == "s3://my-bucket/ci/cache" and spec.mode == "readwrite"
    assert spec.reads and spec.writes
    assert parse_cache("s3://my-bucket", "L", "read")[1].writes is False
    mirror = parse_cache("https://cache.example.org/papercut", "L")[1]
    assert mirror.mode == "read" and not mirror.writes
    for bad, said in [
        ("s3://AKIAXX:%s@my-bucket/p" % SECRET, "credentials"),
        ("https://user:%s@cache.example.org/" % SECRET, "credentials"),
        ("https://cache.example.org/p?X-Amz-Signature=%s" % SECRET, "query"),
        ("http://cache.example.org/p", "loopback"),
        ("ftp://cache.example.org/p", "ftp://"),
        ("s3://UPPER_case/p", "bucket"),
        ("https://cache.example.org:99999/p", "cannot be read"),  # the fuzzer's: a warning at run time
        ("https://cache.example.org:x/p", "cannot be read"),
        ("https://cache example.org/p", "cannot be read"),
    ]:
        with pytest.raises(CacheUrlError) as exc:
            parse_cache(bad, "L")
        assert said in str(exc.value) and SECRET not in str(exc.value)
    with pytest.raises(CacheUrlError, match="read-only"):
        parse_cache("https://cache.example.org/p", "L", "readwrite")
    with pytest.raises(CacheUrlError, match="timeout"):
        parse_cache("s3://my-bucket/p", "L", None, 0)


def test_a_url_with_credentials_is_refused_in_one_line_without_repeating_them(tmp_path):
    result = run_cli("build", str(SCENES / "xor.yaml"), "-o", str(tmp_path / "out"), "--cache", f"s3://AKIAXX:{SECRET}@bkt/p")
    assert result.returncode == 2
    assert SECRET not in _said(result) and len(result.stderr.strip().splitlines()) == 1
    assert "credentials" in result.stderr and not (tmp_path / "out").exists()


# --- sharing ----------------------------------------------------------------------------


def test_two_folders_share_the_bucket_and_build_the_same_bytes(s3, tmp_path):
    url = f"s3://{s3.bucket}/ci"
    a, b = tmp_path / "a", tmp_path / "b"
    a_scenes, b_scenes = copy_scenes(a, NAMES), copy_scenes(b, NAMES)
    first = run_cli("build", *a_scenes, "-o", str(a / "out"), "-q", "-j", "2", "--cache", url, "--cache-local", str(a / "local"))
    assert first.returncode == 0, first.stderr[-3000:]
    assert s3.keys() and all(k.startswith("ci/v2/") and k.endswith(".wkb") for k in s3.keys())
    second = run_cli("build", *b_scenes[::-1], "-o", str(b / "out"), "-q", "-j", "1", "--cache", url, "--cache-local", str(b / "local"))
    assert second.returncode == 0, second.stderr[-3000:]
    assert tree(b / "out") == tree(a / "out")
    for result in (first, second):
        assert SECRET not in _said(result) and not _warnings(_said(result))
    made = {(p.name, p.read_bytes()) for p in (a / "out").rglob("*") if p.is_file()}

    # a third runner, its local folder empty: every node comes from the bucket
    c_scenes = copy_scenes(tmp_path / "c", NAMES)
    for scene in c_scenes:
        cache = TieredCache(tmp_path / "c" / "local", remote=_spec(s3))
        build = compile_scene(scene, cache=cache)
        assert cache.computed == [] and cache.misses == 0, scene
        assert cache.fetched == cache.hits > 0 and cache.published == 0
        assert {(n, d) for n, d in build.files.items()} <= made, scene
    # and again from the local folder alone, the bucket untouched
    store = TieredCache(tmp_path / "c" / "local", remote=_spec(s3)).store  # one per process
    before = store.requests
    assert before > 0
    for scene in c_scenes:
        cache = TieredCache(tmp_path / "c" / "local", remote=_spec(s3))
        compile_scene(scene, cache=cache)
        assert cache.computed == [] and cache.fetched == 0
    assert store.requests == before

    # a read-only mirror of a cache folder (any static file server) serves a fourth runner
    handler = lambda *args: http.server.SimpleHTTPRequestHandler(*args, directory=str(a / "local"))  # noqa: E731
    mirror = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=mirror.serve_forever, daemon=True).start()
    try:
        local, spec = parse_cache(f"http://127.0.0.1:{mirror.server_address[1]}/", tmp_path / "d")
        for scene in copy_scenes(tmp_path / "d", NAMES):
            cache = TieredCache(local, remote=spec)
            build = compile_scene(scene, cache=cache)
            assert cache.computed == [] and cache.fetched == cache.hits > 0
            assert {(n, d) for n, d in build.files.items()} <= made, scene
    finally:
        mirror.shutdown()
        mirror.server_close()


def test_write_mode_never_reads_and_read_mode_never_writes(s3, tmp_path):
    scene = SCENES / "xor.yaml"
    reader = TieredCache(tmp_path / "r", remote=_spec(s3, mode="read"))
    compile_scene(scene, cache=reader)
    assert reader.computed and s3.keys() == [] and reader.published == 0
    assert list((tmp_path / "r").rglob("*.wkb"))  # the local folder is still filled

    writer = TieredCache(tmp_path / "w", remote=_spec(s3, mode="write"))
    compile_scene(scene, cache=writer)
    assert writer.published == len(s3.keys()) > 0
    again = TieredCache(tmp_path / "w2", remote=_spec(s3, mode="write"))
    compile_scene(scene, cache=again)
    assert again.computed and again.fetched == 0  # write mode does not read

    fresh = TieredCache(tmp_path / "r2", remote=_spec(s3, mode="read"))
    compile_scene(scene, cache=fresh)
    assert fresh.computed == [] and fresh.fetched > 0


def test_read_mode_from_the_environment_leaves_the_bucket_empty(s3, tmp_path, monkeypatch):
    """PAPERCUT_CACHE and PAPERCUT_CACHE_LOCAL name the cache, and fsspec's
    FSSPEC_S3_ENDPOINT_URL the endpoint (an endpoint not reached would be a warning)."""
    monkeypatch.delenv("AWS_ENDPOINT_URL")
    scenes = copy_scenes(tmp_path, SMALL)
    env = {
        "PAPERCUT_CACHE": f"s3://{s3.bucket}/pr",
        "PAPERCUT_CACHE_LOCAL": str(tmp_path / "local"),
        "FSSPEC_S3_ENDPOINT_URL": s3.endpoint,
    }
    result = run_cli("build", *scenes, "-o", str(tmp_path / "out"), "-q", "-j", "2", "--cache-mode", "read", env=env)
    assert result.returncode == 0, result.stderr[-3000:]
    assert s3.keys() == [] and list((tmp_path / "local").rglob("*.wkb"))
    assert not _warnings(_said(result)) and SECRET not in _said(result)
    checked = run_cli("check", "--design", scenes[0], "--cache-mode", "read", env=env)  # as build's
    assert checked.returncode == 0 and checked.stdout.endswith(": ok\n"), _said(checked)
    assert s3.keys() == [] and not _warnings(_said(checked)) and SECRET not in _said(checked)


def _entries(local: Path) -> dict[str, bytes]:
    """The entries of a local cache folder, by their path under a bucket's prefix."""
    return {p.relative_to(local).as_posix(): p.read_bytes() for p in sorted(local.glob("v*/*/*.wkb"))}


def test_a_folder_filled_without_the_bucket_is_published_by_its_hits(s3, tmp_path, small_cold):
    """Issue #15: runner A builds with its local folder only, then with the bucket (all local
    hits): the bucket gets every entry, and runner B, its folder empty, computes nothing."""
    url = f"s3://{s3.bucket}/ci"
    a = tmp_path / "a"
    scenes = copy_scenes(a, SMALL)
    alone = run_cli("build", *scenes, "-o", str(a / "out0"), "-q", "--cache", str(a / "local"))
    assert alone.returncode == 0, alone.stderr[-3000:]
    entries = _entries(a / "local")
    assert entries and s3.keys() == []

    # read mode neither checks nor uploads a hit
    read = run_cli("build", *scenes, "-o", str(a / "out1"), "-q", "--cache", url, "--cache-local", str(a / "local"), "--cache-mode", "read")
    assert read.returncode == 0 and not _warnings(_said(read)), _said(read)
    assert s3.keys() == []

    joined = run_cli("build", *scenes, "-o", str(a / "out2"), "-q", "-j", "2", "--cache", url, "--cache-local", str(a / "local"))
    assert joined.returncode == 0 and not _warnings(_said(joined)), _said(joined)
    assert SECRET not in _said(joined)
    assert s3.keys() == sorted(f"ci/{k}" for k in entries)
    for k, data in entries.items():  # the very bytes of the local folder
        assert s3.client.get_object(Bucket=s3.bucket, Key=f"ci/{k}")["Body"].read() == data
    assert tree(a / "out0") == tree(a / "out2") == small_cold
    assert _entries(a / "local") == entries

    # once the bucket has them, the local folder remembers it: a later run asks nothing
    store = TieredCache(a / "local", remote=_spec(s3)).store
    asked = []
    for _ in range(2):
        for scene in scenes:
            cache = TieredCache(a / "local", remote=_spec(s3))
            compile_scene(scene, cache=cache)
            assert cache.computed == [] and cache.published == 0 and cache.fetched == 0
        asked.append(store.requests)
    assert asked == [0, 0]
    assert s3.keys() == sorted(f"ci/{k}" for k in entries)
    # forgotten (another folder's ledger), a hit costs one check per key per run, once
    for ledger in (a / "local" / "remote-known").glob("*"):
        shutil.rmtree(ledger)
    store.__init__(store.spec, a / "local")
    asked = []
    for _ in range(2):
        for scene in scenes:
            cache = TieredCache(a / "local", remote=_spec(s3))
            compile_scene(scene, cache=cache)
            assert cache.computed == [] and cache.published == 0
        asked.append(store.requests)
    assert 0 < asked[0] <= len(entries) and asked[1] == asked[0]  # the second round asks nothing
    assert len(list((a / "local" / "remote-known").rglob("*/*/*"))) == asked[0]  # remembered

    # runner B, its folder empty, is served entirely from the bucket
    made = {(Path(name).name, data) for name, data in small_cold.items()}
    b_scenes = copy_scenes(tmp_path / "b", SMALL)
    for scene in b_scenes:
        cache = TieredCache(tmp_path / "b" / "local", remote=_spec(s3))
        build = compile_scene(scene, cache=cache)
        assert cache.computed == [] and cache.misses == 0, scene
        assert cache.fetched == cache.hits > 0 and cache.published == 0
        assert set(build.files.items()) <= made, scene
    assert _entries(tmp_path / "b" / "local").items() <= entries.items()  # what it needed, as A had it


def test_publishing_hits_to_a_remote_that_is_down_is_one_warning(s3, tmp_path, small_cold):
    root = tmp_path / "a"
    scenes = copy_scenes(root, SMALL)
    assert run_cli("build", *scenes, "-o", str(root / "out0"), "-q", "--cache", str(root / "local")).returncode == 0
    s3.stop()
    result = run_cli(
        "build", *scenes, "-o", str(root / "out"), "-q", "-j", "2",
        "--cache", f"s3://{s3.bucket}/ci", "--cache-local", str(root / "local"), "--cache-timeout", "2",
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert tree(root / "out") == small_cold
    warned = _warnings(_said(result))
    assert len(warned) == 1 and "cannot connect" in warned[0], _said(result)
    assert SECRET not in _said(result)


def test_runners_racing_on_the_same_keys_leave_only_whole_entries(s3, tmp_path, small_cold):
    """Two builds of the same scenes at once, both local folders empty: both compute and
    upload every node, each object ends whole under its own key, and the outputs agree."""
    from papercut_compiler.cache.entry import header

    want = small_cold
    url = f"s3://{s3.bucket}/race"
    procs = []
    for name in ("a", "b"):
        root = tmp_path / name
        command = [sys.executable, "-m", "papercut_compiler", "build", *copy_scenes(root, SMALL), "-o", str(root / "out"), "-q"]
        procs.append(subprocess.Popen([*command, "--cache", url, "--cache-local", str(root / "local")], stderr=subprocess.PIPE, text=True))
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err[-3000:]
        assert not _warnings(err) and SECRET not in err
    assert tree(tmp_path / "a" / "out") == tree(tmp_path / "b" / "out") == want
    keys = s3.keys()
    assert keys
    for k in keys:
        header(Path(k).stem, s3.client.get_object(Bucket=s3.bucket, Key=k)["Body"].read())  # ValueError if not whole


def test_a_mirror_that_denies_missing_entries_is_read_and_said_once(tmp_path, capsys):
    """A static host that answers 403 for what it does not have (a bucket's website does):
    those are misses, said once, and the mirror is still used for what it has."""
    full = tmp_path / "full"
    want = compile_scene(SCENES / "xor.yaml", cache=NodeCache(full)).files

    class Denying(http.server.SimpleHTTPRequestHandler):
        def __init__(self, *args, **kw):
            super().__init__(*args, directory=str(full), **kw)

        def send_error(self, code, message=None, explain=None):
            super().send_error(403 if code == 404 else code, message, explain)

        def log_message(self, *args):
            pass

    mirror = http.server.ThreadingHTTPServer(("127.0.0.1", 0), Denying)
    threading.Thread(target=mirror.serve_forever, daemon=True).start()
    try:
        local, spec = parse_cache(f"http://127.0.0.1:{mirror.server_address[1]}", tmp_path / "x", run="denied")
        capsys.readouterr()
        first = TieredCache(local, remote=spec)
        assert compile_scene(SCENES / "operators.yaml", cache=first).files  # nothing of it there
        assert first.computed and first.fetched == 0 and not first.store.off
        second = TieredCache(local, remote=spec)
        assert compile_scene(SCENES / "xor.yaml", cache=second).files == want
        assert second.computed == [] and second.fetched > 0
        warned = _warnings(capsys.readouterr().err)
        assert len(warned) == 1 and "denied a read" in warned[0]
    finally:
        mirror.shutdown()
        mirror.server_close()


# --- torn entries -----------------------------------------------------------------------


def _filled(s3: _S3, tmp_path: Path) -> tuple[list[str], dict[str, bytes]]:
    """xor.yaml built once through the bucket: its remote keys and their bytes."""
    cache = TieredCache(tmp_path / "first", remote=_spec(s3))
    want = compile_scene(SCENES / "xor.yaml", cache=cache).files
    keys = s3.keys()
    assert cache.published == len(keys) > 0
    return keys, want


@pytest.mark.parametrize("mode", ["readwrite", "read"])
def test_a_truncated_remote_entry_is_dropped_and_recomputed(s3, tmp_path, mode):
    keys, want = _filled(s3, tmp_path)
    cut = {}
    for k in keys:  # every entry cut short, as an upload that stopped would leave it
        whole = s3.client.get_object(Bucket=s3.bucket, Key=k)["Body"].read()
        cut[k] = whole[: len(whole) // 2]
        s3.client.put_object(Bucket=s3.bucket, Key=k, Body=cut[k])
    cache = TieredCache(tmp_path / "second", remote=_spec(s3, mode=mode))
    assert compile_scene(SCENES / "xor.yaml", cache=cache).files == want
    assert cache.fetched == 0 and cache.dropped > 0 and cache.computed
    kept = {k: s3.client.get_object(Bucket=s3.bucket, Key=k)["Body"].read() for k in s3.keys()}
    if mode == "read":  # not deleted, not replaced
        assert kept == cut
        assert cache.published == 0
    else:  # replaced by whole entries, which the next runner uses
        third = TieredCache(tmp_path / "third", remote=_spec(s3))
        assert compile_scene(SCENES / "xor.yaml", cache=third).files == want
        assert third.computed == [] and third.dropped == 0


def test_an_entry_under_another_key_is_not_used(s3, tmp_path):
    keys, want = _filled(s3, tmp_path)
    bodies = [s3.client.get_object(Bucket=s3.bucket, Key=k)["Body"].read() for k in keys]
    for k, body in zip(keys, bodies[1:] + bodies[:1], strict=True):  # each entry under its neighbour's key
        s3.client.put_object(Bucket=s3.bucket, Key=k, Body=body)
    cache = TieredCache(tmp_path / "second", remote=_spec(s3))
    assert compile_scene(SCENES / "xor.yaml", cache=cache).files == want
    assert cache.fetched == 0 and cache.dropped == len(keys)


KILLED_UPLOAD = """
import os, signal, socket, sys
port, key, path = int(sys.argv[1]), sys.argv[2], sys.argv[3]
body = open(path, "rb").read()
s = socket.create_connection(("127.0.0.1", port))
head = f"PUT /{key} HTTP/1.1\\r\\nHost: 127.0.0.1:{port}\\r\\nContent-Length: {len(body)}\\r\\n\\r\\n"
s.sendall(head.encode() + body[: len(body) // 2])
os.kill(os.getpid(), signal.SIGKILL)
"""


def test_a_process_killed_mid_upload_leaves_nothing_usable(s3, tmp_path):
    keys, want = _filled(s3, tmp_path)
    entries = {k: s3.client.get_object(Bucket=s3.bucket, Key=k)["Body"].read() for k in keys}
    for k in keys:
        s3.client.delete_object(Bucket=s3.bucket, Key=k)
    for k, data in entries.items():
        (tmp_path / "entry").write_bytes(data)
        killed = subprocess.run(
            [sys.executable, "-c", KILLED_UPLOAD, str(s3.port), f"{s3.bucket}/{k}", str(tmp_path / "entry")],
            timeout=60,
        )
        assert killed.returncode == -signal.SIGKILL
    # the server may take a moment to see the connection close; wait for it by a request
    assert all(k not in s3.keys() for k in keys)
    cache = TieredCache(tmp_path / "second", remote=_spec(s3))
    assert compile_scene(SCENES / "xor.yaml", cache=cache).files == want
    assert cache.fetched == 0 and cache.computed and cache.published == len(keys)


PUBLISH = """
import sys
from pathlib import Path
from papercut_compiler.cache.remote import RemoteSpec, RemoteStore
data = Path(sys.argv[3]).read_bytes()
if RemoteStore(RemoteSpec(sys.argv[1], timeout=60), Path(sys.argv[2])).publish(sys.argv[4], data):
    print("published")
"""


class _HalfwayProxy:
    """A TCP proxy to the server that forwards a request's first `limit` bytes, then holds the
    rest: the client is then mid-upload, for as long as the test likes. The server's answers
    (a 100 Continue) go back as they come."""

    def __init__(self, upstream: int, limit: int):
        self.upstream, self.limit = upstream, limit
        self.listener = socket.socket()
        self.listener.bind(("127.0.0.1", 0))
        self.listener.listen(4)
        self.port = self.listener.getsockname()[1]
        self.halfway = threading.Event()
        self.done = threading.Event()
        threading.Thread(target=self._serve, daemon=True).start()

    def _serve(self) -> None:
        client, _ = self.listener.accept()
        server = socket.create_connection(("127.0.0.1", self.upstream))

        def back() -> None:
            try:
                while data := server.recv(65536):
                    client.sendall(data)
            except OSError:
                pass

        threading.Thread(target=back, daemon=True).start()
        sent = 0
        try:
            while True:
                data = client.recv(65536)
                if not data:
                    break  # the client is gone
                if sent + len(data) >= self.limit:
                    server.sendall(data[: self.limit - sent])
                    sent = self.limit
                    self.halfway.set()
                    continue  # hold the rest
                server.sendall(data)
                sent += len(data)
        except OSError:
            pass
        finally:
            server.close()
            client.close()
            self.done.set()


def test_our_upload_killed_midway_leaves_no_object(s3, tmp_path, monkeypatch):
    keys, want = _filled(s3, tmp_path)
    key = keys[0]
    data = s3.client.get_object(Bucket=s3.bucket, Key=key)["Body"].read()
    s3.client.delete_object(Bucket=s3.bucket, Key=key)
    data = data + b"\0" * 2_000_000  # long enough to be cut in the middle of its body
    (tmp_path / "entry").write_bytes(data)
    proxy = _HalfwayProxy(s3.port, 1_000_000)
    env = {**__import__("os").environ, "AWS_ENDPOINT_URL": f"http://127.0.0.1:{proxy.port}"}
    node = Path(key).stem
    uploader = subprocess.Popen(
        [sys.executable, "-c", PUBLISH, f"s3://{s3.bucket}/ci", str(tmp_path / "l"), str(tmp_path / "entry"), node],
        env=env, stdout=subprocess.PIPE, text=True,
    )
    try:
        assert proxy.halfway.wait(120), "the upload never got halfway"
    finally:
        uploader.send_signal(signal.SIGKILL)
        out, _ = uploader.communicate(timeout=60)
    assert "published" not in out
    assert proxy.done.wait(60)
    assert key not in s3.keys()
    cache = TieredCache(tmp_path / "second", remote=_spec(s3))
    assert compile_scene(SCENES / "xor.yaml", cache=cache).files == want


# --- a remote that fails ----------------------------------------------------------------


def test_the_server_stopped_mid_build_leaves_a_correct_build_and_one_warning(s3, tmp_path, capsys, small_cold):
    from papercut_compiler.batch import BuildOptions, build_scenes
    from papercut_compiler.cli import scene_files

    want = small_cold
    root = tmp_path / "warm"
    files = scene_files(copy_scenes(root, SMALL))
    options = BuildOptions(out=root / "out", cache_dir=root / "local", cache_remote=_spec(s3, run="stopped"))
    seen = []

    def progress(result, done, total):
        seen.append(result.status)
        s3.stop()  # after the first scene

    capsys.readouterr()
    results = build_scenes(files, options, progress)
    assert [r.code for r in results] == [0] * len(SMALL) and seen == ["built"] * len(SMALL)
    said = capsys.readouterr()
    assert tree(root / "out") == want
    warned = _warnings(said.out + said.err)
    assert len(warned) == 1 and "cannot connect" in warned[0] and f"s3://{s3.bucket}/ci" in warned[0]
    assert SECRET not in said.out + said.err


def test_a_remote_that_was_never_there_is_said_once_by_all_workers(s3, tmp_path, small_cold):
    want = small_cold
    s3.stop()
    root = tmp_path / "down"
    result = run_cli(
        "build", *copy_scenes(root, SMALL), "-o", str(root / "out"), "-q", "-j", "2",
        "--cache", f"s3://{s3.bucket}/ci", "--cache-local", str(root / "local"), "--cache-timeout", "2",
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert tree(root / "out") == want
    assert len(_warnings(_said(result))) == 1, _said(result)
    assert SECRET not in _said(result)


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_the_summary_line_counts_the_remote_warning(tmp_path, monkeypatch, small_cold, jobs):
    """The remote's one warning line is counted in the build's summary line, whichever
    process printed it (regression: the summary said 0 warnings under the warning)."""
    monkeypatch.setenv("AWS_ENDPOINT_URL", f"http://127.0.0.1:{_free_port()}")  # nothing listens
    monkeypatch.setenv("AWS_ACCESS_KEY_ID", "pc-test-key-id")
    monkeypatch.setenv("AWS_SECRET_ACCESS_KEY", SECRET)
    monkeypatch.setenv("AWS_DEFAULT_REGION", "us-east-1")
    monkeypatch.setenv("AWS_EC2_METADATA_DISABLED", "true")
    root = tmp_path / "closed"
    result = run_cli(
        "build", *copy_scenes(root, SMALL), "-o", str(root / "out"), "-j", jobs,
        "--cache", "s3://closed/ci", "--cache-local", str(root / "local"), "--cache-timeout", "1",
    )
    assert result.returncode == 0, result.stderr[-3000:]
    assert tree(root / "out") == small_cold
    warned = _warnings(_said(result))
    assert len(warned) == 1 and "cannot connect" in warned[0], _said(result)
    summary = [line for line in result.stdout.splitlines() if line.startswith("papercut: ") and " built;" in line]
    assert summary == [f"papercut: {len(SMALL)} built; 0 errors, 1 warning, 0 notes"], result.stdout


def test_a_bucket_that_does_not_exist_is_said_once_not_taken_for_misses(s3, tmp_path, capsys):
    want = compile_scene(SCENES / "xor.yaml", cache=NodeCache(tmp_path / "plain")).files
    capsys.readouterr()
    spec = RemoteSpec("s3://no-such-bucket/ci", "read", 5.0, "missing")
    for scene in ("xor.yaml", "operators.yaml"):
        cache = TieredCache(tmp_path / "local", remote=spec)
        files = compile_scene(SCENES / scene, cache=cache).files
        assert cache.computed and cache.fetched == 0
        if scene == "xor.yaml":
            assert files == want
    assert cache.store.requests == 1 and cache.store.off == "no such bucket"
    warned = _warnings(capsys.readouterr().err)
    assert len(warned) == 1 and "no such bucket" in warned[0]


def test_a_remote_that_never_answers_times_out_once(tmp_path, monkeypatch, capsys):
    """A server that accepts connections and says nothing: each request would hang without
    the read timeout."""
    listener = socket.socket()
    listener.bind(("127.0.0.1", 0))
    listener.listen(16)
    held: list[socket.socket] = []

    def accept():
        while True:
            try:
                conn, _ = listener.accept()
            except OSError:
                return
            held.append(conn)

    threading.Thread(target=accept, daemon=True).start()
    monkeypatch.setenv("AWS_ENDPOINT_URL", f"http://127.0.0.1:{listener.getsockname()[1]}")
    monkeypatch.setenv("AWS_ACCESS_KEY_ID", "pc-test-key-id")
    monkeypatch.setenv("AWS_SECRET_ACCESS_KEY", SECRET)
    monkeypatch.setenv("AWS_DEFAULT_REGION", "us-east-1")
    monkeypatch.setenv("AWS_EC2_METADATA_DISABLED", "true")
    try:
        want = compile_scene(SCENES / "xor.yaml", cache=NodeCache(tmp_path / "plain")).files
        capsys.readouterr()
        cache = TieredCache(tmp_path / "local", remote=RemoteSpec("s3://silent/ci", "readwrite", 0.5, "hang"))
        assert compile_scene(SCENES / "xor.yaml", cache=cache).files == want
        assert cache.store.requests == 1 and cache.store.off  # one request, then off
        said = capsys.readouterr()
        warned = _warnings(said.err)
        assert len(warned) == 1 and "no answer within 0.5 s" in warned[0]
    finally:
        listener.close()
        for conn in held:
            conn.close()


def test_prune_removes_the_markers_of_old_runs(tmp_path):
    import os

    old, new = tmp_path / "remote-off" / "a", tmp_path / "remote-off" / "b"
    old.parent.mkdir()
    old.write_bytes(b"")
    new.write_bytes(b"")
    os.utime(old, (1_000_000, 1_000_000))
    NodeCache(tmp_path).prune()
    assert not old.exists() and new.exists()


def test_check_does_not_import_the_remote_libraries():
    code = (
        "import sys; from papercut_compiler.cli import main; "
        f"main(['check', {str(SCENES / 'xor.yaml')!r}, '--cache', 's3://bkt/p']); "
        "print(sorted(m for m in ('s3fs', 'fsspec', 'aiobotocore', 'botocore') if m in sys.modules))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr[-2000:]
    assert result.stdout.strip().splitlines()[-1] == "[]"
