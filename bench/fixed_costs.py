"""Where a cold build of each example scene spends its time, stage by stage.

    python bench/fixed_costs.py [SCENE ...]      # default: scenes/portrait.yaml (512 px)
    python bench/fixed_costs.py --all            # every scene under scenes/, slowest first
    python bench/fixed_costs.py --all --detail   # ... and every span of every scene

Each scene is built in a fresh process with no cache (the imports are part of a cold build),
by `pipeline.compile_scene`, as `papercut build` does without writing the files. The stages
are timed by wrapping their functions; a span's time is its own, without the spans called
inside it (the curve fit is not in "emit pdf", the image's steps are not in its leaf), so the
columns add up to the build. "rest" is what no span covers (the evaluator's and the
pipeline's own work, lazy imports inside stages). "preview" is the PNG of the design, made
after the build and not part of it unless the scene asks for PNG (a layered scene's light box
is its own column: it is one of its outputs).

Figures are CPU milliseconds (`time.process_time`); the machine is shared, so CPU is the
steadier figure; each scene's wall time and the load average are printed too. A scene's CPU
and wall seconds are its process's without the preview; "start" is the rest of the process
that is not the build (the interpreter's start-up, `site`, this script's own imports, the exit).
The summary prints the 2-second target's misses and the build minus its imports (what a `-j 1`
batch, which imports once, pays per scene), and whether the package's modules had bytecode:
without it (PYTHONDONTWRITEBYTECODE set and no `__pycache__`), every process compiles each
module it imports, which is part of "imports".
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent

P = "papercut_compiler."
IMG = P + "image.pipeline"
SPANS = (
    (P + "pipeline", "check_scene", "parse/check"),
    (P + "pipeline", "evaluate_scene", "evaluate"),
    (IMG, "read_image", "image read"),
    (IMG, "foreground", "image foreground"),
    (IMG, "upsampled", "image upsample"),
    (IMG, "blur", "image threshold"),
    (IMG, "value", "image threshold"),
    (IMG, "layer", "image threshold"),
    (IMG, "multilayer_threshold", "image threshold"),
    (IMG, "outline_within", "image limits"),
    (IMG, "parts_within", "image limits"),
    (IMG, "connect_components", "image connect"),
    (IMG, "widen_thin", "image widen/close"),
    (IMG, "close_twice", "image widen/close"),
    (IMG, "vectorize", "image trace"),
    (P + "manufacture.stage", "manufacturability", "mfg other"),
    (P + "manufacture.provenance", "attribute", "mfg other"),
    (P + "manufacture.rules", "check_manufacturable", "mfg other"),
    (P + "manufacture.repair", "repair_checked", "repair"),
    (P + "plan", "plan_cuts", "plan"),
    (P + "devices.sheets", "plan_sheets", "plan"),
    (P + "curves", "fit_paths", "fit"),
    (P + "emit.pdf", "emit", "emit pdf"),
    (P + "emit.svg", "emit", "emit svg"),
    (P + "emit.hpgl", "emit", "emit hpgl"),
    (P + "emit.gpgl", "emit", "emit gpgl"),
    (P + "emit.dxf", "emit", "emit dxf"),
    (P + "emit.png", "emit", "emit png"),
    (P + "emit.report", "report", "report"),
    (P + "layers.build", "compile_layered", "layers other"),
    (P + "layers.lightbox", "render_lightbox", "lightbox"),
    (P + "layers.pdf", "combined_pdf", "emit pdf"),
)
"""(module, function, label): the spans timed. Node kinds (each leaf kind, the operators) and
the manufacturability rules are added from their tables."""

NODE_GROUPS = {
    "operators": "operators",
    "transforms": "operators",
    "symmetry.node": "symmetry",
    "bridge.node": "bridge",
    "layers.depth": "depth",
}
"""A node kind's module -> its span; any other kind is a leaf, timed under its own name."""


def child(scene: str) -> None:
    """Build `scene` with every span timed and print the figures as one JSON line.

    Every module's import is a span of its own ("imports"), wherever it happens: the import
    machinery's loaders are wrapped, and the functions in SPANS are wrapped as soon as their
    module has run (so that a module importing one by name gets the wrapper)."""
    import functools
    import importlib
    from importlib import machinery

    own: dict[str, list[float]] = {}  # label -> [wall, cpu, calls], without nested spans
    stack: list[list[float]] = []

    def wrap(fn, label: str):
        if getattr(fn, "_span", None):
            return fn

        @functools.wraps(fn)
        def timed(*args, **kwargs):
            t, c = time.perf_counter(), time.process_time()
            stack.append([0.0, 0.0])
            try:
                return fn(*args, **kwargs)
            finally:
                w, p = time.perf_counter() - t, time.process_time() - c
                inner = stack.pop()
                row = own.setdefault(label, [0.0, 0.0, 0])
                row[0] += w - inner[0]
                row[1] += p - inner[1]
                row[2] += 1
                if stack:
                    stack[-1][0] += w
                    stack[-1][1] += p

        timed._span = label
        return timed

    targets: dict[str, list[tuple[str, str]]] = {}
    for module, attr, label in SPANS:
        targets.setdefault(module, []).append((attr, label))

    def ran(module) -> None:
        """Wrap what `module` defines that is timed, now that it has run."""
        name = module.__name__
        for attr, label in targets.get(name, ()):
            setattr(module, attr, wrap(getattr(module, attr), label))
        if name == P + "manufacture.rules":
            for rule, fn in list(module.CHECKS.items()):
                module.CHECKS[rule] = wrap(fn, f"rule {rule}")
        if name == P + "registry":
            module.KINDS = _TimedKinds(module.KINDS, wrap)

    base = machinery.SourceFileLoader.__mro__[2]  # _LoaderBasics: exec_module of .py files
    exec_py = base.exec_module
    create_so = machinery.ExtensionFileLoader.create_module
    exec_so = machinery.ExtensionFileLoader.exec_module

    def exec_module(self, module):
        exec_py(self, module)
        ran(module)

    base.exec_module = wrap(exec_module, "imports")
    machinery.ExtensionFileLoader.create_module = wrap(create_so, "imports")
    machinery.ExtensionFileLoader.exec_module = wrap(exec_so, "imports")

    import gc

    t, c = time.perf_counter(), time.process_time()
    from papercut_compiler.cli import GC_THRESHOLD

    gc.set_threshold(*GC_THRESHOLD)  # as `papercut` does (cli.run), before its imports
    from papercut_compiler.pipeline import compile_scene

    build = compile_scene(scene)
    total = (time.perf_counter() - t, time.process_time() - c)
    spans = {label: list(row) for label, row in own.items()}  # the build's, not the preview's
    preview = None
    scene_model = build.loaded.scene
    layered = any(name.endswith(".lightbox.png") for name in build.files)
    if not layered and not any(name.endswith(".png") for name in build.files):
        from papercut_compiler.emit import Job

        png = importlib.import_module(P + "emit.png").emit
        sheet = (scene_model.sheet.width, scene_model.sheet.height)
        job = Job(scene_model.name, build.region, build.plan, sheet, scene_model.machine)
        t, c = time.perf_counter(), time.process_time()
        png(job)
        preview = (time.perf_counter() - t, time.process_time() - c)
    print(json.dumps({"build": total, "spans": spans, "preview": preview}))
    gc.freeze()  # as `papercut` does (cli.run): its exit does not free the build's objects


class _TimedKinds(dict):
    """registry.KINDS whose entries, as they are registered, have their evaluation timed: a
    leaf kind under its own name, the other kinds by NODE_GROUPS."""

    def __init__(self, kinds: dict, wrap):
        super().__init__()
        self._wrap = wrap
        for name, kind in kinds.items():
            self[name] = kind

    def __setitem__(self, name, kind) -> None:
        from dataclasses import replace

        group = NODE_GROUPS.get(kind.evaluate.__module__.removeprefix(P), f"leaf {name}")
        super().__setitem__(name, replace(kind, evaluate=self._wrap(kind.evaluate, group)))


COLUMNS = (
    ("start", ()),
    ("imports", ("imports",)),
    ("parse/check", ("parse/check",)),
    ("leaves", ("leaf ",)),
    ("image: fg", ("image foreground",)),
    ("thr", ("image threshold",)),
    ("connect", ("image connect",)),
    ("trace", ("image trace",)),
    ("img other", ("image ",)),
    ("operators", ("operators",)),
    ("sym/bridge/depth", ("symmetry", "bridge", "depth")),
    ("rules", ("rule ",)),
    ("repair", ("repair",)),
    ("mfg other", ("mfg other",)),
    ("plan", ("plan",)),
    ("fit", ("fit",)),
    ("pdf", ("emit pdf",)),
    ("svg", ("emit svg",)),
    ("hpgl", ("emit hpgl",)),
    ("other emit", ("emit ", "lightbox", "report")),
    ("layers", ("layers other",)),
    ("evaluate", ("evaluate",)),
)
"""The table's columns: (heading, label prefixes), each label in the first column that takes it."""


def run(scene: str) -> dict:
    """The figures of one cold build of `scene`, in a fresh process: the process's own CPU
    time (start-up included) and wall time as "process", the spans inside it."""
    import resource

    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    out = subprocess.run(
        [sys.executable, __file__, "--child", scene], capture_output=True, text=True, cwd=ROOT
    )
    wall = time.perf_counter() - t
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if out.returncode != 0:
        raise SystemExit(f"{scene}: the build failed:\n{out.stderr[-2000:]}")
    data = json.loads(out.stdout.strip().splitlines()[-1])
    cpu = after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime
    preview = data["preview"] or (0.0, 0.0)  # made after the build, in the same process
    data["scene"], data["process"] = scene, (wall - preview[0], cpu - preview[1])
    return data


def bytecode() -> str:
    """Whether the package's modules have bytecode a fresh process can load, as one line: a
    module without a current `.pyc` is compiled again by every process that imports it."""
    from importlib.util import cache_from_source

    sources = sorted((ROOT / "papercut_compiler").rglob("*.py"))
    stale = []
    for source in sources:
        cached = Path(cache_from_source(str(source)))
        if not cached.exists() or cached.stat().st_mtime < source.stat().st_mtime:
            stale.append(source)
    if not stale:
        return f"bytecode: all {len(sources)} modules of papercut_compiler have a current .pyc"
    why = ("PYTHONDONTWRITEBYTECODE is set, so nothing writes them"
           if os.environ.get("PYTHONDONTWRITEBYTECODE") else "the first process writes them")
    return (f"bytecode: {len(stale)} of {len(sources)} modules of papercut_compiler have no current "
            f".pyc ({why}): each process compiles the ones it imports, inside 'imports'; "
            f"`python -m compileall -q papercut_compiler` writes them")


def columns(data: dict) -> dict[str, float]:
    """CPU seconds per column for one scene, and the names inside the grouped columns."""
    cells: dict[str, float] = {name: 0.0 for name, _ in COLUMNS}
    cells["start"] = data["process"][1] - data["build"][1]
    parts: dict[str, list[tuple[str, float]]] = {}
    for label, (_, cpu, _calls) in data["spans"].items():
        for name, prefixes in COLUMNS[1:]:
            if any(label == p or (p.endswith(" ") and label.startswith(p)) for p in prefixes):
                cells[name] += cpu
                parts.setdefault(name, []).append((label.split(" ", 1)[-1], cpu))
                break
    cells["rest"] = data["build"][1] - sum(cells[name] for name, _ in COLUMNS[1:])
    data["parts"] = parts
    return cells


def ms(seconds: float) -> str:
    return f"{seconds * 1000:.0f}"


def grouped(parts: list[tuple[str, float]] | None) -> str:
    """`text 310, motifs 120`: the biggest parts of a grouped column (ms), at most three."""
    if not parts:
        return ""
    top = sorted(parts, key=lambda p: -p[1])
    text = ", ".join(f"{name} {ms(cpu)}" for name, cpu in top[:3] if cpu >= 0.0005)
    return text + (", ..." if len(top) > 3 else "")


def table(results: list[dict]) -> str:
    """The markdown table, slowest scene (CPU) first, and a row of sums."""
    heads = ["scene", "CPU s", "wall s", *(name for name, _ in COLUMNS), "rest", "preview"]
    lines = ["| " + " | ".join(heads) + " |", "|" + "---|" * len(heads)]
    sums = {name: 0.0 for name in heads[3:]}
    cpu_sum = wall_sum = 0.0
    for data in sorted(results, key=lambda d: -d["process"][1]):
        cells = columns(data)
        wall, cpu = data["process"]
        cpu_sum, wall_sum = cpu_sum + cpu, wall_sum + wall
        scene = Path(data["scene"])
        name = scene.relative_to("scenes").as_posix() if scene.parts[0] == "scenes" else scene.name
        row = [name, f"{cpu:.2f}", f"{wall:.2f}"]
        for name, _ in COLUMNS:
            sums[name] += cells[name]
            text = ms(cells[name])
            if name in ("leaves", "rules") and data["parts"].get(name):
                text += f" ({grouped(data['parts'][name])})"
            row.append(text if cells[name] >= 0.0005 else "")
        sums["rest"] += cells["rest"]
        row.append(ms(cells["rest"]))
        preview = data["preview"][1] if data["preview"] else 0.0
        sums["preview"] += preview
        row.append(ms(preview) if data["preview"] else "")
        lines.append("| " + " | ".join(row) + " |")
    total = ["**sum**", f"{cpu_sum:.2f}", f"{wall_sum:.2f}", *(ms(sums[h]) for h in heads[3:])]
    lines.append("| " + " | ".join(total) + " |")
    return "\n".join(lines)


def detail(data: dict) -> str:
    """Every span of one scene: CPU and wall ms and calls, biggest first."""
    lines = [f"{data['scene']}: process {ms(data['process'][1])} ms CPU "
             f"({ms(data['process'][0])} ms wall), of which the build "
             f"{ms(data['build'][1])} ms CPU ({ms(data['build'][0])} ms wall)"]
    for label, (wall, cpu, calls) in sorted(data["spans"].items(), key=lambda s: -s[1][1]):
        lines.append(f"  {label:28s} {ms(cpu):>7s} ms CPU {ms(wall):>7s} ms wall  {calls:4d} calls")
    return "\n".join(lines)


def main() -> None:
    import argparse

    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("scenes", nargs="*", help="scene files (default: scenes/portrait.yaml)")
    p.add_argument("--all", action="store_true", help="every scene under scenes/")
    p.add_argument("--detail", action="store_true", help="also print every span of every scene")
    p.add_argument("--json", help="also write the raw figures to this file")
    p.add_argument("--child", help=argparse.SUPPRESS)
    ns = p.parse_args()
    if ns.child:
        child(ns.child)
        return
    found = sorted(q.relative_to(ROOT).as_posix() for q in (ROOT / "scenes").rglob("*.yaml"))
    chosen = found if ns.all else ns.scenes or ["scenes/portrait.yaml"]
    load = os.getloadavg()[0]
    compiled = bytecode()  # before the children run, which may write .pyc files
    start = time.perf_counter()
    results = []
    for scene in chosen:
        results.append(run(scene))
        if ns.detail:
            print(detail(results[-1]), flush=True)
    print(f"\ncold builds, one fresh process each, no cache; CPU ms per stage (load {load:.1f} "
          f"at the start, {os.getloadavg()[0]:.1f} at the end, {time.perf_counter() - start:.0f} s)\n")
    print(table(results))
    cpu = [(d["scene"], d["process"][1]) for d in results]
    over = [f"{Path(s).stem} {c:.2f}" for s, c in sorted(cpu, key=lambda e: -e[1]) if c >= 2.0]
    print(f"\n{len(over)} of {len(cpu)} scenes at 2 s CPU or more: {', '.join(over) or 'none'}")
    builds = sum(d["build"][1] - d["spans"].get("imports", [0, 0])[1] for d in results)
    fixed = sum(d["process"][1] - d["build"][1] + d["spans"].get("imports", [0, 0])[1] for d in results)
    print(f"sum of the builds without start-up and imports: {builds:.2f} s CPU "
          f"(start-up and imports: {fixed / len(results):.2f} s CPU a scene)")
    print(compiled)
    if ns.json:
        Path(ns.json).write_text(json.dumps(results, indent=1))


if __name__ == "__main__":
    main()
