"""The three kinds of failure, kept apart: scene errors (exit 2), invalid designs (exit 1), bugs.

A scene error is the user's to fix in the scene file and always carries a position there.
An invalid design is a well-formed scene whose result falls apart or fails a check; it names
the node (and so the position) that produced it. Anything else escaping the pipeline is a bug.
"""

from __future__ import annotations

import re
import unicodedata
from collections.abc import Iterable
from dataclasses import dataclass, field
from typing import Any

_CONTROL = re.compile("[\x00-\x1f\x7f-\x9f\u2028\u2029]")
"""Characters a terminal may act on (C0 and C1 controls, DEL) or that break a line."""

_LINE_BREAK = re.compile(r"\r\n|\r|\n")
"""The line breaks a scene may contain (source.py refuses the others YAML knows)."""


SHOWN_LINE = 120
"""Characters of a source line shown under a message: a window around the caret."""


def escape_char(ch: str) -> str:
    """One character as Python writes it in a string: \\n, \\x1b, \\u2028."""
    return {"\n": "\\n", "\t": "\\t", "\r": "\\r"}.get(ch) or (
        f"\\x{ord(ch):02x}" if ord(ch) < 0x100 else f"\\u{ord(ch):04x}"
    )


def escape_controls(text: str, keep: str = "") -> str:
    """`text` with each control character written as Python writes it (\\n, \\x1b, \\u2028),
    so that it prints on one line and no escape sequence reaches a terminal; the characters
    in `keep` stay as they are."""
    return _CONTROL.sub(lambda m: m.group() if m.group() in keep else escape_char(m.group()), text)


def quote(value: object, limit: int = 60) -> str:
    """A value as a message shows it: a string in single quotes, other values as Python writes
    them; control characters escaped, and cut to about `limit` characters with '...'."""
    text = value if isinstance(value, str) else repr(value)
    cut = len(text) > limit
    text = escape_controls(text[:limit]) + ("..." if cut else "")
    return f"'{text}'" if isinstance(value, str) else text


def char_name(ch: str) -> str:
    """`U+000B (vertical tab)`: a character's code point, and its name where Unicode has one."""
    name = _NAMES.get(ord(ch)) or unicodedata.name(ch, "").lower()
    return f"U+{ord(ch):04X}" + (f" ({name})" if name else "")


_NAMES = {
    0x00: "NUL",
    0x7F: "DEL",
    0x85: "next line",
    0x07: "bell",
    0x08: "backspace",
    0x09: "tab",
    0x0B: "vertical tab",
    0x0C: "form feed",
    0x1A: "substitute",
    0x1B: "escape",
}


def split_lines(text: str) -> list[str]:
    """The lines of a scene as its positions count them (CR LF, CR or LF end a line)."""
    lines = _LINE_BREAK.split(text)
    if lines and lines[-1] == "":
        lines.pop()
    return lines


def _caret_indent(prefix: str) -> str:
    """Blanks as wide on a terminal as `prefix`: tabs kept, wide characters two columns,
    combining marks none."""
    out = []
    for ch in prefix:
        if ch == "\t":
            out.append("\t")
        elif unicodedata.combining(ch):
            continue
        else:
            out.append("  " if unicodedata.east_asian_width(ch) in "WF" else " ")
    return "".join(out)


@dataclass(frozen=True, order=True)
class Position:
    """A place in a source file: 1-based line and column, as editors count."""

    path: str
    line: int
    col: int

    def __str__(self) -> str:
        return f"{self.path}:{self.line}:{self.col}"


@dataclass(frozen=True)
class Diagnostic:
    """One message about one place: `PATH:LINE:COL: error: MESSAGE`, then the line and a caret.

    `pieces`, for a design that falls apart, holds the pieces' geometry (shapely polygons,
    largest first) so that a picture can show them; it is never printed nor compared.
    `piece_count` is how many pieces there are: len(pieces) unless only the largest were
    kept (an editor gets the places of a few hundred of them), so no one reads it back from
    the message."""

    position: Position
    message: str
    severity: str = "error"
    notes: tuple[str, ...] = ()
    pieces: tuple[Any, ...] = field(default=(), compare=False, repr=False)
    piece_count: int = field(default=0, compare=False, repr=False)

    def __post_init__(self) -> None:
        if self.pieces and self.piece_count < len(self.pieces):
            object.__setattr__(self, "piece_count", len(self.pieces))
        # one line each, whatever a message quoted: control characters are escaped here
        object.__setattr__(self, "message", escape_controls(self.message))
        object.__setattr__(self, "notes", tuple(escape_controls(n) for n in self.notes))

    def format(self, source_lines: list[str] | None = None) -> str:
        """The message, then (given the file's lines, as `split_lines` makes them) the source
        line and a caret under the column; nothing in it is a control character but tabs and
        the line breaks between its lines."""
        head = f"{escape_controls(str(self.position))}: {self.severity}: {self.message}"
        out = [head]
        if source_lines is not None and 0 < self.position.line <= len(source_lines):
            text = source_lines[self.position.line - 1]
            col = min(self.position.col - 1, len(text))
            if len(text) > SHOWN_LINE:  # a window of a long line around the caret
                start = max(0, min(col - SHOWN_LINE // 2, len(text) - SHOWN_LINE))
                text, col = text[start : start + SHOWN_LINE], col - start
            out.append("    " + escape_controls(text, keep="\t"))
            out.append("    " + _caret_indent(escape_controls(text[:col], keep="\t")) + "^")
        out.extend(f"    note: {n}" for n in self.notes)
        return "\n".join(out)


class PapercutError(Exception):
    """Base of the user-facing errors; carries diagnostics, formats them all."""

    exit_code = 1

    def __init__(self, diagnostics: Iterable[Diagnostic]):
        self.diagnostics = sorted(diagnostics, key=lambda d: (d.position, d.message))
        super().__init__("\n".join(d.format() for d in self.diagnostics))


class SceneError(PapercutError):
    """The scene file is wrong: YAML, schema, references, units, files, limits. Exit 2."""

    exit_code = 2


class DesignError(PapercutError):
    """The scene is well-formed but the design is invalid (falls apart, or a check fails). Exit 1."""

    exit_code = 1


class FallsApart(DesignError):
    """An operator's result in several pieces, with those pieces (shapely polygons), so that
    a node that joins pieces (`bridge`) can take them instead of failing."""

    def __init__(self, diagnostics: Iterable[Diagnostic], geometry: object):
        super().__init__(diagnostics)
        self.geometry = geometry


@dataclass
class ErrorCollector:
    """Gathers every error of a file so they are reported at once."""

    diagnostics: list[Diagnostic] = field(default_factory=list)

    def add(self, position: Position, message: str, *notes: str) -> None:
        self.diagnostics.append(Diagnostic(position, message, notes=tuple(notes)))

    def __bool__(self) -> bool:
        return bool(self.diagnostics)

    def raise_if_any(self, cls: type[PapercutError] = SceneError) -> None:
        if self.diagnostics:
            raise cls(self.diagnostics)


def did_you_mean(word: str, choices: Iterable[str]) -> str:
    """A ' (did you mean 'x'?)' suffix, or '' when nothing is close."""
    import difflib

    close = difflib.get_close_matches(str(word), sorted(set(choices)), n=1, cutoff=0.6)
    return f" (did you mean '{close[0]}'?)" if close else ""
