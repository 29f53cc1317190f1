"""Command-line options a user mistypes: a clear message and exit 2, never a traceback."""

from __future__ import annotations

import textwrap

import pytest
from conftest import run_cli

SCENE = textwrap.dedent("""\
    version: 1
    name: opts
    sheet: {width: 60mm, height: 60mm, margin: 5mm}
    nodes:
      disc: {kind: circle, radius: 20}
      star: {kind: star, radius: 8, points: 5, as: holes}
    design: {kind: intersect, a: disc, b: star}
    """)


@pytest.fixture
def scene(tmp_path):
    path = tmp_path / "opts.yaml"
    path.write_text(SCENE)
    return path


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
        (tmp_path / "s" / f"s{i}.yaml").write_text(SCENE.replace("name: opts", f"name: s{i}"))
    args = ("build", str(tmp_path / "s"), "-o", str(tmp_path / "o"), "--no-cache", "-j", "1")
    assert run_cli(*args).returncode == 0
    warm = run_cli(*args)
    assert [line.split("]")[0] for line in warm.stdout.splitlines()] == ["[1/3", "[2/3", "[3/3"]


def test_a_tab_in_the_indentation_says_so(tmp_path):
    path = tmp_path / "tab.yaml"
    path.write_text(SCENE.replace("  disc:", "\tdisc:"))
    result = run_cli("check", str(path))
    assert result.returncode == 2 and f"{path}:5:1: error:" in result.stderr
    assert "it is a tab: YAML indents with spaces only" in result.stderr


def test_send_input_mistakes_exit_2_not_as_a_bug(tmp_path):
    result = run_cli("send", str(tmp_path / "missing.plt"), "--port", "loop://")
    assert result.returncode == 2 and "papercut send: error:" in result.stderr
    _no_traceback(result)
