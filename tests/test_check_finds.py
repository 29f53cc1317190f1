"""`papercut check` finds every scene error the build's evaluation would raise, at its place.

Every place evaluation raises a scene error (`ctx.fail(`, `raise StepError(`, `raise
TilingProblem(` in the package) is listed in SITES, either with a case below, for which the
error evaluation gives (the pre-checks bypassed) is also among check's errors, with the same
message on the same line (at the same column, or further right: inside a path string check
points at the bad token), or with the reason check cannot find it without geometry. A new raise
site without an entry fails the test. Then: the hostile scenes of issue #10, each refused by
check with a positioned error, and check importing no numpy, shapely or OpenCV.
"""

from __future__ import annotations

import re
import shutil
import subprocess
import sys
import textwrap
from pathlib import Path

import pytest
from conftest import ROOT, SCENES, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.context import Limits
from papercut_compiler.errors import SceneError
from papercut_compiler.pipeline import check_scene, evaluate_scene, load_scene
from papercut_compiler.resolve import resolve

PKG = ROOT / "papercut_compiler"
_SITE = re.compile(
    r"(?:ctx\.fail|raise StepError|raise TilingProblem)\("
    r"\s*(f?\"[^\"]*\"|f?'[^']*'|[^,()]+(?:\([^()]*\))?)",
    re.S,
)

GEOMETRY = "needs geometry: "
UNREACHABLE = "not reachable past the pre-check or the schema: "

SITES: dict[str, str] = {
    "bridge/node.py | bridge: {islands} islands to join, over": GEOMETRY + "the operand's pieces",
    "image/connect.py | no paper is left after thresholding: eve": GEOMETRY + "the pixels' values",
    "image/coords.py | the rectangle [{x0:g}, {y0:g}, {x1:g}, {": "rect_leaves",
    "image/coords.py | the rectangle is empty: write [x0, y0, x": "rect_empty",
    "image/coords.py | the polygon leaves the {shape[1]} x {sha": "polygon_leaves",
    "image/coords.py | the polygon covers no pixel": GEOMETRY + "the polygon is rasterised",
    "image/foreground.py | GrabCut needs some background and some f": GEOMETRY + "GrabCut's mask",
    "image/foreground.py | intelligent scissors need at least 3 anc": UNREACHABLE
    + "anchors has min_length 3",
    "image/pipeline.py | str(exc)": UNREACHABLE + "re-raises a step's error at its field",
    "image/pipeline.py | the foreground is empty": GEOMETRY + "the foreground's pixels",
    "image/pipeline.py | {of} has {count} {what}, over the limit": GEOMETRY + "the thresholded and cleaned pixels",
    "image/pipeline.py | {what}'s outline is {edges} pixel edges,": GEOMETRY + "the thresholded and cleaned pixels",
    "image/pipeline.py | the point [{pt[0]:g}, {pt[1]:g}] px is o": "point_outside",
    "image/pipeline.py | message": "kernel_too_large",
    "image/source.py | '{path.name}' has {w} x {h} = {w * h} pi": "too_many_pixels",
    "image/source.py | cannot read '{path.name}' as an image: {": "not_an_image",
    "image/threshold.py | the interval [{lo:g}, {hi:g}] is empty:": UNREACHABLE
    + "the schema refuses the interval",
    "image/threshold.py | the first layer has nothing to merge wit": "first_layer_merge",
    "image/node.py | str(exc)": UNREACHABLE + "re-raises a step's error at its field",
    "image/node.py | the image did not become one piece of pa": GEOMETRY + "the connected paper",
    "motifs/node.py | invalid SVG path data in the stroke: {e}": UNREACHABLE
    + "svgelements after the strict reader",
    "motifs/node.py | the stroke path draws nothing": "stroke_draws_nothing",
    "motifs/node.py | motif_path: {e}": "motif_path_no_height",
    "motifs/node.py | cannot read a motif from '{node.motif_fi": "motif_file_not_svg",
    "motifs/node.py | msg": "too_many_motifs",
    "motifs/node.py | no motif was placed: the stroke is empty": GEOMETRY + "the placed motifs",
    "motifs/node.py | no motif is left: each is narrower every": GEOMETRY
    + "the placed motifs, bent",
    "leaves/shapes.py | the points do not make a simple polygon:": GEOMETRY + "self-intersection",
    "leaves/shapes.py | NO_AREA": "points_no_area",
    "leaves/shapes.py | problem": "frame_no_opening",
    "leaves/svgpath.py | msg": "path_garbage",
    "leaves/svgpath.py | invalid SVG path data at character {offs": UNREACHABLE
    + "svgelements after the strict reader",
    "leaves/svgpath.py | the path data draws no closed area": "path_not_closed",
    "leaves/svgpath.py | the path data encloses no area": "path_flat",
    "text/node.py | unknown_font(node, ctx.base_dir)": "unknown_font",
    "text/node.py | msg": "missing_glyph",
    "text/node.py | str(e)": UNREACHABLE + "the glyphs are looked up in the cmap first",
    "text/node.py | cannot read the font '{node.font}': {e}": "not_a_font",
    "text/node.py | the text has no visible glyphs": "no_visible_glyphs",
    "text/node.py | STENCIL_NEEDS_HOLES": "stencil_paper",
    "tiling/node.py | str(exc)": "tiling_params",
    "voronoi/node.py | fewer than two sites fit in the clip: ma": GEOMETRY + "Poisson-disk sites",
    "operators.py | a group is all holes or all paper; combi": GEOMETRY + "the operands' values",
    "lattice.py | no {noun} fits inside the clip: make the": GEOMETRY
    + "the clipped cells",
    "tiling/isohedral.py | {type_name(number)} is not one of the 81": UNREACHABLE
    + "the schema refuses the type",
    "tiling/isohedral.py | problem": "tiling_edges",
    "tiling/isohedral.py | edge shape {i} of {type_name(tiling.tili": "tiling_straight_edge",
    "tiling/isohedral.py | with these parameters and edges the {typ": GEOMETRY
    + "the tile's outline",
    "tiling/isohedral.py | the tiling would need {count} tiles; mak": "tiling_cells",
    "symmetry/node.py | nothing of `of` lies in the folded wedge": GEOMETRY + "the folded operand",
    "symmetry/node.py | band {i} is narrower than its rims: wide": "annuli_band",
    "transforms.py | a scale factor of 0 flattens the design": "scale_zero",
}

PHOTO = "{kind: image, src: photo.png, at: [0, 0], width: 100mm"
CASES: dict[str, tuple[str, dict]] = {
    # name: (the design node, written inline; options: files to write, limits, same message)
    "rect_leaves": (
        PHOTO + ", layers: [{kind: threshold, interval: [0, 50], rect: [0, 0, 200%, 50%]}]}",
        {},
    ),
    "rect_empty": (
        PHOTO + ", layers: [{kind: threshold, interval: [0, 50], rect: [50%, 50%, 10%, 60%]}]}",
        {},
    ),
    "polygon_leaves": (
        PHOTO + ", layers: [{kind: threshold, interval: [0, 50], "
        "polygon: [[0, 0], [5000, 0], [0, 10]]}]}",
        {},
    ),
    "point_outside": (
        PHOTO + ", foreground: {kind: grabcut, paper: [[[10, 10], [9000, 10]]], "
        "background: [[[1, 1], [2, 2]]]}}",
        {},
    ),
    "kernel_too_large": (PHOTO + ", close: 100000px}", {}),
    "too_many_pixels": (PHOTO + "}", {"limits": Limits(max_pixels=1000)}),
    "not_an_image": ("{kind: image, src: words.png, at: [0, 0], width: 100mm}", {}),
    "first_layer_merge": (
        PHOTO + ", layers: [{kind: threshold, interval: [0, 50], merge: xor}]}",
        {},
    ),
    "stroke_draws_nothing": ('{kind: motifs, stroke: "M 0 0 M 1 1"}', {}),
    "motif_path_no_height": (
        '{kind: motifs, stroke: "M 0 0 L 50 0", motif_path: "M 0 0 L 10 0 L 5 0 z"}',
        {},
    ),
    "motif_file_not_svg": (
        '{kind: motifs, stroke: "M 0 0 L 50 0", motif_file: words.svg}',
        {},
    ),
    "too_many_motifs": ('{kind: motifs, stroke: "M 0 0 L 1000 0", spacing: 0.001}', {}),
    "points_no_area": ("{kind: points, points: [[0, 0], [1, 1], [2, 2]]}", {}),
    "frame_no_opening": ("{kind: frame, border: 60}", {}),
    "path_garbage": ('{kind: path, d: "M 50 50 L 60 50 L 60 60 Z X 3"}', {}),
    "path_not_closed": ("{kind: path, d: M 0 0 L 10 10 Z}", {}),
    "path_flat": ('{kind: path, d: "M 0 0 L 10 0 L 20 0 Z"}', {}),
    "unknown_font": ("{kind: text, text: HI, font: Arial}", {}),
    "missing_glyph": ('{kind: text, text: "a福"}', {}),
    "not_a_font": ("{kind: text, text: HI, font: words.ttf}", {}),
    "no_visible_glyphs": ('{kind: text, text: "   "}', {}),
    "stencil_paper": ("{kind: text, text: HI, stencil: true}", {}),
    "tiling_params": ("{kind: tiling, type: IH41, params: [0.2, 0.3, 0.4, 0.5, 0.6]}", {}),
    "tiling_edges": ("{kind: tiling, type: IH41, edges: [[], [], []]}", {}),
    "tiling_straight_edge": ("{kind: tiling, type: IH14, edges: [[], [[0.5, 0.2]]]}", {}),
    "tiling_cells": ("{kind: tiling, type: IH41, cell: 0.01mm}", {"limit": True}),
    "annuli_band": (
        "{kind: annuli, radii: [0, 10, 11], fills: [{kind: circle, radius: 3}, "
        "{kind: circle, radius: 3}], orders: [3, 4], rim: 2}",
        {},
    ),
    "scale_zero": ("{kind: scale, of: {kind: circle, radius: 5}, factor: [1, 0]}", {}),
}


def _sites() -> set[str]:
    out = set()
    for f in sorted(PKG.rglob("*.py")):
        for m in _SITE.finditer(f.read_text(encoding="utf-8")):
            arg = re.sub(r"^f?[\"']", "", m.group(1).strip())[:40].rstrip("\"' ")
            out.add(f"{f.relative_to(PKG).as_posix()} | {arg}")
    return out


def test_every_raise_site_has_a_case_or_a_reason():
    found = _sites()
    assert found - set(SITES) == set(), "raise sites without a case: add them to SITES"
    assert set(SITES) - found == set(), "SITES lists raise sites that are gone"
    cases = {v for v in SITES.values() if not v.startswith((GEOMETRY, UNREACHABLE))}
    assert cases <= set(CASES)


def _scene(tmp_path: Path, design: str) -> Path:
    shutil.copy(SCENES / "images" / "coffee.png", tmp_path / "photo.png")
    (tmp_path / "words.png").write_text("not an image")
    (tmp_path / "words.svg").write_text("not <svg")
    (tmp_path / "words.ttf").write_text("not a font")
    scene = tmp_path / "scene.yaml"
    scene.write_text(
        textwrap.dedent(
            f"""\
            version: 1
            name: case
            sheet: {{width: 100mm, height: 100mm}}
            design: {design}
            """
        )
    )
    return scene


@pytest.mark.parametrize("name", sorted(CASES))
def test_check_reports_what_evaluation_raises(name, tmp_path):
    design, options = CASES[name]
    limits = options.get("limits", Limits())
    scene = _scene(tmp_path, design)
    loaded = load_scene(scene, limits)
    graph = resolve(loaded.scene, loaded.positions)
    with pytest.raises(SceneError) as evaluated:
        evaluate_scene(loaded, graph, (), limits)  # the pre-checks bypassed
    with pytest.raises(SceneError) as checked:
        check_scene(scene, limits)
    want = evaluated.value.diagnostics[0]
    got = checked.value.diagnostics
    if options.get("limit"):  # an estimate before the work, where evaluation counted after it
        assert "over the limit" in want.message
        assert any(
            "over the limit" in d.message and d.position.line == want.position.line for d in got
        ), got
        return
    assert any(
        d.message == want.message
        and d.position.line == want.position.line
        and d.position.col >= want.position.col
        for d in got
    ), (want, got)


# ---- issue #10: hostile scenes, refused by check (and so by build) before any work ----------

HOSTILE = {
    "huge radius": ("{kind: circle, radius: 1e15}", "radius: 1e+15 mm is beyond the limit"),
    "radius 1e13": ("{kind: circle, radius: 1e13}", "over the limit of 5000000"),
    "too many letters": ('{kind: text, text: "' + "x" * 200_000 + '"}', "200000 letters"),
    "path of a million commands": (
        '{kind: path, d: "M 0 0 ' + "L 1 1 " * 1_000_000 + 'Z"}',
        "segments, over the limit",
    ),
    "path of a million implicit lines": (
        '{kind: path, d: "M 0 0 L ' + "1 1 " * 1_000_000 + 'Z"}',
        "segments, over the limit",
    ),
    "tiny cells": ("{kind: tiling, type: IH41, cell: 0.001}", "over the limit"),
    "voronoi of a million sites": ("{kind: voronoi, spacing: 0.05}", "over the limit"),
    "a stroke scaled past the sheet": (  # was a ValueError out of the stroke's points
        '{kind: motifs, stroke: "M 0 0 L 1 0", scale: 1e300, count: 3}',
        "the stroke reaches 1e+300 mm, beyond the limit of 10000 mm",
    ),
    "a path scaled past the sheet": (
        '{kind: path, d: "M 0 0 L 1 0 L 0 1 Z", scale: 1e300}',
        "the path reaches 1e+300 mm, beyond the limit of 10000 mm",
    ),
}


@pytest.mark.parametrize("name", sorted(HOSTILE))
def test_hostile_nodes_are_refused_by_check(name, tmp_path):
    design, message = HOSTILE[name]
    scene = _scene(tmp_path, design)
    with pytest.raises(SceneError) as exc:
        check_scene(scene)
    assert any(message in d.message for d in exc.value.diagnostics), exc.value.diagnostics
    assert all(d.position.line == 4 for d in exc.value.diagnostics)


def _with(tmp_path: Path, scene: str, old: str, new: str) -> Path:
    """An example scene with one change, and its images beside it."""
    text = (SCENES / scene).read_text()
    assert old in text
    shutil.copytree(SCENES / "images", tmp_path / "images")
    out = tmp_path / scene
    out.write_text(text.replace(old, new, 1))
    return out


@pytest.mark.parametrize(
    "scene, old, new, message",
    [
        ("fig15_couple.yaml", "nodes:", "tolerance: 1e-9\nnodes:", "outside 0.001..10 mm"),
        ("flower_negative.yaml", "nodes:", "tolerance: 1e-20\nnodes:", "outside 0.001..10 mm"),
        ("portrait.yaml", "min_bridge: 0.5mm", "min_bridge: 10000000", "beyond the limit"),
    ],
)
def test_hostile_settings_of_example_scenes_are_refused(tmp_path, scene, old, new, message):
    with pytest.raises(SceneError) as exc:
        check_scene(_with(tmp_path, scene, old, new))
    assert all(d.position.path.endswith(scene) for d in exc.value.diagnostics)
    assert any(message in d.message for d in exc.value.diagnostics), exc.value.diagnostics


def test_a_huge_sheet_is_refused(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(
        "version: 1\nname: s\nsheet: {width: 1.7e308, height: 100}\n"
        "design: {kind: frame, border: 5}\n"
    )
    with pytest.raises(SceneError) as exc:
        check_scene(scene)
    (d,) = exc.value.diagnostics
    assert (d.position.line, d.position.col) == (3, 16)
    assert "beyond the limit of 10000 mm" in d.message


def test_the_bad_token_of_a_path_is_pointed_at_in_the_yaml_string(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(
        "version: 1\nname: s\nsheet: {width: 100, height: 100}\nnodes:\n"
        "  a: {kind: path, d: 'M 10 10 L 50 10 L 50 x Z'}\n"
        "  b: {kind: motifs, stroke: M 10 10 Q}\n"
        "design: {kind: union, a: a, b: b}\n"
    )
    with pytest.raises(SceneError) as exc:
        check_scene(scene)
    lines = scene.read_text().splitlines()
    spots = {(d.position.line, d.position.col): d.message for d in exc.value.diagnostics}
    for (line, col), message in spots.items():
        assert lines[line - 1][col - 1] in "xQ", message
    assert len(spots) == 2
    assert all(m.endswith(("'x' is not a number", "got none")) for m in spots.values())


def test_a_node_that_fails_its_schema_still_gets_its_checks(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(
        "version: 1\nname: s\nsheet: {width: 100, height: 100}\nnodes:\n"
        "  a: {kind: image, src: gone.png, at: [0, 0], widht: 10}\n"
        "  t: {kind: text, text: HI, font: Arial}\n"
        "  b: {kind: circle, radus: 3}\n"
        "  u: {kind: text, text: HI, font: Arial, sise: 10}\n"
        "  i: {kind: image, src: gone-too.png, at: [0, 0], width: 10, blurr: 2}\n"
        "design: {kind: union, a: a, b: t}\n"
    )
    with pytest.raises(SceneError) as exc:
        check_scene(scene)
    messages = [d.message for d in exc.value.diagnostics]
    assert "file 'gone.png' does not exist" in messages
    assert "file 'gone-too.png' does not exist" in messages  # its misspelt key set aside
    fonts = [d.position.line for d in exc.value.diagnostics if "unknown font 'Arial'" in d.message]
    assert fonts == [6, 8]
    assert any(m.startswith("unknown key 'radus'") for m in messages)


def test_check_imports_no_numpy_shapely_or_opencv(tmp_path):
    """Every pre-check at once (an image header and a font included): none of them loads
    the geometry libraries, nor the PDF writer."""
    scene = _scene(tmp_path, "{kind: union, a: a, b: b}")
    nodes = "\n".join(f"  {name}: {CASES[name][0]}" for name in sorted(CASES))
    scene.write_text(scene.read_text() + "nodes:\n" + nodes + "\n  a: {kind: circle, radius: 3}\n")
    code = (
        "import sys\n"
        "from papercut_compiler.pipeline import check_scene\n"
        "from papercut_compiler.errors import SceneError\n"
        f"try:\n    check_scene({str(scene)!r})\nexcept SceneError as e:\n"
        "    assert len(e.diagnostics) > 20, e\n"
        "heavy = ('numpy', 'shapely', 'cv2', 'skimage', 'scipy', 'reportlab')\n"
        "print(sorted(m for m in heavy if m in sys.modules))\n"
    )
    out = subprocess.run(
        [sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True
    )
    assert out.stdout.strip() == "[]", out.stdout + out.stderr


# ---- the strict path reader agrees with svgelements on valid data --------------------------

_NUM = st.integers(-500, 500).map(lambda v: v / 4)
_ARITY = {"M": 2, "L": 2, "H": 1, "V": 1, "C": 6, "S": 4, "Q": 4, "T": 2}


@st.composite
def _path_data(draw) -> str:
    parts = [f"M {draw(_NUM)} {draw(_NUM)}"]
    previous = "M"
    for _ in range(draw(st.integers(1, 12))):
        letter = draw(st.sampled_from([*_ARITY, "A", "Z"]))
        # svgelements reflects a quadratic's control for S and a cubic's for T; SVG says the
        # current point (as the strict reader does): those pairs are left out
        if (letter, previous) in {("S", "Q"), ("S", "T"), ("T", "C"), ("T", "S")}:
            letter = "L"
        previous = letter
        cmd = draw(st.sampled_from([letter, letter.lower()]))
        if letter == "Z":
            parts.append(cmd)
            continue
        if letter == "A":
            rx, ry = draw(st.integers(1, 40)), draw(st.integers(1, 40))
            flags = f"{draw(st.integers(0, 1))} {draw(st.integers(0, 1))}"
            args = f"{rx} {ry} {draw(st.integers(0, 90))} {flags} {draw(_NUM)} {draw(_NUM)}"
        else:
            args = " ".join(str(draw(_NUM)) for _ in range(_ARITY[letter]))
        sep = draw(st.sampled_from([" ", ",", "  "]))
        parts.append(cmd + " " + args.replace(" ", sep))
    return " ".join(parts)


@settings(derandomize=True, max_examples=300, deadline=None)
@given(_path_data())
def test_the_strict_reader_reads_the_points_svgelements_reads(d):
    from svgelements import Close, Move, Path

    from papercut_compiler.pathdata import parse_path_data

    ours = [p for sp in parse_path_data(d).subpaths for seg in sp.segments for p in seg[1][1:]]
    theirs = []
    for s in Path(d):
        if isinstance(s, (Move, Close)):
            continue
        controls = [getattr(s, k) for k in ("control", "control1", "control2") if hasattr(s, k)]
        theirs.extend((float(q[0]), float(q[1])) for q in (*controls, s.end))
    flat = [float(c) for p in ours for c in p]  # pytest 9.2's approx takes no nested sequences
    assert len(ours) == len(theirs) and flat == pytest.approx([c for p in theirs for c in p], abs=1e-9), d


def test_the_issues_examples_are_all_reported_by_check_and_build_at_once(tmp_path):
    """Issue #11's four nodes that `check` passed and `build` reported one per run."""
    scene = tmp_path / "four.yaml"
    scene.write_text(
        "version: 1\nname: four\nsheet: {width: 100mm, height: 100mm}\nnodes:\n"
        "  t1: {kind: text, text: HI, font: Arial}\n"
        "  t2: {kind: tiling, type: IH41, params: [0.2, 0.3, 0.4, 0.5, 0.6]}\n"
        '  m1: {kind: motifs, motif: crescent, size: 10mm, spacing: 5mm, stroke: "M 10 10 Q"}\n'
        '  p1: {kind: path, d: "M 0 0 L 10 10 Z"}\n'
        "  annuli: {kind: annuli, radii: [0, 40], fills: [t1], orders: [10000000]}\n"
        "design: {kind: union, a: t1, b: p1}\n"
    )
    out = tmp_path / "out"
    for args in (["check"], ["build", "-o", str(out)]):
        result = run_cli(*args, str(scene))
        assert result.returncode == 2, result.stderr
        errors = [line for line in result.stderr.splitlines() if ": error: " in line]
        assert [e.split(":")[1] for e in errors] == ["5", "6", "7", "8", "9"], errors
        assert "Traceback" not in result.stderr
    assert not out.exists() or not any(out.iterdir())


def test_an_svg_motif_file_of_a_million_commands_is_refused_by_check(tmp_path):
    scene = _scene(tmp_path, '{kind: motifs, stroke: "M 0 0 L 50 0", motif_file: big.svg}')
    d = "M 0 0 " + "L 1 1 " * 1_000_000 + "Z"
    (tmp_path / "big.svg").write_text(
        f'<svg xmlns="http://www.w3.org/2000/svg"><path d="{d}"/></svg>'
    )
    with pytest.raises(SceneError) as exc:
        check_scene(scene)
    (e,) = exc.value.diagnostics
    assert e.message == (
        "cannot read a motif from 'big.svg': it has more than 50000 path segments, over the limit"
    )
    assert e.position.line == 4


def test_lengths_beyond_ten_metres_are_found_wherever_they_are(tmp_path):
    scene = tmp_path / "s.yaml"
    scene.write_text(
        "version: 1\nname: s\nsheet: {width: 100, height: 100, margin: 2e4}\n"
        "material: {min_hole: 3e4}\nnodes:\n"
        "  p: {kind: points, points: [[0, 0], [1e5, 0], [0, 1]]}\n"
        "  t: {kind: text, text: a, at: [0, -2e4]}\n"
        "  a: {kind: annuli, radii: [0, 3e4], fills: [p], orders: [3]}\n"
        "  m: {kind: motifs, points: [[0, 0], [1, 1]], offset: -5e4}\n"
        "design: p\n"
    )
    with pytest.raises(SceneError) as exc:
        check_scene(scene)
    lines = scene.read_text().splitlines()
    found = {
        lines[d.position.line - 1][d.position.col - 1 :].split(",")[0].split("]")[0]
        for d in exc.value.diagnostics
        if "beyond the limit of 10000 mm" in d.message
    }
    assert found == {"2e4}", "3e4}", "1e5", "-2e4", "3e4", "-5e4}"}
