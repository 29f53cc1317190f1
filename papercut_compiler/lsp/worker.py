"""The evaluation worker: a process that runs `check --design` on scene texts sent to it.

It reads one JSON job a line on standard input (`{"id", "path", "text", "allow_dirs",
"checked"}`: `checked` when the server's `check` has passed that text already) and
answers each with lines on standard output: diagnostics (`{"id", "code", "final",
"diagnostics", "seconds", "cpu"}`: those of the evaluation first, then with `final` those of the
whole check), then the figures of every node for hover (`{"id", "figures"}`).
A process, not a thread, so that the server can stop an evaluation the editor no longer
wants (the text changed while a photograph was being connected) by ending it.
Everything it prints otherwise goes to standard error, which editors show as the log.
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import sys
import time
import traceback
from collections.abc import Iterator
from typing import Any

from .memory import Recent

MAX_PIECES = 200
"""Pieces of a design that falls apart sent to the server (each becomes one line of related
information); the message counts them all."""


def _plain(d: Any) -> dict:
    out = {
        "line": d.position.line,
        "col": d.position.col,
        "severity": d.severity,
        "message": d.message,
        "notes": list(d.notes),
    }
    if d.pieces:  # shapely polygons, largest first: their places, for related information
        out["pieces"] = [_piece(p) for p in d.pieces[:MAX_PIECES]]
        out["piece_count"] = d.piece_count
    return out


def _piece(polygon: Any) -> list[float]:
    """[x0, y0, x1, y1, area] of a piece, in mm and mm², rounded to a micrometre."""
    return [round(float(v), 3) for v in (*polygon.bounds, polygon.area)]


def _loc_name(loc: tuple) -> str:
    return ".".join(str(p) for p in loc)


def _load(path: str, text: str):
    """(LoadedScene, graph) of a text that `check` has passed: read, validated and resolved,
    without `check`'s look at the files and pre-checks again (a tenth of a second or more on a
    large scene, on every edit)."""
    from ..context import Limits
    from ..pipeline import LoadedScene, _read_scene
    from ..resolve import resolve
    from ..validate import validate_scene

    limits = Limits()
    p, display, data, positions = _read_scene(path, limits, text)
    scene = validate_scene(data, positions)
    graph = resolve(scene, positions, limits.max_depth, limits.max_nodes)
    return LoadedScene(p, display, scene, positions), graph


def run(job: dict, cache: Any) -> Iterator[dict]:
    """The answers to one job: the diagnostics of the evaluation (is it one piece, on the
    sheet? and what the nodes said of their work) first, since the manufacturability check
    can take seconds more; then the diagnostics of everything (`final`), the manufacturability
    stage reading the design's value and its cached verdict from the node
    cache the evaluation has just filled, or the outcome of a recent check that was decided by
    the same things (`memory.decided_by`); then the figures of every node (of every node
    evaluated before a failure, when the design fails). Without a cache folder (`cache` None)
    the job evaluates through a cache of its own in memory, so the stages are the same, and
    recent checks are not reused: every job evaluates every node afresh."""
    from ..errors import DesignError, Diagnostic, Position, SceneError
    from ..keys import node_keys
    from ..pipeline import check_design, evaluate_scene
    from .figures import figures
    from .memory import JobCache, decided_by

    start, cpu = time.perf_counter(), time.process_time()
    allow = tuple(job.get("allow_dirs", ()))
    remember = cache is not None
    if cache is None:
        cache = JobCache()

    def answer(code: int, diagnostics: list, final: bool, reused: bool = False) -> dict:
        return {
            "id": job["id"],
            "code": code,
            "final": final,
            "diagnostics": [_plain(d) for d in diagnostics],
            "seconds": round(time.perf_counter() - start, 4),
            "cpu": round(time.process_time() - cpu, 4),  # the worker's CPU seconds
            "reused": reused,  # the outcome of a recent full check decided by the same things
        }

    checked = keys = seen = None
    try:
        if job.get("checked"):  # the server's check passed on this very text
            loaded, graph = _load(job["path"], job["text"])
        else:
            from ..pipeline import check_scene

            loaded, graph = check_scene(job["path"], None, allow, text=job["text"])
        # evaluated into the cache, where check_design finds the root
        keys = node_keys(graph, loaded.scene)
        notes: list = []
        _, _, reads = evaluate_scene(loaded, graph, allow, None, cache, keys=keys, notes=notes)
        said = [Diagnostic(loaded.positions.lookup(loc), text, "note") for loc, text, _ in notes]
        yield answer(0, said, False)  # the verdict: one piece, on the sheet
        if remember:
            seen = decided_by(loaded, graph, keys, reads)
        outcome = RECENT.get(seen) if seen is not None else None
        if isinstance(outcome, DesignError):
            yield answer(outcome.exit_code, outcome.diagnostics, True, reused=True)
        else:
            checked = outcome or check_design(loaded, graph, allow, None, cache)
            if seen is not None and outcome is None:  # the node values are in the cache
                RECENT.put(seen, dataclasses.replace(checked, values={}))
            yield answer(0, checked.diagnostics, True, reused=outcome is not None)
    except (DesignError, SceneError) as exc:
        if isinstance(exc, DesignError):
            RECENT.put(seen, exc)
        yield answer(exc.exit_code, exc.diagnostics, True)
    except Exception as exc:  # a bug: say so where the user looks, and log the traceback
        traceback.print_exc()
        message = (
            f"internal error while evaluating ({type(exc).__name__}: {exc}); "
            "this is a bug in papercut_compiler, please report it"
        )
        yield answer(3, [Diagnostic(Position(job["path"], 1, 1), message)], True)
    found: dict[str, Any] = {}
    if checked is not None:
        try:
            # every node, from the cache the evaluation just filled
            _, values, _ = evaluate_scene(
                loaded, graph, allow, None, cache, everything=True, keys=checked.keys
            )
            found = {_loc_name(loc): figures(v) for loc, v in sorted(values.items(), key=repr)}
            found["design"] = figures(checked.region)
        except Exception:
            traceback.print_exc()
    elif keys is not None:  # the design failed: the nodes evaluated before it are cached
        try:
            for loc in graph.order:
                hit = cache.get(keys[loc], loaded.path.parent)
                if hit is not None:
                    found[_loc_name(loc)] = figures(hit[0])
        except Exception:
            traceback.print_exc()
    yield {"id": job["id"], "figures": found}


RECENT = Recent()


_WARM_SCENE = """\
version: 1
name: warm-up
sheet: {width: 60mm, height: 60mm, margin: 5mm}
nodes:
  disc: {kind: circle, radius: 20}
  hole: {kind: polygon, radius: 5, sides: 6, as: holes}
  bar: {kind: rectangle, size: [30, 4]}
  cut: {kind: intersect, a: disc, b: hole}
design: {kind: union, a: cut, b: {kind: translate, of: bar, by: [0, 1]}}
"""


def warm() -> None:
    """Run a small scene through the whole check once and build every node model, so that
    what an evaluation imports and builds on first use is ready before the first real one (or
    the first after a worker was stopped). Seconds, spent while no evaluation waits."""
    import os

    from ..keys import versions
    from ..pipeline import check_design, check_scene
    from ..registry import KINDS

    loaded, graph = check_scene(os.path.join(os.getcwd(), "warm-up.yaml"), text=_WARM_SCENE)
    check_design(loaded, graph)
    for kind in KINDS.values():  # built on first use (defer_build): node keys dump each kind
        kind.model.model_rebuild()
    versions()


def main(argv: list[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="papercut-lsp-worker")
    p.add_argument("--cache", help="node cache folder (none: evaluate every node afresh)")
    ns = p.parse_args(argv)
    out = sys.stdout
    sys.stdout = sys.stderr  # nothing but answers on the protocol's stream
    cache = None
    if ns.cache:
        from pathlib import Path

        from ..cache import NodeCache

        cache = NodeCache(Path(ns.cache))
    warm()
    out.write(json.dumps({"ready": True}) + "\n")
    out.flush()
    for line in sys.stdin:
        if not line.strip():
            continue
        job = json.loads(line)
        if cache is not None:
            cache.computed.clear()
        for answer in run(job, cache):
            out.write(json.dumps(answer) + "\n")
            out.flush()
    return 0


if __name__ == "__main__":
    sys.exit(main())
