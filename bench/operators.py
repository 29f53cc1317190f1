"""The operators' and the evaluator's CPU in cold builds, this tree against a baseline tree.

    python bench/operators.py BASELINE_TREE [--reps N] [SCENE ...]

BASELINE_TREE is a checkout of the code to compare with (`git worktree add --detach /tmp/base
COMMIT`, with the compiled kernels copied in). Each scene is built in a fresh process by
`bench/fixed_costs.py --child` of each tree in turn, alternating, `--reps` times; the figure of
a scene is its least CPU time over the repetitions (the machine is shared: the least is the
steadiest). Printed: the "operators" span (every operator and transform node) and the
"evaluate" span (the evaluator's own work, the leaves' values settled) per scene, their sums,
and the ratio of this tree's sum to the baseline's.
"""

from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

SCENES = (
    "fig12_teapot_xor", "fig15_couple", "fig12_teapot", "fig15_fu", "fig11_xor", "operators",
    "fig9_letters", "fig9_stencil",
)
"""The scenes whose operators cost the most (the profile of issue 16)."""

SPANS = ("operators", "evaluate")


def _spans(tree: Path, scene: Path) -> tuple[float, ...]:
    env = dict(os.environ, PYTHONPATH=str(tree))
    out = subprocess.run(
        [sys.executable, str(tree / "bench" / "fixed_costs.py"), "--child", str(scene)],
        capture_output=True, text=True, cwd=tree, env=env, check=True,
    )
    spans = json.loads(out.stdout.strip().splitlines()[-1])["spans"]
    return tuple(1000 * spans.get(name, [0.0, 0.0])[1] for name in SPANS)


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("baseline", type=Path, help="a checkout of the code to compare with")
    p.add_argument("scenes", nargs="*", type=Path, help="default: the eight of issue 16's profile")
    p.add_argument("--reps", type=int, default=2)
    ns = p.parse_args()
    scenes = [s.resolve() for s in ns.scenes] or [ROOT / "scenes" / f"{s}.yaml" for s in SCENES]
    trees = {"baseline": ns.baseline.resolve(), "this": ROOT}
    best: dict[tuple[str, Path], tuple[float, ...]] = {}
    for _ in range(ns.reps):
        for scene in scenes:
            for name, tree in trees.items():
                got = _spans(tree, scene)
                old = best.get((name, scene))
                best[(name, scene)] = got if old is None else tuple(map(min, old, got))
    print(f"least CPU ms of {ns.reps} cold builds each; load {os.getloadavg()[0]:.1f}")
    print(f"{'scene':24s} {'operators':>18s} {'evaluate':>14s}")
    for scene in scenes:
        (b_op, b_ev), (t_op, t_ev) = best[("baseline", scene)], best[("this", scene)]
        print(f"{scene.stem:24s} {b_op:7.0f} -> {t_op:6.0f} {b_ev:6.0f} -> {t_ev:5.0f}")
    for i, name in enumerate(SPANS):
        b = sum(best[("baseline", s)][i] for s in scenes)
        t = sum(best[("this", s)][i] for s in scenes)
        print(f"sum {name}: {b:.0f} -> {t:.0f} ms CPU, x{t / b:.2f} of the baseline")


if __name__ == "__main__":
    main()
