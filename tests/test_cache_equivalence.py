"""A cached build equals a cold one byte for byte: from another folder, in another order, at
-j 1 and -j 2, and two builds at once into one folder. Every output file and the manifest are
compared, and `build --check` says each folder is up to date.

The unmarked test builds a slice of the example scenes that covers every node kind family
(operators, xor, text, tilings, the figure 10 folder) plus one photograph (portrait), about
20 s a cold pass; the full set, with every photograph, is marked slow (5.5 minutes for the
test on a loaded two-core machine).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest
from conftest import ROOT, SCENES, copy_scenes, run_cli, tree

LIGHT = (
    "xor.yaml",
    "fig11_xor.yaml",
    "operators.yaml",
    "fig9_letters.yaml",
    "fig7_tilings.yaml",
    "portrait.yaml",
    *(f"figure10/{p.name}" for p in sorted((SCENES / "figure10").glob("*.yaml"))),
)
ALL = tuple(p.relative_to(SCENES).as_posix() for p in sorted(SCENES.rglob("*.yaml")))






def _build(root: Path, scenes: list[str], *args: str) -> None:
    result = run_cli("build", *scenes, "-o", str(root / "out"), "-q", *args, cwd=root)
    assert result.returncode == 0, result.stderr[-3000:]


def _up_to_date(root: Path, scenes: list[str]) -> None:
    result = run_cli("build", "--check", *scenes, "-o", str(root / "out"), cwd=root)
    assert result.returncode == 0, result.stdout[-3000:]
    assert "out of date" not in result.stdout


def _equivalence(tmp_path: Path, names: tuple[str, ...]) -> None:
    cache = str(tmp_path / "cache")

    cold = tmp_path / "cold"
    cold_scenes = copy_scenes(cold, names)
    _build(cold, cold_scenes, "--no-cache", "-j", "1")
    want = tree(cold / "out")
    assert all(f"{Path(n).stem}.json" in want for n in names) and "manifest.json" in want

    # a fresh cache filled by two workers at once
    a = tmp_path / "a"
    a_scenes = copy_scenes(a, names)
    _build(a, a_scenes, "--cache", cache, "-j", "2")
    assert tree(a / "out") == want

    # the same cache from another folder, the scenes in reverse order, one worker
    b = tmp_path / "b"
    b_scenes = copy_scenes(b, names)
    _build(b, b_scenes[::-1], "--cache", cache, "-j", "1")
    assert tree(b / "out") == want

    # and again at -j 2, every node now a hit
    _build(b, b_scenes, "--cache", cache, "-j", "2", "--force")
    assert tree(b / "out") == want

    for root, scenes in ((cold, cold_scenes), (a, a_scenes), (b, b_scenes)):
        _up_to_date(root, scenes)


def test_cached_builds_equal_cold_ones(tmp_path):
    _equivalence(tmp_path, LIGHT)


@pytest.mark.slow
def test_cached_builds_equal_cold_ones_for_every_example(tmp_path):
    _equivalence(tmp_path, ALL)


def test_two_builds_at_once_into_one_folder_equal_a_serial_one(tmp_path):
    # fig7_tilings came out 6083.397 mm of cut instead of 6083.398 when another build filled
    # the cache beside it
    names = ("fig7_tilings.yaml", "operators.yaml", "xor.yaml")
    serial = tmp_path / "serial"
    _build(serial, copy_scenes(serial, names), "--no-cache")
    shared = tmp_path / "shared"
    scenes = copy_scenes(shared, names)
    command = [sys.executable, "-m", "papercut_compiler", "build", "-o", str(shared / "out"), "-q"]
    cache = ["--cache", str(tmp_path / "cache")]
    procs = [
        subprocess.Popen([*command, *order, *cache], cwd=ROOT, stderr=subprocess.PIPE, text=True)
        for order in (scenes, scenes[::-1])
    ]
    for p in procs:
        _, err = p.communicate(timeout=600)
        assert p.returncode == 0, err[-3000:]
    assert tree(shared / "out") == tree(serial / "out")
    _up_to_date(shared, scenes)
