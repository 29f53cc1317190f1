"""The thresholding steps of the image scenes, against the library calls they replaced.

    python bench/thresholds.py [--runs 5]

Each line times (CPU milliseconds, `time.process_time`, best of `--runs`) one step as the
compiler does it now and as it did it before, on the example scenes' own inputs, and prints the
ratio; the outputs are compared too (they must be equal: these are exact shortcuts).

- the channel min of the flower scenes' photograph at upsample 2 (1280 x 854), blurred and
  not: two elementwise passes against numpy's reduction along the channel axis;
- the edges scene's polygon around the cup on the coffee photograph (600 x 400):
  `coords.polygon_pixels` against `skimage.draw.polygon`;
- the flower scenes' whole threshold stage (blur, value, foreground, the DoG layer, merge)
  on their GrabCut foreground, as now (channel passes, the blurs in the foreground's window)
  against as before (the reduction, the blurs over the whole image).
"""

from __future__ import annotations

import argparse
import os
import sys
import time
from pathlib import Path

import numpy as np
from skimage import data, draw

from papercut_compiler.image import edges, threshold
from papercut_compiler.image.coords import polygon_pixels
from papercut_compiler.image.source import read_image

ROOT = Path(__file__).resolve().parent.parent


def best_ms(f, runs: int):
    best, out = float("inf"), None
    for _ in range(runs):
        t = time.process_time()
        out = f()
        best = min(best, time.process_time() - t)
    return out, best * 1000


def reduction_value(rgb: np.ndarray, mode: str) -> np.ndarray:
    """`threshold.value` as it was: numpy's reduction along the channel axis."""
    return (rgb.min(axis=2) if mode == "min" else rgb.max(axis=2)).astype(np.float32)


def skimage_polygon(xs, ys, shape):
    rr, cc = draw.polygon(ys, xs, shape)
    mask = np.zeros(shape, bool)
    mask[rr, cc] = True
    return mask


def flower_stage(big, fg, value, windowed):
    """blur 1px, value min, white outside the foreground, the DoG layer (sigma 1.5px, k 4,
    threshold 3, width 1px, all at upsample 2), merged, cleared outside the foreground; the
    blurs in the foreground's window (`windowed`) or over the whole image."""
    keep = fg if windowed else None
    values = np.where(fg, value(threshold.blur(big, 2.0, keep=keep), "min"), 255.0)
    original = np.where(fg, value(big, "min"), 255.0)
    paper = edges.difference_of_gaussians(original, 3.0, 4, 3, 2.0, keep=keep)
    return values, threshold.multilayer_threshold([threshold.Layer(paper)], values.shape) & fg


def main(argv=None) -> None:
    from papercut_compiler.image.foreground import grabcut
    from papercut_compiler.image.pipeline import upsampled

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--runs", type=int, default=5)
    args = ap.parse_args(argv)
    print(f"load average {os.getloadavg()[0]:.1f}; CPU ms, best of {args.runs}")
    rgb = read_image(ROOT / "scenes" / "images" / "dahlia.jpg", 10**9)
    h, w = rgb.shape[:2]
    rect = (0.24 * w, 0.14 * h, 0.72 * w, 0.86 * h)  # the flower scenes' foreground
    big, fg = upsampled(rgb, grabcut(rgb, rect, iterations=4), 2)
    soft = threshold.blur(big, 2.0)

    rows = []
    for name, image in (("uint8", big), ("blurred float32", soft)):
        new, t_new = best_ms(lambda image=image: threshold.value(image, "min"), args.runs)
        old, t_old = best_ms(lambda image=image: reduction_value(image, "min"), args.runs)
        rows.append((f"channel min, 1280 x 854 {name}", t_new, t_old, np.array_equal(new, old)))

    cup = [(30, 0), (76, 0), (92, 30), (95, 62), (85, 92), (60, 100), (30, 100), (14, 85),
           (11, 60), (18, 35)]
    shape = data.coffee().shape[:2]
    xs = np.array([x * shape[1] / 100 for x, _ in cup]) - 0.5
    ys = np.array([y * shape[0] / 100 for _, y in cup]) - 0.5
    new, t_new = best_ms(lambda: polygon_pixels(xs, ys, shape), args.runs)
    old, t_old = best_ms(lambda: skimage_polygon(xs, ys, shape), args.runs)
    rows.append(("the cup's polygon, 600 x 400", t_new, t_old, np.array_equal(new, old)))

    new, t_new = best_ms(lambda: flower_stage(big, fg, threshold.value, True), args.runs)
    old, t_old = best_ms(lambda: flower_stage(big, fg, reduction_value, False), args.runs)
    same = all(np.array_equal(a, b) for a, b in zip(new, old, strict=True))
    rows.append(("the flower scenes' threshold stage", t_new, t_old, same))

    width = max(len(r[0]) for r in rows)
    for name, t_new, t_old, same in rows:
        print(f"{name:{width}s}  now {t_new:7.1f} ms  before {t_old:7.1f} ms  "
              f"ratio {t_new / t_old:.2f}  same output: {same}")


if __name__ == "__main__":
    sys.exit(main())
