"""A batch gives every scene its verdict, and files it creates are never written through a
symlink: the manifest lock, the outputs, the cache's entries."""

from __future__ import annotations

import hashlib
import json
import multiprocessing
import os
import tempfile
import textwrap
from pathlib import Path

import pytest

from papercut_compiler import pipeline
from papercut_compiler.batch import BuildOptions, _settings, manifest_lock
from papercut_compiler.cli import main

SCENE = textwrap.dedent("""\
    version: 1
    name: {name}
    sheet: {{width: 100mm, height: 80mm, margin: 5mm}}
    nodes:
      disc: {{kind: circle, center: [50, 40], radius: 25}}
      hole: {{kind: star, center: [50, 40], radius: 10, points: 5, as: holes}}
    design: {{kind: intersect, a: disc, b: hole}}
    """)


def _scenes(folder: Path, *names: str) -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    for name in names:
        (folder / f"{name}.yaml").write_text(SCENE.format(name=name))
    return folder


def _failing_in(monkeypatch, word: str, how):
    """compile_scene as it is, except for scenes whose path holds `word`."""
    real = pipeline.compile_scene

    def compile_scene(scene, *args, **kw):
        if word in str(scene):
            how()
        return real(scene, *args, **kw)

    monkeypatch.setattr(pipeline, "compile_scene", compile_scene)


def _raise():
    raise RuntimeError("a bug in one scene")


@pytest.mark.parametrize("jobs", ["1", "2"])
def test_an_internal_error_is_one_scenes_verdict(tmp_path, monkeypatch, capsys, jobs):
    scenes = _scenes(tmp_path / "s", "a", "b_bad", "c")
    _failing_in(monkeypatch, "b_bad", _raise)
    out = tmp_path / "out"
    code = main(["build", str(scenes), "-o", str(out), "--no-cache", "-j", jobs])
    err = capsys.readouterr()
    assert code == 3
    assert err.err.count("Traceback (most recent call last)") == 1
    assert "RuntimeError: a bug in one scene" in err.err
    assert "internal error in " in err.err and "b_bad.yaml" in err.err
    assert sorted(p.name for p in out.iterdir() if p.suffix == ".json") == ["a.json", "c.json", "manifest.json"]


@pytest.mark.skipif(
    multiprocessing.get_start_method() != "fork", reason="the patched compile_scene reaches workers by fork"
)
def test_a_worker_that_dies_fails_only_its_scene(tmp_path, monkeypatch, capsys):
    scenes = _scenes(tmp_path / "s", "a", "b", "c_dies", "d", "e")
    _failing_in(monkeypatch, "c_dies", lambda: os._exit(9))
    out = tmp_path / "out"
    code = main(["build", str(scenes), "-o", str(out), "--no-cache", "-j", "2"])
    err = capsys.readouterr()
    assert code == 3
    assert "c_dies.yaml" in err.err and "worker process" in err.err
    built = sorted(p.stem for p in out.iterdir() if p.suffix == ".pdf")
    assert built == ["a", "b", "d", "e"]


def _victim(tmp_path: Path) -> Path:
    victim = tmp_path / "precious.txt"
    victim.write_text("keep me\n")
    return victim


def test_a_symlink_at_the_old_lock_name_in_tmp_is_not_written_through(tmp_path):
    # the lock used to be tmp/papercut-manifest-<hash>.lock, opened with "w" (truncating)
    out = tmp_path / "out"
    out.mkdir()
    key = hashlib.sha256(str(out.resolve()).encode()).hexdigest()[:16]
    planted = Path(tempfile.gettempdir()) / f"papercut-manifest-{key}.lock"
    victim = _victim(tmp_path)
    try:
        planted.symlink_to(victim)
        assert main(["build", str(_scenes(tmp_path / "s", "a")), "-o", str(out), "--no-cache", "-q"]) == 0
    finally:
        planted.unlink(missing_ok=True)
    assert victim.read_text() == "keep me\n"


def test_the_lock_is_the_users_and_never_follows_a_symlink(tmp_path, monkeypatch):
    run = tmp_path / "run"
    run.mkdir(mode=0o700)
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(run))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache-home"))
    out = tmp_path / "out"
    lock = manifest_lock(out).path
    assert lock.parent == run / "papercut_compiler" and lock.parent.stat().st_mode & 0o777 == 0o700
    victim = _victim(tmp_path)
    lock.symlink_to(victim)
    assert main(["build", str(_scenes(tmp_path / "s", "a")), "-o", str(out), "--no-cache", "-q"]) == 0
    assert victim.read_text() == "keep me\n"
    assert lock.is_file() and not lock.is_symlink()
    assert ".manifest.lock" not in os.listdir(out)


def test_a_lock_folder_others_can_write_is_not_used(tmp_path, monkeypatch):
    run = tmp_path / "run"
    (run / "papercut_compiler").mkdir(parents=True)
    os.chmod(run / "papercut_compiler", 0o777)
    monkeypatch.setenv("XDG_RUNTIME_DIR", str(run))
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "cache-home"))
    lock = manifest_lock(tmp_path / "out").path
    assert lock.parent == tmp_path / "cache-home" / "papercut_compiler" / "locks"


def test_outputs_replace_a_symlink_instead_of_writing_through_it(tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    victim = _victim(tmp_path)
    (out / "a.svg").symlink_to(victim)
    pipeline.write_outputs(out, {"a.svg": b"<svg/>"})
    assert victim.read_text() == "keep me\n"
    assert not (out / "a.svg").is_symlink() and (out / "a.svg").read_bytes() == b"<svg/>"


def test_a_cache_entry_replaces_a_symlink_instead_of_writing_through_it(tmp_path):
    import shapely

    from papercut_compiler.cache import NodeCache
    from papercut_compiler.regions import as_region

    cache = NodeCache(tmp_path / "c")
    key = "ef" * 32
    entry = cache._path(key)
    entry.parent.mkdir(parents=True)
    victim = _victim(tmp_path)
    entry.symlink_to(victim)
    cache.put(key, as_region(shapely.box(0, 0, 10, 10)), [])
    assert victim.read_text() == "keep me\n"
    assert not entry.is_symlink() and cache.get(key, tmp_path) is not None


def test_a_scene_that_fails_and_was_never_built_leaves_no_trace(tmp_path):
    scenes = _scenes(tmp_path / "s", "a")
    (scenes / "a.yaml").write_text(SCENE.format(name="a").replace("radius: 25", "radius: 25, radus: 1"))
    out = tmp_path / "out"
    assert main(["build", str(scenes), "-o", str(out), "--no-cache", "-q"]) == 2
    assert not out.exists()


def test_outputs_a_scene_no_longer_makes_are_removed(tmp_path):
    scenes = _scenes(tmp_path / "s", "a")
    out = tmp_path / "out"
    assert main(["build", str(scenes), "-o", str(out), "--no-cache", "-q"]) == 0
    assert (out / "a.plt").is_file()
    text = (scenes / "a.yaml").read_text().replace("sheet:", "outputs: [pdf]\nsheet:")
    (scenes / "a.yaml").write_text(text)
    assert main(["build", str(scenes), "-o", str(out), "--no-cache", "-q"]) == 0
    assert sorted(p.name for p in out.iterdir()) == ["a.json", "a.pdf", "manifest.json"]
    entry = json.loads((out / "manifest.json").read_text())["scenes"]["../s/a.yaml"]
    assert sorted(entry["outputs"]) == ["a.json", "a.pdf"]


def test_a_failed_scene_leaves_an_output_someone_changed(tmp_path):
    scenes = _scenes(tmp_path / "s", "a")
    out = tmp_path / "out"
    assert main(["build", str(scenes), "-o", str(out), "--no-cache", "-q"]) == 0
    (out / "a.svg").write_text("<svg>edited by hand</svg>")
    (scenes / "a.yaml").write_text(SCENE.format(name="a").replace("radius: 25", "radius: 25, radus: 1"))
    assert main(["build", str(scenes), "-o", str(out), "--no-cache", "-q"]) == 2
    assert sorted(p.name for p in out.iterdir()) == ["a.svg", "manifest.json"]


def test_a_scene_named_like_the_manifest_is_refused_not_overwritten(tmp_path):
    """`manifest.yaml` at the top of a build would write `manifest.json`, the build's own
    record: it is a scene error (exit 2) at the scene, and the manifest stays the build's."""
    import shutil

    from conftest import ROOT, run_cli

    shutil.copy(ROOT / "scenes" / "xor.yaml", tmp_path / "manifest.yaml")
    shutil.copy(ROOT / "scenes" / "xor.yaml", tmp_path / "xor.yaml")
    out = tmp_path / "out"
    result = run_cli("build", str(tmp_path), "-o", str(out), "--no-cache")
    assert result.returncode == 2
    assert "manifest.yaml:1:1: error: this scene's output 'manifest.json' is the name of the build's own manifest" in result.stderr
    manifest = json.loads((out / "manifest.json").read_text())
    assert set(manifest) == {"format", "scenes"}  # the build's record, not a design's report
    assert [Path(k).name for k in manifest["scenes"]] == ["xor.yaml"] and (out / "xor.pdf").exists()


WARM_CHECK = textwrap.dedent("""\
    import sys
    from concurrent.futures import ProcessPoolExecutor

    from papercut_compiler import batch
    from papercut_compiler.schema.scene import scene_model

    def state():
        return "shapely" in sys.modules, scene_model().__pydantic_complete__

    def forked():
        with ProcessPoolExecutor(max_workers=1) as pool:
            return pool.submit(state).result()

    print(state(), forked())
    batch._warm_parent()
    print(state(), forked())
    """)


@pytest.mark.skipif(multiprocessing.get_start_method() != "fork", reason="workers are not forked here")
def test_forked_workers_start_with_the_parents_imports_and_scene_model():
    import subprocess
    import sys

    out = subprocess.run(
        [sys.executable, "-c", WARM_CHECK], capture_output=True, text=True, check=True
    ).stdout.split("\n")
    assert out[:2] == ["(False, False) (False, False)", "(True, True) (True, True)"]


@pytest.mark.parametrize("text", [
    "[]", '{"format": 1}', '{"format": 1, "scenes": []}', '{"format": 1, "scenes": {"a.yaml": 3}}', "7",
    # an entry without its outputs, or with inputs that are not an object (KeyError,
    # AttributeError: exit 3 once its settings matched the build's)
    '{"format": 1, "scenes": {"../scenes/a.yaml": {"inputs": {}, "settings": SETTINGS}}}',
    '{"format": 1, "scenes": {"../scenes/a.yaml": {"inputs": [], "outputs": {}, "settings": SETTINGS}}}',
])
def test_a_manifest_of_another_shape_is_no_manifest(tmp_path, text):
    """A manifest.json in the output folder that is JSON but not a manifest (a list was an
    AttributeError and exit 3): the scenes are built afresh and the manifest rewritten."""
    scenes = _scenes(tmp_path / "scenes", "a")
    out = tmp_path / "out"
    out.mkdir()
    settings = _settings(BuildOptions(out=out))
    (out / "manifest.json").write_text(text.replace("SETTINGS", json.dumps(settings)))
    assert main(["build", str(scenes), "-o", str(out), "--no-cache", "-q"]) == 0
    manifest = json.loads((out / "manifest.json").read_text())
    assert manifest["format"] == 1 and [Path(k).name for k in manifest["scenes"]] == ["a.yaml"]
