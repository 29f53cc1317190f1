"""Manufacturability: time per rule on a large design, an editor's one-node edit, the disc.

- large: a 250 x 210 mm card with 3,000 round holes on a 4 mm grid (jittered radii and
  positions, so some webs are too thin) and a few hundred square holes; time per rule,
  shapely's buffer against manifold3d's offset.
- edit: scenes/rosette.yaml (repair on) checked, then its lobe's radius edited as
  bench/editor.py does: the stage's CPU seconds for the edited design with what the first
  check remembered (manufacture/local.py), against the issue's target and a cold check.
- disc: the stage on bench/scaling.py's disc of N holes, cold.
- hostile: review-b's lattice of N square holes on a 4 mm grid whose webs are mostly too
  thin (0.5-1.2 mm for a 0.8 mm limit), thin parts running across every tile: the strip rule
  tile by tile, cold, against the whole paper measured at once, as a ratio (target 1.15x),
  and against the whole paper with its short necks (measure.thin_parts(necks=True), as the
  strip rule measures them).
- strips: the strip rule on every example scene's design and on its repaired design, as the
  rounds of repair check them: measured on the whole paper at once (as before
  manufacture/paper.py), and tile by tile, cold, then the repaired design with what the first
  check remembered.

Times are CPU seconds (the machine is shared: wall time measures the others too), printed
with the load average.
Run: python bench/manufacture.py [--only large,edit,disc,hostile,strips] [--holes 2000,8000]
     [--lattice 2000,8000]
"""

from __future__ import annotations

import argparse
import os
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import shapely
from shapely.geometry import Point, box

from papercut_compiler.context import Sheet
from papercut_compiler.manufacture import measure, rules
from papercut_compiler.manufacture.repair import repair
from papercut_compiler.manufacture.settings import RULES, Material
from papercut_compiler.regions import as_region


def large_design():
    rng = np.random.default_rng(0)
    holes = []
    for i in range(60):
        for j in range(50):
            c = (5 + i * 4.0 + rng.uniform(-0.3, 0.3), 5 + j * 4.0 + rng.uniform(-0.3, 0.3))
            if (i + j) % 9 == 0:
                s = rng.uniform(1.0, 1.6)
                holes.append(box(c[0] - s, c[1] - s, c[0] + s, c[1] + s))
            else:
                holes.append(Point(c).buffer(rng.uniform(1.2, 1.85), quad_segs=8))
    return as_region(box(0, 0, 250, 210).difference(shapely.union_all(holes)))


def timed(fn, *args):
    # CPU time of this process: the machine is shared, and wall time then measures the others
    t = time.process_time()
    out = fn(*args)
    return time.process_time() - t, out


ROOT = Path(__file__).resolve().parent.parent

EDIT_TARGET = 1.2
"""CPU seconds for the stage after a one-node edit of the rosette, so that its full check
takes under 2 s idle (issue #11)."""

BASELINE = {"edit": 2.40, "disc 8000": 14.56}
"""The stage's CPU seconds before the tiled hole rule and the vectorised loops (main at
9cdd3b1, measured at load 13 with the same calls): the rosette's edit re-measured everything."""


def _stage(scene_text: str, folder: Path, name: str):
    """The scene's region, material, sheet and tolerance, evaluated (not timed)."""
    from papercut_compiler.context import Sheet
    from papercut_compiler.manufacture.settings import effective_material
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    path = folder / name
    path.write_text(scene_text, encoding="utf-8")
    loaded, graph = check_scene(path)
    region, _, _ = evaluate_scene(loaded, graph)
    scene = loaded.scene
    sheet = Sheet(scene.sheet.width, scene.sheet.height, scene.sheet.margin)
    return region, effective_material(scene), sheet, scene.tolerance


def _measure(args) -> tuple[float, float, object]:
    from papercut_compiler.manufacture.stage import manufacturability

    t, w = time.process_time(), time.perf_counter()
    m = manufacturability(args[0], args[1], args[2], None, None, args[3])
    return time.process_time() - t, time.perf_counter() - w, m


def edit(folder: Path) -> None:
    from papercut_compiler.manufacture import local, paper

    text = (ROOT / "scenes" / "rosette.yaml").read_text(encoding="utf-8")
    print(f"\nrosette.yaml, one node edited (load {os.getloadavg()[0]:.1f}):")
    opened = _stage(text, folder, "rosette.yaml")
    edited = _stage(text.replace("radius: 4.5", "radius: 4.45", 1), folder, "edited.yaml")
    local.clear()
    paper.clear()
    cpu, wall, m = _measure(opened)
    print(
        f"  the opened design, cold: {cpu:.2f} s CPU ({wall:.2f} s wall), {len(m.changes)} repairs"
    )
    cpu, wall, m = _measure(edited)
    base = BASELINE["edit"]
    print(
        f"  the edited design, after it: {cpu:.2f} s CPU ({wall:.2f} s wall), "
        f"{len(m.changes)} repairs, {len(m.violations)} violations; target {EDIT_TARGET} s: "
        f"{cpu / EDIT_TARGET:.2f}x the target ({'met' if cpu <= EDIT_TARGET else 'MISSED'}), "
        f"{base / cpu:.1f}x faster than before ({base} s)"
    )
    local.clear()
    paper.clear()
    cpu, wall, _ = _measure(edited)
    print(f"  the edited design, cold: {cpu:.2f} s CPU ({wall:.2f} s wall)")


def disc(folder: Path, sizes: list[int]) -> None:
    from papercut_compiler.manufacture import local, paper

    sys.path.insert(0, str(ROOT / "bench"))
    from scaling import disc_scene

    print(
        f"\nthe disc of holes (bench/scaling.py), the stage cold (load {os.getloadavg()[0]:.1f}):"
    )
    for n in sizes:
        args = _stage(disc_scene(folder, n).read_text(encoding="utf-8"), folder, f"disc{n}.yaml")
        local.clear()
        paper.clear()
        cpu, wall, m = _measure(args)
        base = BASELINE.get(f"disc {n}")
        than = f", {base / cpu:.1f}x faster than before ({base} s)" if base else ""
        holes = len(args[0].polygon.interiors)
        print(
            f"  {holes} holes: {cpu:.2f} s CPU ({wall:.2f} s wall), {len(m.violations)} violations,"
            f" {len(m.changes)} repairs{than}"
        )


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument(
        "--only", default="large,edit,disc,hostile,strips", help="which parts, comma-separated"
    )
    p.add_argument("--holes", default="2000,8000", help="the disc's sizes, comma-separated")
    p.add_argument("--lattice", default="2000", help="the hostile lattice's sizes (8000: 80 s)")
    ns = p.parse_args()
    parts = set(ns.only.split(","))
    if "large" in parts:
        large()
    with tempfile.TemporaryDirectory() as tmp:
        if "edit" in parts:
            edit(Path(tmp))
        if "disc" in parts:
            disc(Path(tmp), [int(n) for n in ns.holes.split(",")])
    if "hostile" in parts:
        hostile([int(n) for n in ns.lattice.split(",")])
    if "strips" in parts:
        strips()


def lattice(n: int):
    """review-b's hostile design (/tmp/review-b/hostile.py): n square holes on a 4 mm grid,
    each with webs of a random width in 0.5-1.2 mm, on the floating-point grid."""
    rng = np.random.default_rng(1)
    k = int(np.sqrt(n))
    holes = []
    for i in range(k):
        for j in range(n // k):
            s = (4.0 - rng.uniform(0.5, 1.2)) / 2
            c = (5 + i * 4.0, 5 + j * 4.0)
            holes.append(box(c[0] - s, c[1] - s, c[0] + s, c[1] + s))
    paper = box(0, 0, 10 + k * 4.0, 10 + (n // k) * 4.0)
    polygon = as_region(paper.difference(shapely.union_all(holes)), 0.02).polygon
    return shapely.set_precision(polygon, 0.0, mode="pointwise")


def hostile(sizes: list[int]) -> None:
    from papercut_compiler.manufacture import paper

    limit = 0.8

    def keep(p):
        return rules._counts(p, limit)

    print(f"\nthe strip rule on a lattice of thin webs (load {os.getloadavg()[0]:.1f}), CPU s:")
    for n in sizes:
        polygon = lattice(n)
        paper.clear()
        t, tiled = timed(
            paper.thin_paper, polygon, limit / 2, "shapely", keep, rules.REACH * limit, "b"
        )
        paper.clear()
        w, found = timed(
            measure.thin_parts, polygon, limit / 2, "shapely", keep, True, rules.REACH * limit
        )
        # the strip rule looks for short necks too (thin_paper's windows, necks=True)
        args = (polygon, limit / 2, "shapely", keep, True, rules.REACH * limit)
        w2, _ = timed(measure.thin_parts, *args, measure.RINGS, False, False, True)
        ratio = t / w
        print(
            f"  {n} holes: tiles {t:.2f} s, whole paper {w:.2f} s: {ratio:.2f}x (target 1.15x:"
            f" {'met' if ratio <= 1.15 else 'MISSED'}), {len(tiled)} parts ({len(found)} whole);"
            f" the whole paper with its short necks {w2:.2f} s: {t / w2:.2f}x"
        )


def strips() -> None:
    from papercut_compiler.context import Sheet
    from papercut_compiler.errors import DesignError, SceneError
    from papercut_compiler.manufacture import paper
    from papercut_compiler.manufacture.settings import effective_material
    from papercut_compiler.pipeline import check_scene, evaluate_scene

    print(f"\nthe strip rule on the example scenes (load {os.getloadavg()[0]:.1f}), CPU s:")
    print(f"{'scene':>32} {'whole':>7} {'tiles':>7} {'re-check':>9} {'cold':>6} {'found':>6}")
    total = {"whole": 0.0, "tiles": 0.0}
    for path in sorted((ROOT / "scenes").rglob("*.yaml")):
        try:
            loaded, graph = check_scene(path)
            region, _, _ = evaluate_scene(loaded, graph)
        except (DesignError, SceneError):
            continue
        scene = loaded.scene
        material = effective_material(scene)
        sheet = Sheet(scene.sheet.width, scene.sheet.height, scene.sheet.margin)
        fixed, _ = repair(region, material, sheet)
        limit = material.min_strip

        def keep(p, limit=limit):
            return rules._counts(p, limit)

        def whole(polygon, limit=limit, keep=keep):
            return measure.thin_parts(polygon, limit / 2, keep=keep, tips=rules.REACH * limit)

        def tiles(polygon, limit=limit, keep=keep):
            return paper.thin_paper(
                polygon, limit / 2, measure.BACKEND, keep, rules.REACH * limit, "bench"
            )

        w1, found = timed(whole, region.polygon)
        w2, _ = timed(whole, fixed.polygon)
        paper.clear()
        t1, tiled = timed(tiles, region.polygon)
        t2, _ = timed(tiles, fixed.polygon)
        paper.clear()
        t3, _ = timed(tiles, fixed.polygon)
        assert len(tiled) == len(found), f"{path.name}: {len(tiled)} parts, {len(found)} before"
        total["whole"] += w1 + w2
        total["tiles"] += t1 + t2
        name = str(path.relative_to(ROOT / "scenes"))
        print(f"{name:>32} {w1 + w2:>7.3f} {t1:>7.3f} {t2:>9.3f} {t3:>6.3f} {len(found):>6}")
    ratio = total["tiles"] / total["whole"]
    print(
        f"{'all':>32} {total['whole']:>7.2f} {total['tiles']:>7.2f} (design and re-check: "
        f"{ratio:.2f}x the whole paper's; target 0.5x: {'met' if ratio <= 0.5 else 'MISSED'})"
    )


def large() -> None:
    region = large_design()
    poly = region.polygon
    sheet, material = Sheet(260, 220, 5), Material()
    print(
        f"design: {len(poly.interiors)} holes, {shapely.get_num_coordinates(poly)} vertices; "
        f"material: bridge {material.min_bridge}, strip {material.min_strip}, "
        f"hole {material.min_hole}, web {material.min_web} mm"
    )
    print("\nthe primitives on the whole design (manifold3d times include conversion):")
    print(f"{'':>8} {'r (mm)':>7} {'shapely s':>10} {'manifold s':>11} {'ratio':>6}")
    for r in (0.25, 1.0, 3.0):
        for name, fn, arg in (("erode", measure.offset, -r), ("open", measure.opening, r)):
            ts, _ = timed(fn, poly, arg, "shapely")
            tm, _ = timed(fn, poly, arg, "manifold")
            print(f"{name:>8} {r:>7} {ts:>10.2f} {tm:>11.2f} {tm / ts:>6.1f}")
    print("\ntime per rule (s), and what it found:")
    print(f"{'rule':>14} {'shapely':>8} {'manifold':>9} {'ratio':>6} {'found':>6}")
    totals = {"shapely": 0.0, "manifold": 0.0}
    for rule in RULES:
        row = {}
        for backend in ("shapely", "manifold"):
            t, found = timed(rules.CHECKS[rule], poly, material, sheet, "error", backend)
            row[backend] = (t, len(found))
            totals[backend] += t
        (ts, n), (tm, m) = row["shapely"], row["manifold"]
        assert n == m, f"backends disagree on {rule}: {n} vs {m}"
        print(f"{rule:>14} {ts:>8.2f} {tm:>9.2f} {tm / ts:>6.1f} {n:>6}")
    ratio = totals["manifold"] / totals["shapely"]
    print(f"{'all rules':>14} {totals['shapely']:>8.2f} {totals['manifold']:>9.2f} {ratio:>6.1f}")
    t, found = timed(rules.check_manufacturable, region, material, sheet)
    print(
        f"\ncheck_manufacturable (default backend {measure.BACKEND}): {t:.2f} s, {len(found)} violations"
    )
    t, (fixed, changes) = timed(repair, region, material, sheet)
    t2, left = timed(rules.check_manufacturable, fixed, material, sheet)
    print(f"repair: {t:.2f} s, {len(changes)} changes; re-check {t2:.2f} s, {len(left)} left")


if __name__ == "__main__":
    main()
