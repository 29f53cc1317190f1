"""Building many scenes: in parallel, through the node cache, with a manifest of what was made.

The manifest (OUT/manifest.json) records, for every scene, the sha256 of each input it read
and of each output it wrote, and the versions that made them. A scene whose inputs, outputs
and versions all still match is up to date and is not even parsed: a warm rebuild of a whole
catalogue costs a few hashes. `check` mode says what is out of date and writes nothing.

Every scene gets its verdict: an internal error in one scene (even one that kills its worker
process) is that scene's exit 3, and the others still build. A scene that fails has the outputs
of its last good build removed and its manifest entry marked failed, so that no cut file is
ever taken for the output of the scene as it is now (`papercut send` checks the manifest).
"""

from __future__ import annotations

import errno
import json
import os
import sys
from collections.abc import Callable
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING

from .cache.local import DEFAULT_MAX_BYTES, file_sha256

if TYPE_CHECKING:
    from .cache.remote import RemoteSpec
    from .shards import Split

MANIFEST = "manifest.json"


@dataclass(frozen=True)
class BuildOptions:
    out: Path
    jobs: int = 1
    cache_dir: Path | None = None
    cache_max: int = DEFAULT_MAX_BYTES
    cache_remote: RemoteSpec | None = None  # a shared store behind the folder cache_dir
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
    traceback: str = ""  # an internal error's, printed once by the caller
    seconds: float | None = None  # CPU seconds of its build (kept in shard records, not here)
    printed_warnings: int = 0  # warning lines its build printed itself (_printed_warnings)


def _stale_reason(spec: tuple[Path, Path], entry: dict | None, out: Path, want: dict) -> str:
    """Why a scene must be rebuilt, or '' when it is up to date."""
    scene, sub = spec
    if entry is None:
        return "not built before"
    if entry.get("failed"):
        return f"its last build failed with exit {entry['failed']}"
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


def _refuse_reserved_names(scene: str, sub: str, files: dict) -> None:
    """SceneError if a design's output would overwrite the build's own records at the top of
    the output folder (`manifest.json`, its timings and shard records): a scene file named
    `manifest.yaml` there."""
    import re

    from .errors import Diagnostic, Position, SceneError

    if sub not in ("", "."):
        return
    clash = sorted(n for n in files if re.fullmatch(r"manifest(\..*)?\.json", n))
    if clash:
        raise SceneError([Diagnostic(Position(scene, 1, 1), (
            f"this scene's output '{clash[0]}' is the name of the build's own manifest in the "
            "output folder; rename the scene file (its outputs are named after it)"
        ))])


def _build_one(scene: str, sub: str, options: BuildOptions) -> SceneResult:
    """Compile and write one scene (in a worker process when building in parallel). Any
    exception but an interrupt is this scene's verdict, not the batch's."""
    import time
    import traceback

    from .emit.report import sha256
    from .errors import PapercutError
    from .pipeline import compile_scene, write_outputs

    _warm_imports()  # once per process, so that the first scene's time is its own
    cache = None
    if options.cache_dir:
        from .cache import open_cache

        cache = open_cache(options.cache_dir, options.cache_max, options.cache_remote)
    start = time.process_time()
    printed = _printed_warnings()
    try:
        build = compile_scene(scene, options.allow_dirs, None, options.formats, cache, options.warn)
        _refuse_reserved_names(scene, sub, build.files)
        written = write_outputs(options.out / sub, build.files)
    except PapercutError as exc:
        failed = SceneResult(scene, sub, "failed", exc.exit_code, list(exc.diagnostics))
        failed.seconds = time.process_time() - start
        failed.printed_warnings = _printed_warnings() - printed
        return failed
    except Exception:  # noqa: BLE001 - a bug, reported as this scene's exit 3
        return SceneResult(scene, sub, "failed", EXIT_BUG, traceback=traceback.format_exc())
    seconds = time.process_time() - start
    entry = {
        "inputs": dict(sorted(build.inputs.items())),
        "outputs": {name: sha256(data) for name, data in sorted(build.files.items())},
        "settings": _settings(options),
    }
    built = SceneResult(scene, sub, "built", 0, list(build.warnings), [p.name for p in written], entry)
    built.seconds = seconds
    built.printed_warnings = _printed_warnings() - printed
    return built


def _printed_warnings() -> int:
    """How many warnings this process has printed outside any scene's diagnostics: the
    connectivity kernel's absence (image/connect.py says it once per process, in whichever
    worker first connects an image), so that the build's summary counts it."""
    connect = sys.modules.get("papercut_compiler.image.connect")  # not imported: it loads numpy
    return connect.warnings_printed() if connect is not None else 0


_WARM = (
    "numpy", "shapely", "reportlab.pdfgen.canvas",
    "papercut_compiler.precheck", "papercut_compiler.plan", "papercut_compiler.curves",
    "papercut_compiler.manufacture.stage", "papercut_compiler.evaluate",
)
"""What every build imports: imported before a scene's clock starts, so that the first scene
a worker builds is not charged the process's imports (the image libraries, cv2 and skimage,
are left to the photographs that need them)."""


def _warm_imports() -> None:
    """Import _WARM and build the scene model's validators (a no-op once done: every build
    imports these and validates a scene anyway)."""
    import importlib

    for name in _WARM:
        try:
            importlib.import_module(name)
        except ImportError:  # pragma: no cover - all are dependencies
            pass
    from .schema.scene import scene_model

    model = scene_model()
    if not model.__pydantic_complete__:  # built lazily (defer_build) by the first validation
        model.model_rebuild()


def _warm_parent() -> None:
    """Warm this process before it forks the workers, which then start with what it
    imported and built instead of each paying for it (about a second of CPU each). Only
    when workers are forked: a spawned worker starts afresh whatever the parent did."""
    import multiprocessing

    if multiprocessing.get_start_method() == "fork":
        _warm_imports()


EXIT_BUG = 3


def _crashed(scene: str, sub: str, exc: BaseException) -> SceneResult:
    """The verdict of a scene whose worker process died (killed, out of memory, a crash in C)."""
    text = f"the worker process building {scene} stopped: {type(exc).__name__}: {exc}\n"
    return SceneResult(scene, sub, "failed", EXIT_BUG, traceback=text)


def _read_manifest(out: Path) -> dict:
    """The manifest in `out`; an empty one when there is none or it is not a format 1 manifest
    (unreadable, not JSON, or not an object whose scenes are entries: the folder is rebuilt)."""
    try:
        data = json.loads((out / MANIFEST).read_text())
    except (OSError, ValueError):
        data = None
    scenes = data.get("scenes") if isinstance(data, dict) and data.get("format") == 1 else None
    if not isinstance(scenes, dict) or not all(_is_entry(e) for e in scenes.values()):
        return {"format": 1, "scenes": {}}
    return data


def _is_entry(entry: object) -> bool:
    """Whether `entry` has the shape of a scene's manifest entry, as far as a build reads it:
    `inputs` and `outputs` objects of file names to digests, `out` (if any) a folder name."""
    if not isinstance(entry, dict) or not isinstance(entry.get("out", ""), str):
        return False
    files = [entry.get("inputs"), entry.get("outputs")]
    return all(
        isinstance(f, dict) and all(isinstance(k, str) and isinstance(v, str) for k, v in f.items())
        for f in files
    )


def _write_manifest(out: Path, results: list[SceneResult], settings: dict) -> None:
    """Merge this run's entries into the manifest, under a lock (shards may share a folder).
    A failed scene's outputs from its last good build are removed (those that still hold what
    that build wrote) and its entry says it failed; a built scene's outputs that it no longer
    makes are removed likewise. A scene that failed and was never built leaves no trace: a run
    of only those leaves the folder as it was."""
    from .pipeline import write_outputs

    known = _read_manifest(out)["scenes"]
    if not any(r.entry is not None or scene_key(Path(r.scene), out) in known for r in results):
        return  # only scenes that failed and were never built: nothing to record or remove
    out.mkdir(parents=True, exist_ok=True)
    with manifest_lock(out):
        manifest = _read_manifest(out)
        scenes = manifest["scenes"]
        for r in results:
            key = scene_key(Path(r.scene), out)
            old = scenes.get(key)
            if old is not None:
                same = r.entry is not None and old.get("out", r.sub) == r.sub
                keep = r.entry["outputs"] if same else {}
                _remove_outputs(out / old.get("out", r.sub), old.get("outputs", {}), keep)
            if r.entry is not None:
                scenes[key] = {"out": r.sub, **r.entry}
            elif old is not None:
                scenes[key] = {"out": r.sub, "failed": r.code, "inputs": {}, "outputs": {}, "settings": settings}
        manifest["scenes"] = dict(sorted(scenes.items()))
        text = json.dumps(manifest, indent=2, sort_keys=True) + "\n"
        write_outputs(out, {MANIFEST: text.encode()})


def _remove_outputs(folder: Path, recorded: dict, keep: dict) -> None:
    """Remove the files of `recorded` (name -> sha256) not in `keep` whose bytes are still the
    recorded ones; a file someone changed since is theirs and is left alone."""
    for name, sha in sorted(recorded.items()):
        path = folder / name
        if name not in keep and not path.is_symlink() and file_sha256(str(path)) == sha:
            try:
                path.unlink()
            except OSError:
                pass


def _lock_dir(out: Path) -> Path:
    """A folder for lock files that only this user can write: the runtime folder
    ($XDG_RUNTIME_DIR), else the user's cache folder, else the output folder itself."""
    import stat

    candidates = []
    if os.environ.get("XDG_RUNTIME_DIR"):
        candidates.append(Path(os.environ["XDG_RUNTIME_DIR"]) / "papercut_compiler")
    cache_home = os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache")
    candidates.append(Path(cache_home) / "papercut_compiler" / "locks")
    for d in candidates:
        try:
            d.mkdir(mode=0o700, parents=True, exist_ok=True)
            st = os.lstat(d)
        except OSError:
            continue
        mine = not hasattr(os, "geteuid") or st.st_uid == os.geteuid()
        if stat.S_ISDIR(st.st_mode) and mine and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH):
            return d
    return out


class manifest_lock:  # noqa: N801 - used as a `with` statement, like open()
    """An exclusive lock on the manifest of `out`, between processes. The lock file lives in a
    folder only this user can write, is named by the output folder, and is opened without
    following a symlink and without truncation: nothing planted there can be written through."""

    def __init__(self, out: Path):
        import hashlib

        key = hashlib.sha256(str(out.resolve()).encode()).hexdigest()[:16]
        folder = _lock_dir(out)
        self.path = folder / (f"manifest-{key}.lock" if folder != out else ".manifest.lock")
        self.fd = -1

    def __enter__(self) -> manifest_lock:
        import fcntl
        import stat

        flags = os.O_RDWR | os.O_CREAT | getattr(os, "O_NOFOLLOW", 0) | getattr(os, "O_CLOEXEC", 0)
        try:
            self.fd = os.open(self.path, flags, 0o600)
        except OSError as exc:
            if exc.errno != errno.ELOOP:
                raise
            os.unlink(self.path)  # a symlink in our own folder: the link goes, not its target
            self.fd = os.open(self.path, flags, 0o600)
        if not stat.S_ISREG(os.fstat(self.fd).st_mode):
            os.close(self.fd)
            raise OSError(f"{self.path} is not a regular file")
        fcntl.flock(self.fd, fcntl.LOCK_EX)
        return self

    def __exit__(self, *exc) -> None:
        os.close(self.fd)  # closing releases the lock


def scene_key(scene: Path, out: Path) -> str:
    """How the manifest names a scene: relative to the output folder, so no absolute path
    is written and a checkout can move."""
    return Path(os.path.relpath(scene.resolve(), out.resolve())).as_posix()


def split_specs(specs: list, count: int, seconds: dict[str, float] | None = None) -> Split:
    """The `shards.Split` of `specs` (scene, subfolder) pairs into `count` shards: balanced by
    the CPU seconds of `seconds` (scene id -> seconds, see shards.py), and without history by
    position (scene i goes to shard i mod count + 1)."""
    from .shards import scene_id, split

    names = [scene_id(Path(s[0])) if isinstance(s, tuple) else str(s) for s in specs]
    return split(names, count, seconds)


def shard(specs: list, index: int, count: int, seconds: dict[str, float] | None = None) -> list:
    """The `index`-th of `count` shards (1-based) of `specs`, in their order (`split_specs`)."""
    return in_shard(specs, index, split_specs(specs, count, seconds))


def in_shard(specs: list, index: int, planned: Split) -> list:
    """Those of `specs` the Split `planned` (of these specs) gives to shard `index`."""
    return [s for s, k in zip(specs, planned.shards, strict=True) if k == index]


def write_shard_record(
    specs: list[tuple[Path, Path]],
    index: int,
    planned: Split,
    results: list[SceneResult],
    options: BuildOptions,
) -> bool:
    """Write OUT/manifest.shard-INDEX-of-COUNT.json for a shard build of the whole list
    `specs`, whose `split_specs` is `planned` (see shards.py). Not written when the build left
    no output folder (every scene of the shard failed, never built before), so a failed shard
    adds nothing; the merge then says which scenes are missing. True when written."""
    from .pipeline import write_outputs
    from .shards import record, record_name, rounded

    out = options.out
    if results and not out.is_dir():
        return False
    rows = [
        {"scene": n, "out": sub.as_posix(), "shard": k}
        for n, (_, sub), k in zip(planned.names, specs, planned.shards, strict=True)
    ]
    ids = {scene.as_posix(): n for (scene, _), n in zip(specs, planned.names, strict=True)}
    built = {}
    for r in results:
        if r.entry is None:  # failed: a built or up-to-date scene carries its manifest entry
            continue
        key = scene_key(Path(r.scene), out)
        name = ids[r.scene]
        took = r.seconds if r.seconds is not None else planned.seconds.get(name)
        built[name] = {"key": key, **({"seconds": rounded(took)} if took is not None else {})}
    text = record(index, planned.count, _settings(options), rows, built)
    write_outputs(out, {record_name(index, planned.count): text})
    return True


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
        _build_parallel(specs, todo, options, finish)
    else:
        for i in todo:
            finish(i, _build_one(specs[i][0].as_posix(), specs[i][1].as_posix(), options))
    ordered = [results[i] for i in range(len(specs))]
    if not options.check and todo:
        _write_manifest(out, [ordered[i] for i in todo], want or _settings(options))
        if options.cache_dir:
            from .cache import NodeCache

            NodeCache(options.cache_dir, options.cache_max).prune()
    return ordered


def _build_parallel(specs: list, todo: list[int], options: BuildOptions, finish) -> None:
    """Build the scenes `todo` in worker processes. When a worker dies, the pool is broken
    and every scene it had not finished is built again, each in a process of its own, so that
    only the scene that kills its worker fails with it."""
    # imported here: a build of one scene needs no process pool (about 25 ms of start-up)
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool

    def names(i: int) -> tuple[str, str]:
        return specs[i][0].as_posix(), specs[i][1].as_posix()

    again: list[int] = []
    _warm_parent()
    with ProcessPoolExecutor(max_workers=min(options.jobs, len(todo))) as pool:
        futures = {pool.submit(_build_one, *names(i), options): i for i in todo}
        for f in as_completed(futures):
            try:
                result = f.result()
            except BrokenProcessPool:
                again.append(futures[f])
                continue
            except Exception as exc:  # noqa: BLE001 - the result could not be returned
                result = _crashed(*names(futures[f]), exc)
            finish(futures[f], result)
    for i in sorted(again):
        with ProcessPoolExecutor(max_workers=1) as alone:
            try:
                result = alone.submit(_build_one, *names(i), options).result()
            except Exception as exc:  # noqa: BLE001 - this scene's worker died
                result = _crashed(*names(i), exc)
        finish(i, result)
