"""PNG preview: the paper in red on white, the size of the sheet, for people who would rather
look (and for `papercut watch`). Not a cut file: the vector outputs are what gets cut."""

from __future__ import annotations

import io

from . import Job

PX_PER_MM = 4.0
MAX_SIDE = 4096
PAPER_RGB = (200, 16, 46)


def emit(job: Job) -> bytes:
    import shapely
    from PIL import Image, ImageDraw

    width, height = job.sheet
    scale = min(PX_PER_MM, MAX_SIDE / max(width, height))
    size = (max(1, round(width * scale)), max(1, round(height * scale)))
    image = Image.new("RGB", size, (255, 255, 255))
    draw = ImageDraw.Draw(image)

    def pixels(ring):  # x0, y0, x1, y1, ...: the same numbers as (x * scale, (height - y) * scale)
        xy = shapely.get_coordinates(ring)
        xy[:, 1] = height - xy[:, 1]
        return (xy * scale).ravel().tolist()

    poly = job.region.polygon
    draw.polygon(pixels(poly.exterior), fill=PAPER_RGB)
    for ring in poly.interiors:
        draw.polygon(pixels(ring), fill=(255, 255, 255))
    buf = io.BytesIO()
    image.save(buf, format="PNG", optimize=False)
    return buf.getvalue()
