"""The live preview beside the editor: one `papercut preview` process per scene, started when
the editor asks (the code lens at the top of a scene, the `papercut.openPreview` command, or
`"preview": "on-open"` in the initialization options), ended with the server.

A process of its own, not a thread: a photograph's build then never holds the server's
interpreter while the user types. The page it serves redraws on every save.
"""

from __future__ import annotations

import re
import subprocess
import sys
import threading
import time

COMMAND = "papercut.openPreview"
_URL = re.compile(r"(http://127\.0\.0\.1:\d+/)")
START_SECONDS = 30.0  # the preview prints its address before its first build


class PreviewError(Exception):
    """The preview could not be started; the message says why, for the editor."""


class Previews:
    """The running previews, by scene path."""

    def __init__(self, cache: str | None, allow_dirs: tuple[str, ...] = ()):
        self.cache = cache
        self.allow_dirs = allow_dirs
        self.running: dict[str, tuple[subprocess.Popen, str]] = {}
        self.lock = threading.Lock()
        self.closed = False  # the server shuts down: no preview is started any more

    def command(self, path: str) -> list[str]:
        args = [sys.executable, "-m", "papercut_compiler", "preview", path]
        args += ["--cache", self.cache] if self.cache else ["--no-cache"]
        for d in self.allow_dirs:
            args += ["--allow-dir", d]
        return args

    def open(self, path: str) -> str:
        """The page of `path`'s preview, started if it is not running (blocks until it
        listens: call it from a thread)."""
        with self.lock:
            if self.closed:  # an open that came as the server shut down: its process, in a
                # session of its own, would outlive the server
                raise PreviewError(f"the preview of {path} was not started: the server is shutting down")
            found = self.running.get(path)
            if found is not None and found[0].poll() is None:
                return found[1]
            proc = subprocess.Popen(
                self.command(path),
                stdin=subprocess.DEVNULL,
                stdout=subprocess.PIPE,
                stderr=subprocess.DEVNULL,
                text=True,
                start_new_session=True,  # the editor's Ctrl-C is not the preview's
            )
            url = _first_url(proc)
            if url is None:
                _end(proc)
                raise PreviewError(f"the preview of {path} did not start")
            # the preview prints a line per build: keep reading, or its pipe fills and it waits
            threading.Thread(target=_drain, args=(proc,), daemon=True).start()
            self.running[path] = (proc, url)
            return url

    def close(self) -> None:
        with self.lock:
            self.closed = True
            for proc, _ in self.running.values():
                _end(proc)
            self.running.clear()


def _first_url(proc: subprocess.Popen) -> str | None:
    deadline = time.monotonic() + START_SECONDS
    while time.monotonic() < deadline:
        line = proc.stdout.readline()
        if not line:
            return None  # it ended (a bad scene path, a port it could not have)
        found = _URL.search(line)
        if found:
            return found.group(1)
    return None


def _drain(proc: subprocess.Popen) -> None:
    for _ in proc.stdout:
        pass


def _end(proc: subprocess.Popen) -> None:
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=5)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait()
