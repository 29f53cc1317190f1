"""Whether a job file is the current output of its scene, by the manifest `papercut build`
wrote beside it (OUT/manifest.json, see batch.py).

A cut file left from an older build looks like any other; streaming it cuts a design that is
no longer the scene. The manifest that governs a job is the one in the job's folder, or the
nearest one above it with a scene whose outputs go to the job's folder. It must list the job
with the job's sha256, and the inputs of the scene that made it (when that scene is there to
look at) must be unchanged. A job no manifest governs (written by hand, or copied away from
its build) is not checked: there is nothing to check it against.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..cache.local import file_sha256
from ..emit.report import sha256

MANIFEST = "manifest.json"


def stale_reason(job_path: str | Path, data: bytes) -> str:
    """Why the job `data` (read from `job_path`) is not the current output of its scene, in
    one line; '' when it is, or when no manifest governs it."""
    job = Path(job_path).absolute()
    for folder in (job.parent, *job.parent.parents):
        manifest = folder / MANIFEST
        if not manifest.is_file():
            continue
        try:
            scenes = json.loads(manifest.read_text(encoding="utf-8"))["scenes"]
            rel = job.parent.relative_to(folder).as_posix()
            mine = {k: e for k, e in scenes.items() if Path(e.get("out", ".")).as_posix() == rel}
        except (OSError, ValueError, KeyError, TypeError, AttributeError):
            if folder == job.parent:
                return f"the manifest beside it ({manifest}) cannot be read"
            continue
        if not mine and folder != job.parent:
            continue
        return _reason(job, data, folder, mine, manifest)
    return ""


def _reason(job: Path, data: bytes, folder: Path, entries: dict, manifest: Path) -> str:
    sha = sha256(data)
    for scene, entry in sorted(entries.items()):
        recorded = entry.get("outputs", {}).get(job.name)
        if recorded is None:
            continue
        if recorded != sha:
            return f"it is not what the last build of {scene} wrote (its sha256 differs from the manifest's)"
        source = folder / scene
        if source.is_file():
            for rel, want in sorted(entry.get("inputs", {}).items()):
                if file_sha256(str(source.parent / rel)) != want:
                    return f"it is out of date: {rel} changed since {scene} was built"
        return ""
    failed = sorted(k for k, e in entries.items() if e.get("failed"))
    why = f"; the last build of {failed[0]} failed" if failed else ""
    return f"{manifest} does not list it as the output of a scene{why}"
