"""What the command line prints, as a person reads it: version, help, quiet, one closing line."""

from __future__ import annotations

import argparse
import json

import pytest
from conftest import SCENES, TEST_SCENES, run_cli

import papercut_compiler
from papercut_compiler.cli import parser


def _repaired_neck(tmp_path):
    """tests/scenes/thin_neck.yaml with repair on: it builds, with a note for each repair."""
    text = (TEST_SCENES / "thin_neck.yaml").read_text()
    scene = tmp_path / "neck.yaml"
    scene.write_text(text.replace("\nnodes:", "\nmaterial: {repair: true}\nnodes:"))
    return scene


def test_version_is_the_package_version():
    result = run_cli("--version")
    assert result.returncode == 0
    assert result.stdout.strip() == f"papercut {papercut_compiler.__version__}"


def test_every_option_of_every_command_has_help():
    missing = []
    for action in parser()._actions:
        if isinstance(action, argparse._SubParsersAction):
            for name, sub in action.choices.items():
                missing += [
                    f"{name} {a.option_strings or a.dest}" for a in sub._actions if not a.help
                ]
    assert missing == []


def test_build_ends_with_one_summary_line(tmp_path):
    scene = _repaired_neck(tmp_path)
    result = run_cli("build", str(scene), "-o", str(tmp_path / "out"), "--no-cache")
    assert result.returncode == 0, result.stderr
    assert result.stdout.splitlines()[-1] == "papercut: 1 built; 0 errors, 0 warnings, 2 notes"
    again = run_cli("build", str(scene), "-o", str(tmp_path / "out"), "--no-cache")
    assert again.stdout.splitlines()[-1] == "papercut: 1 up to date"  # not rechecked: no count
    touched = tmp_path / "second.yaml"
    touched.write_text(scene.read_text())
    both = run_cli("build", str(scene), str(touched), "-o", str(tmp_path / "out"), "--no-cache")
    assert both.stdout.splitlines()[-1] == (
        "papercut: 1 built, 1 up to date; 0 errors, 0 warnings, 2 notes (the 1 up to date not rechecked)"
    )


def test_quiet_prints_only_errors(tmp_path):
    scene = _repaired_neck(tmp_path)
    quiet = run_cli("build", str(scene), "-o", str(tmp_path / "out"), "--no-cache", "-q")
    assert quiet.returncode == 0
    assert quiet.stdout == "" and quiet.stderr == ""
    failing = run_cli("build", str(TEST_SCENES / "thin_neck.yaml"), "-o", str(tmp_path / "o2"), "-q", "--no-cache")
    assert failing.returncode == 1
    assert failing.stderr.count(": error: ") == 2 and ": note: repaired" not in failing.stderr
    assert failing.stdout.splitlines()[-1] == "papercut: 1 failed; 2 errors, 0 warnings, 0 notes"


def test_check_quiet_prints_nothing_for_a_good_scene(tmp_path):
    scene = _repaired_neck(tmp_path)
    result = run_cli("check", "--design", "-q", str(scene))
    assert result.returncode == 0 and result.stdout == "" and result.stderr == ""


@pytest.mark.slow
def test_a_repair_found_twice_is_said_once(tmp_path):
    """flower_positive's repair fills one slit that two findings name (it printed the note
    twice and listed it twice in the report): one note, one entry."""
    result = run_cli("build", str(SCENES / "flower_positive.yaml"), "-o", str(tmp_path), "--no-cache")
    assert result.returncode == 0, result.stderr
    repairs = json.loads((tmp_path / "flower_positive.json").read_text())["manufacturability"]["repairs"]
    assert len(repairs) == len(set(repairs)) == result.stderr.count("note: repaired") >= 1


def test_node_keys_follow_the_running_code_not_the_installed_metadata():
    """An editable install keeps the version it was installed at in its metadata; keys (and
    the manifest) must change when the code's version does, or a cache serves old outputs."""
    from papercut_compiler.keys import versions

    assert versions()["papercut_compiler"] == papercut_compiler.__version__


def test_node_keys_take_each_node_from_one_dump_of_the_scene():
    """A node's fields are read from the scene's dump (a node model dumped alone builds its
    serializer first: a second of every build); they are the node's own dump, to the letter."""
    from papercut_compiler.keys import _at
    from papercut_compiler.pipeline import check_scene
    from papercut_compiler.registry import KINDS

    for name in ("rosette.yaml", "fig12_teapot.yaml", "portrait.yaml"):
        loaded, graph = check_scene(SCENES / name)
        dumped = loaded.scene.model_dump(mode="json", by_alias=True)
        for loc in graph.order:
            node = graph.nodes[loc]
            operands = KINDS[node.kind].operands
            own = node.model_dump(mode="json", by_alias=True, exclude=set(operands))
            assert {k: v for k, v in _at(dumped, loc).items() if k not in operands} == own, loc


def test_a_reader_that_goes_away_is_no_traceback():
    """`papercut schema | head -c 0`: the pipe has no reader; the command stops
    quietly with the shell's code for it, 141, and no traceback."""
    import subprocess
    import sys

    proc = subprocess.Popen(
        [sys.executable, "-m", "papercut_compiler", "schema"],
        stdout=subprocess.PIPE, stderr=subprocess.PIPE,
    )
    proc.stdout.close()  # the reader goes away before the schema is written
    err = proc.stderr.read().decode()
    assert proc.wait(timeout=60) == 141
    assert "Traceback" not in err and "BrokenPipeError" not in err


def test_the_missing_kernel_warning_is_counted_once(tmp_path, monkeypatch, capsys):
    """Without the compiled connectivity kernel, the first image connected in a process says
    so once (on stderr, outside any scene's diagnostics); the summary counts that warning."""
    import numpy as np
    from PIL import Image

    from papercut_compiler.cli import main
    from papercut_compiler.image import connect, connect_fast

    dots = np.full((40, 40), 255, np.uint8)
    for y in (8, 28):
        for x in (8, 28):
            dots[y - 4 : y + 4, x - 4 : x + 4] = 0  # four dark squares: paper in four pieces
    Image.fromarray(dots).save(tmp_path / "dots.png")
    for name in ("a", "b"):
        (tmp_path / f"{name}.yaml").write_text(
            f"version: 1\nname: {name}\nsheet: {{width: 60mm, height: 60mm, margin: 5mm}}\n"
            "outputs: [svg]\n"
            "design: {kind: image, src: dots.png, at: [10, 10], width: 40mm,"
            " layers: [{kind: threshold, interval: [0, 100]}]}\n"
        )
    monkeypatch.setattr(connect_fast, "kernel", lambda: None)
    monkeypatch.setattr(connect, "_WARNED", False)
    args = ["build", str(tmp_path / "a.yaml"), str(tmp_path / "b.yaml"), "-o", str(tmp_path / "out")]
    assert main([*args, "--no-cache", "-j", "1"]) == 0
    out, err = capsys.readouterr()
    assert err.count("kernel was not built") == 1  # two images connected, said once
    assert out.splitlines()[-1] == "papercut: 2 built; 0 errors, 1 warning, 0 notes"
