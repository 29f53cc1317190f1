"""How a cold build's time grows with the size of its input, as log-log slopes.

Three series, each point one fresh `papercut build --no-cache -j 1` in its own process:

- tiling cells: a disc of radius 140 mm with a clipped IH41 tiling cut as holes, the cell
  chosen for about N holes (500 to 8,000), with `repair: true`, so every stage runs on it:
  the tiling, the connectivity checks, the manufacturability rules and repair, the cut plan
  and the PDF;
- image pixels: scenes/portrait.yaml with its photograph resized to W pixels wide (512 to
  4096), its pixel-sized parameters as they are;
- scene count: K copies of scenes/operators.yaml in one folder (1 to 8).

Times are the child's CPU seconds (the machine is shared: wall time measures the others too)
and wall seconds. The slope of log(CPU) against log(size) between the first and the last
point, and the least-squares slope over all of them, say how the work grows: 1 is linear
(for the image, against its pixels, the width squared). A fixed cost (imports, about
0.5 s) pulls the slopes of small sizes below 1.

The largest tiling build is then run once more in-process, timed stage by stage (load,
evaluate, operators, manufacture, plan, emit), against the 10 s target for 8,000 holes.

    python bench/scaling.py [--series tiling,image,scenes] [--quick]
    python bench/scaling.py --stages SCENE.yaml   # one build's per-stage CPU split
"""

from __future__ import annotations

import argparse
import math
import os
import resource
import shutil
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
TARGET_8000 = 10.0
"""CPU seconds the 8,000-hole disc should build in (issue #16)."""
STAGES = ("load", "evaluate", "operators", "manufacture", "plan", "emit")

DISC = """version: 1
name: disc_{n}
sheet: {{width: 300mm, height: 300mm, margin: 5mm}}
material: {{repair: true}}
outputs: [pdf]
nodes:
  disc: {{kind: circle, radius: 140}}
  holes: {{kind: tiling, type: IH41, cell: {cell:.4f}mm, line: {line:.4f}mm, border: 2mm, clip: disc, as: holes}}
design: holes
"""


def build(target: Path, out: Path) -> tuple[float, float, int]:
    """CPU and wall seconds of one cold build of `target` (a scene or a folder), and its exit
    status."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    cmd = [sys.executable, "-m", "papercut_compiler", "build", str(target), "-o", str(out)]
    done = subprocess.run(
        [*cmd, "--no-cache", "-j", "1", "-q"], cwd=ROOT, env=env, capture_output=True, text=True
    )
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    if done.returncode not in (0, 1):
        print(done.stderr[-2000:], file=sys.stderr)
    return cpu, wall, done.returncode


def disc_scene(folder: Path, n: int) -> Path:
    cell = math.sqrt(math.pi * 140.0**2 / n)
    path = folder / f"disc_{n}.yaml"
    path.write_text(DISC.format(n=n, cell=cell, line=0.3 * cell), encoding="utf-8")
    return path


def image_scene(folder: Path, width: int) -> Path:
    import cv2

    src = cv2.imread(str(ROOT / "scenes/images/astronaut.png"), cv2.IMREAD_UNCHANGED)
    h = round(src.shape[0] * width / src.shape[1])
    interp = cv2.INTER_AREA if width < src.shape[1] else cv2.INTER_CUBIC
    cv2.imwrite(
        str(folder / f"astronaut_{width}.png"), cv2.resize(src, (width, h), interpolation=interp)
    )
    text = (ROOT / "scenes/portrait.yaml").read_text(encoding="utf-8")
    text = text.replace("src: images/astronaut.png", f"src: astronaut_{width}.png")
    text = text.replace("name: portrait", f"name: portrait_{width}")
    path = folder / f"portrait_{width}.yaml"
    path.write_text(text, encoding="utf-8")
    return path


def scene_folder(folder: Path, k: int) -> Path:
    target = folder / f"scenes_{k}"
    target.mkdir()
    text = (ROOT / "scenes/operators.yaml").read_text(encoding="utf-8")
    for i in range(k):
        (target / f"operators_{i}.yaml").write_text(
            text.replace("name: operators", f"name: operators_{i}"), encoding="utf-8"
        )
    return target


def stage_split(scene: Path) -> dict[str, float]:
    """CPU seconds of each stage of one cold in-process build of `scene` (no cache, nothing
    written), found by wrapping the pipeline's functions: `evaluate` is the node graph,
    `operators` what evaluate_scene does after it (the design made one region and checked on
    the sheet), `manufacture` the rules and repair, `plan` the cut plan, `emit` the writers and
    the report. `total` is the whole compile_scene; `imports` the modules it loaded lazily."""
    import papercut_compiler.emit.report as report_mod
    import papercut_compiler.evaluate as evaluate_mod
    import papercut_compiler.manufacture.stage as stage_mod
    import papercut_compiler.pipeline as pipeline
    import papercut_compiler.plan as plan_mod

    spent: dict[str, float] = dict.fromkeys(("total", "evaluate_scene", "emit_design", *STAGES), 0.0)

    def timed(module, name: str, stage: str) -> None:
        inner = getattr(module, name)

        def wrapper(*args, **kwargs):
            t = time.process_time()
            try:
                return inner(*args, **kwargs)
            finally:
                spent[stage] += time.process_time() - t

        setattr(module, name, wrapper)

    timed(pipeline, "check_scene", "load")
    timed(evaluate_mod, "evaluate", "evaluate")
    timed(pipeline, "evaluate_scene", "evaluate_scene")
    timed(stage_mod, "manufacturability", "manufacture")
    timed(plan_mod, "plan_cuts", "plan")
    timed(pipeline, "emit_design", "emit_design")
    timed(report_mod, "report", "emit")
    modules = len(sys.modules)
    t = time.process_time()
    pipeline.compile_scene(scene)
    spent["total"] = time.process_time() - t
    spent["operators"] = spent.pop("evaluate_scene") - spent["evaluate"]
    spent["emit"] += spent.pop("emit_design") - spent["plan"]
    spent["imports"] = float(len(sys.modules) - modules)
    return spent


def print_split(scene: Path, holes: int) -> None:
    """The per-stage split of one build, next to its total and the 10 s target."""
    done = subprocess.run(
        [sys.executable, __file__, "--stages", str(scene)],
        cwd=ROOT,
        env={**os.environ, "PYTHONPATH": str(ROOT)},
        capture_output=True,
        text=True,
    )
    if done.returncode:
        print(done.stderr[-2000:], file=sys.stderr)
        return
    spent = {k: float(v) for k, v in (w.split("=") for w in done.stdout.split())}
    parts = ", ".join(f"{k} {spent[k]:.2f}" for k in STAGES)
    target = TARGET_8000 * holes / 8000
    print(
        f"  stages of the {holes}-hole build, CPU s (in-process, {spent['imports']:.0f} modules "
        f"imported on the way): {parts}; total {spent['total']:.2f} s = "
        f"{spent['total'] / target:.2f}x the {target:g} s target"
    )


def slope(xs: list[float], ys: list[float]) -> tuple[float, float]:
    """The log-log slope from the first point to the last, and the least-squares one."""
    lx, ly = [math.log(x) for x in xs], [math.log(y) for y in ys]
    ends = (ly[-1] - ly[0]) / (lx[-1] - lx[0])
    mx, my = sum(lx) / len(lx), sum(ly) / len(ly)
    fit = sum((a - mx) * (b - my) for a, b in zip(lx, ly, strict=True)) / sum(
        (a - mx) ** 2 for a in lx
    )
    return ends, fit


def series(
    name: str, unit: str, sizes: list[int], make, tmp: Path, power: int = 1
) -> list[float]:
    """Build each size; the slope is taken against size**power (pixels grow as width**2)."""
    print(f"\n{name}:")
    print(f"  {unit:>10s} {'CPU s':>8s} {'wall s':>8s} {'exit':>5s}")
    cpus = []
    for size in sizes:
        folder = tmp / f"{name}_{size}"
        folder.mkdir()
        target = make(folder, size)
        cpu, wall, code = build(target, folder / "out")
        cpus.append(cpu)
        print(f"  {size:>10d} {cpu:8.2f} {wall:8.2f} {code:>5d}", flush=True)
        shutil.rmtree(folder)
    ends, fit = slope([float(s) ** power for s in sizes], cpus)
    against = f"{unit}^{power}" if power != 1 else unit
    print(f"  log-log slope of CPU time against {against}: {ends:.2f} end to end, {fit:.2f} fitted")
    return cpus


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--series", default="tiling,image,scenes", help="which series, comma-separated")
    p.add_argument("--quick", action="store_true", help="fewer and smaller points")
    p.add_argument("--stages", metavar="SCENE", help="print one build's per-stage CPU seconds")
    ns = p.parse_args()
    if ns.stages:
        spent = stage_split(Path(ns.stages))
        print(" ".join(f"{k}={v:.4f}" for k, v in spent.items()))
        return
    wanted = ns.series.split(",")
    with tempfile.TemporaryDirectory() as name:
        tmp = Path(name)
        if "tiling" in wanted:
            cells = [500, 2000] if ns.quick else [500, 1000, 2000, 4000, 8000]
            series("tiling cells (holes in a disc)", "holes", cells, disc_scene, tmp)
            print_split(disc_scene(tmp, cells[-1]), cells[-1])
        if "image" in wanted:
            widths = [512, 1024] if ns.quick else [512, 1024, 2048, 4096]
            series("image pixels (portrait, photo width)", "px wide", widths, image_scene, tmp, 2)
        if "scenes" in wanted:
            counts = [1, 2] if ns.quick else [1, 2, 4, 8]
            series("scene count (operators.yaml copies)", "scenes", counts, scene_folder, tmp)


if __name__ == "__main__":
    main()
