"""The editor loop, measured: `papercut lsp` driven over stdio as an editor drives it.

Opens scenes/operators.yaml, lets the first evaluation warm the node cache, then edits a
number several times, a pause between edits, and times each edit from the change sent to each
of the three sets of diagnostics the server publishes for it: the check's (YAML, schema,
references, files: at once), the verdict's (evaluated: is it one piece, on the sheet? the
`papercut/evaluated` notice of stage "verdict" that follows its publication), and the whole
check's, manufacturability included, which measures the whole design again after any edit
(the notice of stage "final"); then the text as opened with a comment added, a design whose
manufacturability check the cache holds. The same for a one-node edit in scenes/rosette.yaml. Targets
for fresh diagnostics of the design: under 0.5 s and under 2 s. Also: how long completion
takes to answer while an evaluation runs.

    python bench/editor.py [--edits N] [--cache DIR]
"""

from __future__ import annotations

import argparse
import asyncio
import os
import statistics
import sys
import tempfile
import time
from pathlib import Path

from lsprotocol import types

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

from papercut_compiler.lsp.client import SceneClient  # noqa: E402


async def timed_edits(
    c: SceneClient, scene: Path, old: str, news: list[str]
) -> list[tuple[float, float, float, float]]:
    """Open `scene`, wait for its first evaluation (warming the cache), then replace `old` by
    each of `news` in turn: the seconds from each change to its check's diagnostics, to the
    verdict's, and to those of the whole check (manufacturability included); and the CPU
    seconds the worker spent on the whole check."""
    text = scene.read_text(encoding="utf-8")
    assert old in text, old
    start = time.perf_counter()
    uri = c.open(scene)
    first = await c.evaluated_for(uri, 1, timeout=600)
    print(f"  first evaluation: {time.perf_counter() - start:.2f} s (worker {first.seconds:.2f} s)")
    times = []
    for new in news:
        t0 = time.perf_counter()
        version = c.change(uri, text.replace(old, new, 1))
        await c.diagnostics_for(uri, version, timeout=600)
        t1 = time.perf_counter()
        first = await c.evaluated_for(uri, version, timeout=600, final=False)
        t2 = time.perf_counter()
        final = first if first.final else await c.evaluated_for(uri, version, timeout=600)
        t3 = time.perf_counter()
        times.append((t1 - t0, t2 - t0, t3 - t0, final.cpu or 0.0))
        print(
            f"  {old!r} -> {new!r}: first diagnostics {t1 - t0:.3f} s, verdict {t2 - t0:.3f} s, "
            f"full check {t3 - t0:.3f} s (worker {first.seconds:.3f} s and {final.seconds:.3f} s, "
            f"{final.cpu or 0:.3f} s CPU; code {final.code})"
        )
        await asyncio.sleep(0.5)  # a pause, as between two edits of a person
    t0 = time.perf_counter()
    version = c.change(uri, text + "# the design as it was opened\n")
    final = await c.evaluated_for(uri, version, timeout=600)
    print(
        f"  back to the opened design, with a comment: full check {time.perf_counter() - t0:.3f} s "
        f"(worker {final.seconds:.3f} s: the design's manufacturability check is cached)"
    )
    return times


async def responsiveness(c: SceneClient, scene: Path, old: str, new: str) -> float:
    """Seconds completion takes to answer while the design is being evaluated."""
    text = scene.read_text(encoding="utf-8")
    uri = c.open(scene)
    await c.evaluated_for(uri, 1, timeout=600)
    version = c.change(uri, text.replace(old, new, 1))
    await asyncio.sleep(0.35)  # the evaluation runs now
    lines = text.splitlines()
    line = next(i for i, t in enumerate(lines) if "design:" in t)
    t0 = time.perf_counter()
    await c.client.text_document_completion_async(
        types.CompletionParams(
            text_document=types.TextDocumentIdentifier(uri=uri),
            position=types.Position(line=line, character=len(lines[line])),
        )
    )
    dt = time.perf_counter() - t0
    await c.evaluated_for(uri, version, timeout=600)
    return dt


def report(name: str, times: list[tuple[float, float, float, float]], target: float) -> None:
    stages = (
        ("first diagnostics (check)", 0),
        ("verdict (one piece, on the sheet)", 1),
        ("full check (manufacture too)", 2),
    )
    for label, col in stages:
        t = [row[col] for row in times]
        med = statistics.median(t)
        verdict = "ok" if med < target else "OVER"
        print(
            f"{name}, {label}: median {med:.3f} s over {len(t)} edits "
            f"(min {min(t):.3f}, max {max(t):.3f}); target < {target} s: {verdict}, "
            f"{med / target:.2f}x the target"
        )
    cpu = statistics.median(row[3] for row in times)
    print(f"{name}, the worker's CPU for the full check: median {cpu:.3f} s ({cpu / target:.2f}x the target)")


def load() -> str:
    return "load average " + ", ".join(f"{x:.2f}" for x in os.getloadavg())


async def main(edits: int, cache: str) -> None:
    print(f"{load()} at the start")
    async with SceneClient("--cache", cache) as c:
        print("operators.yaml, a number in one cell:")
        ops = await timed_edits(
            c,
            ROOT / "scenes/operators.yaml",
            "by: [0, -86]",
            [f"by: [{0.25 * (i + 1):g}, -86]" for i in range(edits)],
        )
        print("rosette.yaml, one node:")
        ros = await timed_edits(
            c,
            ROOT / "scenes/rosette.yaml",
            "radius: 4.5",  # the scalloped edge's lobe: `bands` stays as it was
            [f"radius: {4.5 - 0.05 * (i + 1):.2f}" for i in range(edits)],
        )
        busy = await responsiveness(
            c, ROOT / "scenes/rosette.yaml", "radius: 4.5", "radius: 4.05"
        )
        print()
        report("operators.yaml", ops, 0.5)
        report("rosette.yaml", ros, 2.0)
        print(f"completion while the rosette is evaluated: {busy * 1000:.1f} ms")
    print(f"{load()} at the end")


if __name__ == "__main__":
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--edits", type=int, default=5, help="edits per scene (default 5)")
    p.add_argument("--cache", help="node cache folder (default: a fresh temporary one)")
    ns = p.parse_args()
    with tempfile.TemporaryDirectory() as tmp:
        asyncio.run(main(ns.edits, ns.cache or tmp))
