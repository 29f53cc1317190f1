"""The CLI as a user meets it: exit codes, atomic outputs, untrusted scenes."""

from __future__ import annotations

import json
import subprocess
import sys
import textwrap

import pytest
from conftest import ROOT, need_tool, run_cli

GOOD = textwrap.dedent("""\
    version: 1
    name: good
    sheet: {width: 100mm, height: 80mm, margin: 5mm}
    nodes:
      disc: {kind: circle, radius: 30}
      star: {kind: star, radius: 15, points: 5, as: holes}
    design: {kind: intersect, a: disc, b: star}
    """)


def _scene(tmp_path, text, name="scene.yaml"):
    p = tmp_path / name
    p.write_text(text)
    return p


def test_build_writes_all_outputs_and_report(tmp_path):
    scene = _scene(tmp_path, GOOD)
    result = run_cli("build", str(scene), "-o", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    names = sorted(p.name for p in (tmp_path / "out").iterdir())
    assert names == ["manifest.json", "scene.json", "scene.pdf", "scene.plt", "scene.svg"]
    report = json.loads((tmp_path / "out" / "scene.json").read_text())
    assert report["valid"] is True and report["pieces"] == 1 and report["holes"] == 1
    assert set(report["outputs"]) == {"scene.pdf", "scene.plt", "scene.svg"}
    assert "scene.yaml" in report["inputs"]
    assert str(tmp_path) not in (tmp_path / "out" / "scene.json").read_text()


def test_invalid_design_exits_1_and_writes_nothing(tmp_path):
    out = tmp_path / "out"
    result = run_cli("build", "tests/scenes/falls_apart.yaml", "-o", str(out))
    assert result.returncode == 1
    assert "falls apart into 2 pieces" in result.stderr
    assert "tests/scenes/falls_apart.yaml:9:9: error: difference:" in result.stderr
    assert not out.exists() or list(out.iterdir()) == []


def test_failed_rebuild_removes_the_last_good_outputs(tmp_path):
    # a cut file left by the last good build is not the scene as it is now: it is removed,
    # the manifest says the scene failed, and --check says it is out of date
    scene = _scene(tmp_path, GOOD)
    out = tmp_path / "out"
    assert run_cli("build", str(scene), "-o", str(out)).returncode == 0
    scene.write_text(GOOD.replace("radius: 30", "radius: 30, radus: 2"))
    assert run_cli("build", str(scene), "-o", str(out)).returncode == 2
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json"]
    entry = json.loads((out / "manifest.json").read_text())["scenes"]["../scene.yaml"]
    assert entry["failed"] == 2 and entry["outputs"] == {}
    check = run_cli("build", "--check", str(scene), "-o", str(out))
    assert check.returncode == 1 and "its last build failed with exit 2" in check.stdout


def test_a_closed_pipe_still_lets_a_failed_rebuild_remove_its_outputs(tmp_path):
    # `papercut build ... | head`: printing to a reader that has gone must not stop the build
    # before its manifest is written (it left the last good cut files and exited 1)
    scene = _scene(tmp_path, GOOD)
    out = tmp_path / "out"
    assert run_cli("build", str(scene), "-o", str(out)).returncode == 0
    scene.write_text(GOOD.replace("radius: 30", "radius: 30, radus: 2"))
    cmd = [sys.executable, "-m", "papercut_compiler", "build", str(scene), "-o", str(out)]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE)
    proc.stdout.close()  # before the child can write: its first write meets a closed pipe
    proc.stderr.close()
    assert proc.wait(timeout=600) == 2
    assert sorted(p.name for p in out.iterdir()) == ["manifest.json"]
    entry = json.loads((out / "manifest.json").read_text())["scenes"]["../scene.yaml"]
    assert entry["failed"] == 2


def test_check_is_fast_path_and_writes_nothing(tmp_path):
    scene = _scene(tmp_path, GOOD)
    result = run_cli("check", str(scene))
    assert result.returncode == 0 and "ok" in result.stdout
    assert sorted(p.name for p in tmp_path.iterdir()) == ["scene.yaml"]


def test_check_design_finds_invalid_designs():
    assert run_cli("check", "tests/scenes/falls_apart.yaml").returncode == 0
    assert run_cli("check", "--design", "tests/scenes/falls_apart.yaml").returncode == 1


def test_build_folder_builds_every_scene(tmp_path):
    (tmp_path / "s").mkdir()
    _scene(tmp_path / "s", GOOD, "one.yaml")
    _scene(tmp_path / "s", GOOD.replace("name: good", "name: two"), "two.yaml")
    result = run_cli("build", str(tmp_path / "s"), "-o", str(tmp_path / "out"))
    assert result.returncode == 0, result.stderr
    assert {p.stem for p in (tmp_path / "out").iterdir()} == {"one", "two", "manifest"}


def test_missing_scene_file_is_a_scene_error(tmp_path):
    result = run_cli("build", str(tmp_path / "nope.yaml"), "-o", str(tmp_path / "out"))
    assert result.returncode == 2
    assert "nope.yaml:1:1: error: cannot read the scene" in result.stderr


def test_design_off_the_sheet_is_invalid(tmp_path):
    text = GOOD.replace("radius: 30", "radius: 30, center: [90, 40]")
    scene = _scene(tmp_path, text.replace("design: {kind: intersect, a: disc, b: star}", "design: disc"))
    result = run_cli("build", str(scene), "-o", str(tmp_path / "out"))
    assert result.returncode == 1
    assert "beyond the sheet's margin" in result.stderr


def test_python_module_and_schema_command(tmp_path):
    out = tmp_path / "schema.json"
    result = run_cli("schema", "-o", str(out))
    assert result.returncode == 0
    assert json.loads(out.read_text())["$schema"].endswith("2020-12/schema")


def test_yaml_tags_never_run_code(tmp_path):
    marker = tmp_path / "owned"
    scene = _scene(tmp_path, GOOD.replace("name: good", f'name: !!python/object/apply:os.system ["touch {marker}"]'))
    result = run_cli("check", str(scene))
    assert result.returncode == 2 and not marker.exists()


def test_vertex_limit_is_a_scene_error(tmp_path):
    scene = _scene(tmp_path, GOOD.replace("radius: 30}", "radius: 30}\n  fine: {kind: polygon, radius: 30, sides: 1000}"))
    from papercut_compiler.context import Limits
    from papercut_compiler.errors import SceneError
    from papercut_compiler.pipeline import compile_scene

    text = scene.read_text().replace("design: {kind: intersect, a: disc, b: star}", "design: fine")
    scene.write_text(text)
    try:
        compile_scene(scene, limits=Limits(max_vertices=500))
    except SceneError as exc:
        assert "over the limit of 500" in str(exc)
    else:
        raise AssertionError("no limit error")


def test_files_outside_the_scene_folder_are_refused(tmp_path):
    from papercut_compiler.context import EvalContext, Sheet
    from papercut_compiler.errors import SceneError
    from papercut_compiler.source import PositionMap

    inside = tmp_path / "scene"
    inside.mkdir()
    (tmp_path / "secret.png").write_bytes(b"x")
    (inside / "ok.png").write_bytes(b"y")
    ctx = EvalContext(Sheet(100, 100, 5), 0.02, inside, PositionMap("s.yaml"))
    assert ctx.path("ok.png").name == "ok.png"
    assert "ok.png" in ctx.inputs
    for bad in ("../secret.png", str(tmp_path / "secret.png")):
        try:
            ctx.path(bad)
        except SceneError as exc:
            assert "outside the scene's folder" in str(exc)
        else:
            raise AssertionError(bad)
    allowed = EvalContext(Sheet(100, 100, 5), 0.02, inside, PositionMap("s.yaml"), allowed_dirs=(tmp_path,))
    assert allowed.path("../secret.png").name == "secret.png"


def test_readme_examples_exist():
    readme = (ROOT / "README.md").read_text()
    assert "papercut build scenes/" in readme


def test_violations_name_their_nodes_and_the_markup_shows_them(tmp_path):
    markup = tmp_path / "marked.pdf"
    result = run_cli("check", "--design", "--markup", str(markup), "tests/scenes/thin_neck.yaml")
    assert result.returncode == 1
    assert "thin_neck.yaml:9:9: error: bridge 0.30 mm wide holds two parts together (min_bridge 0.5 mm)" in result.stderr
    assert "thin_neck.yaml:10:9: error: hole 0.39 mm wide is too small to cut" in result.stderr
    assert markup.read_bytes().startswith(b"%PDF")
    build = run_cli("build", "tests/scenes/thin_neck.yaml", "-o", str(tmp_path / "out"), "--no-cache")
    assert build.returncode == 1 and not (tmp_path / "out").exists()


def test_the_markup_of_a_design_that_falls_apart_shows_its_pieces(tmp_path):
    markup = tmp_path / "apart.pdf"
    result = run_cli("check", "--design", "--markup", str(markup), "tests/scenes/falls_apart.yaml")
    assert result.returncode == 1
    assert "falls_apart.yaml:9:9: error: difference: the result falls apart into 2 pieces" in result.stderr
    words = subprocess.run([need_tool("pdftotext"), str(markup), "-"], capture_output=True, text=True, check=True).stdout
    assert "falls_apart.yaml:9:9: error: difference: the result falls apart into 2 pieces" in words
    assert "1. 2.27e+03 mm² at x 10.1..89.9 mm, y 10.0..47.0 mm" in words  # the list of pieces


def test_repairs_are_printed_as_notes(tmp_path):
    scene = tmp_path / "thin.yaml"
    text = (ROOT / "tests/scenes/thin_neck.yaml").read_text()
    scene.write_text(text.replace("nodes:\n", "material: {repair: true}\nnodes:\n", 1))
    neck = f"{scene}:10:9: note: repaired: widened a 0.30 mm bridge to 0.60 mm at (50.01, 30.00) mm"
    hole = f"{scene}:11:9: note: repaired: filled a 0.39 mm hole at (30.00, 30.00) mm"
    build = run_cli("build", str(scene), "-o", str(tmp_path / "out"), "--cache", str(tmp_path / "c"))
    assert build.returncode == 0, build.stderr
    assert neck in build.stderr and hole in build.stderr and "note: made by node nodes.neck" in build.stderr
    again = run_cli("build", str(scene), "-o", str(tmp_path / "out"), "--cache", str(tmp_path / "c"), "--force")
    assert neck in again.stderr and hole in again.stderr  # from the cache, still said
    check = run_cli("check", "--design", str(scene))
    assert check.returncode == 0 and neck in check.stderr and hole in check.stderr
    assert "Traceback" not in build.stderr + again.stderr + check.stderr


def test_check_reports_files_the_build_would_refuse(tmp_path):
    (tmp_path / "scene").mkdir()
    (tmp_path / "secret.png").write_bytes(b"x")
    scene = _scene(
        tmp_path / "scene",
        GOOD.replace(
            "design:",
            "  pic: {kind: image, src: nothere.png, at: [10, 10], width: 20}\n"
            "  far: {kind: image, src: ../secret.png, at: [10, 10], width: 20}\n"
            "design:",
        ),
    )
    for command in (["check"], ["build", "-o", str(tmp_path / "out")]):
        result = run_cli(*command, str(scene))
        assert result.returncode == 2, result.stderr
        assert f"{scene}:7:27: error: file 'nothere.png' does not exist" in result.stderr
        assert f"{scene}:8:27: error: '../secret.png' is outside the scene's folder" in result.stderr
        assert "Traceback" not in result.stderr and "2 errors" in result.stderr


# ---- command-line options a user mistypes: a clear message and exit 2, never a traceback


@pytest.fixture
def scene(tmp_path):
    return _scene(tmp_path, GOOD, "opts.yaml")


def _no_traceback(result):
    assert "Traceback" not in result.stderr and "internal error" not in result.stderr


def test_a_file_suffix_names_its_format(scene, tmp_path):
    result = run_cli("build", str(scene), "-o", str(tmp_path / "o"), "--no-cache", "--format", "plt")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in (tmp_path / "o").iterdir()) == ["manifest.json", "opts.json", "opts.plt"]


@pytest.mark.parametrize(
    ("value", "says"),
    [("hpgll", "did you mean 'hpgl'?"), ("json", "the .json report is always written")],
)
def test_an_unknown_format_is_refused_before_anything_is_built(scene, tmp_path, value, says):
    result = run_cli("build", str(scene), "-o", str(tmp_path / "o"), "--format", value)
    assert result.returncode == 2 and says in result.stderr and "one of: pdf, hpgl" in result.stderr
    _no_traceback(result)
    assert not (tmp_path / "o").exists()


@pytest.mark.parametrize("value", ["12Q", "1X", "-5"])
def test_a_bad_cache_size_is_a_usage_error(scene, value):
    result = run_cli("build", str(scene), "--cache-size", value)
    assert result.returncode == 2 and "is not a size" in result.stderr
    _no_traceback(result)


def test_an_output_folder_that_is_a_file_is_refused(scene, tmp_path):
    target = tmp_path / "afile"
    target.write_text("keep me")
    result = run_cli("build", str(scene), "-o", str(target))
    assert result.returncode == 2 and "this is a file" in result.stderr
    _no_traceback(result)
    assert target.read_text() == "keep me"


def test_warm_builds_are_numbered_in_order(tmp_path):
    for i in range(3):
        (tmp_path / "s" / f"s{i}.yaml").parent.mkdir(exist_ok=True)
        (tmp_path / "s" / f"s{i}.yaml").write_text(GOOD.replace("name: good", f"name: s{i}"))
    args = ("build", str(tmp_path / "s"), "-o", str(tmp_path / "o"), "--no-cache", "-j", "1")
    assert run_cli(*args).returncode == 0
    warm = run_cli(*args)
    lines = warm.stdout.splitlines()
    assert [line.split("]")[0] for line in lines[:-1]] == ["[1/3", "[2/3", "[3/3"]
    assert lines[-1] == "papercut: 3 up to date"


def test_a_tab_in_the_indentation_says_so(tmp_path):
    path = tmp_path / "tab.yaml"
    path.write_text(GOOD.replace("  disc:", "\tdisc:"))
    result = run_cli("check", str(path))
    assert result.returncode == 2 and f"{path}:5:1: error:" in result.stderr
    assert "it is a tab: YAML indents with spaces only" in result.stderr


def test_send_input_mistakes_exit_2_not_as_a_bug(tmp_path):
    result = run_cli("send", str(tmp_path / "missing.plt"), "--port", "loop://")
    assert result.returncode == 2 and "papercut send: error:" in result.stderr
    _no_traceback(result)


def test_build_help_names_every_format_that_format_takes():
    from papercut_compiler.layers.model import STACK_OUTPUTS
    from papercut_compiler.registry import EMITTERS

    text = " ".join(run_cli("build", "--help").stdout.split())
    listed = text.split("--format FORMAT", 2)[2].split("--allow-dir")[0]
    missing = [name for name in (*EMITTERS, *STACK_OUTPUTS) if name not in listed]
    assert not missing, listed
