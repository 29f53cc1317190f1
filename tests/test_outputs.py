"""Outputs opened by the tools people use: qpdf and poppler for the PDF, hp2xx for the HPGL,
librsvg for the SVG; and the same bytes from two processes in different time zones."""

from __future__ import annotations

import re
import subprocess

import numpy as np
import pytest
from conftest import SCENES, need_tool, run_cli

SCENE = SCENES / "composition.yaml"


@pytest.fixture(scope="module")
def built(tmp_path_factory):
    out = tmp_path_factory.mktemp("out")
    result = run_cli("build", str(SCENE), "-o", str(out))
    assert result.returncode == 0, result.stderr
    return out


def _png(path):
    from skimage.io import imread

    return imread(path)


def test_pdf_passes_qpdf_check(built):
    qpdf = need_tool("qpdf")
    result = subprocess.run([qpdf, "--check", str(built / "composition.pdf")], capture_output=True, text=True)
    assert result.returncode == 0, result.stdout + result.stderr
    assert "No syntax or stream encoding errors" in result.stdout


def test_pdf_page_is_the_sheet(built):
    pdfinfo = need_tool("pdfinfo")
    info = subprocess.run([pdfinfo, str(built / "composition.pdf")], capture_output=True, text=True, check=True).stdout
    w, h = map(float, re.search(r"Page size:\s+([\d.]+) x ([\d.]+) pts", info).groups())
    assert abs(w - 180 * 72 / 25.4) < 0.01 and abs(h - 180 * 72 / 25.4) < 0.01
    assert re.search(r"Pages:\s+1\n", info)


def test_pdf_has_the_cutcontour_spot_colour(built):
    data = (built / "composition.pdf").read_bytes()
    assert b"/CutContour" in data and b"/Separation" in data


def test_pdf_rendered_by_poppler_is_one_piece_of_paper(built, tmp_path):
    from skimage.measure import label

    pdftoppm = need_tool("pdftoppm")
    subprocess.run([pdftoppm, "-r", "100", "-png", "-singlefile", str(built / "composition.pdf"), str(tmp_path / "r")], check=True)
    img = _png(tmp_path / "r.png").astype(int)
    # paper is the red fill, and the magenta CutContour hairline drawn along its edges
    red = (img[..., 0] > 150) & (img[..., 1] < 120)
    assert red.mean() > 0.2
    _, pieces = label(red, connectivity=1, return_num=True)
    assert pieces == 1
    holes_img = label(~red, connectivity=1)
    # the white sheet around the design plus the design's holes (small holes may merge at 100 dpi)
    assert holes_img.max() >= 10


def test_hpgl_is_read_by_hp2xx(built, tmp_path):
    hp2xx = need_tool("hp2xx")
    plt = built / "composition.plt"
    text = plt.read_text()
    assert text.startswith("IN;SP1;") and "PU0,0;SP0;" in text
    coords = [int(v) for v in re.findall(r"-?\d+", re.sub(r"^IN;SP1;", "", text)) if v]
    assert min(coords) >= 0
    result = subprocess.run(
        [hp2xx, "-q", "-m", "png", "-d", "50", "-f", str(tmp_path / "h.png"), str(plt)],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0 and "rror" not in result.stderr, result.stderr
    assert (tmp_path / "h.png").stat().st_size > 500


def test_svg_is_rendered_by_librsvg(built, tmp_path):
    rsvg = need_tool("rsvg-convert")
    svg = (built / "composition.svg").read_text()
    assert 'width="180mm"' in svg and 'fill="none"' in svg
    assert svg.count("<path ") == 22  # 21 holes and the outline
    subprocess.run([rsvg, "-d", "96", "-p", "96", "-o", str(tmp_path / "s.png"), str(built / "composition.svg")], check=True)
    img = _png(tmp_path / "s.png")
    assert img.shape[0] == img.shape[1] and abs(img.shape[0] - 180 / 25.4 * 96) < 2
    alpha = img[..., 3] if img.shape[-1] == 4 else np.full(img.shape[:2], 255)
    assert (alpha > 0).mean() > 0.005  # strokes are drawn


def test_same_bytes_in_two_time_zones(tmp_path):
    outs = []
    for tz, seed in (("UTC", "1"), ("Asia/Kolkata", "12345")):
        out = tmp_path / tz.replace("/", "_")
        env = {"TZ": tz, "PYTHONHASHSEED": seed, "LC_ALL": "C"}
        result = run_cli("build", str(SCENES / "operators.yaml"), str(SCENE), "-o", str(out), env=env)
        assert result.returncode == 0, result.stderr
        outs.append({p.name: p.read_bytes() for p in sorted(out.iterdir())})
    assert outs[0].keys() == outs[1].keys() and len(outs[0]) == 9  # 2 x (pdf, plt, svg, json), manifest
    for name in outs[0]:
        assert outs[0][name] == outs[1][name], name
