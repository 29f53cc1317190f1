"""Catalogue at scale: N scenes (default 500) generated as variations of the example scenes,
built as CI builds them, with three figures:

1. a cold build (empty caches) that fills a remote node cache: moto's S3 server on the
   loopback (`--cache s3://...`), or a local folder with `--no-s3` or without moto;
2. a warm build into a fresh output folder with a fresh local cache level, served by the
   remote alone (`--cache-mode read`): wall time against the cold build (target: 10x faster),
   and its outputs compared byte for byte with the cold build's;
3. the shard balance: the CPU seconds of each of 4 shards, split by count and by the cold
   build's times (longest first), as the slowest shard against the mean (target: within 25%).
   With `--shard-builds` the 4 balanced shards are also built for real (cold, no cache): their
   own measured seconds are the loads, then `papercut catalogue` merges them and the merged
   folder is compared byte for byte with the cold build's.

Variations: the tolerance gets a little finer (which changes every node's cache key, so no two
variants share a node), seeds move on, and the photograph scenes take their picture in turn
from scikit-image's sample photographs. A variant that fails (a seed that makes a design fall
apart) is counted and removed after the cold build, so the later builds have the same scenes.

    python bench/catalogue_scale.py [--scenes 500] [-j 2] [--shards 4] [--shard-builds] [--keep DIR]
"""

from __future__ import annotations

import argparse
import json
import os
import re
import shutil
import socket
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

PHOTOS = ("astronaut", "camera", "chelsea", "coffee", "coins", "moon", "rocket", "clock", "immunohistochemistry", "cat")
_TOLERANCE = re.compile(r"^tolerance: .*$", re.M)
_VERSION = re.compile(r"^version: 1$", re.M)
_SEED = re.compile(r"\bseed: (\d+)")
_SRC = re.compile(r"src: images/[\w.-]+")
_NAME = re.compile(r"^name: (.*)$", re.M)


def write_photos(images: Path) -> list[str]:
    """scikit-image's sample photographs as PNGs in `images`; their file names."""
    import numpy as np
    import skimage.data
    from PIL import Image

    names = []
    for name in PHOTOS:
        try:
            pixels = np.asarray(getattr(skimage.data, name)())
        except Exception:  # noqa: BLE001 - a photograph this scikit-image lacks is skipped
            continue
        Image.fromarray(pixels).save(images / f"sk_{name}.png")
        names.append(f"sk_{name}.png")
    return names


def generate(dest: Path, count: int) -> list[Path]:
    """`count` scenes in `dest`: the example scenes in turn, the k-th round of each varied."""
    shutil.copytree(ROOT / "scenes" / "images", dest / "images")
    for extra in ("fonts", "motifs"):
        if (ROOT / "scenes" / extra).is_dir():
            shutil.copytree(ROOT / "scenes" / extra, dest / extra)
    photos = write_photos(dest / "images")
    bases = sorted(p for p in (ROOT / "scenes").rglob("*.yaml") if "previews" not in p.parts)
    made = []
    for i in range(count):
        base = bases[i % len(bases)]
        k = i // len(bases)
        text = base.read_text(encoding="utf-8")
        if k:
            text = vary(text, k, photos[(i + k) % len(photos)] if photos else None)
        rel = base.relative_to(ROOT / "scenes")
        target = dest / rel.parent / f"{rel.stem}_v{k:03}.yaml"
        target.parent.mkdir(parents=True, exist_ok=True)
        target.write_text(text, encoding="utf-8")
        made.append(target)
    return made


def vary(text: str, k: int, photo: str | None) -> str:
    """The k-th variation of a scene: its tolerance a little finer (every node's cache key
    changes with it, so no two variants share a node, while the design stays the same),
    seeds moved on by k, the photograph `photo` in place of any other, the name marked."""
    tolerance = f"tolerance: {max(0.005, 0.02 - 0.0005 * k):.4f}mm"
    if _TOLERANCE.search(text):
        text = _TOLERANCE.sub(tolerance, text, count=1)
    else:
        text = _VERSION.sub(lambda m: f"{m[0]}\n{tolerance}", text, count=1)
    text = _SEED.sub(lambda m: f"seed: {int(m[1]) + k}", text)
    if photo:
        text = _SRC.sub(f"src: images/{photo}", text)
    return _NAME.sub(lambda m: f"name: {m[1].strip()} v{k}", text, count=1)


class S3:
    """moto's S3 server on a free loopback port, with a bucket; the environment to reach it."""

    def __init__(self, tmp: Path):
        import logging

        from moto.server import ThreadedMotoServer

        logging.getLogger("werkzeug").setLevel(logging.ERROR)  # a line per request otherwise

        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            port = s.getsockname()[1]
        self.server = ThreadedMotoServer(ip_address="127.0.0.1", port=port, verbose=False)
        self.server.start()
        self.env = {
            "AWS_ENDPOINT_URL": f"http://127.0.0.1:{port}",
            "AWS_ACCESS_KEY_ID": "bench",
            "AWS_SECRET_ACCESS_KEY": "bench-secret",
            "AWS_DEFAULT_REGION": "us-east-1",
            "AWS_CONFIG_FILE": str(tmp / "no-aws-config"),
            "AWS_SHARED_CREDENTIALS_FILE": str(tmp / "no-aws-credentials"),
            "AWS_EC2_METADATA_DISABLED": "true",
        }
        saved = {k: os.environ.get(k) for k in self.env}
        os.environ.update(self.env)
        try:
            import boto3

            boto3.client("s3").create_bucket(Bucket="bench")
        finally:
            for k, v in saved.items():
                if v is None:
                    os.environ.pop(k, None)
                else:
                    os.environ[k] = v
        self.url = "s3://bench/papercut"

    def stop(self) -> None:
        self.server.stop()


LAST_CPU = [0.0]
"""The CPU seconds of the last `papercut` run, its worker processes included (on a shared
machine the wall time also counts the others' work)."""


def papercut(tmp: Path, env: dict, *args: str) -> tuple[float, subprocess.CompletedProcess]:
    """Run the CLI from `tmp` (scene names relative to it, as CI runs from its checkout)."""
    import resource

    full = {**os.environ, **env, "PYTHONPATH": str(ROOT)}
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "papercut_compiler", *args], cwd=tmp, env=full, capture_output=True, text=True)
    elapsed = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    LAST_CPU[0] = (after.ru_utime + after.ru_stime) - (before.ru_utime + before.ru_stime)
    if result.returncode not in (0, 1, 2):  # a variant that fails is its scene's error, dropped
        sys.exit(f"papercut {' '.join(args)} failed ({result.returncode}):\n{result.stderr[-3000:]}")
    return elapsed, result


def files_of(folder: Path, skip: tuple[str, ...] = ()) -> dict[str, bytes]:
    return {
        p.relative_to(folder).as_posix(): p.read_bytes()
        for p in sorted(folder.rglob("*"))
        if p.is_file() and not p.name.startswith(skip)
    }


def balance(names: list[str], planned_from: dict[str, float], measured: dict[str, float], count: int) -> dict:
    """Slowest shard against the mean, splitting by count and by `planned_from`, the loads
    being the `measured` seconds."""
    from papercut_compiler.shards import costs, loads, plan

    cost = costs(names, measured)
    figures = {}
    for label, history in (("by count", None), ("by cost", planned_from)):
        load = loads(plan(names, count, history), cost, count)
        mean = sum(load) / count
        figures[label] = (max(load) / mean if mean else 1.0, load)
    return figures


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--scenes", type=int, default=500, help="scenes to generate (default 500)")
    ap.add_argument("-j", "--jobs", type=int, default=2, help="scenes built at once (default 2)")
    ap.add_argument("--shards", type=int, default=4, help="shards for the balance figure (default 4)")
    ap.add_argument("--shard-builds", action="store_true", help="also build the balanced shards for real, merge and compare")
    ap.add_argument("--no-s3", action="store_true", help="a local folder as the shared cache instead of moto's S3 server")
    ap.add_argument("--keep", metavar="DIR", help="work in DIR (kept) instead of a temporary folder")
    args = ap.parse_args()

    tmp = Path(args.keep) if args.keep else Path(tempfile.mkdtemp(prefix="pc-scale-"))
    tmp.mkdir(parents=True, exist_ok=True)
    server = None
    try:
        scenes = generate(tmp / "scenes", args.scenes)
        names = sorted(p.relative_to(tmp).as_posix() for p in scenes)
        env: dict = {}
        if not args.no_s3:
            try:
                server = S3(tmp)
                env, shared = server.env, server.url
            except ImportError:
                print("moto is not installed (pip install 'moto[server]'): a local folder is the shared cache")
        if server is None:
            shared = str(tmp / "shared-cache")
        j = ("-j", str(args.jobs), "-q", "--cache-size", "4G")
        bases = len({n.rsplit("_v", 1)[0] for n in names})
        print(f"{len(scenes)} scenes, variations of {bases} example scenes, -j {args.jobs}, shared cache {shared.split(':')[0]}")

        cold, result = papercut(tmp, env, "build", "scenes", "-o", "cold", "--shard", "1/1", "--cache", shared, "--cache-local", str(tmp / "local-cold"), *j)
        record = json.loads((tmp / "cold" / "manifest.shard-1-of-1.json").read_text())
        seconds = {k: v["seconds"] for k, v in record["built"].items() if "seconds" in v}
        failed = sorted(set(names) - set(record["built"]))
        for name in failed:  # removed, so that the later builds have the same scenes
            (tmp / name).unlink()
        names = sorted(set(names) - set(failed))
        cpu, cold_cpu = sum(seconds.values()), LAST_CPU[0]
        print(
            f"  cold build                        {cold:7.1f} s wall {cold_cpu:7.1f} s CPU "
            f"({cpu:.1f} s of it in the scenes; {len(failed)} variants failed and are dropped)"
        )

        mode = ("--cache-mode", "read") if server is not None else ()
        warm, _ = papercut(tmp, env, "build", "scenes", "-o", "warm", "--shard", "1/1", "--cache", shared, "--cache-local", str(tmp / "local-warm"), *mode, *j)
        same = files_of(tmp / "warm", ("manifest.shard",)) == files_of(tmp / "cold", ("manifest.shard",))
        wrecord = json.loads((tmp / "warm" / "manifest.shard-1-of-1.json").read_text())
        wcpu, warm_cpu = sum(v.get("seconds", 0) for v in wrecord["built"].values()), LAST_CPU[0]
        print(
            f"  warm build from the shared cache  {warm:7.1f} s wall {warm_cpu:7.1f} s CPU "
            f"({wcpu:.1f} s in the scenes), fresh folders; outputs {'identical' if same else 'DIFFER'}"
        )
        print(
            f"    warm against cold: {cold / warm:.1f}x in wall time, {cold_cpu / warm_cpu:.1f}x in CPU, "
            f"{cpu / max(wcpu, 0.01):.1f}x in the scenes (target 10x)"
        )

        measured, source = seconds, "the cold build's own times (planned and weighed on one run)"
        if args.shard_builds:
            timings = tmp / "cold-timings.json"
            from papercut_compiler.shards import timings_text

            timings.write_bytes(timings_text(seconds))
            walls, folders, measured = [], [], {}
            for k in range(1, args.shards + 1):
                folder = f"shards/shard-{k}"
                wall, _ = papercut(tmp, env, "build", "scenes", "-o", folder, "--shard", f"{k}/{args.shards}", "--timings", timings.name, "--no-cache", *j)
                rec = json.loads((tmp / folder / f"manifest.shard-{k}-of-{args.shards}.json").read_text())
                measured.update({n: v["seconds"] for n, v in rec["built"].items() if "seconds" in v})
                walls.append(wall)
                folders.append(folder)
            merge, _ = papercut(tmp, env, "catalogue", *folders, "-o", "merged", "-q")
            merged = files_of(tmp / "merged", ("manifest.timings",)) == files_of(tmp / "cold", ("manifest.shard",))
            print(f"  {args.shards} balanced shards built cold: wall {', '.join(f'{w:.0f}' for w in walls)} s; merge {merge:.1f} s; merged folder {'identical to' if merged else 'DIFFERS from'} the single build")
            source = "the cold build's times, weighed by the shard builds' own times"
        figures = balance(names, seconds, measured, args.shards)
        print(f"  shard balance, {args.shards} shards, planned from {source}:")
        for label, (ratio, load) in figures.items():
            print(f"    {label:9} slowest/mean {ratio:5.2f}   loads {', '.join(f'{x:.0f}' for x in load)} s CPU   (target <= 1.25)")
    finally:
        if server is not None:
            server.stop()
        if not args.keep:
            shutil.rmtree(tmp, ignore_errors=True)


if __name__ == "__main__":
    main()
