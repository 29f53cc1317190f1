"""The compiler's diagnostics as the protocol's: severity, the whole token as the range, a
code that says what kind of problem it is, and, for a did-you-mean, the replacement as data
(the quick fix in `actions` applies it).

Every diagnostic of a scene is about the scene file itself (a missing image is reported at the
field that names it), so all of them belong to the one document.
"""

from __future__ import annotations

import re
from collections.abc import Callable

from lsprotocol import types

from ..errors import Diagnostic
from .tokens import Span, text_of, token_at, unquoted

SOURCE = "papercut"

_SUGGESTION = re.compile(r"'([^']*)'.*\(did you mean '([^']*)'\?\)")
_RULE = re.compile(r"\(min_(bridge|strip|hole|web) ")

_CODES = (  # (what the message starts with or contains, code), first match wins
    ("invalid YAML", "yaml"),
    ("duplicate key", "yaml"),
    ("YAML ", "yaml"),
    ("unknown key", "unknown-key"),
    ("unknown node kind", "unknown-kind"),
    ("no node named", "unknown-node"),
    ("cycle:", "cycle"),
    ("falls apart", "falls-apart"),
    ("not one piece", "falls-apart"),
    ("the result is empty", "empty"),
    ("beyond the sheet", "off-sheet"),
    ("point contact", "point_contact"),
    ("could not be checked", "internal"),
    ("repaired:", "repaired"),
    ("internal error", "internal"),
    ("unknown font", "font"),
    ("cannot read the font", "font"),
    ("path data", "path-data"),
    ("tiling-vertex parameters", "tiling-params"),
    ("does not exist", "file"),
    (" needs '", "missing-key"),
    ("input should", "value"),
    ("hidden entirely by the layers", "hidden-layer"),
    ("seen only through gaps", "hidden-layer"),
)

VERDICT_CODES = frozenset({"falls-apart", "empty", "off-sheet"})
"""The codes of what evaluation alone decides (is it one piece, on the sheet?), before any
manufacturability rule is measured."""


def code_of(d: Diagnostic) -> str:
    """A short name for the kind of problem, for filtering and for quick fixes: the rule's
    name for a manufacturability violation (bridge, strip, hole, web, point_contact)."""
    rule = _RULE.search(d.message)
    if rule:
        return rule.group(1)
    for text, code in _CODES:
        if d.message.startswith(text) or (len(text) >= 8 and text in d.message):
            return code
    if d.severity == "note":
        return "note"  # what a node said of its work (the bridges it placed, ...)
    return "design" if d.severity != "error" else "scene"


def severity_of(d: Diagnostic) -> types.DiagnosticSeverity:
    """Errors are errors; a manufacturability rule the scene made a warning is a warning;
    other warnings and the notes (what repair changed, what a node did) are hints."""
    if d.severity == "error":
        return types.DiagnosticSeverity.Error
    if d.severity == "warning" and code_of(d) in ("bridge", "strip", "hole", "web"):
        return types.DiagnosticSeverity.Warning
    return types.DiagnosticSeverity.Hint


def suggestion(d: Diagnostic) -> tuple[str, str] | None:
    """(the word that is wrong, the word meant) of a did-you-mean message."""
    m = _SUGGESTION.search(d.message)
    return (m.group(1), m.group(2)) if m else None


def _fix_span(lines: list[str], span: Span, wrong: str) -> Span | None:
    """Where `wrong` is written: the token at the diagnostic, or that word elsewhere on its
    line (a message about a mapping names one of its fields)."""
    inner = unquoted(lines, span)
    if text_of(lines, inner) == wrong:
        return inner
    if not 0 <= span.line < len(lines):
        return None
    found = [m.start() for m in re.finditer(rf"(?<![\w-]){re.escape(wrong)}(?![\w-])", lines[span.line])]
    if len(found) != 1:
        return None
    return Span(span.line, found[0], found[0] + len(wrong))


def related(d: Diagnostic, uri: str, where: types.Range) -> list[types.DiagnosticRelatedInformation]:
    """Each piece of a design that falls apart, as related information at the operator:
    `piece 2 of 5: bounds 10.0,20.0–30.0,40.0 mm, area 123 mm²`. `d.pieces` holds
    [x0, y0, x1, y1, area] lists (the worker's), largest first, and `d.piece_count` says
    how many there are in all."""
    count = max(d.piece_count, len(d.pieces))
    out = []
    for i, (x0, y0, x1, y1, area) in enumerate(d.pieces):
        size = f"{area:.0f}" if area >= 100 else f"{area:.3g}"
        text = (
            f"piece {i + 1} of {count}: bounds {x0:.1f},{y0:.1f}–{x1:.1f},{y1:.1f} mm, "
            f"area {size} mm²"
        )
        out.append(types.DiagnosticRelatedInformation(types.Location(uri, where), text))
    if count > len(d.pieces):
        out.append(
            types.DiagnosticRelatedInformation(
                types.Location(uri, where), f"and {count - len(d.pieces)} smaller pieces"
            )
        )
    return out


def _unlisted(d: Diagnostic) -> str:
    """The message of a design that falls apart without its list of pieces (they are the
    related information): `...falls apart into N pieces (each one below)`."""
    said = f"falls apart into {max(d.piece_count, len(d.pieces))} pieces"
    at = d.message.find(said + ": ")
    return d.message if at < 0 else d.message[: at + len(said)] + " (each one below)"


def to_lsp(
    d: Diagnostic,
    lines: list[str],
    to_range: Callable[[Span], types.Range],
    uri: str | None = None,
) -> types.Diagnostic:
    """`d` as a protocol diagnostic: its range is the whole token at its position. Given the
    document's `uri` (the client shows related information), a design that falls apart lists
    its pieces as related information instead of in the message."""
    span = token_at(lines, d.position.line - 1, d.position.col - 1)
    where = to_range(span)
    message = d.message
    info = None
    if uri is not None and d.pieces:
        info = related(d, uri, where)
        message = _unlisted(d)
    if d.notes:
        message += "".join(f"\nnote: {n}" for n in d.notes)
    data = None
    fix = suggestion(d)
    if fix is not None:
        at = _fix_span(lines, span, fix[0])
        if at is not None:
            data = {"replace": fix[1], "line": at.line, "start": at.start, "end": at.end}
    return types.Diagnostic(
        range=where,
        message=message,
        severity=severity_of(d),
        code=code_of(d),
        source=SOURCE,
        related_information=info,
        data=data,
    )
