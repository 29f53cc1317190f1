"""The server: the protocol's features wired to the modules that answer them.

Diagnostics come in three stages, each published as soon as it is known and each followed,
for the design's two, by a `papercut/evaluated` notice (`stage` "verdict" or "final"; clients
may show it, the benchmark and the tests wait for it):

1. on open, change and save, the document is checked at once (`check`: YAML, schema,
   references, files) from its unsaved text;
2. the design is evaluated in the worker through the node cache, at once for the first change
   after a pause (an edit of a number, a save) when the worker is idle, else after a pause in
   typing (DEBOUNCE), so that a burst of keystrokes costs one evaluation more, not one each,
   and a stale evaluation is dropped or stopped (evaluation.py): the verdict (one piece, on
   the sheet?, and what the nodes said of their work) comes as soon as the evaluation ends;
3. then the manufacturability rules (and repair), which measure the whole design again and
   can take seconds on a large one.

Two more notices mark points a client can wait on (the tests do, instead of a clock): a
`papercut/evaluating` notice when the worker has been given a version's job (with the worker's
process id, for a profiler such as `py-spy dump --pid`), and a `papercut/figures` one when
the figures hover shows for that version have come.

Every set published for a version of the text holds only what was found on that version: the
design's diagnostics of an earlier text are dropped when the text changes, not kept until the
new evaluation replaces them, so no diagnostic outlives its fix (its position would be the old
text's, too). A design that falls apart lists each piece's place as related information at
the operator when the client shows related information, else in the message."""

from __future__ import annotations

import asyncio
import contextlib
import os
import re
import time
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from typing import Any

from lsprotocol import types
from pygls.exceptions import JsonRpcInvalidParams
from pygls.lsp.server import LanguageServer
from pygls.workspace.position_codec import ServerTextPosition, ServerTextRange

from ..errors import Diagnostic, PapercutError, Position
from . import actions, completion, diagnostics, hover, symbols
from .evaluation import Evaluator
from .preview import COMMAND as PREVIEW
from .preview import PreviewError, Previews
from .tokens import Span, text_of

DEBOUNCE = 0.3  # seconds without typing before the design is evaluated
_NAME = re.compile(r"^[A-Za-z_][\w\-]*$")
_OF_THE_VERDICT = diagnostics.VERDICT_CODES | {"note"}  # what an evaluation says again


@dataclass
class Document:
    """What the server knows of one open document."""

    version: int = 0
    scene: list[Diagnostic] = field(default_factory=list)  # from check
    design: list[Diagnostic] = field(default_factory=list)  # from the last evaluation
    design_version: int = -1  # the version of the text `design` was found on
    published: list[types.Diagnostic] = field(default_factory=list)
    index: symbols.SceneIndex | None = None  # of the last text that parsed
    figures: dict[str, Any] = field(default_factory=dict)
    figures_due: asyncio.Event | None = None  # set once the last check's figures have come
    pending: asyncio.Task | None = None
    changed: float = float("-inf")  # when the text last changed (time.monotonic)
    evaluating: int | None = None  # the version whose evaluation is due or running
    ticket: int = 0  # counts the evaluations asked for; `evaluating` is the last one's


def _check(path: str, text: str, allow_dirs: tuple[str, ...], wanted=lambda: True):
    """The diagnostics of `check` on `text`, and its index (None if it is not YAML); None
    when the text is no longer `wanted` as the check's turn comes (a newer text came while
    it waited for a thread: in a burst of changes only the last ones are checked)."""
    from ..pipeline import check_scene

    if not wanted():
        return None

    try:
        check_scene(path, None, allow_dirs, text=text)
        found: list[Diagnostic] = []
    except PapercutError as exc:
        found = list(exc.diagnostics)
    return found, symbols.index(text, path)


_SCENE_KEY = re.compile(r"^(nodes|design)\s*:", re.MULTILINE)


def looks_like_scene(text: str) -> bool:
    """Whether a YAML document is a scene (editors give the server every YAML file): it
    names the scene schema in its first lines, or has a top-level `nodes:` or `design:`."""
    return "scene.schema.json" in text[:1000] or _SCENE_KEY.search(text) is not None


def _from_worker(d: dict, path: str) -> Diagnostic:
    """A worker's diagnostic; the pieces of a design that falls apart as [x0, y0, x1, y1,
    area] lists, the largest few hundred of `piece_count` (diagnostics.related shows them)."""
    pieces = tuple(tuple(float(v) for v in p) for p in d.get("pieces", ()))
    return Diagnostic(
        Position(path, int(d["line"]), int(d["col"])),
        d["message"],
        d["severity"],
        tuple(d["notes"]),
        pieces=pieces,
        piece_count=int(d.get("piece_count", len(pieces))),
    )


def build_server(
    cache: str | None, allow_dirs: tuple[str, ...] = (), preview: str = "on-request"
) -> LanguageServer:
    """A server that evaluates through the node cache folder `cache` (None: no cache).
    `preview` "on-open" opens each scene's live preview when it is opened (the client's
    initialization option `preview` says the same)."""
    from .. import __version__

    server = LanguageServer("papercut", __version__)
    # Checks run one at a time in a thread of their own: a check is Python that holds the
    # GIL, so several at once would not finish sooner, and would take the event loop's turns
    # away from the requests (completion, hover) the editor is waiting for.
    checks = ThreadPoolExecutor(max_workers=1, thread_name_prefix="papercut-check")
    evaluator = Evaluator(cache)
    previews = Previews(cache, allow_dirs)
    options: dict[str, Any] = {"preview": preview}  # and the client's initialization options
    client = {"related": False}  # whether the client shows related information
    docs: dict[str, Document] = {}

    def doc_path(doc) -> str:
        return doc.path or os.path.join(os.getcwd(), "untitled.yaml")

    def to_range(doc, span: Span) -> types.Range:
        return doc.range_to_client_units(
            ServerTextRange(
                ServerTextPosition(span.line, span.start), ServerTextPosition(span.line, span.end)
            )
        )

    def lines_of(doc) -> list[str]:
        return doc.source.splitlines()

    def is_open(uri: str) -> bool:
        """Whether the editor has `uri` open. A request about a document it has closed (or
        never opened: a race with didClose) gets an empty answer: pygls would read the file
        from disk instead, which may be gone or differ from what the editor showed."""
        return uri in server.workspace.text_documents

    def publish(uri: str) -> None:
        doc = server.workspace.get_text_document(uri)
        state = docs[uri]
        lines = lines_of(doc)
        design = state.design if state.design_version == state.version else []
        found = sorted(
            {(d.position, d.message, d.severity): d for d in state.scene + design}.values(),
            key=lambda d: (d.position, d.message),
        )
        related = uri if client["related"] else None
        state.published = [
            diagnostics.to_lsp(d, lines, lambda s: to_range(doc, s), related) for d in found
        ]
        server.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=uri, diagnostics=state.published, version=state.version)
        )

    async def refresh(uri: str, saved: bool = False) -> None:
        """Check the document's text now and evaluate it soon. `saved`: the editor saved it;
        the files it names may have changed, but an evaluation of the same text already due
        or running is kept (it reads them as they are now), not stopped and run again."""
        if not is_open(uri):
            return  # a save, say, that came after the close
        doc = server.workspace.get_text_document(uri)
        version = doc.version or 0
        same = saved and uri in docs and docs[uri].version == version
        state = docs.setdefault(uri, Document())
        state.version = version
        if not same:
            evaluator.cancel(uri)
            if state.pending is not None:
                state.pending.cancel()
            if state.figures_due is not None:  # an older text's figures are dropped when they
                state.figures_due.set()  # come: a hover waiting for them answers now
                state.figures_due = None
        text = doc.source
        if not looks_like_scene(text):  # another YAML file: nothing to say about it
            state.scene, state.design, state.index = [], [], None
            publish(uri)
            return
        checked = asyncio.get_running_loop().run_in_executor(
            checks, _check, doc_path(doc), text, allow_dirs, lambda: current(uri, state, version)
        )
        now = time.monotonic()
        paused = now - state.changed >= DEBOUNCE and evaluator.running is None
        state.changed = now
        if not (same and state.evaluating == version):
            state.evaluating = version
            state.ticket += 1
            # the pause, if any, runs while the text is checked
            state.pending = asyncio.ensure_future(
                evaluate_later(
                    uri,
                    state,
                    version,
                    doc_path(doc),
                    text,
                    checked,
                    0 if paused else DEBOUNCE,
                    state.ticket,
                )
            )
        result = await checked
        if result is None or not current(uri, state, version):
            return  # a newer text is being checked, or the document was closed
        found, index = result
        state.scene = found
        if index is not None:
            state.index = index
        publish(uri)  # the design's diagnostics of an older text go with it

    def current(uri: str, state: Document, version: int) -> bool:
        """Whether `state` is still that of the open document `uri` at `version` (not of a
        newer text, nor of a document closed since, perhaps opened again)."""
        return docs.get(uri) is state and state.version == version

    async def evaluate_later(
        uri: str,
        state: Document,
        version: int,
        path: str,
        text: str,
        checked: asyncio.Future,
        pause: float,
        ticket: int,
    ) -> None:
        try:
            await asyncio.sleep(pause)
            await evaluate(uri, state, version, path, text, checked, ticket)
        finally:
            no_longer_evaluating(state, ticket)

    def no_longer_evaluating(state: Document, ticket: int) -> None:
        """The evaluation `ticket` is over, or has read the design's files and found all it
        will find: a save from now on evaluates the text again. (A later evaluation of the
        same version is not this one.)"""
        if state.ticket == ticket:
            state.evaluating = None

    async def evaluate(
        uri: str,
        state: Document,
        version: int,
        path: str,
        text: str,
        checked: asyncio.Future,
        ticket: int,
    ) -> None:
        # shielded: this task is cancelled when the text changes, which must not cancel the
        # check that `refresh` of this version awaits too
        result = await asyncio.shield(checked)
        if result is None or not current(uri, state, version):
            return  # a newer text, or the document was closed
        if any(d.severity == "error" for d in result[0]):
            return  # a text that cannot be evaluated
        state.pending = None  # from here on, a newer text stops the worker, not this task

        def on_answer(answer: dict) -> None:
            if not current(uri, state, version):
                return
            if "figures" in answer:
                state.figures = answer["figures"]
                if state.figures_due is not None:
                    state.figures_due.set()
                server.protocol.notify("papercut/figures", {"uri": uri, "version": version})
                return
            found = [_from_worker(d, path) for d in answer["diagnostics"]]
            if not answer["final"] and state.design_version == version:
                # the same text evaluated again (a save: its files may have changed): what
                # its rules found stays until they have been measured again
                found += [
                    d for d in state.design if diagnostics.code_of(d) not in _OF_THE_VERDICT
                ]
            state.design, state.design_version = found, version
            if answer["final"]:
                state.figures_due = asyncio.Event()  # a hover now waits for them
                no_longer_evaluating(state, ticket)  # before the notice a client acts on
            publish(uri)
            server.protocol.notify(
                "papercut/evaluated",
                {
                    "uri": uri,
                    "version": version,
                    "final": answer["final"],
                    "stage": "final" if answer["final"] else "verdict",
                    "code": answer["code"],
                    "seconds": answer["seconds"],
                    "cpu": answer.get("cpu"),
                    "reused": bool(answer.get("reused")),  # a recent check's outcome
                    "diagnostics": len(state.published),
                    "stopped": evaluator.cancelled,  # evaluations ended since the start
                },
            )

        def on_start(pid: int) -> None:
            server.protocol.notify(
                "papercut/evaluating", {"uri": uri, "version": version, "pid": pid}
            )

        job = {"path": path, "text": text, "allow_dirs": list(allow_dirs), "checked": True}
        await evaluator.evaluate(
            uri, version, job, on_answer, lambda: current(uri, state, version), on_start
        )

    @server.feature(types.INITIALIZE)
    def initialize(params: types.InitializeParams) -> None:
        if isinstance(params.initialization_options, dict):
            options.update(params.initialization_options)
        shown = params.capabilities.text_document
        shown = shown.publish_diagnostics if shown is not None else None
        client["related"] = bool(shown is not None and shown.related_information)

    async def open_preview(uri: str) -> str:
        """Start (or find) the scene's preview and ask the editor to show its page."""
        doc = server.workspace.get_text_document(uri)
        try:
            url = await asyncio.to_thread(previews.open, doc_path(doc))
        except PreviewError as exc:
            server.window_show_message(types.ShowMessageParams(types.MessageType.Error, str(exc)))
            raise
        server.window_show_document(types.ShowDocumentParams(uri=url, external=True))
        return url

    async def open_preview_on_open(uri: str) -> None:
        """open_preview for a document just opened: no one awaits it, and its error has been
        shown to the user already (left in the task, it was logged as never retrieved)."""
        with contextlib.suppress(PreviewError):
            await open_preview(uri)

    @server.command(PREVIEW)
    async def preview_command(*args: Any) -> str:  # pygls passes the command's arguments
        if len(args) != 1 or not isinstance(args[0], str):
            raise JsonRpcInvalidParams(f"{PREVIEW} takes the scene's URI")
        return await open_preview(args[0])

    @server.feature(types.TEXT_DOCUMENT_CODE_LENS)
    def code_lens(params: types.CodeLensParams) -> list[types.CodeLens]:
        if not is_open(params.text_document.uri):
            return []
        doc = server.workspace.get_text_document(params.text_document.uri)
        if not looks_like_scene(doc.source):
            return []
        top = types.Range(types.Position(0, 0), types.Position(0, 0))
        command = types.Command(
            title="Open the live preview", command=PREVIEW, arguments=[params.text_document.uri]
        )
        return [types.CodeLens(range=top, command=command)]

    @server.feature(types.INITIALIZED)
    async def initialized(params: types.InitializedParams) -> None:
        evaluator.start()
        await asyncio.get_running_loop().run_in_executor(  # build the models once
            checks, _check, "warm.yaml", "version: 1\n", ()
        )

    @server.feature(types.SHUTDOWN)
    async def shutdown(params: None) -> None:
        for state in docs.values():
            if state.pending is not None:
                state.pending.cancel()
        await evaluator.close()
        await asyncio.to_thread(previews.close)
        checks.shutdown(wait=False, cancel_futures=True)

    @server.feature(types.TEXT_DOCUMENT_DID_OPEN)
    async def did_open(params: types.DidOpenTextDocumentParams) -> None:
        uri = params.text_document.uri
        if options.get("preview") == "on-open" and looks_like_scene(params.text_document.text):
            asyncio.ensure_future(open_preview_on_open(uri))
        await refresh(uri)

    @server.feature(types.TEXT_DOCUMENT_DID_CHANGE)
    async def did_change(params: types.DidChangeTextDocumentParams) -> None:
        await refresh(params.text_document.uri)

    @server.feature(types.TEXT_DOCUMENT_DID_SAVE)
    async def did_save(params: types.DidSaveTextDocumentParams) -> None:
        await refresh(params.text_document.uri, saved=True)  # its files may have changed

    @server.feature(types.TEXT_DOCUMENT_DID_CLOSE)
    def did_close(params: types.DidCloseTextDocumentParams) -> None:
        uri = params.text_document.uri
        evaluator.cancel(uri)
        state = docs.pop(uri, None)
        if state is not None and state.pending is not None:
            state.pending.cancel()
        server.text_document_publish_diagnostics(
            types.PublishDiagnosticsParams(uri=uri, diagnostics=[])
        )

    def where(params) -> tuple[Any, Document | None, int, int]:
        doc = server.workspace.get_text_document(params.text_document.uri)
        pos = doc.position_from_client_units(params.position)
        return doc, docs.get(params.text_document.uri), pos.line, pos.character

    @server.feature(
        types.TEXT_DOCUMENT_COMPLETION,
        types.CompletionOptions(trigger_characters=[" ", "[", ","]),
    )
    def complete(params: types.CompletionParams) -> types.CompletionList:
        if not is_open(params.text_document.uri):
            return types.CompletionList(is_incomplete=False, items=[])
        doc, state, line, character = where(params)
        items = completion.complete(
            lines_of(doc), line, character, state.index if state else None
        )
        return types.CompletionList(is_incomplete=False, items=items)

    @server.feature(types.TEXT_DOCUMENT_HOVER)
    async def on_hover(params: types.HoverParams) -> types.Hover | None:
        if not is_open(params.text_document.uri):
            return None
        doc, state, line, character = where(params)
        if state is None or state.index is None:
            return None
        if state.figures_due is not None and not state.figures_due.is_set():
            with contextlib.suppress(asyncio.TimeoutError):  # they follow the check closely
                await asyncio.wait_for(state.figures_due.wait(), 2)
        loc = state.index.node_at(line, character)
        if loc is None:
            return None
        return types.Hover(
            contents=types.MarkupContent(
                kind=types.MarkupKind.Markdown,
                value=hover.describe(state.index, loc, state.figures),
            )
        )

    def name_here(params) -> tuple[Any, Document | None, str | None]:
        if not is_open(params.text_document.uri):
            return None, None, None
        doc, state, line, character = where(params)
        if state is None or state.index is None:
            return doc, state, None
        return doc, state, state.index.name_at(line, character)

    @server.feature(types.TEXT_DOCUMENT_DEFINITION)
    def definition(params: types.DefinitionParams) -> types.Location | None:
        doc, state, name = name_here(params)
        if name is None or name not in state.index.definitions:
            return None
        return types.Location(uri=doc.uri, range=to_range(doc, state.index.definitions[name]))

    @server.feature(types.TEXT_DOCUMENT_REFERENCES)
    def references(params: types.ReferenceParams) -> list[types.Location]:
        doc, state, name = name_here(params)
        if name is None:
            return []
        spans = state.index.spans_of(name)
        if not params.context.include_declaration and name in state.index.definitions:
            spans = spans[1:]
        return [types.Location(uri=doc.uri, range=to_range(doc, s)) for s in spans]

    @server.feature(types.TEXT_DOCUMENT_PREPARE_RENAME)
    def prepare_rename(params: types.PrepareRenameParams):
        if not is_open(params.text_document.uri):
            return None
        doc, state, line, character = where(params)
        if state is None or state.index is None:
            return None
        name = state.index.name_at(line, character)
        if name is None or name not in state.index.definitions:
            return None
        span = next(s for s in state.index.spans_of(name) if s.contains(line, character))
        return types.PrepareRenamePlaceholder(range=to_range(doc, span), placeholder=name)

    @server.feature(types.TEXT_DOCUMENT_RENAME)
    def rename(params: types.RenameParams) -> types.WorkspaceEdit | None:
        doc, state, name = name_here(params)
        if name is None or name not in state.index.definitions:
            return None
        new = params.new_name
        if not _NAME.match(new):
            raise JsonRpcInvalidParams(f"'{new}' is not a node name (letters, digits, _ and -)")
        if new != name and new in state.index.definitions:
            raise JsonRpcInvalidParams(f"a node named '{new}' exists already")
        edits = [
            types.TextEdit(range=to_range(doc, s), new_text=new) for s in state.index.spans_of(name)
        ]
        return types.WorkspaceEdit(changes={doc.uri: edits})

    @server.feature(
        types.TEXT_DOCUMENT_CODE_ACTION,
        types.CodeActionOptions(code_action_kinds=[types.CodeActionKind.QuickFix]),
    )
    def code_action(params: types.CodeActionParams) -> list[types.CodeAction]:
        if not is_open(params.text_document.uri):
            return []
        doc = server.workspace.get_text_document(params.text_document.uri)
        state = docs.get(params.text_document.uri)
        wanted = params.range
        mine = [
            d
            for d in (state.published if state else [])
            if not (d.range.end.line < wanted.start.line or d.range.start.line > wanted.end.line)
        ]
        lines = lines_of(doc)
        return actions.quick_fixes(
            doc.uri, mine, lambda s: to_range(doc, s), lambda s: text_of(lines, s)
        )

    return server


def serve(cache: str | None, allow_dirs: tuple[str, ...] = (), preview: str = "on-request") -> int:
    """Run the server over standard input and output until the client ends it."""
    import sys

    server = build_server(cache, allow_dirs, preview)
    protocol_out = os.fdopen(os.dup(sys.stdout.fileno()), "wb")
    sys.stdout = sys.stderr  # a stray print must not break the protocol's stream
    with contextlib.suppress(KeyboardInterrupt):
        server.start_io(sys.stdin.buffer, protocol_out)
    return 0
