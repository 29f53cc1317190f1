"""Building many scenes: in parallel, through the node cache, with a manifest of what was made.

The manifest (OUT/manifest.json) records, for every scene, the sha256 of each input it read
and of each output it wrote, and the versions that made them. A scene whose inputs, outputs
and versions all still match is up to date and is not even parsed: a warm rebuild of a whole
catalogue costs a few hashes. `check` mode says what is out of date and writes nothing.
"""

from __future__ import annotations

import json
import os
from collections.abc import Callable
from concurrent.futures import ProcessPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

from .cache import DEFAULT_MAX_BYTES, file_sha256

MANIFEST = "manifest.json"


@dataclass(frozen=True)
class BuildOptions:
    out: Path
    jobs: int = 1
    cache_dir: Path | None = None
    cache_max: int = DEFAULT_MAX_BYTES
    formats: tuple[str, ...] | None = None
    allow_dirs: tuple[str, ...] = ()
    check: bool = False
    force: bool = False
    warn: tuple[str, ...] = ()  # manufacturability rules reported as warnings


@dataclass
class SceneResult:
    scene: str  # the scene file as the user named it
    sub: str  # output subfolder, relative to OUT
    status: str  # built, up to date, failed, stale
    code: int = 0
    diagnostics: list = field(default_factory=list)  # errors when failed, warnings when built
    written: list = field(default_factory=list)
    entry: dict | None = None  # the manifest entry
    reason: str = ""


def _stale_reason(spec: tuple[Path, Path], entry: dict | None, out: Path, want: dict) -> str:
    """Why a scene must be rebuilt, or '' when it is up to date."""
    scene, sub = spec
    if entry is None:
        return "not built before"
    if entry.get("settings") != want:
        return "build settings changed"
    for rel, sha in sorted(entry["inputs"].items()):
        if file_sha256(str(scene.parent / rel)) != sha:
            return f"input {rel} changed"
    for name, sha in sorted(entry["outputs"].items()):
        if file_sha256(str(out / sub / name)) != sha:
            return f"output {name} missing or changed"
    return ""


def _settings(options: BuildOptions) -> dict:
    from .keys import versions

    return {
        "versions": versions(),
        "formats": list(options.formats) if options.formats else None,
        "allow_dirs": sorted(options.allow_dirs),
        "warn": sorted(options.warn),
    }


def _build_one(scene: str, sub: str, options: BuildOptions) -> SceneResult:
    """Compile and write one scene (in a worker process when building in parallel)."""
    from .cache import NodeCache
    from .emit.report import sha256
    from .errors import PapercutError
    from .pipeline import compile_scene, write_outputs

    cache = NodeCache(options.cache_dir, options.cache_max) if options.cache_dir else None
    try:
        build = compile_scene(scene, options.allow_dirs, None, options.formats, cache, options.warn)
        written = write_outputs(options.out / sub, build.files)
    except PapercutError as exc:
        return SceneResult(scene, sub, "failed", exc.exit_code, list(exc.diagnostics))
    entry = {
        "inputs": dict(sorted(build.inputs.items())),
        "outputs": {name: sha256(data) for name, data in sorted(build.files.items())},
        "settings": _settings(options),
    }
    return SceneResult(scene, sub, "built", 0, list(build.warnings), [p.name for p in written], entry)


def _read_manifest(out: Path) -> dict:
    try:
        data = json.loads((out / MANIFEST).read_text())
        return data if data.get("format") == 1 else {"format": 1, "scenes": {}}
    except (OSError, ValueError):
        return {"format": 1, "scenes": {}}


def _write_manifest(out: Path, results: list[SceneResult]) -> None:
    """Merge this run's entries into the manifest, under a lock (shards may share a folder).
    A run that built nothing leaves the folder as it was."""
    import fcntl

    from .pipeline import write_outputs

    if not any(r.entry is not None for r in results):
        return
    out.mkdir(parents=True, exist_ok=True)
    # the lock lives in the temporary folder, keyed by the output folder, so that outputs
    # hold only outputs
    import hashlib
    import tempfile

    key = hashlib.sha256(str(out.resolve()).encode()).hexdigest()[:16]
    with open(Path(tempfile.gettempdir()) / f"papercut-manifest-{key}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        manifest = _read_manifest(out)
        scenes = manifest["scenes"]
        for r in results:
            key = scene_key(Path(r.scene), out)
            if r.entry is not None:  # a failed scene keeps its entry: its inputs show it stale
                scenes[key] = {"out": r.sub, **r.entry}
        manifest["scenes"] = dict(sorted(scenes.items()))
        text = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
        write_outputs(out, {MANIFEST: text.encode()})


def scene_key(scene: Path, out: Path) -> str:
    """How the manifest names a scene: relative to the output folder, so no absolute path
    is written and a checkout can move."""
    return Path(os.path.relpath(scene.resolve(), out.resolve())).as_posix()


def shard(specs: list, index: int, count: int) -> list:
    """The `index`-th of `count` shards (1-based), by position in the sorted list."""
    return [s for i, s in enumerate(specs) if i % count == index - 1]


def build_scenes(
    specs: list[tuple[Path, Path]], options: BuildOptions, progress: Callable[[SceneResult, int, int], None] | None = None
) -> list[SceneResult]:
    """Build (or, with options.check, only examine) every scene; results in the given order."""
    out = options.out
    manifest = _read_manifest(out)["scenes"]
    want = None
    results: dict[int, SceneResult] = {}
    todo: list[int] = []
    for i, (scene, sub) in enumerate(specs):
        key = scene_key(scene, out)
        entry = manifest.get(key)
        if options.force and not options.check:
            reason = "forced"
        else:
            if want is None:
                want = _settings(options)
            reason = _stale_reason((scene, sub), entry, out, want)
        if not reason:
            results[i] = SceneResult(scene.as_posix(), sub.as_posix(), "up to date", entry=entry)
        elif options.check:
            results[i] = SceneResult(scene.as_posix(), sub.as_posix(), "stale", 1, reason=reason)
        else:
            todo.append(i)
    done = 0
    for i in sorted(results):
        done += 1
        if progress:
            progress(results[i], done, len(specs))

    def finish(i: int, result: SceneResult) -> None:
        nonlocal done
        results[i] = result
        done += 1
        if progress:
            progress(result, done, len(specs))

    if options.jobs > 1 and len(todo) > 1:
        with ProcessPoolExecutor(max_workers=min(options.jobs, len(todo))) as pool:
            futures = {
                pool.submit(_build_one, specs[i][0].as_posix(), specs[i][1].as_posix(), options): i for i in todo
            }
            from concurrent.futures import as_completed

            for f in as_completed(futures):
                finish(futures[f], f.result())
    else:
        for i in todo:
            finish(i, _build_one(specs[i][0].as_posix(), specs[i][1].as_posix(), options))
    ordered = [results[i] for i in range(len(specs))]
    if not options.check and todo:
        _write_manifest(out, [ordered[i] for i in todo])
        if options.cache_dir:
            from .cache import NodeCache

            NodeCache(options.cache_dir, options.cache_max).prune()
    return ordered

