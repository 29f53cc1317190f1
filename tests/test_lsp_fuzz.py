"""The language server fuzzed with half-typed scenes (tests/fuzz/lsp.py): a seeded slice of
what `bench/fuzz.py --mode lsp` runs over every example scene. A few scenes, flat and layered,
each typed, cut and renamed by hand as didChange events to one server without waiting;
the oracle is the fuzzer's: no crash nor traceback, every request answered, no set of an
older text after a newer one's, each refused text's set what `check` says, and the last set
the last version's, equal to what `check --design` finds."""

from __future__ import annotations

import pytest
from conftest import SCENES
from lsprotocol import types
from test_lsp import Session

from tests.fuzz.lsp import renamed_by_hand, replay, storm

SLICE = ["operators.yaml", "composition.yaml", "shadowbox_landscape.yaml"]


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    s = Session(tmp_path_factory.mktemp("lsp-fuzz-cache"), related=False, keep_log=True)
    yield s
    s.close()


@pytest.mark.parametrize("name", SLICE)
def test_typing_a_scene_never_confuses_the_server(server, name):
    path = SCENES / name
    text = path.read_text(encoding="utf-8")
    texts = storm(text, f"1:{name}", chars=12, deletions=4)
    result = server.run(replay(server.client, path, texts, f"1:{name}", timeout=240, deep=1))
    assert result.failures == [], result.failures
    assert result.events == len(texts) and result.reopened >= 1
    assert len(result.checked) >= 2  # a half-typed text's whole check compared, and the last
    assert result.answers  # completion, hover and definition answered during the storm
    assert len({v for v, _ in result.sets}) > 1


def test_the_storm_types_the_scene_cuts_lines_and_renames_a_node_halfway():
    """What the fuzzer sends: growing prefixes, each line end among them, texts with one line
    cut, a rename by hand whose middle names a node that is not there, and the whole text
    last; the same for the same seed."""
    import random

    text = (SCENES / "operators.yaml").read_text(encoding="utf-8")
    texts = storm(text, "1:operators.yaml", chars=12, deletions=4)
    assert texts == storm(text, "1:operators.yaml", chars=12, deletions=4)
    assert texts[-1] == ("the whole text", text)
    prefixes = [t for what, t in texts if what.startswith("the first")]
    assert all(text.startswith(p) for p in prefixes) and prefixes == sorted(prefixes, key=len)
    ends = {i + 1 for i, ch in enumerate(text) if ch == "\n"}
    assert ends <= {len(p) for p in prefixes} and len(prefixes) >= len(ends) + 10
    cut = [t for what, t in texts if what.endswith("deleted")]
    assert len(cut) == 4 and all(len(t.splitlines()) == len(text.splitlines()) - 1 for t in cut)
    renamed = renamed_by_hand(text, random.Random(0))
    assert renamed and renamed[-1][1] != text
    from papercut_compiler.errors import SceneError
    from papercut_compiler.pipeline import check_scene

    with pytest.raises(SceneError, match="no node named"):  # the last reference not yet renamed
        check_scene(str(SCENES / "operators.yaml"), None, (), text=renamed[-2][1])


def test_a_change_during_the_check_of_the_one_before_logs_no_traceback(server, tmp_path):
    """Found by the fuzzer: the first change after a pause is evaluated at once, so its task
    awaits the check of its text; a second change cancelled that task and with it the check
    that the first change's handler awaited as well: a CancelledError traceback in the log
    and no set published for the first change."""
    import asyncio

    from papercut_compiler.lsp.server import DEBOUNCE

    path = tmp_path / "quick.yaml"
    text = (SCENES / "operators.yaml").read_text(encoding="utf-8")
    path.write_text(text)
    c = server.client

    async def go():
        uri = c.open(path)
        await c.evaluated_for(uri, 1)
        for _ in range(3):
            await asyncio.sleep(DEBOUNCE + 0.2)  # a pause: the next change is evaluated at once
            logged = len(c.log)
            first = c.change(uri, text + "# one\n")
            second = c.change(uri, text + "# two\n")
            await c.evaluated_for(uri, second)
            assert not [line for line in c.log[logged:] if "Traceback" in line or "CancelledError" in line]
            versions = [p.version for p in _drain(c, uri)]
            assert versions == sorted(versions) and versions[-1] == second and first < second

    server.run(go())


def _drain(c, uri: str) -> list:
    queue = c._queue(c.diagnostics, uri)
    return [queue.get_nowait() for _ in range(queue.qsize())]


def test_a_check_whose_text_went_stale_while_it_waited_is_skipped():
    """In a burst of changes the checks wait for the one check thread; one whose text has
    been replaced by then does no work (its diagnostics would be dropped anyway)."""
    from papercut_compiler.lsp.server import _check

    path = str(SCENES / "operators.yaml")
    text = (SCENES / "operators.yaml").read_text(encoding="utf-8")
    assert _check(path, text, (), lambda: False) is None
    found, index = _check(path, text, (), lambda: True)
    assert found == [] and index is not None and index.definitions


def test_a_document_closed_while_it_is_checked_and_opened_again(server, tmp_path):
    """Closing a document whose check or evaluation is running, then opening it again with
    another text: nothing of the closed one is published or logged as a traceback; the
    reopened text gets its own diagnostics. (The server went by the document's URI and
    version, which start again at 1 when it is opened again: the closed text's check
    published an empty set as version 1 of the reopened, broken one. Then the test itself
    raced, in CI: the sets the server sent just before it handled the close could arrive after
    the reopening; the client now waits for the close's own set before it opens again.)"""
    import asyncio

    path = tmp_path / "closed.yaml"
    text = (SCENES / "operators.yaml").read_text(encoding="utf-8")
    path.write_text(text)
    broken = text.replace("kind: circle", "kind: circel", 1)
    c = server.client

    async def go():
        for pause in (0.0, 0.05, 0.5):
            logged = len(c.log)
            uri = c.open(path, text=broken)
            c.change(uri, text)
            await asyncio.sleep(pause)  # the check, or the evaluation, is running
            await c.close(uri)  # what the server sent before the close may arrive after it
            uri = c.open(path, text=broken)
            found = await c.diagnostics_for(uri, 1)
            assert [d.message for d in found] and all("circel" in d.message for d in found), found
            await asyncio.sleep(1.0)  # what the closed document's work would publish, if any
            for p in _drain(c, uri):
                assert p.version == 1 and all("circel" in d.message for d in p.diagnostics), p
            assert not [line for line in c.log[logged:] if "Traceback" in line]
            await c.close(uri)

    server.run(go())


def test_requests_about_a_document_that_is_not_open_get_empty_answers(server, tmp_path):
    """Found by sending the storm's requests about a closed document whose file is gone (an
    editor's request can race its didClose): pygls read the file from disk, and the server
    answered each with an internal error and logged a traceback."""
    import asyncio

    path = tmp_path / "gone.yaml"
    path.write_text((SCENES / "operators.yaml").read_text(encoding="utf-8"))
    c = server.client

    async def go():
        uri = c.open(path)
        await c.evaluated_for(uri, 1)
        c.client.text_document_did_close(types.DidCloseTextDocumentParams(types.TextDocumentIdentifier(uri)))
        path.unlink()
        c.save(uri)  # a save that came after the close: nothing is checked nor published
        logged = len(c.log)
        doc = types.TextDocumentIdentifier(uri)
        at = types.Position(5, 4)
        answers = await asyncio.gather(
            c.client.text_document_completion_async(types.CompletionParams(doc, at)),
            c.client.text_document_hover_async(types.HoverParams(doc, at)),
            c.client.text_document_definition_async(types.DefinitionParams(doc, at)),
            c.client.text_document_references_async(types.ReferenceParams(types.ReferenceContext(True), doc, at)),
            c.client.text_document_prepare_rename_async(types.PrepareRenameParams(doc, at)),
            c.client.text_document_rename_async(types.RenameParams(doc, at, "other")),
            c.client.text_document_code_action_async(
                types.CodeActionParams(doc, types.Range(at, at), types.CodeActionContext([]))
            ),
            c.client.text_document_code_lens_async(types.CodeLensParams(doc)),
        )
        assert list(answers[0].items) == [] and answers[1:3] == [None, None]
        assert list(answers[3]) == [] and answers[4:6] == [None, None]
        assert list(answers[6]) == [] and list(answers[7]) == []
        await asyncio.sleep(0.5)
        assert not [line for line in c.log[logged:] if "Traceback" in line]
        sets = _drain(c, uri)
        assert all(not p.diagnostics for p in sets), sets  # the close's empty set, nothing after

    server.run(go())


def test_the_fuzzer_waits_for_the_version_of_the_session_it_sent():
    """A document opened again counts its versions from 1 again: the full check the replay
    waits for (after a pause, and at the end) is the one of the last opening, not an earlier
    opening's notice of the same version still in the client's queue (the replay went on as
    if the last text had been checked, and judged the sets received so far)."""
    import asyncio
    from types import SimpleNamespace

    from papercut_compiler.lsp.client import SceneClient
    from tests.fuzz.lsp import _whole_check

    uri = "file:///x.yaml"
    c = SimpleNamespace(received=[], diagnostics={}, evaluated={}, _queue=SceneClient._queue)

    def came(kind: str, **params) -> None:
        p = SimpleNamespace(uri=uri, **params)
        c.received.append((kind, p))
        SceneClient._queue(c.diagnostics if kind == "diagnostics" else c.evaluated, uri).put_nowait(p)

    async def go():
        came("diagnostics", version=3)
        came("evaluated", version=3, final=True)  # of the first opening
        came("diagnostics", version=None)  # the close's
        waiting = asyncio.ensure_future(_whole_check(c, uri, 0, (1, 3)))
        for _ in range(5):
            await asyncio.sleep(0)
        assert not waiting.done()
        came("diagnostics", version=3)
        came("evaluated", version=3, final=False)  # the verdict: not the whole check
        for _ in range(5):
            await asyncio.sleep(0)
        assert not waiting.done()
        came("evaluated", version=3, final=True)
        await asyncio.wait_for(waiting, 10)
        await asyncio.wait_for(_whole_check(c, uri, 0, (1, 3), refused=True), 10)

    asyncio.run(go())
