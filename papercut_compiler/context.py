"""EvalContext: what a node's evaluation function may know and do besides its own fields."""

from __future__ import annotations

import hashlib
import stat
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Any, NoReturn

from .errors import DesignError, Diagnostic, SceneError

if TYPE_CHECKING:
    from .source import PositionMap


@dataclass(frozen=True)
class Sheet:
    width: float
    height: float
    margin: float


@dataclass(frozen=True)
class Limits:
    """Work refused beyond these, with a scene error rather than exhausting memory."""

    max_vertices: int = 5_000_000
    max_pixels: int = 64_000_000
    # an image's pieces and holes after thresholding (the example photographs have under 200;
    # a mask of noise has one every few pixels), and its holes once cleaned: counted in one
    # pass before the connection and the tracing, whose time grows with them
    max_image_components: int = 20_000
    max_image_holes: int = 10_000
    max_depth: int = 64
    max_nodes: int = 10_000
    max_yaml_nodes: int = 50_000  # the largest example scene has 716; composing 50,000 takes ~0.3 s
    max_yaml_depth: int = 200  # nesting of YAML collections, aliases expanded
    max_scene_bytes: int = 8_000_000  # a scene file's size, checked before it is read
    max_file_bytes: int = 200_000_000
    max_path_segments: int = 50_000  # in one path's data (a path, a stroke, a motif, an SVG file)
    max_letters: int = 20_000  # in one text node


@dataclass
class EvalContext:
    """Per-build state shared by every node; `at(loc)` gives the view for one node."""

    sheet: Sheet
    tolerance: float
    base_dir: Path
    positions: PositionMap
    allowed_dirs: tuple[Path, ...] = ()
    limits: Limits = field(default_factory=Limits)
    inputs: dict[str, str] = field(default_factory=dict)
    material: Any = None  # the scene's material limits (manufacture.settings.Material)
    loc: tuple = ()
    reads: list = field(default_factory=list)  # (path from base_dir, sha256) read by this node
    notes: list = field(default_factory=list)  # (node loc, text, JSON data), shared by the views

    def at(self, loc: tuple) -> EvalContext:
        """The same context, positioned at the node whose data path is `loc`."""
        view = EvalContext.__new__(EvalContext)
        view.__dict__.update(self.__dict__)
        view.loc = tuple(loc)
        view.reads = []
        return view

    def position(self, *loc: object):
        return self.positions.lookup(self.loc + loc)

    def note(self, text: str, data: Any = None) -> None:
        """A note about this node's result (a bridge it placed): said at the node by the
        build, `data` (JSON-able) put in the report."""
        self.notes.append((self.loc, text, data))

    def fail(self, message: str, *loc: object) -> NoReturn:
        """A scene error at this node's field `loc` (exit 2)."""
        raise SceneError([Diagnostic(self.position(*loc), message)])

    def invalid(self, message: str, *loc: object) -> NoReturn:
        """An invalid design at this node (exit 1)."""
        raise DesignError([Diagnostic(self.position(*loc), message)])

    def path(self, relpath: str, *loc: object) -> Path:
        """A file the scene names, relative to the scene's folder; sandboxed, recorded by sha256."""
        try:
            full = find_file(relpath, self.base_dir, self.allowed_dirs, self.limits.max_file_bytes)
        except FileProblem as exc:
            self.fail(str(exc), *loc)
        key = self._input_key(full)
        if key not in self.inputs:
            self.inputs[key] = hashlib.sha256(full.read_bytes()).hexdigest()
        self.reads.append((key, self.inputs[key]))
        return full

    def record(self, reads: list) -> None:
        """Note files a cached value was made from, as if this build had read them. `reads`
        are relative to the scene's folder, as `path` records them (and as the cache checked
        them, against this build's folder)."""
        for key, sha in reads:
            self.inputs.setdefault(key, sha)

    def _input_key(self, full: Path) -> str:
        """How the build names a file it read: its path from the scene's folder, in POSIX
        form (`images/coffee.png`; `../shared/x.png` for a file in an --allow-dir folder), so
        that no absolute path reaches a report and the same scene in another folder names its
        inputs alike."""
        import os

        base = self.base_dir.resolve()
        try:
            return full.relative_to(base).as_posix()
        except ValueError:
            pass
        try:
            return Path(os.path.relpath(full, base)).as_posix()
        except ValueError:  # another drive (Windows): no relative path; the name says enough
            return full.name

    def check_vertices(self, count: int, *loc: object) -> None:
        if count > self.limits.max_vertices:
            self.fail(
                f"this node makes {count} vertices, over the limit of {self.limits.max_vertices}",
                *loc,
            )


class FileProblem(ValueError):
    """A file the scene names that cannot be read; the message says why, for a scene error."""


def find_file(relpath: str, base_dir: Path, allowed_dirs=(), max_bytes: int | None = None) -> Path:
    """The file `relpath` names, relative to `base_dir` (the scene's folder); FileProblem when
    it lies outside that folder and `allowed_dirs`, is missing, is not a regular file (a
    folder, say), or is over `max_bytes`. The one rule for files, for the build (which then
    reads the file) and for `papercut check` (which only looks: a stat, nothing read)."""
    try:
        p = Path(relpath)
        full = (base_dir / p).resolve() if not p.is_absolute() else p.resolve()
        roots = (Path(base_dir).resolve(), *(Path(d).resolve() for d in allowed_dirs))
    except (OSError, ValueError, RuntimeError) as exc:  # a NUL byte, a symlink loop
        raise FileProblem(f"cannot use the file name '{relpath}': {exc}") from None
    if not any(full == r or r in full.parents for r in roots):
        raise FileProblem(
            f"'{relpath}' is outside the scene's folder; pass --allow-dir to read files there"
        )
    try:
        st = full.stat()
    except OSError:
        raise FileProblem(f"file '{relpath}' does not exist") from None
    if stat.S_ISDIR(st.st_mode):
        raise FileProblem(f"'{relpath}' is a folder, not a file")
    if not stat.S_ISREG(st.st_mode):
        raise FileProblem(f"'{relpath}' is not a regular file")
    if max_bytes is not None and st.st_size > max_bytes:
        raise FileProblem(f"file '{relpath}' is {st.st_size} bytes, over the limit of {max_bytes}")
    return full
