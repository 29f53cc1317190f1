"""Every manufacturability finding over the example and test scenes, to compare two versions.

For each scene under scenes/ and tests/scenes/ (and tests/fuzz_corpus/) that evaluates, the
manufacturability stage is run as the scene says and with repair forced on, and every
violation (rule, kind, severity, width, place, box, message, node) and every repair (text,
place, node) is written as one JSON line, with the CPU seconds the stage took.

    PYTHONPATH=/path/to/old python bench/violations.py old.jsonl
    PYTHONPATH=/path/to/new python bench/violations.py new.jsonl
    python bench/violations.py --diff old.jsonl new.jsonl     # empty when nothing changed
    python bench/violations.py --diff --tolerance old.jsonl new.jsonl

The diff counts a finding or repair in one file only, and a list of the same ones in
another order. With --tolerance, the findings of each run are compared in order, one to one:
the same rule, kind, severity, node, position and message (whose widths are printed rounded,
violation.mm), the width within r/100 (r half the rule's limit, the measurement's own
tolerance) and the place and box within r/10; and the repairs the same texts but for the
place they print, placed within NEAR. It prints every pair outside that, and counts the pairs that
differ only within it.
"""

from __future__ import annotations

import argparse
import json
import re
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
FOLDERS = ("scenes", "tests/scenes", "tests/fuzz_corpus")


def findings(out: Path) -> None:
    from papercut_compiler.context import Sheet
    from papercut_compiler.errors import DesignError, SceneError
    from papercut_compiler.manufacture.settings import effective_material
    from papercut_compiler.manufacture.stage import manufacturability
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    rows, total = [], 0.0
    for folder in FOLDERS:
        for path in sorted((ROOT / folder).rglob("*.yaml")):
            name = str(path.relative_to(ROOT))
            try:
                loaded, graph = check_scene(path)
                region, values, _ = evaluate_scene(loaded, graph, everything=True)
            except (DesignError, SceneError):
                continue
            scene = loaded.scene
            sheet = Sheet(scene.sheet.width, scene.sheet.height, scene.sheet.margin)
            for mode in ("scene", "repair"):
                material = effective_material(scene)
                if mode == "repair":
                    material = material.model_copy(update={"repair": True})
                t = time.process_time()
                m = manufacturability(
                    region, material, sheet, values, loaded.positions, scene.tolerance
                )
                dt = time.process_time() - t
                total += dt
                rows.append(
                    {
                        "scene": name,
                        "mode": mode,
                        "violations": [_relative(v.to_json()) for v in m.violations],
                        "changes": [
                            [c.text, [round(x, 4) for x in c.location], c.node and list(c.node)]
                            for c in m.changes
                        ],
                    }
                )
                print(
                    f"{name:48s} {mode:7s} {dt:6.2f} s CPU {len(m.violations):4d} violations "
                    f"{len(m.changes):4d} repairs",
                    flush=True,
                )
    out.write_text("".join(json.dumps(r, sort_keys=True) + "\n" for r in rows), encoding="utf-8")
    print(f"the stage over {len(rows)} runs: {total:.2f} s CPU")


def _relative(found: dict) -> dict:
    """A violation's record with its position relative to the checkout, so that two
    checkouts (a worktree and main) compare equal."""
    where = found.get("position")
    if where is not None and where.startswith(f"{ROOT}/"):
        found = {**found, "position": where[len(f"{ROOT}/") :]}
    return found


def diff(a: Path, b: Path) -> int:
    def load(p: Path) -> dict:
        return {(r["scene"], r["mode"]): r for r in map(json.loads, p.open(encoding="utf-8"))}

    old, new = load(a), load(b)
    count = 0
    for key in sorted(set(old) | set(new)):
        if key not in old or key not in new:
            print("only in one:", key)
            count += 1
            continue
        for field in ("violations", "changes"):
            was = {json.dumps(x, sort_keys=True) for x in old[key][field]}
            now = {json.dumps(x, sort_keys=True) for x in new[key][field]}
            for x in sorted(was - now):
                print(f"{key[0]} ({key[1]}) - {x}")
            for x in sorted(now - was):
                print(f"{key[0]} ({key[1]}) + {x}")
            count += len(was ^ now)
            if was == now and old[key][field] != new[key][field]:
                print(f"{key[0]} ({key[1]}) {field}: the same, in another order")
                count += 1
    print(f"{len(old)} runs compared, {count} differences")
    return 1 if count else 0


NEAR = 0.02
"""How far (mm) --tolerance lets a repair's place move: r/10 for the knife's min_strip (a run
after repair has no findings left to take a limit from)."""

SAME = ("rule", "kind", "severity", "node", "position", "message", "limit_mm")
"""The fields of a finding compared exactly by --tolerance."""


def _unplaced(text: str) -> str:
    """A repair's text without the place it prints (compared within the tolerance instead)."""
    return re.sub(r" at \([-0-9., ]+\) mm", " at (...) mm", text)


def diff_within(a: Path, b: Path) -> int:
    """The diff with the measurement's tolerance (see the module's docstring)."""

    def load(p: Path) -> dict:
        return {(r["scene"], r["mode"]): r for r in map(json.loads, p.open(encoding="utf-8"))}

    old, new = load(a), load(b)
    count = near = 0
    for key in sorted(set(old) | set(new)):
        if key not in old or key not in new:
            print("only in one:", key)
            count += 1
            continue
        was, now = old[key]["violations"], new[key]["violations"]
        if len(was) != len(now):
            print(f"{key[0]} ({key[1]}): {len(was)} findings, now {len(now)}")
            count += 1
            continue
        for v, w in zip(was, now, strict=True):
            r = v["limit_mm"] / 2
            same = all(v.get(f) == w.get(f) for f in SAME)
            close = abs(v["width_mm"] - w["width_mm"]) <= r / 100 + 1e-9 and all(
                abs(x - y) <= r / 10 + 1e-9
                for f in ("at_mm", "bbox_mm")
                for x, y in zip(v[f], w[f], strict=True)
            )
            if not (same and close):
                print(f"{key[0]} ({key[1]}) - {json.dumps(v, sort_keys=True)}")
                print(f"{key[0]} ({key[1]}) + {json.dumps(w, sort_keys=True)}")
                count += 1
            elif v != w:
                near += 1
        was, now = old[key]["changes"], new[key]["changes"]
        if len(was) != len(now) or any(
            _unplaced(x[0]) != _unplaced(y[0])
            or x[2] != y[2]
            or max(abs(p - q) for p, q in zip(x[1], y[1], strict=True)) > NEAR
            for x, y in zip(was, now, strict=True)
        ):
            print(f"{key[0]} ({key[1]}) repairs: {was} -> {now}")
            count += 1
        else:
            near += was != now
    print(f"{len(old)} runs compared, {count} differences beyond the tolerance, {near} within it")
    return 1 if count else 0


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("files", nargs="+", type=Path, help="OUT.jsonl, or two files with --diff")
    p.add_argument("--diff", action="store_true", help="compare two files written before")
    p.add_argument(
        "--tolerance",
        action="store_true",
        help="with --diff: in order, one to one, widths within r/100 and places within r/10",
    )
    ns = p.parse_args()
    if ns.diff:
        sys.exit((diff_within if ns.tolerance else diff)(*ns.files))
    findings(ns.files[0])


if __name__ == "__main__":
    main()
