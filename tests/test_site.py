"""The gallery site (`build --site`): every page loads in a real browser, every link resolves,
the same designs give the same bytes, and the index shows every thumbnail."""

from __future__ import annotations

import re
import shutil
from html.parser import HTMLParser
from pathlib import Path
from urllib.parse import unquote, urlparse

import pytest
from conftest import SCENES, run_cli

from papercut_compiler.highlight import highlight_yaml
from papercut_compiler.site import figure_of

PICKED = ["operators.yaml", "xor.yaml", "figure10/over.yaml", "figure10/union.yaml"]


def _build(root: Path) -> Path:
    """The picked scenes copied below `root`/scenes (keeping the subfolder), built with a site."""
    for rel in PICKED:
        (root / "scenes" / rel).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(SCENES / rel, root / "scenes" / rel)
    result = run_cli("build", "scenes", "-o", "out", "--site", "out/site", "--no-cache", cwd=root)
    assert result.returncode == 0, result.stderr
    assert "site: 4 designs -> out/site/index.html" in result.stdout
    return root / "out" / "site"


@pytest.fixture(scope="module")
def site(tmp_path_factory):
    return _build(tmp_path_factory.mktemp("one"))


class _Links(HTMLParser):
    def __init__(self) -> None:
        super().__init__()
        self.links: list[str] = []

    def handle_starttag(self, tag, attrs):
        for name, value in attrs:
            if name in ("href", "src") and value and not value.startswith("data:"):
                self.links.append(value)


def _pages(site: Path) -> list[Path]:
    return sorted(site.rglob("*.html"))


def test_a_page_per_design_and_an_index(site):
    names = sorted(p.relative_to(site).as_posix() for p in _pages(site))
    assert names == ["figure10/over.html", "figure10/union.html", "index.html", "operators.html", "xor.html"]


def test_every_link_resolves_to_a_file(site):
    broken = []
    for page in _pages(site):
        parser = _Links()
        parser.feed(page.read_text())
        assert parser.links, page
        for link in parser.links:
            url = urlparse(link)
            assert not url.scheme and not url.netloc, f"{page.name} links outside: {link}"
            if not (page.parent / unquote(url.path)).is_file():
                broken.append((page.name, link))
    assert broken == []


def test_pages_show_the_report_the_source_and_the_files(site):
    page = (site / "operators.html").read_text()
    assert "Figure 10" in page and "pieces" in page and "outline length" in page
    assert 'href="../operators.pdf"' in page and 'href="../operators.plt"' in page
    assert '<span class="k">design</span>' in page  # the scene, highlighted
    assert 'fill-rule="evenodd"' in page  # the design drawn as paper


def test_the_same_designs_give_the_same_bytes_from_another_folder(site, tmp_path):
    again = _build(tmp_path)
    ours = {p.relative_to(site): p.read_bytes() for p in site.rglob("*") if p.is_file()}
    theirs = {p.relative_to(again): p.read_bytes() for p in again.rglob("*") if p.is_file()}
    assert ours == theirs
    assert all(str(tmp_path).encode() not in data for data in theirs.values())


def test_highlighting_keeps_every_character():
    import html

    text = (SCENES / "fig12_teapot.yaml").read_text()
    marked = highlight_yaml(text)
    plain = html.unescape(__import__("re").sub(r"<[^>]+>", "", marked))
    assert plain == text


def test_the_figure_comes_from_the_opening_comment():
    assert figure_of("# Figure 3: a portrait\nversion: 1\n") == "Figure 3: a portrait"
    assert figure_of("# a card\nversion: 1\n# Figure 9 below\n") == ""


def _browser():
    chromium = shutil.which("chromium")
    if chromium is None:
        pytest.skip("chromium is not installed (Debian package chromium); .ci/run installs it")
    try:
        from playwright.sync_api import sync_playwright
    except ImportError:
        pytest.skip("playwright is not installed (the test extra installs it)")
    return chromium, sync_playwright


def test_every_page_loads_in_chromium_without_errors_and_the_index_shows_every_thumbnail(site, tmp_path):
    chromium, sync_playwright = _browser()
    args = ["--no-sandbox", "--disable-gpu", "--disable-background-networking"]
    args += ["--disable-component-update", "--no-first-run", "--disable-sync"]
    with sync_playwright() as p:
        browser = p.chromium.launch(executable_path=chromium, args=args)
        page = browser.new_page(viewport={"width": 1200, "height": 900})
        problems: list[str] = []
        page.on("console", lambda m: m.type in ("error", "warning") and problems.append(m.text))
        page.on("pageerror", lambda e: problems.append(str(e)))
        page.on("requestfailed", lambda r: problems.append(f"failed: {r.url}"))
        for html_page in _pages(site):
            page.goto(html_page.as_uri())
            page.wait_for_load_state("load")
            assert page.title(), html_page
        assert problems == []
        page.goto((site / "index.html").as_uri())
        boxes = page.eval_on_selector_all(
            "a.card svg.thumb path",
            "ps => ps.map(p => { const b = p.getBBox(); return [b.width, b.height]; })",
        )
        assert len(boxes) == 4 and all(w > 10 and h > 10 for w, h in boxes), boxes
        page.screenshot(path=str(tmp_path / "index.png"), full_page=True)
        browser.close()
    assert (tmp_path / "index.png").stat().st_size > 10_000


def test_a_layered_scene_has_a_page_with_its_light_box_and_every_sheet(tmp_path):
    from helpers import stack_scene

    (tmp_path / "scenes").mkdir()
    stack_scene(tmp_path / "scenes", outputs="[pdf, svg, lightbox]")
    result = run_cli("build", "scenes", "-o", "out", "--site", "out/site", "--no-cache", cwd=tmp_path)
    assert result.returncode == 0, result.stderr
    assert "site: 1 design -> out/site/index.html" in result.stdout
    site = tmp_path / "out" / "site"
    page = (site / "stack.html").read_text()
    assert '<img class="design" src="../stack.lightbox.png"' in page
    labels = re.findall(r"<figcaption>([^<]*)</figcaption>", page)
    assert labels == ["layer 1 (front)", "layer 2 (hills)", "layer 3 (moon)", "layer 4 (back)",
                      "spacer 1: cut 2 from 3 mm card (between layers 1-2, 2-3)",
                      "spacer 2: cut 1 from 5 mm card (between layers 3-4)"]
    assert page.count('<path fill="#1b1b1b"') == 1  # the front layer in its card's colour
    assert "<th>layers</th><td>4</td>" in page and "<th>spacers</th><td>3</td>" in page
    assert 'href="../stack.pdf"' in page and 'href="../stack.layer2.svg"' in page
    index = (site / "index.html").read_text()
    assert '<img class="thumb" src="../stack.lightbox.png"' in index
    for html_page in (site / "stack.html", site / "index.html"):  # every link resolves
        parser = _Links()
        parser.feed(html_page.read_text())
        assert all((html_page.parent / unquote(urlparse(u).path)).is_file() for u in parser.links)


def test_a_design_built_without_its_svg_is_left_out_of_the_site(tmp_path):
    """Regression: the site read NAME.svg of every design with a report, and a build with
    `--format pdf` ended in a traceback (FileNotFoundError) after its scenes were built."""
    (tmp_path / "scenes").mkdir()
    shutil.copy(SCENES / "xor.yaml", tmp_path / "scenes" / "xor.yaml")
    result = run_cli(
        "build", "scenes", "-o", "out", "--format", "pdf", "--site", "out/site", "--no-cache", cwd=tmp_path
    )
    assert result.returncode == 0, result.stderr
    assert "Traceback" not in result.stderr
    assert "site: 0 designs -> out/site/index.html" in result.stdout
    assert not (tmp_path / "out" / "site" / "xor.html").exists()
