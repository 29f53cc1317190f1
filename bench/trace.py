"""Tracing benchmark: our vectorisation against potrace on the same masks, side by side.

    python bench/trace.py [--runs 5] [--tolerance 0.1] [--smoothing 1] [--numpy-fit]

scikit-image's camera thresholded at 100 (paper = darker), upscaled to 1024² and 2048²
(nearest), raw and made one piece by `connect_components`. For each mask: time (median of
`--runs`), segments (ours: lines + cubics of the PDF's curve fit at twice the tolerance;
potrace: the `l` and `c` segments of its SVG), and IoU against the mask at its resolution (both
outputs rasterised at the pixel centres, potrace's curves and ours flattened), and the ratios;
then our segments at potrace's IoU (the coarsest tolerance, found by bisection, at which our
curves are still at least as faithful as potrace's), the comparison the target asks for.
Ours is timed twice: the trace alone (`vectorize`, which the build caches as a node) and with
the curve fit the emitters add; the ratios are both against potrace's time. Pixels are millimetres here, so the tolerance is in pixels.

potrace is Debian's (`apt-get install potrace`); it is not a dependency of the compiler and
this bench installs nothing: it stops with that hint if potrace is missing. Potrace's time is
the whole process (it reads a PBM on stdin), about 2 ms of which is starting it. Wall clock and
CPU are both printed: on a shared machine the CPU times (potrace's from the child's rusage) are
the steadier comparison.
"""

from __future__ import annotations

import argparse
import math
import os
import re
import resource
import shutil
import subprocess
import sys
import time

import numpy as np
import shapely
from skimage import data

from papercut_compiler import curves as curve_fit
from papercut_compiler.curves import fit_paths
from papercut_compiler.image.connect import connect_components
from papercut_compiler.image.vectorize import Placement, inside, rings_px, vectorize

SAMPLES = 16  # points per cubic when rasterising curves


def pbm(mask: np.ndarray) -> bytes:
    h, w = mask.shape
    return b"P4\n%d %d\n" % (w, h) + np.packbits(mask, axis=1).tobytes()


def _children_cpu() -> float:
    r = resource.getrusage(resource.RUSAGE_CHILDREN)
    return r.ru_utime + r.ru_stime


def potrace_svg(mask: np.ndarray) -> tuple[float, float, str]:
    """(wall, CPU, SVG) of one potrace run."""
    data = pbm(mask)
    t, c = time.perf_counter(), _children_cpu()
    out = subprocess.run(
        ["potrace", "-b", "svg", "-o", "-", "-"], input=data, capture_output=True, check=True
    )
    return time.perf_counter() - t, _children_cpu() - c, out.stdout.decode("ascii")


def flatten(p0, c1, c2, p3, n=SAMPLES) -> np.ndarray:
    t = np.linspace(0, 1, n + 1)[1:, None]
    mt = 1 - t
    return mt**3 * p0 + 3 * mt * mt * t * c1 + 3 * mt * t * t * c2 + t**3 * p3


def parse_potrace(svg: str, height: int) -> tuple[int, int, list[np.ndarray]]:
    """(lines, cubics, rings in (col, row) px) of potrace's SVG: one `<g>` scaled by 0.1 and
    flipped, paths of M/m, l, c and z with implicit repetition."""
    lines = cubics = 0
    rings: list[np.ndarray] = []
    for d in re.findall(r'<path d="([^"]*)"', svg, flags=re.S):
        tokens = re.findall(r"[MmLlCcZz]|-?\d+(?:\.\d+)?", d)
        i, cmd = 0, ""
        cur = start = np.zeros(2)
        ring: list[np.ndarray] = []
        while i < len(tokens):
            if tokens[i].isalpha():
                cmd = tokens[i]
                i += 1
                if cmd in "Zz":
                    rings.append(np.vstack(ring))
                    ring, cur = [], start
                    continue
            nums = {"M": 2, "m": 2, "L": 2, "l": 2, "C": 6, "c": 6}[cmd]
            v = np.array([float(x) for x in tokens[i : i + nums]]).reshape(-1, 2)
            i += nums
            rel = cmd.islower()
            if cmd in "Mm":
                cur = start = v[0] + (cur if rel else 0)
                ring = [cur[None]]
                cmd = "l" if rel else "L"
            elif cmd in "Ll":
                cur = v[0] + (cur if rel else 0)
                ring.append(cur[None])
                lines += 1
            else:
                pts = v + (cur if rel else 0)
                ring.append(flatten(cur, pts[0], pts[1], pts[2]))
                cur = pts[2]
                cubics += 1
    # potrace writes 10 units a pixel, y up from the bottom; pixel centres at (c + 0.5, r + 0.5)
    rings = [np.column_stack([r[:, 0] / 10 - 0.5, height - r[:, 1] / 10 - 0.5]) for r in rings]
    return lines, cubics, rings


def iou(a: np.ndarray, b: np.ndarray) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def ours(mask: np.ndarray, tolerance: float, smoothing: float):
    place = Placement(0.0, 0.0, 1.0, mask.shape[0])
    t, c = time.perf_counter(), time.process_time()
    shape = vectorize(mask, place, tolerance, smoothing)
    t_trace, c_trace = time.perf_counter() - t, time.process_time() - c
    rings = shapely.get_rings(shapely.get_parts(shape))
    xy, which = shapely.get_coordinates(rings, return_index=True)
    cut = np.flatnonzero(np.diff(which)) + 1
    coords = [c[:-1] for c in np.split(xy, cut)]  # each ring without its closing point
    fitted = fit_paths(coords, [True] * len(coords), 2 * tolerance)
    t_fit, c_fit = time.perf_counter() - t, time.process_time() - c
    return (t_trace, t_fit, c_trace, c_fit), shape, rings_px(shape, place), fitted, place


def curve_iou(mask: np.ndarray, tolerance: float, smoothing: float) -> tuple[float, int]:
    """(IoU of our fitted curves against the mask, segments) at one tolerance."""
    _, _, _, fitted, place = ours(mask, tolerance, smoothing)
    curves = []
    for p in range(len(fitted)):
        s = fitted.sample(p, SAMPLES)
        curves.append(np.column_stack([s[:, 0] / place.pixel - 0.5, place.rows - s[:, 1] - 0.5]))
    return iou(inside(curves, mask.shape), mask), fitted.segments


def at_iou(mask: np.ndarray, target: float, smoothing: float, steps: int = 7):
    """(tolerance, IoU, segments) of ours at the coarsest tolerance (px, between 0.05 and 2,
    by bisection on its logarithm) whose curves are still at least `target` IoU: our segment
    count at the peer's faithfulness."""
    lo, hi = math.log(0.05), math.log(2.0)
    best = (0.05, *curve_iou(mask, 0.05, smoothing))
    for _ in range(steps):
        mid = 0.5 * (lo + hi)
        score, segs = curve_iou(mask, math.exp(mid), smoothing)
        if score >= target:
            best, lo = (math.exp(mid), score, segs), mid
        else:
            hi = mid
    return best


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--tolerance", type=float, default=0.1, help="px (the scene's, in pixels)")
    ap.add_argument("--smoothing", type=float, default=1.0, help="px")
    ap.add_argument(
        "--numpy-fit", action="store_true", help="fit without the compiled kernel, as an install without a C compiler"
    )
    args = ap.parse_args()
    if args.numpy_fit:
        curve_fit.kernel = lambda: None
    if shutil.which("potrace") is None:
        sys.exit("bench/trace.py needs potrace: sudo apt-get install potrace")

    camera = data.camera()
    kernel = "compiled" if curve_fit.kernel() is not None else "numpy (the kernel was not built)"
    print(
        f"camera < 100, tolerance {args.tolerance:g} px (curve fit {2 * args.tolerance:g} px), "
        f"smoothing {args.smoothing:g} px, median of {args.runs} runs; curve fit: {kernel}; "
        f"load {os.getloadavg()[0]:.1f}"
    )
    print(
        f"{'mask':16s} {'ours trace':>10s} {'+ fit':>8s} {'potrace':>8s} {'ratios':>11s} "
        f"{'segs':>6s} {'potrace':>7s} {'ratio':>6s} {'IoU':>7s} {'potrace':>7s}  valid"
    )
    for k in (2, 4):
        big = np.repeat(np.repeat(camera, k, axis=0), k, axis=1)
        raw = big < 100
        connected = connect_components(raw, big.astype(np.int64)).paper
        for name, mask in (("raw", raw), ("connected", connected)):
            runs = [ours(mask, args.tolerance, args.smoothing) for _ in range(args.runs)]
            t_trace, t_fit, c_trace, c_fit = np.median([r[0] for r in runs], axis=0).tolist()
            _, shape, rings, fitted, place = runs[0]
            pruns = [potrace_svg(mask) for _ in range(args.runs)]
            t_pot, c_pot = np.median([r[:2] for r in pruns], axis=0).tolist()
            p_lines, p_cubics, p_rings = parse_potrace(pruns[0][2], mask.shape[0])
            curves = []
            for p in range(len(fitted)):
                s = fitted.sample(p, SAMPLES)
                curves.append(
                    np.column_stack([s[:, 0] / place.pixel - 0.5, place.rows - s[:, 1] - 0.5])
                )
            iou_ours = iou(inside(curves, mask.shape), mask)
            iou_poly = iou(inside(rings, mask.shape), mask)
            iou_pot = iou(inside(p_rings, mask.shape), mask)
            segs, p_segs = fitted.segments, p_lines + p_cubics
            one = shape.geom_type == "Polygon"
            valid = f"{shape.is_valid}" + (", one piece" if one else f", {len(shape.geoms)} pieces")
            label = f"{mask.shape[0]}² {name}"
            print(
                f"{label:16s} {t_trace * 1000:8.1f}ms {t_fit * 1000:6.1f}ms "
                f"{t_pot * 1000:6.1f}ms {t_trace / t_pot:4.1f}x/{t_fit / t_pot:4.1f}x {segs:6d} {p_segs:7d} "
                f"{segs / p_segs:5.2f}x {iou_ours:7.4f} {iou_pot:7.4f}  {valid}"
            )
            tol_m, iou_m, segs_m = at_iou(mask, iou_pot, args.smoothing)
            print(
                f"{'':16s} at potrace's IoU: tolerance {tol_m:.3f} px, {segs_m} segments "
                f"({segs_m / p_segs:.2f}x potrace's), IoU {iou_m:.4f}"
            )
            print(
                f"{'':16s} CPU: {c_trace * 1000:.1f} ms / {c_fit * 1000:.1f} ms against "
                f"{c_pot * 1000:.1f} ms: {c_trace / c_pot:.1f}x / {c_fit / c_pot:.1f}x; "
                f"ours: {int(fitted.cubic.sum())} cubics, polygon IoU {iou_poly:.4f} "
                f"({int(shapely.get_num_coordinates(shape))} vertices); potrace: {p_cubics} cubics"
            )


if __name__ == "__main__":
    main()
