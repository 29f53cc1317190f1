"""papercut watch's polling loop, driven directly with a stand-in for the build."""

from __future__ import annotations

import os

from papercut_compiler import watch as watch_module


def _bounded_ticks(monkeypatch, ticks: int = 40) -> None:
    """Stop the loop (as Ctrl-C does) after `ticks` sleeps, so a missed save ends the test."""
    count = iter(range(ticks))

    def sleep(_seconds: float) -> None:
        if next(count, None) is None:
            raise KeyboardInterrupt

    monkeypatch.setattr(watch_module.time, "sleep", sleep)


def test_a_save_made_while_a_build_runs_is_built(tmp_path, monkeypatch):
    """The scene saved during the first build (after the build read it) is built again: the
    signature kept is the one the build started from, not one taken after it."""
    scene = tmp_path / "s.yaml"
    scene.write_text("a: 1\n")
    texts = []

    def build_once(path, out):
        texts.append(path.read_text())
        if len(texts) == 1:
            path.write_text("a: 22\n")  # the save, after the build has read the scene
            st = path.stat()
            os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns + 1))
        return 0, []

    _bounded_ticks(monkeypatch)
    watch_module.watch(scene, tmp_path / "out", build_once, interval=0, max_builds=3)
    assert texts[:2] == ["a: 1\n", "a: 22\n"]
    assert len(texts) == 2  # nothing changed after the second build


def test_a_file_the_build_read_is_watched(tmp_path, monkeypatch):
    """A file the first build says it read (an image) is watched from then on: saving it
    rebuilds."""
    scene = tmp_path / "s.yaml"
    scene.write_text("a: 1\n")
    image = tmp_path / "img.png"
    image.write_bytes(b"1")
    builds = []

    def build_once(path, out):
        builds.append(image.read_bytes())
        return 0, ["img.png"]

    ticks = iter(range(40))

    def sleep(_seconds: float) -> None:
        tick = next(ticks, None)
        if tick == 2:
            image.write_bytes(b"22")  # saved a while after the first build
        if tick is None:
            raise KeyboardInterrupt

    monkeypatch.setattr(watch_module.time, "sleep", sleep)
    watch_module.watch(scene, tmp_path / "out", build_once, interval=0, max_builds=3)
    assert builds == [b"1", b"22"]
