"""The build report (.json): what was made, its measures, and the sha256 of every input and output."""

from __future__ import annotations

import hashlib
import json

from . import Job


def sha256(data: bytes) -> str:
    return hashlib.sha256(data).hexdigest()


def report(
    job: Job, inputs: dict[str, str], outputs: dict[str, bytes], extra: dict | None = None
) -> bytes:
    poly = job.region.polygon
    body = {
        "name": job.name,
        "valid": True,
        "pieces": 1,
        "holes": len(poly.interiors),
        "paper_area_mm2": round(poly.area, 3),
        "outline_length_mm": round(job.plan.cut_length, 3),
        "travel_mm": round(job.plan.travel, 3),
        "cuts": len(job.plan.cuts),
        "sheet_mm": [round(job.sheet[0], 4), round(job.sheet[1], 4)],
        "bounds_mm": [round(v, 3) for v in poly.bounds],
        "machine": job.machine.profile if job.machine is not None else None,
        "inputs": dict(sorted(inputs.items())),
        "outputs": {name: sha256(data) for name, data in sorted(outputs.items())},
        **(extra or {}),
    }
    return (json.dumps(body, indent=2, sort_keys=False, ensure_ascii=False) + "\n").encode("utf-8")
