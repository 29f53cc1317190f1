"""GrabCut's cost, and the two shortcuts that were measured for it and not taken.

    python bench/grabcut.py [--random 3] [--seed 0] [--no-shift]

Cases: the flower scenes' rectangle on images/dahlia.jpg (4 iterations), the GrabCut tests'
rectangle and scribbles on scikit-image's astronaut (3), a rectangle on its coffee and chelsea
(5), and `--random` seeded rectangles (some with a foreground and a background stroke) on each
of the four photographs (5). For each case, CPU milliseconds (`time.process_time`) and:

- fixed point: the iterations run one at a time (GC_EVAL, the models carried over; the mask
  equals the one call's), each iteration's changed pixels and whether the models changed
  (`*`). A shortcut that stops once nothing changes is exact only at a fixed point of both
  the mask and the models; the time of the loop is printed against the one call.
- coarse: GrabCut on the photograph at half its size (INTER_AREA), its mask brought back to
  full size, and a band of 4 pixels each side of its boundary cut again at full size by one
  GC_EVAL_FREEZE_MODEL iteration on the band's bounding box; IoU and boundary F-score (the
  boundary pixels within 2 px of the other's boundary) against the full-size mask, and time.
- shift (unless `--no-shift`, fixed cases only): IoU of GrabCut's own mask against itself with
  the rectangle moved by one pixel, side by side; how far the mask moves on its own.

GrabCut is OpenCV's (`cv2.grabCut`, seeded with `cv2.setRNGSeed(0)` as the compiler does).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from functools import partial
from pathlib import Path

import cv2
import numpy as np
from skimage import data

from papercut_compiler.image.foreground import _grabcut, hint_mask
from papercut_compiler.image.source import read_image

ROOT = Path(__file__).resolve().parent.parent


def cpu_ms(f, *args):
    t = time.process_time()
    out = f(*args)
    return out, (time.process_time() - t) * 1000


def one_at_a_time(bgr, mask, iterations):
    """The iterations as separate GC_EVAL calls: the mask, and per iteration (changed
    pixels, whether the models changed)."""
    cv2.setRNGSeed(0)
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    cv2.grabCut(bgr, mask, None, bgd, fgd, 0, cv2.GC_INIT_WITH_MASK)
    steps = []
    for _ in range(iterations):
        before, b0, f0 = mask.copy(), bgd.copy(), fgd.copy()
        cv2.grabCut(bgr, mask, None, bgd, fgd, 1, cv2.GC_EVAL)
        same = np.array_equal(bgd, b0) and np.array_equal(fgd, f0)
        steps.append((int((mask != before).sum()), not same))
    return (mask == cv2.GC_FGD) | (mask == cv2.GC_PR_FGD), steps


def shrink_hints(mask, s):
    """Per s x s block: fixed foreground if any pixel is, else fixed background if any is,
    else probable foreground if at least half are, else probable background."""
    h, w = mask.shape
    hh, ww = -(-h // s), -(-w // s)
    pad = np.full((hh * s, ww * s), 255, np.uint8)
    pad[:h, :w] = mask
    blocks = pad.reshape(hh, s, ww, s).transpose(0, 2, 1, 3).reshape(hh, ww, s * s)
    pr_fg = (blocks == cv2.GC_PR_FGD).sum(-1)
    pr_bg = (blocks == cv2.GC_PR_BGD).sum(-1)
    out = np.where(pr_fg >= pr_bg, cv2.GC_PR_FGD, cv2.GC_PR_BGD).astype(np.uint8)
    out[(blocks == cv2.GC_BGD).any(-1)] = cv2.GC_BGD
    out[(blocks == cv2.GC_FGD).any(-1)] = cv2.GC_FGD
    return out


def coarse(bgr, mask, iterations, s=2, band=4):
    """GrabCut at 1/s of the size, its boundary's band cut again at full size."""
    h, w = mask.shape
    hh, ww = -(-h // s), -(-w // s)
    small = cv2.resize(bgr, (ww, hh), interpolation=cv2.INTER_AREA)
    m = shrink_hints(mask, s)
    cv2.setRNGSeed(0)
    bgd, fgd = np.zeros((1, 65)), np.zeros((1, 65))
    cv2.grabCut(small, m, None, bgd, fgd, iterations, cv2.GC_INIT_WITH_MASK)
    up = cv2.resize(((m & 1) != 0).astype(np.uint8), (ww * s, hh * s),
                    interpolation=cv2.INTER_NEAREST)[:h, :w]
    k = cv2.getStructuringElement(cv2.MORPH_RECT, (2 * band + 1, 2 * band + 1))
    near = cv2.dilate(up, k) != cv2.erode(up, k)
    full = np.where(up > 0, cv2.GC_FGD, cv2.GC_BGD).astype(np.uint8)
    full[near] = np.where(up[near] > 0, cv2.GC_PR_FGD, cv2.GC_PR_BGD)
    fixed = (mask == cv2.GC_FGD) | (mask == cv2.GC_BGD)
    full[fixed] = mask[fixed]
    ys, xs = np.nonzero((full == cv2.GC_PR_FGD) | (full == cv2.GC_PR_BGD))
    if len(ys):
        y0, y1 = max(ys.min() - 1, 0), min(ys.max() + 2, h)
        x0, x1 = max(xs.min() - 1, 0), min(xs.max() + 2, w)
        crop = full[y0:y1, x0:x1].copy()
        cv2.grabCut(np.ascontiguousarray(bgr[y0:y1, x0:x1]), crop, None, bgd, fgd, 1,
                    cv2.GC_EVAL_FREEZE_MODEL)
        full[y0:y1, x0:x1] = crop
    return (full == cv2.GC_FGD) | (full == cv2.GC_PR_FGD)


def iou(a, b) -> float:
    return float((a & b).sum() / max((a | b).sum(), 1))


def boundary_f(a, b, tol=2.0) -> float:
    def edge(m):
        u = m.astype(np.uint8)
        return (u - cv2.erode(u, np.ones((3, 3), np.uint8))).astype(bool)

    ea, eb = edge(a), edge(b)
    if not ea.any() or not eb.any():
        return float(ea.any() == eb.any())
    da = cv2.distanceTransform((~ea).astype(np.uint8), cv2.DIST_L2, 3)
    db = cv2.distanceTransform((~eb).astype(np.uint8), cv2.DIST_L2, 3)
    p, r = (db[ea] <= tol).mean(), (da[eb] <= tol).mean()
    return float(2 * p * r / max(p + r, 1e-12))


def cases(random: int, seed: int):
    dahlia = read_image(ROOT / "scenes" / "images" / "dahlia.jpg", 10**9)
    h, w = dahlia.shape[:2]
    photos = {"dahlia": dahlia, "astronaut": data.astronaut(), "coffee": data.coffee(),
              "chelsea": data.chelsea()}
    fixed = [
        ("dahlia, the flower scenes' rect", dahlia, (0.24 * w, 0.14 * h, 0.72 * w, 0.86 * h), [], [], 4),
        ("astronaut rect", photos["astronaut"], (150, 20, 360, 330), [], [], 3),
        ("astronaut strokes", photos["astronaut"], None, [[(200, 80), (240, 140)]],
         [[(20, 20), (20, 300)], [(480, 20), (480, 100)]], 3),
        ("coffee rect", photos["coffee"], (120, 20, 560, 380), [], [], 5),
        ("chelsea rect", photos["chelsea"], (60, 20, 420, 300), [], [], 5),
    ]
    rng = np.random.default_rng(seed)
    drawn = []
    for name, img in photos.items():
        ih, iw = img.shape[:2]
        for t in range(random):
            x0, y0 = rng.uniform(0, iw / 3), rng.uniform(0, ih / 3)
            x1, y1 = rng.uniform(2 * iw / 3, iw), rng.uniform(2 * ih / 3, ih)
            cx, cy = (x0 + x1) / 2, (y0 + y1) / 2
            paper = [[(cx + rng.uniform(-20, 20), cy + rng.uniform(-20, 20)) for _ in range(3)]]
            back = [[(rng.uniform(0, iw), rng.uniform(0, y0)) for _ in range(2)]]
            drawn.append((f"{name} random {t}", img, (x0, y0, x1, y1), paper if t % 3 else [],
                          back if t % 3 == 2 else [], 5))
    return fixed, drawn


def main(argv=None) -> None:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--random", type=int, default=3, help="random hints per photograph")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--no-shift", action="store_true", help="skip the one-pixel shifts")
    args = ap.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.1f}; OpenCV {cv2.__version__}")
    fixed, drawn = cases(args.random, args.seed)
    totals = {"full": 0.0, "loop": 0.0, "coarse": 0.0}
    worst = 1.0
    for i, (name, rgb, rect, paper, back, it) in enumerate(fixed + drawn):
        bgr = np.ascontiguousarray(rgb[..., ::-1])
        start = hint_mask(rgb.shape[:2], rect, paper, back, 5.0)
        full, t_full = cpu_ms(partial(_grabcut, rgb, rect, paper, back, 5.0, it))
        (loop, steps), t_loop = cpu_ms(one_at_a_time, bgr, start.copy(), it)
        small, t_coarse = cpu_ms(coarse, bgr, start.copy(), it)
        totals["full"] += t_full
        totals["loop"] += t_loop
        totals["coarse"] += t_coarse
        worst = min(worst, iou(full, small))
        changes = " ".join(f"{n}{'*' if moved else ''}" for n, moved in steps)
        print(f"{name} ({rgb.shape[1]} x {rgb.shape[0]}, {it} iterations): full {t_full:.0f} ms")
        print(f"  fixed point: changed pixels per iteration {changes}; one at a time "
              f"{t_loop:.0f} ms ({t_loop / t_full:.2f}x), same mask: {np.array_equal(loop, full)}")
        print(f"  coarse: IoU {iou(full, small):.4f}, boundary F {boundary_f(full, small):.3f}, "
              f"{t_coarse:.0f} ms ({t_coarse / t_full:.2f}x)")
        if not args.no_shift and i < len(fixed) and rect is not None:
            moved = []
            for d in np.eye(4):
                moved.append(iou(full, _grabcut(rgb, tuple(np.add(rect, d)), paper, back, 5.0, it)))
            print("  shift: IoU with the rect's x0, y0, x1, y1 one pixel further: "
                  + " ".join(f"{v:.4f}" for v in moved))
    print(f"all cases: full {totals['full']:.0f} ms; one at a time {totals['loop']:.0f} ms "
          f"({totals['loop'] / totals['full']:.2f}x); coarse {totals['coarse']:.0f} ms "
          f"({totals['coarse'] / totals['full']:.2f}x), worst IoU {worst:.4f} (target >= 0.99)")


if __name__ == "__main__":
    sys.exit(main())
