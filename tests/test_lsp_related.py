"""`papercut lsp`'s diagnostics of the design, driven as a client over stdio: the pieces of a
design that falls apart as related information at the operator (or in the message, for a
client that shows none), severities and codes, and staged publishing (the check's at once,
the verdict, then the manufacturability rules) in which no set published for a version of
the text holds a diagnostic of an earlier one."""

from __future__ import annotations

import asyncio
import os
import re
import signal

import pytest
from conftest import TEST_SCENES
from lsprotocol import types
from test_lsp import SCENE, Session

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


@pytest.fixture(scope="module", params=["cache", "no-cache"])
def staged(request, server):
    """The module's server, and one started with `--no-cache`: both publish the same stages."""
    if request.param == "cache":
        yield server
        return
    s = Session(None)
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


def test_staged_publishing_never_shows_a_stale_verdict(staged, tmp_path):
    """Broken, fixed, broken again, fixed again: every set published for a fixed text is
    free of the falls-apart of the text before; for a broken text the falls-apart comes with
    the verdict, before the manufacturability check ends. The same with `--no-cache`."""
    scene = tmp_path / "staged.yaml"
    scene.write_text(THREE)
    c = staged.client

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
            else:  # the verdict first, in a set of its own, then the rules'
                assert verdict.stage == "verdict" and not verdict.final
                await c.evaluated_for(uri, v)
                sets += _drain(c, uri)
                assert len(sets) == 3 and all(p.version == v for p in sets)
                for p in sets:
                    assert [d.code for d in p.diagnostics] == [], p

    staged.run(go())


def test_a_fixed_rule_goes_with_the_text_that_fixes_it(staged, tmp_path):
    """The thin neck's bridge violation is not carried into the sets published for a text
    whose neck is wide enough, neither at its check nor at its verdict; the verdict of a
    design that passes comes before its rules, with a node cache or without one."""
    path, text = _thin_neck(tmp_path)
    c = staged.client

    async def go():
        uri = c.open(path)
        await c.evaluated_for(uri, 1)
        assert {"bridge", "hole"} <= {d.code for d in await c.latest(uri)}
        wide = text.replace("size: [30, 0.3]", "size: [30, 2]")
        v = c.change(uri, wide)
        verdict = await c.evaluated_for(uri, v, final=False)
        assert verdict.stage == "verdict" and not verdict.final
        await c.evaluated_for(uri, v)
        sets = [p for p in _drain(c, uri) if p.version == v]
        assert len(sets) == 3  # the check's, the verdict's, the rules'
        assert list(sets[1].diagnostics) == []  # one piece, on the sheet; the rules not yet measured
        assert [d.code for d in sets[-1].diagnostics] == ["hole"]
        for p in sets:
            assert "bridge" not in {d.code for d in p.diagnostics}

    staged.run(go())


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
    second one. The worker is paused (SIGSTOP) while the server reads that save: the thin
    neck is checked in a few hundredths of a second, and on a loaded machine the check had
    ended before the server read a save sent as soon as the worker had the job (CI saw it
    twice), which is rightly evaluated again."""
    path, _ = _thin_neck(tmp_path)
    c = server.client

    def save(uri: str) -> None:
        c.client.text_document_did_save(
            types.DidSaveTextDocumentParams(text_document=types.TextDocumentIdentifier(uri=uri))
        )

    async def go():
        simple = c.open(tmp_path / "simple.yaml", SCENE)  # then the worker is warm and idle
        pid = (await c.evaluating_for(simple, 1)).pid
        await c.figures_for(simple, 1)
        os.kill(pid, signal.SIGSTOP)
        try:
            uri = c.open(path)
            assert (await c.evaluating_for(uri, 1)).pid == pid  # the paused worker has the job
            save(uri)  # as editors do after a change: the open's evaluation goes on
            # the open's check and the save's: the server has read the save by then, and the
            # paused worker can have answered nothing (that would publish a third set)
            await c.diagnostics_for(uri, 1)
            await c.diagnostics_for(uri, 1)
        finally:
            os.kill(pid, signal.SIGCONT)
        await c.evaluated_for(uri, 1)
        queue = c._queue(c.evaluated, uri)
        # a window for a second evaluation to say it ended, had the first save started one (no
        # notice marks its absence: a slow machine can only let this pass, never fail it)
        await asyncio.sleep(DEBOUNCE + 2)
        assert queue.empty()  # the first save started no evaluation of its own
        _drain(c, uri)
        save(uri)  # after the whole check, figures or not: evaluated again
        notice = await c.evaluated_for(uri, 1)
        sets = _drain(c, uri)
        assert len(sets) >= 3  # the check's, the verdict's, the rules'
        for p in sets:
            assert {"bridge", "hole"} <= {d.code for d in p.diagnostics}, p
        assert notice.stage == "final"

    server.run(go())


def _many_holes(count: int) -> str:
    """A square with `count` small round holes, each a node: its figures (every node's,
    measured after the whole check) take a moment to come."""
    holes = [
        f"  h{i}: {{kind: circle, center: [{16 + (i % 20) * 8.6:.1f}, {16 + (i // 20) * 11}], radius: 2}}\n"
        for i in range(count)
    ]
    return (
        "version: 1\nname: many holes\nsheet: {width: 200mm, height: 200mm, margin: 5mm}\nnodes:\n"
        "  sq: {kind: rectangle, center: [100, 100], size: [180, 180]}\n"
        + "".join(holes)
        + f"  holes: {{kind: group, of: [{', '.join(f'h{i}' for i in range(count))}]}}\n"
        "design: {kind: difference, a: sq, b: holes}\n"
    )


def test_a_save_right_after_the_whole_check_evaluates_again(server, tmp_path):
    """A save the server reads after the whole check's notice but before the figures that
    follow it is evaluated again: the evaluation that ended has read the files already. (The
    server took it for a save during that evaluation and evaluated nothing: it counted the
    evaluation as running until its figures had come.) The figures of three hundred nodes
    take a tenth of a second or more, and the worker is paused (SIGSTOP) as soon as the
    notice comes, until the server has read the save (its check's set): the figures, unless
    written in the moment before the pause, come after the save. (The test relied on the
    save reaching the server before the figures; either way a correct server passes it.)"""
    path = tmp_path / "many.yaml"
    path.write_text(_many_holes(300))
    c = server.client

    async def go():
        uri = c.open(path)
        pid = (await c.evaluating_for(uri, 1)).pid
        first = await c.evaluated_for(uri, 1)
        os.kill(pid, signal.SIGSTOP)  # measuring the figures, most likely
        try:
            assert first.code == 0
            _drain(c, uri)  # the sets of the check, published before its notice
            c.save(uri)
            await c.diagnostics_for(uri, 1)  # the save's check: the server has read the save
        finally:
            os.kill(pid, signal.SIGCONT)
        again = await c.evaluated_for(uri, 1)
        assert again.final and again.code == 0 and again.reused  # the same files, remembered

    server.run(go())


def _found(ds) -> list:
    return sorted((d.code, d.range.start.line, d.message) for d in ds)


async def _comments_reuse_or_move(c, path, text: str, code: int):
    """Open `path` (whose rules find a bridge and a hole), then add a comment at the end (the
    worker's memory answers: the same diagnostics, the same exit `code`) and one on top (every
    line one lower: measured again, each diagnostic one line down). Returns the uri and the
    first diagnostics."""
    uri = c.open(path)
    first = await c.evaluated_for(uri, 1)
    before = _found(await c.latest(uri))
    assert {"bridge", "hole"} <= {k for k, _, _ in before}, before
    v = c.change(uri, text + "# a comment\n")
    notice = await c.evaluated_for(uri, v)
    assert notice.reused and notice.code == first.code == code
    assert _found(await c.latest(uri)) == before
    v = c.change(uri, "# a comment\n" + text)
    notice = await c.evaluated_for(uri, v)
    assert not notice.reused
    assert _found(await c.latest(uri)) == [(k, line + 1, m) for k, line, m in before]
    return uri, before


def test_a_design_left_as_it_was_reuses_its_check(server, tmp_path):
    """The thin neck fails its rules; the worker reuses its recent outcome when nothing it
    depends on changed (a comment at the end), and checks again when a position moved (a
    comment on top: every line one lower) or the design changed."""
    path, text = _thin_neck(tmp_path)
    c = server.client

    async def go():
        uri, before = await _comments_reuse_or_move(c, path, text, code=1)
        v = c.change(uri, text.replace("size: [30, 0.3]", "size: [30, 0.35]"))
        notice = await c.evaluated_for(uri, v)
        assert not notice.reused
        assert "0.35" in " ".join(m for k, _, m in _found(await c.latest(uri)) if k == "bridge")
        v = c.change(uri, text)  # an undo: the first outcome again, from the worker's memory
        notice = await c.evaluated_for(uri, v)
        assert notice.reused and _found(await c.latest(uri)) == before

    server.run(go())


LAYERED = """\
version: 1
name: thin neck box
sheet: {width: 100mm, height: 60mm, margin: 5mm}
material: {severity: {bridge: warning, hole: warning}}
nodes:
  left: {kind: circle, center: [30, 30], radius: 15}
  right: {kind: circle, center: [70, 30], radius: 15}
  neck: {kind: rectangle, center: [50, 30], size: [30, 0.3]}
  tiny: {kind: circle, center: [30, 30], radius: 0.2, as: holes}
  both: {kind: group, of: [left, right]}
  joined: {kind: union, a: both, b: neck}
  cut: {kind: intersect, a: joined, b: tiny}
  frame: {kind: frame, border: 6}
layers:
  - {design: cut, name: necks}
  - {design: frame}
stack: {registration: none}
"""


def test_a_layered_design_left_as_it_was_reuses_its_check(server, tmp_path):
    """A layered scene whose front layer passes with warnings is remembered as a flat one
    is: a comment at the end, an undo reuse the outcome; a line added on top, a changed layer
    or node checks again."""
    path = tmp_path / "box.yaml"
    path.write_text(LAYERED)
    c = server.client

    async def go():
        uri, before = await _comments_reuse_or_move(c, path, LAYERED, code=0)
        assert all(m.startswith("layer 1 (necks): ") for k, _, m in before if k in ("bridge", "hole"))
        v = c.change(uri, LAYERED.replace("{design: frame}", "{design: frame, name: back}"))
        notice = await c.evaluated_for(uri, v)
        assert not notice.reused
        v = c.change(uri, LAYERED.replace("size: [30, 0.3]", "size: [30, 0.35]"))
        notice = await c.evaluated_for(uri, v)
        assert not notice.reused
        assert "0.35" in " ".join(m for k, _, m in _found(await c.latest(uri)) if k == "bridge")
        v = c.change(uri, LAYERED)  # an undo
        notice = await c.evaluated_for(uri, v)
        assert notice.reused and _found(await c.latest(uri)) == before

    server.run(go())


def _grid(bars: int) -> str:
    """A square cut by `bars` horizontal and `bars` vertical bars: (bars + 1)² pieces."""
    step = 80 / (bars + 1)
    cuts = [f"{{kind: rectangle, center: [50, {10 + step * (i + 1):.3f}], size: [84, 0.8]}}" for i in range(bars)]
    cuts += [f"{{kind: rectangle, center: [{10 + step * (i + 1):.3f}, 50], size: [0.8, 84]}}" for i in range(bars)]
    return (
        "version: 1\nname: grid\nsheet: {width: 100mm, height: 100mm, margin: 5mm}\nnodes:\n"
        "  square: {kind: rectangle, center: [50, 50], size: [80, 80]}\n"
        f"  bars: {{kind: group, of: [{', '.join(cuts)}]}}\n"
        "design: {kind: difference, a: square, b: bars}\n"
    )


def test_more_pieces_than_are_listed_are_counted_from_the_data(server, tmp_path):
    """A design in 256 pieces: the largest 200 are related information and one more entry
    counts the rest, the count the pipeline's (not read back from the message, which lists
    only five of them); a client without related information gets the message as `build`
    prints it."""
    from papercut_compiler.lsp.worker import MAX_PIECES

    text = _grid(15)
    scene = tmp_path / "grid.yaml"
    scene.write_text(text)
    c = server.client

    async def go():
        uri = c.open(scene)
        notice = await c.evaluated_for(uri, 1)
        assert notice.code == 1
        [d] = await c.latest(uri)
        assert d.code == "falls-apart"
        assert d.message == "difference: the result falls apart into 256 pieces (each one below)"
        info = [i.message for i in d.related_information]
        assert len(info) == MAX_PIECES + 1
        assert [_PIECE.match(m).group(2) for m in info[:-1]] == ["256"] * MAX_PIECES
        assert info[-1] == f"and {256 - MAX_PIECES} smaller pieces"

    server.run(go())
    s = Session(tmp_path / "cache", related=False)
    try:

        async def plain():
            uri = s.client.open(scene)
            await s.client.evaluated_for(uri, 1)
            [d] = await s.client.latest(uri)
            assert not d.related_information
            assert d.message.startswith("difference: the result falls apart into 256 pieces: ")
            assert d.message.endswith("; and 251 more")

        s.run(plain())
    finally:
        s.close()


def test_the_piece_count_is_data_not_text():
    """diagnostics.to_lsp counts the pieces from the diagnostic's data: a message that says
    nothing of them still gets 'piece k of N' and the rest counted."""
    from papercut_compiler.errors import Diagnostic, Position
    from papercut_compiler.lsp.diagnostics import to_lsp

    pieces = ((0.0, 0.0, 1.0, 1.0, 1.0), (2.0, 0.0, 3.0, 1.0, 0.5))
    d = Diagnostic(Position("x.yaml", 1, 1), "difference: no count here", pieces=pieces, piece_count=7)
    got = to_lsp(d, ["design: x"], lambda s: types.Range(types.Position(0, 0), types.Position(0, 1)), "file:///x.yaml")
    assert got.message == "difference: no count here"
    assert [i.message for i in got.related_information] == [
        "piece 1 of 7: bounds 0.0,0.0–1.0,1.0 mm, area 1 mm²",
        "piece 2 of 7: bounds 2.0,0.0–3.0,1.0 mm, area 0.5 mm²",
        "and 5 smaller pieces",
    ]
    assert Diagnostic(Position("x.yaml", 1, 1), "m", pieces=pieces).piece_count == 2


def test_a_file_written_again_in_the_same_tick_is_read_again(tmp_path):
    """The worker's node cache and memory go by the hashes of the files a design read; a file
    written again within one tick of the filesystem's clock keeps its size and mtime, and its
    remembered hash was the old content's: the worker answered the old motif's outcome (a
    design that passes) for a motif that `check --design` refuses. (The write in the same tick
    is made here by giving the file its mtime back. The file's mtime is an hour ahead, as a
    file read the moment it was written is to the cache: the test wrote it and then took
    more than SETTLED_NS to read it on a loaded machine, and the cache then rightly kept the
    hash of a file that had settled, which no real write in the same tick could change.)"""
    import os
    import time

    from papercut_compiler.cache import NodeCache
    from papercut_compiler.lsp import worker
    from tests.fuzz.lsp import expected

    good = '<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 90 0 L 45 80 Z"/></svg>'
    flat = good.replace("45 80", "45 00")  # as many bytes; a motif with no height
    text = (
        "version: 1\nname: motif\nsheet: {width: 100mm, height: 100mm, margin: 5mm}\nnodes:\n"
        "  sq: {kind: rectangle, center: [50, 50], size: [80, 80]}\n"
        '  m: {kind: motifs, motif_file: m.svg, size: 10mm, spacing: 5mm, stroke: "M 20 50 L 80 50", as: holes}\n'
        "design: {kind: difference, a: sq, b: m}\n"
    )
    scene, svg = tmp_path / "motif.yaml", tmp_path / "m.svg"
    scene.write_text(text)
    svg.write_text(good)
    fresh = time.time_ns() + 3600 * 10**9
    os.utime(svg, ns=(fresh, fresh))
    cache = NodeCache(tmp_path / "cache")

    def final() -> list:
        job = {"id": 1, "path": str(scene), "text": text, "allow_dirs": [], "checked": False}
        [answer] = [a for a in worker.run(job, cache) if a.get("final")]
        return sorted(d["message"] for d in answer["diagnostics"])

    assert final() == [m for _, m, _ in expected(scene, text)[0]] == []
    was = svg.stat()
    svg.write_text(flat)
    os.utime(svg, ns=(was.st_atime_ns, was.st_mtime_ns))
    refused = [m for _, m, _ in expected(scene, text)[0]]
    assert refused and "no height" in refused[0]
    assert final() == refused
