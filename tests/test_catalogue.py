"""Catalogue builds: the node cache, the manifest, shards, --check, the catalogue PDF, watch."""

from __future__ import annotations

import json
import os
import subprocess
import sys
import textwrap
import time
from pathlib import Path

from conftest import ROOT, need_tool, run_cli, save

from papercut_compiler.cache import NodeCache
from papercut_compiler.pipeline import compile_scene

TWO_BRANCHES = textwrap.dedent("""\
    version: 1
    name: two branches
    sheet: {width: 120mm, height: 100mm, margin: 5mm}
    nodes:
      disc: {kind: circle, center: [45, 50], radius: 30}
      disc_holes: {kind: star, center: [45, 50], radius: 12, points: 5, as: holes}
      left: {kind: intersect, a: disc, b: disc_holes}
      box: {kind: rectangle, center: [80, 50], size: [40, 40]}
      box_holes: {kind: circle, center: [85, 50], radius: 8, as: holes}
      right: {kind: intersect, a: box, b: box_holes}
    design: {kind: union, a: left, b: right}
    """)


def _scene(folder: Path, text: str = TWO_BRANCHES, name: str = "s.yaml") -> Path:
    folder.mkdir(parents=True, exist_ok=True)
    p = folder / name
    p.write_text(text)
    return p


def test_cache_recomputes_only_what_depends_on_an_edit(tmp_path):
    scene = _scene(tmp_path / "a")
    cache_dir = tmp_path / "cache"
    cold = NodeCache(cache_dir)
    first = compile_scene(scene, cache=cold)
    assert len(cold.computed) == 7 and cold.hits == 0

    warm = NodeCache(cache_dir)
    again = compile_scene(scene, cache=warm)
    assert warm.computed == [] and warm.hits == 2  # the root alone is loaded, and its check
    assert again.files == first.files

    scene.write_text(TWO_BRANCHES.replace("radius: 8", "radius: 9"))
    edited = NodeCache(cache_dir)
    changed = compile_scene(scene, cache=edited)
    names = sorted(loc[1] if loc[0] == "nodes" else loc[0] for loc in edited.computed)
    assert names == ["box_holes", "design", "right"]  # not the disc branch
    assert changed.files["s.pdf"] != first.files["s.pdf"]


def test_cached_and_fresh_builds_give_the_same_bytes(tmp_path):
    scene = _scene(tmp_path / "a")
    fresh = compile_scene(scene)
    compile_scene(scene, cache=NodeCache(tmp_path / "c"))
    cached = compile_scene(scene, cache=NodeCache(tmp_path / "c"))
    assert cached.files == fresh.files


def test_torn_or_foreign_cache_entries_are_misses(tmp_path):
    scene = _scene(tmp_path / "a")
    compile_scene(scene, cache=NodeCache(tmp_path / "c"))
    for entry in (tmp_path / "c").rglob("*.wkb"):
        entry.write_bytes(entry.read_bytes()[:20])  # an interrupted write, or garbage
    cache = NodeCache(tmp_path / "c")
    rebuilt = compile_scene(scene, cache=cache)
    assert len(cache.computed) == 7
    assert rebuilt.files == compile_scene(scene).files


def test_cache_is_pruned_to_its_bound(tmp_path):
    scene = _scene(tmp_path / "a")
    compile_scene(scene, cache=NodeCache(tmp_path / "c"))
    before = sum(p.stat().st_size for p in (tmp_path / "c").rglob("*.wkb"))
    assert before > 2000
    freed = NodeCache(tmp_path / "c", max_bytes=2000).prune()
    after = sum(p.stat().st_size for p in (tmp_path / "c").rglob("*.wkb"))
    assert after <= 2000 and freed == before - after


def test_concurrent_builds_share_a_cache(tmp_path):
    scenes = [_scene(tmp_path / f"s{i}") for i in range(2)]
    cache = str(tmp_path / "cache")
    procs = [
        subprocess.Popen(
            [sys.executable, "-m", "papercut_compiler", "build", str(s), "-o", str(s.parent / "out"), "--cache", cache, "-q"],
            cwd=ROOT,
        )
        for s in scenes
    ]
    assert [p.wait(timeout=300) for p in procs] == [0, 0]
    a, b = ((s.parent / "out" / "s.pdf").read_bytes() for s in scenes)
    assert a == b


def test_warm_rebuild_is_up_to_date_and_writes_nothing(tmp_path):
    scene = _scene(tmp_path / "scenes")
    out = tmp_path / "out"
    args = ("build", str(tmp_path / "scenes"), "-o", str(out), "--cache", str(tmp_path / "c"))
    assert run_cli(*args).returncode == 0
    manifest = json.loads((out / "manifest.json").read_text())
    entry = manifest["scenes"]["../scenes/s.yaml"]
    for name, sha in entry["outputs"].items():
        import hashlib

        assert hashlib.sha256((out / name).read_bytes()).hexdigest() == sha
    assert entry["inputs"]["s.yaml"] and entry["settings"]["versions"]["papercut_compiler"]
    for p in out.iterdir():  # an hour ago: a file written again gets a time of its own
        os.utime(p, ns=(p.stat().st_atime_ns, p.stat().st_mtime_ns - 3600 * 10**9))
    stamps = {p.name: p.stat().st_mtime_ns for p in out.iterdir()}
    second = run_cli(*args)
    assert "up to date" in second.stdout
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == stamps

    assert run_cli("build", "--check", str(tmp_path / "scenes"), "-o", str(out)).returncode == 0
    scene.write_text(TWO_BRANCHES.replace("radius: 30", "radius: 31"))
    stale = run_cli("build", "--check", str(tmp_path / "scenes"), "-o", str(out))
    assert stale.returncode == 1 and "out of date (input s.yaml changed)" in stale.stdout
    assert {p.name: p.stat().st_mtime_ns for p in out.iterdir()} == stamps  # --check wrote nothing
    (out / "s.svg").unlink()
    scene.write_text(TWO_BRANCHES)
    missing = run_cli("build", "--check", str(tmp_path / "scenes"), "-o", str(out))
    assert missing.returncode == 1 and "s.svg missing" in missing.stdout


def test_shards_partition_the_catalogue():
    from papercut_compiler.batch import shard

    specs = list(range(17))
    parts = [shard(specs, i, 3) for i in (1, 2, 3)]
    assert sorted(sum(parts, [])) == specs
    assert all(set(a).isdisjoint(b) for a in parts for b in parts if a is not b)


def test_shard_option_builds_its_share(tmp_path):
    for i in range(3):
        _scene(tmp_path / "scenes", TWO_BRANCHES.replace("two branches", f"n{i}"), f"s{i}.yaml")
    out = tmp_path / "out"
    result = run_cli("build", str(tmp_path / "scenes"), "-o", str(out), "--shard", "2/2", "--no-cache")
    assert result.returncode == 0, result.stderr
    assert sorted(p.name for p in out.glob("*.pdf")) == ["s1.pdf"]
    assert run_cli("build", str(tmp_path / "scenes"), "--shard", "3/2").returncode == 2


def test_catalogue_pdf_has_an_index_a_page_each_and_bookmarks(tmp_path):
    from pypdf import PdfReader

    for i, name in enumerate(("lotus", "window")):
        _scene(tmp_path / "scenes", TWO_BRANCHES.replace("two branches", name), f"s{i}.yaml")
    out = tmp_path / "out"
    cat = tmp_path / "cat.pdf"
    args = ("build", str(tmp_path / "scenes"), "-o", str(out), "--no-cache", "--catalogue", str(cat))
    assert run_cli(*args).returncode == 0
    first = cat.read_bytes()
    reader = PdfReader(cat)
    assert len(reader.pages) == 3
    assert [o.title for o in reader.outline] == ["Index", "lotus", "window"]
    index_text = reader.pages[0].extract_text()
    assert "lotus" in index_text and "pieces 1" in index_text and "estimated cutting time" in index_text
    time.sleep(1.1)
    assert run_cli(*args, env={"TZ": "Asia/Tokyo"}).returncode == 0
    assert cat.read_bytes() == first
    qpdf = need_tool("qpdf")
    assert subprocess.run([qpdf, "--check", str(cat)], capture_output=True).returncode == 0


def test_source_date_epoch_sets_the_pdf_date(tmp_path):
    scene = _scene(tmp_path / "a")
    out = tmp_path / "out"
    run_cli("build", str(scene), "-o", str(out), "--no-cache", env={"SOURCE_DATE_EPOCH": "1700000000"})
    assert b"D:20231114" in (out / "s.pdf").read_bytes()


def test_watch_rebuilds_on_save_and_keeps_a_preview(tmp_path):
    scene = _scene(tmp_path / "w")
    out = tmp_path / "out"
    cmd = [sys.executable, "-m", "papercut_compiler", "watch", str(scene), "-o", str(out)]
    cmd += ["--max-builds", "3", "--interval", "0.1", "--no-cache"]
    proc = subprocess.Popen(cmd, cwd=ROOT, stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    seen = [proc.stdout.readline()]  # the first build's line: its preview is written
    first = (out / "s.png").read_bytes()
    save(scene, TWO_BRANCHES.replace("radius: 30", "radius: 30, radus: 1"))  # a broken save
    while seen[-1] and ": failed" not in seen[-1]:  # the watch has seen it (no fixed sleep:
        seen.append(proc.stdout.readline())  # a loaded machine took longer than one)
    save(scene, TWO_BRANCHES.replace("radius: 30", "radius: 25"))  # fixed
    rest, stderr = proc.communicate(timeout=120)
    stdout = "".join(seen) + rest
    assert proc.returncode == 0
    assert stdout.count(": built") == 2 and stdout.count(": failed") == 1
    assert "s.yaml:5:54: error: unknown key 'radus' in circle (did you mean 'radius'?)" in stderr
    assert (out / "s.png").read_bytes() != first


def test_catalogue_shows_a_name_with_control_characters_escaped(tmp_path):
    """A design named with an escape sequence (YAML's "\\x1b" in a double-quoted string) is
    written in the catalogue's index, outline and title as the escape, not as the character."""
    import pypdf

    scene = _scene(tmp_path, TWO_BRANCHES.replace("name: two branches", 'name: "two\\x1b[31m branches"'))
    result = run_cli("build", str(scene), "-o", str(tmp_path / "out"), "--catalogue", str(tmp_path / "c.pdf"), "--no-cache")
    assert result.returncode == 0, result.stderr
    assert "catalogue: 1 design ->" in result.stdout
    reader = pypdf.PdfReader(tmp_path / "c.pdf")
    index = reader.pages[0].extract_text()
    assert "\x1b" not in index and "two\\x1b[31m branches" in index
    assert [o.title for o in reader.outline][1] == "two\\x1b[31m branches"
    assert "\x1b" not in pypdf.PdfReader(tmp_path / "out" / "s.pdf").metadata.title
