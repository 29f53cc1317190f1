"""What the evaluation worker remembers: the outcomes of its last few full checks, by what
decided them, and, when the server runs without a node cache, a cache of one job's nodes.

The node cache keeps the manufacturability stage's verdict of a design (its findings too,
placed afresh on use); `Recent` keeps the outcome of the whole check (a layered scene's
registration, spacers and stack warnings too, which no cache keeps), so that an edit that
leaves the design as it was (an undo, a comment, a save) is not checked again, flat or
layered. `JobCache` lets a server started with `--no-cache` publish the verdict before the
rules as it does with a cache: the verdict's evaluation fills it and the full check reads its
nodes back instead of evaluating them again; it is dropped at the end of the job, so every
job evaluates every node afresh.
"""

from __future__ import annotations

import os
from collections import OrderedDict
from pathlib import Path
from typing import Any

from ..cache.local import NodeCache, usable


class JobCache(NodeCache):
    """A node cache in memory for the length of one job. Entries are the same bytes the
    folder would hold, decoded and checked the same way, so a value read back is what the
    cache folder would have given."""

    def __init__(self) -> None:
        super().__init__(Path(os.devnull))
        self.entries: dict[str, bytes] = {}

    def _lookup(self, key: str, base_dir: str | os.PathLike) -> tuple[Any, list, Any] | None:
        data = self.entries.get(key)
        return None if data is None else usable(key, data, base_dir)

    def _store(self, key: str, data: bytes) -> bool:
        self.entries[key] = data
        return True

    def prune(self) -> int:
        return 0


class Recent:
    """The outcomes of the worker's last few full checks (a CheckedDesign, or the DesignError
    it raised), by what decided them (`decided_by`), for as long as the worker lives."""

    def __init__(self, size: int = 8):
        self.size = size
        self.found: OrderedDict[str, Any] = OrderedDict()

    def get(self, key: str) -> Any:
        if key in self.found:
            self.found.move_to_end(key)
        return self.found.get(key)

    def put(self, key: str | None, outcome: Any) -> None:
        if key is None:
            return
        self.found[key] = outcome
        self.found.move_to_end(key)
        while len(self.found) > self.size:
            self.found.popitem(last=False)


_STACK_FIELDS = ("registration", "registration_size", "spacers")
"""The stack's fields the layered checks place their messages at (layers/build.py)."""


def decided_by(loaded: Any, graph: Any, keys: dict, reads: dict) -> str:
    """A digest of everything the full check's outcome depends on: every node's key (its
    subtree; for a layered scene, the nodes of every layer, the bands of a `depth` node being
    made from its fields and its image, which is among the files read), the files read and
    their hashes, the scene's settings (sheet, material, machine, tolerance, a layered scene's
    layers and stack, ...), and where each node, the design and each layer's design are
    written, since the diagnostics carry those positions."""
    from ..keys import digest

    positions = loaded.positions
    at: list[tuple] = [("design",), *sorted(keys, key=repr)]
    layered = bool(graph.roots)
    if layered:
        for i in range(len(loaded.scene.layers or ())):
            at += [("layers", i), ("layers", i, "design")]
        at += [("stack", name) for name in _STACK_FIELDS]
    return digest(
        {
            "path": str(loaded.path),
            "keys": [[list(loc), keys[loc]] for loc in sorted(keys, key=repr)],
            "positions": [[list(loc), str(positions.lookup(loc))] for loc in at],
            "layers_key": str(positions.lookup(("layers",), key=True)) if layered else None,
            "reads": sorted(dict(reads).items()),
            "scene": loaded.scene.model_dump(mode="json", exclude={"nodes", "design"}),
        }
    )
