"""`papercut lsp`'s diagnostics of the design, driven as a client over stdio: the pieces of a
design that falls apart as related information at the operator (or in the message, for a
client that shows none), severities and codes, and staged publishing (the check's at once,
the verdict, then the manufacturability rules) in which no set published for a version of
the text holds a diagnostic of an earlier one."""

from __future__ import annotations

import asyncio
import re

import pytest
from conftest import TEST_SCENES
from lsprotocol import types
from test_lsp import Session

from papercut_compiler.lsp.server import DEBOUNCE

SEV = types.DiagnosticSeverity

THREE = """\
version: 1
name: three pieces
sheet: {width: 100mm, height: 100mm, margin: 5mm}
nodes:
  disc: {kind: circle, center: [50, 50], radius: 40}
  low: {kind: rectangle, center: [50, 35], size: [90, 4]}
  high: {kind: rectangle, center: [50, 65], size: [90, 4]}
  bars: {kind: group, of: [low, high]}
design: {kind: difference, a: disc, b: bars}
"""

WHOLE = THREE.replace("size: [90, 4]}\n  high", "size: [60, 4]}\n  high").replace(
    "center: [50, 65], size: [90, 4]", "center: [50, 65], size: [60, 4]"
)  # the bars inside the disc: one piece with two holes

_PIECE = re.compile(
    r"^piece (\d+) of (\d+): bounds (-?[\d.]+),(-?[\d.]+)–(-?[\d.]+),(-?[\d.]+) mm, "
    r"area ([\d.e+]+) mm²$"
)


@pytest.fixture(scope="module")
def server(tmp_path_factory):
    s = Session(tmp_path_factory.mktemp("lsp-related-cache"))
    yield s
    s.close()


def _drain(c, uri: str) -> list[types.PublishDiagnosticsParams]:
    """Every set published for `uri` since the last call, in order."""
    queue = c._queue(c.diagnostics, uri)
    return [queue.get_nowait() for _ in range(queue.qsize())]


def test_falls_apart_lists_each_piece_as_related_information(server, tmp_path):
    scene = tmp_path / "three.yaml"
    scene.write_text(THREE)
    c = server.client

    async def go():
        uri = c.open(scene)
        notice = await c.evaluated_for(uri, 1)
        assert notice.code == 1
        [d] = await c.latest(uri)
        assert d.code == "falls-apart" and d.severity == SEV.Error
        assert "falls apart into 3 pieces (each one below)" in d.message
        assert "mm² at x" not in d.message  # the listing moved to the related information
        line = THREE.splitlines()[d.range.start.line]
        assert line[d.range.start.character : d.range.end.character].startswith(
            "{kind: difference"
        )
        assert len(d.related_information) == 3
        areas, ys = [], []
        for k, info in enumerate(d.related_information, 1):
            assert info.location.uri == uri and info.location.range == d.range
            m = _PIECE.match(info.message)
            assert m, info.message
            assert (int(m.group(1)), int(m.group(2))) == (k, 3)
            x0, y0, x1, y1 = (float(m.group(i)) for i in range(3, 7))
            assert 10 - 0.1 <= x0 < x1 <= 90 + 0.1
            areas.append(float(m.group(7)))
            ys.append((y0, y1))
        assert areas == sorted(areas, reverse=True)  # largest first
        # the middle band lies between the bars, the caps beyond them
        assert sorted(ys)[1] == pytest.approx((37, 63), abs=0.05)
        assert sorted(ys)[0][1] == pytest.approx(33, abs=0.05)
        assert sorted(ys)[2][0] == pytest.approx(67, abs=0.05)
        v = c.change(uri, WHOLE)
        await c.evaluated_for(uri, v)
        assert await c.latest(uri) == []

    server.run(go())


def test_a_client_without_related_information_gets_the_pieces_in_the_message(tmp_path):
    scene = tmp_path / "three.yaml"
    scene.write_text(THREE)
    s = Session(tmp_path / "cache", related=False)
    try:
        c = s.client

        async def go():
            uri = c.open(scene)
            await c.evaluated_for(uri, 1)
            [d] = await c.latest(uri)
            assert d.code == "falls-apart" and not d.related_information
            assert "falls apart into 3 pieces: " in d.message
            assert d.message.count("mm² at x") == 3

        s.run(go())
    finally:
        s.close()


def _thin_neck(tmp_path, material: str = "") -> tuple:
    text = (TEST_SCENES / "thin_neck.yaml").read_text()
    if material:
        text = text.replace("nodes:\n", f"material: {material}\nnodes:\n")
    path = tmp_path / "thin_neck.yaml"
    path.write_text(text)
    return path, text


def test_severities_and_codes(server, tmp_path):
    """A rule made a warning is a Warning, an error rule an Error, what repair changed and
    what a node said are Hints; every diagnostic has a code and the source."""
    c = server.client
    warned, text = _thin_neck(tmp_path, "{severity: {bridge: warning}}")
    repaired = tmp_path / "repaired.yaml"
    repaired.write_text(text.replace("severity: {bridge: warning}", "repair: true"))
    noted = tmp_path / "noted.yaml"
    noted.write_text(
        THREE.replace("design: {kind: difference", "  cut: {kind: difference").replace(
            "b: bars}\n", "b: bars}\ndesign: {kind: bridge, of: cut}\n"
        ).replace("[90, 4]", "[60, 4]")
    )

    async def go():
        uri = c.open(warned)
        await c.evaluated_for(uri, 1)
        found = await c.latest(uri)
        by = {d.code: d for d in found}
        assert by["bridge"].severity == SEV.Warning, [(d.code, d.message) for d in found]
        assert by["hole"].severity == SEV.Error
        assert by["bridge"].range.start.line == text.splitlines().index(
            next(t for t in text.splitlines() if t.startswith("  neck:"))
        )

        uri = c.open(repaired)
        await c.evaluated_for(uri, 1)
        notes = await c.latest(uri)
        assert notes and all(d.severity == SEV.Hint for d in notes), [
            (d.code, d.severity, d.message) for d in notes
        ]
        assert {d.code for d in notes} == {"repaired"}

        uri = c.open(noted)
        await c.evaluated_for(uri, 1)
        [said] = await c.latest(uri)
        assert said.severity == SEV.Hint and said.code == "note"
        assert "one piece already" in said.message
        for d in found + notes + [said]:
            assert d.source == "papercut" and isinstance(d.code, str) and d.code

    server.run(go())


def test_staged_publishing_never_shows_a_stale_verdict(server, tmp_path):
    """Broken, fixed, broken again, fixed again: every set published for a fixed text is
    free of the falls-apart of the text before; for a broken text the falls-apart comes with
    the verdict, before the manufacturability check ends."""
    scene = tmp_path / "staged.yaml"
    scene.write_text(THREE)
    c = server.client

    async def go():
        uri = c.open(scene)
        await c.evaluated_for(uri, 1)
        _drain(c, uri)
        for text, broken in ((WHOLE, False), (THREE, True), (WHOLE, False)):
            v = c.change(uri, text)
            verdict = await c.evaluated_for(uri, v, final=False)
            sets = _drain(c, uri)
            assert sets and all(p.version == v for p in sets)
            first = sets[0]  # the check's, at once: nothing of the design yet
            assert [d.code for d in first.diagnostics] == []
            if broken:  # a design that falls apart has no rules to check: the verdict is final
                assert verdict.final and verdict.stage == "final"
                assert [d.code for d in sets[-1].diagnostics] == ["falls-apart"]
            else:
                if not verdict.final:
                    assert verdict.stage == "verdict"
                    await c.evaluated_for(uri, v)
                    sets += _drain(c, uri)
                for p in sets:
                    assert [d.code for d in p.diagnostics] == [], p

    server.run(go())


def test_a_fixed_rule_goes_with_the_text_that_fixes_it(server, tmp_path):
    """The thin neck's bridge violation is not carried into the sets published for a text
    whose neck is wide enough, neither at its check nor at its verdict; the verdict of a
    design that passes comes before its rules."""
    path, text = _thin_neck(tmp_path)
    c = server.client

    async def go():
        uri = c.open(path)
        await c.evaluated_for(uri, 1)
        assert {"bridge", "hole"} <= {d.code for d in await c.latest(uri)}
        wide = text.replace("size: [30, 0.3]", "size: [30, 2]")
        v = c.change(uri, wide)
        verdict = await c.evaluated_for(uri, v, final=False)
        assert verdict.stage == "verdict" and not verdict.final
        sets = [p for p in _drain(c, uri) if p.version == v]
        assert len(sets) == 2  # the check's, then the verdict's
        assert list(sets[-1].diagnostics) == []  # one piece, on the sheet; the rules not yet measured
        await c.evaluated_for(uri, v)
        sets += [p for p in _drain(c, uri) if p.version == v]
        assert [d.code for d in sets[-1].diagnostics] == ["hole"]
        for p in sets:
            assert "bridge" not in {d.code for d in p.diagnostics}

    server.run(go())


BAD = """\
version: 1
name: bad
sheet: {width: 100mm, height: 100mm, margin: 5mm}
nodes:
  t1: {kind: text, text: HI, font: Arial}
  t2: {kind: tiling, type: IH41, params: [0.2, 0.3, 0.4, 0.5, 0.6]}
  m1: {kind: motifs, motif: crescent, size: 10mm, spacing: 5mm, stroke: "M 10 10 Q"}
  p1: {kind: path, d: "M 0 0 L 10 10 Z"}
  i1: {kind: image, file: nope.png}
  c1: {kind: circle, radius: -3}
  u: {kind: union, a: t1, b: t2}
design: {kind: group, of: [u, m1, p1, i1, c1]}
"""


def test_scene_errors_have_their_kind_as_code(server, tmp_path):
    scene = tmp_path / "bad.yaml"
    scene.write_text(BAD)
    c = server.client

    async def go():
        uri = c.open(scene)
        found = await c.diagnostics_for(uri, 1)
        by_line = {}
        for d in found:
            assert d.severity == SEV.Error and d.source == "papercut"
            by_line.setdefault(d.range.start.line, set()).add(d.code)
        assert by_line == {
            4: {"font"},
            5: {"tiling-params"},
            6: {"path-data"},
            7: {"path-data"},
            8: {"missing-key", "unknown-key"},
            9: {"value"},
        }, [(d.range.start.line, d.code, d.message) for d in found]

    server.run(go())


def test_a_save_checks_again_without_dropping_the_rules_of_the_same_text(server, tmp_path):
    """Saving an unchanged text evaluates it again (the files it names may have changed), and
    what its rules found stays published meanwhile; a save while its evaluation runs starts no
    second one."""
    path, _ = _thin_neck(tmp_path)
    c = server.client

    def save(uri: str) -> None:
        c.client.text_document_did_save(
            types.DidSaveTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri))
        )

    async def go():
        uri = c.open(path)
        save(uri)  # at once, as editors do after a change: the open's evaluation goes on
        await c.evaluated_for(uri, 1)
        queue = c._queue(c.evaluated, uri)
        await asyncio.sleep(DEBOUNCE + 2)  # time for a second evaluation to say it ended
        assert queue.empty()  # the first save started no evaluation of its own
        _drain(c, uri)
        save(uri)
        notice = await c.evaluated_for(uri, 1)
        sets = _drain(c, uri)
        assert len(sets) >= 3  # the check's, the verdict's, the rules'
        for p in sets:
            assert {"bridge", "hole"} <= {d.code for d in p.diagnostics}, p
        assert notice.stage == "final"

    server.run(go())


def test_a_design_left_as_it_was_reuses_its_check(server, tmp_path):
    """The thin neck fails its rules, so the node cache keeps no verdict of them; the worker
    reuses its recent outcome when nothing it depends on changed (a comment at the end), and
    measures again when a position moved (a comment on top: every line one lower) or the
    design changed."""
    path, text = _thin_neck(tmp_path)
    c = server.client

    def found(ds) -> list:
        return sorted((d.code, d.range.start.line, d.message) for d in ds)

    async def go():
        uri = c.open(path)
        first = await c.evaluated_for(uri, 1)
        before = found(await c.latest(uri))
        assert {"bridge", "hole"} <= {code for code, _, _ in before}
        v = c.change(uri, text + "# a comment\n")
        notice = await c.evaluated_for(uri, v)
        assert notice.reused and notice.code == first.code == 1
        assert found(await c.latest(uri)) == before
        v = c.change(uri, "# a comment\n" + text)
        notice = await c.evaluated_for(uri, v)
        assert not notice.reused
        assert found(await c.latest(uri)) == [(k, line + 1, m) for k, line, m in before]
        v = c.change(uri, text.replace("size: [30, 0.3]", "size: [30, 0.35]"))
        notice = await c.evaluated_for(uri, v)
        assert not notice.reused
        assert "0.35" in " ".join(m for k, _, m in found(await c.latest(uri)) if k == "bridge")
        v = c.change(uri, text)  # an undo: the first outcome again, from the worker's memory
        notice = await c.evaluated_for(uri, v)
        assert notice.reused and found(await c.latest(uri)) == before

    server.run(go())
