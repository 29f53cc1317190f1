"""A catalogue PDF of many designs: an index (thumbnail, name, pieces, holes, outline length,
estimated cutting time), then each design's own page, with a bookmark for each.

Thumbnails are the designs' own PDF pages, scaled onto the index page (pypdf), so the index is
vector and exactly what will be cut. The file is deterministic: same designs, same bytes.
"""

from __future__ import annotations

import hashlib
import io
import json
import os
import time
from dataclasses import dataclass
from pathlib import Path

from .errors import escape_controls

PT_PER_MM = 72.0 / 25.4
PAGE = (210 * PT_PER_MM, 297 * PT_PER_MM)  # A4
ROWS = 7
MARGIN = 15 * PT_PER_MM
ROW_H = (PAGE[1] - 2 * MARGIN - 14 * PT_PER_MM) / ROWS
THUMB = ROW_H - 4 * PT_PER_MM


@dataclass(frozen=True)
class Entry:
    title: str
    scene: str
    pdf: Path
    report: dict


def entries_for(results, out: Path) -> list[Entry]:
    """The catalogue entries of built or up-to-date scenes that have a PDF."""
    found = []
    for r in results:
        if r.status not in ("built", "up to date"):
            continue
        stem = Path(r.scene).stem
        pdf, report = out / r.sub / f"{stem}.pdf", out / r.sub / f"{stem}.json"
        if pdf.is_file() and report.is_file():
            data = json.loads(report.read_text())
            found.append(Entry(data.get("name", stem), r.scene, pdf, data))
    return found


def _index_pages(entries: list[Entry]) -> bytes:
    from reportlab.pdfgen.canvas import Canvas

    buf = io.BytesIO()
    c = Canvas(buf, pagesize=PAGE, invariant=1)
    c.setTitle("papercut catalogue")
    c.setCreator("papercut_compiler")
    pages = max(1, -(-len(entries) // ROWS))
    for page in range(pages):
        c.setFont("Helvetica-Bold", 14)
        c.drawString(MARGIN, PAGE[1] - MARGIN, f"Catalogue: {len(entries)} design{'' if len(entries) == 1 else 's'}" + (f" ({page + 1}/{pages})" if pages > 1 else ""))
        for row, e in enumerate(entries[page * ROWS : (page + 1) * ROWS]):
            y = PAGE[1] - MARGIN - 14 * PT_PER_MM - (row + 1) * ROW_H
            c.setStrokeGray(0.8)
            c.rect(MARGIN, y + 2 * PT_PER_MM, THUMB, THUMB)
            x = MARGIN + THUMB + 8 * PT_PER_MM
            r = e.report
            c.setFont("Helvetica-Bold", 11)
            c.drawString(x, y + THUMB - 4, escape_controls(e.title))
            c.setFont("Helvetica", 9)
            plan = r.get("plan", {})
            lines = [
                e.scene,
                f"sheet {r['sheet_mm'][0]:g} x {r['sheet_mm'][1]:g} mm   pieces {r['pieces']}   holes {r['holes']}",
                f"outline length {r['outline_length_mm'] / 1000:.2f} m   travel {r['travel_mm'] / 1000:.2f} m",
                f"estimated cutting time {plan.get('estimated_time', 'n/a')}",
            ]
            for k, line in enumerate(lines):
                c.drawString(x, y + THUMB - 18 - 12 * k, escape_controls(line))
        c.showPage()
    c.save()
    return buf.getvalue()


def make_catalogue(entries: list[Entry]) -> bytes:
    """The catalogue's bytes: index pages with thumbnails, then one page per design."""
    from pypdf import PdfReader, PdfWriter, Transformation
    from pypdf.generic import ArrayObject, ByteStringObject

    index = PdfReader(io.BytesIO(_index_pages(entries)))
    designs = [PdfReader(e.pdf).pages[0] for e in entries]
    writer = PdfWriter()
    for p in index.pages:
        writer.add_page(p)
    for i, page in enumerate(designs):
        w, h = float(page.mediabox.width), float(page.mediabox.height)
        s = THUMB / max(w, h)
        row = i % ROWS
        y = PAGE[1] - MARGIN - 14 * PT_PER_MM - (row + 1) * ROW_H + 2 * PT_PER_MM
        tx = MARGIN + (THUMB - w * s) / 2
        ty = y + (THUMB - h * s) / 2
        writer.pages[i // ROWS].merge_transformed_page(page, Transformation().scale(s).translate(tx, ty))
    first = len(writer.pages)
    for page in designs:
        writer.add_page(page)
    writer.add_outline_item("Index", 0)
    for i, e in enumerate(entries):
        writer.add_outline_item(escape_controls(e.title), first + i)
    metadata = {"/Title": "papercut catalogue", "/Producer": "papercut_compiler"}
    epoch = os.environ.get("SOURCE_DATE_EPOCH", "").strip()
    if epoch.isdigit():  # a date appears only when the build asks for one
        metadata["/CreationDate"] = time.strftime("D:%Y%m%d%H%M%SZ", time.gmtime(int(epoch)))
    writer.add_metadata(metadata)
    # the document ID from the contents, so that the same designs give the same bytes
    digest = hashlib.sha256(b"".join(e.pdf.read_bytes() for e in entries)).digest()[:16]
    writer._ID = ArrayObject([ByteStringObject(digest), ByteStringObject(digest)])
    buf = io.BytesIO()
    writer.write(buf)
    return buf.getvalue()
