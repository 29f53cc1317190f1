"""Shared test helpers: paths, running the CLI in a subprocess, system tools."""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
SCENES = ROOT / "scenes"
TEST_SCENES = Path(__file__).resolve().parent / "scenes"


def run_cli(*args: str, cwd: Path = ROOT, env: dict | None = None) -> subprocess.CompletedProcess:
    """`python -m papercut_compiler ARGS` in a fresh process, as a user runs it."""
    full_env = {**os.environ, **(env or {})}
    return subprocess.run(
        [sys.executable, "-m", "papercut_compiler", *args],
        cwd=cwd,
        env=full_env,
        capture_output=True,
        text=True,
        timeout=600,
    )


def need_tool(name: str) -> str:
    """The path of a system tool, or skip the test saying which package brings it."""
    packages = {
        "qpdf": "qpdf",
        "pdftoppm": "poppler-utils",
        "pdfinfo": "poppler-utils",
        "pdftotext": "poppler-utils",
        "hp2xx": "hp2xx",
        "rsvg-convert": "librsvg2-bin",
    }
    path = shutil.which(name)
    if path is None:
        pytest.skip(f"{name} is not installed (Debian package {packages.get(name, name)}); .ci/run installs it")
    return path


def copy_scenes(root: Path, names) -> list[str]:
    """The example scenes `names` (and the photographs and files they read) copied to
    root/scenes; their paths, for builds that must not depend on the checkout's folder."""
    dest = root / "scenes"
    for name in names:
        (dest / name).parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(SCENES / name, dest / name)
    for extra in ("images", "fonts", "motifs"):
        if (SCENES / extra).is_dir():
            shutil.copytree(SCENES / extra, dest / extra, dirs_exist_ok=True)
    return [str(dest / name) for name in names]


def tree(out: Path) -> dict[str, bytes]:
    """Every file under `out` by its relative path, with its bytes."""
    return {p.relative_to(out).as_posix(): p.read_bytes() for p in sorted(out.rglob("*")) if p.is_file()}


def save(path: Path, text: str) -> None:
    """Replace `path`'s text in one step, as editors save (a new file renamed over it): a
    watcher polling it never sees it emptied. `write_text` truncates, then writes: a build
    between the two (a writer descheduled on a loaded machine) reads an empty scene, and
    tests that count builds or wait for a status count it."""
    part = path.with_name(path.name + ".saving")
    part.write_text(text)
    os.replace(part, path)
