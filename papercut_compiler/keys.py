"""Content addresses of nodes: the canonical form of a node's subtree, the build settings it
depends on, and the versions of everything that shapes its value.

A node's key changes exactly when its value or its verdict could: its own fields, its
operands' keys, the sheet, tolerance and material, the limits work is refused beyond, or a
library's version. The node's name and place in the scene are not in it: a node renamed or
moved, or the scene in another folder, finds the same entries. Files it reads are not in the key (they
are only known once it runs); the cache records them with their hashes and checks them on use.
"""

from __future__ import annotations

import hashlib
import json
from functools import lru_cache
from typing import Any

SHAPING_PACKAGES = (
    "papercut_compiler",
    "shapely",
    "numpy",
    "scipy",
    "scikit-image",
    "opencv-contrib-python-headless",
    "manifold3d",
    "reportlab",
    "pypdf",
    "fonttools",
    "tactile",
    "svgelements",
    "ezdxf",
    "pydantic",
    "pyyaml",
)


@lru_cache(maxsize=1)
def versions() -> dict[str, str]:
    """Versions of the compiler, Python and every library that shapes outputs."""
    import platform
    from importlib.metadata import PackageNotFoundError

    from . import __version__

    found = {"python": platform.python_version()}
    for name in SHAPING_PACKAGES:
        if name == "papercut_compiler":
            # our own from the code that runs: an editable install's metadata keeps the
            # version it was installed at, and a cache keyed on that would serve the old
            # code's values
            found[name] = __version__
            continue
        try:
            found[name] = installed_version(name)
        except PackageNotFoundError:
            found[name] = "absent"
    # Without the compiled connectivity kernel images are connected by `paper` (other pixels)
    from importlib.util import find_spec

    found["connect kernel"] = "c" if find_spec("papercut_compiler.image._greedy") else "absent"
    return found


def installed_version(name: str) -> str | None:
    """`importlib.metadata.version(name)`, read from the metadata's header lines alone: the
    library parses the whole file (long descriptions included) as an e-mail message, about
    13 ms of every build for the packages above. Metadata whose header has no plain
    `Version:` line goes to the library's own parse."""
    from importlib.metadata import distribution

    dist = distribution(name)
    text = dist.read_text("METADATA") or dist.read_text("PKG-INFO") or ""
    for line in text.split("\n\n", 1)[0].splitlines():
        if line[:8].lower() == "version:":
            return line[8:].strip()
        if not line.strip():
            break
    return dist.version


def digest(data: Any) -> str:
    return hashlib.sha256(json.dumps(data, sort_keys=True, separators=(",", ":")).encode()).hexdigest()


def node_keys(graph: Any, scene: Any, limits: Any = None) -> dict[tuple, str]:
    """The key of every node of the graph, operands first. `limits` (context.Limits, the
    defaults when None) are in the key: a value made under larger limits is not a value
    under smaller ones, where the cold build would have refused it."""
    from dataclasses import asdict

    from .context import Limits
    from .manufacture.settings import effective_material
    from .registry import KINDS

    context = digest(
        {
            "versions": versions(),
            "sheet": scene.sheet.model_dump(mode="json"),
            "tolerance": scene.tolerance,
            "material": effective_material(scene).model_dump(mode="json"),
            "limits": asdict(limits or Limits()),
        }
    )
    # Each node's fields from one dump of the whole scene: dumping a node model on its own
    # builds that model's serializer first (the models are built lazily), about a second of
    # every build for a dozen kinds; the scene's serializer is built already.
    dumped = scene.model_dump(mode="json", by_alias=True)
    keys: dict[tuple, str] = {}
    for loc in graph.order:
        node = graph.nodes[loc]
        operands = KINDS[node.kind].operands
        refs = {
            name: [keys[r] for r in ref] if isinstance(ref, list) else keys[ref]
            for name, ref in graph.operands[loc].items()
        }
        fields = _at(dumped, loc)
        if not isinstance(fields, dict) or fields.get("kind") != node.kind:
            fields = node.model_dump(mode="json", by_alias=True)  # not at its data path
        fields = {k: v for k, v in fields.items() if k not in operands}
        keys[loc] = digest({"context": context, "node": fields, "operands": refs})
    return keys


def _at(data: Any, loc: tuple) -> Any:
    """The part of `data` at the data path `loc` (keys and indices), or None."""
    for step in loc:
        try:
            data = data[step]
        except (KeyError, IndexError, TypeError):
            return None
    return data
