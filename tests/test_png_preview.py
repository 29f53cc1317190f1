"""The PNG preview: the paper in red on white, its holes white, at 4 px/mm (or less, so that no
side exceeds MAX_SIDE), the same image as drawing each ring's (x, y) points one by one."""

from __future__ import annotations

import io

import numpy as np
import shapely
from PIL import Image, ImageDraw

from papercut_compiler.devices.settings import Machine
from papercut_compiler.emit import Job, png
from papercut_compiler.plan import plan_cuts
from papercut_compiler.regions import as_region


def _job(sheet=(100.0, 80.0)):
    """A disc with three slots and a round hole, on `sheet` (the plan is for 100 x 80 mm: the
    preview draws the region, not the cuts)."""
    outline = shapely.Point(50, 40).buffer(35, quad_segs=32)
    holes = [shapely.box(x, 30, x + 6, 50) for x in (25, 40, 55)] + [shapely.Point(75, 40).buffer(3)]
    region = as_region(outline.difference(shapely.union_all(holes)))
    return Job("t", region, plan_cuts(region, (100.0, 80.0), Machine()), sheet, Machine())


def _drawn_point_by_point(job: Job) -> np.ndarray:
    width, height = job.sheet
    scale = min(png.PX_PER_MM, png.MAX_SIDE / max(width, height))
    image = Image.new("RGB", (max(1, round(width * scale)), max(1, round(height * scale))), "white")
    draw = ImageDraw.Draw(image)
    poly = job.region.polygon
    rings = [(poly.exterior, png.PAPER_RGB)] + [(r, (255, 255, 255)) for r in poly.interiors]
    for ring, fill in rings:
        draw.polygon([(x * scale, (height - y) * scale) for x, y in ring.coords], fill=fill)
    return np.asarray(image)


def test_the_preview_is_the_paper_in_red_with_its_holes_white():
    job = _job()
    image = np.asarray(Image.open(io.BytesIO(png.emit(job))))
    assert image.shape == (320, 400, 3)
    assert np.array_equal(image, _drawn_point_by_point(job))
    assert tuple(image[160, 200]) == png.PAPER_RGB  # y = 40 mm, x = 50 mm: paper
    assert tuple(image[160, 300]) == (255, 255, 255)  # the round hole at x = 75 mm
    assert tuple(image[5, 5]) == (255, 255, 255)  # outside the outline


def test_a_large_sheet_is_drawn_at_most_max_side_wide():
    job = _job(sheet=(2000.0, 100.0))
    image = np.asarray(Image.open(io.BytesIO(png.emit(job))))
    assert image.shape[1] == png.MAX_SIDE and image.shape[0] == round(100 * png.MAX_SIDE / 2000)
    assert np.array_equal(image, _drawn_point_by_point(job))
