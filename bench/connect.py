"""Connectivity enforcement (Section 3.2): strategies timed on real images, with added darkness.

    python bench/connect.py [--quick] [--survey]

1024 x 1024 cameraman (scikit-image) thresholded to about 100 and about 1,000 components: the
literal loop (a whole-image Dijkstra per component; at 100 only), the paper strategy as shipped
(windowed, exact) and the default. Then the default at 2048 and 4096 square on scikit-image's
gravel texture, mirror-tiled, thresholded to about 10,000 components. Added darkness is the sum
of source intensities of the pixels added. --quick skips the literal loop and the 4096 run.
--survey adds fast against paper on five scikit-image photos at every threshold (steps of 10)
that gives 60 to 400 components: one threshold of one photo is one draw of the ties.
"""

from __future__ import annotations

import sys
import time

import cv2
import numpy as np
from scipy import ndimage
from skimage import data

from papercut_compiler.image.connect import connect_components
from papercut_compiler.image.thicken import CROSS


def components(paper: np.ndarray) -> int:
    return ndimage.label(paper, structure=CROSS)[1]


def threshold_for(value: np.ndarray, target: int) -> tuple[int, int]:
    """The threshold t (paper = value < t) whose component count is nearest `target`."""
    counts = {t: components(value < t) for t in range(8, 250, 8)}
    coarse = min(counts, key=lambda t: abs(counts[t] - target))
    for t in range(max(coarse - 7, 1), min(coarse + 8, 255)):
        counts[t] = components(value < t)
    best = min(counts, key=lambda t: (abs(counts[t] - target), t))
    return best, counts[best]


def cameraman(size: int) -> np.ndarray:
    img = cv2.resize(data.camera(), (size, size), interpolation=cv2.INTER_CUBIC)
    return cv2.GaussianBlur(img, (0, 0), 1.0)


def gravel(size: int) -> np.ndarray:
    tile = data.gravel()
    reps = -(-size // tile.shape[0])
    row = np.concatenate([tile if i % 2 == 0 else tile[:, ::-1] for i in range(reps)], axis=1)
    img = np.concatenate([row if i % 2 == 0 else row[::-1] for i in range(reps)], axis=0)
    return cv2.GaussianBlur(np.ascontiguousarray(img[:size, :size]), (0, 0), 1.0)


def run(value: np.ndarray, t: int, strategy: str) -> tuple[float, int, int]:
    paper = value < t
    start = time.perf_counter()
    result = connect_components(paper, value, strategy=strategy)
    elapsed = time.perf_counter() - start
    assert components(result.paper) == 1, f"{strategy} did not reach one piece"
    return elapsed, result.darkness, result.merges


def first_run() -> float:
    """Seconds for a new interpreter to import the pipeline and connect one image: what the
    first image build on a machine pays (no compile step: the kernel is built at install)."""
    import subprocess

    code = (
        "from skimage import data; from papercut_compiler.image.connect import "
        "connect_components as c; v = data.camera(); c(v < 100, v, strategy='fast')"
    )
    start = time.perf_counter()
    subprocess.run([sys.executable, "-c", code], check=True)
    return time.perf_counter() - start


def main() -> None:
    quick = "--quick" in sys.argv
    print(f"a fresh process, imports and the first connect of a 512^2 photo: {first_run():.2f} s")
    value = cameraman(1024)
    print("1024 x 1024 cameraman")
    print(f"{'components':>10} {'strategy':>8} {'time s':>8} {'darkness':>12} {'merges':>7}")
    for target in (100, 1000):
        t, n = threshold_for(value, target)
        rows = {}
        strategies = (
            ("literal", "paper", "fast") if target == 100 and not quick else ("paper", "fast")
        )
        for strategy in strategies:
            rows[strategy] = run(value, t, strategy)
            el, dark, merges = rows[strategy]
            print(f"{n:>10} {strategy:>8} {el:>8.3f} {dark:>12d} {merges:>7d}   (value < {t})")
        fast, paper = rows["fast"], rows["paper"]
        print(
            f"{'':>10} paper/fast time x{paper[0] / fast[0]:.1f}; "
            f"fast darkness {100 * (fast[1] - paper[1]) / paper[1]:+.2f}% vs paper"
        )
        if "literal" in rows:
            lit = rows["literal"]
            print(
                f"{'':>10} literal/fast time x{lit[0] / fast[0]:.0f}, literal/paper x{lit[0] / paper[0]:.1f}; "
                f"paper darkness {100 * (paper[1] - lit[1]) / lit[1]:+.2f}% vs literal"
            )
    for size in (2048,) if quick else (2048, 4096):
        value = gravel(size)
        t, n = threshold_for(value, 10_000)
        el, dark, merges = run(value, t, "fast")
        print(
            f"{size} x {size} gravel: {n} components, fast {el:.2f} s, darkness {dark}, merges {merges}"
        )

    if "--survey" in sys.argv:
        survey()


def survey() -> None:
    from skimage import color

    photos = {
        "camera": data.camera(),
        "coffee": np.rint(color.rgb2gray(data.coffee()) * 255),
        "astronaut": data.astronaut().max(axis=2),
        "chelsea": data.chelsea().max(axis=2),
        "moon": data.moon(),
    }
    diffs = []
    for name, photo in photos.items():
        value = photo.astype(np.int64)
        for t in range(20, 250, 10):
            if 60 <= components(value < t) <= 400:
                fast = connect_components(value < t, value, strategy="fast").darkness
                paper = connect_components(value < t, value, strategy="paper").darkness
                diffs.append(100 * (fast - paper) / paper)
        print(f"survey: {name} done ({len(diffs)} cases so far)")
    d = np.array(diffs)
    print(
        f"survey, fast darkness vs paper over {d.size} photo thresholds: median {np.median(d):+.2f}%, "
        f"mean {d.mean():+.2f}%, range {d.min():+.2f}% .. {d.max():+.2f}%, "
        f"within 2%: {np.mean(np.abs(d) <= 2) * 100:.0f}% of cases"
    )


if __name__ == "__main__":
    main()
