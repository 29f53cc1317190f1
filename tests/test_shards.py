"""Sharded catalogues: N shard builds merged by `papercut catalogue` are, byte for byte, the
build of one machine; the split is balanced by the last known CPU times, deterministically;
shards that do not add up to one catalogue are refused, saying why, and nothing is written."""

from __future__ import annotations

import json
import random
import shutil
import textwrap
from pathlib import Path

import pytest
from conftest import SCENES, run_cli
from hypothesis import given, settings
from hypothesis import strategies as st

from papercut_compiler.batch import shard
from papercut_compiler.shards import (
    TIMINGS,
    costs,
    loads,
    plan,
    read_timings,
    record_name,
    timings_text,
)

FAST = [
    "figure10/a.yaml", "figure10/and.yaml", "figure10/b.yaml", "figure10/over.yaml",
    "figure10/under.yaml", "figure10/union.yaml", "figure10/within.yaml", "figure10/without.yaml",
    "xor.yaml", "fig11_xor.yaml", "composition.yaml", "bridges.yaml",
]
"""Twelve quick scenes of several kinds (the eight operators in a subfolder, compositions,
bridges), about a CPU second in all; the whole example set runs under the `slow` marker."""


def _copy(root: Path, rels: list[str]) -> None:
    for rel in rels:
        target = root / "scenes" / rel
        target.parent.mkdir(parents=True, exist_ok=True)
        shutil.copy(SCENES / rel, target)
    if (SCENES / "images").is_dir() and any("images" in (SCENES / r).read_text() for r in rels):
        shutil.copytree(SCENES / "images", root / "scenes" / "images", dirs_exist_ok=True)


def _files(folder: Path) -> dict[str, bytes]:
    return {p.relative_to(folder).as_posix(): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def _ok(result) -> None:
    assert result.returncode == 0, result.stdout + result.stderr


def _sharded(root: Path, count: int, name: str, *extra: str) -> list[str]:
    folders = []
    for k in range(1, count + 1):
        folder = f"{name}/shard-{k}"
        _ok(run_cli("build", "scenes", "-o", folder, "--shard", f"{k}/{count}", "-q", *extra, cwd=root))
        folders.append(folder)
    return folders


def _one_against_merged(root: Path) -> None:
    """Build the scenes below root/scenes on one machine and in 3 shards (then again, split by
    the history the first merge wrote), merge, and compare every byte of every file."""
    site = ("--catalogue", "{}/catalogue.pdf", "--site", "{}/site")
    one = run_cli("build", "scenes", "-o", "one", "--no-cache", "-q", "-j", "2", *(a.format("one") for a in site), cwd=root)
    _ok(one)
    expected = _files(root / "one")
    assert "manifest.json" in expected and "catalogue.pdf" in expected and "site/index.html" in expected

    shards = _sharded(root, 3, "by-count", "--no-cache", "-j", "1")
    records = [json.loads((root / f / record_name(k, 3)).read_text()) for k, f in enumerate(shards, 1)]
    mine = [[r["scene"] for r in rec["plan"] if r["shard"] == k] for k, rec in enumerate(records, 1)]
    assert sorted(sum(mine, [])) == sorted(r["scene"] for r in records[0]["plan"])  # a partition
    _ok(run_cli("catalogue", *shards, "-o", "merged", *(a.format("merged") for a in site), cwd=root))
    merged = _files(root / "merged")
    history = json.loads(merged.pop(TIMINGS))
    assert merged == expected  # every file, every byte; only the timing history is added
    assert sorted(history["seconds"]) == sorted(r["scene"] for r in records[0]["plan"])

    # the next run splits by those times (another split), through a node cache: the same bytes
    timings = ("--timings", "merged/" + TIMINGS, "--cache", "cache", "-j", "1")
    balanced = _sharded(root, 3, "by-cost", *timings)
    again = [json.loads((root / f / record_name(k, 3)).read_text())["plan"] for k, f in enumerate(balanced, 1)]
    assert again[0] == again[1] == again[2]
    _ok(run_cli("catalogue", *balanced, "-o", "merged2", *(a.format("merged2") for a in site), cwd=root))
    merged2 = _files(root / "merged2")
    merged2.pop(TIMINGS)
    assert merged2 == expected


def test_three_shards_merge_into_the_single_build_byte_for_byte(tmp_path):
    _copy(tmp_path, FAST)
    _one_against_merged(tmp_path)


@pytest.mark.slow
def test_every_example_scene_in_three_shards_merges_into_the_single_build(tmp_path):
    rels = [p.relative_to(SCENES).as_posix() for p in sorted(SCENES.rglob("*.yaml"))]
    _copy(tmp_path, rels)
    shutil.copytree(SCENES.parent / "schemas", tmp_path / "schemas")
    _one_against_merged(tmp_path)


# --- the split ---------------------------------------------------------------------------


def test_without_history_the_split_is_by_count():
    names = [f"s{i:02}.yaml" for i in range(17)]
    for count in (1, 2, 3, 5, 17, 20):
        assert plan(names, count) == [i % count + 1 for i in range(17)]
        parts = [shard(list(range(17)), k, count) for k in range(1, count + 1)]
        assert sorted(sum(parts, [])) == list(range(17))


def _photographs_every_fourth() -> tuple[list[str], dict[str, float]]:
    """40 scenes: a photograph (20 s) at every fourth place, the rest shapes (0.4 s): count
    based sharding into 4 gives every photograph to shard 1."""
    names = [f"scenes/s{i:02}.yaml" for i in range(40)]
    seconds = {n: (20.0 if i % 4 == 0 else 0.4) for i, n in enumerate(names)}
    return names, seconds


def test_cost_balanced_split_beats_the_count_based_one():
    names, seconds = _photographs_every_fourth()
    cost = costs(names, seconds)
    by_count = loads(plan(names, 4), cost, 4)
    by_cost = loads(plan(names, 4, seconds), cost, 4)
    mean = sum(cost) / 4
    assert max(by_count) > 2 * mean  # all ten photographs in one shard
    assert max(by_cost) <= 1.25 * mean
    assert max(by_cost) < max(by_count) / 2


def test_the_split_is_deterministic_and_ignores_the_history_order():
    names, seconds = _photographs_every_fourth()
    first = plan(names, 4, seconds)
    items = list(seconds.items())
    random.Random(7).shuffle(items)
    assert plan(names, 4, dict(items)) == first
    assert plan(list(names), 4, dict(seconds)) == first


def test_scenes_without_history_cost_the_median_of_the_known():
    assert costs(["a", "b", "c", "new"], {"a": 1.0, "b": 3.0, "c": 10.0}) == [1.0, 3.0, 10.0, 3.0]
    assert costs(["a", "new"], {}) == [1.0, 1.0]


@settings(derandomize=True, max_examples=200, deadline=None)
@given(st.lists(st.floats(0, 100, allow_nan=False), min_size=0, max_size=60), st.integers(1, 8))
def test_the_split_is_a_partition_within_graham_bound(times, count):
    names = [f"s{i}.yaml" for i in range(len(times))]
    assigned = plan(names, count, dict(zip(names, times, strict=True)))
    assert len(assigned) == len(names) and all(1 <= k <= count for k in assigned)
    if times:  # a greedy split is within the mean load plus (1 - 1/N) of the longest scene
        bound = sum(times) / count + (1 - 1 / count) * max(times)
        assert max(loads(assigned, times, count)) <= bound + 1e-9


@settings(derandomize=True, max_examples=100, deadline=None)
@given(st.lists(st.integers(0, 50), min_size=1, max_size=7), st.integers(2, 3))
def test_the_split_is_within_four_thirds_of_the_best(times, count):
    import itertools

    names = [f"s{i}.yaml" for i in range(len(times))]
    assigned = plan(names, count, {n: float(t) for n, t in zip(names, times, strict=True)})
    best = min(
        max(loads(list(split), [float(t) for t in times], count))
        for split in itertools.product(range(1, count + 1), repeat=len(times))
    )
    assert max(loads(assigned, [float(t) for t in times], count)) <= 4 / 3 * best + 1e-9


def test_timings_need_shard_and_the_split_is_said(small):
    result = run_cli("build", "scenes", "-o", "x", "--timings", "h.json", cwd=small)
    assert result.returncode == 2 and "--timings needs --shard" in result.stderr
    (small / "h.json").write_bytes(timings_text({"scenes/s0.yaml": 5.0, "scenes/s2.yaml": 1.0}))
    said = run_cli("build", "scenes", "-o", "x", "--shard", "1/2", "--timings", "h.json", "--no-cache", "-j", "1", cwd=small)
    assert said.returncode == 0, said.stderr
    # the unknown s1 and s3 cost the median, 3 s: s0 (5 s) then s2 (1 s) in shard 1, 6 s each
    assert said.stdout.splitlines()[0] == "shard 1/2: 2 of 4 scenes, balanced by the CPU times of 2 of 4 scenes in h.json"
    assert sorted(p.name for p in (small / "x").glob("*.pdf")) == ["s0.pdf", "s2.pdf"]


def test_a_malformed_history_is_no_history(tmp_path):
    path = tmp_path / TIMINGS
    assert read_timings(path) == {}
    for text in ("{", "[]", '{"format": 2, "seconds": {"a": 1}}', '{"format": 1, "seconds": {"a": "x", "b": true}}'):
        path.write_text(text)
        assert read_timings(path) == {}
    path.write_bytes(timings_text({"b": 2.0, "a": 1.234}))
    assert read_timings(path) == {"a": 1.23, "b": 2.0}


# --- refusals ------------------------------------------------------------------------------

SQUARE = textwrap.dedent("""\
    version: 1
    name: NAME
    sheet: {width: 60mm, height: 60mm, margin: 5mm}
    nodes:
      box: {kind: rectangle, center: [30, 30], size: [40, 40]}
      hole: {kind: circle, center: [30, 30], radius: 8, as: holes}
    design: {kind: intersect, a: box, b: hole}
    """)


@pytest.fixture(scope="module")
def _small_shards(tmp_path_factory) -> Path:
    root = tmp_path_factory.mktemp("small")
    (root / "scenes").mkdir()
    for i in range(4):
        (root / "scenes" / f"s{i}.yaml").write_text(SQUARE.replace("NAME", f"n{i}"))
    _sharded(root, 3, "sh", "--no-cache", "-j", "1")
    return root


@pytest.fixture()
def small(_small_shards, tmp_path) -> Path:
    """Four small scenes and their three shards, built by count (a copy for each test)."""
    shutil.copytree(_small_shards, tmp_path / "w")
    return tmp_path / "w"


def _refused(root: Path, *args: str) -> str:
    result = run_cli("catalogue", *args, "-o", "out", "--catalogue", "out/c.pdf", cwd=root)
    assert result.returncode == 2, result.stdout + result.stderr
    assert "Traceback" not in result.stderr
    assert not (root / "out").exists()  # a refused merge writes nothing
    lines = result.stderr.splitlines()
    assert lines and all(line.startswith("papercut: catalogue: ") for line in lines)
    return result.stderr


def test_the_small_shards_merge(small):
    _ok(run_cli("catalogue", "sh/shard-1", "sh/shard-2", "sh/shard-3", "-o", "out", cwd=small))
    assert sorted(p.name for p in (small / "out").glob("*.pdf")) == ["s0.pdf", "s1.pdf", "s2.pdf", "s3.pdf"]


def test_a_folder_named_twice_is_merged_and_counted_once(small):
    """Regression: `catalogue A A A` said "3 shard folders" for one folder."""
    result = run_cli("catalogue", "sh/shard-1", "sh/shard-2", "sh/shard-3", "sh/shard-1", "./sh/shard-2/", "-o", "out", cwd=small)
    _ok(result)
    assert result.stdout.splitlines() == ["catalogue: 4 scenes from 3 shard folders -> out"]
    assert sorted(p.name for p in (small / "out").glob("*.pdf")) == ["s0.pdf", "s1.pdf", "s2.pdf", "s3.pdf"]


def test_a_missing_shard_is_refused_naming_its_scenes(small):
    err = _refused(small, "sh/shard-1", "sh/shard-3")
    assert "scenes/s1.yaml" in err and "shard 2 of 3 is not given" in err


def test_shards_planned_from_other_histories_are_refused_naming_the_overlap(small):
    history = small / "h.json"
    history.write_bytes(timings_text({"scenes/s0.yaml": 9.0, "scenes/s1.yaml": 0.1, "scenes/s2.yaml": 0.1, "scenes/s3.yaml": 9.0}))
    _ok(run_cli("build", "scenes", "-o", "other", "--shard", "2/3", "--timings", "h.json", "--no-cache", "-q", "-j", "1", cwd=small))
    err = _refused(small, "sh/shard-1", "other", "sh/shard-3")
    assert "in more than one shard" in err and "scenes/s3.yaml" in err
    assert "in no shard given" in err and "scenes/s1.yaml" in err


def test_shards_built_with_other_settings_are_refused_saying_which(small):
    _ok(run_cli("build", "scenes", "-o", "warned", "--shard", "2/3", "--warn", "bridge", "--no-cache", "-q", "-j", "1", cwd=small))
    err = _refused(small, "sh/shard-1", "warned", "sh/shard-3")
    assert "other settings" in err and "warn" in err


def test_shards_of_another_version_are_refused_saying_which(small):
    path = small / "sh/shard-2" / record_name(2, 3)
    data = json.loads(path.read_text())
    data["settings"]["versions"]["papercut_compiler"] = "0.0.1"
    path.write_text(json.dumps(data))
    err = _refused(small, "sh/shard-1", "sh/shard-2", "sh/shard-3")
    assert "versions.papercut_compiler" in err and "0.0.1" in err


def test_a_shard_given_twice_or_of_another_split_is_refused(small):
    shutil.copytree(small / "sh/shard-3", small / "copy")
    assert "given twice" in _refused(small, "sh/shard-1", "sh/shard-2", "sh/shard-3", "copy")
    _ok(run_cli("build", "scenes", "-o", "four", "--shard", "4/4", "--no-cache", "-q", "-j", "1", cwd=small))
    assert "different numbers of shards" in _refused(small, "sh/shard-1", "sh/shard-2", "four")


def test_changed_outputs_and_foreign_folders_are_refused(small):
    pdf = next((small / "sh/shard-2").glob("*.pdf"))
    pdf.write_bytes(pdf.read_bytes() + b"\n")
    assert "not the bytes its manifest lists" in _refused(small, "sh/shard-1", "sh/shard-2", "sh/shard-3")
    (small / "empty").mkdir()
    assert "no shard record" in _refused(small, "sh/shard-1", "empty")
    assert "not a folder" in _refused(small, "sh/shard-1", "nowhere")


def test_a_malformed_or_hostile_record_is_refused(small):
    path = small / "sh/shard-1" / record_name(1, 3)
    good = json.loads(path.read_text())
    for bad in ("{", json.dumps({**good, "of": 4}), json.dumps({**good, "plan": [{"scene": "x.yaml", "out": "../..", "shard": 1}]})):
        path.write_text(bad)
        assert "unusable shard record" in _refused(small, "sh/shard-1", "sh/shard-2", "sh/shard-3")
    path.write_text(json.dumps(good))
    manifest = small / "sh/shard-1/manifest.json"
    data = json.loads(manifest.read_text())
    entry = next(iter(data["scenes"].values()))
    entry["outputs"]["../../escape.pdf"] = entry["outputs"].popitem()[1]
    manifest.write_text(json.dumps(data))
    assert "malformed output name" in _refused(small, "sh/shard-1", "sh/shard-2", "sh/shard-3")


def test_merging_into_a_shard_folder_is_refused(small):
    result = run_cli("catalogue", "sh/shard-1", "sh/shard-2", "sh/shard-3", "-o", "sh/shard-2", cwd=small)
    assert result.returncode == 2 and "is the shard folder" in result.stderr


def test_a_failed_scene_keeps_its_shard_from_merging(small):
    (small / "scenes" / "s1.yaml").write_text(SQUARE.replace("NAME", "n1").replace("radius: 8", "radius: 80"))
    result = run_cli("build", "scenes", "-o", "sh/shard-2", "--shard", "2/3", "--no-cache", "-q", "-j", "1", cwd=small)
    assert result.returncode == 1
    err = _refused(small, "sh/shard-1", "sh/shard-2", "sh/shard-3")
    assert "scenes/s1.yaml" in err


def test_the_merge_runs_on_the_scenes_the_shards_built(small):
    moved = small / "elsewhere"
    moved.mkdir()
    shutil.copytree(small / "sh", moved / "sh")
    result = run_cli("catalogue", "sh/shard-1", "sh/shard-2", "sh/shard-3", "-o", "out", cwd=moved)
    assert result.returncode == 2 and "Traceback" not in result.stderr
    assert "scenes/s0.yaml: no such scene file here" in result.stderr
    assert not (moved / "out").exists()
    (small / "scenes" / "s2.yaml").write_text(SQUARE.replace("NAME", "changed"))
    err = _refused(small, "sh/shard-1", "sh/shard-2", "sh/shard-3")
    assert "scenes/s2.yaml: its input s2.yaml is not the file its shard built from" in err
