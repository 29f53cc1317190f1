"""A static gallery of built designs: an index of thumbnails and one page per design.

Each page shows the design (its SVG cut file drawn as paper, inline), the scene source with
its syntax highlighted, the report's figures, links to the PDF and cutter files, and the
paper's figure it reproduces where its opening comment names one. A layered scene (a shadow
box) shows its light box, when the build made one, and every layer's and spacer's sheet in
its card's colour; its thumbnail is the light box (or, without one, the front layer). Plain HTML and one CSS file,
no script: it works offline and from `file://`. Everything comes from the outputs and the
scene files, in a fixed order, so the same catalogue gives the same bytes.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass
from html import escape
from pathlib import Path

from .highlight import highlight_yaml

PAPER = "#c8102e"
"""The paper's colour, as in the PDF preview."""

SPACER = "#c9bfae"
"""A spacer frame's card, as the layered previews draw it (layers/build.SPACER_COLOR)."""

CUTTER_FILES = (".pdf", ".plt", ".gpgl", ".svg", ".dxf", ".png", ".json")
_D = re.compile(r'<path id="cut\d+"[^>]* d="([^"]*)"')
_VIEWBOX = re.compile(r'viewBox="([^"]*)"')
_FIGURE = re.compile(r"\bFigures? \d+[a-z]?\b")


@dataclass(frozen=True)
class Design:
    """One built design: where its scene and outputs are, and its report."""

    slug: str  # the page's path below the site folder, without .html (mirrors subfolders)
    scene: Path
    out: Path  # the folder its outputs are in
    stem: str
    report: dict

    @property
    def title(self) -> str:
        return self.report.get("name", self.stem)

    @property
    def sheets(self) -> list[tuple[str, str, Path]]:
        """(label, colour, SVG file) of each sheet drawn: the design's own, or a layered
        scene's layers front to back and then its spacers (those whose SVG was written)."""
        out = [] if "layers" in self.report else [(self.title, PAPER, self.out / f"{self.stem}.svg")]
        for layer in self.report.get("layers", []):
            k = layer["layer"]
            label = f"layer {k}" + (f" ({layer['name']})" if layer.get("name") else "")
            out.append((label, layer.get("color", PAPER), self.out / f"{self.stem}.layer{k}.svg"))
        for spacer in self.report.get("spacers", []):
            k = spacer["spacer"]
            label = f"spacer {k}: cut {spacer.get('count', 1)} from {spacer['thickness_mm']:g} mm card"
            if spacer.get("between_layers"):  # as the combined PDF's page says it
                label += " (between layers " + ", ".join(f"{a}-{b}" for a, b in spacer["between_layers"]) + ")"
            out.append((label, SPACER, self.out / f"{self.stem}.spacer{k}.svg"))
        return [s for s in out if s[2].is_file()]

    @property
    def lightbox(self) -> Path | None:
        """A layered scene's light box preview, when the build wrote it."""
        path = self.out / f"{self.stem}.lightbox.png"
        return path if "layers" in self.report and path.is_file() else None


def designs_for(results, out: Path) -> list[Design]:
    """The built (or up-to-date) scenes of a build that have a report and something to show
    (an SVG; for a layered scene, a layer's SVG or the light box), in order."""
    found = []
    for r in results:
        if r.status not in ("built", "up to date"):
            continue
        stem = Path(r.scene).stem
        folder = out / r.sub
        report = folder / f"{stem}.json"
        if not report.is_file():
            continue
        design = Design((Path(r.sub) / stem).as_posix(), Path(r.scene), folder, stem, json.loads(report.read_text()))
        if design.sheets or design.lightbox:
            found.append(design)
    return sorted(found, key=lambda d: d.slug)


def paper_svg(svg_text: str, css_class: str = "design", color: str = PAPER) -> str:
    """The cut file's paths as one filled shape (even-odd: holes in paper, islands in holes)."""
    box = _VIEWBOX.search(svg_text)
    d = " ".join(_D.findall(svg_text))
    view = box.group(1) if box else "0 0 100 100"
    return (
        f'<svg class="{css_class}" xmlns="http://www.w3.org/2000/svg" viewBox="{escape(view)}" '
        f'role="img"><rect class="sheet" x="0" y="0" width="100%" height="100%"/>'
        f'<path fill="{escape(color)}" fill-rule="evenodd" d="{escape(d)}"/></svg>'
    )


def _view(design: Design, page_dir: Path) -> str:
    """The page's picture: the design as paper; for a layered scene, its light box and then
    each sheet in its colour, labelled, as they are cut and stacked."""
    if "layers" not in design.report:
        return paper_svg(design.sheets[0][2].read_text(encoding="utf-8"))
    out = []
    if design.lightbox is not None:
        src = escape(_rel(design.lightbox, page_dir))
        out.append(
            f'<img class="design" src="{src}" alt="the stack in its light box, lit from behind '
            'and from the front">'
        )
    cards = "".join(
        f"<figure>{paper_svg(path.read_text(encoding='utf-8'), 'layer', color)}"
        f"<figcaption>{escape(label)}</figcaption></figure>"
        for label, color, path in design.sheets
    )
    out.append(f'<div class="sheets">{cards}</div>')
    return "".join(out)


def _thumb(design: Design, site: Path) -> str:
    if design.lightbox is not None:
        return f'<img class="thumb" src="{escape(_rel(design.lightbox, site))}" alt="">'
    _, color, path = design.sheets[0]
    return paper_svg(path.read_text(encoding="utf-8"), "thumb", color)


def figure_of(scene_text: str) -> str:
    """The opening comment's sentence that names a figure of the paper, or ''."""
    for line in scene_text.splitlines():
        stripped = line.strip()
        if not stripped.startswith("#"):
            if stripped:
                break
            continue
        text = stripped.lstrip("#").strip()
        if _FIGURE.search(text) and "yaml-language-server" not in text:
            return text
    return ""


def _rel(target: Path, page_dir: Path) -> str:
    return Path(os.path.relpath(target, page_dir)).as_posix()


def _page(design: Design, site: Path) -> str:
    page_dir = (site / design.slug).parent
    scene_text = design.scene.read_text(encoding="utf-8")
    r = design.report
    plan = r.get("plan", {})
    made = r.get("manufacturability", {})
    figures = [
        ("pieces", r.get("pieces")),
        ("holes", r.get("holes")),
        ("paper area", f"{r.get('paper_area_mm2', 0):,.1f} mm²"),
        ("outline length", f"{r.get('outline_length_mm', 0) / 1000:.2f} m"),
        ("travel", f"{r.get('travel_mm', 0) / 1000:.2f} m"),
        ("estimated cutting time", plan.get("estimated_time", "n/a")),
        ("sheet", "{:g} × {:g} mm".format(*r.get("sheet_mm", (0, 0)))),
        ("manufacturability", _made(made)),
    ]
    if "layers" in r:  # the report's own figures are the front layer's
        front = [(f"{k} (front layer)", v) for k, v in figures[:6]]
        spacers = sum(s.get("count", 1) for s in r.get("spacers", []))
        stack = [("layers", len(r["layers"])), ("spacers", spacers)]
        figures = stack + front + figures[6:]
    rows = "".join(f"<tr><th>{escape(k)}</th><td>{escape(str(v))}</td></tr>" for k, v in figures)
    files = [
        f'<li><a href="{escape(_rel(design.out / name, page_dir))}">{escape(name)}</a></li>'
        for name in sorted(r.get("outputs", {}), key=_file_order)
        if (design.out / name).is_file()
    ]
    report_name = f"{design.stem}.json"
    files.append(f'<li><a href="{escape(_rel(design.out / report_name, page_dir))}">{report_name}</a></li>')
    figure = figure_of(scene_text)
    svg = _view(design, page_dir)
    home = _rel(site / "index.html", page_dir)
    style = _rel(site / "style.css", page_dir)
    return _html(
        design.title,
        style,
        f'<p class="crumbs"><a href="{escape(home)}">Gallery</a> / {escape(design.slug)}</p>'
        f"<h1>{escape(design.title)}</h1>"
        + (f'<p class="figure">{escape(figure)}</p>' if figure else "")
        + f'<div class="view">{svg}</div>'
        f'<div class="facts"><table>{rows}</table><h2>Files</h2><ul class="files">{"".join(files)}</ul></div>'
        f"<h2>Scene <code>{escape(design.scene.name)}</code></h2>"
        f'<pre class="yaml"><code>{highlight_yaml(scene_text)}</code></pre>',
    )


def _made(made: dict) -> str:
    errors, warnings = made.get("errors", 0), made.get("warnings", 0)
    repairs = len(made.get("repairs", []))
    text = "passes every rule" if not (errors or warnings) else f"{errors} errors, {warnings} warnings"
    return text + (f"; {repairs} repairs" if repairs else "")


def _file_order(name: str) -> tuple[int, str]:
    suffix = Path(name).suffix
    return (CUTTER_FILES.index(suffix) if suffix in CUTTER_FILES else len(CUTTER_FILES), name)


def _index(designs: list[Design], site: Path) -> str:
    cards = []
    for d in designs:
        svg = _thumb(d, site)
        figure = figure_of(d.scene.read_text(encoding="utf-8"))
        label = _FIGURE.search(figure).group(0) if figure else ""
        cards.append(
            f'<a class="card" href="{escape(d.slug)}.html">{svg}'
            f'<span class="name">{escape(d.title)}</span>'
            f'<span class="meta">{escape(label)}</span></a>'
        )
    return _html(
        "Gallery",
        "style.css",
        f"<h1>Gallery</h1><p>{len(designs)} designs, every sheet one piece of paper.</p>"
        f'<div class="grid">{"".join(cards)}</div>',
    )


def _html(title: str, style: str, body: str) -> str:
    return (
        '<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8">'
        f'<meta name="viewport" content="width=device-width, initial-scale=1">'
        f"<title>{escape(title)}</title>"
        f'<link rel="icon" href="data:,"><link rel="stylesheet" href="{escape(style)}">'
        f"</head><body>{body}</body></html>\n"
    )


def make_site(designs: list[Design], site: Path) -> dict[Path, bytes]:
    """The site's files (path -> bytes): index.html, style.css and a page per design."""
    from importlib.resources import files as package_files

    css = package_files("papercut_compiler").joinpath("data/site.css").read_bytes()
    files = {site / "index.html": _index(designs, site).encode(), site / "style.css": css}
    for d in designs:
        files[site / f"{d.slug}.html"] = _page(d, site).encode()
    return files


def write_site(designs: list[Design], site: Path) -> int:
    """Write the site atomically, folder by folder; returns the number of design pages."""
    from .pipeline import write_outputs

    by_folder: dict[Path, dict[str, bytes]] = {}
    for path, data in make_site(designs, site).items():
        by_folder.setdefault(path.parent, {})[path.name] = data
    for folder, files in sorted(by_folder.items()):
        write_outputs(folder, files)
    return len(designs)
