"""`papercut preview` in a real browser (Debian's Chromium, headless, through Playwright), its
server without one, and `check --design --markup` for a design that falls apart."""

from __future__ import annotations

import json
import os
import queue
import re
import shutil
import signal
import subprocess
import sys
import threading
import urllib.error
import urllib.request
from pathlib import Path
from xml.etree import ElementTree

import pytest
from conftest import ROOT, SCENES, TEST_SCENES, need_tool, run_cli, save

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-background-networking",
    "--disable-component-update",
    "--no-first-run",
    "--disable-sync",
]
# how long Chromium may take to start and the page to show a build (ms): a bound for one that
# never does, which a loaded machine (Chromium, the preview's builds, the test on two cores)
# must not reach
BROWSER_WAIT = 180_000
SCREENSHOT = os.environ.get("PAPERCUT_PREVIEW_SCREENSHOT")  # keep the screenshot here, to look at


def _design_position(path: Path, text: str) -> str:
    """`file:line:col` of the value of `design:` in `text`, as errors name it."""
    for n, line in enumerate(text.splitlines(), 1):
        if line.startswith("design:"):
            col = len("design:") + len(line[len("design:") :]) - len(line[len("design:") :].lstrip()) + 1
            return f"{path}:{n}:{col}"
    raise AssertionError("no design line")


def _falls_apart_error():
    from papercut_compiler.errors import DesignError
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    with pytest.raises(DesignError) as info:
        evaluate_scene(*check_scene(TEST_SCENES / "falls_apart.yaml"))
    return info.value


def test_a_design_that_falls_apart_carries_its_pieces_outside_the_message():
    exc = _falls_apart_error()
    (d,) = exc.diagnostics
    assert len(d.pieces) == 2
    # the pieces are the ones the message lists: same areas, same bounds, largest first
    for piece, (area, x0, x1, y0, y1) in zip(
        d.pieces, re.findall(r"([\d.e+]+) mm² at x ([\d.]+)\.\.([\d.]+) mm, y ([\d.]+)\.\.([\d.]+) mm", d.message), strict=True
    ):
        assert f"{piece.area:.3g}" == area
        assert [f"{v:.1f}" for v in piece.bounds] == [x0, y0, x1, y1]
    assert "POLYGON" not in str(exc) and "pieces=" not in repr(d)
    from dataclasses import replace

    assert replace(d, pieces=()) == d  # the payload is not part of what a diagnostic is


def test_an_inner_operator_that_falls_apart_carries_its_pieces(tmp_path):
    from papercut_compiler.errors import DesignError
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    scene = tmp_path / "inner.yaml"
    scene.write_text(
        "version: 1\nname: inner\nsheet: {width: 100mm, height: 100mm, margin: 5mm}\nnodes:\n"
        "  disc: {kind: circle, radius: 40}\n  bar: {kind: rectangle, size: [90, 6]}\n"
        "  cut: {kind: difference, a: disc, b: bar}\n"
        "design: {kind: translate, of: cut, by: [1, 0]}\n"
    )
    with pytest.raises(DesignError) as info:
        evaluate_scene(*check_scene(scene))
    (d,) = info.value.diagnostics
    assert (d.position.line, d.position.col) == (7, 8) and len(d.pieces) == 2


def test_markup_draws_the_pieces_of_a_design_that_falls_apart(tmp_path):
    from pypdf import PdfReader

    from papercut_compiler.manufacture.markup import piece_colour

    pdftoppm = need_tool("pdftoppm")
    markup = tmp_path / "apart.pdf"
    scene = TEST_SCENES / "falls_apart.yaml"
    result = run_cli("check", "--design", "--markup", str(markup), str(scene))
    assert result.returncode == 1
    (message,) = [line for line in result.stderr.splitlines() if ": error: " in line]
    reader = PdfReader(markup)
    assert len(reader.pages) == 2
    listed = " ".join(reader.pages[1].extract_text().split())
    assert message.split(": error: ")[0] in listed and "falls apart into 2 pieces" in listed
    subprocess.run([pdftoppm, "-r", "20", "-f", "1", "-l", "1", "-png", str(markup), str(tmp_path / "p")], check=True)
    from PIL import Image

    (png,) = tmp_path.glob("p*.png")
    pixels = Image.open(png).convert("RGB").getcolors(1 << 20)
    for k in (0, 1):
        want = tuple(round(c * 255) for c in piece_colour(k))
        near = sum(n for n, rgb in pixels if max(abs(a - b) for a, b in zip(rgb, want, strict=True)) <= 6)
        assert near > 100, (k, want)  # each half of the disc is a large patch of its colour
    assert piece_colour(0) != piece_colour(1)


def test_markup_without_design_is_an_error(tmp_path):
    markup = tmp_path / "m.pdf"
    result = run_cli("check", "--markup", str(markup), str(TEST_SCENES / "falls_apart.yaml"))
    assert result.returncode == 2
    assert result.stderr.strip().count("\n") == 0 and "--markup needs --design" in result.stderr
    assert not markup.exists()


def test_piece_colours_are_distinct_and_not_the_papers_red():
    from papercut_compiler.manufacture.markup import piece_hex
    from papercut_compiler.preview.drawing import paper_hex

    colours = [piece_hex(k) for k in range(40)]
    assert len(set(colours)) == 40 and paper_hex() not in colours
    assert paper_hex() == "#f20c24"  # the PDF's CMYK (0, 0.95, 0.85, 0.05) on screen


def _get(url: str, host: str | None = None) -> tuple[int, str, bytes]:
    request = urllib.request.Request(url, headers={"Host": host} if host else {})
    try:
        with urllib.request.urlopen(request, timeout=10) as r:
            return r.status, r.headers.get("Content-Type", ""), r.read()
    except urllib.error.HTTPError as exc:
        return exc.code, exc.headers.get("Content-Type", ""), exc.read()


def _event(stream) -> list[bytes]:
    """The lines of the next event on a server-sent event stream, past keep-alive comments
    (one comes after KEEPALIVE_SECONDS without a state: a slow build here can let one in)."""
    while True:
        lines = []
        while (line := stream.readline()) not in (b"\n", b""):
            lines.append(line)
        if not lines or not all(line.startswith(b":") for line in lines):
            return lines


def test_the_server_serves_state_drawing_and_events_to_loopback_only():
    from papercut_compiler.preview.server import Published, start_server
    from papercut_compiler.preview.snapshot import build_snapshot

    scene = TEST_SCENES / "falls_apart.yaml"
    published = Published(str(scene))
    httpd = start_server(published)
    try:
        port = httpd.server_address[1]
        assert httpd.server_address[0] == "127.0.0.1"
        base = f"http://127.0.0.1:{port}"
        events = urllib.request.urlopen(base + "/events", timeout=10)
        assert events.headers["Content-Type"] == "text/event-stream"
        assert events.readline() == b"retry: 1000\n"
        assert events.readline() == b"\n"
        first = _event(events)  # the state before any build
        assert first[0] == b"event: state\n" and b'"version": 0' in first[2]
        published.publish(build_snapshot(scene, str(scene)))
        update = _event(events)
        assert update[0] == b"event: state\n" and json.loads(update[2][6:]) == {"version": 1, "status": "invalid"}
        events.close()
        code, kind, body = _get(base + "/state.json")
        state = json.loads(body)
        assert (code, kind, state["status"], state["stale"]) == (200, "application/json", "invalid", False)
        (problem,) = state["problems"]
        assert problem["position"] == f"{scene}:9:9" and len(problem["pieces"]) == 2
        code, kind, svg = _get(base + "/drawing.svg")
        assert code == 200 and kind == "image/svg+xml" and svg.decode() == state["svg"]
        assert svg.count(b'class="piece"') == 2
        ElementTree.fromstring(svg)
        code, kind, html = _get(base + "/")
        assert code == 200 and b"EventSource" in html and b"http" not in html.split(b"<body", 1)[1]
        assert _get(base + "/state.json", host="attacker.example:80")[0] == 403
        assert _get(base + "/../README.md")[0] == 404
    finally:
        published.close()
        httpd.shutdown()
        httpd.server_close()


def test_a_scene_error_keeps_the_last_good_drawing_greyed(tmp_path):
    from papercut_compiler.preview.server import Published
    from papercut_compiler.preview.snapshot import build_snapshot

    scene = tmp_path / "s.yaml"
    good = (TEST_SCENES / "falls_apart.yaml").read_text().replace("kind: difference", "kind: union")
    scene.write_text(good.replace("radius: 40", "radius: -40"))
    published = Published(str(scene))
    published.publish(build_snapshot(scene, str(scene)))  # nothing has built yet: an empty sheet
    first = json.loads(published.state)
    assert first["status"] == "error" and "nothing built yet" in ElementTree.fromstring(first["svg"]).find(
        "{http://www.w3.org/2000/svg}text"
    ).text
    scene.write_text(good)
    published.publish(build_snapshot(scene, str(scene)))
    drawn = json.loads(published.state)
    ElementTree.fromstring(drawn["svg"])
    assert drawn["status"] == "ok" and drawn["svg"].count('class="cut"') == drawn["figures"]["cuts"] == 1
    scene.write_text(good.replace("radius: 40", "radus: 40"))
    published.publish(build_snapshot(scene, str(scene)))
    state = json.loads(published.state)
    assert state["status"] == "error" and state["stale"] is True
    assert state["svg"] == drawn["svg"] and state["figures"] == drawn["figures"]
    listed = [(p["position"], p["severity"], p["message"]) for p in state["problems"]]
    assert listed == [
        (f"{scene}:7:9", "error", "circle needs 'radius'"),
        (f"{scene}:7:24", "error", "unknown key 'radus' in circle (did you mean 'radius'?)"),
    ]


def test_violations_are_circled_with_their_positions(tmp_path):
    from papercut_compiler.preview.drawing import draw
    from papercut_compiler.preview.payload import problems
    from papercut_compiler.preview.snapshot import build_snapshot

    scene = TEST_SCENES / "thin_neck.yaml"
    snap = build_snapshot(scene, str(scene))
    assert snap.status == "invalid" and snap.region is not None and len(snap.violations) == 2
    svg = draw(snap)
    assert svg.count('class="violation"') == 2 and 'class="paper"' in svg
    ElementTree.fromstring(svg)  # a standalone SVG file too: well-formed XML
    listed = {(p["position"], p["message"]): p["violation"] for p in problems(snap)}
    assert {str(v.position) for v in snap.violations} == {f"{scene}:9:9", f"{scene}:10:9"}
    for k, v in enumerate(snap.violations, 1):
        assert listed[(str(v.position), v.text())] == k
        assert f'data-index="{k}" data-severity="error" data-position="{v.position}"' in svg


def test_a_running_preview_rebuilds_when_the_scene_or_a_file_it_reads_changes(tmp_path):
    from papercut_compiler.preview.server import Preview
    from papercut_compiler.preview.snapshot import build_snapshot

    scene = tmp_path / "s.yaml"
    stroke = tmp_path / "m.svg"
    stroke.write_text('<svg xmlns="http://www.w3.org/2000/svg"><path d="M 0 0 L 10 0 L 5 8 Z"/></svg>')
    scene.write_text(
        "version: 1\nname: s\nsheet: {width: 100mm, height: 100mm, margin: 5mm}\nnodes:\n"
        "  disc: {kind: circle, radius: 40}\n"
        "  m: {kind: motifs, motif_file: m.svg, size: 6mm, count: 5, as: holes,\n"
        '      stroke: "M 20 50 L 80 50"}\n'
        "design: {kind: intersect, a: disc, b: m}\n"
    )
    # each build's snapshot, handed over once it is published (the test read a list the
    # build thread appends to after it publishes, and could find it a build short)
    built: queue.Queue = queue.Queue()
    preview = Preview(scene, str(scene), lambda: build_snapshot(scene, str(scene)), built.put, interval=0.05)
    try:
        preview.start()
        snap = built.get(timeout=120)
        assert preview.published.version == 1 and snap.status == "ok", snap.diagnostics
        assert stroke in snap.inputs
        holes = json.loads(preview.published.state)["figures"]["holes"]
        save(scene, scene.read_text().replace("count: 5", "count: 3"))
        snap = built.get(timeout=120)
        assert preview.published.version == 2 and json.loads(preview.published.state)["figures"]["holes"] == holes - 2
        save(stroke, "not svg")  # a file the scene reads: saved, rebuilt, an error at its field
        snap = built.get(timeout=120)
        assert preview.published.version == 3 and snap.status == "error" and snap.diagnostics
        assert json.loads(preview.published.state)["stale"] is True
        assert _get(preview.url + "state.json")[0] == 200
    finally:
        preview.stop()
    with pytest.raises(OSError):
        urllib.request.urlopen(preview.url, timeout=5)


def _chromium():
    if not Path(CHROMIUM).exists():
        pytest.skip(f"{CHROMIUM} is not installed (Debian package chromium); .ci/run installs it")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (pip install playwright; the test extra has it)")
    return sync_playwright


def _preview_command(*args: str) -> list[str]:
    """`python -m papercut_compiler preview ARGS`, with Ctrl-C handled as in a terminal. A
    shell or a CI runner that starts the tests in the background has them ignore SIGINT, and
    their children inherit that: the preview never stopped on the SIGINT these tests send
    (Python leaves an ignored SIGINT ignored), and the test failed after its wait."""
    start = (
        "import runpy, signal; signal.signal(signal.SIGINT, signal.default_int_handler); "
        "runpy.run_module('papercut_compiler', run_name='__main__', alter_sys=True)"
    )
    return [sys.executable, "-c", start, "preview", *args]


class _Preview:
    """`papercut preview` running in a subprocess; its URL, and its output and its errors read
    on threads (an unread pipe that fills stops the preview)."""

    def __init__(self, scene: Path, cache: Path):
        self.proc = subprocess.Popen(
            _preview_command(scene.name, "--cache", str(cache), "--interval", "0.1"),
            cwd=scene.parent,
            env={**os.environ, "PYTHONPATH": str(ROOT)},
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        self.url = self.proc.stdout.readline().split()[2]
        self.lines: list[str] = []
        self.errors: list[str] = []
        self.readers = [
            threading.Thread(target=self._read, args=(self.proc.stdout, self.lines), daemon=True),
            threading.Thread(target=self._read, args=(self.proc.stderr, self.errors), daemon=True),
        ]
        for reader in self.readers:
            reader.start()

    @staticmethod
    def _read(stream, lines: list[str]) -> None:
        for line in stream:
            lines.append(line)

    def stop(self) -> int:
        """Stop it (Ctrl-C) and wait for it; its exit status. `lines` and `errors` then
        hold all it printed: the readers are joined (they end at the end of the output), not
        assumed to have kept up."""
        if self.proc.poll() is None:
            self.proc.send_signal(signal.SIGINT)
        try:
            return self.proc.wait(timeout=60)
        finally:
            if self.proc.poll() is None:
                self.proc.kill()
            for reader in self.readers:
                reader.join(60)


def test_the_page_redraws_on_save_and_shows_the_pieces_in_a_real_browser(tmp_path):
    sync_playwright = _chromium()
    folder = tmp_path / "scenes"
    folder.mkdir()
    scene = folder / "operators.yaml"
    text = (SCENES / "operators.yaml").read_text()
    scene.write_text(text)
    from papercut_compiler.pipeline import compile_scene

    expected_cuts = compile_scene(scene, formats=("svg",)).files["operators.svg"].count(b"<path ")
    preview = _Preview(scene, tmp_path / "cache")
    try:
        assert re.fullmatch(r"http://127\.0\.0\.1:\d+/", preview.url), preview.url
        with sync_playwright() as p:
            browser = p.chromium.launch(executable_path=CHROMIUM, args=CHROMIUM_ARGS, timeout=BROWSER_WAIT)
            page = browser.new_page(viewport={"width": 1400, "height": 820})
            page.set_default_timeout(BROWSER_WAIT)  # Playwright's 30 s, for every wait below
            failed = []
            page.on("requestfailed", lambda r: failed.append(r.url))
            page.on("pageerror", lambda e: failed.append(str(e)))
            page.goto(preview.url)
            page.wait_for_function("() => document.body.dataset.status === 'ok'", timeout=BROWSER_WAIT)
            assert page.locator("#drawing path.cut").count() == expected_cuts
            assert page.locator("#drawing path.paper").get_attribute("fill") == "#f20c24"
            assert page.locator("#figures tr[data-key=holes] td").nth(1).inner_text() == str(expected_cuts - 1)
            before = page.eval_on_selector_all("#drawing path.cut", "ps => ps.map(p => p.getAttribute('d')).join()")
            page.evaluate("window.__marker = 'not reloaded'")

            # a change: the first cell's middle hole grows; the drawing changes in place
            version = int(page.evaluate("window.__preview.version"))
            save(scene, text.replace("center: [38, 138], radius: 7,", "center: [38, 138], radius: 10,"))
            page.wait_for_function(
                f"() => window.__preview.version > {version} && document.body.dataset.status === 'ok'",
                timeout=BROWSER_WAIT,
            )
            after = page.eval_on_selector_all("#drawing path.cut", "ps => ps.map(p => p.getAttribute('d')).join()")
            assert after != before and page.evaluate("window.__marker") == "not reloaded"

            # the cut order: numbers, one a cut, and the travel dashed
            page.check("#show-order")
            assert page.locator("#drawing text.order-number").first.is_visible()
            assert page.locator("#drawing text.order-number").count() == expected_cuts
            assert page.locator("#drawing path.travel").get_attribute("stroke-dasharray")

            # a change that makes it fall apart: a bar across the whole sheet cuts it in two
            broken = text.replace(
                "design: with_without",
                "design: {kind: difference, a: with_without, b: {kind: rectangle, center: [160, 90], size: [340, 5]}}",
            )
            save(scene, broken)
            page.wait_for_function("() => document.body.dataset.status === 'invalid'", timeout=BROWSER_WAIT)
            pieces = page.locator("#drawing path.piece")
            fills = [pieces.nth(k).get_attribute("fill") for k in range(pieces.count())]
            position = _design_position(Path("operators.yaml"), broken)
            problem = page.locator("#problems li.error", has_text=position)
            said = re.search(r"falls apart into (\d+) pieces", problem.inner_text())
            assert said and len(fills) == int(said[1]) >= 2 and len(set(fills)) == len(fills)
            problem.locator("button").click()
            assert page.locator("#selected").inner_text() == position
            assert page.evaluate("window.__marker") == "not reloaded"
            if SCREENSHOT:
                page.screenshot(path=SCREENSHOT)
            shot = page.screenshot()
            assert shot.startswith(b"\x89PNG")

            # a scene error: the pieces stay, greyed, under the error at its position
            save(scene, broken.replace("radius: 24}", "radus: 24}"))
            page.wait_for_function("() => document.body.dataset.status === 'error'", timeout=BROWSER_WAIT)
            assert "stale" in page.locator("#drawing").get_attribute("class")
            assert page.locator("#drawing path.piece").count() == len(fills)
            assert "did you mean 'radius'" in page.locator("#problems").inner_text()
            assert page.evaluate("window.__marker") == "not reloaded"

            # another design that cannot be cut: its violations circled, a click on one shows
            # the place of the node that made it
            save(scene, (TEST_SCENES / "thin_neck.yaml").read_text())
            page.wait_for_function(
                "() => document.body.dataset.status === 'invalid' && !document.querySelector('#drawing path.piece')",
                timeout=BROWSER_WAIT,
            )
            circles = page.locator("#drawing g.violation")
            assert circles.count() == 2 and "stale" not in page.locator("#drawing").get_attribute("class")
            where = {circles.nth(k).get_attribute("data-position") for k in range(2)}
            assert where == {"operators.yaml:9:9", "operators.yaml:10:9"}  # thin_neck's neck and tiny
            hole = page.locator('#drawing g.violation[data-position="operators.yaml:10:9"] circle').last
            hole.click()
            assert page.locator("#selected").inner_text() == "operators.yaml:10:9"
            assert page.evaluate("window.__marker") == "not reloaded"
            assert failed == []  # nothing the page asked for failed: no CDN, no missing file
            browser.close()
    finally:
        code = preview.stop()
    assert code == 0, "".join(preview.errors)
    assert any(f"invalid: falls apart into {len(fills)} pieces" in line for line in preview.lines)


def test_open_hands_the_url_to_the_web_browser(tmp_path):
    scene = tmp_path / "apart.yaml"
    shutil.copy(TEST_SCENES / "falls_apart.yaml", scene)
    opened = tmp_path / "opened.txt"
    browser = tmp_path / "browser.py"  # what $BROWSER names gets the page's URL, as a browser would
    browser.write_text(f"import sys\nopen({str(opened)!r}, 'w').write(sys.argv[1])\n")
    proc = subprocess.Popen(
        _preview_command(str(scene), "--no-cache", "--open"),
        env={**os.environ, "PYTHONPATH": str(ROOT), "BROWSER": f"{sys.executable} {browser} %s"},
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
    )
    try:
        url = proc.stdout.readline().split()[2]
        line = proc.stdout.readline()  # the first build's summary
        assert line.startswith(f"{scene}: invalid: falls apart into 2 pieces")
        assert opened.read_text() == url
    finally:
        proc.send_signal(signal.SIGINT)
        assert proc.wait(timeout=20) == 0


def test_preview_refuses_a_missing_scene(tmp_path):
    result = run_cli("preview", str(tmp_path / "nothere.yaml"))
    assert result.returncode == 2 and "no such scene file" in result.stderr

