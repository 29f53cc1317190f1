"""`papercut watch`: rebuild a scene whenever it or a file it reads is saved.

Errors print in the `file:line:col` form editors' problem matchers read; a PNG preview is kept
up to date beside the outputs. Polling (a few stat calls a tick) keeps it portable and cheap.
"""

from __future__ import annotations

import os
import time
from collections.abc import Callable
from pathlib import Path


def signature(paths: list[Path]) -> tuple:
    """(path, mtime, size) of each file, None for one that is gone: what a save changes."""
    sig = []
    for p in paths:
        try:
            st = p.stat()
            sig.append((str(p), st.st_mtime_ns, st.st_size))
        except OSError:
            sig.append((str(p), None, None))
    return tuple(sig)


def watch(
    scene: Path,
    out: Path,
    build_once: Callable[[Path, Path], tuple[int, list[str]]],
    interval: float = 0.3,
    max_builds: int | None = None,
) -> int:
    """Poll; on a change call build_once(scene, out) -> (exit code, input files read)."""
    inputs: list[Path] = [scene]
    last = None
    builds = 0
    try:
        while max_builds is None or builds < max_builds:
            sig = signature(inputs)
            if sig != last:
                code, read = build_once(scene, out)
                builds += 1
                if read:
                    inputs = [
                        scene,
                        *(scene.parent / r for r in read if (scene.parent / r) != scene),
                    ]
                # what the build started from, so that a save made while it ran is seen on the
                # next tick; a file first read by this build is taken as it is now
                before = {entry[0]: entry for entry in sig}
                last = tuple(before.get(entry[0], entry) for entry in signature(inputs))
            time.sleep(interval)
    except KeyboardInterrupt:
        pass
    return 0


def build_with_preview(
    scene: Path, out: Path, cache=None, allow_dirs=()
) -> tuple[int, list[str], list, str]:
    """One build for watch: (exit code, inputs read, diagnostics, summary line)."""
    from .errors import PapercutError
    from .pipeline import compile_scene, write_outputs

    try:
        build = compile_scene(scene, allow_dirs, None, None, cache)
        from .emit import Job, curve_tolerance
        from .emit.png import emit as png

        sheet = (build.loaded.scene.sheet.width, build.loaded.scene.sheet.height)
        s = build.loaded.scene
        job = Job(
            s.name,
            build.region,
            build.plan,
            sheet,
            s.machine,
            curve_tolerance=curve_tolerance(s.tolerance),
        )
        files = {**build.files, scene.stem + ".png": png(job)}
        write_outputs(out, files)
    except PapercutError as exc:
        return exc.exit_code, [], list(exc.diagnostics), f"{scene}: failed"
    holes = len(build.region.polygon.interiors)
    return (
        0,
        sorted(build.inputs),
        list(build.warnings),
        f"{scene}: built, {holes} holes -> {out}{os.sep}",
    )
