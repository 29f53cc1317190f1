"""The language server fuzzed with what an editor really sends: a scene being typed.

For a scene, `storm` makes the texts an editor sends while a person types it: the prefix at
every line end and at a seeded sample of characters (in typing order), the whole text with
each of a seeded sample of lines deleted, a node renamed by hand (the definition's name
deleted and retyped letter by letter, then each reference in turn, so that halfway some
references name a node that is not there), then the whole text again. `replay` sends them to
one server as didChange events without waiting between them, asks for completion, hover and
definition during the storm, then waits for the last version's full check. The oracle
(`Replay.failures`):

- the server never dies nor logs a traceback, and no diagnostic says "internal error";
- every request of the storm is answered, without an error;
- the versions of the published sets never go back (no set of an older text after a newer
  one's, nor of a closed document after it was opened again);
- a published set of a text that `check` refuses is exactly what `check` says of that text;
- the last set published is the last version's and holds what `check_scene` and then
  `check_design` (without a cache) find in the final text; so does, with `deep`, the set of
  a sample of the half-typed texts whose whole check ended during the storm.

Used by tests/test_lsp_fuzz.py (a few scenes) and `bench/fuzz.py --mode lsp` (all of them).
"""

from __future__ import annotations

import asyncio
import random
import time
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

from lsprotocol import types

from papercut_compiler.lsp.server import DEBOUNCE

Found = list[tuple[int, str, bool]]  # (0-based line, message with its notes, is an error)


def storm(text: str, seed: str, chars: int = 30, deletions: int = 8) -> list[tuple[str, str]]:
    """(what, text) for each change an editor sends while `text` is typed and edited, the
    last one `text` itself. `seed` makes the samples (a string: seed and scene name)."""
    rng = random.Random(seed)
    ends = [i + 1 for i, ch in enumerate(text) if ch == "\n"]
    sample = rng.sample(range(1, len(text)), min(chars, max(len(text) - 1, 0)))
    out = [(f"the first {n} characters", text[:n]) for n in sorted(set(ends) | set(sample))]
    lines = text.splitlines(keepends=True)
    for k in sorted(rng.sample(range(len(lines)), min(deletions, len(lines)))):
        out.append((f"line {k + 1} deleted", "".join(lines[:k] + lines[k + 1 :])))
    out += renamed_by_hand(text, rng)
    out.append(("the whole text", text))
    return out


def renamed_by_hand(text: str, rng: random.Random) -> list[tuple[str, str]]:
    """The texts of a node renamed as a person does it without the editor's rename: a
    referenced node's name deleted and the new one typed at its definition, letter by letter,
    then each reference changed in turn."""
    from papercut_compiler.lsp.symbols import index

    found = index(text, "storm.yaml")
    if found is None:
        return []
    names = sorted(n for n in found.definitions if len(found.spans_of(n)) > 1)
    if not names:
        return []
    name = rng.choice(names)
    new = name + "_b"
    lines = text.splitlines(keepends=True)

    def put(spans, word_of) -> str:
        out = list(lines)
        for s in sorted(spans, key=lambda s: (s.line, s.start), reverse=True):
            line = out[s.line]
            out[s.line] = line[: s.start] + word_of(s) + line[s.end :]
        return "".join(out)

    spans = found.spans_of(name)
    definition, references = spans[0], spans[1:]
    typed = [name[:k] for k in range(len(name) - 1, 0, -1)] + [new[:k] for k in range(1, len(new) + 1)]
    out = [(f"'{name}' typed over as '{w}'", put([definition], lambda s, w=w: w)) for w in typed]
    for k in range(1, len(references) + 1):
        done = [definition, *references[:k]]
        out.append((f"'{name}' renamed '{new}' in {k} of {len(references)} references", put(done, lambda s: new)))
    return out


def expected(path: Path, text: str) -> tuple[Found, bool]:
    """What `check` and then `check --design` (no cache) find in `text`, as the server
    publishes it to a client that shows no related information; and whether `check` alone
    refused it (then the server evaluates nothing)."""
    from papercut_compiler.errors import DesignError, SceneError
    from papercut_compiler.pipeline import check_design, check_scene

    try:
        loaded, graph = check_scene(str(path), None, (), text=text)
    except SceneError as exc:
        return _plain(exc.diagnostics), True
    try:
        return _plain(check_design(loaded, graph, (), None, None).diagnostics), False
    except (DesignError, SceneError) as exc:
        return _plain(exc.diagnostics), False


def refused_by_check(path: Path, text: str) -> Found | None:
    """What `check` says of `text` when it refuses it; None when it passes. A text that
    does not look like a scene (the server is given every YAML file) gets nothing."""
    from papercut_compiler.errors import SceneError
    from papercut_compiler.lsp.server import looks_like_scene
    from papercut_compiler.pipeline import check_scene

    if not looks_like_scene(text):
        return []
    try:
        check_scene(str(path), None, (), text=text)
    except SceneError as exc:
        return _plain(exc.diagnostics)
    return None


def _plain(diagnostics) -> Found:
    seen = {(d.position, d.message, d.severity): d for d in diagnostics}  # as the server does
    return sorted(
        (d.position.line - 1, d.message + "".join(f"\nnote: {n}" for n in d.notes), d.severity == "error")
        for d in seen.values()
    )


def published(ds: list[types.Diagnostic]) -> Found:
    return sorted((d.range.start.line, d.message, d.severity == types.DiagnosticSeverity.Error) for d in ds)


@dataclass
class Replay:
    """One scene's storm as the server answered it."""

    scene: str
    events: int = 0
    sets: list[tuple[tuple[int, int], Found]] = field(default_factory=list)  # ((session, version), found)
    checked: list[tuple[tuple[int, int], Found]] = field(default_factory=list)  # those of whole checks
    answers: list[tuple[str, float]] = field(default_factory=list)  # (request, seconds)
    failures: list[str] = field(default_factory=list)
    seconds: float = 0.0
    server_cpu: float | None = None  # CPU seconds of the server process (not its workers)
    saved: int = 0  # saves sent
    reopened: int = 0  # times the document was closed and opened again

    @property
    def slowest(self) -> tuple[str, float]:
        return max(self.answers, key=lambda a: a[1], default=("none", 0.0))


def _utf16(s: str) -> int:
    return len(s.encode("utf-16-le")) // 2


def _somewhere(text: str, rng: random.Random) -> types.Position:
    """A position in `text` (a line and a character in it, in UTF-16 units)."""
    lines = text.split("\n")
    line = rng.randrange(len(lines))
    return types.Position(line=line, character=_utf16(lines[line][: rng.randint(0, len(lines[line]))]))


async def replay(
    c: Any,
    path: Path,
    texts: list[tuple[str, str]],
    seed: str,
    ask_every: int = 4,
    timeout: float = 300,
    saves: float = 0.05,
    reopens: float = 0.02,
    pauses: float = 0.0,
    deep: int = 0,
) -> Replay:
    """Send `texts` to the server of the client `c` (a SceneClient keeping its log) as
    changes of the document at `path`, each (seeded) the whole text or the range that
    changed, as editors send them, a save after a `saves` fraction of them, and after a
    `reopens` fraction (and once halfway) the document closed and opened again (its versions
    start again at 1), and after a `pauses` fraction a pause in typing until the server has
    checked the half-typed design; ask for
    completion, hover, definition, references and quick fixes after every `ask_every` of
    them; then judge what the server published (see the module's docstring), and for `deep`
    of the versions whose whole check ended during the storm (seeded), compare the set it
    published with what `check --design` finds in that version's text."""
    rng = random.Random(seed + ":asks")
    paused = random.Random(seed + ":pauses")
    out = Replay(str(path))
    start = time.perf_counter()
    cpu = _cpu(c.client._server)
    logged, received = len(c.log), len(c.received)
    uri = path.resolve().as_uri()
    doc = types.TextDocumentIdentifier(uri=uri)
    c.open(path, text="")
    session = 0  # how many times the document was closed and opened again
    sent = {(0, 1): ""}  # (session, version) -> text
    asks: list[tuple[str, float, asyncio.Future]] = []
    answered: dict[int, float] = {}  # id of a request's future -> when its answer came
    # pauses after some of the texts with a line deleted that `check` passes, so that `deep`
    # of their whole checks end during the storm
    cut = [i for i, (what, _) in enumerate(texts) if what.endswith("deleted")]
    fine = [i for i in cut if await asyncio.to_thread(refused_by_check, path, texts[i][1]) is None]
    stops = set(random.Random(seed + ":stops").sample(fine, min(deep, len(fine))))
    before = ""
    for i, (_, text) in enumerate(texts):
        now = c.change(uri, text) if rng.random() < 0.5 else c.edit(uri, before, text)
        sent[session, now] = text
        before = text
        out.events += 1
        if rng.random() < saves:
            c.save(uri)
            out.saved += 1
        if (rng.random() < reopens or i == len(texts) // 2) and i < len(texts) - 1:
            out.reopened += 1
            c.client.text_document_did_close(types.DidCloseTextDocumentParams(doc))
            session += 1
            c.open(path, text=text)  # version 1 again
            now = 1
            sent[session, now] = text
        if i % ask_every == 0:
            everywhere = types.Range(types.Position(0, 0), types.Position(text.count("\n"), 0))
            for kind, call in (
                ("completion", lambda p: c.client.text_document_completion_async(types.CompletionParams(doc, p))),
                ("hover", lambda p: c.client.text_document_hover_async(types.HoverParams(doc, p))),
                ("definition", lambda p: c.client.text_document_definition_async(types.DefinitionParams(doc, p))),
                ("references", lambda p: c.client.text_document_references_async(
                    types.ReferenceParams(types.ReferenceContext(True), doc, p))),
                ("quick fixes", lambda p, r=everywhere: c.client.text_document_code_action_async(
                    types.CodeActionParams(doc, r, types.CodeActionContext([])))),
            ):
                future = asyncio.ensure_future(call(_somewhere(text, rng)))
                future.add_done_callback(lambda f: answered.setdefault(id(f), time.perf_counter()))
                asks.append((kind, time.perf_counter(), future))
        await asyncio.sleep(0)  # let the client read what came in meanwhile; no waiting
        if (paused.random() < pauses or i in stops) and i < len(texts) - 1:  # a person stops
            # typing now and then, until the server has checked the design (if `check` passes)
            await asyncio.sleep(DEBOUNCE + 0.1)
            if i in stops or await asyncio.to_thread(refused_by_check, path, text) is None:
                try:
                    await asyncio.wait_for(_whole_check(c, uri, received, (session, now)), timeout)
                except TimeoutError:
                    out.failures.append(f"no full check of version {(session, now)} in {timeout:.0f} s after a pause")
    last = max(sent)  # (the last session, its last version)
    for kind, t0, future in asks:
        try:
            await asyncio.wait_for(future, timeout)
        except Exception as exc:  # an error answer, or none
            out.failures.append(f"{kind} got no answer: {type(exc).__name__}: {exc}")
            continue
        out.answers.append((kind, answered.get(id(future), time.perf_counter()) - t0))
    final_text = texts[-1][1]
    want, refused = await asyncio.to_thread(expected, path, final_text)
    try:
        await asyncio.wait_for(_whole_check(c, uri, received, last, refused), timeout)
    except TimeoutError:
        out.failures.append(f"no {'diagnostics' if refused else 'full check'} of the last version in {timeout:.0f} s")
    for at, kind, p in _sessions(c, uri, received):
        if kind == "evaluated":
            if p.final and out.sets and out.sets[-1][0] == (at, p.version):
                out.checked.append(out.sets[-1])  # the set the whole check published
        else:
            out.sets.append(((at, p.version), published(list(p.diagnostics))))
    # closed, and its close's set awaited: a replay of the same file after this one would
    # otherwise count that set, still on its way, as the end of its own first session
    await asyncio.wait_for(c.close(uri), timeout)
    out.seconds = time.perf_counter() - start
    if cpu is not None:
        out.server_cpu = _cpu(c.client._server) - cpu
    _judge(out, path, sent, last, want, c.log[logged:], c.client._server)
    for key, found in random.Random(seed + ":deep").sample(out.checked, min(deep, len(out.checked))):
        if key != last:  # (the last one is judged already)
            wanted, _ = await asyncio.to_thread(expected, path, sent[key])
            if found != wanted:
                out.failures.append(f"version {key}: its full check published {found}, check --design finds {wanted}")
    return out


def _sessions(c: Any, uri: str, since: int):
    """What the client received about `uri` since `since`, as (session, kind, parameters):
    the set a close publishes (it has no version) ends a session, as in `replay`'s count."""
    at = 0
    for kind, p in c.received[since:]:
        if p.uri != uri:
            continue
        if kind == "diagnostics" and p.version is None:
            at += 1
        else:
            yield at, kind, p


async def _whole_check(c: Any, uri: str, since: int, key: tuple[int, int], refused: bool = False) -> None:
    """Wait until the client has received the notice of the whole check of version `key`
    ((session, version)), or with `refused` a set of that version (`check` refused it: the
    server evaluates nothing). By session, not by version alone: a document opened again
    counts from 1 again, and an earlier session's notice of the same version is no answer."""
    queue = c._queue(c.diagnostics if refused else c.evaluated, uri)
    while True:
        for at, kind, p in _sessions(c, uri, since):
            if (at, p.version) == key and (kind == "diagnostics" if refused else kind == "evaluated" and p.final):
                return
        await queue.get()  # something more came


def _cpu(proc: Any) -> float | None:
    """The CPU seconds a process has used (Linux's /proc; None elsewhere)."""
    import os

    try:
        with open(f"/proc/{proc.pid}/stat") as fh:
            fields = fh.read().rsplit(")", 1)[1].split()
    except (OSError, AttributeError, IndexError):
        return None
    return (int(fields[11]) + int(fields[12])) / os.sysconf("SC_CLK_TCK")


def _judge(out: Replay, path: Path, sent: dict, last: tuple, want: Found, log: list[str], proc: Any) -> None:
    """The oracle; versions are (session, version): a document opened again counts from 1."""
    if proc is not None and proc.returncode is not None:
        out.failures.append(f"the server ended (exit {proc.returncode})")
    if any("Traceback (most recent call last)" in line for line in log):
        out.failures.append("the server logged a traceback: " + "".join(log)[-1500:])
    versions = [v for v, _ in out.sets]
    if any(b < a for a, b in zip(versions, versions[1:], strict=False)):
        out.failures.append(f"a set of an older version came after a newer one's: {versions}")
    for v, found in out.sets:
        if any("internal error" in m for _, m, _ in found):
            out.failures.append(f"version {v}: an internal error: {found}")
    refused: dict[tuple, Found | None] = {}
    for v, found in out.sets:
        if v not in refused:
            refused[v] = refused_by_check(path, sent[v])
        if refused[v] is not None and found != refused[v]:
            out.failures.append(f"version {v}: published {found}, check says {refused[v]}")
    if not out.sets or out.sets[-1][0] != last:
        out.failures.append(f"the last set published is of version {versions[-1:]}, not {last}")
    elif out.sets[-1][1] != want:
        out.failures.append(f"the last set {out.sets[-1][1]} is not check --design's {want}")

