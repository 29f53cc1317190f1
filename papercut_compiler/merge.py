"""Merging the output folders of the N shards of a catalogue into one folder.

`papercut catalogue SHARD_DIR... -o OUT` reads the shard records (shards.py) in the folders
given, checks that they are the N shards of one plan, built with the same settings and
versions, each scene built by exactly one of them with outputs whose bytes are the ones its
manifest lists, from the scene files (and the files they read) that are here; then copies those outputs into OUT and writes OUT/manifest.json through the
same code a single build uses, so OUT is byte for byte what `papercut build` of the whole list
on one machine writes, plus the timing history OUT/manifest.timings.json for the next split.

Everything is checked before anything is written: a refused merge leaves OUT as it was. The
records and manifests come from CI artifacts, so they are read with a size bound and every
name in them must be a plain relative path that stays inside its shard folder.
"""

from __future__ import annotations

import json
import os
import re
from dataclasses import dataclass, field
from pathlib import Path

from .batch import MANIFEST, SceneResult, _write_manifest
from .cache import file_sha256
from .emit.report import sha256
from .shards import TIMINGS, read_json, read_timings, timings_text

_RECORD = re.compile(r"manifest\.shard-(\d{1,6})-of-(\d{1,6})\.json")
_SHOWN = 5  # scene names quoted in one refusal line


class MergeRefused(Exception):
    """The shards do not add up to one catalogue; `problems` are one line each."""

    def __init__(self, problems: list[str]):
        super().__init__("\n".join(problems))
        self.problems = problems


@dataclass
class _Shard:
    folder: Path
    file: str
    index: int
    count: int
    settings: dict
    plan: list[tuple[str, str, int]]  # (scene, subfolder, shard)
    built: dict  # scene -> {"key", "seconds"?}
    manifest: dict = field(default_factory=dict)

    @property
    def label(self) -> str:
        return (self.folder / self.file).as_posix()


def _names(items: list[str]) -> str:
    shown = ", ".join(items[:_SHOWN])
    return shown + (f" and {len(items) - _SHOWN} more" if len(items) > _SHOWN else "")


def _plain_folder(sub: object) -> bool:
    """A relative folder below the output folder ('.' for itself), with no '..'."""
    if not isinstance(sub, str) or not sub or "\\" in sub or "\0" in sub or sub.startswith("/"):
        return False
    return all(part not in ("..", "") for part in sub.split("/")) or sub == "."


def _plain_file(name: object) -> bool:
    return (
        isinstance(name, str)
        and name not in ("", ".", "..")
        and not any(c in name for c in "/\\\0")
        and name != MANIFEST
    )


def _parse_record(folder: Path, file: str) -> _Shard:
    data = read_json(folder / file, symlinks=False)
    index, count = data.get("shard"), data.get("of")
    if not (isinstance(index, int) and isinstance(count, int) and 1 <= index <= count):
        raise ValueError("its shard number is not I of N with 1 <= I <= N")
    if (index, count) != tuple(int(g) for g in _RECORD.fullmatch(file).groups()):
        raise ValueError(f"it says shard {index} of {count}, not what its name says")
    settings, rows, built = data.get("settings"), data.get("plan"), data.get("built")
    if not isinstance(settings, dict) or not isinstance(rows, list) or not isinstance(built, dict):
        raise ValueError("it lacks its settings, plan or list of built scenes")
    plan = []
    for row in rows:
        ok = isinstance(row, dict) and isinstance(row.get("scene"), str) and _plain_folder(row.get("out"))
        if not ok or not row["scene"].endswith((".yaml", ".yml")) or row.get("shard") not in range(1, count + 1):
            raise ValueError(f"its plan has a malformed row {json.dumps(row)[:80]}")
        plan.append((row["scene"], row["out"], row["shard"]))
    if len({s for s, _, _ in plan}) != len(plan):
        raise ValueError("its plan names a scene twice")
    mine = {s for s, _, k in plan if k == index}
    for scene, info in built.items():
        if scene not in mine or not isinstance(info, dict) or not isinstance(info.get("key"), str):
            raise ValueError(f"its list of built scenes has a malformed or foreign entry {scene[:80]}")
    return _Shard(folder, file, index, count, settings, plan, built)


def read_shards(folders: list[Path]) -> tuple[list[_Shard], list[str]]:
    """The shard records in `folders` (a folder several shards shared holds several), and the
    problems found reading them."""
    shards, problems = [], []
    for folder in folders:
        if not folder.is_dir():
            problems.append(f"{folder.as_posix()}: not a folder")
            continue
        files = sorted(p.name for p in folder.iterdir() if _RECORD.fullmatch(p.name))
        if not files:
            problems.append(
                f"{folder.as_posix()}: no shard record (manifest.shard-I-of-N.json): "
                "not the output folder of `papercut build --shard I/N`"
            )
        for file in files:
            try:
                shards.append(_parse_record(folder, file))
            except ValueError as exc:
                problems.append(f"{(folder / file).as_posix()}: unusable shard record: {exc}")
    return shards, problems


def _first_difference(a: object, b: object, where: str = "") -> str:
    """Where two settings first differ, as 'versions.shapely: 2.0.1 against 2.1.0'."""
    if isinstance(a, dict) and isinstance(b, dict):
        for key in sorted(set(a) | set(b)):
            if a.get(key) != b.get(key):
                return _first_difference(a.get(key), b.get(key), f"{where}.{key}" if where else key)
    return f"{where or 'settings'}: {json.dumps(a)} against {json.dumps(b)}"


def check_shards(shards: list[_Shard]) -> list[str]:
    """The problems that keep `shards` from adding up to one catalogue (empty: they do)."""
    problems: list[str] = []
    first = shards[0]
    counts = sorted({s.count for s in shards})
    if len(counts) > 1:
        by = ", ".join(f"{s.label} is {s.index} of {s.count}" for s in shards[:_SHOWN])
        return [f"the shards are from splits into different numbers of shards ({by})"]
    count = counts[0]
    seen: dict[int, _Shard] = {}
    for s in shards:
        if s.index in seen:
            problems.append(f"shard {s.index} of {count} is given twice: {seen[s.index].label} and {s.label}")
        seen.setdefault(s.index, s)
    for s in shards[1:]:
        if s.settings != first.settings:
            problems.append(
                f"{s.label} was built with other settings than {first.label} "
                f"({_first_difference(s.settings, first.settings)}); rebuild the shards alike"
            )
    scenes = [(scene, sub) for scene, sub, _ in first.plan]
    for s in shards[1:]:
        theirs = [(scene, sub) for scene, sub, _ in s.plan]
        if theirs != scenes:
            only = sorted({x for x, _ in theirs} ^ {x for x, _ in scenes})
            what = f"scenes in one and not the other: {_names(only)}" if only else "the same scenes in another order or folders"
            problems.append(f"{s.label} was planned from other scenes than {first.label} ({what})")
    owners: dict[str, list[_Shard]] = {}
    for s in shards:
        for scene, _, k in s.plan:
            if k == s.index:
                owners.setdefault(scene, []).append(s)
    twice = [scene for scene, _ in scenes if len(owners.get(scene, [])) > 1]
    if twice:
        labels = sorted({s.label for scene in twice for s in owners[scene]})
        problems.append(
            f"{len(twice)} scenes are in more than one shard ({_names(twice)}; shards {_names(labels)}): "
            "the shards were planned from different timing histories; give them all the same --timings"
        )
    absent = [scene for scene, _ in scenes if scene not in owners]
    if absent:
        lacking = [str(k) for k in range(1, count + 1) if k not in seen]
        why = f"shard {', '.join(lacking)} of {count} is not given" if lacking else "the shards were planned differently"
        problems.append(f"{len(absent)} scenes are in no shard given ({_names(absent)}): {why}")
    return problems


def _outputs_of(s: _Shard, scene: str, sub: str) -> tuple[dict | None, str]:
    """The manifest entry of `scene` in shard `s` and '' if its outputs are all there with the
    bytes the entry lists; else (None, why not)."""
    info = s.built.get(scene)
    if info is None:
        return None, f"{scene} was not built by {s.label} (its build failed: see that shard's log)"
    entry = s.manifest.get(info["key"])
    if not isinstance(entry, dict) or entry.get("failed") or not isinstance(entry.get("outputs"), dict):
        return None, f"{scene}: {s.folder.as_posix()}/{MANIFEST} has no good entry for it"
    if entry.get("out") != sub or entry.get("settings") != s.settings:
        return None, f"{scene}: its entry in {s.folder.as_posix()}/{MANIFEST} is from another build than the shard record"
    folder = s.folder / sub
    root = s.folder.resolve()
    for name, sha in sorted(entry["outputs"].items()):
        path = folder / name
        if not _plain_file(name) or not isinstance(sha, str):
            return None, f"{scene}: its entry lists a malformed output name {name[:80]!r}"
        if path.is_symlink() or root not in path.resolve().parents or file_sha256(str(path)) != sha:
            return None, f"{scene}: output {path.as_posix()} is missing or not the bytes its manifest lists"
    return entry, ""


def _inputs_differ(scene: str, entry: dict) -> str:
    """Why the scene here is not the one its shard built ('' when it is): the merge runs from
    the folder the shards were built from, on the same files, or the manifest's keys (relative
    to the scene) and the site's sources would be another checkout's."""
    inputs = entry.get("inputs")
    if not isinstance(inputs, dict) or not inputs:
        return f"{scene}: its manifest entry lists no inputs"
    if not Path(scene).is_file():
        return f"{scene}: no such scene file here; merge from the folder the shards were built from"
    for rel, sha in sorted(inputs.items()):
        if not isinstance(rel, str) or file_sha256(str(Path(scene).parent / rel)) != sha:
            return f"{scene}: its input {str(rel)[:80]} is not the file its shard built from; merge the shards of this checkout"
    return ""


def plan_merge(folders: list[Path]) -> tuple[list[_Shard], list[tuple[str, str, _Shard, dict]]]:
    """Everything the merge will copy, as (scene, subfolder, shard, manifest entry) in the
    plan's order; MergeRefused with every problem found."""
    shards, problems = read_shards(folders)
    if problems or not shards:
        raise MergeRefused(problems or ["no shard folders given"])
    problems = check_shards(shards)
    if problems:
        raise MergeRefused(problems)
    for s in shards:
        try:
            s.manifest = read_json(s.folder / MANIFEST, symlinks=False).get("scenes", {}) if s.built else {}
        except ValueError as exc:
            problems.append(f"{(s.folder / MANIFEST).as_posix()}: {exc}")
        if not isinstance(s.manifest, dict):
            problems.append(f"{(s.folder / MANIFEST).as_posix()}: its scenes are not a mapping")
    if problems:
        raise MergeRefused(problems)
    by_index = {s.index: s for s in shards}
    todo = []
    for scene, sub, k in shards[0].plan:
        entry, why = _outputs_of(by_index[k], scene, sub)
        if not why:
            why = _inputs_differ(scene, entry)
        if why:
            problems.append(why)
        else:
            todo.append((scene, sub, by_index[k], entry))
    if problems:
        raise MergeRefused(problems if len(problems) <= 10 else [*problems[:10], f"... and {len(problems) - 10} more"])
    return shards, todo


def merge_shards(folders: list[Path], out: Path) -> list[SceneResult]:
    """Merge the shard folders into `out` (see the module's docstring); the results, one per
    scene in the plan's order, as a build of the whole list returns them."""
    from .pipeline import write_outputs

    target = out.resolve()
    for folder in folders:
        if folder.resolve() == target:
            raise MergeRefused([f"-o {out.as_posix()} is the shard folder {folder.as_posix()}; merge into another folder"])
    shards, todo = plan_merge(folders)
    results = []
    for scene, sub, s, entry in todo:
        files = {}
        for name, sha in sorted(entry["outputs"].items()):
            data = (s.folder / sub / name).read_bytes()
            if sha256(data) != sha:  # changed since it was checked
                raise MergeRefused([f"{scene}: {(s.folder / sub / name).as_posix()} changed during the merge"])
            files[name] = data
        write_outputs(out / sub, files)
        kept = {k: entry[k] for k in ("inputs", "outputs", "settings")}
        results.append(SceneResult(scene, sub, "built", 0, written=sorted(files), entry=kept))
    if results:
        _write_manifest(out, results, shards[0].settings)
    history = read_timings(out / TIMINGS)
    for scene, _, s, _ in todo:
        seconds = s.built[scene].get("seconds")
        if isinstance(seconds, (int, float)) and not isinstance(seconds, bool) and seconds >= 0:
            history[scene] = float(seconds)
    write_outputs(out, {TIMINGS: timings_text(history)})
    return results


def shard_folders(args: list[str]) -> list[Path]:
    """The folders named, each once, in the order given (globs are the shell's)."""
    seen: set[str] = set()
    found = []
    for a in args:
        key = os.path.normpath(a)
        if key not in seen:
            seen.add(key)
            found.append(Path(a))
    return found
