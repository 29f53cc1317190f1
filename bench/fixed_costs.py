"""Where a cold build of an image scene spends its time: imports, each image step, the other
stages, each emitter. One fresh process per scene (imports are part of a cold build), no cache.

    python bench/fixed_costs.py [SCENE ...]      # default: scenes/portrait.yaml (512 px)
    python bench/fixed_costs.py --all            # every example scene, then which took 2 s or more

Times are wall clock and CPU (this machine is shared: CPU is the steadier figure). A stage's
time includes the steps below it (indented); "other" is what the listed parts leave.
"""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

CHILD = r"""
import json, sys, time
rows = []
def timed(label, fn):
    t, c = time.perf_counter(), time.process_time()
    out = fn()
    rows.append((label, time.perf_counter() - t, time.process_time() - c))
    return out
t0, c0 = time.perf_counter(), time.process_time()
timed("import papercut_compiler (cli)", lambda: __import__("papercut_compiler.cli"))
for mod in ("numpy", "scipy.ndimage", "shapely", "cv2", "skimage.measure", "reportlab.pdfgen.canvas"):
    timed("  import " + mod, lambda: __import__(mod))
import importlib
spans = {}
def wrap(module, attr, label):
    m = importlib.import_module(module)
    f = getattr(m, attr)
    def g(*a, **k):
        t, c = time.perf_counter(), time.process_time()
        try:
            return f(*a, **k)
        finally:
            w, p = spans.get(label, (0.0, 0.0))
            spans[label] = (w + time.perf_counter() - t, p + time.process_time() - c)
    setattr(m, attr, g)
P = "papercut_compiler."
IMG = P + "image.pipeline"
STEPS = [
    (P + "pipeline", "check_scene", "parse, validate, pre-checks"),
    (P + "pipeline", "evaluate_scene", "evaluate the nodes"),
    (IMG, "read_image", "  image: read"),
    (IMG, "foreground", "  image: foreground (GrabCut, scissors)"),
    (IMG, "blur", "  image: blur"),
    (IMG, "layer", "  image: layers"),
    (IMG, "multilayer_threshold", "  image: merge layers"),
    (IMG, "connect_components", "  image: connect"),
    (IMG, "widen_thin", "  image: widen thin parts"),
    (IMG, "close_twice", "  image: close"),
    (IMG, "vectorize", "  image: trace"),
    (P + "pipeline", "check_manufacturable", "manufacturability (repair, rules)"),
    (P + "plan", "plan_cuts", "plan the cuts"),
    (P + "curves", "fit_paths", "curve fit (PDF, SVG)"),
    (P + "emit.pdf", "emit", "emit pdf"),
    (P + "emit.svg", "emit", "emit svg"),
    (P + "emit.hpgl", "emit", "emit hpgl"),
    (P + "emit.gpgl", "emit", "emit gpgl"),
    (P + "emit.dxf", "emit", "emit dxf"),
    (P + "emit.png", "emit", "emit png"),
    (P + "emit.report", "report", "report"),
]
for module, attr, label in STEPS:
    wrap(module, attr, label)
from papercut_compiler.pipeline import compile_scene
build = timed("compile_scene", lambda: compile_scene(sys.argv[1]))
total = (time.perf_counter() - t0, time.process_time() - c0)
order = [label for _, _, label in STEPS]
print(json.dumps({"rows": rows, "spans": [(l, *spans[l]) for l in order if l in spans],
                  "total": total}))
"""


def run(scene: str) -> tuple[float, float, str]:
    out = subprocess.run(
        [sys.executable, "-c", CHILD, scene], capture_output=True, text=True, cwd=ROOT, check=True
    )
    data = json.loads(out.stdout.strip().splitlines()[-1])
    wall, cpu = data["total"]
    print(f"{scene}: {wall:.2f} s wall, {cpu:.2f} s CPU, cold, no cache")
    print(f"  {'':44s} {'wall':>8s} {'CPU':>8s} {'share':>6s}")
    build = 0.0
    for label, w, c in data["rows"]:
        if label == "compile_scene":
            build = w
            continue
        print(f"  {label:44s} {w * 1000:6.0f}ms {c * 1000:6.0f}ms {w / wall:6.1%}")
    print(f"  {'build (compile_scene)':44s} {build * 1000:6.0f}ms")
    listed = 0.0
    for label, w, c in data["spans"]:
        print(f"    {label:42s} {w * 1000:6.0f}ms {c * 1000:6.0f}ms {w / wall:6.1%}")
        if not label.startswith("  ") and label != "curve fit (PDF, SVG)":
            listed += w
    print(f"    {'other':42s} {(build - listed) * 1000:6.0f}ms")
    top = max((row for row in data["spans"] if not row[0].startswith("  ")), key=lambda r: r[2])
    steps = [row for row in data["spans"] if row[0].startswith("  ")]
    step = max(steps, key=lambda r: r[2])[0].strip() if steps else ""
    return wall, cpu, f"{top[0]} {top[2]:.2f} s CPU" + (f" (most: {step})" if step else "")


def main() -> None:
    import argparse

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenes", nargs="*", help="scene files (default: scenes/portrait.yaml)")
    p.add_argument("--all", action="store_true", help="every example scene, then those of 2 s or more")
    ns = p.parse_args()
    scenes = sorted(str(p.relative_to(ROOT)) for p in (ROOT / "scenes").glob("*.yaml"))
    chosen = scenes if ns.all else ns.scenes or ["scenes/portrait.yaml"]
    results = [(scene, *run(scene)) for scene in chosen]
    if len(results) > 1:
        print(
            "\ncold builds of 2 s CPU or more (the target is under 2 s), and their largest stage:"
        )
        for scene, wall, cpu, top in sorted(results, key=lambda r: -r[2]):
            if cpu >= 2.0:
                print(f"  {scene:36s} {cpu:6.2f} s CPU {wall:6.2f} s wall  {top}")


if __name__ == "__main__":
    main()
