"""Manufacturability on a large design: time per rule, shapely's buffer against manifold3d's offset.

A 250 x 210 mm card with 3,000 round holes on a 4 mm grid (jittered radii and positions, so
some webs are too thin) and a few hundred square holes. Times are CPU seconds.
Run: python bench/manufacture.py
"""

from __future__ import annotations

import time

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


def main() -> None:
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
