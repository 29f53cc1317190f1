"""Splitting a catalogue into shards for a CI matrix, balanced by what each scene cost last time.

A shard build (`papercut build --shard I/N`) plans the split of the whole scene list, builds
its own share, and leaves a shard record, OUT/manifest.shard-I-of-N.json: the plan (every
scene, its output subfolder and its shard), the build settings, and, for its own scenes, their
manifest keys and CPU seconds. `papercut catalogue` (merge.py) checks the records of all N
shards against each other and merges them into one folder.

Times are kept out of manifest.json on purpose: a scene's CPU time differs from run to run, and
the manifest of a merged build must be the same bytes as a single machine's. The merge writes
the times it gathered into OUT/manifest.timings.json, the timing history the next sharded
build plans from (`--timings FILE`, default OUT/manifest.timings.json). Shard builds only read
the history, never write it, so shards running at once in one folder all plan from the same
file and agree on the split.

The split is longest-processing-time-first greedy: scenes by decreasing cost (ties by their
position in the list), each to the shard with the least cost so far (ties to the lowest shard
number). A scene with no history costs the median of the known ones; with no history at all
every scene costs the same, and the split is the count-based round robin of scene i to shard
i mod N + 1. Same list, same history, same N: the same split on every machine.
"""

from __future__ import annotations

import heapq
import json
import os
from dataclasses import dataclass
from pathlib import Path

TIMINGS = "manifest.timings.json"
MAX_RECORD_BYTES = 64 << 20  # a record or history of 500,000 scenes is well under this


def record_name(index: int, count: int) -> str:
    return f"manifest.shard-{index}-of-{count}.json"


def scene_id(scene: Path) -> str:
    """How plans and timings name a scene: its path as the build was given it, in posix form
    (CI runners and the merge job all run from the checkout's root)."""
    return Path(os.path.normpath(scene)).as_posix()


def rounded(seconds: float) -> float:
    """CPU seconds to the hundredth: finer is noise, and the files stay short."""
    return round(max(0.0, seconds), 2)


def read_json(path: Path, symlinks: bool = True) -> dict:
    """The JSON object of a format 1 file of bounded size (MAX_RECORD_BYTES); ValueError
    saying why not. `symlinks=False` refuses a symbolic link (files from CI artifacts)."""
    try:
        if (not symlinks and path.is_symlink()) or not path.is_file():
            raise ValueError("not a regular file")
        if path.stat().st_size > MAX_RECORD_BYTES:
            raise ValueError(f"larger than {MAX_RECORD_BYTES >> 20} MB")
        data = json.loads(path.read_text(encoding="utf-8"))
    except OSError as exc:
        raise ValueError(exc.strerror or str(exc)) from None
    except UnicodeDecodeError:
        raise ValueError("not UTF-8 text") from None
    except json.JSONDecodeError as exc:
        raise ValueError(f"not JSON ({exc.msg} at line {exc.lineno})") from None
    if not isinstance(data, dict) or data.get("format") != 1:
        raise ValueError("not a format 1 file of papercut_compiler")
    return data


def read_timings(path: Path) -> dict[str, float]:
    """The history's scene -> seconds; empty for a missing, unreadable or malformed file (a
    history only steers the split, it never decides whether a build is correct)."""
    try:
        seconds = read_json(path).get("seconds")
    except ValueError:
        return {}
    if not isinstance(seconds, dict):
        return {}
    return {
        k: float(v)
        for k, v in seconds.items()
        if isinstance(k, str) and isinstance(v, (int, float)) and not isinstance(v, bool) and 0 <= v < 1e9
    }


def timings_text(seconds: dict[str, float]) -> bytes:
    data = {"format": 1, "seconds": {k: rounded(v) for k, v in sorted(seconds.items())}}
    return (json.dumps(data, indent=2, sort_keys=True) + "\n").encode()


def costs(names: list[str], seconds: dict[str, float]) -> list[float]:
    """Each scene's expected cost: its last known seconds, else the median of the known ones
    among `names`, else 1 (every scene alike: a split by count)."""
    known = sorted(seconds[n] for n in names if n in seconds)
    if not known:
        return [1.0] * len(names)
    mid = len(known) // 2
    median = known[mid] if len(known) % 2 else (known[mid - 1] + known[mid]) / 2
    return [seconds.get(n, median) for n in names]


def plan(names: list[str], count: int, seconds: dict[str, float] | None = None) -> list[int]:
    """The shard (1..count) of each scene of `names`, balanced by cost (see the module's
    docstring for the rule and its tie-breaking)."""
    cost = costs(names, seconds or {})
    order = sorted(range(len(names)), key=lambda i: (-cost[i], i))
    loads = [(0.0, k) for k in range(1, count + 1)]  # (load, shard): the heap's least first
    assigned = [0] * len(names)
    for i in order:
        load, k = heapq.heappop(loads)
        assigned[i] = k
        heapq.heappush(loads, (load + cost[i], k))
    return assigned


def loads(assigned: list[int], cost: list[float], count: int) -> list[float]:
    """The total cost of each shard of a plan."""
    total = [0.0] * count
    for k, c in zip(assigned, cost, strict=True):
        total[k - 1] += c
    return total


@dataclass(frozen=True)
class Split:
    """A scene list planned into `count` shards once, for the build and its shard record:
    each scene's id (`scene_id`) and shard in list order, and the history it was balanced by."""

    count: int
    names: list[str]
    shards: list[int]
    seconds: dict[str, float]

    @property
    def known(self) -> int:
        """How many of the scenes the history has a time for."""
        return sum(n in self.seconds for n in self.names)


def split(names: list[str], count: int, seconds: dict[str, float] | None = None) -> Split:
    """`plan` of the scene ids `names`, kept with them and the history."""
    seconds = seconds or {}
    return Split(count, names, plan(names, count, seconds), seconds)


def record(index: int, count: int, settings: dict, plan_rows: list[dict], built: dict) -> bytes:
    """The shard record's bytes: `plan_rows` [{scene, out, shard}] for the whole list in build
    order; `built` {scene: {key, seconds}} for this shard's scenes that have a manifest entry."""
    data = {
        "format": 1,
        "shard": index,
        "of": count,
        "settings": settings,
        "plan": plan_rows,
        "built": dict(sorted(built.items())),
    }
    return (json.dumps(data, indent=2, sort_keys=True) + "\n").encode()
