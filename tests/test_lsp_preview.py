"""From the editor to the picture without a command by hand (issue 11): the language server
offers a code lens at the top of a scene that opens its live preview, or opens it on its own
when the client asks for that at start-up; the editor is asked to show the page
(window/showDocument, external), and the page shows the design as it is saved, pieces and all
when it falls apart."""

from __future__ import annotations

import asyncio
import json
import time
import urllib.request

from conftest import SCENES
from lsprotocol import types

from papercut_compiler.lsp.client import SceneClient
from papercut_compiler.lsp.preview import COMMAND

FALLS_APART = "\n  cut: {kind: rectangle, center: [160, 90], size: [320, 5]}\n"


def _state(url: str, want, timeout: float = 120) -> dict:
    """The preview's state once `want(state)` holds (it builds in the background)."""
    deadline = time.monotonic() + timeout
    while True:
        with urllib.request.urlopen(url + "state.json", timeout=10) as r:
            state = json.loads(r.read())
        if want(state) or time.monotonic() > deadline:
            return state
        time.sleep(0.3)


def _operators(tmp_path):
    scene = tmp_path / "operators.yaml"
    scene.write_text((SCENES / "operators.yaml").read_text())
    return scene


def test_the_code_lens_opens_the_preview_and_the_editor_is_asked_to_show_it(tmp_path):
    scene = _operators(tmp_path)

    async def go():
        async with SceneClient("--cache", str(tmp_path / "cache")) as c:
            uri = c.open(scene)
            lenses = await c.client.text_document_code_lens_async(
                types.CodeLensParams(text_document=types.TextDocumentIdentifier(uri=uri))
            )
            assert [(lens.command.title, lens.command.command) for lens in lenses] == [
                ("Open the live preview", COMMAND)
            ]
            url = await c.client.workspace_execute_command_async(
                types.ExecuteCommandParams(command=COMMAND, arguments=lenses[0].command.arguments)
            )
            shown = await asyncio.wait_for(c.shown.get(), 30)
            assert shown.uri == url and shown.external is True
            return url

    url = asyncio.run(go())
    assert url.startswith("http://127.0.0.1:")
    # the server has ended, and its preview with it
    try:
        urllib.request.urlopen(url, timeout=3)
    except OSError:
        pass
    else:
        raise AssertionError("the preview outlived the language server")


def test_with_preview_on_open_the_page_shows_a_design_that_falls_apart_in_its_pieces(tmp_path):
    scene = _operators(tmp_path)
    text = scene.read_text()
    # a bar cut across the whole sheet: the design falls apart at the root operator
    scene.write_text(
        text.replace("\ndesign: with_without\n", FALLS_APART + "design: {kind: difference, a: with_without, b: cut}\n")
    )

    async def go():
        async with SceneClient("--cache", str(tmp_path / "cache"), "--preview", "on-open") as c:
            c.open(scene)
            shown = await asyncio.wait_for(c.shown.get(), 60)
            state = await asyncio.to_thread(
                _state, shown.uri, lambda s: s["status"] not in ("building",)
            )
            return state

    state = asyncio.run(go())
    assert state["status"] == "invalid", state["status"]
    falls = [p for p in state["problems"] if "falls apart" in p["message"]]
    assert len(falls) == 1
    root = scene.read_text().splitlines().index("design: {kind: difference, a: with_without, b: cut}")
    assert (falls[0]["line"], falls[0]["col"]) == (root + 1, 9)  # at the operator
    colours = falls[0]["pieces"]
    assert len(colours) >= 2 and len(set(colours)) == len(colours)  # each piece its own colour
    assert all(c.lower() in state["svg"].lower() for c in colours)  # and drawn so


def test_the_client_can_ask_for_the_preview_on_open(tmp_path):
    """The initialization option does what `--preview on-open` does (for clients that pass
    options rather than arguments)."""
    scene = _operators(tmp_path)

    async def go():
        async with SceneClient("--no-cache", options={"preview": "on-open"}) as c:
            c.open(scene)
            return await asyncio.wait_for(c.shown.get(), 60)

    assert asyncio.run(go()).uri.startswith("http://127.0.0.1:")


def test_no_preview_is_started_once_the_previews_are_closed(tmp_path):
    """The server closes its previews at shutdown; a preview asked for after that (a document
    opened with `on-open` as the editor shut the server down) was started all the same, in a
    session of its own, and outlived the server. It is refused now, and nothing is started."""
    from papercut_compiler.lsp.preview import PreviewError, Previews

    scene = _operators(tmp_path)
    previews = Previews(None)
    previews.close()
    try:
        previews.open(str(scene))
    except PreviewError as exc:
        assert "shutting down" in str(exc)
    else:
        raise AssertionError("a preview was started after the close")
    finally:
        started = list(previews.running.values())
        previews.running.clear()
        for proc, _ in started:
            proc.kill()
            proc.wait()
    assert started == []
