"""Cut planning on 5,000 closed paths: design order vs nearest neighbour on start points vs
vpype's `linesort` vs ours; and plan.py's numpy neighbour search against scipy's cKDTree.

The design: a 560 x 380 mm outline holding 4,600 small holes (polygons of 6..40 vertices, in
random order, random start vertices), 200 of them large enough to hold two islands each.
Target (issue 5): at least 15% less travel than nearest neighbour on start points, inner first
kept, under 1.5 s. The peer: vpype 1.15's `linesort` and `linesort --two-opt` on the same
closed paths (each a polyline back to its start), run by a Python that has vpype (`--vpype
PYTHON`, default this one; skipped, saying so, when it cannot import vpype). linesort knows
nothing of nesting, so the bench counts the cuts it puts after the cut that encloses them.
The neighbour search (the candidate moves of 2-opt and Or-opt, three searches a plan) is timed
against cKDTree on the plan's start points, and its extra cost against the import of
scipy.spatial that it saves every build without a photograph.

    python bench/plan.py [--vpype /path/to/venv/bin/python]
"""

from __future__ import annotations

import argparse
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from scipy.spatial import cKDTree

sys.path.insert(0, str(Path(__file__).resolve().parents[1]))

from papercut_compiler.devices.settings import Machine  # noqa: E402
from papercut_compiler.plan import _neighbours, nesting, plan_paths  # noqa: E402


def ring(rng, cx, cy, r, m, wobble=0.3):
    """An irregular star-shaped polygon of m vertices, its start vertex at random."""
    a = (np.arange(m) + rng.uniform(-0.4, 0.4, m)) * (2 * np.pi / m)
    rr = r * rng.uniform(1 - wobble, 1.0, m)
    pts = np.column_stack([cx + rr * np.cos(a), cy + rr * np.sin(a)])
    return np.roll(pts, -int(rng.integers(m)), axis=0)


def design(n_paths=5000, n_big=200, seed=5):
    """An outline, holes on a jittered grid, some holes holding two islands; shuffled."""
    rng = np.random.default_rng(seed)
    rings = [np.array([[20.0, 10.0], [580.0, 10.0], [580.0, 390.0], [20.0, 390.0]])]
    n_cells = n_paths - 1 - 2 * n_big
    cols = 80
    rows = int(np.ceil(n_cells / cols))
    p = min(540 / cols, 360 / rows)
    cells = [(i, j) for j in range(rows) for i in range(cols)][:n_cells]
    big = set(rng.choice(len(cells), n_big, replace=False).tolist())
    for k, (i, j) in enumerate(cells):
        x, y = 30 + (i + 0.5) * p, 20 + (j + 0.5) * p
        if k in big:
            rings.append(ring(rng, x, y, 0.48 * p, int(rng.integers(16, 41)), wobble=0.12))
            for dx in (-0.2, 0.2):
                rings.append(ring(rng, x + dx * p, y, 0.1 * p, int(rng.integers(6, 12))))
        else:
            rings.append(ring(rng, x, y, 0.45 * p, int(rng.integers(6, 41))))
    order = rng.permutation(len(rings))
    return [rings[i] for i in order]


def travel(seq, home):
    pts = np.vstack([home, *seq, home])
    return float(np.hypot(*np.diff(pts, axis=0).T).sum())


def nn_start_points(rings, parent):
    """Nearest neighbour on each path's given start point, inner first (the baseline)."""
    n = len(rings)
    starts = np.array([r[0] for r in rings])
    waiting = np.bincount(parent[parent >= 0], minlength=n)
    done = np.zeros(n, bool)
    cur, seq = np.zeros(2), []
    tree = cKDTree(starts)
    for _ in range(n):
        k = 8
        while True:
            _, j = tree.query(cur, k=min(k, n))
            j = np.atleast_1d(j)
            ok = ~done[j] & (waiting[j] == 0)
            if ok.any() or k >= n:
                break
            k *= 4
        if ok.any():
            c = int(j[np.argmax(ok)])
        else:
            free = np.flatnonzero(~done & (waiting == 0))
            c = int(free[np.argmin(np.hypot(*(starts[free] - cur).T))])
        done[c] = True
        seq.append(starts[c])
        cur = starts[c]
        if parent[c] >= 0:
            waiting[parent[c]] -= 1
    return travel(seq, np.zeros(2))


VPYPE = """
import sys, time
import numpy as np
import vpype, vpype_cli

data = np.load(sys.argv[1])
pts, offs = data["pts"], data["offs"]
out = {}
for name, cmd in (("plain", "linesort"), ("two_opt", "linesort --two-opt")):
    lines = vpype.LineCollection()
    for a, b in zip(offs[:-1], offs[1:]):
        lines.append(pts[a:b])
    doc = vpype.Document()
    doc.add(lines, 1)
    t = time.perf_counter()
    done = vpype_cli.execute(cmd, document=doc)
    out[name + "_seconds"] = np.array(time.perf_counter() - t)
    got = list(done.layers[1])
    out[name + "_first"] = np.array([line[0] for line in got])
    out[name + "_last"] = np.array([line[-1] for line in got])
np.savez(sys.argv[2], **out)
"""


def vpype_linesort(rings, parent, python: str) -> list[tuple[str, float, float, int]] | str:
    """(command, travel mm, seconds, cuts after their parent) for vpype's linesort with and
    without --two-opt on `rings` as closed polylines, or why it could not be run."""
    with tempfile.TemporaryDirectory() as tmp:
        src, dst = Path(tmp) / "in.npz", Path(tmp) / "out.npz"
        closed = [np.vstack([r, r[:1]]) for r in rings]
        pts = np.concatenate([c[:, 0] + 1j * c[:, 1] for c in closed])
        offs = np.concatenate([[0], np.cumsum([len(c) for c in closed])])
        np.savez(src, pts=pts, offs=offs)
        done = subprocess.run(
            [python, "-c", VPYPE, str(src), str(dst)], capture_output=True, text=True
        )
        if done.returncode:
            return f"vpype not run ({done.stderr.strip().splitlines()[-1] if done.stderr else done.returncode})"
        got = np.load(dst)
        # each output polyline is an input ring, maybe reversed: same first point either way
        key = {complex(r[0, 0], r[0, 1]): k for k, r in enumerate(rings)}
        out = []
        for name, label in (("plain", "linesort"), ("two_opt", "linesort --two-opt")):
            first, last = got[name + "_first"], got[name + "_last"]
            order = [key[complex(z)] for z in first]
            assert sorted(order) == list(range(len(rings)))
            hops = np.abs(np.r_[first, 0] - np.r_[0, last]).sum()
            pos = np.empty(len(rings), dtype=np.int64)
            pos[order] = np.arange(len(rings))
            broken = int(sum(pos[i] > pos[p] for i, p in enumerate(parent) if p >= 0))
            out.append((label, float(hops), float(got[name + "_seconds"]), broken))
        return out


def neighbour_search(points: np.ndarray, k: int = 8, repeat: int = 5) -> tuple[float, float]:
    """CPU seconds of plan.py's numpy neighbour search and of scipy's cKDTree (the search it
    replaced) on the same points, best of `repeat`; both give the same lists, ties aside."""
    ours, tree = [], []
    for _ in range(repeat):
        t = time.process_time()
        _neighbours(points, k).tolist()
        ours.append(time.process_time() - t)
        t = time.process_time()
        cKDTree(points).query(points, k=k + 1)[1][:, 1:].tolist()
        tree.append(time.process_time() - t)
    return min(ours), min(tree)


def scipy_import_seconds() -> float:
    """CPU seconds a fresh process spends importing scipy.spatial after numpy and shapely
    (what a build without a photograph no longer pays)."""
    code = (
        "import time, numpy, shapely\n"
        "t = time.process_time()\n"
        "import scipy.spatial\n"
        "print(time.process_time() - t)\n"
    )
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    return float(done.stdout)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--vpype", default=sys.executable, help="a Python that can import vpype")
    ns = ap.parse_args()
    rings = design()
    parent, depth = nesting(rings)
    home = np.zeros(2)
    design_order = travel([r[0] for r in rings], home)
    t0 = time.perf_counter()
    nn = nn_start_points(rings, parent)
    t_nn = time.perf_counter() - t0
    # Like for like with the baseline: the knife comes up where it went down (no overcut).
    settings = Machine(overcut=0, blade_offset=0).settings()
    times, cpus = [], []
    for _ in range(3):  # best of three: the machine is shared
        t0, c0 = time.perf_counter(), time.process_time()
        plan = plan_paths(rings, (600.0, 400.0), settings)
        times.append(time.perf_counter() - t0)
        cpus.append(time.process_time() - c0)
    t_ours, c_ours = min(times), min(cpus)
    pos = {c.source: k for k, c in enumerate(plan.cuts)}
    inner_first = all(pos[i] < pos[int(p)] for i, p in enumerate(parent) if p >= 0)
    peers = vpype_linesort(rings, parent, ns.vpype)
    print(f"paths: {len(rings)} (depths: {np.bincount(depth).tolist()})")
    print(f"design order (inner first ignored):  {design_order:10.0f} mm")
    print(f"nearest neighbour on start points:   {nn:10.0f} mm  ({t_nn:.2f} s)")
    if isinstance(peers, str):
        print(peers)
    else:
        for label, mm, secs, broken in peers:
            print(
                f"vpype {label + ':':28s}{mm:10.0f} mm  ({secs:.2f} s wall; {broken} cuts after their "
                f"parent); ours is {100 * (1 - plan.travel / mm):.1f}% less"
            )
    print(
        f"ours (NN on every vertex, 2-opt, Or-opt): {plan.travel:4.0f} mm  ({c_ours:.2f} s CPU, "
        f"{t_ours:.2f} s wall, best of 3; wall runs {', '.join(f'{t:.2f}' for t in times)})"
    )
    print(
        f"ours vs NN on start points: {100 * (1 - plan.travel / nn):.1f}% less travel (target >= 15%)"
    )
    print(f"ours vs design order: {100 * (1 - plan.travel / design_order):.1f}% less travel")
    print(
        f"inner first kept: {inner_first}; {c_ours:.2f} s CPU = {c_ours / 1.5:.2f}x the 1.5 s "
        f"target (under it: {c_ours < 1.5})"
    )
    starts = np.array([c.points[0] for c in plan.cuts])
    ours, tree = neighbour_search(starts)
    spared = scipy_import_seconds()
    print(
        f"neighbour lists of the {len(starts)} cuts (k = 8): numpy grid {1000 * ours:.1f} ms CPU, "
        f"cKDTree {1000 * tree:.1f} ms ({ours / tree:.2f}x); a plan's three searches cost "
        f"{3000 * (ours - tree):.0f} ms more = {3 * (ours - tree) / spared:.2f}x the "
        f"{1000 * spared:.0f} ms CPU of importing scipy.spatial that planning no longer pays"
    )
    knife = plan_paths(rings, (600.0, 400.0), Machine(overcut=1).settings())
    print(
        f"with a 1 mm overcut (direction chosen for where the knife comes up): {knife.travel:.0f} mm"
    )


if __name__ == "__main__":
    main()
