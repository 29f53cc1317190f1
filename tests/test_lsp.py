"""`papercut lsp` driven as an editor drives it: a real server process over its stdio
JSON-RPC (pygls's client, papercut_compiler/lsp/client.py). Diagnostics from the unsaved text
(and gone when fixed), the design's diagnostics after a pause, completion, hover, definition,
references, rename, quick fixes."""

from __future__ import annotations

import asyncio
import contextlib
import math
import os
import re
import shutil
import signal
import threading
from pathlib import Path

import pytest
from conftest import SCENES, TEST_SCENES, run_cli
from lsprotocol import types

from papercut_compiler.lsp.client import SceneClient
from papercut_compiler.lsp.evaluation import STOP_AFTER
from papercut_compiler.registry import KINDS, node_types

SCENE = """\
version: 1
name: lsp test
sheet: {width: 100mm, height: 100mm, margin: 5mm}
nodes:
  disc: {kind: circle, radius: 40}
  bar: {kind: rectangle, size: [60, 6]}
design: {kind: difference, a: disc, b: bar}
"""


class Session:
    """One server for the whole module (it starts in seconds), driven from an event loop in a
    thread of its own; each test opens its own documents."""

    def __init__(self, cache: Path | None, **client_options):
        """A server evaluating through the node cache folder `cache`, or with none
        (`--no-cache`) when it is None."""
        self.loop = asyncio.new_event_loop()
        self.thread = threading.Thread(target=self.loop.run_forever, daemon=True)
        self.thread.start()
        args = ("--no-cache",) if cache is None else ("--cache", str(cache))
        self.client = SceneClient(*args, **client_options)
        self.run(self.client.__aenter__())

    def run(self, coro):
        return asyncio.run_coroutine_threadsafe(asyncio.wait_for(coro, 300), self.loop).result()

    def close(self) -> None:
        try:
            self.run(self.client.__aexit__(None, None, None))
        finally:
            self.loop.call_soon_threadsafe(self.loop.stop)
            self.thread.join(10)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    s = Session(tmp_path_factory.mktemp("lsp-cache"))
    yield s
    s.close()


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    return path


def pos(text: str, needle: str, offset: int = 0) -> types.Position:
    """The position of the first `needle` in `text` (plus `offset` characters)."""
    i = text.index(needle) + offset
    line = text.count("\n", 0, i)
    return types.Position(line=line, character=i - (text.rfind("\n", 0, i) + 1))


def doc(uri: str) -> types.TextDocumentIdentifier:
    return types.TextDocumentIdentifier(uri=uri)


def apply(text: str, edits: list[types.TextEdit]) -> str:
    """`text` with `edits` applied (ASCII text: characters are UTF-16 units)."""
    lines = text.splitlines(keepends=True)
    starts = [0]
    for line in lines:
        starts.append(starts[-1] + len(line))
    for e in sorted(edits, key=lambda e: (e.range.start.line, e.range.start.character), reverse=True):
        a = starts[e.range.start.line] + e.range.start.character
        b = starts[e.range.end.line] + e.range.end.character
        text = text[:a] + e.new_text + text[b:]
    return text


def test_design_diagnostics_follow_the_text_and_vanish_when_fixed(server, tmp_path, scene):
    c = server.client

    async def go():
        uri = c.open(scene)
        assert await c.diagnostics_for(uri, 1) == []  # check finds nothing
        await c.evaluated_for(uri, 1)
        assert await c.latest(uri) == []  # a bar inside the disc: one piece with a hole
        text = SCENE.replace("[60, 6]", "[90, 6]")  # now it cuts the disc in two
        v = c.change(uri, text)
        notice = await c.evaluated_for(uri, v)
        assert notice.code == 1
        [d] = await c.latest(uri)
        assert d.code == "falls-apart" and d.severity == types.DiagnosticSeverity.Error
        assert "falls apart into 2 pieces" in d.message
        await c.figures_for(uri, v)  # a hover waits for them only so long (a loaded machine)
        hover = await c.client.text_document_hover_async(
            types.HoverParams(text_document=doc(uri), position=pos(text, "a: disc", 4))
        )
        assert "pieces: 1" in hover.contents.value  # an operand of the design that failed
        line = text.splitlines()[d.range.start.line]
        assert line[d.range.start.character : d.range.end.character] == (
            "{kind: difference, a: disc, b: bar}"
        )
        v = c.change(uri, SCENE)
        await c.evaluated_for(uri, v)
        assert await c.latest(uri) == []

    server.run(go())


def test_scene_errors_come_from_the_unsaved_text_with_their_tokens(server, tmp_path, scene):
    c = server.client

    async def go():
        uri = c.open(scene)
        await c.diagnostics_for(uri, 1)
        text = SCENE.replace("radius: 40", "radus: 40").replace("a: disc", "a: dsic")
        v = c.change(uri, text)  # the file on disk stays right: only the buffer is wrong
        found = await c.diagnostics_for(uri, v)
        by_code = {d.code: d for d in found}
        assert set(by_code) >= {"unknown-key", "missing-key"}, [d.message for d in found]
        key = by_code["unknown-key"]
        assert key.range.start == pos(text, "radus") and key.range.end == pos(text, "radus", 5)
        assert "did you mean 'radius'" in key.message
        v = c.change(uri, "version: 1\nnodes: {a: [\n")
        [bad] = await c.diagnostics_for(uri, v)
        assert bad.code == "yaml" and bad.severity == types.DiagnosticSeverity.Error
        v = c.change(uri, SCENE)
        assert await c.diagnostics_for(uri, v) == []

    server.run(go())


def test_quick_fix_replaces_the_misspelt_word(server, tmp_path, scene):
    c = server.client

    async def go():
        text = SCENE.replace("radius: 40", "radus: 40").replace("a: disc", "a: dsic")
        uri = c.open(scene, text)
        found = await c.diagnostics_for(uri, 1)
        fixed, fixes = text, 0
        while found:  # the misspelt key first; the reference is checked once it is fixed
            [d] = [d for d in found if "did you mean" in d.message]
            acts = await c.client.text_document_code_action_async(
                types.CodeActionParams(
                    text_document=doc(uri),
                    range=d.range,
                    context=types.CodeActionContext(diagnostics=[d]),
                )
            )
            [act] = [a for a in acts if a.kind == types.CodeActionKind.QuickFix]
            assert act.diagnostics[0].message == d.message
            fixed = apply(fixed, act.edit.changes[uri])
            fixes += 1
            found = await c.diagnostics_for(uri, c.change(uri, fixed))
        assert fixed == SCENE and fixes == 2

    server.run(go())


def test_manufacturability_violations_at_their_nodes(server, tmp_path):
    shutil.copy(TEST_SCENES / "thin_neck.yaml", tmp_path / "thin_neck.yaml")

    c = server.client

    async def go():
        uri = c.open(tmp_path / "thin_neck.yaml")
        await c.evaluated_for(uri, 1)
        found = await c.latest(uri)
        text = (tmp_path / "thin_neck.yaml").read_text()
        codes = {(d.code, d.range.start.line) for d in found}
        assert ("bridge", pos(text, "neck:").line) in codes, [(d.code, d.message) for d in found]
        assert ("hole", pos(text, "tiny:").line) in codes
        assert all(d.severity == types.DiagnosticSeverity.Error for d in found)

    server.run(go())


def test_completion_of_names_kinds_and_keys(server, tmp_path, scene):
    c = server.client

    async def go():
        text = SCENE.replace("b: bar}", "b: }").replace("radius: 40}", "radius: 40, }")
        uri = c.open(scene, text)
        await c.diagnostics_for(uri, 1)

        async def labels(at: types.Position) -> set[str]:
            got = await c.client.text_document_completion_async(
                types.CompletionParams(text_document=doc(uri), position=at)
            )
            return {i.label for i in got.items}

        assert await labels(pos(text, "b: }", 3)) == {"disc", "bar"}
        kinds = await labels(pos(text, "kind: circle", 6))
        assert {"circle", "difference", "tiling", "rosette"} <= kinds
        keys = await labels(pos(text, "radius: 40, }", 12))
        node_types()
        fields = KINDS["circle"].model.model_fields
        assert keys == {f.alias or n for n, f in fields.items()} - {"kind", "radius"}
        assert "center" in keys
        block = "version: 1\nnodes:\n  u:\n    kind: union\n    a: \n"
        v = c.change(uri, block + "    b: bar\n  bar: {kind: circle, radius: 3}\ndesign: u\n")
        await c.diagnostics_for(uri, v)
        assert await labels(types.Position(line=4, character=7)) == {"bar"}  # not itself
        listed = "version: 1\nnodes:\n  g:\n    kind: group\n    of:\n      - \n"
        v = c.change(uri, listed + "  bar: {kind: circle, radius: 3}\ndesign: g\n")
        await c.diagnostics_for(uri, v)
        assert await labels(types.Position(line=5, character=8)) == {"bar"}
        assert "rotate" in await labels(types.Position(line=3, character=10))

    server.run(go())


def test_hover_definition_references_and_rename(server, tmp_path, scene):
    c = server.client

    async def go():
        uri = c.open(scene)
        await c.figures_for(uri, 1)  # they follow the whole check
        at = pos(SCENE, "a: disc", 4)
        hover = await c.client.text_document_hover_async(
            types.HoverParams(text_document=doc(uri), position=at)
        )
        value = hover.contents.value
        assert "**disc**: `circle`" in value
        assert "pieces: 1" in value and "holes: 0" in value
        area = float(re.search(r"paper area: ([\d.]+) mm²", value).group(1))
        length = float(re.search(r"cut length: ([\d.]+) mm", value).group(1))
        assert abs(area / (math.pi * 40**2) - 1) < 0.002  # a disc of radius 40, in chords
        assert abs(length / (2 * math.pi * 40) - 1) < 0.002
        loc = await c.client.text_document_definition_async(
            types.DefinitionParams(text_document=doc(uri), position=at)
        )
        assert loc.range.start == pos(SCENE, "disc:") and loc.range.end == pos(SCENE, "disc:", 4)
        refs = await c.client.text_document_references_async(
            types.ReferenceParams(
                text_document=doc(uri),
                position=at,
                context=types.ReferenceContext(include_declaration=True),
            )
        )
        assert sorted(r.range.start.line for r in refs) == [4, 6]
        prepared = await c.client.text_document_prepare_rename_async(
            types.PrepareRenameParams(text_document=doc(uri), position=at)
        )
        assert prepared.placeholder == "disc"
        edit = await c.client.text_document_rename_async(
            types.RenameParams(text_document=doc(uri), position=at, new_name="ring")
        )
        renamed = apply(SCENE, edit.changes[uri])
        assert renamed == SCENE.replace("disc", "ring")
        v = c.change(uri, renamed)
        assert await c.diagnostics_for(uri, v) == []

    server.run(go())


def test_only_the_latest_text_is_reported(server, tmp_path, scene):
    """Edits in quick succession: the evaluations of older texts are stopped or dropped, and
    what is published last is the newest text's."""

    c = server.client

    async def go():
        uri = c.open(scene)
        for width in (70, 80, 90, 95):
            v = c.change(uri, SCENE.replace("[60, 6]", f"[{width}, 6]"))
            await asyncio.sleep(0.05)
        notice = await c.evaluated_for(uri, v)
        assert notice.code == 1
        [d] = await c.latest(uri)
        assert d.code == "falls-apart"

    server.run(go())


def test_check_design_evaluates_through_the_cache(tmp_path, scene):
    cache = tmp_path / "cache"
    cold = run_cli("check", "--design", "--cache", str(cache), str(scene))
    assert cold.returncode == 0, cold.stderr
    assert list(cache.rglob("*.wkb")), "check --design stored nothing in the node cache"
    warm = run_cli("check", "--design", "--cache", str(cache), str(scene))
    assert (warm.returncode, warm.stdout, warm.stderr) == (cold.returncode, cold.stdout, cold.stderr)
    broken = scene.with_name("broken.yaml")
    broken.write_text(SCENE.replace("[60, 6]", "[90, 6]"))
    for flags in ([], ["--no-cache"]):
        r = run_cli("check", "--design", *flags, "--cache", str(cache), str(broken))
        assert r.returncode == 1 and "falls apart into 2 pieces" in r.stderr


def _slow_photographs(copies: int = 6) -> str:
    """scenes/portrait.yaml with its photograph six times over (each blurred a little
    differently, so none is the other's cache entry) and connected by the paper's own strategy:
    seconds of work on any machine, where one fast photograph was once done before the edit."""
    import yaml

    data = yaml.safe_load((SCENES / "portrait.yaml").read_text())
    photo = data["nodes"].pop("photo")
    for k in range(copies):
        data["nodes"][f"photo{k}"] = {
            **photo,
            "blur": f"{2 + k / 10:g}px",
            "connect": {**photo["connect"], "strategy": "paper"},
        }
    data["design"] = {"kind": "group", "of": [f"photo{k}" for k in range(copies)]}
    data["nodes"].pop("border", None)
    return yaml.safe_dump(data, sort_keys=False)


def test_a_long_evaluation_is_stopped_when_the_text_changes(server, tmp_path, scene):
    """A photograph takes seconds: an edit during its evaluation ends that worker, and the
    new text is evaluated by the spare; the stopped evaluation publishes nothing. The worker
    is paused (SIGSTOP) before it is given the photograph's job, so that job is still running
    when the edit comes STOP_AFTER later, however slow or fast the machine. (The test slept
    a fixed time after the check once, and on a loaded machine the evaluation had not run
    that long yet, or had not started, and was left to finish; then it slept STOP_AFTER after
    the job was given, which holds only while the photograph takes longer than that.)"""
    (tmp_path / "images").mkdir()
    shutil.copy(SCENES / "images" / "astronaut.png", tmp_path / "images")
    portrait = tmp_path / "portrait.yaml"
    portrait.write_text(_slow_photographs())
    c = server.client

    async def go():
        simple = c.open(scene)
        pid = (await c.evaluating_for(simple, 1)).pid
        before = (await c.evaluated_for(simple, 1)).stopped
        await c.figures_for(simple, 1)  # the worker is idle
        os.kill(pid, signal.SIGSTOP)
        try:
            uri = c.open(portrait)
            assert (await c.evaluating_for(uri, 1)).pid == pid  # the paused worker has the job
            # the server started its clock before it said so: when it reads the edit, the
            # evaluation has run this long (a clock that only moves on, not a wait for work)
            await asyncio.sleep(STOP_AFTER)
            v = c.change(uri, SCENE)  # a simple scene in its place
            queue = c._queue(c.evaluated, uri)
            try:  # the paused worker says nothing: the first notice is the edit's
                notice = await asyncio.wait_for(queue.get(), 120)
            except TimeoutError:
                pytest.fail("the edit was not evaluated: the paused evaluation was not stopped")
        finally:
            with contextlib.suppress(ProcessLookupError):  # the server has ended it
                os.kill(pid, signal.SIGCONT)
        assert (notice.version, notice.final, notice.code) == (v, False, 0)  # the verdict
        notice = await c.evaluated_for(uri, v)
        assert notice.stopped == before + 1
        assert queue.empty()
        assert await c.latest(uri) == []

    server.run(go())


def test_other_yaml_files_get_nothing_and_a_save_checks_again(server, tmp_path):
    other = tmp_path / "ci.yaml"
    other.write_text("jobs: {test: {runs-on: ubuntu}}\nsteps: [a, b\n")  # not even YAML
    scene = tmp_path / "motif.yaml"
    scene.write_text(
        SCENE.replace(
            "nodes:\n",
            "nodes:\n  m: {kind: motifs, motif_file: m.svg, size: 10mm, spacing: 5mm, "
            'stroke: "M 10 10 L 50 10", as: holes}\n',
        )
    )
    c = server.client

    async def go():
        uri = c.open(other)
        assert await c.diagnostics_for(uri, 1) == []
        scene_uri = c.open(scene)
        [missing] = await c.diagnostics_for(scene_uri, 1)
        assert "m.svg" in missing.message and missing.severity == types.DiagnosticSeverity.Error
        (tmp_path / "m.svg").write_text(
            '<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 10 0 L 5 4 Z"/></svg>'
        )
        c.client.text_document_did_save(
            types.DidSaveTextDocumentParams(text_document=doc(scene_uri))
        )
        assert await c.diagnostics_for(scene_uri, 1) == []  # the file is there now

    server.run(go())


def test_a_job_given_right_after_a_worker_was_stopped_goes_to_the_spare(tmp_path):
    """The evaluator does not give a job to the worker it has just stopped (a text changed
    during a long evaluation): the worker counted as alive until asyncio's child watcher had
    its exit status, a moment later, and a job given in that moment was lost, never
    answered. Here the next job comes with no await after the stop, before the watcher can
    have run."""
    from papercut_compiler.lsp.evaluation import Evaluator

    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    job = {"path": str(path), "text": SCENE, "allow_dirs": [], "checked": True}

    async def go():
        evaluator = Evaluator(None)
        evaluator.start()
        answers: list[dict] = []
        first = None
        try:
            assert await asyncio.wait_for(evaluator.evaluate(str(path), 1, job, answers.append), 120)
            first = evaluator.current
            first.stop()
            assert await asyncio.wait_for(evaluator.evaluate(str(path), 2, job, answers.append), 120)
            assert evaluator.current is not first
        finally:
            workers = {id(w): w for w in (first, evaluator.current) if w is not None}
            spare = evaluator.spare
            await evaluator.close()
            if spare is not None:
                workers[id(spare)] = await spare
            for w in workers.values():  # ended before the loop closes
                await w.proc.wait()
        assert [a["final"] for a in answers if "final" in a] == [False, True, False, True]

    asyncio.run(go())


def test_closing_the_evaluator_during_an_evaluation_starts_no_worker(tmp_path):
    """The server's shutdown closes the evaluator while an evaluation may run (its figures
    follow the whole check's notice). The evaluation that the close ended started a spare
    worker as it finished; the server's exit then cancelled that start, and a subprocess start
    cancelled so waits for ever in Python 3.11: the server never exited (a test's session
    hung, in a loaded run). The close comes once the worker has the first job (the spare was
    taken for it, so none is left), and no worker may be started after it."""
    from papercut_compiler.lsp.evaluation import Evaluator

    path = tmp_path / "scene.yaml"
    path.write_text(_slow_photographs(1))
    (tmp_path / "images").mkdir()
    shutil.copy(SCENES / "images" / "astronaut.png", tmp_path / "images")
    job = {"path": str(path), "text": path.read_text(), "allow_dirs": [], "checked": True}

    async def go():
        evaluator = Evaluator(None)
        evaluator.start()
        given: asyncio.Queue = asyncio.Queue()
        running = asyncio.ensure_future(
            evaluator.evaluate(str(path), 1, job, lambda answer: None, on_start=given.put_nowait)
        )
        pid = await asyncio.wait_for(given.get(), 120)
        os.kill(pid, signal.SIGSTOP)  # it has the job and can finish none of it
        worker = evaluator.current
        try:
            assert evaluator.spare is None  # taken for the first job
            await evaluator.close()
        finally:
            with contextlib.suppress(ProcessLookupError):
                os.kill(pid, signal.SIGCONT)
        try:
            assert await asyncio.wait_for(running, 120) is False  # ended by the close
            assert evaluator.spare is None, "a worker was started after the close"
            assert await evaluator.evaluate(str(path), 2, job, lambda answer: None) is False
            assert evaluator.spare is None, "a worker was started after the close"
        finally:
            if evaluator.spare is not None:  # let it start, then end it: left starting, the
                late = await evaluator.spare  # loop's end would cancel it and wait for ever
                late.stop()
                await late.proc.wait()
            await worker.proc.wait()

    asyncio.run(go())


def test_a_worker_that_dies_before_it_is_ready_is_replaced(tmp_path):
    """A worker that ends while it warms up (killed here the moment it is started, a second
    of imports before it can be ready) fails the job it was given, and the next job gets a
    new worker. (The next job's turn found no spare, none having been started for a job that
    never ran, and failed an assertion: no evaluation ran again in that server.)"""
    from papercut_compiler.lsp.evaluation import Evaluator

    path = tmp_path / "scene.yaml"
    path.write_text(SCENE)
    job = {"path": str(path), "text": SCENE, "allow_dirs": [], "checked": True}

    async def go():
        evaluator = Evaluator(None)
        evaluator.start()
        dead = await evaluator.spare
        dead.proc.kill()
        answers: list[dict] = []
        try:
            assert await asyncio.wait_for(evaluator.evaluate(str(path), 1, job, answers.append), 120) is False
            assert await asyncio.wait_for(evaluator.evaluate(str(path), 2, job, answers.append), 120)
            assert [a["final"] for a in answers if "final" in a] == [False, True]
        finally:
            workers = [dead, *(w for w in (evaluator.current,) if w is not None)]
            spare = evaluator.spare
            await evaluator.close()
            if spare is not None:
                workers.append(await spare)
            for w in workers:
                await w.proc.wait()

    asyncio.run(go())
