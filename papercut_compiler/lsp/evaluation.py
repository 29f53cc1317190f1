"""Background evaluation: jobs for the worker process, one at a time, and stale ones stopped.

When the text of a document changes while its evaluation runs, that evaluation is of no use
any more. If it is a long one (it has run for STOP_AFTER seconds, or the document's last one
took that long: a photograph's connectivity can take many), its worker is ended at once and a
spare worker, started and warmed beforehand, takes its place, so the next evaluation does not
wait for the libraries to import. A short one is left to finish (its answer is dropped): ending
it would cost more than it saves, a new worker warming up for seconds. The server's event
loop only awaits here; it never blocks.
"""

from __future__ import annotations

import asyncio
import contextlib
import itertools
import json
import sys
import time
from collections.abc import Awaitable, Callable
from typing import Any

STOP_AFTER = 1.0  # seconds: an evaluation this long is stopped when its text changes
_LINE_LIMIT = 1 << 27  # one answer is one line; a design that breaks badly has many messages


class Worker:
    """One worker process (papercut_compiler.lsp.worker)."""

    def __init__(self, proc: asyncio.subprocess.Process):
        self.proc = proc
        self.ready = False
        self.ended = False  # stopped, or its output ended: it takes no more jobs

    @classmethod
    async def spawn(cls, cache: str | None) -> Worker:
        argv = [sys.executable, "-m", "papercut_compiler.lsp.worker"]
        if cache:
            argv += ["--cache", cache]
        proc = await asyncio.create_subprocess_exec(
            *argv,
            stdin=asyncio.subprocess.PIPE,
            stdout=asyncio.subprocess.PIPE,
            limit=_LINE_LIMIT,
        )
        return cls(proc)

    @property
    def alive(self) -> bool:
        """Whether it can take a job. Not only by its exit status: that comes a moment after
        it was killed or its output ended (asyncio's child watcher), and a job sent in that
        moment was lost, never answered."""
        return not self.ended and self.proc.returncode is None

    async def send(self, job: dict) -> None:
        assert self.proc.stdin is not None
        self.proc.stdin.write((json.dumps(job) + "\n").encode())
        await self.proc.stdin.drain()

    async def receive(self) -> dict | None:
        """The next answer, or None once the process has ended."""
        assert self.proc.stdout is not None
        line = await self.proc.stdout.readline()
        if not line:
            self.ended = True
            return None
        return json.loads(line)

    async def warmed(self) -> bool:
        """Wait for the worker to say it has warmed up; False if it ended first."""
        while not self.ready:
            answer = await self.receive()
            if answer is None:
                return False
            self.ready = bool(answer.get("ready"))
        return True

    def stop(self) -> None:
        self.ended = True
        if self.proc.returncode is None:
            with contextlib.suppress(ProcessLookupError):
                self.proc.kill()


class Evaluator:
    """Runs evaluation jobs in a worker; `cancel(uri)` ends the one running for `uri`."""

    def __init__(self, cache: str | None):
        self.cache = cache
        self.current: Worker | None = None
        self.spare: asyncio.Task | None = None  # a worker being started, to take over
        self.lock = asyncio.Lock()
        self.running: tuple[str, int] | None = None  # (uri, version) being evaluated
        self.started = 0.0  # when it started (time.monotonic)
        self.took: dict[str, float] = {}  # uri -> seconds its last evaluation took
        self.ids = itertools.count(1)
        self.cancelled = 0
        self.closed = False  # no worker is started once the server shuts down

    def start(self) -> None:
        """Start the first worker, warming up while the editor opens its documents."""
        if self.current is None and self.spare is None and not self.closed:
            self.spare = asyncio.ensure_future(Worker.spawn(self.cache))

    def _keep_a_spare(self) -> None:
        """Start a spare worker (after the first evaluation, not to slow it down)."""
        if self.spare is None and not self.closed:
            self.spare = asyncio.ensure_future(Worker.spawn(self.cache))

    async def _worker(self) -> Worker:
        """The worker for the next job: the current one while it lives, else the spare (one
        started now if there is none: a worker that died before it was ready left none)."""
        if self.current is not None and self.current.alive:
            return self.current
        if self.spare is None:
            self.spare = asyncio.ensure_future(Worker.spawn(self.cache))
        self.current, self.spare = await self.spare, None
        return self.current

    def cancel(self, uri: str) -> bool:
        """End the evaluation of `uri` if a long one runs (its text changed). True if it did."""
        if self.running is None or self.running[0] != uri or self.current is None:
            return False
        if max(time.monotonic() - self.started, self.took.get(uri, 0.0)) < STOP_AFTER:
            return False
        self.current.stop()
        self.cancelled += 1
        return True

    async def evaluate(
        self,
        uri: str,
        version: int,
        job: dict,
        on_answer: Callable[[dict], Awaitable[None] | None],
        wanted: Callable[[], bool] = lambda: True,
        on_start: Callable[[int], None] = lambda pid: None,
    ) -> bool:
        """Run `job`, calling `on_start` with the worker's process id once it has the job
        and `on_answer` with each answer (diagnostics, then the figures, which come last),
        unless it is no longer `wanted` once its turn comes. False if it was not run, or was
        cancelled (or its worker died) before the end."""
        async with self.lock:
            if self.closed:
                return False
            worker = await self._worker()
            if not await worker.warmed() or not wanted():
                return False
            self.running, self.started = (uri, version), time.monotonic()
            try:
                job = {**job, "id": next(self.ids)}
                try:
                    await worker.send(job)
                except (BrokenPipeError, ConnectionResetError):
                    return False
                on_start(worker.proc.pid)
                while True:
                    answer = await worker.receive()
                    if answer is None:
                        return False
                    if answer.get("id") != job["id"]:
                        continue  # the rest of an earlier job's answers, left unread
                    if answer.get("final"):  # the figures that follow take a moment
                        self.took[uri] = time.monotonic() - self.started
                        self.running = None
                    done = on_answer(answer)
                    if asyncio.iscoroutine(done):
                        await done
                    if "figures" in answer:
                        return True
            finally:
                if self.running is not None:
                    self.took[uri] = time.monotonic() - self.started
                self.running = None
                self._keep_a_spare()

    async def close(self) -> None:
        """End the workers, and start none from now on. (An evaluation that the close ended
        used to start a spare as it finished; the server's exit then cancelled that spare in
        the middle of its start, and the cancelled subprocess start was seen to wait for ever
        under Python 3.11: the server never exited.)"""
        self.closed = True
        if self.current is not None:
            self.current.stop()
        if self.spare is not None:
            spare: Any = await self.spare
            spare.stop()
