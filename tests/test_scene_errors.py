"""Golden tests of error messages: every broken scene in tests/scenes/errors/ against its
.expected file (positions included), from `papercut build` and from `papercut check`, which
finds the same errors without evaluating (a case whose first line starts `# evaluation error`
is found only by evaluating: `check --design`). PAPERCUT_UPDATE_GOLDEN=1 rewrites the
expectations (from build)."""

from __future__ import annotations

import os

import pytest
from conftest import ROOT, TEST_SCENES, run_cli

ERROR_SCENES = sorted((TEST_SCENES / "errors").glob("*.yaml"))


@pytest.mark.parametrize("scene", ERROR_SCENES, ids=[p.stem for p in ERROR_SCENES])
def test_error_messages_match_golden(scene, tmp_path):
    rel = scene.relative_to(ROOT).as_posix()
    result = run_cli("build", rel, "-o", str(tmp_path / "out"))
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert not (tmp_path / "out").exists() or not any((tmp_path / "out").iterdir())
    expected = scene.with_suffix(".expected")
    if os.environ.get("PAPERCUT_UPDATE_GOLDEN"):
        expected.write_text(result.stderr)
    assert result.stderr == expected.read_text()


def _evaluation_only(scene) -> bool:
    return scene.read_text().startswith("# evaluation error")


@pytest.mark.parametrize("scene", ERROR_SCENES, ids=[p.stem for p in ERROR_SCENES])
def test_check_reports_what_build_reports(scene):
    rel = scene.relative_to(ROOT).as_posix()
    if _evaluation_only(scene):
        plain = run_cli("check", rel)
        assert plain.returncode == 0 and plain.stderr == "", plain.stderr
        result = run_cli("check", "--design", rel)
    else:
        result = run_cli("check", rel)
    assert result.returncode == 2, result.stderr
    assert "Traceback" not in result.stderr
    assert result.stderr == scene.with_suffix(".expected").read_text()


def test_every_error_line_has_a_position():
    for expected in (TEST_SCENES / "errors").glob("*.expected"):
        for line in expected.read_text().splitlines():
            if ": error: " in line:
                path, lineno, col, _ = line.split(":", 3)
                assert path.endswith(".yaml") and int(lineno) >= 1 and int(col) >= 1, line


def test_check_reports_the_same_errors_without_writing(tmp_path):
    result = run_cli("check", "tests/scenes/errors/many_errors.yaml")
    assert result.returncode == 2
    assert result.stderr.count(": error: ") == 8
