"""DXF for laser cutters (ezdxf): one LWPOLYLINE per cut, in cut order, millimetres, on the
profile's cut layer. Metadata (dates, GUIDs) is fixed so equal scenes give equal bytes."""

from __future__ import annotations

import io

from . import Job


def _document(job: Job, layer_name: str, color: str):
    import ezdxf
    from ezdxf import units

    doc = ezdxf.new("R2010", setup=False)
    doc.units = units.MM
    doc.header["$MEASUREMENT"] = 1
    doc.header["$EXTMIN"] = (0.0, 0.0, 0.0)
    doc.header["$EXTMAX"] = (float(job.sheet[0]), float(job.sheet[1]), 0.0)
    layer = doc.layers.add(layer_name)
    layer.rgb = tuple(int(color[i : i + 2], 16) for i in (1, 3, 5))
    msp = doc.modelspace()
    for cut in job.plan.cuts:
        pts = [(round(x, 6) + 0.0, round(y, 6) + 0.0) for x, y in cut.points.tolist()]
        msp.add_lwpolyline(pts, format="xy", close=cut.closed, dxfattribs={"layer": layer_name})
    return doc


def _register_classes(doc) -> None:
    """Put the CLASSES section's entries in a fixed order before `doc.write`: ezdxf (1.4) adds
    those of the entity types in use by iterating a set, so their order, and the file's bytes,
    followed PYTHONHASHSEED. The required ones come first, in ezdxf's order, then the others
    by name; `write` registers nothing new (it keeps what is registered)."""
    from ezdxf.sections.classes import REQ_R2004, REQUIRED_CLASSES

    doc.commit_pending_changes()  # what write does first: it may add entities
    doc.classes.add_required_classes(doc.dxfversion)
    first = {name: k for k, name in enumerate(REQUIRED_CLASSES.get(doc.dxfversion, REQ_R2004))}
    table = doc.classes.classes
    order = sorted(table, key=lambda key: (first.get(key[0], len(first)), key))
    doc.classes.classes = {key: table[key] for key in order}


def emit(job: Job) -> bytes:
    """The job as an R2010 ASCII DXF."""
    import ezdxf

    from .paths import job_settings

    s = job_settings(job, "dxf")
    previous = ezdxf.options.write_fixed_meta_data_for_testing
    # Without this ezdxf stamps the creation time and random GUIDs into every file.
    ezdxf.options.write_fixed_meta_data_for_testing = True
    try:
        doc = _document(job, s.profile.layer, s.profile.stroke_color)
        _register_classes(doc)
        stream = io.StringIO()
        doc.write(stream)
    finally:
        ezdxf.options.write_fixed_meta_data_for_testing = previous
    return stream.getvalue().encode("utf-8")
