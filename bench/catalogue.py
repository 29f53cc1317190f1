"""Catalogue benchmark: a cold build of every example scene, a warm rebuild with nothing
changed (target: under 1 s for 20 scenes), and a rebuild after touching one node, each timed
as a user runs it (`papercut build`, in a copy of scenes/ with a fresh cache and out folder).

    python bench/catalogue.py [-j 2]
"""

from __future__ import annotations

import argparse
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent


def build(scenes: Path, out: Path, cache: Path, jobs: int) -> float:
    t = time.perf_counter()
    cmd = [sys.executable, "-m", "papercut_compiler", "build", str(scenes), "-o", str(out), "--cache", str(cache)]
    result = subprocess.run([*cmd, "-j", str(jobs), "-q"], capture_output=True, text=True)
    elapsed = time.perf_counter() - t
    if result.returncode not in (0, 1):
        sys.exit(f"build failed ({result.returncode}):\n{result.stderr[-2000:]}")
    return elapsed


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("-j", "--jobs", type=int, default=2)
    args = ap.parse_args()
    with tempfile.TemporaryDirectory() as d:
        tmp = Path(d)
        scenes, out, cache = tmp / "scenes", tmp / "out", tmp / "cache"
        shutil.copytree(ROOT / "scenes", scenes)
        shutil.copytree(ROOT / "schemas", tmp / "schemas")
        count = len(list(scenes.rglob("*.yaml")))
        cold = build(scenes, out, cache, args.jobs)
        warm = build(scenes, out, cache, args.jobs)
        # touch one node: the portrait's frame, not its photograph (whose leaf is the costly one)
        target = scenes / "portrait.yaml"
        frame = "border: {kind: frame, border: 6, corner_radius: 4}"
        target.write_text(target.read_text().replace(frame, frame.replace("4}", "5}")))
        touched = build(scenes, out, cache, args.jobs)
        # the same kind of edit, rebuilt with an empty node cache (the manifest still skips the
        # other scenes): what the node cache saves
        target.write_text(target.read_text().replace(frame.replace("4}", "5}"), frame.replace("4}", "6}")))
        shutil.rmtree(cache)
        uncached = build(scenes, out, cache, args.jobs)
    print(f"{count} scenes, -j {args.jobs}")
    print(f"  cold build                         {cold:8.2f} s")
    print(f"  warm rebuild, nothing changed      {warm:8.2f} s   ({cold / warm:.0f}x faster than cold; target < 1 s)")
    print(f"  rebuild after touching one node    {touched:8.2f} s   ({cold / touched:.1f}x faster than cold)")
    print(f"  the same, with an empty node cache {uncached:8.2f} s   ({uncached / touched:.1f}x the cached rebuild)")


if __name__ == "__main__":
    main()
