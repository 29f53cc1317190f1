"""A small client that drives `papercut lsp` over stdio as an editor would: for the tests,
the benchmark (bench/editor.py), and trying the server by hand.

It starts the server as a subprocess, initializes it, and keeps what the server sends unasked:
published diagnostics by document, and the `papercut/evaluated`, `papercut/evaluating` and
`papercut/figures` notices, in queues a caller can wait on: points in the server's work to
wait for, where a clock would be a guess.
"""

from __future__ import annotations

import asyncio
import contextlib
import sys
from pathlib import Path
from typing import Any

from lsprotocol import types
from pygls.lsp.client import LanguageClient


async def _forward(stream: asyncio.StreamReader | None, log: list[str] | None) -> None:
    """Copy the server's standard error to ours (the log an editor would show), and each of
    its lines to `log` when one is kept."""
    if stream is None:
        return
    while line := await stream.readline():
        text = line.decode("utf-8", "replace")
        sys.stderr.write(text)
        if log is not None:
            log.append(text)


BOUND = 60  # seconds: a server that does not answer its start or its shutdown by then never
# will (a loaded machine takes seconds, not minutes)


class SceneClient:
    """An LSP client session with one server process."""

    def __init__(
        self,
        *server_args: str,
        options: dict | None = None,
        related: bool = True,
        keep_log: bool = False,
    ):
        self.args = server_args
        self.log: list[str] | None = [] if keep_log else None  # the server's standard error
        # with keep_log, what the server sent unasked, in order: ("diagnostics" or
        # "evaluated", the parameters)
        self.received: list[tuple[str, Any]] | None = [] if keep_log else None
        self.options = options  # initialization options, e.g. {"preview": "on-open"}
        self.related = related  # whether it says it shows diagnostics' related information
        self.client = LanguageClient("papercut-test-client", "1")
        self.diagnostics: dict[str, asyncio.Queue] = {}
        self.evaluated: dict[str, asyncio.Queue] = {}
        self.evaluating: dict[str, asyncio.Queue] = {}  # the worker has a version's job
        self.figures: dict[str, asyncio.Queue] = {}  # a version's figures (for hover) came
        self.versions: dict[str, int] = {}
        self.shown: asyncio.Queue = asyncio.Queue()  # pages the server asked to show

        @self.client.feature(types.WINDOW_SHOW_DOCUMENT)
        def show_document(params: types.ShowDocumentParams) -> types.ShowDocumentResult:
            self.shown.put_nowait(params)
            return types.ShowDocumentResult(success=True)

        @self.client.feature(types.TEXT_DOCUMENT_PUBLISH_DIAGNOSTICS)
        def published(params: types.PublishDiagnosticsParams) -> None:
            self._queue(self.diagnostics, params.uri).put_nowait(params)
            if self.received is not None:
                self.received.append(("diagnostics", params))

        @self.client.feature("papercut/evaluated")
        def evaluated(params: Any) -> None:
            self._queue(self.evaluated, params.uri).put_nowait(params)
            if self.received is not None:
                self.received.append(("evaluated", params))

        @self.client.feature("papercut/evaluating")
        def evaluating(params: Any) -> None:
            self._queue(self.evaluating, params.uri).put_nowait(params)

        @self.client.feature("papercut/figures")
        def figures(params: Any) -> None:
            self._queue(self.figures, params.uri).put_nowait(params)

    @staticmethod
    def _queue(table: dict, uri: str) -> asyncio.Queue:
        return table.setdefault(uri, asyncio.Queue())

    async def __aenter__(self) -> SceneClient:
        await self.client.start_io(sys.executable, "-m", "papercut_compiler", "lsp", *self.args)
        # pygls's client pipes the server's standard error and never reads it: once the pipe
        # is full the server (and its workers, which share it) would block. Pass it on.
        self._stderr = asyncio.ensure_future(_forward(self.client._server.stderr, self.log))
        try:
            await asyncio.wait_for(self._initialize(), BOUND)
        except BaseException:
            await self._end(kill=True)
            raise
        return self

    async def _initialize(self) -> None:
        await self.client.initialize_async(
            types.InitializeParams(
                process_id=None,
                root_uri=None,
                initialization_options=self.options,
                capabilities=types.ClientCapabilities(
                    window=types.WindowClientCapabilities(
                        show_document=types.ShowDocumentClientCapabilities(support=True)
                    ),
                    text_document=types.TextDocumentClientCapabilities(
                        publish_diagnostics=types.PublishDiagnosticsClientCapabilities(
                            version_support=True, related_information=self.related
                        )
                    )
                ),
            )
        )
        self.client.initialized(types.InitializedParams())

    async def __aexit__(self, *exc: object) -> None:
        try:
            await asyncio.wait_for(self.client.shutdown_async(None), BOUND)
            self.client.exit(None)
        except BaseException:
            await self._end(kill=True)  # it would wait for its exit notice for ever
            raise
        if not await self._end(kill=False):
            raise TimeoutError(f"the language server did not end within {BOUND} s of its exit notice")

    async def _end(self, kill: bool) -> bool:
        """Wait up to BOUND for the server process to end (killed first if `kill`, or when it
        has not ended by then), then close the session; whether it ended by itself. (pygls's
        stop waits for the process without a bound.)"""
        proc = self.client._server
        if kill:
            with contextlib.suppress(ProcessLookupError):
                proc.kill()
        try:
            await asyncio.wait_for(proc.wait(), BOUND)
            ended = True
        except TimeoutError:
            with contextlib.suppress(ProcessLookupError):
                proc.kill()
            await proc.wait()
            ended = False
        await self.client.stop()
        self._stderr.cancel()
        return ended

    def open(self, path: str | Path, text: str | None = None) -> str:
        """Open a scene (its text from disk unless given); its URI."""
        p = Path(path).resolve()
        uri = p.as_uri()
        self.versions[uri] = 1
        self.client.text_document_did_open(
            types.DidOpenTextDocumentParams(
                text_document=types.TextDocumentItem(
                    uri=uri,
                    language_id="yaml",
                    version=1,
                    text=p.read_text(encoding="utf-8") if text is None else text,
                )
            )
        )
        return uri

    def change(self, uri: str, text: str) -> int:
        """Replace the whole text (as editors that send full changes do); the new version."""
        self.versions[uri] += 1
        self.client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(
                    uri=uri, version=self.versions[uri]
                ),
                content_changes=[types.TextDocumentContentChangeWholeDocument(text=text)],
            )
        )
        return self.versions[uri]

    def edit(self, uri: str, old: str, new: str) -> int:
        """Send the change from `old` to `new` as one range replacement (as editors that send
        incremental changes do: the lines and UTF-16 characters of the part that differs);
        the new version."""
        a = 0
        while a < min(len(old), len(new)) and old[a] == new[a]:
            a += 1
        b = 0
        while b < min(len(old), len(new)) - a and old[len(old) - 1 - b] == new[len(new) - 1 - b]:
            b += 1
        self.versions[uri] += 1
        change = types.TextDocumentContentChangePartial(
            range=types.Range(_position(old, a), _position(old, len(old) - b)),
            text=new[a : len(new) - b],
        )
        self.client.text_document_did_change(
            types.DidChangeTextDocumentParams(
                text_document=types.VersionedTextDocumentIdentifier(
                    uri=uri, version=self.versions[uri]
                ),
                content_changes=[change],
            )
        )
        return self.versions[uri]

    async def close(self, uri: str, timeout: float = 60) -> list[types.PublishDiagnosticsParams]:
        """Close `uri` and wait for the server's empty set that says it is closed (the only
        set without a version). What was published before it, some perhaps still on its way
        when the close was sent, is taken from the queue and returned: whatever comes after
        belongs to a later opening."""
        self.client.text_document_did_close(
            types.DidCloseTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri))
        )
        queue = self._queue(self.diagnostics, uri)
        before = []
        while True:
            params = await asyncio.wait_for(queue.get(), timeout)
            if params.version is None and not params.diagnostics:
                return before
            before.append(params)

    def save(self, uri: str) -> None:
        self.client.text_document_did_save(
            types.DidSaveTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri))
        )

    async def diagnostics_for(
        self, uri: str, version: int | None = None, timeout: float = 60
    ) -> list[types.Diagnostic]:
        """The diagnostics the server publishes next for `uri` (at `version`, if given)."""
        while True:
            params = await asyncio.wait_for(self._queue(self.diagnostics, uri).get(), timeout)
            if version is None or params.version == version:
                return list(params.diagnostics)

    async def evaluated_for(
        self, uri: str, version: int, timeout: float = 120, final: bool = True
    ) -> Any:
        """Wait for the design of `uri` at `version` to be evaluated: its first notice (the
        evaluation's), or with `final` the one after the whole check. The notice."""
        while True:
            notice = await asyncio.wait_for(self._queue(self.evaluated, uri).get(), timeout)
            if notice.version == version and (notice.final or not final):
                return notice

    async def evaluating_for(self, uri: str, version: int, timeout: float = 120) -> Any:
        """Wait until the worker has been given the job of `uri` at `version` (the server
        then counts how long it runs, for stopping it). The notice."""
        while True:
            notice = await asyncio.wait_for(self._queue(self.evaluating, uri).get(), timeout)
            if notice.version == version:
                return notice

    async def figures_for(self, uri: str, version: int, timeout: float = 120) -> Any:
        """Wait until the figures of `uri` at `version` have come (after its whole check):
        a hover from then on shows them. The notice."""
        while True:
            notice = await asyncio.wait_for(self._queue(self.figures, uri).get(), timeout)
            if notice.version == version:
                return notice

    async def latest(self, uri: str) -> list[types.Diagnostic]:
        """The last diagnostics published so far for `uri` (waiting for none)."""
        queue = self._queue(self.diagnostics, uri)
        last = None
        while not queue.empty():
            last = queue.get_nowait()
        return list(last.diagnostics) if last is not None else []


def _position(text: str, offset: int) -> types.Position:
    """The protocol's position (line, UTF-16 character) of a character offset in `text`."""
    line = text.count("\n", 0, offset)
    start = text.rfind("\n", 0, offset) + 1
    return types.Position(line=line, character=len(text[start:offset].encode("utf-16-le")) // 2)
